//! Hands: a palm and fingers, each a serial chain of revolute joints.
//!
//! A joint is placed either by Denavit-Hartenberg parameters (standard convention,
//! `T = Rz(theta + q) Tz(d) Tx(a) Rx(alpha)`, the joint rotating about the previous frame's
//! z axis) or URDF style by a fixed `origin` transform followed by a rotation about `axis`.
//! Joint angles are linear functions of the *driven variables* (DOF): every joint without a
//! coupling drives itself (`q = d`); a coupled joint follows another joint's variable,
//! `q = offset + ratio * d`, as GraspIt writes `d2*0.6`. The paper's hand couples
//! PIP = 3/2 DIP (Walha, Bezine and Alimi 2012, eq. 1).
//!
//! The range of a driven variable is the intersection of the ranges that keep every joint it
//! drives within that joint's limits.
//!
//! ```
//! use graspswarm::hand::human::human_hand;
//! let hand = human_hand();
//! assert_eq!(hand.dof_count(), 15);
//! assert_eq!(hand.fingers().len(), 5);
//! ```

mod builtin;
mod chain;
mod file;
mod frames;
pub mod human;
mod kinematics;
mod model;

pub use builtin::BUILTIN_HANDS;
pub(crate) use chain::{measurable, Probe, MEASURED};
pub use file::{
    DhParams, DriveDesc, FingerDesc, FingertipDesc, GeometryDesc, HandDescription, JointDesc,
    OriginDesc, PalmDesc,
};
pub use frames::{HandFrames, TipFrame};
pub use model::{CloseDirection, Dof, Drive, Finger, Fingertip, Geometry, Joint, JointFrame};

use crate::error::{Error, Result};
use crate::math::{Iso3, Real};

/// A hand model. Built from a [`HandDescription`] (TOML file) or by [`human::human_hand`].
#[derive(Debug, Clone, PartialEq)]
pub struct Hand {
    name: String,
    palm_geometry: Vec<Geometry>,
    fingers: Vec<Finger>,
    dofs: Vec<Dof>,
    joint_count: usize,
    /// Each finger's chain, posed alone ([`chain`]).
    chains: Vec<chain::Chain<Real>>,
    /// The groups of fingers posed together ([`chain::groups`]).
    groups: Vec<chain::Chain<crate::math::lanes::L4>>,
    /// The driven variables' limits, lower then upper, for [`Hand::clamp_dofs`].
    limits: [Vec<Real>; 2],
}

/// `clamp` without its check of the limits (`min <= max` holds by construction), as two
/// selects: `x` below `lo` or NaN gives `lo`, which is at most `hi`.
#[inline(always)]
fn clamp_dof(x: Real, lo: Real, hi: Real) -> Real {
    let a = if x >= lo { x } else { lo };
    if a <= hi {
        a
    } else {
        hi
    }
}

/// A hand configuration: driven variables (rad) and the wrist pose (world from palm).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct HandPose {
    /// Driven variables, in [`Hand::dofs`] order (rad).
    pub dofs: Vec<Real>,
    /// World from palm: the 6 wrist DOF.
    pub wrist: Iso3,
}

impl Hand {
    /// Hand name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Palm collision geometry, in the palm frame.
    pub fn palm_geometry(&self) -> &[Geometry] {
        &self.palm_geometry
    }
    /// The fingers.
    pub fn fingers(&self) -> &[Finger] {
        &self.fingers
    }
    /// The driven variables.
    pub fn dofs(&self) -> &[Dof] {
        &self.dofs
    }
    /// Number of driven variables (finger DOF; the wrist adds 6).
    pub fn dof_count(&self) -> usize {
        self.dofs.len()
    }
    /// Total number of joints.
    pub fn joint_count(&self) -> usize {
        self.joint_count
    }
    /// All joints in flat order (finger by finger).
    pub fn joints(&self) -> impl Iterator<Item = &Joint> {
        self.fingers.iter().flat_map(|f| f.joints.iter())
    }
    /// Index of the driven variable called `name`.
    pub fn dof_index(&self, name: &str) -> Option<usize> {
        self.dofs.iter().position(|d| d.name == name)
    }

