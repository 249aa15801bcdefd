//! The finger forward-kinematics kernel, written once: a chain of joints posed for one finger,
//! or for up to four fingers at once, one per lane ([`crate::math::lanes`]).
//!
//! Joint `k` of a chain moves the frame `t` of the link before it to
//! `t * (r, v)`, a rotation `r` (unit quaternion) and translation `v` given by the joint value
//! `q` through `(sh, ch) = sin_cos((theta + q) / 2)`:
//! - Denavit-Hartenberg, `Rz(theta + q) Tz(d) Tx(a) Rx(alpha)`:
//!   `r = (ch cb, ch sb, sh sb, sh cb)` with `(cb, sb)` the cosine and sine of `alpha / 2`, and
//!   `v = (a cos, a sin, d)` of `theta + q` (`cos = ch^2 - sh^2`, `sin = 2 sh ch`);
//! - origin and axis (URDF, MJCF), `origin * Rot(u, q)` with `theta = 0`:
//!   `r = ch o + sh (o (0, u))`, `o` the origin's quaternion, and `v` the origin's
//!   translation.
//!
//! The product is the quaternion product `t.r r` and `t.p + v + w s + u x s` with
//! `s = 2 u x v` (`t.r = (w, u)`); the fingertip site is mapped by the last frame as nalgebra
//! maps a point. A link's one ball or capsule is measured against a [`Probe`] while its frame
//! is still in registers, so that detection skips the links beyond it without testing them.
//!
//! The kernel is generic over [`Lane`]: a finger alone runs it on one `f64`; consecutive
//! fingers with the same number of joints and the same kind of joint at each position (a
//! [`Chain<L4>`]) run it four lanes at a time, in AVX2 registers where the processor has them
//! (checked at run time), else in arrays. The operations are the same in the same order
//! (no fused multiply-add), so every lane has the bits of its finger posed alone, whichever
//! path runs (tested), and a search's results do not depend on which fingers were posed
//! together. The joint values' sines and cosines are computed a block of joints ahead of the
//! chain, so that the processor overlaps those independent polynomials with it.

// Lane-wise arithmetic reads best with lane indices.
#![allow(clippy::needless_range_loop)]

use super::frames::TipFrame;
use super::model::{Finger, Geometry, JointFrame};
use crate::math::lanes::{Lane, Store, L4, WIDTH};
use crate::math::{Iso3, Real, Rot3, Vec3};
use nalgebra as na;

/// How joint `k` of every lane of a chain moves the frame (module docs).
#[derive(Debug, Clone, PartialEq)]
enum Step<S> {
    /// Denavit-Hartenberg: link length, offset, and `(cos, sin)` of half the twist.
    Dh { a: S, d: S, cb: S, sb: S },
    /// Origin and axis: the origin's quaternion `o` (`w, x, y, z`), `o (0, u)`, and the
    /// origin's translation.
    Axis { o: [S; 4], v: [S; 4], t: [S; 3] },
}

/// One joint of every lane: its step, angle offset, drive, and its link's one ball or
/// capsule for a probe: the core segment from `ca` along `cab` (link frame), `1 / |cab|^2`
/// (0 for a ball) and its radius; bit `l` of `geom` set when lane `l`'s link has it.
#[derive(Debug, Clone, PartialEq)]
struct JointLanes<S> {
    step: Step<S>,
    theta: S,
    offset: S,
    ratio: S,
    ca: [S; 3],
    cab: [S; 3],
    inv_l2: S,
    cr: S,
    geom: u32,
}

/// Consecutive fingers posed together, one per lane: one finger for `Chain<Real>`, up to four
/// for `Chain<L4>`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Chain<S> {
    /// Its first finger and first joint (flat order); finger `first + l` has the joints
    /// `first_joint + l n..first_joint + (l + 1) n`.
    pub(super) first: usize,
    first_joint: usize,
    /// Lanes in use.
    pub(super) fingers: usize,
    joints: Vec<JointLanes<S>>,
    /// The driven variable of joint `k`, lane `l`, at `k N + l`.
    dofs: Vec<usize>,
    /// The fingertip sites (point, normal) of the lanes' fingers, last link frame.
    tip_point: [S; 3],
    tip_normal: [S; 3],
}

