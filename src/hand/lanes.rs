//! Forward kinematics of every finger at once, one finger per lane of fixed-width arrays, for
//! hands whose fingers are chains of the same number of Denavit-Hartenberg joints (the
//! paper's hand: five fingers of four joints).
//!
//! Each lane-wise operation compiles to packed SIMD (AVX2 where the processor has it, chosen
//! at run time; SSE2 otherwise), so posing five fingers costs about what two cost one at a
//! time. Every lane performs exactly the operations of the one-finger path
//! ([`Hand::forward_finger_unchecked`]: the same products and sums in the same order, no
//! fused multiply-add), so the frames are the same bits whichever path computes them, and a
//! search's results do not depend on which fingers were posed together (tested).

// Lane-wise arithmetic reads best with lane indices.
#![allow(clippy::needless_range_loop)]

use super::{Finger, Hand, JointFrame};
use crate::math::{Iso3, Real, Rot3};
use nalgebra as na;

/// Fingers posed together (a hand with more, or with fingers of different lengths, poses
/// them one at a time).
pub(crate) const LANES: usize = 8;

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
}

/// The hand's joints laid out by lane, when every finger is a chain of the same number of DH
/// joints and there are at most [`LANES`] fingers.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct LanePlan {
    fingers: usize,
    joints: Vec<JointLanes>,
}

impl LanePlan {
    /// `None` for hands the lanes do not fit. Unused lanes pose a zero-length chain.
    pub(crate) fn new(fingers: &[Finger], half_twist: &[(Real, Real)]) -> Option<LanePlan> {
        let n = fingers.first()?.joints.len();
        if fingers.len() < 2 || fingers.len() > LANES || n == 0 {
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
                };
                for (l, f) in fingers.iter().enumerate() {
                    let j = &f.joints[k];
                    if let JointFrame::Dh { a, d, theta, .. } = j.frame {
                        (jl.a.0[l], jl.d.0[l], jl.theta.0[l]) = (a, d, theta);
                    }
                    (jl.cb.0[l], jl.sb.0[l]) = half_twist[f.first_joint + k];
                    (jl.offset.0[l], jl.ratio.0[l]) = (j.drive.offset, j.drive.ratio);
                    jl.dof[l] = j.drive.dof;
                }
                jl
            })
            .collect();
        Some(LanePlan {
            fingers: fingers.len(),
            joints,
        })
    }
}

