//! `graspswarm plan ...`: parse the arguments into a [`Planner`], run it, print the archive.

use anyhow::{bail, Context as _, Result};
use clap::{Args, ValueEnum};
use graspswarm::db::Database;
use graspswarm::grasp::{ContactMode, Feasibility, WristMode};
use graspswarm::math::{UnitVec3, Vec3};
use graspswarm::mopso::{Method, Solution};
use graspswarm::plan::Planner;
use graspswarm::quality::{Metric, TaskSet};
use serde::Serialize;
use serde_json::json;

/// The algorithms, by name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum AlgorithmArg {
    /// The paper's single-objective PSO.
    Pso,
    /// SMPSO (Nebro et al. 2009).
    Smpso,
    /// OMOPSO (Sierra and Coello 2005).
    Omopso,
    /// MOPSO (Coello, Pulido and Lechuga 2004).
    Mopso,
}

impl AlgorithmArg {
    /// The algorithm with its default parameters.
    pub fn method(self) -> Method {
        let name = match self {
            AlgorithmArg::Pso => "pso",
            AlgorithmArg::Smpso => "smpso",
            AlgorithmArg::Omopso => "omopso",
            AlgorithmArg::Mopso => "mopso",
        };
        Method::from_name(name).unwrap_or_default()
    }
}

/// The wrist's modes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum WristArg {
    /// Computed apart along the approach.
    Fixed,
    /// Searched with the fingers.
    Free,
}

/// The contact modes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ContactArg {
    /// Fingers close to first touch.
    Close,
    /// Fingertips where the joint angles put them (the paper).
    Paper,
}

/// Which grasps are feasible.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum FeasibilityArg {
    /// At least 3 fingertip contacts and no other link touching (the project's rule).
    Strict,
    /// The paper's rule: the fingertips in contact make the polygon, other links may touch.
    Paper,
}

/// Output formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum FormatArg {
    /// A table.
    Table,
    /// JSON.
    Json,
}

#[derive(Args, Debug, Serialize)]
pub struct PlanArgs {
    /// Hand: `human` or a hand file (.toml).
    #[arg(long, default_value = "human")]
    hand: String,
    /// Object: sphere, cube, barrel, cylinder, or a mesh file.
    #[arg(long, default_value = "sphere")]
    object: String,
    /// Uniform object scale.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    object_scale: f64,
    /// Object mass (kg).
    #[arg(long, allow_negative_numbers = true)]
    mass: Option<f64>,
    /// Friction coefficient.
    #[arg(long, allow_negative_numbers = true)]
    mu: Option<f64>,
    /// Algorithm.
    #[arg(long, value_enum, default_value_t = AlgorithmArg::Smpso)]
    algorithm: AlgorithmArg,
    /// Objectives (minimised; higher-is-better metrics are negated).
    #[arg(long, default_value = "stability,mngf")]
    objectives: String,
    /// Task wrenches for force metrics: gravity, gravity6 or ball:N.
    #[arg(long, default_value = "gravity6")]
    tasks: String,
    /// Particles.
    #[arg(long, default_value_t = 100)]
    particles: usize,
    /// Iterations.
    #[arg(long, default_value_t = 50)]
    iterations: usize,
    /// Wrist: fixed (approach along --approach) or free (approach, roll and stand-off
    /// searched, from random poses and the open hand at --approach).
    #[arg(long, value_enum, default_value_t = WristArg::Fixed)]
    wrist: WristArg,
    /// Approach direction for the fixed wrist (for the free wrist, where its search starts),
    /// `x,y,z` (hand toward object), or `auto`: from above at 45 degrees (`0,1,-1`) for the
    /// sphere, the cube and the cylinder, straight down (`0,0,-1`) for the barrel and meshes.
    #[arg(long, default_value = "auto", allow_hyphen_values = true)]
    approach: String,
    /// Contact mode: close (fingers close to first touch) or paper (fingertips as placed).
    #[arg(long, value_enum, default_value_t = ContactArg::Close)]
    contact_mode: ContactArg,
    /// Which grasps are feasible: strict (at least 3 fingertip contacts, no other link
    /// touching) or paper (other links may touch, as the paper's planner allows).
    #[arg(long, value_enum, default_value_t = FeasibilityArg::Strict)]
    feasibility: FeasibilityArg,
    /// Seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Evaluation threads (default: every core); results are identical for any count.
    #[arg(long)]
    threads: Option<usize>,
    /// Write every archive grasp as JSON.
    #[arg(long)]
    out: Option<std::path::PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = FormatArg::Table)]
    format: FormatArg,
    /// Store the run, its history and its grasps in this database file.
    #[arg(long, default_value = "grasps.db")]
    db: std::path::PathBuf,
    /// Do not store anything in a database.
    #[arg(long)]
    no_db: bool,
    /// Hypervolume reference point for the stored history, one value per objective
    /// (default: 1 for stability, 10 m|g| for mngf, 0 for negated higher-is-better metrics).
    #[arg(long, allow_hyphen_values = true)]
    reference: Option<String>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

