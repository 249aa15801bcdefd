//! Forward kinematics of up to four fingers at once, one finger per lane of fixed-width
//! arrays, for consecutive fingers that are chains of the same number of Denavit-Hartenberg
//! joints (the paper's hand: the thumb and three fingers together, the little finger alone).
//!
//! Where the processor has AVX2 (checked at run time) a kernel in its intrinsics poses the
//! four lanes in one register each. Elsewhere the portable lanes (arrays the compiler
//! vectorises as it can) do the same. A finger posed alone (the little finger, a redrawn
//! finger) has its own AVX2 kernel, its quaternion in one register and its position in
//! another, and with the lanes it maps the fingertip from the last frame still in registers.
//! Every lane performs exactly the operations of the one-finger path
//! ([`super::Hand::forward_finger_unchecked`]: the same products and sums in the same order, no
//! fused multiply-add), so the frames are the same bits whichever path computes them, and a
//! search's results do not depend on which fingers were posed together (tested).
//!
//! Given a [`Probe`] (a ball: the object's bounding sphere widened by the contact
//! tolerance), the lanes also measure each link's one ball or capsule against it while its
//! frame is still in registers, so that detection skips the links beyond without testing
//! them. A finger posed alone has its links measured one at a time by the same operations, so
//! the same bits.
//!
//! The AVX2 kernel computes the sines and cosines of a block of joints before chaining their
//! frames, so that the processor overlaps those independent polynomials with the chain.

// Lane-wise arithmetic reads best with lane indices.
#![allow(clippy::needless_range_loop)]

use super::frames::TipFrame;
use super::model::{Finger, Geometry, JointFrame};
use crate::math::Vec3;
use crate::math::{Iso3, Real, Rot3};
use nalgebra as na;

/// Fingers posed together: four, so that a frame (seven values) and the temporaries of a
/// joint step fit the sixteen AVX2 registers.
pub(crate) const LANES: usize = 4;

/// Whether the AVX2 kernels may run: the processor has AVX2 and the process was not asked to
/// keep to the portable paths ([`crate::math::simd`]).
#[cfg(target_arch = "x86_64")]
#[inline]
pub(crate) fn has_avx2() -> bool {
    crate::math::simd() >= crate::math::Simd::Avx2
}

/// One value per finger.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct L(pub(crate) [Real; LANES]);

impl L {
    #[inline(always)]
    pub(crate) fn splat(v: Real) -> L {
        L([v; LANES])
    }
    #[inline(always)]
    fn map2(self, o: L, f: impl Fn(Real, Real) -> Real) -> L {
        L(std::array::from_fn(|i| f(self.0[i], o.0[i])))
    }
    /// Bit `l` set where lane `l` of `self` exceeds `o`'s.
    #[inline(always)]
    fn gt_mask(self, o: L) -> u32 {
        (0..LANES).fold(0, |m, l| m | (u32::from(self.0[l] > o.0[l]) << l))
    }
}

macro_rules! lane_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl std::ops::$tr for L {
            type Output = L;
            #[inline(always)]
            fn $f(self, o: L) -> L {
                self.map2(o, |a, b| a $op b)
            }
        }
        impl std::ops::$tr<Real> for L {
            type Output = L;
            #[inline(always)]
            fn $f(self, o: Real) -> L {
                self.map2(L::splat(o), |a, b| a $op b)
            }
        }
        impl std::ops::$tr<L> for Real {
            type Output = L;
            #[inline(always)]
            fn $f(self, o: L) -> L {
                L::splat(self).map2(o, |a, b| a $op b)
            }
        }
    };
}
lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);

impl std::ops::Neg for L {
    type Output = L;
    #[inline(always)]
    fn neg(self) -> L {
        L(self.0.map(|a| -a))
    }
}

/// One joint of every finger.
#[derive(Debug, Clone, PartialEq)]
struct JointLanes {
    a: L,
    d: L,
    theta: L,
    /// `(cos, sin)` of half the twist.
    cb: L,
    sb: L,
    offset: L,
    ratio: L,
    dof: [usize; LANES],
    /// The link's one ball or capsule, for a [`Probe`]: its core segment from `ca` along
    /// `cab` (link frame), `1 / |cab|^2` (0 for a ball) and its radius; bit `l` of `geom` set
    /// when lane `l`'s link has exactly one geometry and it is a ball or a capsule.
    ca: [L; 3],
    cab: [L; 3],
    inv_l2: L,
    cr: L,
    geom: u32,
}

/// Up to [`LANES`] consecutive fingers posed together: chains of the same number of DH
/// joints.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Group {
    /// Its first finger and first joint (flat order); finger `first + l` has the joints
    /// `first_joint + l n..first_joint + (l + 1) n`.
    pub(super) first: usize,
    first_joint: usize,
    pub(super) fingers: usize,
    joints: Vec<JointLanes>,
    /// The fingertip sites (point, normal) of the lanes' fingers, last link frame.
    tip_point: [L; 3],
    tip_normal: [L; 3],
}

/// The hand's fingers in groups of [`LANES`] consecutive ones; a group whose fingers are
/// chains of the same number of DH joints is posed together (a finger left alone, or in a
/// group that does not fit, one at a time).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct LanePlan {
    pub(super) groups: Vec<Group>,
}

impl LanePlan {
    /// `None` when no group fits. Unused lanes pose a zero-length chain.
    pub(crate) fn new(fingers: &[Finger], half_twist: &[(Real, Real)]) -> Option<LanePlan> {
        let groups: Vec<Group> = fingers
            .chunks(LANES)
            .enumerate()
            .filter_map(|(g, chunk)| Group::new(g * LANES, chunk, half_twist))
            .collect();
        (!groups.is_empty()).then_some(LanePlan { groups })
    }
}

