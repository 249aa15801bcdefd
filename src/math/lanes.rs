//! Lanes of doubles behind one trait, so that a kernel is written once and runs on one value,
//! on four values in an array, or on four values in an AVX2 register.
//!
//! [`Lane`] is implemented by [`Real`] (one lane), [`L4`] (four lanes in an array, which the
//! compiler vectorises as it can) and, on x86-64, [`avx2::V`] (four lanes in a `__m256d`).
//! Every operation is the IEEE operation of each lane (no fused multiply-add, no reordering),
//! so a kernel generic over `T: Lane` gives each lane the bits of the one-value instantiation,
//! whichever type runs it. [`Lane::sin_cos`] is [`sin_cos`] lane by lane (the same
//! reduction and polynomials, the quadrant chosen without branches).
//!
//! Here too: [`sin_cos`] itself (fdlibm's polynomials, the same bits on every platform, which
//! every lane type shares), and the process's [`Simd`] level, which decides at run time
//! whether the AVX2 paths run.
//!
//! `max` and `min` follow the SSE rule for a NaN (the second operand is returned), which for
//! the constants passed second is [`f64::max`]'s and [`f64::min`]'s answer too.

// Lane-wise arithmetic reads best with lane indices.
#![allow(clippy::needless_range_loop)]

use std::ops::{Add, Mul, Sub};

/// The lanes' scalar (this module is the numeric layer under [`super::Real`]).
type Real = f64;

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
pub(crate) fn sin_cos_kernel<T: Lane>(x: T) -> (T, T, T) {
    // pi/2 split as fdlibm's pio2_1 (its first 33 bits) and pio2_1t (the rest).
    const PIO2_1: Real = 1.570_796_326_734_125_614_17;
    const PIO2_1T: Real = 6.077_100_506_506_192_249_32e-11;
    let c = T::splat;
    // Round to nearest by the 1.5 * 2^52 trick (no libm call).
    let rounded = x * c(std::f64::consts::FRAC_2_PI) + c(SIN_COS_ROUND);
    let k = rounded - c(SIN_COS_ROUND);
    // k * PIO2_1 is exact (k has at most 17 bits), so is the subtraction near a multiple.
    let r = (x - k * c(PIO2_1)) - k * c(PIO2_1T);
    let z = r * r;
    let sr = c(8.333_333_333_322_489_461_24e-3)
        + z * (c(-1.984_126_982_985_794_931_34e-4)
            + z * (c(2.755_731_370_707_006_767_89e-6)
                + z * (c(-2.505_076_025_340_686_341_95e-8)
                    + z * c(1.589_690_995_211_550_102_21e-10))));
    let s = r + z * r * (c(-1.666_666_666_666_663_243_48e-1) + z * sr);
    let cr = z
        * (c(4.166_666_666_666_660_190_37e-2)
            + z * (c(-1.388_888_888_887_410_957_49e-3)
                + z * (c(2.480_158_728_947_672_941_78e-5)
                    + z * (c(-2.755_731_435_139_066_330_35e-7)
                        + z * (c(2.087_572_321_298_174_827_90e-9)
                            + z * c(-1.135_964_755_778_819_482_65e-11))))));
    let hz = c(0.5) * z;
    let w = c(1.0) - hz;
    let cos = w + (((c(1.0) - w) - hz) + z * cr);
    (rounded, s, cos)
}

/// The widest lane group: four doubles (one AVX2 register).
pub(crate) const WIDTH: usize = 4;

/// How a lane type's coefficients are stored between calls: one value, or four in an array.
pub(crate) trait Store: Copy + PartialEq + std::fmt::Debug {
    /// Lanes held.
    const N: usize;
    /// Every lane `v`.
    fn splat(v: Real) -> Self;
    /// Lane `l` set to `v` (`l < N`).
    fn set(&mut self, l: usize, v: Real);
}

impl Store for Real {
    const N: usize = 1;
    #[inline(always)]
    fn splat(v: Real) -> Self {
        v
    }
    #[inline(always)]
    fn set(&mut self, l: usize, v: Real) {
        debug_assert_eq!(l, 0);
        *self = v;
    }
}

/// Four doubles, one per lane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct L4(pub(crate) [Real; WIDTH]);

impl Store for L4 {
    const N: usize = WIDTH;
    #[inline(always)]
    fn splat(v: Real) -> Self {
        L4([v; WIDTH])
    }
    #[inline(always)]
    fn set(&mut self, l: usize, v: Real) {
        self.0[l] = v;
    }
}

