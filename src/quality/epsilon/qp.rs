//! The small quadratic programmes of the epsilon search, over at most a few dozen
//! gradients: the minimum-norm point of a set (Wolfe's method, [`min_norm_point`]), the
//! minimiser of `1/2 l' Q l + c' l` on the simplex ([`simplex_qp`], the dual of a cutting-plane
//! model step), and the affinely constrained minimisers they are made of
//! ([`affine_minimiser`], by [`cholesky_minimiser`] where the Gram matrix is positive
//! definite). Fixed-size arrays, no allocation.

// Fixed-size dense linear algebra reads best with indices.
#![allow(clippy::needless_range_loop)]

use super::support::{dot, V6};
use crate::math::Real;

/// The minor cycle of Wolfe's method: move the corral's weights `w` (its first `len` points
/// `s`) toward the affine minimiser `mu` (its first `len` entries) until the first weight
/// vanishes, drop the points whose weight did, and renormalise; the corral's new length.
pub(super) fn wolfe_step<const CAP: usize>(
    s: &mut [usize; CAP],
    w: &mut [Real; CAP],
    mu: &[Real; CAP],
    len: usize,
) -> usize {
    let mut theta: Real = 1.0;
    for i in 0..len {
        if mu[i] <= 1e-15 && w[i] - mu[i] > 0.0 {
            theta = theta.min(w[i] / (w[i] - mu[i]));
        }
    }
    for i in 0..len {
        w[i] += theta * (mu[i] - w[i]);
    }
    let mut kept = 0;
    for i in 0..len {
        if w[i] > 1e-15 {
            s[kept] = s[i];
            w[kept] = w[i];
            kept += 1;
        }
    }
    let t: Real = w[..kept].iter().sum();
    w[..kept].iter_mut().for_each(|v| *v /= t);
    kept
}

