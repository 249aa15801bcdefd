//! Forward kinematics of up to four fingers at once, one finger per lane of fixed-width
//! arrays, for consecutive fingers that are chains of the same number of Denavit-Hartenberg
//! joints (the paper's hand: the thumb and three fingers together, the little finger alone).
//!
//! Where the processor has AVX2 (checked at run time) a kernel in its intrinsics poses the
//! four lanes in one register each: about 1,300 instructions for four fingers of four joints,
//! against 940 for one finger alone. Elsewhere the portable lanes (arrays the compiler
//! vectorises as it can) do the same. Every lane performs exactly the operations of the
//! one-finger path ([`Hand::forward_finger_unchecked`]: the same products and sums in the
//! same order, no fused multiply-add), so the frames are the same bits whichever path
//! computes them, and a search's results do not depend on which fingers were posed together
//! (tested).

// Lane-wise arithmetic reads best with lane indices.
#![allow(clippy::needless_range_loop)]

use super::{Finger, Hand, JointFrame};
use crate::math::{Iso3, Real, Rot3};
use nalgebra as na;

/// Fingers posed together: four, so that a frame (seven values) and the temporaries of a
/// joint step fit the sixteen AVX2 registers.
pub(crate) const LANES: usize = 4;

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

/// Up to [`LANES`] consecutive fingers posed together: chains of the same number of DH
/// joints.
#[derive(Debug, Clone, PartialEq)]
struct Group {
    /// Its first finger and first joint (flat order); finger `first + l` has the joints
    /// `first_joint + l n..first_joint + (l + 1) n`.
    first: usize,
    first_joint: usize,
    fingers: usize,
    joints: Vec<JointLanes>,
}

/// The hand's fingers in groups of [`LANES`] consecutive ones; a group whose fingers are
/// chains of the same number of DH joints is posed together (a finger left alone, or in a
/// group that does not fit, one at a time).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct LanePlan {
    groups: Vec<Group>,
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
        Some(Group {
            first,
            first_joint: fingers[0].first_joint,
            fingers: fingers.len(),
            joints,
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
    plan: &Group,
    dofs: &[Real],
    bases: &[Iso3],
    changed: u32,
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
            if changed & (1 << l) != 0 {
                let i = plan.first_joint + l * n + k;
                values[i] = q.0[l];
                links[i] = Iso3::from_parts(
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
mod avx2 {
    use super::{na, Group, Iso3, Real, Rot3, L, LANES};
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

    #[target_feature(enable = "avx2")]
    pub(super) fn forward(
        plan: &Group,
        dofs: &[Real],
        bases: &[Iso3],
        changed: u32,
        links: &mut [Iso3],
        values: &mut [Real],
    ) {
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
        for (k, j) in plan.joints.iter().enumerate() {
            let dq = _mm256_setr_pd(
                dofs[j.dof[0]],
                dofs[j.dof[1]],
                dofs[j.dof[2]],
                dofs[j.dof[3]],
            );
            let q = add(ld(&j.offset), mul(ld(&j.ratio), dq));
            let angle = add(ld(&j.theta), q);
            let (sh, ch) = sin_cos(mul(angle, set(0.5)));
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
            let (qs, ws, xs, ys, zs) = (lanes(q), lanes(nw), lanes(nx), lanes(ny), lanes(nz));
            let (mxs, mys, mzs) = (lanes(mx), lanes(my), lanes(mz));
            for l in 0..plan.fingers {
                if changed & (1 << l) != 0 {
                    let i = plan.first_joint + l * n + k;
                    values[i] = qs[l];
                    links[i] = Iso3::from_parts(
                        na::Translation3::new(mxs[l], mys[l], mzs[l]),
                        Rot3::new_unchecked(na::Quaternion::new(ws[l], xs[l], ys[l], zs[l])),
                    );
                }
            }
        }
    }
}

impl Hand {
    /// Whether [`Hand::forward_fingers_unchecked`] poses the fingers together (see the
    /// module docs).
    pub fn has_lanes(&self) -> bool {
        self.lanes.is_some()
    }

    /// [`Hand::forward_finger_unchecked`] for every finger `i` with `changed[i]` (one flag
    /// per finger), the same bits: the changed fingers of a group that fits the lanes
    /// together when there are two or more, the others one at a time.
    pub fn forward_fingers_unchecked(
        &self,
        changed: &[bool],
        dofs: &[Real],
        out: &mut super::HandFrames,
    ) {
        let groups = self.lanes.as_ref().map_or(&[][..], |p| &p.groups[..]);
        let mut next = groups.iter().peekable();
        let mut fi = 0;
        while fi < self.fingers.len() {
            let Some(g) = next.next_if(|g| g.first == fi) else {
                if changed[fi] {
                    self.forward_finger_unchecked(fi, dofs, out);
                }
                fi += 1;
                continue;
            };
            let flags = &changed[fi..fi + g.fingers];
            let mask = (flags.iter().enumerate()).fold(0u32, |m, (l, c)| m | (u32::from(*c) << l));
            if mask.count_ones() < 2 {
                // One finger costs less alone than a pass of the lanes.
                for (l, _) in flags.iter().enumerate().filter(|(_, c)| **c) {
                    self.forward_finger_unchecked(fi + l, dofs, out);
                }
            } else {
                let bases = &out.bases[fi..fi + g.fingers];
                let (links, values) = (&mut out.links, &mut out.joint_values);
                #[cfg(target_arch = "x86_64")]
                if std::arch::is_x86_feature_detected!("avx2") {
                    // SAFETY: the processor has AVX2 (checked just above).
                    unsafe { avx2::forward(g, dofs, bases, mask, links, values) };
                } else {
                    forward_body(g, dofs, bases, mask, links, values);
                }
                #[cfg(not(target_arch = "x86_64"))]
                forward_body(g, dofs, bases, mask, links, values);
                for (l, _) in flags.iter().enumerate().filter(|(_, c)| **c) {
                    let f = &self.fingers[fi + l];
                    let last = &out.links[f.first_joint + f.joints.len() - 1];
                    out.tips[fi + l] = super::kinematics::tip_frame(f, last);
                }
            }
            fi += g.fingers;
        }
    }

    /// Every finger posed (see [`Hand::forward_fingers_unchecked`]).
    pub(super) fn forward_all_fingers_unchecked(&self, dofs: &[Real], out: &mut super::HandFrames) {
        const ALL: [bool; 64] = [true; 64];
        if self.lanes.is_some() && self.fingers.len() <= ALL.len() {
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
                hand.forward_fingers_unchecked(&mask, &dofs, &mut together);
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
                forward_body(
                    g,
                    &dofs,
                    &bases,
                    bits,
                    &mut plain.links,
                    &mut plain.joint_values,
                );
                for (fi, f) in hand.fingers.iter().enumerate().take(4) {
                    if mask[fi] {
                        plain.tips[fi] = super::super::kinematics::tip_frame(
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
