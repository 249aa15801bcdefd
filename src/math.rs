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

/// The vector instructions the SIMD kernels (the hand's lanes, the epsilon search's
/// supports) may use: the widest the processor has, or none where the environment variable
/// [`PORTABLE_ENV`] is set to anything but `0` or nothing when the process first asks, so a
/// run can be checked against the portable paths (the same bits: tested end to end).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Simd {
    /// The portable paths only.
    None,
    /// AVX2 (256-bit).
    Avx2,
    /// AVX-512F (512-bit) and AVX2.
    Avx512,
}

/// The environment variable that keeps every computation on its portable path: set to
/// anything but `0` (or nothing) when a process first poses a hand or searches an epsilon,
/// no SIMD kernel runs; the results are the same bits.
///
/// ```
/// assert_eq!(graspswarm::math::PORTABLE_ENV, "GRASPSWARM_PORTABLE");
/// ```
pub const PORTABLE_ENV: &str = "GRASPSWARM_PORTABLE";

/// For a test that checks a SIMD kernel against its portable path: true (with a line on
/// stderr saying the check was skipped and why) when this process runs no SIMD kernel, so the
/// comparison would compare the portable path with itself.
#[cfg(test)]
pub(crate) fn skip_without_simd(test: &str) -> bool {
    let none = simd() == Simd::None;
    if none {
        eprintln!("{test}: skipped, this processor has no AVX2 (or GRASPSWARM_PORTABLE is set)");
    }
    none
}

/// The [`Simd`] level of this process (decided once).
#[inline]
pub(crate) fn simd() -> Simd {
    static LEVEL: std::sync::OnceLock<Simd> = std::sync::OnceLock::new();
    *LEVEL.get_or_init(|| {
        let portable = std::env::var_os(PORTABLE_ENV).is_some_and(|v| !v.is_empty() && v != "0");
        if portable {
            return Simd::None;
        }
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f")
                && std::arch::is_x86_feature_detected!("avx2")
            {
                return Simd::Avx512;
            }
            if std::arch::is_x86_feature_detected!("avx2") {
                return Simd::Avx2;
            }
        }
        Simd::None
    })
}

/// True when every component is finite.
#[inline]
pub fn finite3(v: &Vec3) -> bool {
    v.x.is_finite() && v.y.is_finite() && v.z.is_finite()
}

