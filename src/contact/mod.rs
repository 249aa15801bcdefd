//! Contacts between a hand and an object.
//!
//! A [`Contact`] is a point on the object's surface with the unit normal pointing *into* the
//! object (the direction the finger pushes), a friction coefficient, the finger that makes it
//! and its contact model. [`detect_contacts`] finds, for a configured hand, which fingertips
//! touch the surface within a tolerance (default 1 mm) and which links penetrate the object
//! or touch it away from a fingertip; [`Closer`] flexes fingers until first touch, as
//! GraspIt's auto-grasp does.
//!
//! A fingertip is a pad sphere (centre `c`, radius `R`, see [`crate::hand::Fingertip`]). Its
//! gap is `g = sd(c) - R` with `sd` the object's signed distance; it is in contact when
//! `|g| <= tolerance`, and penetrates when `g < -tolerance`. The contact point is the surface
//! point closest to `c`, the normal the negated outward surface normal there.
//! A link touch whose closest point lies within `R + tolerance` of a fingertip centre that is
//! itself in contact is the same contact (the distal link's end cap is the pad).
//!
//! ```
//! use graspswarm::contact::{detect_contacts, ContactOptions};
//! use graspswarm::hand::human::human_hand;
//! use graspswarm::object::Object;
//! use graspswarm::math::{Iso3, Vec3};
//!
//! let hand = human_hand();
//! // Put the sphere's surface exactly under the straight index fingertip pad.
//! let frames = hand.forward(&hand.zero_pose()).unwrap();
//! let tip = frames.fingertips()[1];
//! let r = hand.fingers()[1].tip.radius;
//! let centre = tip.point + Vec3::z() * (r + 0.025);
//! let sphere = Object::builtin("sphere").unwrap().with_pose(Iso3::translation(centre.x, centre.y, centre.z));
//! let report = detect_contacts(&hand, &frames, &sphere, &ContactOptions::default());
//! assert_eq!(report.contacts.len(), 1);
//! assert_eq!(report.contacts[0].finger, 1);
//! assert!((report.contacts[0].normal - Vec3::z()).norm() < 1e-9);
//! ```

mod clearance;
mod close;
mod detect;

pub use clearance::Clearance;
pub use close::{CloseOutcome, Closer, ClosingOptions};
pub use detect::{
    detect_contacts, detect_contacts_into, detect_fingertips_into, ContactOptions, ContactReport,
    LinkHit, LinkId,
};
pub(crate) use detect::{detect_palm_into, screen_fingers_into, FingerReport};

use crate::math::{Real, Vec3};
use serde::{Deserialize, Serialize};

/// The contact model of a fingertip.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "model", rename_all = "lowercase")]
pub enum ContactModel {
    /// Point contact with Coulomb friction: `|f_t| <= mu f_n`.
    #[default]
    Hard,
    /// Soft finger: also resists torsion about the normal, `|tau_n| <= gamma f_n`.
    Soft {
        /// Torsional friction coefficient (m).
        gamma: Real,
    },
}

/// A reference grasp for examples, tests and benches: `k` hard contacts spread around a
/// sphere of `radius` centred at the origin, at azimuths `0.1 + 2 pi i / k`, lifted out of the
/// equator by `tilt sin(2 a)` before projection onto the sphere, normals toward the centre.
///
/// ```
/// let cs = graspswarm::contact::sphere_contacts(5, 0.025, 0.3, 0.5);
/// assert_eq!(cs.len(), 5);
/// assert!(cs.iter().all(|c| (c.point.norm() - 0.025).abs() < 1e-15));
/// ```
pub fn sphere_contacts(k: usize, radius: Real, tilt: Real, mu: Real) -> Vec<Contact> {
    (0..k)
        .map(|i| {
            let a = i as Real * std::f64::consts::TAU / k as Real + 0.1;
            let p = Vec3::new(a.cos(), a.sin(), tilt * (2.0 * a).sin()).normalize() * radius;
            Contact {
                point: p,
                normal: -p.normalize(),
                mu,
                finger: i,
                model: ContactModel::Hard,
                gap: 0.0,
            }
        })
        .collect()
}

/// A contact between a fingertip and the object (world frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Contact point on the object's surface.
    pub point: Vec3,
    /// Unit normal pointing into the object.
    pub normal: Vec3,
    /// Coulomb friction coefficient.
    pub mu: Real,
    /// Index of the finger that makes the contact.
    pub finger: usize,
    /// Contact model.
    pub model: ContactModel,
    /// Signed gap between the fingertip pad and the surface (m) when detected.
    pub gap: Real,
}

impl Contact {
    /// The same contact moved rigidly by `iso` (point transformed, normal rotated).
    ///
    /// ```
    /// use graspswarm::contact::sphere_contacts;
    /// use graspswarm::math::{Iso3, Vec3};
    /// let c = sphere_contacts(3, 0.03, 0.0, 0.5)[0];
    /// let m = c.moved(&Iso3::translation(0.0, 0.0, 1.0));
    /// assert_eq!(m.point, c.point + Vec3::z());
    /// assert_eq!(m.normal, c.normal);
    /// ```
    pub fn moved(&self, iso: &crate::math::Iso3) -> Contact {
        Contact {
            point: iso
                .transform_point(&crate::math::Point3::from(self.point))
                .coords,
            normal: iso.rotation * self.normal,
            ..*self
        }
    }
}