impl<S: Store> Chain<S> {
    /// The chain of `fingers` (at most `S::N`, consecutive from finger `first`); `None`
    /// unless they have the same number of joints, at least one, and the same kind of joint
    /// at each position. Unused lanes pose a chain of identities.
    pub(super) fn new(first: usize, fingers: &[Finger]) -> Option<Chain<S>> {
        let n = fingers.first()?.joints.len();
        let dh = |f: &Finger, k: usize| matches!(f.joints[k].frame, JointFrame::Dh { .. });
        if n == 0 || fingers.len() > S::N || fingers.iter().any(|f| f.joints.len() != n) {
            return None;
        }
        if (0..n).any(|k| fingers.iter().any(|f| dh(f, k) != dh(&fingers[0], k))) {
            return None;
        }
        let (z, one) = (S::splat(0.0), S::splat(1.0));
        let mut dofs = vec![0; n * S::N];
        let joints = (0..n)
            .map(|k| {
                let step = if dh(&fingers[0], k) {
                    Step::Dh {
                        a: z,
                        d: z,
                        cb: one,
                        sb: z,
                    }
                } else {
                    Step::Axis {
                        o: [one, z, z, z],
                        v: [z; 4],
                        t: [z; 3],
                    }
                };
                let mut jl = JointLanes {
                    step,
                    theta: z,
                    offset: z,
                    ratio: z,
                    ca: [z; 3],
                    cab: [z; 3],
                    inv_l2: z,
                    cr: z,
                    geom: 0,
                };
                for (l, f) in fingers.iter().enumerate() {
                    let j = &f.joints[k];
                    match (&mut jl.step, &j.frame) {
                        (
                            Step::Dh { a, d, cb, sb },
                            JointFrame::Dh {
                                a: ja,
                                alpha,
                                d: jd,
                                theta,
                            },
                        ) => {
                            let (s, c) = (alpha / 2.0).sin_cos();
                            a.set(l, *ja);
                            d.set(l, *jd);
                            cb.set(l, c);
                            sb.set(l, s);
                            jl.theta.set(l, *theta);
                        }
                        (Step::Axis { o, v, t }, JointFrame::Axis { origin, axis }) => {
                            let r = *origin.rotation.quaternion();
                            let ou = r * na::Quaternion::new(0.0, axis.x, axis.y, axis.z);
                            for (i, (a, b)) in [(r.w, ou.w), (r.i, ou.i), (r.j, ou.j), (r.k, ou.k)]
                                .into_iter()
                                .enumerate()
                            {
                                o[i].set(l, a);
                                v[i].set(l, b);
                            }
                            for c in 0..3 {
                                t[c].set(l, origin.translation.vector[c]);
                            }
                        }
                        _ => unreachable!("the kinds were checked above"),
                    }
                    jl.offset.set(l, j.drive.offset);
                    jl.ratio.set(l, j.drive.ratio);
                    dofs[k * S::N + l] = j.drive.dof;
                    if let Some((ca, cab, inv_l2, cr)) = core(&j.geometry) {
                        for c in 0..3 {
                            jl.ca[c].set(l, ca[c]);
                            jl.cab[c].set(l, cab[c]);
                        }
                        jl.inv_l2.set(l, inv_l2);
                        jl.cr.set(l, cr);
                        jl.geom |= 1 << l;
                    }
                }
                jl
            })
            .collect();
        let (mut tip_point, mut tip_normal) = ([z; 3], [z; 3]);
        for (l, f) in fingers.iter().enumerate() {
            for c in 0..3 {
                tip_point[c].set(l, f.tip.point[c]);
                tip_normal[c].set(l, f.tip.normal[c]);
            }
        }
        Some(Chain {
            first,
            first_joint: fingers[0].first_joint,
            fingers: fingers.len(),
            joints,
            dofs,
            tip_point,
            tip_normal,
        })
    }
}

