//! Forward kinematics and fingertip Jacobians.
//!
//! For finger `f` with joints `1..n`, the world frame of link `i` is
//! `T_world_palm * T_palm_base(f) * prod_{k<=i} T_k(q_k)`, with `T_k` the joint's
//! Denavit-Hartenberg or origin+axis transform. The fingertip point `p` and pad normal are the
//! site's coordinates mapped by the last link frame. The position Jacobian of the fingertip
//! with respect to the finger's joint angles (Walha et al. 2012, eq. 6) has the columns
//! `J_k = z_k x (p - o_k)`, with `z_k` and `o_k` the world axis and a point of joint `k`; with
//! respect to a driven variable `d` it is `sum_k ratio_k J_k` over the joints `d` drives.
//!
//! ```
//! use graspswarm::hand::human::human_hand;
//! let hand = human_hand();
//! let mut frames = hand.new_frames();
//! let pose = hand.zero_pose();
//! hand.forward_into(&pose.dofs, &pose.wrist, &mut frames).unwrap();
//! let tip = frames.fingertips()[1].point;
//! assert!(tip.x > 0.1); // the index fingertip lies distal of the palm
//! ```

use super::chain::{self, MEASURED};
use super::frames::{HandFrames, TipFrame};
use super::model::JointFrame;
use super::Hand;
use crate::error::Result;
use crate::math::{Iso3, Real, Vec3};
use nalgebra as na;

impl Hand {
    /// Buffers sized for this hand.
    pub fn new_frames(&self) -> HandFrames {
        let n = self.joint_count;
        HandFrames {
            palm: Iso3::identity(),
            bases: self.fingers.iter().map(|f| f.base).collect(),
            links: vec![Iso3::identity(); n],
            joint_values: vec![0.0; n],
            tips: vec![
                TipFrame {
                    point: Vec3::zeros(),
                    normal: Vec3::z()
                };
                self.fingers.len()
            ],
        }
    }

    /// Forward kinematics of a pose; allocates its result. See [`Hand::forward_into`].
    pub fn forward(&self, pose: &super::HandPose) -> Result<HandFrames> {
        let mut f = self.new_frames();
        self.forward_into(&pose.dofs, &pose.wrist, &mut f)?;
        Ok(f)
    }

    /// Forward kinematics into reusable buffers. Errors name the joint that is out of range,
    /// not finite, or a wrong-length configuration.
    pub fn forward_into(&self, dofs: &[Real], wrist: &Iso3, out: &mut HandFrames) -> Result<()> {
        self.check_dofs(dofs)?;
        crate::error::check_finite(
            || "wrist translation".into(),
            wrist.translation.vector.norm(),
        )?;
        crate::error::check_finite(|| "wrist rotation".into(), wrist.rotation.angle())?;
        self.forward_unchecked(dofs, wrist, out);
        Ok(())
    }

    /// Forward kinematics after clamping the driven variables into their limits (`dofs` is
    /// clamped in place; NaN becomes the lower limit).
    pub fn forward_clamped_into(
        &self,
        dofs: &mut [Real],
        wrist: &Iso3,
        out: &mut HandFrames,
    ) -> Result<()> {
        self.clamp_dofs(dofs);
        self.forward_into(dofs, wrist, out)
    }

    /// Forward kinematics without checks (the caller guarantees a valid configuration).
    pub fn forward_unchecked(&self, dofs: &[Real], wrist: &Iso3, out: &mut HandFrames) {
        self.set_palm_unchecked(wrist, out);
        self.forward_all_fingers_unchecked(dofs, out);
    }

    /// Set the palm frame only (the fingers' frames then follow from
    /// [`Hand::forward_finger_unchecked`]).
    pub fn set_palm_unchecked(&self, wrist: &Iso3, out: &mut HandFrames) {
        out.palm = *wrist;
        for (b, f) in out.bases.iter_mut().zip(&self.fingers) {
            *b = wrist * f.base;
        }
    }

    /// Recompute one finger's frames only, given the palm frame already in `out` (set by
    /// [`Hand::set_palm_unchecked`] or a whole forward pass).
    pub fn forward_finger_unchecked(&self, finger: usize, dofs: &[Real], out: &mut HandFrames) {
        self.pose_alone(finger, dofs, out, None, &mut []);
    }

    /// Finger `fi` posed alone, and with a probe its links measured into `far[fi]`.
    fn pose_alone(
        &self,
        fi: usize,
        dofs: &[Real],
        out: &mut HandFrames,
        probe: Option<chain::Probe>,
        far: &mut [u64],
    ) {
        let o = chain::Out {
            links: &mut out.links,
            values: &mut out.joint_values,
            tips: &mut out.tips,
            far,
        };
        let pass = chain::Pass { changed: 1, probe };
        chain::pose_one(&self.chains[fi], dofs, &out.bases[fi], pass, o);
    }

