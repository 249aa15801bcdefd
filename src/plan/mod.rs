//! The planning facade: a hand, an object and settings in, a run of the swarm, the final
//! archive out as plain grasp records, stored with its history in a [`Database`] if asked.
//!
//! [`Planner`] is a builder over [`GraspSettings`] (objectives, wrist, contacts, tasks), the
//! algorithm ([`Method`] with its parameters), the swarm's size, iterations, seed and threads,
//! and observers. [`Planner::run`] keeps everything in memory; [`Planner::run_into`] writes
//! the run into a database as it goes: the run's row (status `running`) before the first
//! evaluation, one history row per iteration, then the archive's grasps and the status `done`
//! in one transaction, so a process killed at any moment loses nothing already stored. This
//! is what `graspswarm plan` does; the command line only parses its arguments into a planner.
//!
//! The same seed gives the same archive, bit for bit, whatever the thread count.
//!
//! ```
//! use graspswarm::hand::Hand;
//! use graspswarm::object::Object;
//! use graspswarm::plan::Planner;
//! use graspswarm::quality::Metric;
//! let hand = Hand::from_name_or_file("human").unwrap();
//! let sphere = Object::builtin("sphere").unwrap();
//! let outcome = Planner::new(hand, sphere)
//!     .objectives([Metric::Stability, Metric::Mngf])
//!     .particles(20)
//!     .iterations(5)
//!     .seed(1)
//!     .run()
//!     .unwrap();
//! assert_eq!(outcome.history.len(), 6); // after initialisation and each iteration
//! let best = &outcome.grasps[0]; // least violation first, then the first objective
//! assert!(best.feasible && best.metric("stability").is_some());
//! ```

mod records;

pub use records::{archive_records, brief_record, full_record, history_row, why_infeasible};

use crate::db::StoreSummary;
use crate::db::{Database, GraspRecord, HandRecord, HistoryRow, ObjectRecord, RunRecord};
use crate::error::{Error, Result};
use crate::grasp::{ContactMode, Feasibility, GraspProblem, GraspSettings, WristMode};
use crate::hand::Hand;
use crate::math::Real;
pub use crate::mopso::Method;
use crate::mopso::{Driver, Observer, Problem, Termination};
use crate::object::Object;
use crate::quality::{Direction, Metric, TaskSet};
use serde::{Deserialize, Serialize};

/// A planning run to be made: build it, then [`Planner::run`] or [`Planner::run_into`].
pub struct Planner<'o> {
    hand: Hand,
    object: Object,
    settings: GraspSettings,
    method: Method,
    iterations: usize,
    seed: u64,
    threads: Option<usize>,
    reference: Option<Vec<Real>>,
    hand_source: Option<String>,
    command: Option<String>,
    config: Option<String>,
    observers: Vec<&'o mut dyn Observer>,
}

/// What a run made: the final archive as grasp records, the history, the counters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// The run's id in the database ([`Planner::run_into`]), `None` for [`Planner::run`].
    pub run: Option<i64>,
    /// Hand name.
    pub hand: String,
    /// Object name.
    pub object: String,
    /// Algorithm name.
    pub algorithm: String,
    /// The objectives, in the order of each record's `objectives`.
    pub objectives: Vec<Metric>,
    /// Names of the hand's driven variables, in the order of each record's `dofs`.
    pub dof_names: Vec<String>,
    /// The seed.
    pub seed: u64,
    /// The fewest contacts a feasible grasp has ([`GraspSettings::min_contacts`]).
    pub min_contacts: usize,
    /// The final archive: every metric of every grasp, Pareto ranks, sorted by violation
    /// then the first objective (so the first record is the best grasp found).
    pub grasps: Vec<GraspRecord>,
    /// One row after initialisation and after each iteration.
    pub history: Vec<HistoryRow>,
    /// The hypervolume reference point of the history (objective space), where one is known.
    pub reference: Option<Vec<Real>>,
    /// Counters.
    pub stats: RunStats,
    /// What storing did ([`Planner::run_into`]).
    #[serde(skip)]
    pub stored: Option<StoreSummary>,
}

/// A run's counters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RunStats {
    /// Objective evaluations (initialisation included).
    pub evaluations: usize,
    /// Iterations after initialisation.
    pub iterations: usize,
    /// Wall time of the swarm's run (s), without building the problem or the records.
    pub seconds: Real,
    /// Archive members.
    pub archive: usize,
    /// Feasible archive members.
    pub feasible: usize,
}

impl Outcome {
    /// The feasible grasps (every constraint holds).
    pub fn feasible(&self) -> impl Iterator<Item = &GraspRecord> {
        self.grasps.iter().filter(|g| g.feasible)
    }

    /// Why a grasp of this run is infeasible, in words ([`records::why_infeasible`] under
    /// the run's objectives and contact count).
    pub fn why_infeasible(&self, g: &GraspRecord) -> String {
        records::why_infeasible(g, &self.objectives, self.min_contacts)
    }
}

