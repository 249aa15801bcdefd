//! The frames forward kinematics gives: every link's world frame, the joint values after
//! couplings, and each fingertip's pad point and normal, in buffers reused across
//! evaluations.

use crate::math::{Iso3, Real, Vec3};

/// World position and pad normal of one fingertip.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TipFrame {
    /// Centre of the fingertip pad (world).
    pub point: Vec3,
    /// Direction the pad faces (world, unit).
    pub normal: Vec3,
}

/// The result of forward kinematics: reusable buffers, so evaluating a configuration
/// allocates nothing once they exist ([`super::Hand::new_frames`]).
#[derive(Debug, Clone, PartialEq)]
pub struct HandFrames {
    pub(super) palm: Iso3,
    /// `palm * base` of every finger (set with the palm).
    pub(super) bases: Vec<Iso3>,
    pub(super) links: Vec<Iso3>,
    pub(super) joint_values: Vec<Real>,
    pub(super) tips: Vec<TipFrame>,
}

impl HandFrames {
    /// World frame of the palm.
    #[inline]
    pub fn palm(&self) -> &Iso3 {
        &self.palm
    }
    /// World frame of every link (after its joint), in flat joint order.
    #[inline]
    pub fn links(&self) -> &[Iso3] {
        &self.links
    }
    /// Joint angles (rad) after couplings, in flat joint order.
    #[inline]
    pub fn joint_values(&self) -> &[Real] {
        &self.joint_values
    }
    /// Fingertip frames, one per finger.
    #[inline]
    pub fn fingertips(&self) -> &[TipFrame] {
        &self.tips
    }
}