/// A lane group of doubles: the operations a kernel runs on each lane.
pub(crate) trait Lane:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self>
{
    /// Lanes.
    const N: usize;
    /// Where its coefficients are kept.
    type Store: Store;
    /// Every lane `v`.
    fn splat(v: Real) -> Self;
    /// The stored lanes.
    fn load(s: &Self::Store) -> Self;
    /// Lane `l` from `a[l]` (`l < N`).
    fn from_array(a: &[Real; WIDTH]) -> Self;
    /// Lane `l` into element `l` (`l < N`; the rest 0).
    fn to_array(self) -> [Real; WIDTH];
    /// Lane by lane `values[idx[l]]` (`idx.len() >= N`).
    fn gather(values: &[Real], idx: &[usize]) -> Self;
    /// Lane by lane the larger (the second operand for a NaN).
    fn max(self, o: Self) -> Self;
    /// Lane by lane the smaller (the second operand for a NaN).
    fn min(self, o: Self) -> Self;
    /// Bit `l` set where lane `l` of `self` exceeds `o`'s (ordered).
    fn gt_mask(self, o: Self) -> u32;
    /// [`sin_cos`] of every lane: the same bits.
    fn sin_cos(self) -> (Self, Self);
}

impl Lane for Real {
    const N: usize = 1;
    type Store = Real;
    #[inline(always)]
    fn splat(v: Real) -> Self {
        v
    }
    #[inline(always)]
    fn load(s: &Real) -> Self {
        *s
    }
    #[inline(always)]
    fn from_array(a: &[Real; WIDTH]) -> Self {
        a[0]
    }
    #[inline(always)]
    fn to_array(self) -> [Real; WIDTH] {
        [self, 0.0, 0.0, 0.0]
    }
    #[inline(always)]
    fn gather(values: &[Real], idx: &[usize]) -> Self {
        values[idx[0]]
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        if self > o {
            self
        } else {
            o
        }
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        if self < o {
            self
        } else {
            o
        }
    }
    #[inline(always)]
    fn gt_mask(self, o: Self) -> u32 {
        u32::from(self > o)
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        sin_cos(self)
    }
}

macro_rules! l4_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for L4 {
            type Output = L4;
            #[inline(always)]
            fn $f(self, o: L4) -> L4 {
                L4(std::array::from_fn(|i| self.0[i] $op o.0[i]))
            }
        }
    };
}
l4_op!(Add, add, +);
l4_op!(Sub, sub, -);
l4_op!(Mul, mul, *);

impl Lane for L4 {
    const N: usize = WIDTH;
    type Store = L4;
    #[inline(always)]
    fn splat(v: Real) -> Self {
        L4([v; WIDTH])
    }
    #[inline(always)]
    fn load(s: &L4) -> Self {
        *s
    }
    #[inline(always)]
    fn from_array(a: &[Real; WIDTH]) -> Self {
        L4(*a)
    }
    #[inline(always)]
    fn to_array(self) -> [Real; WIDTH] {
        self.0
    }
    #[inline(always)]
    fn gather(values: &[Real], idx: &[usize]) -> Self {
        L4(std::array::from_fn(|l| values[idx[l]]))
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        L4(std::array::from_fn(|l| {
            <Real as Lane>::max(self.0[l], o.0[l])
        }))
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        L4(std::array::from_fn(|l| {
            <Real as Lane>::min(self.0[l], o.0[l])
        }))
    }
    #[inline(always)]
    fn gt_mask(self, o: Self) -> u32 {
        (0..WIDTH).fold(0, |m, l| m | (u32::from(self.0[l] > o.0[l]) << l))
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        let (rounded, s, c) = sin_cos_kernel(self);
        let (mut s, mut c) = (s.0, c.0);
        for l in 0..WIDTH {
            (s[l], c[l]) = quadrant(rounded.0[l], s[l], c[l]);
        }
        let mut out = (L4(s), L4(c));
        if self.0.iter().any(|x| outside(*x)) {
            for l in 0..WIDTH {
                if outside(self.0[l]) {
                    (out.0 .0[l], out.1 .0[l]) = sin_cos(self.0[l]);
                }
            }
        }
        out
    }
}

/// Where [`sin_cos`] leaves its kernel for the standard library's (`|x| >= 1e5` or
/// NaN).
#[inline(always)]
fn outside(x: Real) -> bool {
    (x.abs() >= 1e5) | x.is_nan()
}