/// The hand's fingers in groups of [`WIDTH`] consecutive ones, each group of two or more
/// that forms a [`Chain<L4>`].
pub(super) fn groups(fingers: &[Finger]) -> Vec<Chain<L4>> {
    fingers
        .chunks(WIDTH)
        .enumerate()
        .filter(|(_, chunk)| chunk.len() >= 2)
        .filter_map(|(g, chunk)| Chain::new(g * WIDTH, chunk))
        .collect()
}

/// The core of [`measurable`] geometry: `(a, b - a, 1 / |b - a|^2 or 0, radius)`.
fn core(geometry: &[Geometry]) -> Option<(Vec3, Vec3, Real, Real)> {
    let (a, b, radius) = match geometry {
        [Geometry::Capsule { a, b, radius }] => (a, b, radius),
        [Geometry::Sphere { center, radius }] => (center, center, radius),
        _ => return None,
    };
    let ab = b - a;
    let l2 = ab.norm_squared();
    Some((*a, ab, if l2 > 0.0 { 1.0 / l2 } else { 0.0 }, *radius))
}

/// Set in a finger's word of [`super::Hand::forward_fingers_probed`]'s `far` when its links
/// were measured against the probe (bit 63: no finger has that many joints).
pub(crate) const MEASURED: u64 = 1 << 63;

/// Whether a link of this geometry is measured against a probe: exactly one ball or capsule
/// (the geometry a chain holds as a core segment and a radius).
pub(crate) fn measurable(geometry: &[Geometry]) -> bool {
    core(geometry).is_some()
}

/// A ball the fingers' link geometry is measured against as the chain poses it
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

/// Where a pass writes: the links and joint values (flat joint order), the fingertips and,
/// with a probe, the far links of every finger (bit `k`: the link after joint `k`).
pub(super) struct Out<'a> {
    pub(super) links: &'a mut [Iso3],
    pub(super) values: &'a mut [Real],
    pub(super) tips: &'a mut [TipFrame],
    pub(super) far: &'a mut [u64],
}

/// A pass of a chain: the lanes in `changed` are written, and measured against the probe.
#[derive(Clone, Copy)]
pub(super) struct Pass {
    pub(super) changed: u32,
    pub(super) probe: Option<Probe>,
}

/// A frame per lane: quaternion `(w, x, y, z)` and translation.
#[derive(Clone, Copy)]
struct Frame<T> {
    r: [T; 4],
    p: [T; 3],
}

/// One finger alone ([`Chain<Real>`]).
pub(super) fn pose_one(chain: &Chain<Real>, dofs: &[Real], base: &Iso3, pass: Pass, out: Out) {
    pose::<Real>(chain, dofs, std::slice::from_ref(base), pass, out);
}

/// Up to four fingers ([`Chain<L4>`]): in AVX2 registers where the processor has them, else
/// in arrays (the same bits).
pub(super) fn pose_lanes(chain: &Chain<L4>, dofs: &[Real], bases: &[Iso3], pass: Pass, out: Out) {
    #[cfg(target_arch = "x86_64")]
    if crate::math::simd() >= crate::math::Simd::Avx2 {
        // SAFETY: the processor has AVX2 (checked just above).
        unsafe { pose_avx2(chain, dofs, bases, pass, out) };
        return;
    }
    pose::<L4>(chain, dofs, bases, pass, out);
}

/// [`pose`] in AVX2 registers.
///
/// # Safety
/// The processor must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn pose_avx2(chain: &Chain<L4>, dofs: &[Real], bases: &[Iso3], pass: Pass, out: Out) {
    pose::<crate::math::lanes::avx2::V>(chain, dofs, bases, pass, out);
}

