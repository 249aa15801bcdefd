//! The Ferrari-Canny quality (Ferrari and Canny 1992) with exact friction cones: the radius
//! of the largest ball centred at the origin inside the grasp wrench space
//!
//! - `W_L1 = { G f : f_i in FC_i, sum_i f_i,n <= 1 }` (`epsilon-l1`), the convex hull of the
//!   contacts' unit cone sections, or
//! - `W_Linf = { G f : f_i in FC_i, f_i,n <= 1 }` (`epsilon-linf`), their Minkowski sum.
//!
//! With `a = (u . W_n, u . W_t1, u . W_t2, u . W_tau)` the projections of a unit wrench
//! direction `u` on a contact's unit wrenches (normal, tangents, torsion; torques about the
//! object's centre divided by its characteristic length, [`GraspContext`]), the contact's
//! support value is `h_i(u) = a_n + mu |a_t| (+ gamma |a_tau|)` ([`support`]), and `W`'s
//! support function is `h(u) = max(0, max_i h_i(u))` (L1) or `sum_i max(0, h_i(u))` (Linf).
//! The ball's radius is `epsilon = min_{|u| = 1} h(u)`; 0, with `NotForceClosure`, when the
//! origin is not inside `W`.
//!
//! The minimisation is a multi-start search ([`SearchParams`] holds its effort and
//! thresholds), one concept a file:
//! - `directions`: the support function sampled on a fixed, well-spread direction set (the
//!   signed axes and a Halton sequence), the best samples that lie apart chosen as starts, and
//!   for every pair of contacts the directions orthogonal to both cones (two point contacts
//!   cannot resist the moment about the line through them: a frequent minimum);
//! - `bundle` (L1) and `descent` (Linf, and the eta-steepest descent): model descents that
//!   converge to their basin's minimum, with `curvature`'s second-order test and way out of a
//!   saddle;
//! - `polish`: Newton's method on the stationarity equations of the active structures
//!   (`newton`), and the convex-concave procedure on the polar set (Clarabel SOCPs), which also
//!   proves non-force-closure;
//! - `qp`: the small quadratic programmes (Wolfe's min-norm point, the simplex QP) and their
//!   factorisations; `support`: the pieces and the support function, in SIMD blocks;
//! - `search`: the driver.
//!
//! Every value returned is a support value (an upper bound of epsilon) and a local minimum:
//! the tests shoot the ray along the minimiser as a separate SOCP ([`ray_length`]) to 1e-6,
//! run the convex-concave procedure from every result, compare with a search of twice the
//! effort and with a brute-force search, and with analytic grasps. The support function can
//! have several close local minima, so the global one can be missed; `cargo run --release
//! --example eps_misses` counts misses over random rigid motions (docs/metrics.md).
//!
//! ```
//! use graspswarm::contact::{Contact, ContactModel};
//! use graspswarm::math::Vec3;
//! use graspswarm::quality::epsilon::{epsilon, ray_length, Norm};
//! use graspswarm::quality::{GraspContext, Status};
//! let cs: Vec<Contact> = (0..4).map(|i| {
//!     let a = i as f64 * std::f64::consts::FRAC_PI_2;
//!     let p = Vec3::new(a.cos(), a.sin(), if i % 2 == 0 { 0.3 } else { -0.3 }).normalize() * 0.03;
//!     Contact { point: p, normal: -p.normalize(), mu: 0.5, finger: i, model: ContactModel::Hard, gap: 0.0 }
//! }).collect();
//! let ctx = GraspContext::new(Vec3::zeros(), 0.03);
//! let e = epsilon(&cs, &ctx, Norm::L1);
//! assert_eq!(e.status, Status::Ok);
//! let r = ray_length(&cs, &ctx, &e.direction, Norm::L1).unwrap();
//! assert!((r - e.value).abs() < 1e-6 * e.value);
//! ```

use super::{contact_wrenches, Direction, GraspContext, MetricValue, QualityMetric, Status};
use crate::contact::Contact;
use crate::math::Real;

mod bundle;
mod curvature;
mod descent;
mod directions;
mod newton;
mod params;
mod polish;
mod qp;
mod ray;
mod search;
#[cfg(test)]
mod search_tests;
mod structures;
mod support;
#[cfg(test)]
mod sweep_tests;
#[cfg(test)]
mod testing;

pub use params::SearchParams;
pub use ray::ray_length;
pub use support::{support, Norm};

/// A radius: its value, the wrench direction `u` (unit) where the support function takes
/// it, and its status.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpsilonResult {
    /// The radius (0 unless `status` is [`Status::Ok`]).
    pub value: Real,
    /// The minimising direction (unit; the direction of a wrench the grasp resists least).
    pub direction: [Real; 6],
    /// [`Status::Ok`]; [`Status::NotForceClosure`] when the origin is not inside the wrench
    /// space (a radius within 1e-10 per contact of zero); [`Status::NotApplicable`] for no
    /// contacts.
    pub status: Status,
}