/// [`sin_cos`]'s quadrant without branches: the rounding trick leaves `k mod 4` in the
/// low bits of `rounded`; quadrant 1 swaps to `(c, -s)`, quadrant 2 negates both (sign-bit
/// flips, as `-` does).
#[inline(always)]
fn quadrant(rounded: Real, s: Real, c: Real) -> (Real, Real) {
    const SIGN: u64 = 1 << 63;
    let q = rounded.to_bits();
    let odd = (q & 1).wrapping_neg();
    let flip = (q & 2) << 62;
    let (sb, cb) = (s.to_bits(), c.to_bits());
    let s2 = (sb & !odd) | (cb & odd);
    let c2 = (cb & !odd) | ((sb ^ SIGN) & odd);
    (Real::from_bits(s2 ^ flip), Real::from_bits(c2 ^ flip))
}

/// Four lanes in an AVX2 register.
#[cfg(target_arch = "x86_64")]
pub(crate) mod avx2 {
    use super::{Lane, Real, L4, WIDTH};
    use std::arch::x86_64::*;
    use std::ops::{Add, Mul, Sub};

    /// Four doubles in a `__m256d`.
    ///
    /// Its operations call AVX2 intrinsics: a `V` is made only inside a function compiled
    /// with `#[target_feature(enable = "avx2")]` that runs where the processor has AVX2 (the
    /// callers check [`super::simd`]), into which its `#[inline(always)]` methods are
    /// inlined.
    #[derive(Clone, Copy)]
    pub(crate) struct V(__m256d);

    macro_rules! v_op {
        ($tr:ident, $f:ident, $intr:ident) => {
            impl $tr for V {
                type Output = V;
                #[inline(always)]
                fn $f(self, o: V) -> V {
                    // SAFETY: a `V` exists only where AVX2 runs (the type's docs).
                    V(unsafe { $intr(self.0, o.0) })
                }
            }
        };
    }
    v_op!(Add, add, _mm256_add_pd);
    v_op!(Sub, sub, _mm256_sub_pd);
    v_op!(Mul, mul, _mm256_mul_pd);

