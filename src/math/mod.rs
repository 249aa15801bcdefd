//! Scalar and geometry aliases, and the only place that converts between nalgebra (used by
//! the whole crate) and glam (used by parry3d-f64 0.31).
//!
//! Units are SI (metres, radians) everywhere inside the crate.
//!
//! ```
//! use graspswarm::math::{to_glam, from_glam, Vec3};
//! let v = Vec3::new(1.0, 2.0, 3.0);
//! assert_eq!(from_glam(to_glam(&v)), v);
//! ```

use nalgebra as na;

pub(crate) mod lanes;
pub mod stats;

#[cfg(test)]
pub(crate) use lanes::skip_without_simd;
pub(crate) use lanes::{simd, Simd};
pub use lanes::{sin_cos, PORTABLE_ENV};

/// The scalar type.
pub type Real = f64;
/// A 3-vector.
pub type Vec3 = na::Vector3<Real>;
/// A 3-D point.
pub type Point3 = na::Point3<Real>;
/// A unit 3-vector.
pub type UnitVec3 = na::Unit<Vec3>;
/// A rotation.
pub type Rot3 = na::UnitQuaternion<Real>;
/// A rigid transform (rotation + translation).
pub type Iso3 = na::Isometry3<Real>;
/// A 3x3 matrix.
pub type Mat3 = na::Matrix3<Real>;
/// The project's named, seedable and serialisable random generator (xoshiro256++): the
/// engine's stream, and every seeded test or sampler.
pub type SwarmRng = rand_xoshiro::Xoshiro256PlusPlus;

/// nalgebra vector to glam vector (for parry).
#[inline]
pub fn to_glam(v: &Vec3) -> glam::DVec3 {
    glam::DVec3::new(v.x, v.y, v.z)
}

/// glam vector (from parry) to nalgebra vector.
#[inline]
pub fn from_glam(v: glam::DVec3) -> Vec3 {
    Vec3::new(v.x, v.y, v.z)
}

/// nalgebra isometry to parry's pose type.
#[inline]
pub fn iso_to_pose(iso: &Iso3) -> parry3d_f64::math::Pose {
    let q = iso.rotation.quaternion();
    let rot = glam::DQuat::from_xyzw(q.i, q.j, q.k, q.w);
    parry3d_f64::math::Pose::from_parts(to_glam(&iso.translation.vector), rot)
}

/// Rotation from roll, pitch, yaw (radians), extrinsic X then Y then Z, as URDF `rpy`.
#[inline]
pub fn rpy(roll: Real, pitch: Real, yaw: Real) -> Rot3 {
    Rot3::from_euler_angles(roll, pitch, yaw)
}

/// Degrees to radians.
#[inline]
pub fn deg(x: Real) -> Real {
    x.to_radians()
}

/// True when every component is finite.
#[inline]
pub fn finite3(v: &Vec3) -> bool {
    v.x.is_finite() && v.y.is_finite() && v.z.is_finite()
}

/// `atan2(y, x)`, the same bits on every platform: the `libm` crate's (musl's port of
/// fdlibm's `e_atan2.c`), not the system library's.
///
/// ```
/// let a = graspswarm::math::atan2(1.0, -1.0);
/// assert!((a - 0.75 * std::f64::consts::PI).abs() < 4.5e-16);
/// ```
#[inline]
pub fn atan2(y: Real, x: Real) -> Real {
    libm::atan2(y, x)
}

/// Distance from `p` to segment `ab`, and the parameter of the closest point.
pub fn segment_point_distance(a: &Vec3, b: &Vec3, p: &Vec3) -> (Real, Real) {
    let ab = b - a;
    let t = segment_param(a, &ab, p);
    ((a + ab * t - p).norm(), t)
}

/// The parameter in `[0, 1]` of the point of segment `a`, `a + ab` closest to `p`.
#[inline]
pub fn segment_param(a: &Vec3, ab: &Vec3, p: &Vec3) -> Real {
    let l2 = ab.norm_squared();
    if l2 > 0.0 {
        ((p - a).dot(ab) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Units in the last place between two doubles of the same sign.
    fn ulps(a: Real, b: Real) -> u64 {
        if a.to_bits() == b.to_bits() {
            return 0;
        }
        if a.is_sign_negative() != b.is_sign_negative() {
            return u64::MAX;
        }
        a.abs().to_bits().abs_diff(b.abs().to_bits())
    }

    #[test]
    fn atan2_agrees_with_libm_to_an_ulp_and_takes_every_quadrant() {
        let mut worst = 0;
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(5);
        let mut rnd = move || rng.random::<Real>();
        for i in 0..400_000 {
            // Magnitudes from 1e-9 to 1e9 in both coordinates, every sign.
            let (a, b) = (
                10f64.powf(18.0 * rnd() - 9.0),
                10f64.powf(18.0 * rnd() - 9.0),
            );
            let (y, x) = match i % 4 {
                0 => (a, b),
                1 => (-a, b),
                2 => (a, -b),
                _ => (-a, -b),
            };
            worst = worst.max(ulps(atan2(y, x), y.atan2(x)));
        }
        assert!(worst <= 1, "worst {worst} ulps");
        // Hand values.
        let pi = std::f64::consts::PI;
        assert!((atan2(1.0, 1.0) - pi / 4.0).abs() <= 1.2e-16);
        assert!((atan2(-1.0, 1.0) + pi / 4.0).abs() <= 1.2e-16);
        assert!((atan2(1.0, -1.0) - 0.75 * pi).abs() <= 4.5e-16);
        assert!((atan2(-1.0, -1.0) + 0.75 * pi).abs() <= 4.5e-16);
        assert!((atan2(3f64.sqrt(), 1.0) - pi / 3.0).abs() <= 2.3e-16);
        assert!((atan2(1.0, 3f64.sqrt()) - pi / 6.0).abs() <= 1.2e-16);
        // Zeros and non-finite arguments: the standard library's answers.
        for (y, x) in [(0.0, -1.0), (-0.0, -1.0), (1.0, 0.0), (Real::INFINITY, 1.0)] {
            assert_eq!(atan2(y, x).to_bits(), y.atan2(x).to_bits());
        }
        assert!(atan2(Real::NAN, 1.0).is_nan());
    }

    #[test]
    fn pose_conversion_maps_points_identically() {
        let iso = Iso3::from_parts(na::Translation3::new(0.1, -0.2, 0.3), rpy(0.3, -0.7, 1.1));
        let pose = iso_to_pose(&iso);
        let p = Vec3::new(0.5, 0.25, -1.0);
        let a = iso.transform_point(&Point3::from(p)).coords;
        let b = from_glam(pose.transform_point(to_glam(&p)));
        assert!((a - b).norm() < 1e-12);
    }

    #[test]
    fn rpy_matches_urdf_convention() {
        // URDF: R = Rz(yaw) Ry(pitch) Rx(roll). Yaw of 90 deg maps x to y.
        let r = rpy(0.0, 0.0, std::f64::consts::FRAC_PI_2);
        let v = r * Vec3::x();
        assert!((v - Vec3::y()).norm() < 1e-12);
        let r = rpy(std::f64::consts::FRAC_PI_2, 0.0, 0.0);
        assert!((r * Vec3::y() - Vec3::z()).norm() < 1e-12);
    }
}
