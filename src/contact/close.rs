//! Closing fingers until first touch (GraspIt's auto-grasp).
//!
//! Each finger's closing variables (its DOF whose [`CloseDirection`] is not `None`) move
//! together from their current values `d0` to their closing limits `d1` along
//! `d(s) = d0 + s (d1 - d0)`, `s in [0, 1]`, so they keep fixed ratios. The finger stops at
//! the first `s` where any of its bodies (link geometry or fingertip pad) touches the object.
//!
//! The search is exact and cannot tunnel through the object: *conservative advancement*
//! (Mirtich 1996) steps `s += gap(s) / V`, where `V` bounds the speed of every point of the
//! finger with respect to `s` (the sum over joints of `|dq/ds|` times the joint's reach), so
//! a step never passes the first contact. Once the gap is below the tolerance, a secant
//! step brackets the root and Illinois regula falsi refines it to `precision`.
//! A finger that already penetrates at `s = 0` is reported as such and left where it is.

use super::detect::LinkId;
use super::ContactOptions;
use crate::hand::{CloseDirection, Hand, HandFrames, JointFrame};
use crate::math::{Iso3, Real};
use crate::object::Object;

/// How a finger's closing ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CloseOutcome {
    /// The fingertip touched first.
    Fingertip {
        /// Closing parameter at contact.
        s: Real,
        /// Final gap (m).
        gap: Real,
    },
    /// Another body of the finger touched first.
    Link {
        /// Which body.
        link: LinkId,
        /// Closing parameter at contact.
        s: Real,
    },
    /// The closing variables reached their limits without contact.
    LimitsReached,
    /// The finger already penetrated the object before closing.
    StartsInCollision,
    /// The finger has no closing variable.
    Fixed,
}

impl CloseOutcome {
    /// True for a fingertip contact.
    pub fn is_fingertip(&self) -> bool {
        matches!(self, CloseOutcome::Fingertip { .. })
    }
}

/// Closing settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosingOptions {
    /// Contact detection settings (the tolerance decides what touches).
    pub contact: ContactOptions,
    /// Precision of the first-touch gap (m).
    pub precision: Real,
    /// Iteration cap per finger.
    pub max_iterations: usize,
}

impl Default for ClosingOptions {
    fn default() -> Self {
        ClosingOptions {
            contact: ContactOptions::default(),
            precision: 1e-6,
            max_iterations: 200,
        }
    }
}

/// Precomputed per-hand data for closing, and scratch buffers: build once, reuse.
#[derive(Debug, Clone)]
pub struct Closer {
    /// Reach of each joint: a bound on the distance from its axis point to any point of the
    /// bodies it moves.
    reach: Vec<Real>,
    start: Vec<Real>,
}

impl Closer {
    /// Precompute reach bounds for a hand.
    pub fn new(hand: &Hand) -> Closer {
        let mut reach = vec![0.0; hand.joint_count()];
        for f in hand.fingers() {
            let n = f.joints.len();
            // Extent of the bodies of link k around its own frame origin.
            let mut extent = vec![0.0_f64; n];
            for (k, j) in f.joints.iter().enumerate() {
                for g in &j.geometry {
                    let e = match g {
                        crate::hand::Geometry::Capsule { a, b, radius } => {
                            a.norm().max(b.norm()) + radius
                        }
                        crate::hand::Geometry::Sphere { center, radius } => center.norm() + radius,
                        crate::hand::Geometry::Box { pose, half_extents } => {
                            pose.translation.vector.norm() + half_extents.norm()
                        }
                    };
                    extent[k] = extent[k].max(e);
                }
            }
            extent[n - 1] = extent[n - 1].max(f.tip.point.norm() + f.tip.radius);
            // Distance from joint k's axis point to link k's frame origin, and from link k's
            // origin to joint k+1's axis point.
            let to_frame = |j: &crate::hand::Joint| match &j.frame {
                JointFrame::Dh { a, d, .. } => a.hypot(*d),
                JointFrame::Axis { .. } => 0.0,
            };
            let to_next = |j: &crate::hand::Joint| match &j.frame {
                JointFrame::Dh { .. } => 0.0,
                JointFrame::Axis { origin, .. } => origin.translation.vector.norm(),
            };
            for k in 0..n {
                let mut chain = 0.0;
                let mut best: Real = 0.0;
                for (m, (joint, ext)) in f.joints.iter().zip(&extent).enumerate().skip(k) {
                    chain += to_frame(joint);
                    best = best.max(chain + ext);
                    if let Some(next) = f.joints.get(m + 1) {
                        chain += to_next(next);
                    }
                }
                reach[f.first_joint() + k] = best;
            }
        }
        Closer {
            reach,
            start: vec![0.0; hand.dof_count()],
        }
    }