    /// A pose with every driven variable at 0 clamped into its range, and the wrist at the
    /// world origin.
    pub fn zero_pose(&self) -> HandPose {
        HandPose {
            dofs: self
                .dofs
                .iter()
                .map(|d| 0.0_f64.clamp(d.min, d.max))
                .collect(),
            wrist: Iso3::identity(),
        }
    }

    /// Check a vector of driven variables: right length, finite, within limits.
    pub fn check_dofs(&self, dofs: &[Real]) -> Result<()> {
        if dofs.len() != self.dofs.len() {
            return Err(Error::ConfigLength {
                hand: self.name.clone(),
                expected: self.dofs.len(),
                got: dofs.len(),
            });
        }
        for (d, &v) in self.dofs.iter().zip(dofs) {
            if !v.is_finite() {
                return Err(Error::NonFinite {
                    what: format!("joint '{}'", d.name),
                    value: v,
                });
            }
            // A small slack absorbs degree/radian round trips.
            let eps = 1e-9;
            if v < d.min - eps || v > d.max + eps {
                return Err(Error::JointOutOfRange {
                    joint: d.name.clone(),
                    value: v,
                    min: d.min,
                    max: d.max,
                });
            }
        }
        Ok(())
    }

    /// Clamp driven variables into their limits in place (NaN becomes the lower limit);
    /// true when any changed.
    ///
    /// ```
    /// let hand = graspswarm::hand::human::human_hand();
    /// let mut dofs = hand.zero_pose().dofs;
    /// assert!(!hand.clamp_dofs(&mut dofs));
    /// dofs[1] = f64::NAN;
    /// assert!(hand.clamp_dofs(&mut dofs));
    /// assert_eq!(dofs[1], hand.dofs()[1].min);
    /// ```
    pub fn clamp_dofs(&self, dofs: &mut [Real]) -> bool {
        let mut changed = 0u64;
        for x in dofs.iter_mut().zip(&self.limits[0]).zip(&self.limits[1]) {
            let ((x, lo), hi) = x;
            let c = clamp_dof(*x, *lo, *hi);
            changed |= c.to_bits() ^ x.to_bits();
            *x = c;
        }
        changed != 0
    }

    /// [`Hand::clamp_dofs`] of `src` written to `dst` (the first of their common length),
    /// without copying `src` there first; true when any changed.
    ///
    /// ```
    /// let hand = graspswarm::hand::human::human_hand();
    /// let src = vec![1e3; hand.dof_count()];
    /// let mut dst = vec![0.0; hand.dof_count()];
    /// assert!(hand.clamp_dofs_into(&src, &mut dst));
    /// assert_eq!(dst[0], hand.dofs()[0].max);
    /// ```
    pub fn clamp_dofs_into(&self, src: &[Real], dst: &mut [Real]) -> bool {
        let mut changed = 0u64;
        let limits = self.limits[0].iter().zip(&self.limits[1]);
        for ((x, d), (lo, hi)) in src.iter().zip(dst.iter_mut()).zip(limits) {
            let c = clamp_dof(*x, *lo, *hi);
            changed |= c.to_bits() ^ x.to_bits();
            *d = c;
        }
        changed != 0
    }

