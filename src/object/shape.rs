//! Object shapes in their own frame (centre of mass at the origin, axes of symmetry along z)
//! and exact surface queries: signed distance (negative inside), closest surface point and
//! outward unit normal.
//!
//! - sphere of radius r: `d = |p| - r`;
//! - cuboid of half extents h: the box distance (outside: to the clamped point; inside: to
//!   the nearest face);
//! - cylinder (radius r, half height h, axis z) and barrel: reduced to the half-plane
//!   `(rho, z)` with `rho = sqrt(x^2 + y^2)`;
//! - barrel: a solid of revolution whose radius bulges parabolically from `r_end` at
//!   `z = +-h` to `r_mid` at `z = 0`, `r(z) = r_mid - (r_mid - r_end) z^2 / h^2`. The closest
//!   point on the profile solves the cubic `2k^2 z^3 + (1 - 2k(r_mid - rho)) z - z0 = 0`
//!   (`k = (r_mid - r_end)/h^2`), compared with the flat end caps;
//! - mesh: parry's BVH projection with pseudo-normal inside test ([`super::mesh`]).
//!
//! Where the query point is off the surface the normal is the exact gradient of the signed
//! distance `(p - q)/|p - q|` (sign-corrected inside); on the surface it is the normal of
//! the feature the point lies on.

use super::mesh::Mesh;
use crate::math::{Real, Vec3};
use std::sync::Arc;

/// A shape in the object frame.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// A ball.
    Sphere {
        /// Radius (m).
        radius: Real,
    },
    /// A box centred at the origin.
    Cuboid {
        /// Half extents (m).
        half_extents: Vec3,
    },
    /// A cylinder along z.
    Cylinder {
        /// Radius (m).
        radius: Real,
        /// Half height (m).
        half_height: Real,
    },
    /// A barrel along z: radius `end_radius` at the ends, `mid_radius` at mid-height.
    Barrel {
        /// Radius at `z = +-half_height` (m).
        end_radius: Real,
        /// Radius at `z = 0` (m), at least `end_radius`.
        mid_radius: Real,
        /// Half height (m).
        half_height: Real,
    },
    /// A closed triangle mesh.
    Mesh(Arc<Mesh>),
}

/// The answer of a surface query.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfacePoint {
    /// Signed distance from the query point to the surface (negative inside).
    pub distance: Real,
    /// Closest point on the surface.
    pub point: Vec3,
    /// Outward unit normal at that point.
    pub normal: Vec3,
}

fn gradient_or(p: &Vec3, q: &Vec3, inside: bool, feature: Vec3) -> (Real, Vec3) {
    let d = (p - q).norm();
    let s = if inside { -1.0 } else { 1.0 };
    if d > 1e-12 {
        (s * d, (p - q) * (s / d))
    } else {
        (s * d, feature)
    }
}

/// 2-D box `[-a, a] x [-b, b]`: (signed distance, closest point, feature normal).
fn box2(x: Real, z: Real, a: Real, b: Real) -> (Real, [Real; 2], [Real; 2]) {
    if x.abs() <= a && z.abs() <= b {
        let (dx, dz) = (a - x.abs(), b - z.abs());
        if dx <= dz {
            let s = if x >= 0.0 { 1.0 } else { -1.0 };
            (-dx, [s * a, z], [s, 0.0])
        } else {
            let s = if z >= 0.0 { 1.0 } else { -1.0 };
            (-dz, [x, s * b], [0.0, s])
        }
    } else {
        let q = [x.clamp(-a, a), z.clamp(-b, b)];
        let (ex, ez) = (x - q[0], z - q[1]);
        let d = (ex * ex + ez * ez).sqrt();
        (d, q, [ex / d, ez / d])
    }
}

/// Cube root by a bit-level first guess and Newton steps: full double precision, several
/// times faster here than `f64::cbrt` (which this toolchain routes to a software libm).
#[inline]
fn cbrt(x: Real) -> Real {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let a = x.abs();
    // Dividing the exponent by three: within about 5 % of the root.
    let mut y = f64::from_bits(a.to_bits() / 3 + 0x2A9F_7893_782D_A1CE);
    for _ in 0..5 {
        y = (2.0 * y + a / (y * y)) / 3.0;
    }
    y.copysign(x)
}