/// The Ferrari-Canny radius with the default search for the norm
/// ([`SearchParams::for_norm`]).
pub fn epsilon(contacts: &[Contact], ctx: &GraspContext, norm: Norm) -> EpsilonResult {
    epsilon_with(contacts, ctx, norm, &SearchParams::for_norm(norm))
}

/// [`epsilon`] with a search of one's own.
pub fn epsilon_with(
    contacts: &[Contact],
    ctx: &GraspContext,
    norm: Norm,
    params: &SearchParams,
) -> EpsilonResult {
    if contacts.is_empty() {
        return EpsilonResult {
            value: 0.0,
            direction: [0.0; 6],
            status: Status::NotApplicable,
        };
    }
    let (value, direction) = search::with_workspace(|w| {
        let mut ws = std::mem::take(&mut w.wrenches);
        ws.clear();
        ws.extend(contacts.iter().map(|c| contact_wrenches(c, ctx)));
        let found = search::search_in(&ws, norm, params, w);
        w.wrenches = ws;
        found
    });
    if value <= 1e-10 * contacts.len() as Real {
        EpsilonResult {
            value: 0.0,
            direction,
            status: Status::NotForceClosure,
        }
    } else {
        EpsilonResult {
            value,
            direction,
            status: Status::Ok,
        }
    }
}

/// `epsilon-l1` or `epsilon-linf`.
#[derive(Debug, Clone, Copy)]
pub struct Epsilon(pub Norm);

impl QualityMetric for Epsilon {
    fn name(&self) -> &'static str {
        match self.0 {
            Norm::L1 => "epsilon-l1",
            Norm::Linf => "epsilon-linf",
        }
    }
    fn direction(&self) -> Direction {
        Direction::Higher
    }
    fn expensive(&self) -> bool {
        true
    }
    fn evaluate(&self, contacts: &[Contact], ctx: &GraspContext) -> MetricValue {
        let e = epsilon(contacts, ctx, self.0);
        match e.status {
            Status::NotApplicable => MetricValue::none(Status::NotApplicable),
            status => MetricValue {
                value: Some(e.value),
                status,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::testing::grasp;
    use super::*;
    use crate::contact::ContactModel;
    use crate::math::{rpy, Iso3, Vec3};
    use nalgebra as na;
    use proptest::prelude::*;

    #[test]
    fn not_force_closure_is_zero_and_norms_nest() {
        let ctx = GraspContext::new(Vec3::zeros(), 0.03);
        let pair = grasp(2, 0.0, 0.5);
        let v = Epsilon(Norm::L1).evaluate(&pair, &ctx);
        assert_eq!(v.status, Status::NotForceClosure);
        assert_eq!(v.value, Some(0.0));
        let soft: Vec<Contact> = pair
            .iter()
            .map(|c| Contact {
                model: ContactModel::Soft { gamma: 0.01 },
                ..*c
            })
            .collect();
        assert_eq!(Epsilon(Norm::L1).evaluate(&soft, &ctx).status, Status::Ok);
        // W_L1 is inside W_Linf, which is inside k W_L1.
        let cs = grasp(4, 0.4, 0.6);
        let l1 = epsilon(&cs, &ctx, Norm::L1).value;
        let li = epsilon(&cs, &ctx, Norm::Linf).value;
        assert!(
            l1 <= li * (1.0 + 1e-9) && li <= 4.0 * l1 * (1.0 + 1e-9),
            "{l1} {li}"
        );
        // More friction, larger epsilon.
        assert!(epsilon(&grasp(4, 0.4, 0.8), &ctx, Norm::L1).value > l1);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(12))]
        #[test]
        fn invariant_under_rigid_motion_and_permutation(r in -3.0f64..3.0, p in -1.5f64..1.5, y in -3.0f64..3.0, shift in 0usize..5) {
            let cs = grasp(5, 0.3, 0.5);
            let ctx = GraspContext::new(Vec3::zeros(), 0.03);
            let e0 = epsilon(&cs, &ctx, Norm::L1).value;
            let iso = Iso3::from_parts(na::Translation3::new(0.2, -0.1, 0.5), rpy(r, p, y));
            let mut moved: Vec<Contact> = cs.iter().map(|c| c.moved(&iso)).collect();
            moved.rotate_left(shift);
            let e1 = epsilon(&moved, &GraspContext::new(iso.translation.vector, 0.03), Norm::L1).value;
            // The start directions are fixed in the world frame, so close local minima can
            // trade places under a rigid motion: 1.6e-5 above the smallest here, for 0.6% of
            // 1,500 random motions (6.8% with half the search effort).
            prop_assert!((e0 - e1).abs() <= 5e-5 * e0, "{e0} vs {e1}");
        }
    }
}
