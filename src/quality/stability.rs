//! The polygon stability index of Kim, Oh, Yi and Suh (2001), "Optimal grasping based on
//! non-dimensionalized performance indices", Proc. IEEE/RSJ IROS 2001, pp. 949-956, used as
//! fitness by Walha, Bezine and Alimi (2012, eq. 7).
//!
//! The contact points are projected onto their least-squares plane (through the centroid,
//! normal to the covariance's smallest-eigenvalue eigenvector; where that eigenvalue is not
//! single, a plane chosen from the points, so that the index is invariant under rigid
//! motions), ordered by angle around the centroid, and the internal angles `theta_i` (degrees) of that polygon are taken. With
//! `theta_bar = 180 (n - 2) / n` (the regular polygon's angle) and
//! `theta_max = (n - 2)(180 - theta_bar) + 2 theta_bar` (the sum for the most degenerate
//! polygon, all angles 180 but two of 0),
//!
//! `Q = sum_i |theta_i - theta_bar| / theta_max`,
//!
//! in [0, 1], 0 for a regular polygon (and any equiangular one, a rectangle included). An
//! ordering by angle around the centroid can be non-convex; its reflex angles may push the
//! sum past `theta_max`, and `Q` is then reported as 1. Fewer than 3 distinct points,
//! collinear points, or two points that project onto one (an octahedron's opposite vertices
//! on a plane through two others) are `NotApplicable`.
//!
//! ```
//! use graspswarm::math::Vec3;
//! use graspswarm::quality::stability::stability_index;
//! // A right isosceles triangle: angles 90, 45, 45 -> (30 + 15 + 15) / 240 = 0.25.
//! let q = stability_index(&[Vec3::zeros(), Vec3::x(), Vec3::y()]);
//! assert!((q.value.unwrap() - 0.25).abs() < 1e-12);
//! ```

use super::{Direction, GraspContext, MetricValue, QualityMetric, Status};
use crate::contact::Contact;
use crate::math::{Real, Vec3};

/// The stability metric (lower is better).
#[derive(Debug, Clone, Copy, Default)]
pub struct Stability;

impl QualityMetric for Stability {
    fn name(&self) -> &'static str {
        "stability"
    }
    fn direction(&self) -> Direction {
        Direction::Lower
    }
    fn evaluate(&self, contacts: &[Contact], _ctx: &GraspContext) -> MetricValue {
        const CAP: usize = 16;
        if contacts.len() <= CAP {
            let mut pts = [Vec3::zeros(); CAP];
            for (p, c) in pts.iter_mut().zip(contacts) {
                *p = c.point;
            }
            stability_index(&pts[..contacts.len()])
        } else {
            let pts: Vec<Vec3> = contacts.iter().map(|c| c.point).collect();
            stability_index(&pts)
        }
    }
}

/// A symmetric 3x3 matrix as `[xx, yy, zz, xy, xz, yz]`.
type Sym3 = [Real; 6];

