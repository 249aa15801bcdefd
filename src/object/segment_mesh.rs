//! The exact distance between a segment (a capsule's core) and a triangle mesh: closed-form
//! segment-triangle distances (Ericson, "Real-Time Collision Detection", 2005, sections 5.1.5,
//! 5.1.9 and 5.3.6) visited best-first over the mesh's bounding-volume hierarchy (parry's),
//! pruned by the distance between a node's box and the segment's box.
//!
//! The closest pair of a segment and a triangle is at a crossing of the segment through the
//! triangle (distance 0), at an end of the segment against the triangle, or between the
//! segment and one of the triangle's edges; the minimum of those five candidates is exact.
//! Parry's generic query runs GJK on every triangle it visits, several times slower.
//!
//! ```
//! use graspswarm::math::Vec3;
//! use graspswarm::object::segment_mesh::segment_triangle;
//! let tri = [Vec3::zeros(), Vec3::x(), Vec3::y()];
//! // A segment above the triangle, parallel to it at height 0.5.
//! let (d, on_seg, on_tri) = segment_triangle(&Vec3::new(0.1, 0.1, 0.5), &Vec3::new(0.2, 0.1, 0.5), &tri);
//! assert!((d - 0.5).abs() < 1e-15 && (on_seg.z - 0.5).abs() < 1e-15 && on_tri.z.abs() < 1e-15);
//! ```

use crate::math::{from_glam, Real, Vec3};
use parry3d_f64::partitioning::BvhNode;
use parry3d_f64::shape::TriMesh;

