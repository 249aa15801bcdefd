//! The exact local polish of the Ferrari-Canny minimisation: Newton's method on the
//! Karush-Kuhn-Tucker equations of `min_{|u| = 1} h(u)` for a guessed active structure.
//!
//! Each contact's support value `h_j(u) = a_n + mu |a_t| (+ gamma |a_tau|)` is smooth except
//! where its tangential projection `a_t` (or torsional `a_tau`) vanishes: there the face of
//! the wrench space holds the contact's whole cone section, and the piece is modelled as
//! `a_n` plus the linear equations `a_t = 0` (`a_tau = 0`), with multipliers that must lie in
//! the friction disc (interval) for the point to be stationary. With the active pieces
//! (`h_j = t` for the L1 hull; `h_j = 0` for Linf pieces at their kink, the positive ones
//! summed in the objective), the equations are
//!
//! `sum_j w_j grad h_j + sum_r sigma_r k_r - nu u = 0`, `h_j(u) = t` (or 0), `k_r . u = 0`,
//! `|u|^2 = 1` (and `sum lambda_j = 1` for L1),
//!
//! solved by Newton's method with the exact Hessians (`mu / |a_t| q q^T`, `q` the unit
//! tangential direction orthogonal to `a_t`). Convergence is quadratic; the result is kept only
//! if it is a genuine stationary point (multipliers of the right sign, kink multipliers inside
//! their disc, no inactive piece above the value), and its value is the support function
//! evaluated at the normalised direction, so it is always a true upper bound of epsilon.

// Fixed-size dense linear algebra reads best with indices.
#![allow(clippy::needless_range_loop)]

use super::structures::{Role, Structure};
use super::support::{dot, piece_value, support, Norm, V6};
use crate::math::Real;
use crate::quality::ContactWrenches;

/// Largest system: u (6), t, at most 6 equations (multipliers and kink rows; more would leave
/// u no freedom, and such structures are skipped) and the sphere's multiplier.
pub(crate) const MAXN: usize = 16;

/// A piece's model at `u`: value (kinked parts dropped), gradient, Hessian factor.
#[derive(Debug)]
struct Model {
    value: Real,
    grad: V6,
    /// `(mu / |a_t|, q)`: the Hessian is `coef q q^T` (zero at a tangential kink).
    hess: Option<(Real, V6)>,
}

impl Model {
    /// The placeholder of a piece outside the equations.
    const NONE: Model = Model {
        value: 0.0,
        grad: [0.0; 6],
        hess: None,
    };
}

fn model(w: &ContactWrenches, s: &Structure, u: &V6) -> Model {
    let an = dot(u, &w.normal);
    let a1 = dot(u, &w.tangent[0]);
    let a2 = dot(u, &w.tangent[1]);
    let mut value = an;
    let mut grad = w.normal;
    let mut hess = None;
    if !s.tan_kink {
        let at = (a1 * a1 + a2 * a2).sqrt();
        if at > 0.0 {
            value += w.mu * at;
            let (c, d) = (a1 / at, a2 / at);
            let mut q = [0.0; 6];
            for k in 0..6 {
                grad[k] += w.mu * (c * w.tangent[0][k] + d * w.tangent[1][k]);
                q[k] = -d * w.tangent[0][k] + c * w.tangent[1][k];
            }
            hess = Some((w.mu / at, q));
        }
    }
    if w.soft && !s.tor_kink {
        let ar = dot(u, &w.torsion);
        value += w.gamma * ar.abs();
        let sg = if ar >= 0.0 { 1.0 } else { -1.0 };
        for k in 0..6 {
            grad[k] += w.gamma * sg * w.torsion[k];
        }
    }
    Model { value, grad, hess }
}

/// Every piece's model at `u` into `out`; inactive pieces are not in the equations, so get
/// [`Model::NONE`].
fn fill_models(ws: &[ContactWrenches], st: &[Structure], u: &V6, out: &mut Vec<Model>) {
    out.clear();
    out.extend(ws.iter().zip(st).map(|(w, s)| {
        if s.role == Role::Inactive {
            Model::NONE
        } else {
            model(w, s, u)
        }
    }));
}