impl Group {
    fn new(first: usize, fingers: &[Finger], half_twist: &[(Real, Real)]) -> Option<Group> {
        let n = fingers.first()?.joints.len();
        if fingers.len() < 2 || n == 0 {
            return None;
        }
        if fingers.iter().any(|f| {
            f.joints.len() != n
                || f.joints
                    .iter()
                    .any(|j| !matches!(j.frame, JointFrame::Dh { .. }))
        }) {
            return None;
        }
        let joints = (0..n)
            .map(|k| {
                let mut jl = JointLanes {
                    a: L::splat(0.0),
                    d: L::splat(0.0),
                    theta: L::splat(0.0),
                    cb: L::splat(1.0),
                    sb: L::splat(0.0),
                    offset: L::splat(0.0),
                    ratio: L::splat(0.0),
                    dof: [0; LANES],
                    ca: [L::splat(0.0); 3],
                    cab: [L::splat(0.0); 3],
                    inv_l2: L::splat(0.0),
                    cr: L::splat(0.0),
                    geom: 0,
                };
                for (l, f) in fingers.iter().enumerate() {
                    let j = &f.joints[k];
                    if let JointFrame::Dh { a, d, theta, .. } = j.frame {
                        (jl.a.0[l], jl.d.0[l], jl.theta.0[l]) = (a, d, theta);
                    }
                    if let Some(core) = Core::of(&j.geometry) {
                        for c in 0..3 {
                            (jl.ca[c].0[l], jl.cab[c].0[l]) = (core.ca[c], core.cab[c]);
                        }
                        (jl.inv_l2.0[l], jl.cr.0[l]) = (core.inv_l2, core.cr);
                        jl.geom |= 1 << l;
                    }
                    (jl.cb.0[l], jl.sb.0[l]) = half_twist[f.first_joint + k];
                    (jl.offset.0[l], jl.ratio.0[l]) = (j.drive.offset, j.drive.ratio);
                    jl.dof[l] = j.drive.dof;
                }
                jl
            })
            .collect();
        let (mut tip_point, mut tip_normal) = ([L::splat(0.0); 3], [L::splat(0.0); 3]);
        for (l, f) in fingers.iter().enumerate() {
            for c in 0..3 {
                tip_point[c].0[l] = f.tip.point[c];
                tip_normal[c].0[l] = f.tip.normal[c];
            }
        }
        Some(Group {
            first,
            first_joint: fingers[0].first_joint,
            fingers: fingers.len(),
            joints,
            tip_point,
            tip_normal,
        })
    }
}

/// [`crate::math::sin_cos`] lane by lane: the same reduction and polynomials, the quadrant
/// chosen per lane without branches (the rounding trick leaves `k mod 4` in the low bits of
/// `x 2/pi + 1.5 2^52`). Lanes beyond its range are recomputed by it.
#[inline(always)]
fn sin_cos(x: L) -> (L, L) {
    const SIGN: u64 = 1 << 63;
    let (rounded, s, c) = crate::math::sin_cos_kernel(x);
    // Quadrant 1 swaps to (c, -s); quadrant 2 negates both (sign-bit flips, as `-` does).
    let mut out = (s, c);
    for i in 0..LANES {
        let q = rounded.0[i].to_bits();
        let odd = (q & 1).wrapping_neg();
        let flip = (q & 2) << 62;
        let (sb, cb) = (s.0[i].to_bits(), c.0[i].to_bits());
        let s2 = (sb & !odd) | (cb & odd);
        let c2 = (cb & !odd) | ((sb ^ SIGN) & odd);
        out.0 .0[i] = Real::from_bits(s2 ^ flip);
        out.1 .0[i] = Real::from_bits(c2 ^ flip);
    }
    // The scalar path's own test (`|x| >= 1e5` or NaN).
    let outside = |v: Real| (v.abs() >= 1e5) | v.is_nan();
    let any = x.0.iter().fold(false, |a, v| a | outside(*v));
    if any {
        for i in 0..LANES {
            if outside(x.0[i]) {
                (out.0 .0[i], out.1 .0[i]) = crate::math::sin_cos(x.0[i]);
            }
        }
    }
    out
}

/// A link's one ball or capsule as a probe measures it: its core segment from `ca` along
/// `cab` (link frame), `1 / |cab|^2` (0 for a ball) and its radius.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Core {
    ca: Vec3,
    cab: Vec3,
    inv_l2: Real,
    cr: Real,
}

impl Core {
    /// The core of [`measurable`] geometry (what detection relies on for the links of a
    /// finger with [`MEASURED`]).
    pub(crate) fn of(geometry: &[Geometry]) -> Option<Core> {
        let core = match geometry {
            [Geometry::Capsule { a, b, radius }] => Some((a, b, radius)),
            [Geometry::Sphere { center, radius }] => Some((center, center, radius)),
            _ => None,
        };
        debug_assert_eq!(core.is_some(), measurable(geometry));
        let (a, b, radius) = core?;
        let ab = b - a;
        let l2 = ab.norm_squared();
        Some(Core {
            ca: *a,
            cab: ab,
            inv_l2: if l2 > 0.0 { 1.0 / l2 } else { 0.0 },
            cr: *radius,
        })
    }

    /// Whether this core at link frame `t` lies beyond the probe: [`probe_far`]'s operations
    /// for one link (the same bits as a lane's).
    #[inline]
    pub(super) fn far(&self, t: &Iso3, probe: &Probe) -> bool {
        let q = t.rotation.quaternion();
        let p = &t.translation.vector;
        let frame = ([q.w, q.i, q.j, q.k], [p.x, p.y, p.z]);
        let core = (
            [self.ca.x, self.ca.y, self.ca.z],
            [self.cab.x, self.cab.y, self.cab.z],
        );
        // `max` then `min` as the lanes do (`clamp` would keep a NaN).
        #[allow(clippy::manual_clamp)]
        let unit = |t: Real| t.max(0.0).min(1.0);
        let c = &probe.center;
        let d2 = core_distance2(frame, [c.x, c.y, c.z], core, self.inv_l2, unit);
        let reach = self.cr + probe.radius;
        d2 > reach * reach
    }
}

/// The squared distance from the world point `center` to a link's core segment (from `ca`
/// along `cab`, link frame; `inv_l2` is `1 / |cab|^2`, 0 for a ball) at the link frame
/// `(w, x, y, z), p`: the centre into the link frame by the conjugate rotation
/// (`v - w s + u x s` with `s = 2 u x v`), the closest point's parameter `unit`-clamped. One
/// value or a lane of each (the same operations, so the same bits).
#[inline(always)]
fn core_distance2<T>(
    ([w, ux, uy, uz], p): ([T; 4], [T; 3]),
    center: [T; 3],
    (ca, cab): ([T; 3], [T; 3]),
    inv_l2: T,
    unit: impl Fn(T) -> T,
) -> T
where
    T: Copy
        + std::ops::Add<T, Output = T>
        + std::ops::Sub<T, Output = T>
        + std::ops::Mul<T, Output = T>,
    Real: std::ops::Mul<T, Output = T>,
{
    let v = [center[0] - p[0], center[1] - p[1], center[2] - p[2]];
    let (sx, sy, sz) = (
        2.0 * (uy * v[2] - uz * v[1]),
        2.0 * (uz * v[0] - ux * v[2]),
        2.0 * (ux * v[1] - uy * v[0]),
    );
    let local = [
        v[0] - w * sx + (uy * sz - uz * sy),
        v[1] - w * sy + (uz * sx - ux * sz),
        v[2] - w * sz + (ux * sy - uy * sx),
    ];
    let ac = [local[0] - ca[0], local[1] - ca[1], local[2] - ca[2]];
    let along = ac[0] * cab[0] + ac[1] * cab[1] + ac[2] * cab[2];
    let tt = unit(along * inv_l2);
    let d = [
        ac[0] - cab[0] * tt,
        ac[1] - cab[1] * tt,
        ac[2] - cab[2] * tt,
    ];
    d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
}