/// The chain of every lane from the base frames `bases` (one per finger of the chain);
/// writes the links, joint values, fingertips (and far links) of the lanes in `changed`.
///
/// The kernel and its helpers are `#[inline(always)]` and build arrays element by element
/// (no `[T; N]::map`, no closures over lanes), so that everything inlines into the AVX2
/// entry, whose target feature the intrinsics need: a call left out of line (the compiler's
/// choice for `map`) ran those lanes through out-of-line intrinsics, 5% more instructions
/// in the paper's PSO.
#[inline(always)]
fn pose<T: Lane>(chain: &Chain<T::Store>, dofs: &[Real], bases: &[Iso3], pass: Pass, out: Out) {
    let mut r0 = [[1.0; WIDTH], [0.0; WIDTH], [0.0; WIDTH], [0.0; WIDTH]];
    let mut p0 = [[0.0; WIDTH]; 3];
    for (l, b) in bases.iter().enumerate().take(chain.fingers) {
        let r = b.rotation.quaternion();
        (r0[0][l], r0[1][l], r0[2][l], r0[3][l]) = (r.w, r.i, r.j, r.k);
        for c in 0..3 {
            p0[c][l] = b.translation.vector[c];
        }
    }
    let mut t = Frame {
        r: [
            T::from_array(&r0[0]),
            T::from_array(&r0[1]),
            T::from_array(&r0[2]),
            T::from_array(&r0[3]),
        ],
        p: [
            T::from_array(&p0[0]),
            T::from_array(&p0[1]),
            T::from_array(&p0[2]),
        ],
    };
    let n = chain.joints.len();
    const BLOCK: usize = 4;
    for (b, block) in chain.joints.chunks(BLOCK).enumerate() {
        // The joint values and their half angles' sines and cosines, then the chain.
        let zero = T::splat(0.0);
        let mut ahead = [(zero, zero, zero); BLOCK];
        for (kb, (a, j)) in ahead.iter_mut().zip(block).enumerate() {
            let k = b * BLOCK + kb;
            let dof = T::gather(dofs, &chain.dofs[k * T::N..(k + 1) * T::N]);
            let q = T::load(&j.offset) + T::load(&j.ratio) * dof;
            let (sh, ch) = ((T::load(&j.theta) + q) * T::splat(0.5)).sin_cos();
            *a = (q, sh, ch);
        }
        for (kb, (j, &(q, sh, ch))) in block.iter().zip(&ahead).enumerate() {
            let k = b * BLOCK + kb;
            t = step(&t, j, sh, ch);
            let far = match &pass.probe {
                Some(probe) if j.geom & pass.changed != 0 => probe_far(j, &t, probe),
                _ => 0,
            };
            let qs = q.to_array();
            let [r0, r1, r2, r3] = t.r;
            let r = [r0.to_array(), r1.to_array(), r2.to_array(), r3.to_array()];
            let p = [t.p[0].to_array(), t.p[1].to_array(), t.p[2].to_array()];
            for l in (0..chain.fingers).filter(|l| pass.changed >> l & 1 != 0) {
                let i = chain.first_joint + l * n + k;
                if far >> l & 1 != 0 && k < 63 {
                    out.far[chain.first + l] |= 1 << k;
                }
                out.values[i] = qs[l];
                out.links[i] = Iso3::from_parts(
                    na::Translation3::new(p[0][l], p[1][l], p[2][l]),
                    Rot3::new_unchecked(na::Quaternion::new(r[0][l], r[1][l], r[2][l], r[3][l])),
                );
            }
        }
    }
    // The fingertips by the last frame, as nalgebra maps a point (`t w + u x t + v` with
    // `t = 2 (u x v)`, then the translation).
    let point = rotate(&t, &chain.tip_point);
    let point = [
        (point[0] + t.p[0]).to_array(),
        (point[1] + t.p[1]).to_array(),
        (point[2] + t.p[2]).to_array(),
    ];
    let [n0, n1, n2] = rotate(&t, &chain.tip_normal);
    let normal = [n0.to_array(), n1.to_array(), n2.to_array()];
    for l in (0..chain.fingers).filter(|l| pass.changed >> l & 1 != 0) {
        out.tips[chain.first + l] = TipFrame {
            point: Vec3::new(point[0][l], point[1][l], point[2][l]),
            normal: Vec3::new(normal[0][l], normal[1][l], normal[2][l]),
        };
    }
}