/// A progress bar on stderr that appears once a run has taken a second, only on a terminal.
struct Progress {
    bar: indicatif::ProgressBar,
    started: std::time::Instant,
    shown: bool,
    enabled: bool,
}

impl Progress {
    fn new(iterations: usize, quiet: bool) -> Progress {
        use std::io::IsTerminal;
        let bar = indicatif::ProgressBar::with_draw_target(
            Some(iterations as u64),
            indicatif::ProgressDrawTarget::hidden(),
        );
        if let Ok(style) =
            indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} iterations, {msg}")
        {
            bar.set_style(style);
        }
        Progress {
            bar,
            started: std::time::Instant::now(),
            shown: false,
            enabled: !quiet && std::io::stderr().is_terminal(),
        }
    }
}

impl graspswarm::mopso::Observer for Progress {
    fn observe(&mut self, p: &graspswarm::mopso::Progress, front: &[Solution]) {
        if !self.enabled {
            return;
        }
        if !self.shown && self.started.elapsed().as_secs_f64() > 1.0 {
            self.bar
                .set_draw_target(indicatif::ProgressDrawTarget::stderr());
            self.shown = true;
        }
        self.bar.set_position(p.iteration as u64);
        self.bar.set_message(format!(
            "{} evaluations, archive {}",
            p.evaluations,
            front.len()
        ));
    }
}

