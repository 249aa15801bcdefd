//! A multi-objective particle swarm engine that knows nothing about grasps.
//!
//! A [`Problem`] gives box bounds, objectives (all minimised) and an optional constraint
//! violation. Algorithms ([`Pso`], [`Smpso`], [`Omopso`], [`Mopso`]) are values with a pure
//! `step(problem, state) -> state`; the [`Driver`] owns the loop, termination, observers and
//! history. Archives ([`CrowdingArchive`], [`GridArchive`], [`EpsilonArchive`]) and
//! [`indicators`] are reusable on their own.
//!
//! ```
//! use graspswarm::benchmarks::Zdt;
//! use graspswarm::mopso::{Driver, Smpso, Termination, indicators::hypervolume};
//! let problem = Zdt::new(1);
//! let driver = Driver::new(Termination::evaluations(10_000));
//! let (_, result) = driver.run(&Smpso::default(), &problem, 1, &mut []);
//! let f: Vec<Vec<f64>> = result.archive.iter().map(|s| s.f.clone()).collect();
//! assert!(hypervolume(&f, &[1.1, 1.1]) > 0.8);
//! ```

mod algorithms;
mod archive;
mod driver;
pub mod indicators;
mod named;
pub mod operators;
mod problem;
mod solution;

pub use algorithms::{
    Algorithm, Constriction, Context, Mopso, MopsoParams, MopsoState, Omopso, OmopsoParams,
    OmopsoState, Progress, Pso, PsoForm, PsoParams, PsoState, Smpso, SmpsoParams, SmpsoState,
    Swarm,
};
pub use archive::{crowding_distance, CrowdingArchive, EpsilonArchive, GridArchive};
pub use driver::{Driver, HistoryEntry, Observer, RunResult, Termination};
pub use named::{run_named, Method, ALGORITHMS};
pub use problem::{evaluate_batch, evaluate_batch_regenerating, sample_around, Problem};
pub use solution::{dominance, pareto, pareto_ranks, Dominance, Solution};

pub use crate::math::SwarmRng;
