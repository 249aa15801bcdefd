//! The clearance between a hand's link geometry and an object: the signed gap between a
//! sphere, capsule or box placed in the world and the object's surface, with the closest
//! points and the surface normal there ([`Object::clearance`]), and the cheap bounds that
//! let detection skip far geometry without it ([`Object::gap_exceeds`], [`Object::probe`]).
//!
//! These are methods of [`Object`] defined here, where both the hand's geometry and the
//! object are known (the object knows nothing of hands).
//!
//! **Method.** A sphere's clearance is the surface query of its centre less its radius. A
//! capsule's is the minimum over its axis of the surface distance less its radius: exact for
//! the sphere (the axis point nearest the centre), and for convex primitives the minimum of a
//! convex function of the axis parameter ([`convex_min`]: a regula falsi on its slope); a
//! mesh's comes from the exact segment-triangle distances of `object::segment_mesh`. A box
//! against the sphere is closed-form ([`box_ball`]), otherwise parry's contact query. For a
//! mesh, geometry that its distance grid puts beyond `max_gap` is reported at the grid's
//! bound, never queried exactly. Frames: geometry is given in its link's frame, `link` maps
//! the link frame to the world, every point returned is in the world.
//!
//! ```
//! use graspswarm::hand::Geometry;
//! use graspswarm::math::{Iso3, Vec3};
//! use graspswarm::object::Object;
//! let sphere = Object::builtin("sphere").unwrap(); // radius 2.5 cm at the origin
//! let ball = Geometry::Sphere { center: Vec3::zeros(), radius: 0.01 };
//! let c = sphere.clearance(&ball, &Iso3::translation(0.05, 0.0, 0.0), 1.0);
//! assert!((c.gap - 0.015).abs() < 1e-12); // 5 cm - 2.5 cm - 1 cm
//! assert!((c.normal - Vec3::x()).norm() < 1e-12);
//! ```

use crate::hand::{Geometry, Probe};
use crate::math::{from_glam, iso_to_pose, segment_param, segment_point_distance, to_glam};
use crate::math::{Iso3, Point3, Real, Vec3};
use crate::object::{Object, Shape};
use nalgebra as na;

/// The margin (m) of the bounding-sphere tests ([`Object::gap_exceeds`], [`Object::probe`]),
/// far above the rounding of either frame.
const MARGIN: Real = 1e-12;

/// The clearance between a piece of link geometry and the object.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clearance {
    /// Signed gap (m): negative when the geometry penetrates. When larger than the
    /// `max_gap` asked for, only a lower bound.
    pub gap: Real,
    /// Point of the geometry closest to (or deepest in) the object (world).
    pub on_geometry: Vec3,
    /// Closest object surface point (world).
    pub on_object: Vec3,
    /// Outward object normal there (world).
    pub normal: Vec3,
}

impl Object {
    /// Whether a cheap bound puts link geometry placed at `link` more than `max_gap` from the
    /// object, when [`Object::clearance`] would report a gap above `max_gap` too: the
    /// bounding sphere's, computed in the link's frame (the object's centre moved there once,
    /// no geometry moved out) with a margin of 1e-12 m over the rounding of either frame, and
    /// for a mesh its distance grid's ([`crate::object::grid::DistanceGrid`], which `clearance` reports as
    /// the gap there). So a caller that skips geometry beyond `max_gap` skips exactly what it
    /// would skip after [`Object::clearance`] and no more. Boxes always answer `false`.
    pub fn gap_exceeds(&self, g: &Geometry, link: &Iso3, max_gap: Real) -> bool {
        let c = link
            .inverse_transform_point(&Point3::from(self.center_of_mass()))
            .coords;
        let d = match g {
            Geometry::Sphere { center, radius } => (center - c).norm() - radius,
            Geometry::Capsule { a, b, radius } => segment_point_distance(a, b, &c).0 - radius,
            Geometry::Box { .. } => return false,
        };
        if d - self.torque_scale() > max_gap + MARGIN {
            return true;
        }
        // A mesh's distance grid bounds far tighter than its bounding sphere.
        self.grid_exceeds(g, link, max_gap)
    }

    /// [`Object::gap_exceeds`] without its bounding-sphere test, for geometry already known
    /// to be within the object's bounding sphere: true only for a mesh whose distance grid
    /// puts the geometry more than `max_gap` from the surface.
    #[inline]
    pub fn grid_exceeds(&self, g: &Geometry, link: &Iso3, max_gap: Real) -> bool {
        // Only meshes have a grid (tested here, inlined: primitives make no call).
        matches!(self.shape(), Shape::Mesh(_))
            && self.mesh_bound(g, link).is_some_and(|b| b > max_gap)
    }