/// Minimum-norm point of the convex hull of `pts` (Wolfe 1976). The corral holds affinely
/// independent points, at most 7 in six dimensions, so every array is on the stack.
pub(super) fn min_norm_point(pts: &[V6]) -> V6 {
    const CAP: usize = 8;
    let n = pts.len();
    match n {
        0 => return [0.0; 6],
        1 => return pts[0],
        2 => {
            // The segment's nearest point to the origin, in closed form (most descent steps
            // have one or two candidates).
            let (p, q) = (&pts[0], &pts[1]);
            let e: V6 = std::array::from_fn(|k| q[k] - p[k]);
            let ee = dot(&e, &e);
            let t = if ee > 0.0 {
                (-dot(p, &e) / ee).clamp(0.0, 1.0)
            } else {
                0.0
            };
            return std::array::from_fn(|k| p[k] + t * e[k]);
        }
        _ => {}
    }
    let first = (0..n)
        .min_by(|&a, &b| dot(&pts[a], &pts[a]).total_cmp(&dot(&pts[b], &pts[b])))
        .unwrap_or(0);
    let mut s = [0usize; CAP];
    let mut lam = [0.0; CAP];
    let mut len = 1;
    s[0] = first;
    lam[0] = 1.0;
    let combo = |s: &[usize], l: &[Real]| {
        let mut x = [0.0; 6];
        for (&i, &c) in s.iter().zip(l) {
            for k in 0..6 {
                x[k] += c * pts[i][k];
            }
        }
        x
    };
    let mut x = pts[first];
    for _ in 0..100 {
        let xx = dot(&x, &x);
        let (j, vj) = (0..n)
            .map(|j| (j, dot(&pts[j], &x)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap_or((0, xx));
        if xx - vj <= 1e-14 * xx.max(1e-300) || s[..len].contains(&j) || len + 1 >= CAP {
            return x;
        }
        s[len] = j;
        lam[len] = 0.0;
        len += 1;
        for _ in 0..100 {
            // Affine min-norm point over the corral: minimise |sum m_i p_i| with sum m_i = 1.
            let m = len;
            let mut a = [[0.0; CAP]; CAP];
            let mut rhs = [0.0; CAP];
            for r in 0..m {
                for c in 0..m {
                    a[r][c] = dot(&pts[s[r]], &pts[s[c]]);
                }
                a[r][m] = 1.0;
                a[m][r] = 1.0;
            }
            rhs[m] = 1.0;
            if !super::newton::solve(&mut a, &mut rhs, m + 1) {
                return x;
            }
            let mu = &rhs[..m];
            if mu.iter().all(|&v| v > 1e-15) {
                lam[..m].copy_from_slice(mu);
                x = combo(&s[..len], &lam[..len]);
                break;
            }
            len = wolfe_step(&mut s, &mut lam, &rhs, len);
            x = combo(&s[..len], &lam[..len]);
        }
    }
    x
}

/// Pieces [`refine_model`] models at once (more contacts fall back to [`refine`]).
pub(super) const MODEL_CAP: usize = 16;

/// The minimiser of `1/2 l' Q l + c' l` over the simplex (`l_i >= 0`, `sum l_i = 1`), `Q`
/// the Gram matrix of the first `k` gradients, by Wolfe's active-set method (as
/// [`min_norm_point`], with the linear term), warm-started from the support of `lam` (the
/// previous step's solution; all zero for none), the solution written back into `lam`. The
/// corral holds at most 7 points; a singular corral system ends the search where it is.
pub(super) fn simplex_qp(
    q: &[[Real; MODEL_CAP]; MODEL_CAP],
    k: usize,
    c: &[Real],
    lam: &mut [Real],
) {
    // Compiled for each small number of pieces (loops over them unrolled; the same operations).
    match k {
        3 => simplex_qp_body(q, 3, c, lam),
        4 => simplex_qp_body(q, 4, c, lam),
        5 => simplex_qp_body(q, 5, c, lam),
        6 => simplex_qp_body(q, 6, c, lam),
        7 => simplex_qp_body(q, 7, c, lam),
        8 => simplex_qp_body(q, 8, c, lam),
        _ => simplex_qp_body(q, k, c, lam),
    }
}

/// [`simplex_qp`]'s body, inlined into each of its sizes.
#[inline(always)]
pub(super) fn simplex_qp_body(
    q: &[[Real; MODEL_CAP]; MODEL_CAP],
    k: usize,
    c: &[Real],
    lam: &mut [Real],
) {
    const CAP: usize = 8;
    let mut s = [0usize; CAP];
    let mut w = [0.0; CAP];
    let mut len = 0;
    for i in 0..k {
        if lam[i] > 0.0 && len < CAP - 1 {
            s[len] = i;
            w[len] = lam[i];
            len += 1;
        }
    }
    if len == 0 {
        let first = (0..k)
            .min_by(|&a, &b| (0.5 * q[a][a] + c[a]).total_cmp(&(0.5 * q[b][b] + c[b])))
            .unwrap_or(0);
        s[0] = first;
        w[0] = 1.0;
        len = 1;
    }
    let total = 1.0 / w[..len].iter().sum::<Real>();
    w[..len].iter_mut().for_each(|v| *v *= total);
    for _ in 0..20 {
        // The affine minimiser over the corral, dropping points whose weight vanishes.
        for _ in 0..20 {
            let m = len;
            let Some(rhs) = affine_minimiser::<CAP>(q, &s[..m], c) else {
                break;
            };
            let mu = &rhs[..m];
            if mu.iter().all(|&v| v > 1e-15) {
                w[..m].copy_from_slice(mu);
                break;
            }
            len = wolfe_step(&mut s, &mut w, &rhs, len);
        }
        // The objective's gradient `Q w + c`, each entry once; a point below the corral's
        // value enters (the first of the smallest).
        let mut grad = [0.0; MODEL_CAP];
        for (j, gj) in grad.iter_mut().enumerate().take(k) {
            let mut acc = 0.0;
            for i in 0..len {
                acc += q[j][s[i]] * w[i];
            }
            *gj = acc + c[j];
        }
        let mut here = 0.0;
        for i in 0..len {
            here += w[i] * grad[s[i]];
        }
        let (mut j, mut gj) = (0, here);
        for (i, &g) in grad.iter().enumerate().take(k) {
            if i == 0 || g.total_cmp(&gj).is_lt() {
                (j, gj) = (i, g);
            }
        }
        if gj >= here - 1e-13 * (1.0 + here.abs()) || s[..len].contains(&j) || len + 1 >= CAP {
            break;
        }
        s[len] = j;
        w[len] = 0.0;
        len += 1;
    }
    lam[..k].iter_mut().for_each(|l| *l = 0.0);
    for i in 0..len {
        lam[s[i]] = w[i];
    }
}

/// The minimiser of `1/2 l' A l - b' l` subject to `sum l = 1`: `l = y + nu z` with
/// `A y = b`, `A z = 1` and `nu` from the sum, by a Cholesky factorisation of `A`; `None`
/// where `A` is not positive definite (a pivot at most `1e-10` of its largest diagonal entry)
/// or the sum of `z` vanishes.
pub(super) fn cholesky_minimiser<const M: usize>(
    a: &[[Real; M]; M],
    b: &[Real; M],
) -> Option<[Real; M]> {
    let mut l = [[0.0; M]; M];
    let mut inv = [0.0; M];
    let scale = (0..M).map(|r| a[r][r]).fold(0.0, Real::max);
    if scale.is_nan() || scale <= 0.0 {
        return None;
    }
    for j in 0..M {
        let mut d = a[j][j];
        for k in 0..j {
            d -= l[j][k] * l[j][k];
        }
        if d <= 1e-10 * scale {
            return None;
        }
        // The diagonal's reciprocals: one division a column (divisions were the
        // factorisation's latency).
        let r = 1.0 / d.sqrt();
        inv[j] = r;
        for i in j + 1..M {
            let mut v = a[i][j];
            for k in 0..j {
                v -= l[i][k] * l[j][k];
            }
            l[i][j] = v * r;
        }
    }
    // Forward then back substitution for both right-hand sides at once.
    let (mut y, mut z) = ([0.0; M], [0.0; M]);
    for i in 0..M {
        let (mut vy, mut vz) = (b[i], 1.0);
        for k in 0..i {
            vy -= l[i][k] * y[k];
            vz -= l[i][k] * z[k];
        }
        y[i] = vy * inv[i];
        z[i] = vz * inv[i];
    }
    for i in (0..M).rev() {
        let (mut vy, mut vz) = (y[i], z[i]);
        for k in i + 1..M {
            vy -= l[k][i] * y[k];
            vz -= l[k][i] * z[k];
        }
        y[i] = vy * inv[i];
        z[i] = vz * inv[i];
    }
    let (sy, sz): (Real, Real) = (y.iter().sum(), z.iter().sum());
    if sz.is_nan() || sz.abs() <= 1e-300 {
        return None;
    }
    let nu = (1.0 - sy) / sz;
    Some(std::array::from_fn(|i| y[i] + nu * z[i]))
}

/// The minimiser of `1/2 l' Q l + c' l` subject to `sum l = 1` over the corral `s` (no sign
/// constraint): `l = y + nu z` with `Q y = -c`, `Q z = 1` and `nu` from the sum, by a Cholesky
/// factorisation of the corral's Gram matrix ([`cholesky_minimiser`]); where that is singular (affinely dependent
/// gradients), the bordered system by Gaussian elimination. `None` where both are singular.
pub(super) fn affine_minimiser<const CAP: usize>(
    q: &[[Real; MODEL_CAP]; MODEL_CAP],
    s: &[usize],
    c: &[Real],
) -> Option<[Real; CAP]> {
    let m = s.len();
    // The corral's rows gathered, and factorised at their size (loops the compiler unrolls:
    // the indirect, variable-length loops were most of a model descent's time).
    fn at<const M: usize, const CAP: usize>(
        q: &[[Real; MODEL_CAP]; MODEL_CAP],
        s: &[usize],
        c: &[Real],
    ) -> Option<[Real; CAP]> {
        let a: [[Real; M]; M] = std::array::from_fn(|i| std::array::from_fn(|j| q[s[i]][s[j]]));
        let b: [Real; M] = std::array::from_fn(|i| -c[s[i]]);
        let l = cholesky_minimiser(&a, &b)?;
        let mut out = [0.0; CAP];
        out[..M].copy_from_slice(&l);
        Some(out)
    }
    let factored = match m {
        1 => at::<1, CAP>(q, s, c),
        2 => at::<2, CAP>(q, s, c),
        3 => at::<3, CAP>(q, s, c),
        4 => at::<4, CAP>(q, s, c),
        5 => at::<5, CAP>(q, s, c),
        6 => at::<6, CAP>(q, s, c),
        7 => at::<7, CAP>(q, s, c),
        _ => None,
    };
    if factored.is_some() {
        return factored;
    }
    // Singular (affinely dependent gradients): the bordered system.
    let mut a = [[0.0; CAP]; CAP];
    let mut rhs = [0.0; CAP];
    for r in 0..m {
        for cc in 0..m {
            a[r][cc] = q[s[r]][s[cc]];
        }
        a[r][m] = 1.0;
        a[m][r] = 1.0;
        rhs[r] = -c[s[r]];
    }
    rhs[m] = 1.0;
    super::newton::solve(&mut a, &mut rhs, m + 1).then_some(rhs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn min_norm_point_by_hand() {
        let p = |a: [f64; 2]| [a[0], a[1], 0.0, 0.0, 0.0, 0.0];
        let x = min_norm_point(&[p([1.0, 0.0]), p([0.0, 1.0])]);
        assert!(
            (x[0] - 0.5).abs() < 1e-12 && (x[1] - 0.5).abs() < 1e-12,
            "{x:?}"
        );
        let x = min_norm_point(&[p([1.0, 1.0]), p([2.0, -1.0]), p([3.0, 5.0])]);
        // Segment (1,1)-(2,-1): closest to the origin at t with (1+t, 1-2t).(1,-2) = 0 -> t = 0.2.
        assert!(
            (x[0] - 1.2).abs() < 1e-12 && (x[1] - 0.6).abs() < 1e-12,
            "{x:?}"
        );
        let x = min_norm_point(&[p([1.0, 0.0]), p([-1.0, 0.5]), p([0.0, -1.0])]);
        assert!(
            x[0].abs() < 1e-12 && x[1].abs() < 1e-12,
            "origin inside: {x:?}"
        );
    }

    /// `1/2 |l1 e1 + l2 e2|^2 + c . l` on the simplex: with `l2 = 1 - l1` the derivative is
    /// `2 l1 - 1 + c1 - c2`, zero at `l1 = (1 - c1 + c2) / 2`, clipped to [0, 1].
    #[test]
    fn simplex_qp_by_hand() {
        let g = [
            [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
        ];
        let mut q = [[0.0; MODEL_CAP]; MODEL_CAP];
        for i in 0..2 {
            for j in 0..2 {
                q[i][j] = dot(&g[i], &g[j]);
            }
        }
        for (c, want) in [([0.0, 0.0], 0.5), ([-0.5, 0.0], 0.75), ([-2.0, 0.0], 1.0)] {
            // Cold, and warm-started from the other vertex.
            for start in [[0.0, 0.0], [0.0, 1.0]] {
                let mut lam = start;
                simplex_qp(&q, 2, &c, &mut lam);
                assert!(
                    (lam[0] - want).abs() < 1e-12 && (lam[0] + lam[1] - 1.0).abs() < 1e-12,
                    "c {c:?} from {start:?}: {lam:?}"
                );
            }
        }
        // A third point whose linear term makes it the whole answer.
        let g3 = [g[0], g[1], [0.0, 0.0, 1.0, 0.0, 0.0, 0.0]];
        for i in 0..3 {
            for j in 0..3 {
                q[i][j] = dot(&g3[i], &g3[j]);
            }
        }
        let mut lam = [0.0; 3];
        simplex_qp(&q, 3, &[0.0, 0.0, -5.0], &mut lam);
        assert!((lam[2] - 1.0).abs() < 1e-12, "{lam:?}");
    }

    /// The affine minimiser by Cholesky, and where the Gram matrix is singular (one gradient
    /// twice another) by the bordered system: `|l1 + 2 l2|` is zero on `l1 + l2 = 1` at
    /// `(2, -1)`.
    #[test]
    fn affine_minimiser_by_hand() {
        let mut q = [[0.0; MODEL_CAP]; MODEL_CAP];
        (q[0][0], q[1][1]) = (1.0, 1.0);
        let l = affine_minimiser::<8>(&q, &[0, 1], &[-0.5, 0.0]).unwrap();
        assert!(
            (l[0] - 0.75).abs() < 1e-12 && (l[1] - 0.25).abs() < 1e-12,
            "{l:?}"
        );
        (q[0][0], q[0][1], q[1][0], q[1][1]) = (1.0, 2.0, 2.0, 4.0);
        let l = affine_minimiser::<8>(&q, &[0, 1], &[0.0, 0.0]).unwrap();
        assert!(
            (l[0] - 2.0).abs() < 1e-12 && (l[1] + 1.0).abs() < 1e-12,
            "{l:?}"
        );
        // Both singular: the same gradient twice.
        (q[0][0], q[0][1], q[1][0], q[1][1]) = (1.0, 1.0, 1.0, 1.0);
        assert!(affine_minimiser::<8>(&q, &[0, 1], &[0.0, 0.0]).is_none());
    }

    /// Corrals of every size the factorisation is specialised for (1 to 7 of 12 gradients in
    /// 6-D, so from 7 on the Gram matrix is singular and the bordered system answers): the
    /// minimiser sums to one and meets the optimality condition, every entry of `Q l + c`
    /// equal.
    #[test]
    fn affine_minimisers_of_every_corral_size_are_optimal() {
        let mut rnd = crate::quality::epsilon::testing::lcg(29);
        for trial in 0..200 {
            let g: Vec<V6> = (0..12)
                .map(|_| std::array::from_fn(|_| 2.0 * rnd() - 1.0))
                .collect();
            let mut q = [[0.0; MODEL_CAP]; MODEL_CAP];
            for i in 0..12 {
                for j in 0..12 {
                    q[i][j] = dot(&g[i], &g[j]);
                }
            }
            let c: Vec<Real> = (0..12).map(|_| rnd() - 0.5).collect();
            let m = 1 + trial % 7;
            let s: Vec<usize> = (0..m).map(|i| (5 * i + trial) % 12).collect();
            let l = affine_minimiser::<8>(&q, &s, &c).unwrap();
            assert!((l[..m].iter().sum::<Real>() - 1.0).abs() < 1e-9, "{trial}");
            let grad: Vec<Real> = (0..m)
                .map(|a| (0..m).map(|b| q[s[a]][s[b]] * l[b]).sum::<Real>() + c[s[a]])
                .collect();
            let spread = grad
                .iter()
                .fold(0.0, |x: Real, v| x.max((v - grad[0]).abs()));
            assert!(spread < 1e-8, "trial {trial}, size {m}: {grad:?}");
        }
    }
}