    /// World axis and a world point on it (the joint's origin) of joint `k` of `finger`: the
    /// frame before the joint's rotation (the finger's base for its first joint, else the
    /// previous link) gives them.
    pub fn joint_axis(&self, frames: &HandFrames, finger: usize, k: usize) -> (Vec3, Vec3) {
        let f = &self.fingers[finger];
        let t = if k == 0 {
            frames.bases[finger]
        } else {
            frames.links[f.first_joint + k - 1]
        };
        match &f.joints[k].frame {
            JointFrame::Dh { .. } => {
                // The rotated z axis, from the quaternion (w, x, y, z) directly.
                let r = t.rotation.quaternion();
                let (w, x, y, z) = (r.w, r.i, r.j, r.k);
                let axis = Vec3::new(
                    2.0 * (x * z + w * y),
                    2.0 * (y * z - w * x),
                    1.0 - 2.0 * (x * x + y * y),
                );
                (axis, t.translation.vector)
            }
            JointFrame::Axis { origin, axis } => {
                let pre = t * origin;
                (pre.rotation * axis.into_inner(), pre.translation.vector)
            }
        }
    }

    /// [`Hand::joint_axis`] of every joint, in flat joint order (allocates).
    pub fn joint_axes(&self, frames: &HandFrames) -> Vec<(Vec3, Vec3)> {
        (0..self.fingers.len())
            .flat_map(|fi| (0..self.fingers[fi].joints.len()).map(move |k| (fi, k)))
            .map(|(fi, k)| self.joint_axis(frames, fi, k))
            .collect()
    }

    /// Position Jacobian of a fingertip with respect to the finger's joint angles
    /// (eq. 6), one column per joint of the finger, written into `out` (length = the
    /// finger's joint count).
    pub fn fingertip_jacobian_joints_into(
        &self,
        frames: &HandFrames,
        finger: usize,
        out: &mut [Vec3],
    ) {
        let f = &self.fingers[finger];
        let p = frames.tips[finger].point;
        for (k, col) in out.iter_mut().enumerate().take(f.joints.len()) {
            let (axis, origin) = self.joint_axis(frames, finger, k);
            *col = axis.cross(&(p - origin));
        }
    }

    /// Position Jacobian of a fingertip with respect to all driven variables (3 x DOF):
    /// zero columns for variables of other fingers.
    pub fn fingertip_jacobian(&self, frames: &HandFrames, finger: usize) -> na::Matrix3xX<Real> {
        let f = &self.fingers[finger];
        let mut cols = vec![Vec3::zeros(); f.joints.len()];
        self.fingertip_jacobian_joints_into(frames, finger, &mut cols);
        let mut j = na::Matrix3xX::zeros(self.dofs.len());
        for (joint, col) in f.joints.iter().zip(&cols) {
            let mut c = j.column_mut(joint.drive.dof);
            c += col * joint.drive.ratio;
        }
        j
    }
}

impl Hand {
    /// [`Hand::forward_finger_unchecked`] for every finger `i` with `changed[i]` (one flag
    /// per finger), the same bits: the changed fingers of a group that fits the lanes
    /// together when there are two or more, the others one at a time.
    pub(crate) fn forward_fingers_unchecked(
        &self,
        changed: &[bool],
        dofs: &[Real],
        out: &mut HandFrames,
    ) {
        self.forward_fingers_probed(changed, dofs, out, None, &mut []);
    }

    /// [`Hand::forward_fingers_unchecked`], and with a probe (and `far.len()` at least the
    /// finger count), for every finger `i` posed, `far[i]` set to [`MEASURED`] and the links
    /// found beyond the probe: bit `k` for the link after joint `k` when its one geometry (a
    /// ball or a capsule, [`chain::measurable`]) lies farther than the probe's radius from its
    /// centre ([`chain::Probe`]). Links with other geometry report none (0 bits), so a caller
    /// tests those itself; a bit, set or clear, is certain up to rounding (the squared
    /// distances, some 1e-16 relative).
    pub(crate) fn forward_fingers_probed(
        &self,
        changed: &[bool],
        dofs: &[Real],
        out: &mut HandFrames,
        probe: Option<chain::Probe>,
        far: &mut [u64],
    ) {
        let probe = probe.filter(|_| far.len() >= self.fingers.len());
        let word = if probe.is_some() { MEASURED } else { 0 };
        for (f, c) in far.iter_mut().zip(changed) {
            if *c {
                *f = word;
            }
        }
        let mut next = self.groups.iter().peekable();
        let mut fi = 0;
        while fi < self.fingers.len() {
            let Some(g) = next.next_if(|g| g.first == fi) else {
                if changed[fi] {
                    self.pose_alone(fi, dofs, out, probe, far);
                }
                fi += 1;
                continue;
            };
            let flags = &changed[fi..fi + g.fingers];
            let mask = (flags.iter().enumerate()).fold(0u32, |m, (l, c)| m | (u32::from(*c) << l));
            if mask.count_ones() < 2 {
                // One finger costs less alone than a pass of the lanes.
                for (l, _) in flags.iter().enumerate().filter(|(_, c)| **c) {
                    self.pose_alone(fi + l, dofs, out, probe, far);
                }
            } else {
                let o = chain::Out {
                    links: &mut out.links,
                    values: &mut out.joint_values,
                    tips: &mut out.tips,
                    far: &mut *far,
                };
                let pass = chain::Pass {
                    changed: mask,
                    probe,
                };
                chain::pose_lanes(g, dofs, &out.bases[fi..fi + g.fingers], pass, o);
            }
            fi += g.fingers;
        }
    }