impl<'o> Planner<'o> {
    /// A planner with `plan`'s defaults: the object's default approach with the wrist fixed,
    /// fingers closing to first touch, stability and MNGF under `gravity6`, SMPSO with 100
    /// particles for 50 iterations, seed 1, every core.
    pub fn new(hand: Hand, object: Object) -> Planner<'o> {
        Planner {
            settings: GraspSettings::for_object(&object),
            hand,
            object,
            method: Method::default(),
            iterations: 50,
            seed: 1,
            threads: None,
            reference: None,
            hand_source: None,
            command: None,
            config: None,
            observers: Vec::new(),
        }
    }
    /// The objectives (minimised; a higher-is-better metric is negated).
    pub fn objectives(mut self, objectives: impl IntoIterator<Item = Metric>) -> Self {
        self.settings.objectives = objectives.into_iter().collect();
        self
    }
    /// The algorithm and its parameters; its swarm size stays as set by
    /// [`Planner::particles`] when that comes later.
    pub fn method(mut self, method: Method) -> Self {
        self.method = method;
        self
    }
    /// The wrist: fixed along an approach, or searched.
    pub fn wrist(mut self, wrist: WristMode) -> Self {
        self.settings.wrist = wrist;
        self
    }
    /// How contacts arise: fingers closing to first touch, or fingertips as placed (the paper).
    pub fn contacts(mut self, contacts: ContactMode) -> Self {
        self.settings.contacts = contacts;
        self
    }
    /// Which grasps are feasible: the project's strict rule (default) or the paper's.
    pub fn feasibility(mut self, feasibility: Feasibility) -> Self {
        self.settings.feasibility = feasibility;
        self
    }
    /// The task wrenches of the force metrics.
    pub fn tasks(mut self, tasks: TaskSet) -> Self {
        self.settings.tasks = tasks;
        self
    }
    /// Every grasp setting at once (minimum contacts, tolerance, reach, clearance too).
    pub fn settings(mut self, settings: GraspSettings) -> Self {
        self.settings = settings;
        self
    }
    /// Particles in the swarm.
    pub fn particles(mut self, n: usize) -> Self {
        self.method = self.method.with_swarm_size(n);
        self
    }
    /// Iterations after initialisation.
    pub fn iterations(mut self, n: usize) -> Self {
        self.iterations = n;
        self
    }
    /// The seed.
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }
    /// Evaluation threads (default: every core); the result is the same for any count.
    pub fn threads(mut self, n: usize) -> Self {
        self.threads = Some(n);
        self
    }
    /// The hypervolume reference point of the history, one value per objective (default:
    /// [`default_reference`] where every objective has one).
    pub fn reference(mut self, reference: Vec<Real>) -> Self {
        self.reference = Some(reference);
        self
    }
    /// The hand's file, stored with the run.
    pub fn hand_source(mut self, source: impl Into<String>) -> Self {
        self.hand_source = Some(source.into());
        self
    }
    /// The command line and the configuration (JSON text) stored with the run (default: a
    /// library call, and the planner's own settings).
    pub fn provenance(mut self, command: impl Into<String>, config: impl Into<String>) -> Self {
        self.command = Some(command.into());
        self.config = Some(config.into());
        self
    }
    /// An observer called after initialisation and after each iteration (a progress bar).
    pub fn observer(mut self, observer: &'o mut dyn Observer) -> Self {
        self.observers.push(observer);
        self
    }

    /// Plan, keeping everything in memory.
    pub fn run(self) -> Result<Outcome> {
        self.execute(None)
    }

    /// Plan and store the run, its history as it goes, and its final archive in `db`. A
    /// run that fails after it started is marked `failed` with its reason.
    pub fn run_into(self, db: &mut Database) -> Result<Outcome> {
        self.execute(Some(db))
    }

    /// Check the settings without running anything (as [`Planner::run`] does first): a
    /// swarm or iteration count of 0, 0 threads, a reference point of the wrong length or
    /// not finite, and the objectives [`GraspSettings::metrics`] refuses are errors.
    pub fn validate(&self) -> Result<()> {
        self.settings.metrics()?;
        let invalid = |reason: &str| Error::InvalidSettings {
            reason: reason.into(),
        };
        if self.method.swarm_size() == 0 || self.iterations == 0 {
            return Err(invalid("particles and iterations must be positive"));
        }
        if self.threads == Some(0) {
            return Err(invalid("threads must be positive"));
        }
        if let Some(r) = &self.reference {
            if r.len() != self.settings.objectives.len() {
                return Err(Error::InvalidSettings {
                    reason: format!(
                        "the reference point needs {} values, one per objective",
                        self.settings.objectives.len()
                    ),
                });
            }
            for v in r {
                crate::error::check_finite(|| "reference point".into(), *v)?;
            }
        }
        Ok(())
    }

    fn run_record(&self, reference: &Option<Vec<Real>>) -> RunRecord {
        let config = self.config.clone().unwrap_or_else(|| {
            serde_json::json!({
                "hand": self.hand.name(), "object": self.object.name(),
                "method": self.method, "iterations": self.iterations,
                "objectives": self.settings.objectives, "tasks": self.settings.tasks,
                "wrist": format!("{:?}", self.settings.wrist),
                "contacts": format!("{:?}", self.settings.contacts),
                "feasibility": self.settings.feasibility,
                "threads": self.threads,
            })
            .to_string()
        });
        RunRecord {
            version: env!("CARGO_PKG_VERSION").into(),
            command: self.command.clone().unwrap_or_else(|| "library".into()),
            config,
            seed: self.seed,
            algorithm: self.method.name().into(),
            particles: self.method.swarm_size(),
            iterations: self.iterations,
            objectives: self
                .settings
                .objectives
                .iter()
                .map(|m| m.to_string())
                .collect(),
            reference: reference.clone(),
        }
    }

    fn execute(mut self, db: Option<&mut Database>) -> Result<Outcome> {
        self.validate()?;
        let hand_record = HandRecord::from_hand(&self.hand, self.hand_source.as_deref());
        let object_record = ObjectRecord::from_object(&self.object)?;
        let objectives = self.settings.objectives.clone();
        let problem = GraspProblem::new(
            self.hand.clone(),
            self.object.clone(),
            self.settings.clone(),
        )?;
        let reference = match self.reference.clone() {
            Some(r) => Some(r),
            None => (objectives.iter())
                .map(|o| default_reference(*o, &problem))
                .collect(),
        };
        let run = match db {
            Some(db) => {
                let id =
                    db.begin_run(&self.run_record(&reference), &hand_record, &object_record)?;
                Some((db, id))
            }
            None => None,
        };
        let threads = (self.threads)
            .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
        let driver = Driver {
            threads,
            ..Driver::new(Termination::iterations(self.iterations))
        };
        let mut keeper = records::HistoryKeeper {
            problem: &problem,
            ws: problem.new_workspace(),
            reference: reference.clone(),
            rows: Vec::new(),
            db: run,
            error: None,
        };
        let t = std::time::Instant::now();
        let result = {
            let mut observers: Vec<&mut dyn Observer> = (self.observers.iter_mut())
                .map(|o| &mut **o as &mut dyn Observer)
                .collect();
            observers.push(&mut keeper);
            self.method
                .run(&driver, &problem, self.seed, &mut observers)
        };
        let seconds = t.elapsed().as_secs_f64();
        let history = std::mem::take(&mut keeper.rows);
        let (db_run, error) = (keeper.db.take(), keeper.error.take());
        // The final records on the run's own thread count.
        let grasps = match rayon::ThreadPoolBuilder::new().num_threads(threads).build() {
            Ok(pool) => pool.install(|| archive_records(&problem, &result.archive)),
            Err(_) => archive_records(&problem, &result.archive),
        };
        let (run, stored) = match db_run {
            Some((db, id)) => {
                if let Some(e) = error {
                    let _ = db.fail_run(id, &format!("storing the history: {e}"));
                    return Err(e);
                }
                let s = db.finish_run(id, &grasps, result.progress.evaluations, seconds);
                match s {
                    Ok(s) => (Some(id), Some(s)),
                    Err(e) => {
                        let _ = db.fail_run(id, &e.to_string());
                        return Err(e);
                    }
                }
            }
            None => (None, None),
        };
        let feasible = grasps.iter().filter(|g| g.feasible).count();
        Ok(Outcome {
            run,
            hand: problem.hand().name().to_string(),
            object: problem.object().name().to_string(),
            algorithm: self.method.name().into(),
            objectives,
            dof_names: hand_record.dof_names,
            seed: self.seed,
            min_contacts: self.settings.min_contacts,
            stats: RunStats {
                evaluations: result.progress.evaluations,
                iterations: result.progress.iteration,
                seconds,
                archive: grasps.len(),
                feasible,
            },
            grasps,
            history,
            reference,
            stored,
        })
    }
}

