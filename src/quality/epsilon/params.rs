//! The search's tuning, in one place: how many directions are sampled, how many descents run
//! from how far apart, how long each runs, how many minima are polished, and the thresholds
//! that say when a descent has converged, joined a known basin or met a cone's kink.
//!
//! The defaults ([`SearchParams::l1`], [`SearchParams::linf`]) are those the tests and
//! `cargo run --release --example eps_misses` measure the search with (`docs/metrics.md`);
//! more samples and descents find more of the close local minima at a proportional cost.

use super::support::Norm;
use crate::math::Real;

/// The effort and thresholds of the multi-start search (module docs).
///
/// ```
/// use graspswarm::quality::epsilon::{Norm, SearchParams};
/// let p = SearchParams::for_norm(Norm::L1);
/// assert_eq!((p.samples, p.descents, p.steps), (4096, 40, 45));
/// let thorough = SearchParams { samples: 8192, descents: 80, ..p };
/// assert_eq!(thorough.polishes, 16);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchParams {
    /// Directions sampled: the signed axes and a Halton sequence on the sphere
    /// ([`crate::quality::ball_directions`]).
    pub samples: usize,
    /// Descents run, from the best samples.
    pub descents: usize,
    /// Steps of each descent (a model descent stops earlier when it converges).
    pub steps: usize,
    /// Distinct local minima polished exactly, at most.
    pub polishes: usize,
    /// Starts at least this far apart (radians; 0: the best samples as they come).
    /// Neighbouring samples of 4,096 are about 0.27 rad apart.
    pub spread: Real,
    /// Spread starts are picked among the best `spread_pool` times `descents` samples (the
    /// best samples crowd into a few basins).
    pub spread_pool: usize,
    /// Descent steps added where Newton's method fails at a descent's end.
    pub more_steps: usize,
    /// Rounds of convex-concave steps (2, 2, 2, then 4 Clarabel SOCPs each, Newton's method
    /// tried after each) before a polish gives up.
    pub ccp_rounds: usize,
    /// A descent's end this close (radians) to a polished minimum, and no lower, is in its
    /// basin and not polished again.
    pub same_basin: Real,
    /// An L1 model descent that comes this close (radians) to a known near-minimum end, and
    /// no lower, stops: it is in that basin.
    pub join_radius: Real,
    /// A converged (or first-order stationary) end more than this above the best value so
    /// far (relative) is not polished.
    pub converged_margin: Real,
    /// A model descent whose model predicts less than this decrease (relative) is near its
    /// minimum.
    pub near_minimum: Real,
    /// A model descent stops when its model predicts less than this decrease (relative);
    /// Newton's method does the rest.
    pub model_stop: Real,
    /// An active piece whose tangential (or torsional) part is below this fraction of the
    /// value is near its cone's kink.
    pub kink_near: Real,
    /// The step (radians) from a saddle along its valley's most negative curvature before
    /// the model descents that leave it.
    pub saddle_step: Real,
    /// A radius at most this (times the largest wrench of a unit normal force) is zero.
    pub zero_radius: Real,
}

impl SearchParams {
    /// The L1 norm's search: 40 converging model descents from spread starts among 4,096
    /// samples.
    pub const fn l1() -> SearchParams {
        SearchParams {
            samples: 4096,
            descents: 40,
            steps: 45,
            polishes: 16,
            spread: 0.5,
            spread_pool: 16,
            more_steps: 10,
            ccp_rounds: 20,
            same_basin: 0.05,
            join_radius: 0.1,
            converged_margin: 0.01,
            near_minimum: 1e-4,
            model_stop: 1e-5,
            kink_near: 0.05,
            saddle_step: 0.1,
            zero_radius: 1e-12,
        }
    }

    /// The Linf norm's: 64 model descents of 30 steps from spread starts among 2,048
    /// samples, every end polished.
    pub const fn linf() -> SearchParams {
        SearchParams {
            samples: 2048,
            descents: 64,
            steps: 30,
            ..SearchParams::l1()
        }
    }

    /// [`SearchParams::l1`] or [`SearchParams::linf`].
    pub const fn for_norm(norm: Norm) -> SearchParams {
        match norm {
            Norm::L1 => SearchParams::l1(),
            Norm::Linf => SearchParams::linf(),
        }
    }
}