/// The closest point of triangle `[a, b, c]` to `p` (Ericson 5.1.5, by Voronoi regions).
fn closest_point_triangle(p: &Vec3, [a, b, c]: &[Vec3; 3]) -> Vec3 {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(&ap), ac.dot(&ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return *a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(&bp), ac.dot(&bp));
    if d3 >= 0.0 && d4 <= d3 {
        return *b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(&cp), ac.dot(&cp));
    if d6 >= 0.0 && d5 <= d6 {
        return *c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    a + ab * (vb * denom) + ac * (vc * denom)
}

/// The closest points of segments `p1 q1` and `p2 q2` (Ericson 5.1.9).
fn closest_segment_segment(p1: &Vec3, q1: &Vec3, p2: &Vec3, q2: &Vec3) -> (Vec3, Vec3) {
    let (d1, d2, r) = (q1 - p1, q2 - p2, p1 - p2);
    let (a, e, f) = (d1.dot(&d1), d2.dot(&d2), d2.dot(&r));
    const EPS: Real = 1e-30;
    let (s, t) = if a <= EPS && e <= EPS {
        (0.0, 0.0)
    } else if a <= EPS {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(&r);
        if e <= EPS {
            ((-c / a).clamp(0.0, 1.0), 0.0)
        } else {
            let b = d1.dot(&d2);
            let denom = a * e - b * b;
            let mut s = if denom > 0.0 {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t = (b * s + f) / e;
            if t < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            }
            (s, t)
        }
    };
    (p1 + d1 * s, p2 + d2 * t)
}

/// Where segment `p q` crosses triangle `[a, b, c]` (its plane between the ends, the point
/// within the triangle), if it does.
fn crossing(p: &Vec3, q: &Vec3, [a, b, c]: &[Vec3; 3]) -> Option<Vec3> {
    let n = (b - a).cross(&(c - a));
    let (dp, dq) = (n.dot(&(p - a)), n.dot(&(q - a)));
    // Both ends on one side, or the segment parallel to the plane (then the ends and the
    // edges give the distance).
    let denom = dp - dq;
    if (dp > 0.0 && dq > 0.0) || (dp < 0.0 && dq < 0.0) || denom.abs() <= 0.0 {
        return None;
    }
    let x = p + (q - p) * (dp / denom);
    // Inside when x is on the inner side of all three edges.
    let inside = |u: &Vec3, v: &Vec3| (v - u).cross(&(x - u)).dot(&n) >= 0.0;
    (inside(a, b) && inside(b, c) && inside(c, a)).then_some(x)
}

/// The distance between segment `p q` and triangle `tri`, with the closest points (on the
/// segment, on the triangle); 0 where the segment crosses the triangle.
pub fn segment_triangle(p: &Vec3, q: &Vec3, tri: &[Vec3; 3]) -> (Real, Vec3, Vec3) {
    if let Some(x) = crossing(p, q, tri) {
        return (0.0, x, x);
    }
    let mut best = {
        let c = closest_point_triangle(p, tri);
        ((p - c).norm_squared(), *p, c)
    };
    let c = closest_point_triangle(q, tri);
    let d = (q - c).norm_squared();
    if d < best.0 {
        best = (d, *q, c);
    }
    for k in 0..3 {
        let (s, t) = closest_segment_segment(p, q, &tri[k], &tri[(k + 1) % 3]);
        let d = (s - t).norm_squared();
        if d < best.0 {
            best = (d, s, t);
        }
    }
    (best.0.sqrt(), best.1, best.2)
}

/// The closest points of segment `p q` and the mesh (both in the mesh's frame) when they are
/// at most `max_dist` apart: `(distance, on the segment, on the mesh)`; distance 0 where the
/// segment crosses the surface. `None` beyond `max_dist`.
pub fn segment_mesh(
    mesh: &TriMesh,
    p: &Vec3,
    q: &Vec3,
    max_dist: Real,
) -> Option<(Real, Vec3, Vec3)> {
    let (lo, hi) = (p.inf(q), p.sup(q));
    let box_gap = |node: &BvhNode, _: Real| {
        let (mins, maxs) = (from_glam(node.mins()), from_glam(node.maxs()));
        let gap = Vec3::from_fn(|i, _| (mins[i] - hi[i]).max(lo[i] - maxs[i]).max(0.0));
        gap.norm()
    };
    let leaf = |id: u32, _: Real| {
        let t = mesh.triangle(id);
        let tri = [from_glam(t.a), from_glam(t.b), from_glam(t.c)];
        Some(Leaf(segment_triangle(p, q, &tri)))
    };
    // `find_best` keeps leaves strictly below its bound: ask for a hair beyond `max_dist`.
    let bound = max_dist * (1.0 + 1e-12) + 1e-300;
    let (_, Leaf(best)) = mesh.bvh().find_best(bound, box_gap, leaf)?;
    (best.0 <= max_dist).then_some(best)
}

/// A triangle's distance and closest points, ranked by the distance.
struct Leaf((Real, Vec3, Vec3));

impl parry3d_f64::partitioning::BvhLeafCost for Leaf {
    fn cost(&self) -> Real {
        self.0 .0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against a dense sampling of both: the closed form is never above the sampled minimum,
    /// and within the sampling's resolution of it.
    #[test]
    fn segment_triangle_matches_brute_force() {
        let mut seed = 11u64;
        let mut rnd = move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let mut v = || Vec3::new(rnd(), rnd(), rnd());
        for _ in 0..300 {
            let tri = [v(), v(), v()];
            let (p, q) = (v(), v());
            let (d, s, t) = segment_triangle(&p, &q, &tri);
            assert!(((s - t).norm() - d).abs() < 1e-12);
            let n = 60;
            let mut brute = Real::INFINITY;
            for i in 0..=n {
                let x = p + (q - p) * (i as Real / n as Real);
                for j in 0..=n {
                    for k in 0..=(n - j) {
                        let (u, w) = (j as Real / n as Real, k as Real / n as Real);
                        let y = tri[0] + (tri[1] - tri[0]) * u + (tri[2] - tri[0]) * w;
                        brute = brute.min((x - y).norm());
                    }
                }
            }
            assert!(d <= brute + 1e-12, "{d} above the sampled {brute}");
            assert!(d >= brute - 0.1, "{d} far below the sampled {brute}");
        }
    }

    /// Random segments in and around the apple mesh: the distance and the pair's distance
    /// agree with parry's GJK query to 1e-12, and crossing (parry: intersecting) agrees.
    #[test]
    fn segment_mesh_agrees_with_parry_on_the_apple() {
        use crate::math::to_glam;
        use parry3d_f64::query::ClosestPoints;
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/objects/013_apple.stl");
        let o = crate::object::Object::from_mesh_file(path, 1.0).unwrap_or_else(|e| panic!("{e}"));
        let crate::object::Shape::Mesh(m) = o.shape() else {
            unreachable!()
        };
        let tm = m.trimesh();
        let aabb = tm.local_aabb();
        let (lo, hi) = (from_glam(aabb.mins), from_glam(aabb.maxs));
        let mut seed = 3u64;
        let mut rnd = move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut near, mut crossing) = (0, 0);
        for _ in 0..400 {
            let r = [rnd(), rnd(), rnd()];
            let p = Vec3::from_fn(|i, _| lo[i] - 0.02 + (hi[i] - lo[i] + 0.04) * r[i]);
            let q = p + Vec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5) * 0.06;
            let margin = 0.01;
            let ours = segment_mesh(tm, &p, &q, margin);
            let seg = parry3d_f64::shape::Segment::new(to_glam(&p), to_glam(&q));
            let id = parry3d_f64::math::Pose::IDENTITY;
            let theirs = parry3d_f64::query::closest_points(&id, &seg, &id, tm, margin)
                .unwrap_or_else(|e| panic!("{e:?}"));
            match (ours, theirs) {
                (Some((d, s, t)), ClosestPoints::WithinMargin(s2, t2)) => {
                    let d2 = (from_glam(s2) - from_glam(t2)).norm();
                    assert!((d - d2).abs() < 1e-12, "{d} vs parry {d2}");
                    assert!(((s - t).norm() - d).abs() < 1e-12);
                    near += 1;
                }
                (Some((d, ..)), ClosestPoints::Intersecting) => {
                    assert!(d < 1e-12, "parry intersecting, ours {d}");
                    crossing += 1;
                }
                (None, ClosestPoints::Disjoint) => {}
                (o, t) => panic!("ours {o:?}, parry {t:?}"),
            }
        }
        assert!(
            near > 50 && crossing > 50,
            "{near} near, {crossing} crossing"
        );
    }

    #[test]
    fn crossing_segments_are_at_distance_zero() {
        let tri = [Vec3::zeros(), Vec3::x(), Vec3::y()];
        let (d, s, _) =
            segment_triangle(&Vec3::new(0.2, 0.2, -1.0), &Vec3::new(0.2, 0.2, 1.0), &tri);
        assert_eq!(d.to_bits(), 0);
        assert!((s - Vec3::new(0.2, 0.2, 0.0)).norm() < 1e-15);
        // Beside the triangle: the edge x + y = 1 is closest.
        let (d, ..) = segment_triangle(&Vec3::new(1.0, 1.0, -1.0), &Vec3::new(1.0, 1.0, 1.0), &tri);
        assert!((d - 0.5f64.sqrt()).abs() < 1e-15);
    }
}
