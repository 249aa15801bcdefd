//! Exact polishes of a descent's end: Newton's method on the stationarity equations of the
//! active structures plausible there ([`super::newton`]), and the convex-concave procedure on
//! the polar set `K = { u : h(u) <= 1 }` (`epsilon = 1 / max_{u in K} |u|`, one Clarabel SOCP
//! a step), which converges from anywhere and proves non-force-closure when `K` is unbounded.

use super::descent::normalise;
use super::newton;
use super::structures;
use super::support::{dot, support, Norm, V6};
use crate::math::Real;
use crate::quality::ContactWrenches;

/// [`polish_steps`] run to convergence (60 steps at most): the tests' independent check of a
/// local minimum.
#[cfg(test)]
pub(super) fn polish(ws: &[ContactWrenches], u: V6, h: Real, norm: Norm) -> (Real, V6) {
    polish_steps(ws, u, h, norm, 60)
}

/// Exact polish by the convex-concave procedure on the polar set
/// `K = { u : h(u) <= 1 }`: `epsilon = 1 / max_{u in K} |u|`, and each step
/// `u' = argmax_{u in K} u_k . u` (an SOCP, Clarabel) increases `|u|` monotonically to a local
/// maximum; an unbounded step means the origin is not inside `W` (epsilon = 0). At most
/// `steps` SOCP solves, by one solver whose objective is updated.
pub(super) fn polish_steps(
    ws: &[ContactWrenches],
    u: V6,
    h: Real,
    norm: Norm,
    steps: usize,
) -> (Real, V6) {
    use clarabel::algebra::CscMatrix;
    use clarabel::solver::{DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
    if h <= 0.0 {
        return (h, u);
    }
    let k = ws.len();
    let nsoft = ws.iter().filter(|w| w.soft).count();
    let linf = norm == Norm::Linf;
    // Variables: u (6), s_i for soft contacts, t_i for Linf.
    let soft_col: Vec<Option<usize>> = {
        let mut c = 6;
        ws.iter()
            .map(|w| {
                w.soft.then(|| {
                    c += 1;
                    c - 1
                })
            })
            .collect()
    };
    let t0 = 6 + nsoft;
    let nvars = t0 + if linf { k } else { 0 };
    let (mut rows, mut cols, mut vals, mut b) = (vec![], vec![], vec![], vec![]);
    let push = |r: usize,
                c: usize,
                v: Real,
                rows: &mut Vec<usize>,
                cols: &mut Vec<usize>,
                vals: &mut Vec<Real>| {
        if v != 0.0 {
            rows.push(r);
            cols.push(c);
            vals.push(v);
        }
    };
    let mut nonneg = 0;
    for (i, w) in ws.iter().enumerate() {
        if let Some(sc) = soft_col[i] {
            for (sign, row) in [(1.0, b.len()), (-1.0, b.len() + 1)] {
                for c in 0..6 {
                    push(row, c, sign * w.torsion[c], &mut rows, &mut cols, &mut vals);
                }
                push(row, sc, -1.0, &mut rows, &mut cols, &mut vals);
            }
            b.extend([0.0, 0.0]);
            nonneg += 2;
        }
        if linf {
            push(b.len(), t0 + i, -1.0, &mut rows, &mut cols, &mut vals);
            b.push(0.0);
            nonneg += 1;
        }
    }
    if linf {
        let r = b.len();
        for i in 0..k {
            push(r, t0 + i, 1.0, &mut rows, &mut cols, &mut vals);
        }
        b.push(1.0);
        nonneg += 1;
    }
    let mut cones = Vec::new();
    if nonneg > 0 {
        cones.push(SupportedConeT::NonnegativeConeT(nonneg));
    }
    for (i, w) in ws.iter().enumerate() {
        let r = b.len();
        for c in 0..6 {
            push(r, c, w.normal[c], &mut rows, &mut cols, &mut vals);
            push(
                r + 1,
                c,
                -w.mu * w.tangent[0][c],
                &mut rows,
                &mut cols,
                &mut vals,
            );
            push(
                r + 2,
                c,
                -w.mu * w.tangent[1][c],
                &mut rows,
                &mut cols,
                &mut vals,
            );
        }
        if let Some(sc) = soft_col[i] {
            push(r, sc, w.gamma, &mut rows, &mut cols, &mut vals);
        }
        if linf {
            push(r, t0 + i, -1.0, &mut rows, &mut cols, &mut vals);
            b.extend([0.0, 0.0, 0.0]);
        } else {
            b.extend([1.0, 0.0, 0.0]);
        }
        cones.push(SupportedConeT::SecondOrderConeT(3));
    }
    let a = CscMatrix::new_from_triplets(b.len(), nvars, rows, cols, vals);
    let p = CscMatrix::zeros((nvars, nvars));
    let mut x: V6 = std::array::from_fn(|c| u[c] / h);
    let mut best = (h, u);
    // One solver for every step: only the objective changes (`update_q`).
    let mut q = vec![0.0; nvars];
    let mut solver: Option<DefaultSolver<Real>> = None;
    for _ in 0..steps {
        for c in 0..6 {
            q[c] = -x[c];
        }
        if solver.as_mut().is_some_and(|s| s.update_q(&q).is_err()) {
            solver = None;
        }
        let solver = match &mut solver {
            Some(s) => s,
            None => {
                let Ok(s) =
                    DefaultSolver::new(&p, &q, &a, &b, &cones, crate::quality::socp::settings())
                else {
                    break;
                };
                solver.insert(s)
            }
        };
        solver.solve();
        match solver.solution.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {}
            SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => {
                return (0.0, best.1)
            }
            _ => break,
        }
        let y: V6 = std::array::from_fn(|c| solver.solution.x[c]);
        let (ny, nx) = (dot(&y, &y).sqrt(), dot(&x, &x).sqrt());
        let mut dir = y;
        normalise(&mut dir);
        let e = support(ws, &dir, norm);
        if e < best.0 {
            best = (e, dir);
        }
        if ny <= nx * (1.0 + 1e-12) {
            break;
        }
        x = y;
    }
    best
}