    impl Lane for V {
        const N: usize = WIDTH;
        type Store = L4;
        #[inline(always)]
        fn splat(v: Real) -> Self {
            // SAFETY: as for every `V` (the type's docs).
            V(unsafe { _mm256_set1_pd(v) })
        }
        #[inline(always)]
        fn load(s: &L4) -> Self {
            Self::from_array(&s.0)
        }
        #[inline(always)]
        fn from_array(a: &[Real; WIDTH]) -> Self {
            // SAFETY: `a` holds the four doubles read; AVX2 as for every `V`.
            V(unsafe { _mm256_loadu_pd(a.as_ptr()) })
        }
        #[inline(always)]
        fn to_array(self) -> [Real; WIDTH] {
            let mut out = [0.0; WIDTH];
            // SAFETY: `out` holds the four doubles written; AVX2 as for every `V`.
            unsafe { _mm256_storeu_pd(out.as_mut_ptr(), self.0) };
            out
        }
        #[inline(always)]
        fn gather(values: &[Real], idx: &[usize]) -> Self {
            let a = [
                values[idx[0]],
                values[idx[1]],
                values[idx[2]],
                values[idx[3]],
            ];
            Self::from_array(&a)
        }
        #[inline(always)]
        fn max(self, o: Self) -> Self {
            // SAFETY: as for every `V`.
            V(unsafe { _mm256_max_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn min(self, o: Self) -> Self {
            // SAFETY: as for every `V`.
            V(unsafe { _mm256_min_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn gt_mask(self, o: Self) -> u32 {
            // SAFETY: as for every `V`.
            unsafe { _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_GT_OQ>(self.0, o.0)) as u32 }
        }
        #[inline(always)]
        fn sin_cos(self) -> (Self, Self) {
            let (rounded, s, c) = super::sin_cos_kernel(self);
            // `super::quadrant`, lane by lane.
            // SAFETY: as for every `V`.
            let mut out = unsafe {
                let q = _mm256_castpd_si256(rounded.0);
                let one = _mm256_set1_epi64x(1);
                let odd = _mm256_sub_epi64(_mm256_setzero_si256(), _mm256_and_si256(q, one));
                let flip = _mm256_slli_epi64::<62>(_mm256_and_si256(q, _mm256_set1_epi64x(2)));
                let (sb, cb) = (_mm256_castpd_si256(s.0), _mm256_castpd_si256(c.0));
                let sign = _mm256_set1_epi64x(i64::MIN);
                let s2 = _mm256_or_si256(_mm256_andnot_si256(odd, sb), _mm256_and_si256(cb, odd));
                let c2 = _mm256_or_si256(
                    _mm256_andnot_si256(odd, cb),
                    _mm256_and_si256(_mm256_xor_si256(sb, sign), odd),
                );
                (
                    V(_mm256_castsi256_pd(_mm256_xor_si256(s2, flip))),
                    V(_mm256_castsi256_pd(_mm256_xor_si256(c2, flip))),
                )
            };
            // `|x| >= 1e5` or NaN: not-less-than, unordered.
            // SAFETY: as for every `V`.
            let far = unsafe {
                let abs = _mm256_andnot_pd(_mm256_set1_pd(-0.0), self.0);
                _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_NLT_UQ>(abs, _mm256_set1_pd(1e5)))
            };
            if far != 0 {
                let (xs, mut ss, mut cs) = (self.to_array(), out.0.to_array(), out.1.to_array());
                for l in 0..WIDTH {
                    if super::outside(xs[l]) {
                        (ss[l], cs[l]) = super::sin_cos(xs[l]);
                    }
                }
                out = (Self::from_array(&ss), Self::from_array(&cs));
            }
            out
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every lane type gives `math::sin_cos`'s bits, over angles from 0 to a thousand
    /// radians, the quadrant boundaries, and arguments outside the kernel's range.
    #[test]
    fn sin_cos_of_every_lane_type_is_the_scalar_bits() {
        let mut xs: Vec<Real> = (0..20_000).map(|i| (i as Real - 10_000.0) * 0.05).collect();
        let h = std::f64::consts::FRAC_PI_2;
        xs.extend((-8..=8).map(|k| k as Real * h));
        xs.extend([1e5, -1e5, 3e7, Real::NAN, Real::INFINITY, -0.0, 0.0]);
        while xs.len() % WIDTH != 0 {
            xs.push(0.25);
        }
        let bits = |(s, c): (Real, Real)| (s.to_bits(), c.to_bits());
        for chunk in xs.chunks(WIDTH) {
            let a: [Real; WIDTH] = std::array::from_fn(|l| chunk[l]);
            let (s, c) = L4(a).sin_cos();
            for l in 0..WIDTH {
                let want = bits(sin_cos(a[l]));
                assert_eq!(bits((s.0[l], c.0[l])), want, "{}", a[l]);
                assert_eq!(bits(<Real as Lane>::sin_cos(a[l])), want);
            }
        }
        if skip_without_simd("sin_cos_of_every_lane_type_is_the_scalar_bits") {
            return;
        }
        #[cfg(target_arch = "x86_64")]
        {
            /// # Safety
            /// The processor must have AVX2.
            #[target_feature(enable = "avx2")]
            unsafe fn simd(a: &[Real; WIDTH]) -> ([Real; WIDTH], [Real; WIDTH]) {
                let (s, c) = avx2::V::from_array(a).sin_cos();
                (s.to_array(), c.to_array())
            }
            for chunk in xs.chunks(WIDTH) {
                let a: [Real; WIDTH] = std::array::from_fn(|l| chunk[l]);
                // SAFETY: `skip_without_simd` returned false: the processor has AVX2.
                let (s, c) = unsafe { simd(&a) };
                for l in 0..WIDTH {
                    assert_eq!(bits((s[l], c[l])), bits(sin_cos(a[l])));
                }
            }
        }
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

    /// `max` and `min` return the second operand for a NaN in every lane type, and the
    /// ordered comparison is false for it.
    #[test]
    fn max_min_and_the_comparison_follow_the_sse_rule() {
        let nan = Real::NAN;
        let bits = |x: Real| x.to_bits();
        assert_eq!(bits(<Real as Lane>::max(nan, 0.0)), bits(0.0));
        assert_eq!(bits(<Real as Lane>::min(nan, 1.0)), bits(1.0));
        assert_eq!(bits(<Real as Lane>::max(2.0, 0.0)), bits(2.0));
        assert_eq!(bits(<Real as Lane>::min(0.5, 1.0)), bits(0.5));
        let a = L4([nan, -1.0, 0.5, 3.0]);
        let clamped = a
            .max(<L4 as Lane>::splat(0.0))
            .min(<L4 as Lane>::splat(1.0));
        assert_eq!(clamped.0.map(bits), [0.0, 0.0, 0.5, 1.0].map(bits));
        assert_eq!(a.gt_mask(<L4 as Lane>::splat(0.0)), 0b1100);
    }
}