/// Set in a finger's word of [`super::Hand::forward_fingers_probed`]'s `far` when the lanes
/// measured the finger's links against the probe (bit 63: no finger has that many joints).
pub(crate) const MEASURED: u64 = 1 << 63;

/// Whether the lanes measure a link of this geometry against a probe: exactly one ball or
/// capsule (the geometry the lanes hold as a core segment and a radius).
pub(crate) fn measurable(geometry: &[Geometry]) -> bool {
    matches!(
        geometry,
        [Geometry::Capsule { .. }] | [Geometry::Sphere { .. }]
    )
}

/// A ball the fingers' link geometry is measured against as the lanes pose it
/// ([`super::Hand::forward_fingers_probed`]): a link whose one ball or capsule lies farther than
/// `radius` from `center` (the distance from `center` to its core segment, less its radius,
/// exceeds `radius`) is reported far.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Probe {
    center: Vec3,
    radius: Real,
}

impl Probe {
    /// A probe; `None` unless the centre is finite and the radius finite and at least 0.
    pub(crate) fn new(center: Vec3, radius: Real) -> Option<Probe> {
        (center.iter().all(|c| c.is_finite()) && radius.is_finite() && radius >= 0.0)
            .then_some(Probe { center, radius })
    }
}

/// The lanes (of `geom`) whose link geometry, at the frame `t` of joint `j`, lies beyond the
/// probe: in the link frame (the conjugate rotation of the centre, `v - w s + u x s` with
/// `s = 2 u x v`), the squared distance to the core segment against the squared reach.
#[inline(always)]
fn probe_far(j: &JointLanes, t: &FrameLanes, probe: &Probe) -> u32 {
    let c = probe.center;
    let center = [L::splat(c.x), L::splat(c.y), L::splat(c.z)];
    let unit = |t: L| {
        t.map2(L::splat(0.0), Real::max)
            .map2(L::splat(1.0), Real::min)
    };
    let frame = ([t.w, t.x, t.y, t.z], t.p);
    let d2 = core_distance2(frame, center, (j.ca, j.cab), j.inv_l2, unit);
    let reach = j.cr + probe.radius;
    d2.gt_mask(reach * reach) & j.geom
}

/// Where a pass of the lanes writes: the links and joint values (flat joint order) and, with
/// a probe, the far links of every finger (bit `k`: the link after joint `k`).
pub(super) struct Out<'a> {
    pub(super) links: &'a mut [Iso3],
    pub(super) values: &'a mut [Real],
    pub(super) far: &'a mut [u64],
    /// The fingertips (the AVX2 kernel writes them; the portable lanes leave them).
    pub(super) tips: &'a mut [TipFrame],
}

/// A pass of the lanes: the lanes in `changed` are written, and measured against the probe.
#[derive(Clone, Copy)]
pub(super) struct Pass {
    pub(super) changed: u32,
    pub(super) probe: Option<Probe>,
}

/// A frame per lane: quaternion `(w, x, y, z)` and translation.
#[derive(Clone, Copy)]
struct FrameLanes {
    w: L,
    x: L,
    y: L,
    z: L,
    p: [L; 3],
}

/// The chain of every lane; writes the links (and joint values) of the fingers in `changed`.
#[inline(always)]
pub(super) fn forward_body(plan: &Group, dofs: &[Real], bases: &[Iso3], pass: Pass, out: Out<'_>) {
    let changed = pass.changed;
    let mut t = FrameLanes {
        w: L::splat(1.0),
        x: L::splat(0.0),
        y: L::splat(0.0),
        z: L::splat(0.0),
        p: [L::splat(0.0); 3],
    };
    for (l, b) in bases.iter().enumerate().take(plan.fingers) {
        let q = b.rotation.quaternion();
        (t.w.0[l], t.x.0[l], t.y.0[l], t.z.0[l]) = (q.w, q.i, q.j, q.k);
        for c in 0..3 {
            t.p[c].0[l] = b.translation.vector[c];
        }
    }
    let n = plan.joints.len();
    for (k, j) in plan.joints.iter().enumerate() {
        let q = j.offset + j.ratio * L(std::array::from_fn(|l| dofs[j.dof[l]]));
        // `dh_step`, lane by lane.
        let angle = j.theta + q;
        let (sh, ch) = sin_cos(angle * L::splat(0.5));
        let (ct, st) = (ch * ch - sh * sh, 2.0 * sh * ch);
        let (jw, jx, jy, jz) = (ch * j.cb, ch * j.sb, sh * j.sb, sh * j.cb);
        let (w, x, y, z) = (t.w, t.x, t.y, t.z);
        let nw = w * jw - x * jx - y * jy - z * jz;
        let nx = w * jx + x * jw + y * jz - z * jy;
        let ny = w * jy - x * jz + y * jw + z * jx;
        let nz = w * jz + x * jy - y * jx + z * jw;
        let (vx, vy, vz) = (j.a * ct, j.a * st, j.d);
        let (sx, sy, sz) = (
            2.0 * (y * vz - z * vy),
            2.0 * (z * vx - x * vz),
            2.0 * (x * vy - y * vx),
        );
        let p = t.p;
        let moved = [
            p[0] + vx + w * sx + (y * sz - z * sy),
            p[1] + vy + w * sy + (z * sx - x * sz),
            p[2] + vz + w * sz + (x * sy - y * sx),
        ];
        t = FrameLanes {
            w: nw,
            x: nx,
            y: ny,
            z: nz,
            p: moved,
        };
        let far = match &pass.probe {
            Some(probe) if j.geom & changed != 0 => probe_far(j, &t, probe),
            _ => 0,
        };
        for l in 0..plan.fingers {
            if changed & (1 << l) != 0 {
                let i = plan.first_joint + l * n + k;
                if far != 0 {
                    out.far[plan.first + l] |= u64::from(far >> l & 1) << k;
                }
                out.values[i] = q.0[l];
                out.links[i] = Iso3::from_parts(
                    na::Translation3::new(moved[0].0[l], moved[1].0[l], moved[2].0[l]),
                    Rot3::new_unchecked(na::Quaternion::new(nw.0[l], nx.0[l], ny.0[l], nz.0[l])),
                );
            }
        }
    }
}