/// `v` rotated by `t`'s quaternion as nalgebra rotates a vector: `t w + u x t + v` with
/// `t = 2 (u x v)`.
#[inline(always)]
fn rotate<T: Lane>(t: &Frame<T>, v: &[T::Store; 3]) -> [T; 3] {
    let [w, x, y, z] = t.r;
    let two = T::splat(2.0);
    let [vx, vy, vz] = [T::load(&v[0]), T::load(&v[1]), T::load(&v[2])];
    let tx = (y * vz - z * vy) * two;
    let ty = (z * vx - x * vz) * two;
    let tz = (x * vy - y * vx) * two;
    let cx = y * tz - z * ty;
    let cy = z * tx - x * tz;
    let cz = x * ty - y * tx;
    [tx * w + cx + vx, ty * w + cy + vy, tz * w + cz + vz]
}

/// `t` moved by joint `j` at the half angle's `(sh, ch)` (module docs).
#[inline(always)]
fn step<T: Lane>(t: &Frame<T>, j: &JointLanes<T::Store>, sh: T, ch: T) -> Frame<T> {
    let two = T::splat(2.0);
    let ([jw, jx, jy, jz], [vx, vy, vz]) = match &j.step {
        Step::Dh { a, d, cb, sb } => {
            let (ct, st) = (ch * ch - sh * sh, two * sh * ch);
            let (a, cb, sb) = (T::load(a), T::load(cb), T::load(sb));
            (
                [ch * cb, ch * sb, sh * sb, sh * cb],
                [a * ct, a * st, T::load(d)],
            )
        }
        Step::Axis { o, v, t } => (
            [
                ch * T::load(&o[0]) + sh * T::load(&v[0]),
                ch * T::load(&o[1]) + sh * T::load(&v[1]),
                ch * T::load(&o[2]) + sh * T::load(&v[2]),
                ch * T::load(&o[3]) + sh * T::load(&v[3]),
            ],
            [T::load(&t[0]), T::load(&t[1]), T::load(&t[2])],
        ),
    };
    let [w, x, y, z] = t.r;
    let r = [
        w * jw - x * jx - y * jy - z * jz,
        w * jx + x * jw + y * jz - z * jy,
        w * jy - x * jz + y * jw + z * jx,
        w * jz + x * jy - y * jx + z * jw,
    ];
    let (sx, sy, sz) = (
        two * (y * vz - z * vy),
        two * (z * vx - x * vz),
        two * (x * vy - y * vx),
    );
    let p = t.p;
    Frame {
        r,
        p: [
            p[0] + vx + w * sx + (y * sz - z * sy),
            p[1] + vy + w * sy + (z * sx - x * sz),
            p[2] + vz + w * sz + (x * sy - y * sx),
        ],
    }
}