/// Real roots of `z^3 + p z + q = 0`.
fn depressed_cubic(p: Real, q: Real, out: &mut [Real; 3]) -> usize {
    let disc = q * q / 4.0 + p * p * p / 27.0;
    if disc > 0.0 {
        let s = disc.sqrt();
        out[0] = cbrt(-q / 2.0 + s) + cbrt(-q / 2.0 - s);
        1
    } else if p == 0.0 {
        out[0] = 0.0;
        1
    } else {
        let m = 2.0 * (-p / 3.0).sqrt();
        let arg = ((3.0 * q) / (p * m)).clamp(-1.0, 1.0);
        let theta = arg.acos() / 3.0;
        for (k, o) in out.iter_mut().enumerate() {
            *o = m * (theta - 2.0 * std::f64::consts::PI * k as Real / 3.0).cos();
        }
        3
    }
}

/// Barrel in the half-plane: (signed distance, closest (rho, z), feature normal).
fn barrel2(rho: Real, z0: Real, re: Real, rm: Real, h: Real) -> (Real, [Real; 2], [Real; 2]) {
    let k = (rm - re) / (h * h);
    let r = |z: Real| rm - k * z * z;
    let mut best = (Real::INFINITY, [0.0, 0.0], [1.0, 0.0]);
    let mut consider = |z: Real| {
        let z = z.clamp(-h, h);
        let (pr, pz) = (r(z), z);
        let d2 = (rho - pr).powi(2) + (z0 - pz).powi(2);
        if d2 < best.0 {
            let n = [1.0, 2.0 * k * z];
            let l = (n[0] * n[0] + n[1] * n[1]).sqrt();
            best = (d2, [pr, pz], [n[0] / l, n[1] / l]);
        }
    };
    if k == 0.0 {
        consider(z0);
    } else {
        // 2k^2 z^3 + (1 - 2k(rm - rho)) z - z0 = 0.
        let a = 2.0 * k * k;
        let mut roots = [0.0; 3];
        let n = depressed_cubic((1.0 - 2.0 * k * (rm - rho)) / a, -z0 / a, &mut roots);
        for &z in &roots[..n] {
            // One Newton step polishes the closed-form root.
            let f = a * z * z * z + (1.0 - 2.0 * k * (rm - rho)) * z - z0;
            let df = 3.0 * a * z * z + (1.0 - 2.0 * k * (rm - rho));
            consider(if df.abs() > 1e-300 { z - f / df } else { z });
        }
    }
    consider(h);
    consider(-h);
    // End caps: z = +-h, rho in [0, re].
    for s in [1.0, -1.0] {
        let qr = rho.clamp(0.0, re);
        let d2 = (rho - qr).powi(2) + (z0 - s * h).powi(2);
        if d2 < best.0 {
            best = (d2, [qr, s * h], [0.0, s]);
        }
    }
    let inside = z0.abs() <= h && rho <= r(z0);
    let d = best.0.sqrt();
    (if inside { -d } else { d }, best.1, best.2)
}

