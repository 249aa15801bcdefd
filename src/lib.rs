//! # graspswarm
//!
//! Multi-objective particle-swarm (MOPSO) grasp planning for multi-fingered hands, after
//! Walha, Bezine and Alimi, "A Particle Swarm Optimization Algorithm for the Grasp Planning
//! Problem" (ICINCO 2012).
//!
//! A [`hand`] (serial chains of revolute joints, DH or origin + axis, with couplings; the
//! paper's human hand built in) and an [`object`] (primitives or validated triangle meshes)
//! give fingertip [`contact`]s; [`quality`] metrics score them (the polygon stability index,
//! the Max-Normal-Grasping-Force SOCP solved with Clarabel, exact-cone Ferrari-Canny epsilons,
//! force closure, singular values); [`grasp`] poses the search as a [`mopso`] problem, whose
//! engine (the paper's PSO, SMPSO, OMOPSO, MOPSO) knows nothing of grasps; [`plan`] runs it
//! and stores the runs, their history and their Pareto fronts in a [`db`] (one SQLite file);
//! [`plot`] draws fronts, convergence, grasps and metric comparisons. The module map and the
//! rules of their imports are in `docs/architecture.md`.
//!
//! Plan grasps of the sphere, store them, list the Pareto grasps, draw the front (the
//! README's example, `examples/quickstart.rs`):
//!
//! ```
//! use graspswarm::db::{Database, GraspQuery};
//! use graspswarm::plot::{render, FrontFigure, Size};
//! use graspswarm::{hand::Hand, object::Object, plan::Planner, quality::Metric};
//!
//! # fn main() -> graspswarm::Result<()> {
//! let dir = std::env::temp_dir().join(format!("graspswarm-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir).unwrap();
//! let mut db = Database::open(dir.join("quickstart.db"))?;
//! let (hand, sphere) = (Hand::from_name_or_file("human")?, Object::builtin("sphere")?);
//! let outcome = Planner::new(hand, sphere)
//!     .objectives([Metric::Stability, Metric::Mngf])
//!     .seed(1)
//!     .run_into(&mut db)?;
//! assert!(outcome.stats.feasible >= 10);
//! let grasps = db.grasp_records(&GraspQuery::of_object("sphere").pareto_only())?;
//! for g in &grasps {
//!     assert!(g.feasible && g.metric("stability").is_some() && g.metric("mngf").is_some());
//! }
//! let front = FrontFigure::from_records("Pareto grasps", &grasps, &["stability", "mngf"]);
//! render(&front, &dir.join("quickstart-front.png"), Size::default())?;
//! # std::fs::remove_dir_all(&dir).unwrap();
//! # Ok(())
//! # }
//! ```
#![deny(missing_docs)]

pub mod benchmarks;
pub mod contact;
pub mod db;
pub mod error;
pub mod grasp;
pub mod hand;
pub mod math;
pub mod mopso;
pub mod object;
pub mod plan;
pub mod plot;
pub mod quality;

pub use error::{Error, Result};
