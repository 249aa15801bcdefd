//! The second-order test at a first-order stationary end of an L1 model descent: along the
//! directions that keep the active pieces equal to first order (the valley, orthogonal to
//! `u`), the Lagrangian's curvature `sum_i lam_i mu_i / |a_t,i| q_i q_i^T - h I` (`q_i` the
//! unit tangential direction orthogonal to `a_t,i`, `-h I` the sphere's) is positive
//! semi-definite at a minimum; where it is not, the end is a saddle, left along the
//! eigenvector of the most negative curvature.

// Fixed-size 6-vector arithmetic reads best with indices.
#![allow(clippy::needless_range_loop)]

use super::descent::normalise;
use super::qp::MODEL_CAP;
use super::support::{dot, V6};
use crate::math::Real;
use crate::quality::ContactWrenches;

/// The second-order condition at a first-order stationary end `u` (value `h`) of a model
/// descent, whose last step's multipliers are `lam` (projected gradients `g`): along the
/// directions that keep the pieces with a multiplier equal to first order (the valley,
/// orthogonal to `u`), the Lagrangian's curvature `sum_i lam_i mu_i / |a_t,i| q_i q_i^T - h I`
/// (`q_i` the unit tangential direction orthogonal to `a_t,i`; `-h I` the sphere's) must be
/// positive semi-definite (to 1e-6 of `h`), else the end is a saddle: five pieces equal with
/// their gradients' hull holding the origin can still descend along their valley, where the
/// model's first-order pieces see no decrease.
pub(super) fn curves_up(ws: &[ContactWrenches], u: &V6, h: Real, g: &[V6], lam: &[Real]) -> bool {
    let Some((valley, c)) = valley_curvature(ws, u, h, g, lam) else {
        return false;
    };
    let m = valley.m;
    // Positive definite (after the 1e-6 h shift) when its Cholesky factor exists (padded to
    // 6 x 6 by the identity, which changes nothing).
    let padded = nalgebra::Matrix6::from_fn(|a, b| {
        if a < m && b < m {
            c[a][b]
        } else if a == b {
            1.0
        } else {
            0.0
        }
    });
    padded.cholesky().is_some()
}

/// An orthonormal basis of the valley: `dirs[..m]`.
struct Valley {
    dirs: [V6; 6],
    m: usize,
}

/// [`curves_up`]'s valley (an orthonormal basis of the directions orthogonal to `u` that
/// keep the active pieces equal to first order) and the Lagrangian's curvature on it, shifted
/// by `1e-6 h`; `None` where an active piece sits exactly at its kink.
fn valley_curvature(
    ws: &[ContactWrenches],
    u: &V6,
    h: Real,
    g: &[V6],
    lam: &[Real],
) -> Option<(Valley, [[Real; 6]; 6])> {
    let mut active = [0usize; MODEL_CAP];
    let mut na = 0;
    for i in (0..g.len()).filter(|&i| lam[i] > 1e-9) {
        active[na] = i;
        na += 1;
    }
    let active = &active[..na];
    // An orthonormal basis of the constraints (u and the active gradients' differences), then
    // of its complement, by Gram-Schmidt (six vectors at most in six dimensions).
    let mut basis = [[0.0; 6]; 6];
    let mut nb = 0;
    let mut add = |v: V6| {
        let mut w = v;
        for b in &basis[..nb] {
            let c = dot(&w, b);
            for k in 0..6 {
                w[k] -= c * b[k];
            }
        }
        let n = dot(&w, &w).sqrt();
        if n > 1e-8 * dot(&v, &v).sqrt().max(1e-300) && nb < 6 {
            basis[nb] = std::array::from_fn(|k| w[k] / n);
            nb += 1;
        }
        nb
    };
    let mut constraints = add(*u);
    if let Some((&first, rest)) = active.split_first() {
        for &i in rest {
            constraints = add(std::array::from_fn(|k| g[i][k] - g[first][k]));
        }
    }
    let mut total = constraints;
    for e in 0..6 {
        let mut v = [0.0; 6];
        v[e] = 1.0;
        total = add(v);
    }
    let m = total - constraints;
    let mut dirs = [[0.0; 6]; 6];
    dirs[..m].copy_from_slice(&basis[constraints..total]);
    let valley = Valley { dirs, m };
    let valley_dirs = &valley.dirs[..m];
    let mut c = [[0.0; 6]; 6];
    if m == 0 {
        // No valley: nothing to curve (whatever the active pieces' kinks).
        return Some((valley, c));
    }
    for a in 0..m {
        c[a][a] = -h + 1e-6 * h;
    }
    for &i in active {
        let w = &ws[i];
        let (a1, a2) = (dot(u, &w.tangent[0]), dot(u, &w.tangent[1]));
        let at = (a1 * a1 + a2 * a2).sqrt();
        if at <= 1e-300 {
            return None;
        }
        let q: V6 = std::array::from_fn(|k| (-a2 * w.tangent[0][k] + a1 * w.tangent[1][k]) / at);
        let kappa = lam[i] * w.mu / at;
        let mut qv = [0.0; 6];
        for (x, v) in qv.iter_mut().zip(valley_dirs) {
            *x = dot(&q, v);
        }
        for a in 0..m {
            for b in 0..m {
                c[a][b] += kappa * qv[a] * qv[b];
            }
        }
    }
    Some((valley, c))
}

/// At a saddle end of a model descent ([`curves_up`] false with no kink), the valley
/// direction of the most negative curvature (unit, orthogonal to `u`): along it the active
/// pieces stay equal to first order and fall to second order.
pub(super) fn saddle_direction(
    ws: &[ContactWrenches],
    u: &V6,
    h: Real,
    g: &[V6],
    lam: &[Real],
) -> Option<V6> {
    let (valley, c) = valley_curvature(ws, u, h, g, lam)?;
    let m = valley.m;
    if m == 0 {
        return None;
    }
    // nalgebra's symmetric eigen-decomposition of the leading m x m block, at its size (no
    // allocation; the same operations as at a dynamic size).
    macro_rules! lowest {
        ($($m:literal)*) => {
            match m {
                $($m => {
                    let e = nalgebra::SMatrix::<Real, $m, $m>::from_fn(|a, b| c[a][b])
                        .symmetric_eigen();
                    let (j, &value) = (e.eigenvalues.iter().enumerate())
                        .min_by(|a, b| a.1.total_cmp(b.1))?;
                    (value, std::array::from_fn::<Real, 6, _>(|a| {
                        if a < $m { e.eigenvectors[(a, j)] } else { 0.0 }
                    }))
                })*
                _ => return None,
            }
        };
    }
    let (lowest, vector) = lowest!(1 2 3 4 5 6);
    if lowest.is_nan() || lowest >= 0.0 {
        return None;
    }
    let mut d = [0.0; 6];
    for (a, v) in valley.dirs[..m].iter().enumerate() {
        for k in 0..6 {
            d[k] += vector[a] * v[k];
        }
    }
    (normalise(&mut d) > 0.0).then_some(d)
}