/// Eigenvalues of a symmetric positive semi-definite 3x3 matrix, descending. The smallest,
/// the one the plane fit needs, by Halley's method on the characteristic polynomial from 0
/// (left of its smallest root the polynomial is positive, decreasing and convex, and the
/// iterates rise onto the root, cubically for a simple root); the other two from the
/// remaining quadratic. The closed trigonometric form is the fallback for a (near) double
/// smallest root, where the iteration is slow.
fn sym_eigenvalues(a: &Sym3) -> [Real; 3] {
    let [xx, yy, zz, xy, xz, yz] = *a;
    let tr = xx + yy + zz;
    let c2 = xx * yy + xx * zz + yy * zz - xy * xy - xz * xz - yz * yz;
    let det = xx * (yy * zz - yz * yz) - xy * (xy * zz - yz * xz) + xz * (xy * yz - yy * xz);
    // g(l) = det(A - l I) = -l^3 + tr l^2 - c2 l + det.
    let mut l: Real = 0.0;
    let mut converged = false;
    let mut prev = Real::INFINITY;
    for _ in 0..12 {
        let g = ((tr - l) * l - c2) * l + det;
        let dg = (2.0 * tr - 3.0 * l) * l - c2;
        let ddg = 2.0 * tr - 6.0 * l;
        if dg >= 0.0 || dg.is_nan() || g < 0.0 {
            // Not left of the smallest root (rounding near a multiple root): use the closed form.
            break;
        }
        // Halley's step (cubic convergence); left of the smallest root of a real-rooted
        // polynomial it does not overshoot (checked by the sign of g at the next iterate).
        let step = 2.0 * g * dg / (2.0 * dg * dg - g * ddg);
        l -= step;
        // Converged once the step is small and shrinking superlinearly (a simple root: the
        // next step would be below 1e-18 tr); near a double root it shrinks only linearly.
        if step.abs() <= 1e-6 * tr && step.abs() <= 1e-3 * prev {
            converged = true;
            break;
        }
        prev = step.abs();
    }
    if converged {
        // e1 + e2 = tr - l, e1 e2 = c2 - l (e1 + e2).
        let s = tr - l;
        let p = (c2 - l * s).max(0.0);
        let d = (s * s - 4.0 * p).max(0.0).sqrt();
        let e1 = 0.5 * (s + d);
        let e2 = if e1 > 0.0 { p / e1 } else { 0.0 };
        return [e1, e2.max(l), l];
    }
    sym_eigenvalues_trig(a)
}

/// The closed trigonometric form of a symmetric 3x3 matrix's eigenvalues, descending.
fn sym_eigenvalues_trig(a: &Sym3) -> [Real; 3] {
    let [xx, yy, zz, xy, xz, yz] = *a;
    let p1 = xy * xy + xz * xz + yz * yz;
    let q = (xx + yy + zz) / 3.0;
    if p1 == 0.0 {
        let mut e = [xx, yy, zz];
        e.sort_by(|x, y| y.total_cmp(x));
        return e;
    }
    let (dx, dy, dz) = (xx - q, yy - q, zz - q);
    let p2 = dx * dx + dy * dy + dz * dz + 2.0 * p1;
    let p = (p2 / 6.0).sqrt();
    // det((A - q I) / p) / 2.
    let det = dx * (dy * dz - yz * yz) - xy * (xy * dz - yz * xz) + xz * (xy * yz - dy * xz);
    let r = (det / (2.0 * p * p * p)).clamp(-1.0, 1.0);
    let phi = r.acos() / 3.0;
    let e1 = q + 2.0 * p * phi.cos();
    let e3 = q + 2.0 * p * (phi + 2.0 * std::f64::consts::PI / 3.0).cos();
    [e1, 3.0 * q - e1 - e3, e3]
}

/// Unit eigenvector of a symmetric matrix for eigenvalue `l` (best cross product of rows).
fn sym_eigenvector(a: &Sym3, l: Real) -> Option<Vec3> {
    let [xx, yy, zz, xy, xz, yz] = *a;
    let r0 = Vec3::new(xx - l, xy, xz);
    let r1 = Vec3::new(xy, yy - l, yz);
    let r2 = Vec3::new(xz, yz, zz - l);
    let (c0, c1, c2) = (r0.cross(&r1), r0.cross(&r2), r1.cross(&r2));
    let (n0, n1, n2) = (c0.norm_squared(), c1.norm_squared(), c2.norm_squared());
    let (best, nb) = if n0 >= n1 && n0 >= n2 {
        (c0, n0)
    } else if n1 >= n2 {
        (c1, n1)
    } else {
        (c2, n2)
    };
    (nb > 1e-300).then(|| best / nb.sqrt())
}

/// A monotone stand-in for `atan2(y, x)` in [0, 4) (the "diamond angle"): orders points by
/// angle without a transcendental call.
#[inline]
fn diamond_angle(x: Real, y: Real) -> Real {
    let s = x.abs() + y.abs();
    if s == 0.0 {
        return 0.0;
    }
    if y >= 0.0 {
        if x >= 0.0 {
            y / s
        } else {
            1.0 - x / s
        }
    } else if x < 0.0 {
        2.0 - y / s
    } else {
        3.0 + x / s
    }
}