    /// The ball beyond which link geometry is more than `max_gap` from the object by its
    /// bounding sphere, as [`Object::gap_exceeds`] tests it (the same margin of 1e-12 m):
    /// centred at the centre of mass, of radius the torque scale plus `max_gap` plus the
    /// margin. `None` when that is negative (every geometry would be beyond).
    pub(crate) fn probe(&self, max_gap: Real) -> Option<Probe> {
        Probe::new(
            self.center_of_mass(),
            self.torque_scale() + max_gap + MARGIN,
        )
    }

    /// For a mesh, a lower bound of the signed gap between link geometry (not boxes) placed
    /// at `link` and the surface, from the distance grid.
    fn mesh_bound(&self, g: &Geometry, link: &Iso3) -> Option<Real> {
        let Shape::Mesh(m) = &self.shape() else {
            return None;
        };
        let local = |v: &Vec3| self.to_local(&link.transform_point(&Point3::from(*v)).coords);
        match g {
            Geometry::Sphere { center, radius } => {
                Some(m.grid().point_bound(&local(center)) - radius)
            }
            Geometry::Capsule { a, b, radius } => {
                Some(m.grid().segment_bound(&local(a), &local(b)) - radius)
            }
            Geometry::Box { .. } => None,
        }
    }

    /// Clearance between link geometry placed at `link` (world from link) and the object.
    /// Exact when the gap is at most `max_gap`; beyond, `gap` is a lower bound (from the
    /// bounding spheres, for convex shapes the tangents of the distance along a capsule's
    /// axis, for meshes the distance grid), which is all conservative advancement needs.
    pub fn clearance(&self, g: &Geometry, link: &Iso3, max_gap: Real) -> Clearance {
        let com = self.center_of_mass();
        let tp = |v: &Vec3| link.transform_point(&Point3::from(*v)).coords;
        match g {
            Geometry::Sphere { center, radius } => self.ball_clearance(&tp(center), *radius),
            Geometry::Capsule { a, b, radius } => {
                let (a, b) = (tp(a), tp(b));
                if let Shape::Sphere { radius: big } = self.shape() {
                    return self.capsule_ball_clearance(&a, &b, *radius, *big, max_gap);
                }
                // Bounding-sphere lower bound.
                let (seg_d, _) = segment_point_distance(&a, &b, &com);
                let bound = seg_d - self.torque_scale() - radius;
                if bound > max_gap {
                    return far(bound, &a, &com);
                }
                match &self.shape() {
                    s if s.is_convex() => {
                        let ab = b - a;
                        let m = convex_min(
                            |t| {
                                let s = self.query(&(a + ab * t));
                                (s.distance, s.normal.dot(&ab), s)
                            },
                            max_gap + radius,
                        );
                        let c = a + ab * m.t;
                        Clearance {
                            gap: m.value.max(bound + radius) - radius,
                            on_geometry: c - m.at.normal * *radius,
                            on_object: m.at.point,
                            normal: m.at.normal,
                        }
                    }
                    _ => match self.mesh_bound(g, link) {
                        Some(gap) if gap > max_gap => far(gap, &a, &com),
                        _ => self.parry_clearance(g, link, max_gap, &a, &b),
                    },
                }
            }
            Geometry::Box { pose, half_extents } => {
                let c = link * pose;
                let bound =
                    (c.translation.vector - com).norm() - self.torque_scale() - half_extents.norm();
                if bound > max_gap {
                    return far(bound, &c.translation.vector, &com);
                }
                if let Shape::Sphere { radius } = self.shape() {
                    return box_ball(&c, half_extents, &com, *radius);
                }
                self.parry_clearance(g, link, max_gap, &Vec3::zeros(), &Vec3::zeros())
            }
        }
    }

    /// Whether the world point `p` is inside (signed distance below 0): for a mesh its
    /// distance grid decides where its bounds leave no doubt, the exact query elsewhere.
    fn inside(&self, p: &Vec3) -> bool {
        if let Shape::Mesh(m) = &self.shape() {
            let (local, grid) = (self.to_local(p), m.grid());
            if grid.point_bound(&local) > 0.0 {
                return false;
            }
            if grid.point_upper_bound(&local) < 0.0 {
                return true;
            }
        }
        self.query(p).distance < 0.0
    }