/// The default hypervolume reference of an objective, where it has a natural one: 1 for the
/// stability index (its worst value), 10 `m |g|` for MNGF (ten times the object's weight), 0
/// for a negated higher-is-better metric; `None` otherwise.
///
/// ```
/// use graspswarm::grasp::{GraspProblem, GraspSettings};
/// use graspswarm::object::Object;
/// use graspswarm::plan::default_reference;
/// use graspswarm::quality::Metric;
/// let sphere = Object::builtin("sphere").unwrap();
/// let p = GraspProblem::new(graspswarm::hand::human::human_hand(), sphere.clone(),
///     GraspSettings::for_object(&sphere)).unwrap();
/// let w = sphere.mass() * 9.81;
/// assert!((default_reference(Metric::Mngf, &p).unwrap() - 10.0 * w).abs() < 1e-12);
/// assert_eq!(default_reference(Metric::EpsilonL1, &p), Some(0.0));
/// ```
pub fn default_reference(metric: Metric, problem: &GraspProblem) -> Option<Real> {
    let ctx = problem.context();
    match metric {
        Metric::Stability => Some(1.0),
        Metric::Mngf => Some(10.0 * ctx.mass * ctx.gravity.norm()),
        m => match m.metric()?.direction() {
            Direction::Higher => Some(0.0),
            Direction::Lower => None,
        },
    }
}