/// Kink rows of a contact: the tangent wrenches at a tangential kink, the torsion wrench at a
/// torsional one.
fn kink_rows(w: &ContactWrenches, s: &Structure, out: &mut [V6; 3]) -> usize {
    let mut n = 0;
    if s.role != Role::Inactive {
        if s.tan_kink {
            out[0] = w.tangent[0];
            out[1] = w.tangent[1];
            n = 2;
        }
        if w.soft && s.tor_kink {
            out[n] = w.torsion;
            n += 1;
        }
    }
    n
}

/// Gaussian elimination with partial pivoting on the leading `n x n` block; `false` when
/// singular. Plain index loops over the fixed-size rows (`n <= N` lets the bounds checks
/// go).
pub(crate) fn solve<const N: usize>(a: &mut [[Real; N]; N], b: &mut [Real; N], n: usize) -> bool {
    let n = n.min(N);
    let mut scale: Real = 0.0;
    for row in a.iter().take(n) {
        for &v in &row[..n] {
            scale = scale.max(v.abs());
        }
    }
    if scale == 0.0 {
        return false;
    }
    for c in 0..n {
        let mut p = c;
        let mut best = a[c][c].abs();
        for r in c + 1..n {
            let v = a[r][c].abs();
            if v > best {
                best = v;
                p = r;
            }
        }
        if best <= 1e-13 * scale {
            return false;
        }
        if p != c {
            a.swap(c, p);
            b.swap(c, p);
        }
        let pivot = a[c];
        let inv = 1.0 / pivot[c];
        let bc = b[c];
        for r in c + 1..n {
            let f = a[r][c] * inv;
            if f != 0.0 {
                let row = &mut a[r];
                // Column c is never read again below the pivot: start right of it.
                for k in c + 1..n {
                    row[k] -= f * pivot[k];
                }
                b[r] -= f * bc;
            }
        }
    }
    for c in (0..n).rev() {
        let mut v = b[c];
        for k in c + 1..n {
            v -= a[c][k] * b[k];
        }
        b[c] = v / a[c][c];
    }
    true
}

/// Contact `j`'s weight in the stationarity equation: 1 for a positive (Linf) piece, its
/// multiplier for an active one (`eq` lists the active contacts, `lam` their multipliers).
fn weight(st: &[Structure], eq: &[usize], lam: &[Real], j: usize) -> Real {
    match st[j].role {
        Role::Positive => 1.0,
        Role::Equal => eq.iter().position(|&e| e == j).map_or(0.0, |i| lam[i]),
        Role::Inactive => 0.0,
    }
}

/// The buffer of [`newton`], reused from one call to the next: the pieces' models.
#[derive(Debug, Default)]
pub(super) struct Buffers {
    models: Vec<Model>,
}

/// At most this many equations besides the sphere's: more would leave `u` no freedom.
const MAX_EQUATIONS: usize = 6;