/// The exact local minimum near `u` (a descent's end, value `h`): Newton's method on the
/// stationarity equations for the active structures plausible at `u` (the top `m` pieces by
/// value active, for every `m`; pieces whose tangential or torsional part is small relative
/// to the value at a kink, for a few thresholds); the lowest genuine stationary point below
/// `h`, or `None` when none converges.
pub(super) fn exact(
    ws: &[ContactWrenches],
    u: &V6,
    h: Real,
    norm: Norm,
    b: &mut Buffers,
) -> Option<(Real, V6)> {
    exact_from(ws, u, h, norm, false, b)
}

/// The buffers of [`exact`], reused from one call to the next.
#[derive(Debug, Default)]
pub(super) struct Buffers {
    structures: structures::Buffers,
    newton: newton::Buffers,
}

/// [`exact`], or with `first` the first structure that converges (in the order of
/// [`structures::structures_near`], the pieces all but equal at `u` first): for a converged model
/// descent, whose end is within reach of one stationary point only.
pub(super) fn exact_from(
    ws: &[ContactWrenches],
    u: &V6,
    h: Real,
    norm: Norm,
    first: bool,
    b: &mut Buffers,
) -> Option<(Real, V6)> {
    let mut best: Option<(Real, V6)> = None;
    let k = ws.len().max(1);
    let count = structures::structures_near(ws, u, norm, &mut b.structures);
    let all = &b.structures.structures[..count * k];
    for (i, st) in all.chunks(k).enumerate() {
        // Each structure once (the first of equal ones).
        if all[..i * k].chunks(k).any(|t| structures::same(t, st)) {
            continue;
        }
        if let Some(v) = newton::newton(ws, st, u, norm, &mut b.newton) {
            let e = support(ws, &v, norm);
            if e <= h * (1.0 + 1e-12) && best.is_none_or(|b| e < b.0) {
                best = Some((e, v));
                if first {
                    return best;
                }
            }
        }
    }
    best
}