/// [`forward_body`] in AVX2 intrinsics (the compiler pairs the portable lanes two by two):
/// the same operations in the same order, so the same bits (tested against both).
#[cfg(target_arch = "x86_64")]
pub(super) mod avx2 {
    use super::{
        na, Finger, Group, Iso3, JointFrame, JointLanes, Out, Pass, Probe, Real, Rot3, TipFrame, L,
        LANES,
    };
    use crate::math::Vec3;
    use std::arch::x86_64::*;

    #[inline]
    #[target_feature(enable = "avx2")]
    fn set(v: Real) -> __m256d {
        _mm256_set1_pd(v)
    }
    #[inline]
    #[target_feature(enable = "avx2")]
    fn ld(l: &L) -> __m256d {
        _mm256_setr_pd(l.0[0], l.0[1], l.0[2], l.0[3])
    }
    #[inline]
    #[target_feature(enable = "avx2")]
    fn lanes(v: __m256d) -> [Real; LANES] {
        let mut out = [0.0; LANES];
        // SAFETY: `out` holds exactly the four doubles the store writes.
        unsafe { _mm256_storeu_pd(out.as_mut_ptr(), v) };
        out
    }
    #[inline]
    #[target_feature(enable = "avx2")]
    fn add(a: __m256d, b: __m256d) -> __m256d {
        _mm256_add_pd(a, b)
    }
    #[inline]
    #[target_feature(enable = "avx2")]
    fn sub(a: __m256d, b: __m256d) -> __m256d {
        _mm256_sub_pd(a, b)
    }
    #[inline]
    #[target_feature(enable = "avx2")]
    fn mul(a: __m256d, b: __m256d) -> __m256d {
        _mm256_mul_pd(a, b)
    }
    #[inline]
    #[target_feature(enable = "avx2")]
    fn max(a: __m256d, b: __m256d) -> __m256d {
        _mm256_max_pd(a, b)
    }
    #[inline]
    #[target_feature(enable = "avx2")]
    fn min(a: __m256d, b: __m256d) -> __m256d {
        _mm256_min_pd(a, b)
    }