/// Newton's method from `u0` with the structure `st`; returns the unit direction when it
/// converges to a stationary point of that structure.
pub(crate) fn newton(
    ws: &[ContactWrenches],
    st: &[Structure],
    u0: &V6,
    norm: Norm,
    buffers: &mut Buffers,
) -> Option<V6> {
    let k = ws.len();
    let l1 = norm == Norm::L1;
    // Unknown layout: u (6), t (L1), a multiplier per Equal piece, sigma per kink row, nu.
    // More equations on u than it has freedom (6 and t, less the sphere): singular.
    let n_eq = st.iter().filter(|s| s.role == Role::Equal).count();
    let mut buf = [[0.0; 6]; 3];
    let n_rows: usize = (0..k).map(|j| kink_rows(&ws[j], &st[j], &mut buf)).sum();
    if (l1 && n_eq == 0) || n_eq + n_rows + 1 > 6 + usize::from(l1) {
        return None;
    }
    let mut eq = [0usize; MAX_EQUATIONS];
    for (slot, j) in eq
        .iter_mut()
        .zip((0..k).filter(|&j| st[j].role == Role::Equal))
    {
        *slot = j;
    }
    let eq = &eq[..n_eq];
    let mut rows = [(0usize, [0.0; 6]); MAX_EQUATIONS];
    let mut r = 0;
    for j in 0..k {
        let n = kink_rows(&ws[j], &st[j], &mut buf);
        for row in &buf[..n] {
            rows[r] = (j, *row);
            r += 1;
        }
    }
    let rows = &rows[..n_rows];
    let it = 6;
    let il = it + usize::from(l1);
    let is = il + eq.len();
    let inu = is + rows.len();
    let n = inu + 1;
    if n > MAXN {
        return None;
    }
    let mut u = *u0;
    // Refilled every Newton iteration below.
    let models = &mut buffers.models;
    fill_models(ws, st, &u, models);
    let mut t = eq
        .iter()
        .map(|&j| models[j].value)
        .fold(Real::NEG_INFINITY, Real::max);
    if !l1 {
        t = 0.0;
    }
    // Multipliers: least squares on stationarity at u0 (the sphere multiplier nu absorbs the
    // radial part), then Newton on everything.
    let mut lam = [if l1 {
        1.0 / eq.len().max(1) as Real
    } else {
        0.5
    }; MAX_EQUATIONS];
    let lam = &mut lam[..eq.len()];
    let mut sig = [0.0; MAX_EQUATIONS];
    let sig = &mut sig[..rows.len()];
    let mut nu;
    {
        // Minimise |c + B m|^2 (+ sum lambda = 1 for L1) over m = (lambda, sigma, nu).
        let mut cols = [[0.0; 6]; MAX_EQUATIONS + 1];
        let mut m = 0;
        for g in (eq.iter().map(|&j| models[j].grad)).chain(rows.iter().map(|r| r.1)) {
            cols[m] = g;
            m += 1;
        }
        cols[m] = std::array::from_fn(|c| -u[c]);
        let cols = &cols[..m + 1];
        let mut c0 = [0.0; 6];
        for j in 0..k {
            if st[j].role == Role::Positive {
                for c in 0..6 {
                    c0[c] += models[j].grad[c];
                }
            }
        }
        let m = cols.len();
        let mm = m + usize::from(l1);
        let mut a = [[0.0; MAXN]; MAXN];
        let mut b = [0.0; MAXN];
        for r in 0..m {
            for c in 0..m {
                a[r][c] = dot(&cols[r], &cols[c]);
            }
            a[r][r] += 1e-12;
            b[r] = -dot(&cols[r], &c0);
        }
        if l1 {
            for r in 0..eq.len() {
                a[r][m] = 1.0;
                a[m][r] = 1.0;
            }
            b[m] = 1.0;
        }
        if solve(&mut a, &mut b, mm) {
            lam.copy_from_slice(&b[..eq.len()]);
            sig.copy_from_slice(&b[eq.len()..eq.len() + rows.len()]);
            nu = b[m - 1];
        } else {
            nu = if l1 { t } else { 0.0 };
        }
    }
    let scale = ws
        .iter()
        .map(|w| dot(&w.normal, &w.normal).sqrt())
        .fold(1e-300, Real::max);
    let mut converged = false;
    let mut first: Option<Real> = None;
    for iter in 0..20 {
        fill_models(ws, st, &u, models);
        let mut a = [[0.0; MAXN]; MAXN];
        let mut r = [0.0; MAXN];
        // Stationarity residual and its Jacobian.
        for j in 0..k {
            let wj = weight(st, eq, lam, j);
            if wj == 0.0 {
                continue;
            }
            for c in 0..6 {
                r[c] += wj * models[j].grad[c];
            }
            if let Some((coef, q)) = models[j].hess {
                for x in 0..6 {
                    for y in 0..6 {
                        a[x][y] += wj * coef * q[x] * q[y];
                    }
                }
            }
        }
        for (s, (_, row)) in sig.iter().zip(rows) {
            for c in 0..6 {
                r[c] += s * row[c];
            }
        }
        for c in 0..6 {
            r[c] -= nu * u[c];
            a[c][c] -= nu;
            a[c][inu] = -u[c];
            a[inu][c] = -u[c];
        }
        r[inu] = 0.5 * (1.0 - dot(&u, &u));
        if l1 {
            r[it] = 1.0 - lam.iter().sum::<Real>();
        }
        for (e, &j) in eq.iter().enumerate() {
            let g = models[j].grad;
            for c in 0..6 {
                a[c][il + e] = g[c];
                a[il + e][c] = g[c];
            }
            if l1 {
                a[il + e][it] = -1.0;
                a[it][il + e] = -1.0;
            }
            r[il + e] = models[j].value - if l1 { t } else { 0.0 };
        }
        for (q, (_, row)) in rows.iter().enumerate() {
            for c in 0..6 {
                a[c][is + q] = row[c];
                a[is + q][c] = row[c];
            }
            r[is + q] = dot(row, &u);
        }
        let res = r[..n].iter().map(|x| x * x).sum::<Real>().sqrt();
        if res <= 1e-13 * scale {
            converged = true;
            break;
        }
        // Quadratic convergence or nothing: give up on a residual that stops shrinking.
        if res > 1e3 * first.get_or_insert(res).max(1e-300) || (iter >= 6 && res > 1e-3 * scale) {
            return None;
        }
        let mut d: [Real; MAXN] = std::array::from_fn(|i| -r[i]);
        if !solve(&mut a, &mut d, n) {
            return None;
        }
        for c in 0..6 {
            u[c] += d[c];
        }
        if l1 {
            t += d[it];
        }
        for (e, l) in lam.iter_mut().enumerate() {
            *l += d[il + e];
        }
        for (q, s) in sig.iter_mut().enumerate() {
            *s += d[is + q];
        }
        nu += d[inu];
        if !u.iter().all(|x| x.is_finite()) {
            return None;
        }
    }
    if !converged {
        return None;
    }
    let len = dot(&u, &u).sqrt();
    u.iter_mut().for_each(|x| *x /= len);
    // A genuine stationary point of the true (kinked) problem?
    let tol = 1e-7;
    let h = support(ws, &u, norm);
    for &wj in lam.iter() {
        if wj < -tol || (!l1 && wj > 1.0 + tol) {
            return None;
        }
    }
    for j in 0..k {
        let wj = weight(st, eq, lam, j);
        // This contact's kink multipliers (at most 3: two tangential, one torsional).
        let mut mine = [0.0; 3];
        for (slot, (_, s)) in mine
            .iter_mut()
            .zip(rows.iter().zip(sig.iter()).filter(|((o, _), _)| *o == j))
        {
            *slot = *s;
        }
        let w = &ws[j];
        let mut i = 0;
        if st[j].tan_kink && st[j].role != Role::Inactive {
            let s = mine[0].hypot(mine[1]);
            if s > w.mu * wj + tol * (1.0 + wj) {
                return None;
            }
            i = 2;
        }
        if w.soft
            && st[j].tor_kink
            && st[j].role != Role::Inactive
            && mine[i].abs() > w.gamma * wj + tol * (1.0 + wj)
        {
            return None;
        }
        // Inactive pieces stay below the value (L1) or below zero (Linf).
        let hj = piece_value(w, &u);
        if st[j].role == Role::Inactive {
            let limit = if l1 { h } else { 0.0 };
            if hj > limit + tol * h.abs().max(scale * 1e-9) {
                return None;
            }
        }
        if !l1 && st[j].role == Role::Positive && hj < -tol * scale {
            return None;
        }
    }
    Some(u)
}