/// The command line, shell-quoted where needed.
fn command_line() -> String {
    std::env::args()
        .map(|a| {
            if a.is_empty()
                || a.contains(|c: char| c.is_whitespace() || "'\"$\\;&|<>*?".contains(c))
            {
                format!("'{}'", a.replace('\'', "'\\''"))
            } else {
                a
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// `--objectives`: metric names separated by commas (empty items skipped).
fn parse_objectives(s: &str) -> Result<Vec<Metric>> {
    let names = s.split(',').map(str::trim).filter(|s| !s.is_empty());
    Ok(names.map(str::parse).collect::<graspswarm::Result<_>>()?)
}

pub fn run(args: PlanArgs) -> Result<()> {
    let hand = super::hand::load_hand(&args.hand, graspswarm::hand::human::HAND_LENGTH)?;
    let object =
        super::object::load_object(&args.object, args.object_scale, args.mass, None, args.mu)?;
    let objectives = parse_objectives(&args.objectives)?;
    let Some(tasks) = TaskSet::parse(&args.tasks) else {
        bail!(
            "unknown task set '{}' (expected gravity, gravity6 or ball:N with {} <= N <= {})",
            args.tasks,
            TaskSet::MIN_BALL,
            TaskSet::MAX_BALL
        );
    };
    let approach = if args.approach.trim() == "auto" {
        graspswarm::grasp::default_approach(&object)
    } else {
        let a = super::parse_list(&args.approach, "--approach")?;
        if a.len() != 3 || Vec3::new(a[0], a[1], a[2]).norm() < 1e-12 {
            bail!("--approach needs a non-zero x,y,z or auto");
        }
        UnitVec3::new_normalize(Vec3::new(a[0], a[1], a[2]))
    };
    let wrist = match args.wrist {
        WristArg::Free => WristMode::Free {
            start: Some(approach),
        },
        WristArg::Fixed => WristMode::Fixed { approach },
    };
    let contacts = match args.contact_mode {
        ContactArg::Paper => ContactMode::Paper,
        ContactArg::Close => ContactMode::Close,
    };
    let mut progress = Progress::new(args.iterations, args.quiet);
    let mut planner = Planner::new(hand, object)
        .objectives(objectives.iter().copied())
        .method(args.algorithm.method())
        .wrist(wrist)
        .contacts(contacts)
        .feasibility(match args.feasibility {
            FeasibilityArg::Strict => Feasibility::Strict,
            FeasibilityArg::Paper => Feasibility::Paper,
        })
        .tasks(tasks)
        .particles(args.particles)
        .iterations(args.iterations)
        .seed(args.seed)
        .provenance(command_line(), serde_json::to_string(&args)?)
        .observer(&mut progress);
    if args.hand != "human" {
        planner = planner.hand_source(args.hand.as_str());
    }
    if let Some(t) = args.threads {
        planner = planner.threads(t);
    }
    if let Some(r) = &args.reference {
        planner = planner.reference(super::parse_list(r, "--reference")?);
    }
    planner.validate()?;
    // Open the database before planning, so a bad path fails at once and loses nothing.
    let outcome = if args.no_db {
        planner.run()
    } else {
        let mut db = Database::open(&args.db)?;
        planner.run_into(&mut db)
    };
    progress.bar.finish_and_clear();
    let outcome = outcome?;
    let records = &outcome.grasps;
    let feasible = outcome.stats.feasible;
    let mut out = String::new();
    if args.format == FormatArg::Table {
        outln!(
            out,
            "{} on {} with {}: {} grasps in the archive ({} feasible), {:.3} s",
            outcome.hand,
            outcome.object,
            outcome.algorithm,
            records.len(),
            feasible,
            outcome.stats.seconds
        );
        let head: Vec<String> = objectives.iter().map(|o| format!("{o:>12}")).collect();
        outln!(
            out,
            "{:>4} {} {:>9} {:>9}  fingers",
            "#",
            head.join(" "),
            "contacts",
            "violation"
        );
        for (i, g) in records.iter().enumerate() {
            let vals: Vec<String> = objectives
                .iter()
                .map(|o| {
                    g.metric(o.name())
                        .map_or(format!("{:>12}", "-"), |v| format!("{v:>12.6}"))
                })
                .collect();
            outln!(
                out,
                "{:>4} {} {:>9} {:>9.2e}  {}",
                i,
                vals.join(" "),
                g.quality_input.contacts.len(),
                g.violation,
                g.fingers.join(",")
            );
        }
        if let (0, Some(g)) = (feasible, records.first()) {
            let other = if args.wrist == WristArg::Free {
                "the fixed wrist (--wrist fixed) from some --approach"
            } else {
                "other approaches (--approach) or the searched wrist (--wrist free)"
            };
            outln!(
                out,
                "no feasible grasp: the least infeasible is shown ({}); try other seeds (--seed), {other}",
                outcome.why_infeasible(g)
            );
        }
        if let (Some(s), Some(run)) = (outcome.stored, outcome.run) {
            outln!(
                out,
                "stored as run {run} in {} ({} new grasps, {} already there)",
                args.db.display(),
                s.new,
                s.grasps - s.new
            );
        }
    }
    let doc = json!({
        "tool": "graspswarm", "version": env!("CARGO_PKG_VERSION"), "seed": args.seed,
        "hand": outcome.hand, "object": outcome.object, "algorithm": outcome.algorithm,
        "objectives": outcome.objectives, "seconds": outcome.stats.seconds,
        "evaluations": outcome.stats.evaluations,
        "dof_names": outcome.dof_names, "run": outcome.run,
        "grasps": records,
    });
    if args.format == FormatArg::Json {
        outln!(out, "{}", serde_json::to_string_pretty(&doc)?);
    }
    if let Some(path) = &args.out {
        std::fs::write(path, serde_json::to_string_pretty(&doc)?)
            .with_context(|| format!("cannot write {}", path.display()))?;
        if args.format == FormatArg::Table {
            outln!(out, "grasps written to {}", path.display());
        }
    }
    super::emit(&out)
}