    /// Close every finger of a hand placed at `wrist`, moving `dofs` in place; `frames`
    /// ends up holding the closed configuration and `outcomes` one entry per finger.
    #[allow(clippy::too_many_arguments)]
    pub fn close_all(
        &mut self,
        hand: &Hand,
        dofs: &mut [Real],
        wrist: &Iso3,
        object: &Object,
        opts: &ClosingOptions,
        frames: &mut HandFrames,
        outcomes: &mut [CloseOutcome],
    ) -> crate::Result<()> {
        hand.forward_into(dofs, wrist, frames)?;
        for (fi, out) in outcomes.iter_mut().enumerate().take(hand.fingers().len()) {
            *out = self.close_finger(hand, fi, dofs, object, opts, frames);
        }
        Ok(())
    }

    /// Close one finger; `frames` must hold the current configuration (palm included).
    pub fn close_finger(
        &mut self,
        hand: &Hand,
        finger: usize,
        dofs: &mut [Real],
        object: &Object,
        opts: &ClosingOptions,
        frames: &mut HandFrames,
    ) -> CloseOutcome {
        let tol = opts.contact.tolerance;
        let f = &hand.fingers()[finger];
        // Speed bound V = sum_j |ratio_j (d1 - d0)| reach_j.
        let mut speed = 0.0;
        for (k, j) in f.joints.iter().enumerate() {
            let delta = close_target(hand, j.drive.dof).map_or(0.0, |t| t - dofs[j.drive.dof]);
            speed += (j.drive.ratio * delta).abs() * self.reach[f.first_joint() + k];
        }
        for (i, d) in hand.dofs().iter().enumerate() {
            if d.finger == finger {
                self.start[i] = dofs[i];
            }
        }
        let start = &self.start;
        // Gaps up to this are exact, larger ones may be lower bounds (which keep each step
        // safe, only shorter). A mesh's exact capsule distance costs a BVH walk growing with
        // this margin while its distance grid bounds the rest: three tolerances (half the
        // closing time onto the 2,000-triangle apple); primitives' exact distances are cheap.
        let reach_gap = tol.max(1e-3)
            * if matches!(object.shape(), crate::object::Shape::Mesh(_)) {
                3.0
            } else {
                10.0
            };
        let eval = |s: Real, dofs: &mut [Real], frames: &mut HandFrames| {
            for (i, d) in hand.dofs().iter().enumerate() {
                if d.finger == finger {
                    if let Some(t) = close_target(hand, i) {
                        dofs[i] = start[i] + s * (t - start[i]);
                    }
                }
            }
            hand.forward_finger_unchecked(finger, dofs, frames);
            finger_gap(hand, finger, object, frames, reach_gap)
        };
        let (mut g, mut link) = eval(0.0, dofs, frames);
        if g < -tol {
            return CloseOutcome::StartsInCollision;
        }
        if speed == 0.0 {
            return CloseOutcome::Fixed;
        }
        // Conservative advancement: each step is safe, so the first touch is never skipped.
        let (mut s, mut s_prev, mut g_prev) = (0.0, Real::NAN, Real::NAN);
        let mut iters = 0;
        while g > tol && iters < opts.max_iterations {
            iters += 1;
            let next = s + g / speed;
            if next >= 1.0 {
                (g, link) = eval(1.0, dofs, frames);
                return if g > tol {
                    CloseOutcome::LimitsReached
                } else {
                    outcome(1.0, g, link)
                };
            }
            (s_prev, g_prev) = (s, g);
            s = next;
            (g, link) = eval(s, dofs, frames);
        }
        if g.abs() <= opts.precision || g < 0.0 {
            return outcome(s, g, link);
        }
        // Bracket the root g = 0 with a secant step past it, then Illinois regula falsi.
        let rate = if s > s_prev {
            (g_prev - g) / (s - s_prev)
        } else {
            0.0
        };
        let mut step = if rate > 0.0 {
            1.5 * g / rate
        } else {
            2.0 * g / speed
        };
        let (mut a, mut ga) = (s, g);
        let (mut b, mut gb) = (a, g);
        for _ in 0..60 {
            b = (a + step).min(1.0);
            gb = eval(b, dofs, frames).0;
            if gb <= 0.0 || b >= 1.0 {
                break;
            }
            (a, ga) = (b, gb);
            step *= 2.0;
        }
        if gb > 0.0 {
            // No sign change before the limits: a graze within the tolerance.
            let (g, link) = eval(a, dofs, frames);
            return outcome(a, g, link);
        }
        let mut side = 0;
        let mut x = a;
        for _ in 0..100 {
            x = (a * gb - b * ga) / (gb - ga);
            let gx = eval(x, dofs, frames).0;
            if gx.abs() <= opts.precision {
                break;
            }
            if gx > 0.0 {
                (a, ga) = (x, gx);
                if side == 1 {
                    gb /= 2.0;
                }
                side = 1;
            } else {
                (b, gb) = (x, gx);
                if side == -1 {
                    ga /= 2.0;
                }
                side = -1;
            }
        }
        let (mut g, mut link) = eval(x, dofs, frames);
        if g < -opts.precision {
            // Never stop inside the object: take the safe end of the bracket.
            (g, link) = eval(a, dofs, frames);
            x = a;
        }
        outcome(x, g, link)
    }
}