    /// A capsule (axis `a`-`b`, world) on this sphere (radius `big`, which is its torque
    /// scale; its centre the centre of mass): the general path's numbers with one distance
    /// where it takes two (the bounding-sphere bound and the query's gap of the closest axis
    /// point are the same operations on the same values here).
    #[inline]
    fn capsule_ball_clearance(
        &self,
        a: &Vec3,
        b: &Vec3,
        radius: Real,
        big: Real,
        max_gap: Real,
    ) -> Clearance {
        let com = self.center_of_mass();
        let ab = b - a;
        let t = segment_param(a, &ab, &com);
        // `segment_point_distance`'s closest point, which `ball_clearance` would query.
        let c = a + ab * t;
        let d = c - com;
        let l = d.norm();
        let gap = (l - big) - radius;
        if gap > max_gap {
            return far(gap, a, &com);
        }
        let n = if l > 1e-300 {
            d / l
        } else {
            self.rot() * Vec3::z()
        };
        Clearance {
            gap,
            on_geometry: c - n * radius,
            on_object: n * big + com,
            normal: n,
        }
    }

    /// Clearance of a ball of `radius` centred at `c` (world): exact for every shape.
    fn ball_clearance(&self, c: &Vec3, radius: Real) -> Clearance {
        let s = self.query(c);
        Clearance {
            gap: s.distance - radius,
            on_geometry: c - s.normal * radius,
            on_object: s.point,
            normal: s.normal,
        }
    }

