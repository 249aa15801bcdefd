//! Fixtures the epsilon tests share: a deterministic generator and reference grasps.

use crate::contact::{Contact, ContactModel};
use crate::math::Vec3;
use crate::quality::{contact_wrenches, ContactWrenches, GraspContext};

/// A small deterministic generator of uniform numbers in [0, 1) for the tests.
pub(super) fn lcg(mut seed: u64) -> impl FnMut() -> f64 {
    move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `k` hard contacts spread around a 3 cm sphere ([`crate::contact::sphere_contacts`]).
pub(super) fn grasp(k: usize, tilt: f64, mu: f64) -> Vec<Contact> {
    crate::contact::sphere_contacts(k, 0.03, tilt, mu)
}

/// The unit wrenches of a five-contact grasp, hard and then soft.
pub(super) fn hard_and_soft_wrenches() -> [Vec<ContactWrenches>; 2] {
    [ContactModel::Hard, ContactModel::Soft { gamma: 0.03 }].map(|model| {
        let ctx = GraspContext::new(Vec3::zeros(), 0.03);
        grasp(5, 0.3, 0.6)
            .into_iter()
            .map(|c| contact_wrenches(&Contact { model, ..c }, &ctx))
            .collect()
    })
}