impl Shape {
    /// Exact surface query at a point of the object frame.
    pub fn query(&self, p: &Vec3) -> SurfacePoint {
        match self {
            Shape::Sphere { radius } => {
                let l = p.norm();
                let n = if l > 1e-300 { p / l } else { Vec3::z() };
                SurfacePoint {
                    distance: l - radius,
                    point: n * *radius,
                    normal: n,
                }
            }
            Shape::Cuboid { half_extents: h } => {
                let inside = p.x.abs() <= h.x && p.y.abs() <= h.y && p.z.abs() <= h.z;
                let (q, feature) = if inside {
                    let gaps = [h.x - p.x.abs(), h.y - p.y.abs(), h.z - p.z.abs()];
                    let mut i = 0;
                    for k in 1..3 {
                        if gaps[k] < gaps[i] {
                            i = k;
                        }
                    }
                    let s = if p[i] >= 0.0 { 1.0 } else { -1.0 };
                    let mut q = *p;
                    q[i] = s * h[i];
                    let mut n = Vec3::zeros();
                    n[i] = s;
                    (q, n)
                } else {
                    (p.zip_map(h, |x, e| x.clamp(-e, e)), Vec3::z())
                };
                let (distance, normal) = gradient_or(p, &q, inside, feature);
                SurfacePoint {
                    distance,
                    point: q,
                    normal,
                }
            }
            Shape::Cylinder {
                radius,
                half_height,
            } => {
                let rho = (p.x * p.x + p.y * p.y).sqrt();
                let (d, q, n) = box2(rho, p.z, *radius, *half_height);
                lift(p, rho, d, q, n)
            }
            Shape::Barrel {
                end_radius,
                mid_radius,
                half_height,
            } => {
                let rho = (p.x * p.x + p.y * p.y).sqrt();
                let (d, q, n) = barrel2(rho, p.z, *end_radius, *mid_radius, *half_height);
                lift(p, rho, d, q, n)
            }
            Shape::Mesh(m) => {
                let (distance, point, normal) = m.query(p);
                SurfacePoint {
                    distance,
                    point,
                    normal,
                }
            }
        }
    }

    /// Enclosed volume (m^3).
    pub fn volume(&self) -> Real {
        use std::f64::consts::PI;
        match self {
            Shape::Sphere { radius } => 4.0 / 3.0 * PI * radius.powi(3),
            Shape::Cuboid { half_extents: h } => 8.0 * h.x * h.y * h.z,
            Shape::Cylinder {
                radius,
                half_height,
            } => PI * radius * radius * 2.0 * half_height,
            Shape::Barrel {
                end_radius,
                mid_radius,
                half_height: h,
            } => {
                // pi * int_{-h}^{h} (rm - k z^2)^2 dz.
                let k = (mid_radius - end_radius) / (h * h);
                PI * (2.0 * h * mid_radius * mid_radius - 4.0 / 3.0 * mid_radius * k * h.powi(3)
                    + 2.0 / 5.0 * k * k * h.powi(5))
            }
            Shape::Mesh(m) => m.volume(),
        }
    }

    /// Largest distance from the centre of mass to the surface: GraspIt's default torque
    /// scale.
    pub fn max_radius(&self) -> Real {
        match self {
            Shape::Sphere { radius } => *radius,
            Shape::Cuboid { half_extents } => half_extents.norm(),
            Shape::Cylinder {
                radius,
                half_height,
            } => radius.hypot(*half_height),
            Shape::Barrel {
                end_radius,
                mid_radius,
                half_height: h,
            } => {
                // max over z of r(z)^2 + z^2; g'(z) = 0 at z^2 = h^2 (1 / (2k h^2) ... ) below.
                let k = (mid_radius - end_radius) / (h * h);
                let r = |z: Real| mid_radius - k * z * z;
                let mut best = end_radius.hypot(*h).max(*mid_radius);
                if k > 0.0 {
                    // d/dz [(rm - k z^2)^2 + z^2] = 2z (1 - 2k (rm - k z^2)) = 0.
                    let z2 = (mid_radius - 1.0 / (2.0 * k)) / k;
                    if z2 > 0.0 && z2 < h * h {
                        best = best.max(r(z2.sqrt()).hypot(z2.sqrt()));
                    }
                }
                best
            }
            Shape::Mesh(m) => m.max_radius(),
        }
    }

    /// Bounding-box extents (m).
    pub fn extents(&self) -> Vec3 {
        match self {
            Shape::Sphere { radius } => Vec3::repeat(2.0 * radius),
            Shape::Cuboid { half_extents } => 2.0 * half_extents,
            Shape::Cylinder {
                radius,
                half_height,
            } => Vec3::new(2.0 * radius, 2.0 * radius, 2.0 * half_height),
            Shape::Barrel {
                mid_radius,
                half_height,
                ..
            } => Vec3::new(2.0 * mid_radius, 2.0 * mid_radius, 2.0 * half_height),
            Shape::Mesh(m) => m.extents(),
        }
    }