fn close_target(hand: &Hand, dof: usize) -> Option<Real> {
    let d = &hand.dofs()[dof];
    match d.close {
        CloseDirection::Max => Some(d.max),
        CloseDirection::Min => Some(d.min),
        CloseDirection::None => None,
    }
}

fn outcome(s: Real, gap: Real, link: LinkId) -> CloseOutcome {
    match link {
        LinkId::Fingertip { .. } => CloseOutcome::Fingertip { s, gap },
        other => CloseOutcome::Link { link: other, s },
    }
}

/// Smallest gap over a finger's bodies, and which body; link touches near the pad are
/// attributed to the fingertip.
fn finger_gap(
    hand: &Hand,
    finger: usize,
    object: &Object,
    frames: &HandFrames,
    max_gap: Real,
) -> (Real, LinkId) {
    let f = &hand.fingers()[finger];
    let tip = frames.fingertips()[finger];
    let tip_gap = object.signed_distance_within(&tip.point, max_gap + f.tip.radius) - f.tip.radius;
    let mut best = (tip_gap, LinkId::Fingertip { finger });
    for (k, joint) in f.joints.iter().enumerate() {
        let frame = &frames.links()[f.first_joint() + k];
        for g in &joint.geometry {
            // Geometry certainly farther than the closest so far cannot replace it.
            if object.gap_exceeds(g, frame, best.0) {
                continue;
            }
            let c = object.clearance(g, frame, max_gap);
            // Within a pad radius of the tip centre, a link touch is the pad's.
            let near_tip = (c.on_geometry - tip.point).norm() <= f.tip.radius + 1e-9;
            if c.gap < best.0 - 1e-12 && !(near_tip && c.gap >= tip_gap - 1e-9) {
                best = (c.gap, LinkId::Link { finger, joint: k });
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hand::{Dof, Drive, Finger, Fingertip, Geometry, Joint};
    use crate::math::{UnitVec3, Vec3};

    /// One link of length `l` along x rotating about z from 0 to 180 degrees; optional
    /// capsule of radius `rc` along the link; a point fingertip at its end.
    fn one_link(l: f64, rc: Option<f64>) -> Hand {
        let joint = Joint {
            name: "j".into(),
            frame: JointFrame::Dh {
                a: l,
                alpha: 0.0,
                d: 0.0,
                theta: 0.0,
            },
            min: 0.0,
            max: std::f64::consts::PI,
            drive: Drive {
                dof: 0,
                ratio: 1.0,
                offset: 0.0,
            },
            geometry: rc
                .map(|r| {
                    vec![Geometry::Capsule {
                        a: Vec3::new(-l, 0.0, 0.0),
                        b: Vec3::zeros(),
                        radius: r,
                    }]
                })
                .unwrap_or_default(),
        };
        let finger = Finger {
            name: "f".into(),
            base: Iso3::identity(),
            joints: vec![joint],
            tip: Fingertip {
                point: Vec3::zeros(),
                normal: UnitVec3::new_normalize(Vec3::y()),
                radius: 0.0,
            },
            first_joint: 0,
        };
        let dof = Dof {
            name: "j".into(),
            min: f64::NEG_INFINITY,
            max: f64::INFINITY,
            close: CloseDirection::Max,
            finger: 0,
        };
        Hand::assemble("one".into(), vec![], vec![finger], vec![dof]).unwrap()
    }

    fn sphere_at(r: f64, c: Vec3) -> Object {
        Object::new("s", crate::object::Shape::Sphere { radius: r })
            .unwrap()
            .with_pose(Iso3::translation(c.x, c.y, c.z))
    }

    fn close_one(hand: &Hand, obj: &Object) -> (CloseOutcome, f64) {
        let mut closer = Closer::new(hand);
        let mut dofs = vec![0.0];
        let mut frames = hand.new_frames();
        let mut out = [CloseOutcome::Fixed];
        closer
            .close_all(
                hand,
                &mut dofs,
                &Iso3::identity(),
                obj,
                &ClosingOptions::default(),
                &mut frames,
                &mut out,
            )
            .unwrap();
        (out[0], dofs[0])
    }

    #[test]
    fn fingertip_first_touch_matches_the_circle_sphere_intersection() {
        // Tip on a circle of radius L; sphere of radius r at distance D, angle phi: first
        // touch at theta = phi - acos((L^2 + D^2 - r^2) / (2 L D)).
        let (l, r, d, phi) = (0.1, 0.02, 0.11, 1.2f64);
        let hand = one_link(l, None);
        let obj = sphere_at(r, Vec3::new(d * phi.cos(), d * phi.sin(), 0.0));
        let (out, q) = close_one(&hand, &obj);
        let expect = phi - ((l * l + d * d - r * r) / (2.0 * l * d)).acos();
        assert!(out.is_fingertip(), "{out:?}");
        // Gap within 1e-6 m on a lever of 0.1 m: angle within ~1e-5 rad.
        assert!((q - expect).abs() < 2e-5, "{q} vs {expect}");
        let CloseOutcome::Fingertip { gap, .. } = out else {
            unreachable!()
        };
        assert!(gap.abs() <= 1e-6 && gap >= -1e-6, "{gap}");
    }

    #[test]
    fn link_touches_first_when_the_object_is_inside_the_tip_circle() {
        // A sphere closer to the axis than the link length: the link's side hits it at
        // theta = phi - asin((r + rc) / D).
        let (l, rc, r, d, phi) = (0.1, 0.008, 0.015, 0.05, 1.0f64);
        let hand = one_link(l, Some(rc));
        let obj = sphere_at(r, Vec3::new(d * phi.cos(), d * phi.sin(), 0.0));
        let (out, q) = close_one(&hand, &obj);
        assert!(
            matches!(
                out,
                CloseOutcome::Link {
                    link: LinkId::Link {
                        finger: 0,
                        joint: 0
                    },
                    ..
                }
            ),
            "{out:?}"
        );
        let expect = phi - ((r + rc) / d).asin();
        assert!((q - expect).abs() < 1e-4, "{q} vs {expect}");
    }

    #[test]
    fn limits_and_initial_collision() {
        let hand = one_link(0.1, Some(0.008));
        let far = sphere_at(0.02, Vec3::new(0.0, -0.5, 0.0));
        assert_eq!(close_one(&hand, &far).0, CloseOutcome::LimitsReached);
        let on_link = sphere_at(0.02, Vec3::new(0.05, 0.0, 0.0));
        assert_eq!(
            close_one(&hand, &on_link).0,
            CloseOutcome::StartsInCollision
        );
    }

    #[test]
    fn thin_plate_is_not_tunnelled_through() {
        // A thin box right in the tip's path: a fixed-step search with large steps would jump
        // it; conservative advancement cannot.
        let hand = one_link(0.1, None);
        let plate = Object::new(
            "plate",
            crate::object::Shape::Cuboid {
                half_extents: Vec3::new(0.03, 0.0005, 0.03),
            },
        )
        .unwrap()
        .with_pose(Iso3::rotation(Vec3::z() * 0.7) * Iso3::translation(0.1, 0.0, 0.0));
        let (out, q) = close_one(&hand, &plate);
        assert!(out.is_fingertip(), "{out:?}");
        assert!(q < 0.7 && q > 0.6, "{q}");
    }
}