    /// A 3-vector's components `(y, z, x)` in lanes 0-2 (lane 3 kept).
    #[inline]
    #[target_feature(enable = "avx2")]
    fn yzx(v: __m256d) -> __m256d {
        _mm256_permute4x64_pd::<0b11_00_10_01>(v)
    }
    /// A 3-vector's components `(z, x, y)` in lanes 0-2 (lane 3 kept).
    #[inline]
    #[target_feature(enable = "avx2")]
    fn zxy(v: __m256d) -> __m256d {
        _mm256_permute4x64_pd::<0b11_01_00_10>(v)
    }
    /// The cross product of the 3-vectors in lanes 0-2, component by component as
    /// nalgebra's `cross` (`u.y v.z - u.z v.y`, ...); lane 3 is `u3 v3 - u3 v3`.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn cross(u: __m256d, v: __m256d) -> __m256d {
        sub(mul(yzx(u), zxy(v)), mul(zxy(u), yzx(v)))
    }

    /// `super::sin_cos`.
    #[inline]
    #[target_feature(enable = "avx2")]
    #[allow(clippy::excessive_precision)] // fdlibm's coefficients as `math::sin_cos` prints them
    fn sin_cos(x: __m256d) -> (__m256d, __m256d) {
        const PIO2_1: Real = 1.570_796_326_734_125_614_17;
        const PIO2_1T: Real = 6.077_100_506_506_192_249_32e-11;
        const ROUND: Real = 6_755_399_441_055_744.0;
        let rounded = add(mul(x, set(std::f64::consts::FRAC_2_PI)), set(ROUND));
        let k = sub(rounded, set(ROUND));
        let r = sub(sub(x, mul(k, set(PIO2_1))), mul(k, set(PIO2_1T)));
        let z = mul(r, r);
        let sr = add(
            set(8.333_333_333_322_489_461_24e-3),
            mul(
                z,
                add(
                    set(-1.984_126_982_985_794_931_34e-4),
                    mul(
                        z,
                        add(
                            set(2.755_731_370_707_006_767_89e-6),
                            mul(
                                z,
                                add(
                                    set(-2.505_076_025_340_686_341_95e-8),
                                    mul(z, set(1.589_690_995_211_550_102_21e-10)),
                                ),
                            ),
                        ),
                    ),
                ),
            ),
        );
        let s = add(
            r,
            mul(
                mul(z, r),
                add(set(-1.666_666_666_666_663_243_48e-1), mul(z, sr)),
            ),
        );
        let mut cr = add(
            set(2.087_572_321_298_174_827_90e-9),
            mul(z, set(-1.135_964_755_778_819_482_65e-11)),
        );
        for c in [
            -2.755_731_435_139_066_330_35e-7,
            2.480_158_728_947_672_941_78e-5,
            -1.388_888_888_887_410_957_49e-3,
            4.166_666_666_666_660_190_37e-2,
        ] {
            cr = add(set(c), mul(z, cr));
        }
        let cr = mul(z, cr);
        let hz = mul(set(0.5), z);
        let w = sub(set(1.0), hz);
        let c = add(w, add(sub(sub(set(1.0), w), hz), mul(z, cr)));
        // The quadrant from the low bits of `rounded`, as in `super::sin_cos`.
        let q = _mm256_castpd_si256(rounded);
        let odd = _mm256_sub_epi64(
            _mm256_setzero_si256(),
            _mm256_and_si256(q, _mm256_set1_epi64x(1)),
        );
        let flip = _mm256_slli_epi64::<62>(_mm256_and_si256(q, _mm256_set1_epi64x(2)));
        let (sb, cb) = (_mm256_castpd_si256(s), _mm256_castpd_si256(c));
        let sign = _mm256_set1_epi64x(i64::MIN);
        let s2 = _mm256_or_si256(_mm256_andnot_si256(odd, sb), _mm256_and_si256(cb, odd));
        let c2 = _mm256_or_si256(
            _mm256_andnot_si256(odd, cb),
            _mm256_and_si256(_mm256_xor_si256(sb, sign), odd),
        );
        let mut out = (
            _mm256_castsi256_pd(_mm256_xor_si256(s2, flip)),
            _mm256_castsi256_pd(_mm256_xor_si256(c2, flip)),
        );
        // `|x| >= 1e5` or NaN: not-less-than, unordered.
        let abs = _mm256_andnot_pd(set(-0.0), x);
        if _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_NLT_UQ>(abs, set(1e5))) != 0 {
            let (xs, mut ss, mut cs) = (lanes(x), lanes(out.0), lanes(out.1));
            for i in 0..LANES {
                if (xs[i].abs() >= 1e5) | xs[i].is_nan() {
                    (ss[i], cs[i]) = crate::math::sin_cos(xs[i]);
                }
            }
            out = (ld(&L(ss)), ld(&L(cs)));
        }
        out
    }

    /// `super::probe_far` on the frame `(w, x, y, z, px, py, pz)`.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn probe_far(j: &JointLanes, t: [__m256d; 7], probe: &Probe) -> u32 {
        let [w, ux, uy, uz, px, py, pz] = t;
        let two = set(2.0);
        let c = probe.center;
        let (vx, vy, vz) = (sub(set(c.x), px), sub(set(c.y), py), sub(set(c.z), pz));
        let sx = mul(two, sub(mul(uy, vz), mul(uz, vy)));
        let sy = mul(two, sub(mul(uz, vx), mul(ux, vz)));
        let sz = mul(two, sub(mul(ux, vy), mul(uy, vx)));
        let lx = add(sub(vx, mul(w, sx)), sub(mul(uy, sz), mul(uz, sy)));
        let ly = add(sub(vy, mul(w, sy)), sub(mul(uz, sx), mul(ux, sz)));
        let lz = add(sub(vz, mul(w, sz)), sub(mul(ux, sy), mul(uy, sx)));
        let (acx, acy, acz) = (
            sub(lx, ld(&j.ca[0])),
            sub(ly, ld(&j.ca[1])),
            sub(lz, ld(&j.ca[2])),
        );
        let (abx, aby, abz) = (ld(&j.cab[0]), ld(&j.cab[1]), ld(&j.cab[2]));
        let along = add(add(mul(acx, abx), mul(acy, aby)), mul(acz, abz));
        let tt = min(max(mul(along, ld(&j.inv_l2)), set(0.0)), set(1.0));
        let (dx, dy, dz) = (
            sub(acx, mul(abx, tt)),
            sub(acy, mul(aby, tt)),
            sub(acz, mul(abz, tt)),
        );
        let d2 = add(add(mul(dx, dx), mul(dy, dy)), mul(dz, dz));
        let reach = add(ld(&j.cr), set(probe.radius));
        let gt = _mm256_cmp_pd::<_CMP_GT_OQ>(d2, mul(reach, reach));
        _mm256_movemask_pd(gt) as u32 & j.geom
    }

    /// One finger of DH joints alone, its quaternion in one register (`[x, y, z, w]`,
    /// nalgebra's order) and its position in another: `kinematics::dh_step`'s products and
    /// sums in its order (a difference as the sum of a negated product, which is exact), so
    /// the bits of [`super::Hand::forward_finger_unchecked`]'s portable path. The caller
    /// checks that every joint of `f` is DH; `twist` holds its joints' half twists.
    ///
    /// With a probe (and the finger's links' cores), each link is measured against it as
    /// [`super::Core::far`] measures it (the same operations, three components a register),
    /// into the returned word (bit `k` for the link after joint `k`, with [`super::MEASURED`]).
    #[target_feature(enable = "avx2")]
    pub(in crate::hand) fn forward_one(
        f: &Finger,
        twist: &[(Real, Real)],
        dofs: &[Real],
        base: &Iso3,
        (values, links): (&mut [Real], &mut [Iso3]),
        probe: Option<(&Probe, &[Option<super::Core>])>,
    ) -> (TipFrame, u64) {
        let mut word = super::MEASURED;
        let centre = probe.map(|(p, _)| _mm256_setr_pd(p.center.x, p.center.y, p.center.z, 0.0));
        let r = base.rotation.quaternion();
        let p = &base.translation.vector;
        let mut q = _mm256_setr_pd(r.i, r.j, r.k, r.w);
        let mut t = _mm256_setr_pd(p.x, p.y, p.z, 0.0);
        let (two, half) = (set(2.0), set(0.5));
        const BLOCK: usize = 4;
        let joints = (f.joints.chunks(BLOCK))
            .zip(values.chunks_mut(BLOCK))
            .zip(links.chunks_mut(BLOCK))
            .zip(twist.chunks(BLOCK));
        for (b, (((joints, values), links), twist)) in joints.enumerate() {
            // The joint values, then the block's half-angle sines and cosines at once.
            let mut angle = [0.0; BLOCK];
            for ((j, value), a) in joints.iter().zip(values.iter_mut()).zip(&mut angle) {
                *value = j.drive.offset + j.drive.ratio * dofs[j.drive.dof];
                if let JointFrame::Dh { theta, .. } = &j.frame {
                    *a = theta + *value;
                }
            }
            let (sh, ch) = sin_cos(mul(ld(&L(angle)), half));
            let ct = lanes(sub(mul(ch, ch), mul(sh, sh)));
            let st = lanes(mul(mul(two, sh), ch));
            let (sh, ch) = (lanes(sh), lanes(ch));
            for (k, ((j, link), &(cb, sb))) in joints.iter().zip(links).zip(twist).enumerate() {
                let JointFrame::Dh { a, d, .. } = j.frame else {
                    continue;
                };
                let joint = b * BLOCK + k;
                // The joint's quaternion (ch cb, ch sb, sh sb, sh cb) in the four
                // arrangements its product with `q` takes, component by component.
                let (c, s) = (ch[k], sh[k]);
                let csc = _mm256_setr_pd(c, s, s, c);
                let scs = _mm256_setr_pd(s, c, c, s);
                let ja = mul(csc, _mm256_setr_pd(sb, sb, cb, cb));
                let jb = mul(csc, _mm256_setr_pd(cb, -cb, sb, -sb));
                let jc = mul(scs, _mm256_setr_pd(cb, cb, -sb, -sb));
                let jd = mul(scs, _mm256_setr_pd(-sb, sb, cb, -cb));
                let w = _mm256_permute4x64_pd::<0b11_11_11_11>(q);
                let x = _mm256_permute4x64_pd::<0b00_00_00_00>(q);
                let y = _mm256_permute4x64_pd::<0b01_01_01_01>(q);
                let z = _mm256_permute4x64_pd::<0b10_10_10_10>(q);
                let n = add(add(add(mul(w, ja), mul(x, jb)), mul(y, jc)), mul(z, jd));
                // The translation (a cos, a sin, d) rotated by `q`: v + w s + u x s with
                // s = 2 u x v (`u` the vector part; lane 3 unused).
                let v = _mm256_setr_pd(a * ct[k], a * st[k], d, 0.0);
                let sv = mul(two, cross(q, v));
                t = add(add(add(t, v), mul(w, sv)), cross(q, sv));
                q = n;
                if let (Some((probe, cores)), Some(c)) = (probe, centre) {
                    if let Some(Some(core)) = cores.get(joint).filter(|_| joint < 63) {
                        word |= u64::from(core_far(q, t, c, core, probe)) << joint;
                    }
                }
                let (nq, nt) = (lanes(q), lanes(t));
                *link = Iso3::from_parts(
                    na::Translation3::new(nt[0], nt[1], nt[2]),
                    Rot3::new_unchecked(na::Quaternion::new(nq[3], nq[0], nq[1], nq[2])),
                );
            }
        }
        // The fingertip by the last frame, as `kinematics::tip_frame` maps it (nalgebra's
        // rotation of a vector: `t w + u x t + v` with `t = 2 (u x v)`).
        let w = _mm256_permute4x64_pd::<0b11_11_11_11>(q);
        let rotate = |v: &Vec3| {
            let v = _mm256_setr_pd(v.x, v.y, v.z, 0.0);
            let tv = mul(cross(q, v), two);
            add(add(mul(tv, w), cross(q, tv)), v)
        };
        let point = lanes(add(rotate(&f.tip.point), t));
        let normal = lanes(rotate(&f.tip.normal));
        let tip = TipFrame {
            point: Vec3::new(point[0], point[1], point[2]),
            normal: Vec3::new(normal[0], normal[1], normal[2]),
        };
        (tip, word)
    }

    /// [`super::Core::far`] for the link frame `q` (`[x, y, z, w]`), `t` (position) and the
    /// probe's centre `c`: `super::core_distance2`'s operations, a register for the three
    /// components, the sums over them in its order.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn core_far(q: __m256d, t: __m256d, c: __m256d, core: &super::Core, probe: &Probe) -> bool {
        let w = _mm256_permute4x64_pd::<0b11_11_11_11>(q);
        let v = sub(c, t);
        let s = mul(set(2.0), cross(q, v));
        let local = add(sub(v, mul(w, s)), cross(q, s));
        let cab = _mm256_setr_pd(core.cab.x, core.cab.y, core.cab.z, 0.0);
        let ac = sub(local, _mm256_setr_pd(core.ca.x, core.ca.y, core.ca.z, 0.0));
        let p = lanes(mul(ac, cab));
        let along = p[0] + p[1] + p[2];
        // `max` then `min` as `Core::far` does.
        #[allow(clippy::manual_clamp)]
        let tt = (along * core.inv_l2).max(0.0).min(1.0);
        let d = sub(ac, mul(cab, set(tt)));
        let sq = lanes(mul(d, d));
        let d2 = sq[0] + sq[1] + sq[2];
        let reach = core.cr + probe.radius;
        d2 > reach * reach
    }

    #[target_feature(enable = "avx2")]
    pub(in crate::hand) fn forward(
        plan: &Group,
        dofs: &[Real],
        bases: &[Iso3],
        pass: Pass,
        out: Out<'_>,
    ) {
        let changed = pass.changed;
        let (mut w0, mut x0, mut y0, mut z0) =
            ([1.0; LANES], [0.0; LANES], [0.0; LANES], [0.0; LANES]);
        let mut p0 = [[0.0; LANES]; 3];
        for (l, b) in bases.iter().enumerate().take(plan.fingers) {
            let q = b.rotation.quaternion();
            (w0[l], x0[l], y0[l], z0[l]) = (q.w, q.i, q.j, q.k);
            for c in 0..3 {
                p0[c][l] = b.translation.vector[c];
            }
        }
        let (mut w, mut x, mut y, mut z) = (ld(&L(w0)), ld(&L(x0)), ld(&L(y0)), ld(&L(z0)));
        let (mut px, mut py, mut pz) = (ld(&L(p0[0])), ld(&L(p0[1])), ld(&L(p0[2])));
        let n = plan.joints.len();
        let two = set(2.0);
        // The joint angles' sines and cosines (independent of the chain) a block of joints
        // ahead, so that they overlap, then the chain through the block.
        const BLOCK: usize = 4;
        for (b, block) in plan.joints.chunks(BLOCK).enumerate() {
            let mut ahead = [(set(0.0), set(0.0), set(0.0)); BLOCK];
            for (a, j) in ahead.iter_mut().zip(block) {
                let dq = _mm256_setr_pd(
                    dofs[j.dof[0]],
                    dofs[j.dof[1]],
                    dofs[j.dof[2]],
                    dofs[j.dof[3]],
                );
                let q = add(ld(&j.offset), mul(ld(&j.ratio), dq));
                let angle = add(ld(&j.theta), q);
                let (sh, ch) = sin_cos(mul(angle, set(0.5)));
                *a = (q, sh, ch);
            }
            for (kb, (j, &(q, sh, ch))) in block.iter().zip(&ahead).enumerate() {
                let k = b * BLOCK + kb;
                let (ct, st) = (sub(mul(ch, ch), mul(sh, sh)), mul(mul(two, sh), ch));
                let (cb, sb) = (ld(&j.cb), ld(&j.sb));
                let (jw, jx, jy, jz) = (mul(ch, cb), mul(ch, sb), mul(sh, sb), mul(sh, cb));
                let nw = sub(sub(sub(mul(w, jw), mul(x, jx)), mul(y, jy)), mul(z, jz));
                let nx = sub(add(add(mul(w, jx), mul(x, jw)), mul(y, jz)), mul(z, jy));
                let ny = add(add(sub(mul(w, jy), mul(x, jz)), mul(y, jw)), mul(z, jx));
                let nz = add(sub(add(mul(w, jz), mul(x, jy)), mul(y, jx)), mul(z, jw));
                let a = ld(&j.a);
                let (vx, vy, vz) = (mul(a, ct), mul(a, st), ld(&j.d));
                let sx = mul(two, sub(mul(y, vz), mul(z, vy)));
                let sy = mul(two, sub(mul(z, vx), mul(x, vz)));
                let sz = mul(two, sub(mul(x, vy), mul(y, vx)));
                let mx = add(add(add(px, vx), mul(w, sx)), sub(mul(y, sz), mul(z, sy)));
                let my = add(add(add(py, vy), mul(w, sy)), sub(mul(z, sx), mul(x, sz)));
                let mz = add(add(add(pz, vz), mul(w, sz)), sub(mul(x, sy), mul(y, sx)));
                (w, x, y, z, px, py, pz) = (nw, nx, ny, nz, mx, my, mz);
                let far = match &pass.probe {
                    Some(probe) if j.geom & changed != 0 => {
                        probe_far(j, [w, x, y, z, px, py, pz], probe)
                    }
                    _ => 0,
                };
                let (qs, ws, xs, ys, zs) = (lanes(q), lanes(nw), lanes(nx), lanes(ny), lanes(nz));
                let (mxs, mys, mzs) = (lanes(mx), lanes(my), lanes(mz));
                for l in 0..plan.fingers {
                    if changed & (1 << l) != 0 {
                        let i = plan.first_joint + l * n + k;
                        if far != 0 {
                            out.far[plan.first + l] |= u64::from(far >> l & 1) << k;
                        }
                        out.values[i] = qs[l];
                        out.links[i] = Iso3::from_parts(
                            na::Translation3::new(mxs[l], mys[l], mzs[l]),
                            Rot3::new_unchecked(na::Quaternion::new(ws[l], xs[l], ys[l], zs[l])),
                        );
                    }
                }
            }
        }
        // The fingertips by the last frame, as `kinematics::tip_frame` maps them (nalgebra's
        // rotation of a vector: `t w + u x t + v` with `t = 2 (u x v)`).
        let rotate = |v: [__m256d; 3]| {
            let [vx, vy, vz] = v;
            let tx = mul(sub(mul(y, vz), mul(z, vy)), two);
            let ty = mul(sub(mul(z, vx), mul(x, vz)), two);
            let tz = mul(sub(mul(x, vy), mul(y, vx)), two);
            let cx = sub(mul(y, tz), mul(z, ty));
            let cy = sub(mul(z, tx), mul(x, tz));
            let cz = sub(mul(x, ty), mul(y, tx));
            [
                add(add(mul(tx, w), cx), vx),
                add(add(mul(ty, w), cy), vy),
                add(add(mul(tz, w), cz), vz),
            ]
        };
        let [a, b, c] = &plan.tip_point;
        let point = rotate([ld(a), ld(b), ld(c)]);
        let [a, b, c] = &plan.tip_normal;
        let normal = rotate([ld(a), ld(b), ld(c)]);
        let point = [
            lanes(add(point[0], px)),
            lanes(add(point[1], py)),
            lanes(add(point[2], pz)),
        ];
        let normal = [lanes(normal[0]), lanes(normal[1]), lanes(normal[2])];
        for l in 0..plan.fingers {
            if changed & (1 << l) != 0 {
                out.tips[plan.first + l] = TipFrame {
                    point: Vec3::new(point[0][l], point[1][l], point[2][l]),
                    normal: Vec3::new(normal[0][l], normal[1][l], normal[2][l]),
                };
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hand::human::human_hand;
    use crate::math::{rpy, Vec3};
    use rand::{RngExt, SeedableRng};

    fn same_bits(a: &super::super::HandFrames, b: &super::super::HandFrames) -> bool {
        let iso = |t: &Iso3| {
            let q = t.rotation.quaternion();
            [
                q.w,
                q.i,
                q.j,
                q.k,
                t.translation.x,
                t.translation.y,
                t.translation.z,
            ]
            .map(Real::to_bits)
        };
        a.links.iter().zip(&b.links).all(|(x, y)| iso(x) == iso(y))
            && a.joint_values
                .iter()
                .zip(&b.joint_values)
                .all(|(x, y)| x.to_bits() == y.to_bits())
            && a.tips.iter().zip(&b.tips).all(|(x, y)| {
                (0..3).all(|c| {
                    x.point[c].to_bits() == y.point[c].to_bits()
                        && x.normal[c].to_bits() == y.normal[c].to_bits()
                })
            })
    }

    /// The one-finger AVX2 kernel gives the portable path's bits, over configurations within
    /// and beyond the limits, some far outside `sin_cos`'s range (1e6, -3e5, NaN), for the
    /// human hand and one with five joints a finger (a block and one more).
    #[test]
    fn one_finger_kernel_gives_the_portable_bits() {
        if crate::math::skip_without_simd("one_finger_kernel_gives_the_portable_bits") {
            return;
        }
        #[cfg(target_arch = "x86_64")]
        if has_avx2() {
            let human = human_hand();
            let mut five = human.clone();
            for f in &mut five.fingers {
                let mut extra = f.joints[3].clone();
                extra.name.push_str("_extra");
                f.joints.push(extra);
            }
            let five = crate::hand::Hand::assemble(
                "five".into(),
                five.palm_geometry.clone(),
                five.fingers.clone(),
                five.dofs.clone(),
            )
            .unwrap_or_else(|e| panic!("{e}"));
            let mut rng = crate::math::SwarmRng::seed_from_u64(3);
            for hand in [&human, &five] {
                assert_eq!(hand.dh_fingers, 0b11111);
                let (mut a, mut b) = (hand.new_frames(), hand.new_frames());
                for trial in 0..300 {
                    let mut dofs: Vec<Real> = (hand.dofs().iter())
                        .map(|d| d.min - 1.0 + (d.max - d.min + 2.0) * rng.random::<Real>())
                        .collect();
                    if trial % 20 == 0 {
                        let i = trial / 20 % dofs.len();
                        dofs[i] = [1e6, -3e5, Real::NAN][trial / 20 % 3];
                    }
                    let wrist = Iso3::from_parts(
                        na::Translation3::from(Vec3::new(rng.random(), rng.random(), 0.3)),
                        rpy(rng.random(), rng.random(), rng.random()),
                    );
                    hand.set_palm_unchecked(&wrist, &mut a);
                    hand.set_palm_unchecked(&wrist, &mut b);
                    for fi in 0..hand.fingers.len() {
                        // SAFETY: the processor has AVX2 (checked above).
                        unsafe { hand.forward_finger_avx2(fi, &dofs, &mut a, None) };
                        hand.forward_finger_portable(fi, &dofs, &mut b);
                    }
                    assert!(same_bits(&a, &b), "trial {trial}");
                }
            }
        }
    }

    /// Random configurations within and beyond the limits, some exactly at them, some far
    /// outside `sin_cos`'s range (1e6, NaN), posed together and one at a time.
    #[test]
    fn lanes_give_the_bits_of_one_finger_at_a_time() {
        let hand = human_hand();
        assert!(hand.has_lanes());
        let mut rng = crate::math::SwarmRng::seed_from_u64(7);
        let n = hand.dof_count();
        let (mut one, mut together, mut plain) =
            (hand.new_frames(), hand.new_frames(), hand.new_frames());
        // Links found near and far.
        let mut seen = [0usize; 2];
        for trial in 0..400 {
            let dofs: Vec<Real> = hand
                .dofs()
                .iter()
                .map(|d| match rng.random_range(0..10) {
                    0 => d.min,
                    1 => d.max,
                    2 => d.min - 2.0 + 4.0 * rng.random::<Real>(),
                    _ => d.min + (d.max - d.min) * rng.random::<Real>(),
                })
                .collect();
            let mut dofs = dofs;
            if trial % 50 == 0 {
                dofs[trial / 50 % n] = if trial % 100 == 0 { 1e6 } else { Real::NAN };
            }
            let wrist = Iso3::from_parts(
                na::Translation3::from(Vec3::new(rng.random(), rng.random(), rng.random())),
                rpy(rng.random(), rng.random(), rng.random()),
            );
            for f in [&mut one, &mut together, &mut plain] {
                hand.set_palm_unchecked(&wrist, f);
            }
            // Every finger, then three (two of the group of four), then two (one of the group,
            // posed alone) over the same buffers.
            let masks = [
                [true; 5],
                [false, true, true, false, true],
                [true, false, false, false, true],
            ];
            for mask in masks {
                for fi in 0..5 {
                    if mask[fi] {
                        hand.forward_finger_unchecked(fi, &dofs, &mut one);
                    }
                }
                // A probe about the palm, so that some links are beyond it and some not.
                let centre = wrist.translation.vector
                    + Vec3::new(rng.random(), rng.random(), rng.random()) * 0.2
                    - Vec3::new(0.1, 0.1, 0.1);
                let probe = Probe::new(centre, 0.1 * rng.random::<Real>());
                let (mut far, mut far_plain) = ([u64::MAX; 5], [u64::MAX; 5]);
                hand.forward_fingers_probed(&mask, &dofs, &mut together, probe, &mut far);
                // The portable path for the group of four, whatever the processor; the fifth
                // finger alone.
                let plan = hand.lanes.as_ref().unwrap_or_else(|| unreachable!());
                assert_eq!(plan.groups.len(), 1);
                let bits = mask[..4]
                    .iter()
                    .rev()
                    .fold(0, |m, c| m << 1 | u32::from(*c));
                let g = &plan.groups[0];
                let bases = plain.bases[..4].to_vec();
                far_plain.iter_mut().zip(&mask).for_each(|(f, c)| {
                    if *c {
                        *f = 0;
                    }
                });
                let pass = Pass {
                    changed: bits,
                    probe,
                };
                let out = Out {
                    links: &mut plain.links,
                    values: &mut plain.joint_values,
                    far: &mut far_plain,
                    tips: &mut plain.tips,
                };
                forward_body(g, &dofs, &bases, pass, out);
                // The lanes' far links: those of the portable lanes, none where a finger was
                // posed alone, and each truly beyond the probe (its distance to the segment
                // in the world, apart, less its radius), every link truly beyond by a
                // micrometre found (all links of this hand have one capsule but the first).
                // Fingers posed alone are measured one link at a time: the lanes' bits.
                let alone = bits.count_ones() < 2;
                for fi in (0..5).filter(|&fi| mask[fi]) {
                    let lanes = fi < 4 && !alone;
                    let probe = probe.unwrap_or_else(|| unreachable!());
                    let f = &hand.fingers[fi];
                    let one_by_one = (0..f.joints.len()).fold(MEASURED, |w, k| {
                        let i = f.first_joint + k;
                        let far = hand.cores[i].is_some_and(|c| c.far(&one.links[i], &probe));
                        w | u64::from(far) << k
                    });
                    if lanes {
                        assert_eq!(far_plain[fi] | MEASURED, one_by_one, "trial {trial}");
                    }
                    assert_eq!(far[fi], one_by_one, "trial {trial}, finger {fi}");
                    for (k, j) in f.joints.iter().enumerate() {
                        let [Geometry::Capsule { a, b, radius }] = j.geometry.as_slice() else {
                            assert_eq!(far[fi] >> k & 1, 0);
                            continue;
                        };
                        let link = &one.links[f.first_joint + k];
                        let (wa, wb) = (link * na::Point3::from(*a), link * na::Point3::from(*b));
                        let (d, _) = crate::math::segment_point_distance(
                            &wa.coords,
                            &wb.coords,
                            &probe.center,
                        );
                        let beyond = d - radius - probe.radius;
                        seen[(far[fi] >> k & 1) as usize] += 1;
                        if far[fi] >> k & 1 == 1 {
                            assert!(beyond > -1e-12, "trial {trial}, finger {fi}, joint {k}");
                        } else if !dofs.iter().any(|d| !d.is_finite() || d.abs() > 1e5) {
                            assert!(beyond < 1e-6, "trial {trial}, finger {fi}, joint {k}");
                        }
                    }
                }
                for (fi, f) in hand.fingers.iter().enumerate().take(4) {
                    if mask[fi] {
                        plain.tips[fi] = super::super::frames::tip_frame(
                            f,
                            &plain.links[f.first_joint + f.joints.len() - 1],
                        );
                    }
                }
                if mask[4] {
                    hand.forward_finger_unchecked(4, &dofs, &mut plain);
                }
                assert!(same_bits(&one, &together), "trial {trial}, mask {mask:?}");
                assert!(same_bits(&one, &plain), "trial {trial}, mask {mask:?}");
                // Perturb so the second mask changes what it poses.
                dofs.iter_mut().for_each(|d| *d += 0.01);
            }
        }
        assert!(seen[0] > 500 && seen[1] > 500, "{seen:?}");
    }

    #[test]
    fn hands_the_lanes_do_not_fit_are_posed_one_finger_at_a_time() {
        let hand = human_hand();
        let twist = hand.half_twist.clone();
        assert!(LanePlan::new(&hand.fingers, &twist).is_some());
        // A finger of the group of four with one joint fewer.
        let mut short = hand.fingers.clone();
        short[1].joints.pop();
        assert!(LanePlan::new(&short, &twist).is_none());
        // A joint given by origin and axis.
        let mut axis = hand.fingers.clone();
        axis[2].joints[1].frame = JointFrame::Axis {
            origin: Iso3::identity(),
            axis: crate::math::UnitVec3::new_normalize(Vec3::z()),
        };
        assert!(LanePlan::new(&axis, &twist).is_none());
        // One finger.
        assert!(LanePlan::new(&hand.fingers[..1], &twist).is_none());
    }
}