/// The lanes (of `geom`) whose link geometry, at the link frame `t` of joint `j`, lies beyond
/// the probe: the probe's centre into the link frame by the conjugate rotation
/// (`v - w s + u x s` with `s = 2 u x v`), its squared distance to the core segment (the
/// closest point's parameter clamped to `[0, 1]`) against the squared reach.
#[inline(always)]
fn probe_far<T: Lane>(j: &JointLanes<T::Store>, t: &Frame<T>, probe: &Probe) -> u32 {
    let two = T::splat(2.0);
    let [w, ux, uy, uz] = t.r;
    let c = probe.center;
    let v = [
        T::splat(c.x) - t.p[0],
        T::splat(c.y) - t.p[1],
        T::splat(c.z) - t.p[2],
    ];
    let (sx, sy, sz) = (
        two * (uy * v[2] - uz * v[1]),
        two * (uz * v[0] - ux * v[2]),
        two * (ux * v[1] - uy * v[0]),
    );
    let local = [
        v[0] - w * sx + (uy * sz - uz * sy),
        v[1] - w * sy + (uz * sx - ux * sz),
        v[2] - w * sz + (ux * sy - uy * sx),
    ];
    let ac = [
        local[0] - T::load(&j.ca[0]),
        local[1] - T::load(&j.ca[1]),
        local[2] - T::load(&j.ca[2]),
    ];
    let cab = [T::load(&j.cab[0]), T::load(&j.cab[1]), T::load(&j.cab[2])];
    let along = ac[0] * cab[0] + ac[1] * cab[1] + ac[2] * cab[2];
    let tt = (along * T::load(&j.inv_l2))
        .max(T::splat(0.0))
        .min(T::splat(1.0));
    let d = [
        ac[0] - cab[0] * tt,
        ac[1] - cab[1] * tt,
        ac[2] - cab[2] * tt,
    ];
    let d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    let reach = T::load(&j.cr) + T::splat(probe.radius);
    d2.gt_mask(reach * reach) & j.geom
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hand::human::human_hand;
    use crate::hand::{Hand, HandFrames};
    use crate::math::{rpy, UnitVec3};
    use rand::{RngExt, SeedableRng};

    fn same_bits(a: &HandFrames, b: &HandFrames) -> bool {
        let iso = |t: &Iso3| {
            let q = t.rotation.quaternion();
            let p = t.translation.vector;
            [q.w, q.i, q.j, q.k, p.x, p.y, p.z].map(Real::to_bits)
        };
        let v = |v: &Vec3| [v.x, v.y, v.z].map(Real::to_bits);
        a.links.iter().zip(&b.links).all(|(x, y)| iso(x) == iso(y))
            && (a.joint_values.iter().zip(&b.joint_values)).all(|(x, y)| x.to_bits() == y.to_bits())
            && (a.tips.iter().zip(&b.tips))
                .all(|(x, y)| v(&x.point) == v(&y.point) && v(&x.normal) == v(&y.normal))
    }

    /// The human hand with every DH joint replaced by an origin and a (random) axis, the
    /// geometry kept: a hand of origin-and-axis joints whose four fingers fit the lanes.
    fn axis_hand(seed: u64) -> Hand {
        let human = human_hand();
        let mut rng = crate::math::SwarmRng::seed_from_u64(seed);
        let mut fingers = human.fingers().to_vec();
        for j in fingers.iter_mut().flat_map(|f| f.joints.iter_mut()) {
            let JointFrame::Dh { a, d, .. } = j.frame else {
                unreachable!()
            };
            let origin = Iso3::from_parts(
                na::Translation3::new(a, 0.01 * rng.random::<Real>(), d),
                rpy(rng.random(), rng.random(), rng.random()),
            );
            let axis = Vec3::new(rng.random(), rng.random(), rng.random()) - Vec3::repeat(0.5);
            j.frame = JointFrame::Axis {
                origin,
                axis: UnitVec3::new_normalize(axis),
            };
        }
        Hand::assemble("axes".into(), vec![], fingers, human.dofs().to_vec())
            .unwrap_or_else(|e| panic!("{e}"))
    }

    /// The nalgebra product of the joint transforms (`Rz(theta + q) Tz(d) Tx(a) Rx(alpha)` or
    /// `origin Rot(axis, q)`), the fingertip mapped by the last: an independent FK.
    fn reference(hand: &Hand, dofs: &[Real], wrist: &Iso3) -> Vec<(Vec3, Vec3)> {
        (hand.fingers().iter())
            .map(|f| {
                let mut t = wrist * f.base;
                for j in &f.joints {
                    let q = j.drive.offset + j.drive.ratio * dofs[j.drive.dof];
                    t *= match &j.frame {
                        JointFrame::Dh { a, alpha, d, theta } => {
                            Iso3::rotation(Vec3::z() * (theta + q))
                                * Iso3::translation(0.0, 0.0, *d)
                                * Iso3::translation(*a, 0.0, 0.0)
                                * Iso3::rotation(Vec3::x() * *alpha)
                        }
                        JointFrame::Axis { origin, axis } => {
                            origin * Iso3::rotation(axis.into_inner() * q)
                        }
                    };
                }
                let point = t.transform_point(&na::Point3::from(f.tip.point)).coords;
                (point, t.rotation * f.tip.normal.into_inner())
            })
            .collect()
    }

    fn random_dofs(hand: &Hand, rng: &mut crate::math::SwarmRng, trial: usize) -> Vec<Real> {
        let mut dofs: Vec<Real> = (hand.dofs().iter())
            .map(|d| match rng.random_range(0..10) {
                0 => d.min,
                1 => d.max,
                2 => d.min - 2.0 + 4.0 * rng.random::<Real>(),
                _ => d.min + (d.max - d.min) * rng.random::<Real>(),
            })
            .collect();
        if trial % 50 == 0 {
            let i = trial / 50 % dofs.len();
            dofs[i] = [1e6, -3e5, Real::NAN][trial / 50 % 3];
        }
        dofs
    }

    /// DH (the human hand) and origin-and-axis joints: the kernel agrees with nalgebra's
    /// product of the joint transforms to 1e-14 m (points) and 1e-14 (normals), some ulps of a metre.
    #[test]
    fn the_kernel_agrees_with_the_product_of_the_joint_transforms() {
        let mut rng = crate::math::SwarmRng::seed_from_u64(11);
        for hand in [human_hand(), axis_hand(1), axis_hand(2)] {
            let mut frames = hand.new_frames();
            // Within two radians of the limits (`random_dofs` goes far beyond every 50th).
            for trial in (1..200).filter(|t| t % 50 != 0) {
                let dofs = random_dofs(&hand, &mut rng, trial);
                let wrist = Iso3::from_parts(
                    na::Translation3::new(rng.random(), rng.random(), rng.random()),
                    rpy(rng.random(), rng.random(), rng.random()),
                );
                hand.forward_unchecked(&dofs, &wrist, &mut frames);
                let want = reference(&hand, &dofs, &wrist);
                for ((point, normal), tip) in want.iter().zip(frames.fingertips()) {
                    assert!(
                        (point - tip.point).norm() < 1e-14,
                        "{trial}: {point} {tip:?}"
                    );
                    assert!(
                        (normal - tip.normal).norm() < 1e-14,
                        "{trial}: {normal} {tip:?}"
                    );
                }
            }
        }
    }

    /// Random configurations within and beyond the limits, some exactly at them, some far
    /// outside `sin_cos`'s range (1e6, -3e5, NaN), for DH and origin-and-axis hands: posed
    /// together (AVX2 where the processor has it), by the portable lanes, and one finger at
    /// a time, the same bits; the far links are those each link's distance says.
    #[test]
    fn lanes_give_the_bits_of_one_finger_at_a_time() {
        let mut rng = crate::math::SwarmRng::seed_from_u64(7);
        // Links found near and far.
        let mut seen = [0usize; 2];
        for hand in [human_hand(), axis_hand(3)] {
            assert_eq!(hand.groups.len(), 1);
            assert_eq!(hand.groups[0].fingers, 4);
            let (mut one, mut together, mut plain) =
                (hand.new_frames(), hand.new_frames(), hand.new_frames());
            for trial in 0..300 {
                let mut dofs = random_dofs(&hand, &mut rng, trial);
                let wrist = Iso3::from_parts(
                    na::Translation3::from(Vec3::new(rng.random(), rng.random(), rng.random())),
                    rpy(rng.random(), rng.random(), rng.random()),
                );
                for f in [&mut one, &mut together, &mut plain] {
                    hand.set_palm_unchecked(&wrist, f);
                }
                // Every finger, then three (two of the group of four), then two (one of the
                // group, posed alone) over the same buffers.
                let masks = [
                    [true; 5],
                    [false, true, true, false, true],
                    [true, false, false, false, true],
                ];
                for mask in masks {
                    for fi in (0..5).filter(|&fi| mask[fi]) {
                        hand.forward_finger_unchecked(fi, &dofs, &mut one);
                    }
                    // A probe about the palm, so that some links are beyond it and some not.
                    let centre = wrist.translation.vector
                        + Vec3::new(rng.random(), rng.random(), rng.random()) * 0.2
                        - Vec3::repeat(0.1);
                    let probe = Probe::new(centre, 0.1 * rng.random::<Real>());
                    let (mut far, mut far_plain) = ([u64::MAX; 5], [0u64; 5]);
                    hand.forward_fingers_probed(&mask, &dofs, &mut together, probe, &mut far);
                    // The portable lanes for the group of four whatever the processor, the
                    // fifth finger alone.
                    let changed = (mask[..4].iter().rev()).fold(0, |m, c| m << 1 | u32::from(*c));
                    let out = Out {
                        links: &mut plain.links,
                        values: &mut plain.joint_values,
                        tips: &mut plain.tips,
                        far: &mut far_plain,
                    };
                    let pass = Pass { changed, probe };
                    let bases = plain.bases.clone();
                    pose::<L4>(&hand.groups[0], &dofs, &bases[..4], pass, out);
                    if mask[4] {
                        hand.forward_finger_unchecked(4, &dofs, &mut plain);
                    }
                    assert!(same_bits(&one, &together), "trial {trial}, mask {mask:?}");
                    assert!(same_bits(&one, &plain), "trial {trial}, mask {mask:?}");
                    let probe = probe.unwrap_or_else(|| unreachable!());
                    for fi in (0..5).filter(|&fi| mask[fi]) {
                        let f = &hand.fingers()[fi];
                        if fi < 4 && changed.count_ones() >= 2 {
                            assert_eq!(far_plain[fi] | MEASURED, far[fi], "trial {trial}");
                        }
                        assert_eq!(far[fi] & MEASURED, MEASURED);
                        // Each link found far truly is (its world segment's distance less
                        // its radius), and each truly beyond by a micrometre is found.
                        for (k, j) in f.joints.iter().enumerate() {
                            let [Geometry::Capsule { a, b, radius }] = j.geometry.as_slice() else {
                                assert_eq!(far[fi] >> k & 1, 0);
                                continue;
                            };
                            let link = &one.links[f.first_joint + k];
                            let (wa, wb) =
                                (link * na::Point3::from(*a), link * na::Point3::from(*b));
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
                    // Perturb so the second mask changes what it poses.
                    dofs.iter_mut().for_each(|d| *d += 0.01);
                }
            }
        }
        assert!(seen[0] > 500 && seen[1] > 500, "{seen:?}");
    }

    #[test]
    fn hands_the_lanes_do_not_fit_are_posed_one_finger_at_a_time() {
        let hand = human_hand();
        assert_eq!(groups(hand.fingers()).len(), 1);
        // A finger of the group of four with one joint fewer.
        let mut short = hand.fingers().to_vec();
        short[1].joints.pop();
        assert!(groups(&short).is_empty());
        // One joint given by origin and axis among DH joints at its position.
        let mut axis = hand.fingers().to_vec();
        axis[2].joints[1].frame = JointFrame::Axis {
            origin: Iso3::identity(),
            axis: UnitVec3::new_normalize(Vec3::z()),
        };
        assert!(groups(&axis).is_empty());
        // Origin and axis at every joint: they fit.
        assert_eq!(groups(axis_hand(4).fingers()).len(), 1);
        // One finger, or a lone finger in the second group of four.
        assert!(groups(&hand.fingers()[..1]).is_empty());
        assert_eq!(groups(&hand.fingers()[..4])[0].fingers, 4);
        assert!(Chain::<Real>::new(0, &hand.fingers()[..2]).is_none());
    }
}