/// [`stability_index`]'s plane normal where the covariance has no single smallest
/// eigenvalue (see there); `x` only for points all at the centroid, which the caller refuses
/// before.
fn fallback_normal(points: &[Vec3], c: &Vec3, cov: &Sym3, ev: &[Real; 3]) -> Vec3 {
    let scale = ev[0];
    let offsets = points.iter().map(|p| p - c);
    let first_off = |axis: &Vec3| {
        (offsets.clone())
            .map(|d| axis.cross(&d))
            .find(|n| n.norm_squared() > 1e-18 * scale)
    };
    let principal = (ev[0] - ev[1] > 1e-6 * ev[0])
        .then(|| sym_eigenvector(cov, ev[0]))
        .flatten();
    let normal = principal.and_then(|u1| first_off(&u1)).or_else(|| {
        let mut pairs = offsets
            .clone()
            .enumerate()
            .flat_map(|(i, a)| offsets.clone().skip(i + 1).map(move |b| a.cross(&b)));
        pairs.find(|n| n.norm_squared() > 1e-18 * scale * scale.max(1e-300))
    });
    normal.map_or_else(Vec3::x, |n| n.normalize())
}

/// The stability index of a set of contact points.
pub fn stability_index(points: &[Vec3]) -> MetricValue {
    let n = points.len();
    if n < 3 {
        return MetricValue::none(Status::NotApplicable);
    }
    let c = points.iter().sum::<Vec3>() / n as Real;
    let mut cov: Sym3 = [0.0; 6];
    for p in points {
        let (x, y, z) = (p.x - c.x, p.y - c.y, p.z - c.z);
        cov[0] += x * x;
        cov[1] += y * y;
        cov[2] += z * z;
        cov[3] += x * y;
        cov[4] += x * z;
        cov[5] += y * z;
    }
    let ev = sym_eigenvalues(&cov);
    if ev[0].is_nan() || ev[0] <= 0.0 || ev[1] <= 1e-12 * ev[0] {
        return MetricValue::none(Status::NotApplicable);
    }
    // The plane normal. When the two smallest eigenvalues coincide no plane fits best: the
    // plane through the principal direction and the first point off it (or, when all three
    // coincide, through the centroid and the first two points not in line with it), chosen
    // from the points themselves so that the index is invariant under rigid motions.
    let fitted = sym_eigenvector(&cov, ev[2]).filter(|_| (ev[1] - ev[2]) > 1e-6 * ev[0]);
    let normal = match fitted {
        // (Within 1e-6 the eigenvector is not to be trusted: the closed form that computes a
        // near-double root carries errors of some 1e-8 of the largest eigenvalue.)
        Some(v) => v,
        None => fallback_normal(points, &c, &cov, &ev),
    };
    // An in-plane basis: the first point's offset from the centroid (projected), and the
    // normal crossed with it (the index is invariant under rigid motions of the points).
    let u = {
        let d = points[0] - c;
        let t = d - normal * d.dot(&normal);
        let l = t.norm();
        if l > 1e-12 * ev[0].sqrt() {
            t / l
        } else {
            super::tangents(&normal).0
        }
    };
    let v = normal.cross(&u);
    const CAP: usize = 16;
    let mut buf = [(0.0, 0.0, 0.0); CAP];
    let mut heap = Vec::new();
    let xy: &mut [(Real, Real, Real)] = if n <= CAP {
        &mut buf[..n]
    } else {
        heap.resize(n, (0.0, 0.0, 0.0));
        &mut heap
    };
    for (o, p) in xy.iter_mut().zip(points) {
        let d = p - c;
        let (x, y) = (d.dot(&u), d.dot(&v));
        *o = (diamond_angle(x, y), x, y);
    }
    // Two points that project onto one (in the plane, within 1e-9 of the spread) make no
    // polygon, whichever order the angles give them: possible on a plane chosen from the
    // points (the octahedron's opposite vertices), checked there.
    let near2 = 1e-18 * ev[0];
    for (i, a) in xy.iter().enumerate().filter(|_| fitted.is_none()) {
        for b in &xy[i + 1..] {
            let (dx, dy) = (a.1 - b.1, a.2 - b.2);
            if dx * dx + dy * dy <= near2 {
                return MetricValue::none(Status::NotApplicable);
            }
        }
    }
    xy.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
    let min_edge2 = 1e-24 * ev[0];
    let bar = 180.0 * (n - 2) as Real / n as Real;
    let max = (n - 2) as Real * (180.0 - bar) + 2.0 * bar;
    // The polygon is star-shaped around the centroid (ordered by angle about it), so it is
    // simple and its internal angles sum to `n theta_bar`: the deviations above theta_bar
    // equal those below, and `sum |theta_i - theta_bar|` is twice the sum over the smaller
    // side. `theta_i > theta_bar` exactly when the turn `pi - theta_i` is below the regular
    // polygon's turn `alpha = 360 / n`, a sign test; only the smaller side's angles are
    // computed (two `atan2` calls for five contacts instead of five).
    let (sin_a, cos_a) = regular_turn(n);
    let mut turns = [(0.0, 0.0, false); CAP];
    let mut tbuf = Vec::new();
    let turns: &mut [(Real, Real, bool)] = if n <= CAP {
        &mut turns[..n]
    } else {
        tbuf.resize(n, (0.0, 0.0, false));
        &mut tbuf
    };
    let mut above = 0;
    // Edge i runs from vertex i - 1 to vertex i.
    let mut e_prev = (xy[0].1 - xy[n - 1].1, xy[0].2 - xy[n - 1].2);
    let mut short = false;
    for i in 0..n {
        let next = xy[if i + 1 == n { 0 } else { i + 1 }];
        let e1 = e_prev;
        let e2 = (next.1 - xy[i].1, next.2 - xy[i].2);
        short |= e2.0 * e2.0 + e2.1 * e2.1 <= min_edge2;
        let cross = e1.0 * e2.1 - e1.1 * e2.0;
        let dot = e1.0 * e2.0 + e1.1 * e2.1;
        // turn < alpha: always for a negative turn; else sin(alpha - turn) > 0 (alpha - turn
        // lies in (-pi, pi) since 0 <= turn <= pi and alpha <= 2 pi / 3).
        let is_above = (cross < 0.0) | (sin_a * dot - cos_a * cross > 0.0);
        above += usize::from(is_above);
        turns[i] = (cross, dot, is_above);
        e_prev = e2;
    }
    if short {
        return MetricValue::none(Status::NotApplicable);
    }
    let alpha = 360.0 / n as Real;
    let take_above = 2 * above <= n;
    let mut side = 0.0;
    for &(cross, dot, is_above) in turns.iter() {
        if is_above == take_above {
            let turn = crate::math::atan2(cross, dot).to_degrees();
            side += if is_above { alpha - turn } else { turn - alpha };
        }
    }
    MetricValue::ok((2.0 * side.max(0.0) / max).min(1.0))
}

