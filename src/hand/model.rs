//! The parts of a hand model: joints placed by DH parameters or origin + axis, their drives
//! (couplings), link geometry, fingertip pads, fingers and driven variables. Plain data; the
//! [`super::Hand`] assembles and checks them.

use crate::math::{Iso3, Real, UnitVec3, Vec3};
use serde::{Deserialize, Serialize};

/// How a joint frame is placed relative to the previous frame of its chain.
#[derive(Debug, Clone, PartialEq)]
pub enum JointFrame {
    /// Standard Denavit-Hartenberg: `Rz(theta + q) Tz(d) Tx(a) Rx(alpha)`.
    Dh {
        /// Link length (m).
        a: Real,
        /// Link twist (rad).
        alpha: Real,
        /// Link offset (m).
        d: Real,
        /// Joint angle offset (rad).
        theta: Real,
    },
    /// URDF style: `origin * Rot(axis, q)`.
    Axis {
        /// Fixed transform from the previous frame.
        origin: Iso3,
        /// Rotation axis in the origin frame.
        axis: UnitVec3,
    },
}

/// Collision geometry of a link, in the link's frame.
#[derive(Debug, Clone, PartialEq)]
pub enum Geometry {
    /// Segment `a`-`b` swept by a ball of `radius`.
    Capsule {
        /// First end.
        a: Vec3,
        /// Second end.
        b: Vec3,
        /// Radius (m).
        radius: Real,
    },
    /// A ball.
    Sphere {
        /// Centre.
        center: Vec3,
        /// Radius (m).
        radius: Real,
    },
    /// An oriented box.
    Box {
        /// Pose of the box centre in the link frame.
        pose: Iso3,
        /// Half extents (m).
        half_extents: Vec3,
    },
}

/// Which way a driven variable moves when the hand closes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum CloseDirection {
    /// Toward its upper limit (flexion).
    #[default]
    Max,
    /// Toward its lower limit.
    Min,
    /// It does not move when closing (abduction, pivots).
    None,
}

/// How a joint's angle follows a driven variable: `q = offset + ratio * d[dof]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drive {
    /// Index of the driven variable.
    pub dof: usize,
    /// Ratio.
    pub ratio: Real,
    /// Offset (rad).
    pub offset: Real,
}

/// A revolute joint and the link it moves.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Unique name.
    pub name: String,
    /// Placement.
    pub frame: JointFrame,
    /// Lower limit (rad).
    pub min: Real,
    /// Upper limit (rad).
    pub max: Real,
    /// Which driven variable moves it.
    pub drive: Drive,
    /// Collision geometry of the link after this joint, in its frame.
    pub geometry: Vec<Geometry>,
}

/// The fingertip site of a finger, in the frame of its last link.
#[derive(Debug, Clone, PartialEq)]
pub struct Fingertip {
    /// Centre of the fingertip pad sphere.
    pub point: Vec3,
    /// Direction the pad faces (unit).
    pub normal: UnitVec3,
    /// Pad radius (m); 0 makes a point fingertip.
    pub radius: Real,
}

/// A finger: a serial chain from a base frame on the palm.
#[derive(Debug, Clone, PartialEq)]
pub struct Finger {
    /// Name (`thumb`, `index`, ...).
    pub name: String,
    /// Palm frame to the finger's base frame.
    pub base: Iso3,
    /// Joints from base to tip.
    pub joints: Vec<Joint>,
    /// Fingertip site.
    pub tip: Fingertip,
    /// Index of the first joint in the hand's flat joint numbering.
    pub(crate) first_joint: usize,
}

impl Finger {
    /// Index of this finger's first joint in [`super::Hand::joints`] order.
    pub fn first_joint(&self) -> usize {
        self.first_joint
    }
}

/// A driven variable (a degree of freedom after couplings).
#[derive(Debug, Clone, PartialEq)]
pub struct Dof {
    /// Name: the name of the joint that owns it.
    pub name: String,
    /// Effective lower limit (rad).
    pub min: Real,
    /// Effective upper limit (rad).
    pub max: Real,
    /// Closing direction.
    pub close: CloseDirection,
    /// Finger the variable belongs to.
    pub finger: usize,
}