    /// Every finger posed (see [`Hand::forward_fingers_unchecked`]).
    pub(super) fn forward_all_fingers_unchecked(&self, dofs: &[Real], out: &mut HandFrames) {
        const ALL: [bool; 64] = [true; 64];
        if self.fingers.len() <= ALL.len() {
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
    use crate::hand::{CloseDirection, Dof, Drive, Finger, Fingertip, Geometry, HandPose, Joint};
    use crate::math::{deg, Mat3, UnitVec3};
    use proptest::prelude::*;

    /// A planar 2-link finger along x, flexing about -y by DH: easy to compute by hand.
    fn planar(l1: f64, l2: f64) -> Hand {
        let dh = |a| JointFrame::Dh {
            a,
            alpha: 0.0,
            d: 0.0,
            theta: 0.0,
        };
        let joint = |name: &str, a, dof| Joint {
            name: name.into(),
            frame: dh(a),
            min: -3.0,
            max: 3.0,
            drive: Drive {
                dof,
                ratio: 1.0,
                offset: 0.0,
            },
            geometry: vec![Geometry::Capsule {
                a: Vec3::new(-a, 0.0, 0.0),
                b: Vec3::zeros(),
                radius: 0.01,
            }],
        };
        let finger = Finger {
            name: "f".into(),
            base: Iso3::identity(),
            joints: vec![joint("j1", l1, 0), joint("j2", l2, 1)],
            tip: Fingertip {
                point: Vec3::zeros(),
                normal: UnitVec3::new_normalize(Vec3::y()),
                radius: 0.0,
            },
            first_joint: 0,
        };
        let dof = |name: &str| Dof {
            name: name.into(),
            min: f64::NEG_INFINITY,
            max: f64::INFINITY,
            close: CloseDirection::Max,
            finger: 0,
        };
        Hand::assemble(
            "planar".into(),
            vec![],
            vec![finger],
            vec![dof("j1"), dof("j2")],
        )
        .unwrap()
    }

    #[test]
    fn planar_fk_matches_hand_computation() {
        let h = planar(0.1, 0.05);
        let f = h
            .forward(&HandPose {
                dofs: vec![0.0, 0.0],
                wrist: Iso3::identity(),
            })
            .unwrap();
        assert!((f.fingertips()[0].point - Vec3::new(0.15, 0.0, 0.0)).norm() < 1e-15);
        // First joint at 90 degrees: the chain points along +y.
        let f = h
            .forward(&HandPose {
                dofs: vec![deg(90.0), 0.0],
                wrist: Iso3::identity(),
            })
            .unwrap();
        assert!((f.fingertips()[0].point - Vec3::new(0.0, 0.15, 0.0)).norm() < 1e-15);
        // Second joint at 90 degrees: (0.1, 0.05).
        let f = h
            .forward(&HandPose {
                dofs: vec![0.0, deg(90.0)],
                wrist: Iso3::identity(),
            })
            .unwrap();
        assert!((f.fingertips()[0].point - Vec3::new(0.1, 0.05, 0.0)).norm() < 1e-15);
        // 30 + 60 degrees: (0.1 cos30, 0.1 sin30 + 0.05).
        let f = h
            .forward(&HandPose {
                dofs: vec![deg(30.0), deg(60.0)],
                wrist: Iso3::identity(),
            })
            .unwrap();
        let expect = Vec3::new(0.1 * deg(30.0).cos(), 0.1 * 0.5 + 0.05, 0.0);
        assert!((f.fingertips()[0].point - expect).norm() < 1e-15);
    }

    #[test]
    fn wrist_pose_moves_everything_rigidly() {
        let h = planar(0.1, 0.05);
        let wrist = Iso3::from_parts(
            na::Translation3::new(1.0, 2.0, 3.0),
            crate::math::rpy(0.0, 0.0, deg(90.0)),
        );
        let f = h
            .forward(&HandPose {
                dofs: vec![0.0, 0.0],
                wrist,
            })
            .unwrap();
        assert!((f.fingertips()[0].point - Vec3::new(1.0, 2.15, 3.0)).norm() < 1e-14);
    }

    #[test]
    fn wrong_length_and_out_of_range_are_named_errors() {
        let h = human_hand();
        let mut frames = h.new_frames();
        let err = h
            .forward_into(&[0.0; 3], &Iso3::identity(), &mut frames)
            .unwrap_err();
        assert!(
            matches!(
                err,
                crate::Error::ConfigLength {
                    expected: 15,
                    got: 3,
                    ..
                }
            ),
            "{err}"
        );
        let mut d = h.zero_pose().dofs;
        let k = h.dof_index("index_mcp").unwrap();
        d[k] = deg(120.0);
        let err = h
            .forward_into(&d, &Iso3::identity(), &mut frames)
            .unwrap_err();
        match err {
            crate::Error::JointOutOfRange { joint, .. } => assert_eq!(joint, "index_mcp"),
            e => panic!("{e}"),
        }
        d[k] = f64::NAN;
        assert!(matches!(
            h.forward_into(&d, &Iso3::identity(), &mut frames),
            Err(crate::Error::NonFinite { .. })
        ));
        // The clamped variant accepts and clamps.
        d[k] = deg(120.0);
        h.forward_clamped_into(&mut d, &Iso3::identity(), &mut frames)
            .unwrap();
        assert!((d[k] - deg(90.0)).abs() < 1e-12);
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let h = human_hand();
        let mut pose = h.zero_pose();
        for (i, v) in pose.dofs.iter_mut().enumerate() {
            let d = &h.dofs()[i];
            *v = d.min + (d.max - d.min) * (0.3 + 0.05 * i as f64 % 0.4);
        }
        pose.wrist = Iso3::from_parts(
            na::Translation3::new(0.1, 0.2, -0.3),
            crate::math::rpy(0.4, -0.2, 1.0),
        );
        let frames = h.forward(&pose).unwrap();
        for fi in 0..5 {
            let j = h.fingertip_jacobian(&frames, fi);
            for k in 0..h.dof_count() {
                let eps = 1e-6;
                let mut p1 = pose.clone();
                p1.dofs[k] += eps;
                let mut p0 = pose.clone();
                p0.dofs[k] -= eps;
                let a = h.forward(&p1).unwrap().fingertips()[fi].point;
                let b = h.forward(&p0).unwrap().fingertips()[fi].point;
                let fd = (a - b) / (2.0 * eps);
                assert!(
                    (fd - j.column(k)).norm() < 1e-8,
                    "finger {fi} dof {k}: {fd} vs {}",
                    j.column(k)
                );
            }
        }
    }

    #[test]
    fn coupling_holds_pip_is_three_halves_dip() {
        let h = human_hand();
        let mut pose = h.zero_pose();
        let k = h.dof_index("index_dip").unwrap();
        pose.dofs[k] = deg(40.0);
        let f = h.forward(&pose).unwrap();
        let names: Vec<&str> = h.joints().map(|j| j.name.as_str()).collect();
        let pip = names.iter().position(|n| *n == "index_pip").unwrap();
        let dip = names.iter().position(|n| *n == "index_dip").unwrap();
        assert!((f.joint_values()[pip] - deg(60.0)).abs() < 1e-12);
        assert!((f.joint_values()[dip] - deg(40.0)).abs() < 1e-12);
    }

    proptest! {
        #[test]
        fn rotations_stay_orthonormal(fracs in proptest::collection::vec(0.0f64..=1.0, 15),
                                      r in -3.0f64..3.0, p in -1.5f64..1.5, y in -3.0f64..3.0) {
            let h = human_hand();
            let dofs: Vec<f64> = h.dofs().iter().zip(&fracs).map(|(d, t)| d.min + t * (d.max - d.min)).collect();
            let wrist = Iso3::from_parts(na::Translation3::new(0.3, -0.1, 0.2), crate::math::rpy(r, p, y));
            let f = h.forward(&HandPose { dofs, wrist }).unwrap();
            for l in f.links() {
                let m = l.rotation.to_rotation_matrix().into_inner();
                prop_assert!((m.transpose() * m - Mat3::identity()).norm() < 1e-12);
                prop_assert!((m.determinant() - 1.0).abs() < 1e-12);
            }
            for t in f.fingertips() {
                prop_assert!((t.normal.norm() - 1.0).abs() < 1e-12);
            }
        }
    }
}