    fn parry_clearance(
        &self,
        g: &Geometry,
        link: &Iso3,
        max_gap: Real,
        a: &Vec3,
        b: &Vec3,
    ) -> Clearance {
        use parry3d_f64::shape as ps;
        // The geometry as a core shape swept by a radius: a segment for capsules (parry's
        // per-triangle capsule contact is two orders of magnitude slower than this).
        let (pose, radius) = match g {
            Geometry::Capsule { radius, .. } => (Iso3::identity(), *radius),
            Geometry::Sphere { center, .. } => (link * na::Translation3::from(*center), 0.0),
            Geometry::Box { pose, .. } => (link * pose, 0.0),
        };
        // Made only for parry's queries (a capsule on a mesh needs none).
        let core = || -> Box<dyn ps::Shape> {
            match g {
                Geometry::Capsule { .. } => Box::new(ps::Segment::new(to_glam(a), to_glam(b))),
                Geometry::Sphere { radius, .. } => Box::new(ps::Ball::new(*radius)),
                Geometry::Box { half_extents, .. } => {
                    Box::new(ps::Cuboid::new(to_glam(half_extents)))
                }
            }
        };
        // The object's parry frame (its mesh's or shape's), world from local.
        let world = self.pose() * self.parry_local();
        let obj_pose = iso_to_pose(&world);
        let gpose = iso_to_pose(&pose);
        let Shape::Mesh(mesh) = &self.shape() else {
            // Convex primitives: parry's contact (GJK/EPA) gives signed distances.
            let pred = max_gap.max(0.0) + 1e-3;
            return match parry3d_f64::query::contact(
                &gpose,
                core().as_ref(),
                &obj_pose,
                &**self.parry(),
                pred + radius,
            ) {
                Ok(Some(c)) => {
                    // normal1 points from the geometry toward the object: the object's
                    // outward normal at the contact is its opposite.
                    let n = -from_glam(c.normal1);
                    Clearance {
                        gap: c.dist - radius,
                        on_geometry: from_glam(c.point1) - n * radius,
                        on_object: from_glam(c.point2),
                        normal: n,
                    }
                }
                _ => far(pred, &pose.translation.vector, &self.center_of_mass()),
            };
        };
        use parry3d_f64::query::ClosestPoints;
        let margin = max_gap.max(0.0) + radius + 1e-3;
        let cp = match g {
            // A capsule's core: closed-form segment-triangle distances over the mesh's BVH
            // (`segment_mesh`), in the mesh's frame.
            Geometry::Capsule { .. } => {
                let (la, lb) = (
                    world.inverse_transform_point(&Point3::from(*a)).coords,
                    world.inverse_transform_point(&Point3::from(*b)).coords,
                );
                match crate::object::segment_mesh::segment_mesh(mesh.trimesh(), &la, &lb, margin) {
                    Some((d, _, _)) if d <= 1e-12 => Ok(ClosestPoints::Intersecting),
                    Some((_, s, t)) => Ok(ClosestPoints::WithinMargin(
                        to_glam(&world.transform_point(&Point3::from(s)).coords),
                        to_glam(&world.transform_point(&Point3::from(t)).coords),
                    )),
                    None => Ok(ClosestPoints::Disjoint),
                }
            }
            _ => parry3d_f64::query::closest_points(
                &gpose,
                core().as_ref(),
                &obj_pose,
                mesh.trimesh(),
                margin,
            ),
        };
        // Where the core does not cross the surface it is either wholly outside or wholly
        // inside: one containment test of a reference point tells which.
        let reference = match g {
            Geometry::Capsule { .. } => *a,
            _ => pose.translation.vector,
        };
        match cp {
            Ok(ClosestPoints::WithinMargin(p1, p2)) => {
                let (p1, p2) = (from_glam(p1), from_glam(p2));
                let d = (p1 - p2).norm();
                if self.inside(&reference) {
                    return Clearance {
                        gap: -d - radius,
                        on_geometry: p1,
                        on_object: p2,
                        normal: self.query(&p2).normal,
                    };
                }
                let n = if d > 1e-12 {
                    (p1 - p2) / d
                } else {
                    self.query(&p2).normal
                };
                Clearance {
                    gap: d - radius,
                    on_geometry: p1 - n * radius,
                    on_object: p2,
                    normal: n,
                }
            }
            Ok(ClosestPoints::Intersecting) => {
                // The core crosses the surface: report the deepest of a few samples (the
                // segment's ends and middle, or the box's centre and corners).
                let mut samples = [pose.translation.vector; 9];
                match g {
                    Geometry::Capsule { .. } => {
                        samples[0] = *a;
                        samples[1] = (a + b) / 2.0;
                        samples[2] = *b;
                    }
                    Geometry::Box {
                        half_extents: h, ..
                    } => {
                        for (k, s) in samples.iter_mut().enumerate().skip(1) {
                            let c = k - 1;
                            let corner = Vec3::new(
                                if c & 1 == 0 { h.x } else { -h.x },
                                if c & 2 == 0 { h.y } else { -h.y },
                                if c & 4 == 0 { h.z } else { -h.z },
                            );
                            *s = pose.transform_point(&Point3::from(corner)).coords;
                        }
                    }
                    Geometry::Sphere { .. } => {}
                }
                let mut best = self.query(&samples[0]);
                let mut at = samples[0];
                for p in &samples[1..] {
                    let q = self.query(p);
                    if q.distance < best.distance {
                        best = q;
                        at = *p;
                    }
                }
                Clearance {
                    gap: best.distance.min(0.0) - radius,
                    on_geometry: at,
                    on_object: best.point,
                    normal: best.normal,
                }
            }
            _ => {
                let s = if self.inside(&reference) {
                    self.query(&reference)
                } else {
                    return far(margin - radius, &reference, &self.center_of_mass());
                };
                if s.distance < 0.0 {
                    Clearance {
                        gap: s.distance - radius,
                        on_geometry: reference,
                        on_object: s.point,
                        normal: s.normal,
                    }
                } else {
                    far(margin - radius, &reference, &self.center_of_mass())
                }
            }
        }
    }
}

/// Exact clearance between a box (`pose`, half extents `h`) and a ball (centre `o`,
/// radius `r`): the box point nearest the centre, or, with the centre inside the box, the
/// nearest face (the gap then minus the centre's depth below it).
fn box_ball(pose: &Iso3, h: &Vec3, o: &Vec3, r: Real) -> Clearance {
    let l = pose.inverse_transform_point(&Point3::from(*o)).coords;
    let q = l.zip_map(h, |x, e| x.clamp(-e, e));
    let d = (l - q).norm();
    if d > 0.0 {
        let on_geometry = pose.transform_point(&Point3::from(q)).coords;
        let normal = (on_geometry - o) / d;
        return Clearance {
            gap: d - r,
            on_geometry,
            on_object: o + normal * r,
            normal,
        };
    }
    let depth = |k: usize| h[k] - l[k].abs();
    let k = (0..3).fold(0, |b, k| if depth(k) < depth(b) { k } else { b });
    let mut face = l;
    face[k] = if l[k] >= 0.0 { h[k] } else { -h[k] };
    let mut n = Vec3::zeros();
    n[k] = if l[k] >= 0.0 { 1.0 } else { -1.0 };
    let normal = pose.rotation * n;
    Clearance {
        gap: -depth(k) - r,
        on_geometry: pose.transform_point(&Point3::from(face)).coords,
        on_object: o + normal * r,
        normal,
    }
}