    /// Build and validate a hand from its parts. Driven-variable ranges are derived from
    /// the joint limits and couplings.
    pub(crate) fn assemble(
        name: String,
        palm_geometry: Vec<Geometry>,
        mut fingers: Vec<Finger>,
        mut dofs: Vec<Dof>,
    ) -> Result<Self> {
        let invalid = |reason: String| Error::InvalidHand {
            hand: name.clone(),
            reason,
        };
        if fingers.is_empty() {
            return Err(invalid("a hand needs at least one finger".into()));
        }
        let mut first = 0;
        let mut names = std::collections::HashSet::new();
        let mut finger_names = std::collections::HashSet::new();
        for f in fingers.iter_mut() {
            if f.joints.is_empty() {
                return Err(invalid(format!("finger '{}' has no joints", f.name)));
            }
            // Grasps name their fingers (tables, JSON, the database): names must tell them apart.
            if !finger_names.insert(f.name.clone()) {
                return Err(invalid(format!("finger name '{}' is used twice", f.name)));
            }
            f.first_joint = first;
            first += f.joints.len();
            for j in &f.joints {
                if !names.insert(j.name.clone()) {
                    return Err(invalid(format!("joint name '{}' is used twice", j.name)));
                }
                if j.min > j.max {
                    return Err(Error::MinGreaterThanMax {
                        joint: j.name.clone(),
                        min: j.min,
                        max: j.max,
                    });
                }
                if j.drive.dof >= dofs.len() {
                    return Err(invalid(format!("joint '{}' drives a missing DOF", j.name)));
                }
                if j.drive.ratio == 0.0 || !j.drive.ratio.is_finite() {
                    return Err(invalid(format!(
                        "joint '{}' has coupling ratio {}, which must be finite and non-zero",
                        j.name, j.drive.ratio
                    )));
                }
                // Intersect the DOF range with the preimage of this joint's range.
                let (lo, hi) = (
                    (j.min - j.drive.offset) / j.drive.ratio,
                    (j.max - j.drive.offset) / j.drive.ratio,
                );
                let (lo, hi) = if lo <= hi { (lo, hi) } else { (hi, lo) };
                let dof = &mut dofs[j.drive.dof];
                dof.min = dof.min.max(lo);
                dof.max = dof.max.min(hi);
            }
        }
        for d in &dofs {
            if d.min > d.max {
                return Err(invalid(format!(
                    "the couplings of '{}' leave no value that keeps every coupled joint within its limits",
                    d.name
                )));
            }
        }
        let chains = (fingers.iter().enumerate())
            .map(|(i, f)| chain::Chain::new(i, std::slice::from_ref(f)))
            .collect::<Option<Vec<_>>>()
            .ok_or_else(|| invalid("a finger without joints".into()))?;
        let groups = chain::groups(&fingers);
        let limits = [
            dofs.iter().map(|d| d.min).collect(),
            dofs.iter().map(|d| d.max).collect(),
        ];
        Ok(Hand {
            name,
            palm_geometry,
            fingers,
            dofs,
            joint_count: first,
            chains,
            groups,
            limits,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `clamp_dofs` (and `clamp_dofs_into`) is `f64::clamp` with NaN sent to the lower limit,
    /// value by value, to the bit (signed zeros, infinities, the limits themselves), and
    /// reports a change exactly where a bit changed.
    #[test]
    fn clamping_is_clamp_to_the_bit() {
        let hand = human::human_hand();
        let specials = [
            Real::NAN,
            Real::INFINITY,
            Real::NEG_INFINITY,
            0.0,
            -0.0,
            1e-300,
            -1e-300,
            0.5,
            -0.5,
            3.0,
            -3.0,
        ];
        for (i, d) in hand.dofs().iter().enumerate() {
            for &v in specials.iter().chain(&[d.min, d.max]) {
                let mut dofs = hand.zero_pose().dofs;
                let before = dofs.clone();
                dofs[i] = v;
                // Clamped into another buffer: the same bits and report.
                let mut into = vec![7.0; dofs.len()];
                let changed_into = hand.clamp_dofs_into(&dofs, &mut into);
                let want = if v.is_nan() {
                    d.min
                } else {
                    v.clamp(d.min, d.max)
                };
                let changed = hand.clamp_dofs(&mut dofs);
                assert_eq!(dofs[i].to_bits(), want.to_bits(), "dof {i}, {v}");
                assert_eq!(changed, want.to_bits() != v.to_bits(), "dof {i}, {v}");
                for j in (0..dofs.len()).filter(|&j| j != i) {
                    assert_eq!(dofs[j].to_bits(), before[j].to_bits());
                }
                assert_eq!(changed_into, changed);
                assert!(into
                    .iter()
                    .zip(&dofs)
                    .all(|(a, b)| a.to_bits() == b.to_bits()));
            }
        }
    }
}