/// [`crate::math::sin_cos`] lane by lane: the same reduction and polynomials, the quadrant
/// chosen per lane without branches (the rounding trick leaves `k mod 4` in the low bits of
/// `x 2/pi + 1.5 2^52`). Lanes beyond its range are recomputed by it.
#[inline(always)]
#[allow(clippy::excessive_precision)] // fdlibm's coefficients as `math::sin_cos` prints them
fn sin_cos(x: L) -> (L, L) {
    const PIO2_1: Real = 1.570_796_326_734_125_614_17;
    const PIO2_1T: Real = 6.077_100_506_506_192_249_32e-11;
    const ROUND: Real = 6_755_399_441_055_744.0;
    const SIGN: u64 = 1 << 63;
    let rounded = x * std::f64::consts::FRAC_2_PI + ROUND;
    let k = rounded - ROUND;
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
    let outside = |v: Real| v.abs() >= 1e5 || v.is_nan();
    if x.0.iter().any(|v| outside(*v)) {
        for i in 0..LANES {
            if outside(x.0[i]) {
                (out.0 .0[i], out.1 .0[i]) = crate::math::sin_cos(x.0[i]);
            }
        }
    }
    out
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
fn forward_body(
    plan: &LanePlan,
    dofs: &[Real],
    bases: &[Iso3],
    changed: &[bool],
    links: &mut [Iso3],
    values: &mut [Real],
) {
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
        for l in 0..plan.fingers {
            if changed[l] {
                // Finger `l`'s joints are `l * n..(l + 1) * n` in flat order.
                let i = l * n + k;
                values[i] = q.0[l];
                links[i] = Iso3::from_parts(
                    na::Translation3::new(moved[0].0[l], moved[1].0[l], moved[2].0[l]),
                    Rot3::new_unchecked(na::Quaternion::new(nw.0[l], nx.0[l], ny.0[l], nz.0[l])),
                );
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn forward_avx2(
    plan: &LanePlan,
    dofs: &[Real],
    bases: &[Iso3],
    changed: &[bool],
    links: &mut [Iso3],
    values: &mut [Real],
) {
    forward_body(plan, dofs, bases, changed, links, values)
}

impl Hand {
    /// Whether [`Hand::forward_fingers_unchecked`] poses the fingers together (see the
    /// module docs).
    pub fn has_lanes(&self) -> bool {
        self.lanes.is_some()
    }

    /// [`Hand::forward_finger_unchecked`] for every finger `i` with `changed[i]` (one flag
    /// per finger), the same bits: together in SIMD lanes when the hand's fingers fit them
    /// (identical chains of DH joints) and more than two changed, else one at a time.
    pub fn forward_fingers_unchecked(
        &self,
        changed: &[bool],
        dofs: &[Real],
        out: &mut super::HandFrames,
    ) {
        // One or two fingers cost less one at a time than a whole pass of the lanes.
        let many = changed.iter().filter(|c| **c).count() > 2;
        let Some(plan) = self.lanes.as_ref().filter(|_| many) else {
            for (fi, _) in changed.iter().enumerate().filter(|(_, c)| **c) {
                self.forward_finger_unchecked(fi, dofs, out);
            }
            return;
        };
        let (bases, links, values) = (&out.bases, &mut out.links, &mut out.joint_values);
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor has AVX2 (checked just above).
            unsafe { forward_avx2(plan, dofs, bases, changed, links, values) };
        } else {
            forward_body(plan, dofs, bases, changed, links, values);
        }
        #[cfg(not(target_arch = "x86_64"))]
        forward_body(plan, dofs, bases, changed, links, values);
        for (fi, f) in self
            .fingers
            .iter()
            .enumerate()
            .filter(|(fi, _)| changed[*fi])
        {
            let last = &out.links[f.first_joint + f.joints.len() - 1];
            out.tips[fi] = super::kinematics::tip_frame(f, last);
        }
    }

    /// Every finger posed (see [`Hand::forward_fingers_unchecked`]).
    pub(super) fn forward_all_fingers_unchecked(&self, dofs: &[Real], out: &mut super::HandFrames) {
        const ALL: [bool; LANES] = [true; LANES];
        if self.lanes.is_some() {
            self.forward_fingers_unchecked(&ALL[..self.fingers.len()], dofs, out);
        } else {
            for fi in 0..self.fingers.len() {
                self.forward_finger_unchecked(fi, dofs, out);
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

    /// Random configurations within and beyond the limits, some exactly at them, some far
    /// outside `sin_cos`'s range (1e6, NaN), posed together and one at a time.
    #[test]
    fn lanes_give_the_bits_of_one_finger_at_a_time() {
        let hand = human_hand();
        assert!(hand.has_lanes());
        let mut rng = crate::mopso::SwarmRng::seed_from_u64(7);
        let n = hand.dof_count();
        let (mut one, mut together, mut plain) =
            (hand.new_frames(), hand.new_frames(), hand.new_frames());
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
            // Every finger, then three of them over the same buffers.
            for mask in [[true; 5], [false, true, true, false, true]] {
                for fi in 0..5 {
                    if mask[fi] {
                        hand.forward_finger_unchecked(fi, &dofs, &mut one);
                    }
                }
                hand.forward_fingers_unchecked(&mask, &dofs, &mut together);
                // The portable path, whatever the processor.
                let plan = hand.lanes.as_ref().unwrap_or_else(|| unreachable!());
                forward_body(
                    plan,
                    &dofs,
                    &plain.bases,
                    &mask,
                    &mut plain.links,
                    &mut plain.joint_values,
                );
                for (fi, f) in hand.fingers.iter().enumerate() {
                    if mask[fi] {
                        plain.tips[fi] = super::super::kinematics::tip_frame(
                            f,
                            &plain.links[f.first_joint + f.joints.len() - 1],
                        );
                    }
                }
                assert!(same_bits(&one, &together), "trial {trial}, mask {mask:?}");
                assert!(same_bits(&one, &plain), "trial {trial}, mask {mask:?}");
                // Perturb so the second mask changes what it poses.
                dofs.iter_mut().for_each(|d| *d += 0.01);
            }
        }
    }

    #[test]
    fn hands_the_lanes_do_not_fit_are_posed_one_finger_at_a_time() {
        let hand = human_hand();
        let twist = hand.half_twist.clone();
        assert!(LanePlan::new(&hand.fingers, &twist).is_some());
        // A finger with one joint fewer.
        let mut short = hand.fingers.clone();
        short[4].joints.pop();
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