fn far(bound: Real, p: &Vec3, com: &Vec3) -> Clearance {
    let n = (p - com).try_normalize(1e-300).unwrap_or_else(Vec3::z);
    Clearance {
        gap: bound,
        on_geometry: *p,
        on_object: *com,
        normal: n,
    }
}

/// The minimum of a convex function on `[0, 1]`, as [`convex_min`] found it.
#[derive(Debug, Clone, Copy)]
struct ConvexMin<S> {
    /// Where the smallest value evaluated is.
    t: Real,
    /// The minimum: the smallest value evaluated (at most 1e-15 above the true minimum),
    /// or, where the minimum is above the `stop_above` given, a lower bound on it.
    value: Real,
    /// What the function returned at `t`.
    at: S,
}

/// Minimum on `[0, 1]` of a convex `f`, given as `t -> (f(t), a subgradient at t, data)`
/// (for the signed distance of a convex body along a segment `a + t (b - a)`: the distance
/// and `normal . (b - a)`). A subgradient of each sign brackets the minimiser; regula falsi
/// with the Illinois modification drives the subgradient to zero (superlinearly where `f` is
/// smooth, one step for a quadratic), and the tangents at the bracket's ends, which lie below
/// a convex function, meet at a lower bound on the minimum. It stops when that bound is
/// within 1e-15 of the smallest value seen, or above `stop_above` (then `value` is that
/// bound: enough for a caller that only needs to know the minimum is that large).
fn convex_min<S: Copy>(f: impl Fn(Real) -> (Real, Real, S), stop_above: Real) -> ConvexMin<S> {
    let (f0, g0, s0) = f(0.0);
    if g0 >= 0.0 {
        return ConvexMin {
            t: 0.0,
            value: f0,
            at: s0,
        };
    }
    let (f1, g1, s1) = f(1.0);
    if g1 <= 0.0 {
        return ConvexMin {
            t: 1.0,
            value: f1,
            at: s1,
        };
    }
    let (mut lo, mut flo, mut glo) = (0.0, f0, g0);
    let (mut hi, mut fhi, mut ghi) = (1.0, f1, g1);
    // The slopes regula falsi uses (halved on a side that stays put: Illinois).
    let (mut slo, mut shi) = (g0, g1);
    let mut best = if f0 <= f1 {
        (0.0, f0, s0)
    } else {
        (1.0, f1, s1)
    };
    let mut side = 0;
    let mut lower = Real::NEG_INFINITY;
    for _ in 0..100 {
        // Tangents at lo and hi meet at x_t with value `lower`.
        let xt = ((fhi - ghi * hi) - (flo - glo * lo)) / (glo - ghi);
        lower = lower.max(flo + glo * (xt - lo));
        if best.1 - lower <= 1e-15 || lower > stop_above || hi - lo <= 1e-15 {
            break;
        }
        let mut x = lo - slo * (hi - lo) / (shi - slo);
        if !(x > lo && x < hi) {
            x = 0.5 * (lo + hi);
        }
        let (fx, gx, sx) = f(x);
        if fx < best.1 {
            best = (x, fx, sx);
        }
        if gx == 0.0 {
            lower = fx;
            break;
        }
        if gx < 0.0 {
            (lo, flo, glo, slo) = (x, fx, gx, gx);
            if side == -1 {
                shi *= 0.5;
            }
            side = -1;
        } else {
            (hi, fhi, ghi, shi) = (x, fx, gx, gx);
            if side == 1 {
                slo *= 0.5;
            }
            side = 1;
        }
    }
    ConvexMin {
        t: best.0,
        value: if lower > stop_above { lower } else { best.1 },
        at: best.2,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;
    use std::sync::Arc;

    #[test]
    fn the_probe_is_the_bounding_sphere_widened() {
        let sphere = Object::builtin("sphere").unwrap();
        assert!(sphere.probe(1e-3).is_some());
        assert!(sphere.probe(-1.0).is_none());
        assert!(Probe::new(Vec3::zeros(), 0.03).is_some());
        assert!(Probe::new(Vec3::zeros(), -1e-3).is_none());
        assert!(Probe::new(Vec3::new(f64::NAN, 0.0, 0.0), 0.03).is_none());
    }

    /// The 7 cm cube as a closed triangle mesh.
    fn cube_mesh() -> Object {
        let obj = "v -1 -1 -1\nv 1 -1 -1\nv -1 1 -1\nv 1 1 -1\nv -1 -1 1\nv 1 -1 1\nv -1 1 1\nv 1 1 1\n\
                   f 1 3 2\nf 2 3 4\nf 5 6 7\nf 6 8 7\nf 1 2 5\nf 2 6 5\nf 3 7 4\nf 4 7 8\nf 1 5 3\nf 3 5 7\nf 2 4 6\nf 4 8 6\n";
        let raw = crate::object::mesh_io::parse_mesh(obj.as_bytes(), "obj", Path::new("cube.obj"))
            .unwrap();
        let m = crate::object::mesh::Mesh::from_raw(&raw, 0.035, Path::new("cube.obj")).unwrap();
        Object::new("cube-mesh", Shape::Mesh(Arc::new(m))).unwrap()
    }

    /// A reproducible stream of numbers uniform in [-0.5, 0.5) (a 64-bit LCG).
    fn uniform(mut seed: u64) -> impl FnMut() -> f64 {
        move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        }
    }

    #[test]
    fn mesh_clearance_agrees_with_the_analytic_cube() {
        let mesh = cube_mesh();
        let cube = Object::builtin("cube").unwrap();
        let mut rnd = uniform(7);
        let mut checked = 0;
        for _ in 0..300 {
            let a = Vec3::new(rnd(), rnd(), rnd()) * 0.16;
            let b = a + Vec3::new(rnd(), rnd(), rnd()) * 0.06;
            let cap = Geometry::Capsule {
                a,
                b,
                radius: 0.008,
            };
            let m = mesh.clearance(&cap, &Iso3::identity(), 0.05);
            let c = cube.clearance(&cap, &Iso3::identity(), 0.05);
            if c.gap > 1e-6 && c.gap < 0.05 {
                assert!(
                    (m.gap - c.gap).abs() < 1e-7,
                    "{a} {b}: mesh {} cube {}",
                    m.gap,
                    c.gap
                );
                assert!(
                    (m.normal - c.normal).norm() < 1e-6 || c.gap < 1e-4,
                    "{a} {b} {} {} {} {}",
                    m.normal,
                    c.normal,
                    m.gap,
                    c.gap
                );
                checked += 1;
            } else if c.gap < -0.008 {
                assert!(
                    m.gap < -0.008 + 1e-9,
                    "penetration seen: mesh {} cube {}",
                    m.gap,
                    c.gap
                );
            }
        }
        assert!(checked > 30, "{checked}");
        // A capsule deep inside the mesh is a penetration, not "no contact".
        let inside = Geometry::Capsule {
            a: Vec3::new(-0.005, 0.0, 0.0),
            b: Vec3::new(0.005, 0.0, 0.0),
            radius: 0.002,
        };
        assert!(mesh.clearance(&inside, &Iso3::identity(), 0.001).gap < -0.02);
        // The palm-like box: touching above the top face, then crossing it.
        let b = Geometry::Box {
            pose: Iso3::translation(0.0, 0.0, 0.05),
            half_extents: Vec3::new(0.02, 0.02, 0.01),
        };
        let m = mesh.clearance(&b, &Iso3::identity(), 0.05);
        assert!((m.gap - 0.005).abs() < 1e-9, "{}", m.gap);
        let b = Geometry::Box {
            pose: Iso3::translation(0.0, 0.0, 0.04),
            half_extents: Vec3::new(0.02, 0.02, 0.01),
        };
        assert!(mesh.clearance(&b, &Iso3::identity(), 0.05).gap < -0.004);
    }

    #[test]
    fn capsule_clearance_exact_for_sphere_and_convex_shapes() {
        let s = Object::builtin("sphere").unwrap();
        let cap = Geometry::Capsule {
            a: Vec3::new(-0.1, 0.0, 0.04),
            b: Vec3::new(0.1, 0.0, 0.04),
            radius: 0.01,
        };
        let c = s.clearance(&cap, &Iso3::identity(), 1.0);
        assert!((c.gap - 0.005).abs() < 1e-12, "{}", c.gap);
        // Same capsule over the cube (top face at z = 0.035): gap 0.04 - 0.01 - 0.035.
        let cube = Object::builtin("cube").unwrap();
        let c = cube.clearance(&cap, &Iso3::identity(), 1.0);
        assert!((c.gap + 0.005).abs() < 1e-9, "{}", c.gap);
        let barrel = Object::builtin("barrel").unwrap();
        let side = Geometry::Capsule {
            a: Vec3::new(0.04, 0.0, -0.01),
            b: Vec3::new(0.04, 0.0, 0.01),
            radius: 0.005,
        };
        let c = barrel.clearance(&side, &Iso3::identity(), 1.0);
        assert!((c.gap - (0.04 - 0.028 - 0.005)).abs() < 1e-9, "{}", c.gap);
        // A box over the sphere through parry: 5 mm above the top.
        let b = Geometry::Box {
            pose: Iso3::translation(0.0, 0.0, 0.04),
            half_extents: Vec3::new(0.02, 0.02, 0.01),
        };
        let c = s.clearance(&b, &Iso3::identity(), 1.0);
        assert!((c.gap - 0.005).abs() < 1e-9, "{}", c.gap);
        assert!((c.normal - Vec3::z()).norm() < 1e-6, "{}", c.normal);
        // Far away: a lower bound only.
        let far = Geometry::Sphere {
            center: Vec3::new(1.0, 0.0, 0.0),
            radius: 0.01,
        };
        assert!(s.clearance(&far, &Iso3::identity(), 0.01).gap > 0.9);
    }

    #[test]
    fn box_ball_clearance_agrees_with_parry() {
        let s = Object::builtin("sphere")
            .unwrap()
            .with_pose(Iso3::translation(0.01, -0.02, 0.03));
        let mut rnd = uniform(11);
        let mut checked = 0;
        for _ in 0..300 {
            let pose = Iso3::from_parts(
                na::Translation3::new(
                    0.01 + 0.12 * rnd(),
                    -0.02 + 0.12 * rnd(),
                    0.03 + 0.12 * rnd(),
                ),
                crate::math::rpy(6.0 * rnd(), 6.0 * rnd(), 6.0 * rnd()),
            );
            let half_extents = Vec3::new(
                0.005 + 0.04 * (rnd() + 0.5),
                0.005 + 0.04 * (rnd() + 0.5),
                0.004,
            );
            let b = Geometry::Box {
                pose: Iso3::identity(),
                half_extents,
            };
            let c = s.clearance(&b, &pose, 1.0);
            let p = s.parry_clearance(&b, &pose, 1.0, &Vec3::zeros(), &Vec3::zeros());
            if c.gap > -0.004 {
                // parry's contact (GJK/EPA) is exact for a ball and a box.
                assert!(
                    (c.gap - p.gap).abs() < 1e-9,
                    "analytic {} parry {}",
                    c.gap,
                    p.gap
                );
                if c.gap.abs() > 1e-6 {
                    assert!(
                        (c.normal - p.normal).norm() < 1e-6,
                        "{} vs {}",
                        c.normal,
                        p.normal
                    );
                }
                checked += 1;
            }
            // The reported points agree with the gap (centre outside the box).
            if c.gap > -0.025 {
                assert!(((c.on_geometry - c.on_object).dot(&c.normal) - c.gap).abs() < 1e-12);
            }
        }
        assert!(checked > 100, "{checked}");
        // The ball's centre inside a box, 3 mm below its top face: the gap is minus the
        // ball's radius and those 3 mm.
        let b = Geometry::Box {
            pose: Iso3::identity(),
            half_extents: Vec3::new(0.05, 0.05, 0.01),
        };
        let c = s.clearance(&b, &Iso3::translation(0.01, -0.02, 0.023), 1.0);
        assert!((c.gap + 0.025 + 0.003).abs() < 1e-12, "{}", c.gap);
        assert!((c.normal - Vec3::z()).norm() < 1e-12, "{}", c.normal);
    }

    #[test]
    fn convex_min_on_hand_computed_functions() {
        use std::cell::Cell;
        let calls = Cell::new(0);
        // A quadratic: regula falsi on the derivative is exact in one step.
        let q = |t: f64| {
            calls.set(calls.get() + 1);
            (2.0 * (t - 0.3) * (t - 0.3) + 0.5, 4.0 * (t - 0.3), ())
        };
        let m = convex_min(q, 10.0);
        assert!(
            (m.t - 0.3).abs() < 1e-12 && (m.value - 0.5).abs() < 1e-15,
            "{m:?}"
        );
        assert!(calls.get() <= 4, "{} evaluations", calls.get());
        // A kink (a subgradient of each sign on either side): 2 |t - 0.7| - 1.
        let k = |t: f64| {
            (
                2.0 * (t - 0.7).abs() - 1.0,
                if t < 0.7 { -2.0 } else { 2.0 },
                (),
            )
        };
        let m = convex_min(k, 10.0);
        assert!((m.value + 1.0).abs() <= 1e-12, "{m:?}");
        // Minima at the ends.
        let up = |t: f64| (t + 1.0, 1.0, ());
        assert!(convex_min(up, 10.0).t.abs() < 1e-15);
        let down = |t: f64| (-t, -1.0, ());
        let m = convex_min(down, 10.0);
        assert!(
            (m.t - 1.0).abs() < 1e-15 && (m.value + 1.0).abs() < 1e-15,
            "{m:?}"
        );
        // Stopping early: a valid lower bound above the threshold. (t - 0.5)^2 + 1 has
        // tangents at 0 and 1 meeting at 0.75.
        let q2 = |t: f64| ((t - 0.5) * (t - 0.5) + 1.0, 2.0 * (t - 0.5), ());
        let m = convex_min(q2, 0.5);
        assert!(m.value > 0.5 && m.value <= 1.0, "{m:?}");
    }

    /// `gap_exceeds` (the bound in the link's frame) only says yes where `clearance` (in the
    /// world) reports a gap beyond `max_gap`, and says it for most geometry that far: random
    /// spheres and capsules on random link poses around the four built-in objects.
    #[test]
    fn gap_exceeds_only_where_the_clearance_is_beyond() {
        use crate::math::rpy;
        use rand::{RngExt, SeedableRng};
        let mut rng = crate::math::SwarmRng::seed_from_u64(17);
        let mut rnd = move || rng.random::<f64>();
        for name in ["sphere", "cube", "barrel", "cylinder"] {
            let o = Object::builtin(name).unwrap();
            let (mut skipped, mut beyond) = (0, 0);
            for i in 0..4000 {
                let mut v = || Vec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5);
                let (t, a, b) = (v(), v(), v());
                let link = Iso3::from_parts(
                    nalgebra::Translation3::from(t * 0.2),
                    rpy(6.0 * rnd(), 3.0 * rnd(), 6.0 * rnd()),
                );
                let g = if i % 2 == 0 {
                    Geometry::Capsule {
                        a: a * 0.05,
                        b: b * 0.05,
                        radius: 0.008 * rnd(),
                    }
                } else {
                    Geometry::Sphere {
                        center: a * 0.05,
                        radius: 0.01 * rnd(),
                    }
                };
                let max_gap = [0.0, 1e-3, 0.01][i % 3];
                let gap = o.clearance(&g, &link, max_gap).gap;
                if o.gap_exceeds(&g, &link, max_gap) {
                    assert!(gap > max_gap, "{name}: skipped at gap {gap} <= {max_gap}");
                    skipped += 1;
                }
                if gap > max_gap + 0.01 {
                    beyond += 1;
                }
            }
            assert!(
                skipped * 2 > beyond,
                "{name}: {skipped} skipped of {beyond} far beyond"
            );
        }
    }

    proptest::proptest! {
        #[test]
        fn capsule_clearance_matches_a_dense_scan(
            object in proptest::sample::select(vec!["cube", "barrel", "cylinder"]),
            a in proptest::array::uniform3(-0.06f64..0.06),
            b in proptest::array::uniform3(-0.06f64..0.06),
        ) {
            let o = Object::builtin(object).unwrap();
            let (a, b) = (Vec3::from(a), Vec3::from(b));
            let cap = Geometry::Capsule { a, b, radius: 0.004 };
            let c = o.clearance(&cap, &Iso3::identity(), 1.0);
            // The exact minimum is at most the smallest of 20,001 samples, and not much below
            // (the distance is 1-Lipschitz in the point, the samples 0.05 |b - a| mm apart).
            let scan = (0..=20_000)
                .map(|i| o.signed_distance(&(a + (b - a) * (i as f64 / 20_000.0))))
                .fold(f64::INFINITY, f64::min) - 0.004;
            proptest::prop_assert!(c.gap <= scan + 1e-12, "{} > scan {}", c.gap, scan);
            proptest::prop_assert!(c.gap >= scan - (b - a).norm() / 20_000.0, "{} < scan {}", c.gap, scan);
            // The reported points are consistent with the gap.
            let d = o.signed_distance(&(c.on_geometry + c.normal * 0.004));
            proptest::prop_assert!((d - 0.004 - c.gap).abs() < 1e-9, "{d} vs {}", c.gap);
        }
    }
}