    /// Whether the solid is convex (its signed distance is then convex too).
    pub fn is_convex(&self) -> bool {
        !matches!(self, Shape::Mesh(_))
    }

    /// Short kind name.
    pub fn kind(&self) -> &'static str {
        match self {
            Shape::Sphere { .. } => "sphere",
            Shape::Cuboid { .. } => "cuboid",
            Shape::Cylinder { .. } => "cylinder",
            Shape::Barrel { .. } => "barrel",
            Shape::Mesh(_) => "mesh",
        }
    }
}

fn lift(p: &Vec3, rho: Real, d: Real, q: [Real; 2], n: [Real; 2]) -> SurfacePoint {
    let e = if rho > 1e-300 {
        Vec3::new(p.x / rho, p.y / rho, 0.0)
    } else {
        Vec3::x()
    };
    let point = e * q[0] + Vec3::z() * q[1];
    let feature = e * n[0] + Vec3::z() * n[1];
    let (distance, normal) = gradient_or(p, &point, d < 0.0, feature);
    SurfacePoint {
        distance,
        point,
        normal,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_cube_root_is_exact_to_rounding() {
        let mut x = 1e-300;
        while x < 1e300 {
            for v in [x, -x, 1.5 * x, 7.77 * x] {
                let (got, want) = (cbrt(v), v.cbrt());
                assert!(
                    (got - want).abs() <= 4.0 * f64::EPSILON * want.abs(),
                    "{v}: {got} vs {want}"
                );
            }
            x *= 13.7;
        }
        assert_eq!(cbrt(27.0).to_bits(), 3f64.to_bits());
        assert_eq!(cbrt(0.0).to_bits(), 0f64.to_bits());
        assert_eq!(cbrt(-8.0).to_bits(), (-2f64).to_bits());
    }
    use crate::math::{from_glam, to_glam};
    use parry3d_f64::query::PointQuery;
    use proptest::prelude::*;

    /// Compare a shape's query with parry's projection (an independent implementation).
    fn check_against_parry(shape: &Shape, parry: &dyn PointQuery, rot_y_to_z: bool, p: Vec3) {
        let s = shape.query(&p);
        // parry's cylinder is along y: map our z to its y.
        let map = |v: Vec3| {
            if rot_y_to_z {
                Vec3::new(v.x, v.z, -v.y)
            } else {
                v
            }
        };
        let unmap = |v: Vec3| {
            if rot_y_to_z {
                Vec3::new(v.x, -v.z, v.y)
            } else {
                v
            }
        };
        let proj = parry.project_local_point(to_glam(&map(p)), false);
        let q = unmap(from_glam(proj.point));
        let d = (p - q).norm() * if proj.is_inside { -1.0 } else { 1.0 };
        assert!(
            (s.distance - d).abs() < 1e-9,
            "{p}: {} vs parry {d}",
            s.distance
        );
        assert!(
            (s.point - q).norm() < 1e-9 || (s.distance.abs() - d.abs()).abs() < 1e-9,
            "{p}: {} vs {q}",
            s.point
        );
        assert!((s.normal.norm() - 1.0).abs() < 1e-12);
    }

    proptest! {
        #[test]
        fn primitives_agree_with_parry(x in -0.1f64..0.1, y in -0.1f64..0.1, z in -0.1f64..0.1) {
            let p = Vec3::new(x, y, z);
            check_against_parry(&Shape::Sphere { radius: 0.025 }, &parry3d_f64::shape::Ball::new(0.025), false, p);
            let h = Vec3::new(0.035, 0.02, 0.05);
            check_against_parry(&Shape::Cuboid { half_extents: h }, &parry3d_f64::shape::Cuboid::new(to_glam(&h)), false, p);
            check_against_parry(&Shape::Cylinder { radius: 0.03, half_height: 0.04 }, &parry3d_f64::shape::Cylinder::new(0.04, 0.03), true, p);
        }

        #[test]
        fn barrel_with_equal_radii_is_a_cylinder(x in -0.1f64..0.1, y in -0.1f64..0.1, z in -0.1f64..0.1) {
            let p = Vec3::new(x, y, z);
            let b = Shape::Barrel { end_radius: 0.03, mid_radius: 0.03, half_height: 0.04 }.query(&p);
            let c = Shape::Cylinder { radius: 0.03, half_height: 0.04 }.query(&p);
            prop_assert!((b.distance - c.distance).abs() < 1e-12);
        }

        #[test]
        fn barrel_distance_is_exact_against_dense_sampling(x in -0.08f64..0.08, z in -0.08f64..0.08) {
            let (re, rm, h) = (0.022, 0.028, 0.035);
            let shape = Shape::Barrel { end_radius: re, mid_radius: rm, half_height: h };
            let p = Vec3::new(x, 0.0, z);
            let s = shape.query(&p);
            // Dense sampling of the profile and caps in the (rho, z) half-plane.
            let k = (rm - re) / (h * h);
            let mut best = f64::INFINITY;
            let n = 20000;
            for i in 0..=n {
                let zz = -h + 2.0 * h * i as f64 / n as f64;
                best = best.min(((x.abs() - (rm - k * zz * zz)).powi(2) + (z - zz).powi(2)).sqrt());
                let rr = re * i as f64 / n as f64;
                best = best.min(((x.abs() - rr).powi(2) + (z - h).powi(2)).sqrt());
                best = best.min(((x.abs() - rr).powi(2) + (z + h).powi(2)).sqrt());
            }
            prop_assert!((s.distance.abs() - best).abs() < 1e-6, "{} vs {}", s.distance, best);
            // The closest point is on the surface: its own distance is ~0.
            prop_assert!(shape.query(&s.point).distance.abs() < 1e-9);
            // Moving along the normal by e changes the distance by e.
            let e = 1e-5;
            prop_assert!((shape.query(&(s.point + s.normal * e)).distance - e).abs() < 1e-8);
        }
    }

    #[test]
    fn volumes_and_radii_by_hand() {
        use std::f64::consts::PI;
        let s = Shape::Sphere { radius: 0.025 };
        assert!((s.volume() - 4.0 / 3.0 * PI * 0.025f64.powi(3)).abs() < 1e-15);
        let c = Shape::Cuboid {
            half_extents: Vec3::repeat(0.035),
        };
        assert!((c.volume() - 0.07f64.powi(3)).abs() < 1e-15);
        assert!((c.max_radius() - 0.035 * 3f64.sqrt()).abs() < 1e-15);
        // Barrel volume against 3-point Gauss-Legendre (exact for the degree-4 integrand).
        let (re, rm, h) = (0.022, 0.028, 0.035);
        let b = Shape::Barrel {
            end_radius: re,
            mid_radius: rm,
            half_height: h,
        };
        let k = (rm - re) / (h * h);
        let a = |z: f64| PI * (rm - k * z * z).powi(2);
        let x = (3.0f64 / 5.0).sqrt() * h;
        let gauss = h * (8.0 / 9.0 * a(0.0) + 5.0 / 9.0 * (a(x) + a(-x)));
        assert!(
            (b.volume() - gauss).abs() < 1e-17,
            "{} vs {gauss}",
            b.volume()
        );
        assert!((b.max_radius() - re.hypot(h)).abs() < 1e-15);
    }

    #[test]
    fn on_surface_normals_are_feature_normals() {
        let c = Shape::Cuboid {
            half_extents: Vec3::new(0.1, 0.2, 0.3),
        };
        let s = c.query(&Vec3::new(0.1, 0.0, 0.0));
        assert!(s.distance.abs() < 1e-15 && (s.normal - Vec3::x()).norm() < 1e-12);
        let b = Shape::Barrel {
            end_radius: 0.02,
            mid_radius: 0.03,
            half_height: 0.04,
        };
        let s = b.query(&Vec3::new(0.0, 0.03, 0.0));
        assert!(s.distance.abs() < 1e-12 && (s.normal - Vec3::y()).norm() < 1e-12);
        let s = b.query(&Vec3::new(0.0, 0.0, 0.04));
        assert!((s.normal - Vec3::z()).norm() < 1e-12);
    }
}
