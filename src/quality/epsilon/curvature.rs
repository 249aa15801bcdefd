//! The second-order test at a first-order stationary end of an L1 model descent: along the
//! directions that keep the active pieces equal to first order (the valley, orthogonal to
//! `u`), the Lagrangian's curvature `sum_i lam_i mu_i / |a_t,i| q_i q_i^T - h I` (`q_i` the
//! unit tangential direction orthogonal to `a_t,i`, `-h I` the sphere's) is positive
//! semi-definite at a minimum; where it is not, the end is a saddle, left along the
//! eigenvector of the most negative curvature.

// Fixed-size 6-vector arithmetic reads best with indices.
#![allow(clippy::needless_range_loop)]

use super::descent::normalise;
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
    let Some((valley, mut c)) = valley_curvature(ws, u, h, g, lam) else {
        return false;
    };
    let m = valley.len();
    // Cholesky: positive definite (after the 1e-6 h shift) or not.
    for j in 0..m {
        let mut d = c[j][j];
        for k in 0..j {
            d -= c[j][k] * c[j][k];
        }
        if d <= 0.0 {
            return false;
        }
        let d = d.sqrt();
        c[j][j] = d;
        for i in j + 1..m {
            let mut v = c[i][j];
            for k in 0..j {
                v -= c[i][k] * c[j][k];
            }
            c[i][j] = v / d;
        }
    }
    true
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
) -> Option<(Vec<V6>, [[Real; 6]; 6])> {
    let active: Vec<usize> = (0..g.len()).filter(|&i| lam[i] > 1e-9).collect();
    // An orthonormal basis of the constraints (u and the active gradients' differences), then
    // of its complement, by Gram-Schmidt.
    let mut basis: Vec<V6> = Vec::with_capacity(6);
    let add = |v: V6, basis: &mut Vec<V6>| {
        let mut w = v;
        for b in basis.iter() {
            let c = dot(&w, b);
            for k in 0..6 {
                w[k] -= c * b[k];
            }
        }
        let n = dot(&w, &w).sqrt();
        if n > 1e-8 * dot(&v, &v).sqrt().max(1e-300) {
            basis.push(std::array::from_fn(|k| w[k] / n));
        }
    };
    add(*u, &mut basis);
    if let Some((&first, rest)) = active.split_first() {
        for &i in rest {
            add(std::array::from_fn(|k| g[i][k] - g[first][k]), &mut basis);
        }
    }
    let constraints = basis.len();
    for e in 0..6 {
        let mut v = [0.0; 6];
        v[e] = 1.0;
        add(v, &mut basis);
    }
    let valley = basis.split_off(constraints);
    let m = valley.len();
    let mut c = [[0.0; 6]; 6];
    if m == 0 {
        // No valley: nothing to curve (whatever the active pieces' kinks).
        return Some((valley, c));
    }
    for a in 0..m {
        c[a][a] = -h + 1e-6 * h;
    }
    for &i in &active {
        let w = &ws[i];
        let (a1, a2) = (dot(u, &w.tangent[0]), dot(u, &w.tangent[1]));
        let at = (a1 * a1 + a2 * a2).sqrt();
        if at <= 1e-300 {
            return None;
        }
        let q: V6 = std::array::from_fn(|k| (-a2 * w.tangent[0][k] + a1 * w.tangent[1][k]) / at);
        let kappa = lam[i] * w.mu / at;
        let qv: Vec<Real> = valley.iter().map(|v| dot(&q, v)).collect();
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
    let m = valley.len();
    if m == 0 {
        return None;
    }
    let e = nalgebra::DMatrix::from_fn(m, m, |a, b| c[a][b]).symmetric_eigen();
    let (j, &lowest) = e
        .eigenvalues
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))?;
    if lowest.is_nan() || lowest >= 0.0 {
        return None;
    }
    let mut d = [0.0; 6];
    for (a, v) in valley.iter().enumerate() {
        for k in 0..6 {
            d[k] += e.eigenvectors[(a, j)] * v[k];
        }
    }
    (normalise(&mut d) > 0.0).then_some(d)
}