/// `(sin x, cos x)` without libm: a Cody-Waite reduction by pi/2 and the minimax
/// polynomials of fdlibm's `__kernel_sin` and `__kernel_cos` on `[-pi/4, pi/4]` (errors below
/// one ulp there), so forward kinematics costs a third of a libm `sincos` per joint and
/// gives the same bits on every platform. Arguments beyond `|x| < 1e5` (never a joint
/// angle) go to the standard library.
///
/// ```
/// let (s, c) = graspswarm::math::sin_cos(std::f64::consts::FRAC_PI_6);
/// assert!((s - 0.5).abs() < 1e-16 && (c - 0.75f64.sqrt()).abs() < 2e-16);
/// ```
#[inline]
pub fn sin_cos(x: Real) -> (Real, Real) {
    if x.abs() >= 1e5 || x.is_nan() {
        return x.sin_cos();
    }
    let (rounded, s, c) = sin_cos_kernel(x);
    match (rounded - SIN_COS_ROUND) as i64 & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// The rounding constant of [`sin_cos_kernel`] (1.5 2^52): `x 2/pi + ROUND` holds the nearest
/// integer `k` to `x 2/pi` in its low bits, and `- ROUND` gives `k`.
pub(crate) const SIN_COS_ROUND: Real = 6_755_399_441_055_744.0;

/// [`sin_cos`] before its quadrant: `(x 2/pi + ROUND, sin r, cos r)` with `r = x - k pi/2`,
/// for `|x| < 1e5`. Generic so that the hand's SIMD lanes run the very same operations.
#[inline(always)]
#[allow(clippy::excessive_precision)] // fdlibm's coefficients as it prints them
pub(crate) fn sin_cos_kernel<T>(x: T) -> (T, T, T)
where
    T: Copy
        + std::ops::Add<T, Output = T>
        + std::ops::Sub<T, Output = T>
        + std::ops::Mul<T, Output = T>
        + std::ops::Add<Real, Output = T>
        + std::ops::Sub<Real, Output = T>
        + std::ops::Mul<Real, Output = T>,
    Real:
        std::ops::Add<T, Output = T> + std::ops::Sub<T, Output = T> + std::ops::Mul<T, Output = T>,
{
    // pi/2 split as fdlibm's pio2_1 (its first 33 bits) and pio2_1t (the rest).
    const PIO2_1: Real = 1.570_796_326_734_125_614_17;
    const PIO2_1T: Real = 6.077_100_506_506_192_249_32e-11;
    // Round to nearest by the 1.5 * 2^52 trick (no libm call).
    let rounded = x * std::f64::consts::FRAC_2_PI + SIN_COS_ROUND;
    let k = rounded - SIN_COS_ROUND;
    // k * PIO2_1 is exact (k has at most 17 bits), so is the subtraction near a multiple.
    let r = (x - k * PIO2_1) - k * PIO2_1T;
    let z = r * r;
    let sr = 8.333_333_333_322_489_461_24e-3
        + z * (-1.984_126_982_985_794_931_34e-4
            + z * (2.755_731_370_707_006_767_89e-6
                + z * (-2.505_076_025_340_686_341_95e-8 + z * 1.589_690_995_211_550_102_21e-10)));
    let s = r + z * r * (-1.666_666_666_666_663_243_48e-1 + z * sr);
    let cr = z
        * (4.166_666_666_666_660_190_37e-2
            + z * (-1.388_888_888_887_410_957_49e-3
                + z * (2.480_158_728_947_672_941_78e-5
                    + z * (-2.755_731_435_139_066_330_35e-7
                        + z * (2.087_572_321_298_174_827_90e-9
                            + z * -1.135_964_755_778_819_482_65e-11)))));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    let c = w + (((1.0 - w) - hz) + z * cr);
    (rounded, s, c)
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
    fn sin_cos_agrees_with_libm_to_an_ulp_and_is_exact_at_the_quadrants() {
        let mut worst: Real = 0.0;
        for i in -200_000..=200_000 {
            let x = i as Real * 1e-4 * std::f64::consts::PI; // [-20 pi, 20 pi]
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            worst = worst.max((s - s0).abs()).max((c - c0).abs());
        }
        assert!(worst <= 2.3e-16, "worst difference {worst:e}");
        // Hand values: the quadrants and pi/3, pi/4.
        let (s, c) = sin_cos(0.0);
        assert_eq!(
            (s.to_bits(), c.to_bits()),
            (0.0f64.to_bits(), 1.0f64.to_bits())
        );
        let (s, c) = sin_cos(std::f64::consts::FRAC_PI_2);
        assert!((s - 1.0).abs() <= 1.2e-16 && c.abs() <= 1e-16);
        let (s, c) = sin_cos(-std::f64::consts::PI);
        assert!(s.abs() <= 2e-16 && (c + 1.0).abs() <= 1.2e-16);
        let (s, c) = sin_cos(std::f64::consts::FRAC_PI_3);
        assert!((s - 0.75f64.sqrt()).abs() <= 1.2e-16 && (c - 0.5).abs() <= 1.2e-16);
        let (s, c) = sin_cos(-std::f64::consts::FRAC_PI_4);
        let h = 0.5f64.sqrt();
        assert!((s + h).abs() <= 1.2e-16 && (c - h).abs() <= 1.2e-16);
        // Large and non-finite arguments take the standard library's path.
        assert_eq!(sin_cos(3e5).0.to_bits(), 3e5f64.sin().to_bits());
        assert!(sin_cos(Real::NAN).0.is_nan() && sin_cos(Real::INFINITY).1.is_nan());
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