/// `sin` and `cos` of the regular n-gon's turn `2 pi / n` (a table up to 16 points).
fn regular_turn(n: usize) -> (Real, Real) {
    static TABLE: std::sync::OnceLock<[(Real, Real); 17]> = std::sync::OnceLock::new();
    let t = TABLE.get_or_init(|| {
        std::array::from_fn(|k| (std::f64::consts::TAU / k.max(1) as Real).sin_cos())
    });
    t.get(n)
        .copied()
        .unwrap_or_else(|| (std::f64::consts::TAU / n as Real).sin_cos())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{rpy, Iso3, Point3};
    use proptest::prelude::*;

    /// 1,000 random rigid motions of point sets of 3 to 6 points: random ones in space,
    /// random planar ones, and sets with no single best-fit plane (the regular tetrahedron and
    /// octahedron, isotropic; an axis with a ring across it, whose two smallest covariance
    /// eigenvalues coincide). The index moves by less than 1e-9.
    #[test]
    fn invariant_under_rigid_motions() {
        use rand::{RngExt, SeedableRng};
        let mut rng = crate::math::SwarmRng::seed_from_u64(17);
        let s = 0.03;
        let mut sets: Vec<Vec<Vec3>> = vec![
            vec![
                Vec3::new(1.0, 1.0, 1.0) * s,
                Vec3::new(1.0, -1.0, -1.0) * s,
                Vec3::new(-1.0, 1.0, -1.0) * s,
                Vec3::new(-1.0, -1.0, 1.0) * s,
            ],
            [
                Vec3::x(),
                -Vec3::x(),
                Vec3::y(),
                -Vec3::y(),
                Vec3::z(),
                -Vec3::z(),
            ]
            .map(|v| v * s)
            .to_vec(),
            [
                Vec3::new(2.0, 0.0, 0.0),
                Vec3::new(-2.0, 0.0, 0.0),
                Vec3::new(0.0, 1.0, 0.0),
                Vec3::new(0.0, -1.0, 0.0),
                Vec3::new(0.0, 0.0, 1.0),
                Vec3::new(0.0, 0.0, -1.0),
            ]
            .map(|v| v * s)
            .to_vec(),
        ];
        for k in 3..=6 {
            for planar in [false, true] {
                for _ in 0..3 {
                    let mut v = || Vec3::new(rng.random(), rng.random(), rng.random());
                    sets.push(
                        (0..k)
                            .map(|_| {
                                let p = v() - Vec3::repeat(0.5);
                                Vec3::new(p.x, p.y, if planar { 0.0 } else { p.z }) * s
                            })
                            .collect(),
                    );
                }
            }
        }
        let mut checked = 0;
        for (i, set) in sets.iter().enumerate() {
            let q0 = stability_index(set).value;
            for _ in 0..(1000 / sets.len() + 1) {
                let iso = Iso3::from_parts(
                    nalgebra::Translation3::new(rng.random(), rng.random(), rng.random()),
                    rpy(
                        6.0 * rng.random::<Real>(),
                        3.0 * rng.random::<Real>(),
                        6.0 * rng.random::<Real>(),
                    ),
                );
                let moved: Vec<Vec3> = (set.iter())
                    .map(|p| (iso * Point3::from(*p)).coords)
                    .collect();
                let q = stability_index(&moved).value;
                match (q0, q) {
                    (Some(a), Some(b)) => assert!((a - b).abs() < 1e-9, "set {i}: {a} vs {b}"),
                    (a, b) => assert_eq!(a.is_some(), b.is_some(), "set {i}"),
                }
                checked += 1;
            }
        }
        assert!(checked >= 1000);
    }

    fn polygon(n: usize, r: Real) -> Vec<Vec3> {
        (0..n)
            .map(|i| {
                let a = i as Real * 2.0 * std::f64::consts::PI / n as Real;
                Vec3::new(r * a.cos(), r * a.sin(), 0.0)
            })
            .collect()
    }

    #[test]
    fn eigenvalues_by_halley_match_the_closed_form() {
        // diag(3, 2, 1) rotated; a planar set (smallest 0); a double smallest root; random.
        let r = rpy(0.3, -0.7, 1.1).to_rotation_matrix().into_inner();
        let d = nalgebra::Matrix3::from_diagonal(&Vec3::new(3.0, 2.0, 1.0));
        let m = r * d * r.transpose();
        let sym = |m: &nalgebra::Matrix3<Real>| {
            [
                m[(0, 0)],
                m[(1, 1)],
                m[(2, 2)],
                m[(0, 1)],
                m[(0, 2)],
                m[(1, 2)],
            ]
        };
        let cases = [
            sym(&m),
            [2.0, 1.0, 0.0, 0.5, 0.0, 0.0],
            sym(&(r * nalgebra::Matrix3::from_diagonal(&Vec3::new(5.0, 1.0, 1.0)) * r.transpose())),
            [4.0, 3.0, 2.0, 0.1, -0.4, 0.7],
        ];
        for a in cases {
            let (e, t) = (sym_eigenvalues(&a), sym_eigenvalues_trig(&a));
            for k in 0..3 {
                assert!((e[k] - t[k]).abs() < 1e-12 * t[0], "{a:?}: {e:?} vs {t:?}");
            }
        }
        let e = sym_eigenvalues(&sym(&m));
        assert!(
            (e[0] - 3.0).abs() < 1e-12 && (e[1] - 2.0).abs() < 1e-12 && (e[2] - 1.0).abs() < 1e-12
        );
    }

    #[test]
    fn diamond_angle_orders_like_atan2() {
        let mut prev = -1.0;
        for i in 0..3600 {
            let a = i as Real / 3600.0 * std::f64::consts::TAU;
            let d = diamond_angle(a.cos(), a.sin());
            assert!(d > prev, "{i}");
            prev = d;
        }
    }

    #[test]
    fn regular_polygons_score_zero() {
        for n in 3..9 {
            let q = stability_index(&polygon(n, 0.03));
            assert!(q.value.unwrap().abs() < 1e-12, "{n}: {q:?}");
        }
        // Rectangles are equiangular: 0 too.
        let rect = [
            Vec3::zeros(),
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(2.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ];
        assert!(stability_index(&rect).value.unwrap().abs() < 1e-12);
    }

    #[test]
    fn hand_computed_values() {
        // A 30-60-90 triangle: |90-60| + |60-60| + |30-60| = 60; / 240.
        let t = [
            Vec3::zeros(),
            Vec3::new(3f64.sqrt(), 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ];
        assert!((stability_index(&t).value.unwrap() - 0.25).abs() < 1e-12);
        // A near-degenerate triangle (angles ~0, ~0, ~180) scores ~1.
        let flat = [
            Vec3::zeros(),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.5, 1e-4, 0.0),
        ];
        assert!(stability_index(&flat).value.unwrap() > 0.999);
        // A square with a corner pulled in: angles 90, 90 (opposite), ... computed: the kite
        // (0,0), (1,0), (1,1)... use the 1x1 square with vertex (1,1) moved to (0.5,0.5)? That
        // orders non-convexly; instead a trapezoid with angles 60, 120, 120, 60:
        // |60-90|*2 + |120-90|*2 = 120; theta_max = 2*90 + 180 = 360 -> 1/3.
        let s = 3f64.sqrt() / 2.0;
        let trap = [
            Vec3::zeros(),
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(1.5, s, 0.0),
            Vec3::new(0.5, s, 0.0),
        ];
        assert!((stability_index(&trap).value.unwrap() - 1.0 / 3.0).abs() < 1e-12);
    }

    #[test]
    fn too_few_collinear_or_coincident_are_not_applicable() {
        assert_eq!(
            stability_index(&[Vec3::zeros(), Vec3::x()]).status,
            Status::NotApplicable
        );
        let line = [Vec3::zeros(), Vec3::x(), Vec3::x() * 2.0, Vec3::x() * 3.0];
        assert_eq!(stability_index(&line).status, Status::NotApplicable);
        let same = [Vec3::zeros(), Vec3::x(), Vec3::y(), Vec3::y()];
        assert_eq!(stability_index(&same).status, Status::NotApplicable);
    }

    #[test]
    fn points_off_a_plane_use_the_least_squares_plane() {
        // A square lifted alternately up and down by 1e-3 still projects to a square.
        let mut sq = polygon(4, 0.03);
        for (i, p) in sq.iter_mut().enumerate() {
            p.z = if i % 2 == 0 { 1e-3 } else { -1e-3 };
        }
        assert!(stability_index(&sq).value.unwrap() < 1e-9);
    }

    proptest! {
        #[test]
        fn invariant_under_rigid_motion_permutation_and_scale(
            pts in proptest::collection::vec((-1.0f64..1.0, -1.0f64..1.0), 3..7),
            r in -3.0f64..3.0, p in -1.5f64..1.5, y in -3.0f64..3.0, s in 0.01f64..10.0, shift in 0usize..7) {
            let base: Vec<Vec3> = pts.iter().map(|(x, y)| Vec3::new(*x, *y, 0.0)).collect();
            let q0 = stability_index(&base);
            let iso = Iso3::from_parts(nalgebra::Translation3::new(0.3, -2.0, 1.0), rpy(r, p, y));
            let mut moved: Vec<Vec3> = base.iter().map(|v| iso.transform_point(&Point3::from(*v * s)).coords).collect();
            let len = moved.len();
            moved.rotate_left(shift % len);
            let q1 = stability_index(&moved);
            prop_assert_eq!(q0.status, q1.status);
            if let (Some(a), Some(b)) = (q0.value, q1.value) {
                prop_assert!((a - b).abs() < 1e-9, "{a} vs {b}");
                prop_assert!((0.0..=1.0).contains(&a));
            }
        }
    }
}