#[cfg(test)]
mod tests {
    use super::super::structures::can_be_minimum;
    use super::*;
    use crate::math::Vec3;
    use crate::quality::{contact_wrenches, GraspContext};

    /// What [`can_be_minimum`] rules out: every stationary point Newton's method finds for one
    /// or two smooth hard pieces is a saddle. The direction orthogonal to the pieces'
    /// gradients, to their curvature directions and to `u` (at most 5 conditions in six
    /// dimensions) keeps both pieces unchanged to second order while the sphere bends away, so
    /// the support value falls there by about `h eps^2 / 2`.
    #[test]
    fn one_or_two_smooth_hard_pieces_give_only_saddles() {
        let mut saddles = 0;
        for (k, tilt, mu) in [(5, 0.3, 0.5), (4, 0.2, 0.6), (3, 0.0, 0.8)] {
            let cs = crate::contact::sphere_contacts(k, 0.03, tilt, mu);
            let ctx = GraspContext::new(Vec3::zeros(), 0.03);
            let ws: Vec<ContactWrenches> = cs.iter().map(|c| contact_wrenches(c, &ctx)).collect();
            for u0 in crate::quality::ball_directions(300) {
                let mut order: Vec<usize> = (0..k).collect();
                let vals: Vec<Real> = ws.iter().map(|w| super::piece_value(w, &u0)).collect();
                order.sort_by(|&a, &b| vals[b].total_cmp(&vals[a]));
                for m in 1..=2 {
                    let st: Vec<Structure> = (0..k)
                        .map(|j| Structure {
                            role: if order[..m].contains(&j) {
                                Role::Equal
                            } else {
                                Role::Inactive
                            },
                            tan_kink: false,
                            tor_kink: false,
                        })
                        .collect();
                    assert!(!can_be_minimum(&ws, &st));
                    let Some(v) = newton(&ws, &st, &u0, Norm::L1, &mut Buffers::default()) else {
                        continue;
                    };
                    let h = super::super::support(&ws, &v, Norm::L1);
                    // Gram-Schmidt: u, then each active piece's gradient and curvature
                    // direction; the standard axis farthest from their span is the direction.
                    let mut basis: Vec<V6> = Vec::new();
                    let add = |mut x: V6, basis: &mut Vec<V6>| {
                        for b in basis.iter() {
                            let d = dot(&x, b);
                            x.iter_mut().zip(b).for_each(|(xi, bi)| *xi -= d * bi);
                        }
                        let l = dot(&x, &x).sqrt();
                        if l > 1e-9 {
                            basis.push(x.map(|xi| xi / l));
                        }
                    };
                    add(v, &mut basis);
                    for &j in &order[..m] {
                        let md = model(&ws[j], &st[j], &v);
                        add(md.grad, &mut basis);
                        if let Some((_, q)) = md.hess {
                            add(q, &mut basis);
                        }
                    }
                    let before = basis.len();
                    for a in 0..6 {
                        let mut e = [0.0; 6];
                        e[a] = 1.0;
                        add(e, &mut basis);
                    }
                    assert!(before <= 5 && basis.len() == 6, "{before}");
                    let d = basis[before];
                    // Small enough that no inactive piece can reach the value (each moves by
                    // at most |g_j| eps); points with a piece nearly tied are not of this
                    // structure and are skipped.
                    let mut margin = Real::INFINITY;
                    for j in order[m..].iter().copied() {
                        let md = model(&ws[j], &st[j], &v);
                        let g = dot(&md.grad, &md.grad).sqrt();
                        let vj = super::super::support::piece_value(&ws[j], &v);
                        margin = margin.min((h - vj) / (2.0 * g.max(1e-300)));
                    }
                    if margin < 1e-5 {
                        continue;
                    }
                    let eps = margin.min(1e-3);
                    let mut w: V6 = std::array::from_fn(|c| v[c] + eps * d[c]);
                    let l = dot(&w, &w).sqrt();
                    w.iter_mut().for_each(|x| *x /= l);
                    let hw = super::super::support(&ws, &w, Norm::L1);
                    assert!(
                        hw < h - 0.4 * h * eps * eps,
                        "k {k} m {m}: {hw} not below {h} along the saddle direction"
                    );
                    saddles += 1;
                }
            }
        }
        assert!(saddles >= 20, "only {saddles} stationary points found");
    }
}
