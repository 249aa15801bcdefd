//! `graspswarm plan ...`: plan grasps with a swarm.

use anyhow::{bail, Context as _, Result};
use clap::Args;
use graspswarm::db::{Database, GraspRecord, HandRecord, HistoryRow, ObjectRecord, RunRecord};
use graspswarm::grasp::{ContactMode, GraspProblem, GraspSettings, WristMode};
use graspswarm::math::{UnitVec3, Vec3};
use graspswarm::mopso::{run_named, Driver, Solution, Termination, ALGORITHMS};
use graspswarm::quality::{metric_by_name, metric_names, Direction, TaskSet};
use serde_json::json;

#[derive(Args, Debug, serde::Serialize)]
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
    /// Algorithm: pso, smpso, omopso or mopso.
    #[arg(long, default_value = "smpso")]
    algorithm: String,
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
    #[arg(long, default_value = "fixed", value_parser = ["fixed", "free"])]
    wrist: String,
    /// Approach direction for the fixed wrist (for the free wrist, where its search starts),
    /// `x,y,z` (hand toward object), or `auto`: from above at 45 degrees (`0,1,-1`) for the
    /// sphere, the cube and the cylinder, straight down (`0,0,-1`) for the barrel and meshes.
    #[arg(long, default_value = "auto", allow_hyphen_values = true)]
    approach: String,
    /// Contact mode: close (fingers close to first touch) or paper (fingertips as placed).
    #[arg(long, default_value = "close", value_parser = ["close", "paper"])]
    contact_mode: String,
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
    #[arg(long, default_value = "table", value_parser = ["table", "json"])]
    format: String,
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

/// Writes the convergence history of a run to the database as it goes.
struct Recorder<'a> {
    db: &'a mut Database,
    run: i64,
    problem: &'a GraspProblem,
    ws: graspswarm::grasp::Workspace,
    reference: Option<Vec<f64>>,
    error: Option<graspswarm::Error>,
}

impl graspswarm::mopso::Observer for Recorder<'_> {
    fn observe(&mut self, p: &graspswarm::mopso::Progress, front: &[Solution]) {
        if self.error.is_some() {
            return;
        }
        let row = history_row(
            self.problem,
            &mut self.ws,
            self.reference.as_deref(),
            p,
            front,
        );
        if let Err(e) = self.db.add_history(self.run, &row) {
            self.error = Some(e);
        }
    }
}

/// One history row: archive size, feasible count, best values, hypervolume, and the best grasp
/// by the first objective (the snapshot the paper's figures show).
fn history_row(
    problem: &GraspProblem,
    ws: &mut graspswarm::grasp::Workspace,
    reference: Option<&[f64]>,
    p: &graspswarm::mopso::Progress,
    front: &[Solution],
) -> HistoryRow {
    let feasible: Vec<&Solution> = front.iter().filter(|s| s.is_feasible()).collect();
    let m = graspswarm::mopso::Problem::num_objectives(problem);
    let best: Vec<f64> = if feasible.is_empty() {
        Vec::new()
    } else {
        (0..m)
            .map(|k| {
                feasible
                    .iter()
                    .map(|s| s.f[k])
                    .fold(f64::INFINITY, f64::min)
            })
            .collect()
    };
    let hypervolume = reference.map(|r| {
        let pts: Vec<Vec<f64>> = feasible
            .iter()
            .filter(|s| s.f.iter().zip(r).all(|(a, b)| a < b))
            .map(|s| s.f.clone())
            .collect();
        graspswarm::mopso::indicators::hypervolume(&pts, r)
    });
    let mut order: Vec<&Solution> = front.iter().collect();
    order.sort_by(|a, b| {
        a.cv.total_cmp(&b.cv)
            .then_with(|| a.f[0].total_cmp(&b.f[0]))
    });
    // The best archive member (least violation, then first objective), feasible or not, so
    // early iterations show how far the swarm still is from touching.
    let snapshot = order
        .first()
        .map(|s| GraspRecord::brief(problem, &problem.grasp(&s.x, ws), 0));
    HistoryRow {
        iteration: p.iteration,
        evaluations: p.evaluations,
        archive_size: front.len(),
        feasible: feasible.len(),
        hypervolume,
        best,
        front: order.iter().map(|s| s.f.clone()).collect(),
        snapshot,
    }
}

fn run_alg(
    p: &GraspProblem,
    args: &PlanArgs,
    recorder: Option<&mut Recorder<'_>>,
) -> Result<graspswarm::mopso::RunResult> {
    use std::io::IsTerminal;
    let threads = args
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let d = Driver {
        threads,
        ..Driver::new(Termination::iterations(args.iterations))
    };
    let bar = indicatif::ProgressBar::with_draw_target(
        Some(args.iterations as u64),
        indicatif::ProgressDrawTarget::hidden(),
    );
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} iterations, {msg}")
    {
        bar.set_style(style);
    }
    let mut progress = Progress {
        bar,
        started: std::time::Instant::now(),
        shown: false,
        enabled: !args.quiet && std::io::stderr().is_terminal(),
    };
    let size = args.particles;
    let r = match recorder {
        Some(rec) => run_named(
            &args.algorithm,
            size,
            100,
            &d,
            p,
            args.seed,
            &mut [&mut progress, rec],
        ),
        None => run_named(
            &args.algorithm,
            size,
            100,
            &d,
            p,
            args.seed,
            &mut [&mut progress],
        ),
    };
    progress.bar.finish_and_clear();
    r.with_context(|| {
        format!(
            "unknown algorithm '{}' (known: {})",
            args.algorithm,
            ALGORITHMS.join(", ")
        )
    })
}

/// The default hypervolume reference of an objective, if it has a natural one.
fn default_reference(name: &str, problem: &GraspProblem) -> Option<f64> {
    let ctx = problem.context();
    match name {
        "stability" => Some(1.0),
        "mngf" => Some(10.0 * ctx.mass * ctx.gravity.norm()),
        _ => match metric_by_name(name)?.direction() {
            Direction::Higher => Some(0.0),
            Direction::Lower => None,
        },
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

pub fn run(args: PlanArgs) -> Result<()> {
    if args.particles == 0 || args.iterations == 0 {
        bail!("--particles and --iterations must be positive");
    }
    if args.threads == Some(0) {
        bail!("--threads must be positive (leave it out for every core)");
    }
    let hand = super::hand::load_hand(&args.hand, graspswarm::hand::human::HAND_LENGTH)?;
    let object =
        super::object::load_object(&args.object, args.object_scale, args.mass, None, args.mu)?;
    let objectives: Vec<String> = args
        .objectives
        .split(',')
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .collect();
    for (i, o) in objectives.iter().enumerate() {
        if metric_by_name(o).is_none() {
            bail!(
                "unknown objective '{o}' (known: {})",
                metric_names().join(", ")
            );
        }
        if objectives[..i].contains(o) {
            bail!("objective '{o}' is given twice in --objectives");
        }
    }
    if !graspswarm::mopso::ALGORITHMS.contains(&args.algorithm.as_str()) {
        bail!(
            "unknown algorithm '{}' (known: {})",
            args.algorithm,
            ALGORITHMS.join(", ")
        );
    }
    let Some(tasks) = TaskSet::parse(&args.tasks) else {
        bail!(
            "unknown task set '{}' (expected gravity, gravity6 or ball:N with 1 <= N <= {})",
            args.tasks,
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
    let settings = GraspSettings {
        wrist: if args.wrist == "free" {
            WristMode::Free {
                start: Some(approach),
            }
        } else {
            WristMode::Fixed { approach }
        },
        contacts: if args.contact_mode == "paper" {
            ContactMode::Paper
        } else {
            ContactMode::Close
        },
        objectives: objectives.clone(),
        tasks,
        ..Default::default()
    };
    let hand_record =
        HandRecord::from_hand(&hand, (args.hand != "human").then_some(args.hand.as_str()));
    let object_record = ObjectRecord::from_object(&object, args.object_scale)?;
    let problem = GraspProblem::new(hand, object, settings)?;
    let reference: Option<Vec<f64>> = match &args.reference {
        Some(r) => {
            let r = super::parse_list(r, "--reference")?;
            if r.len() != objectives.len() {
                bail!(
                    "--reference needs {} values, one per objective",
                    objectives.len()
                );
            }
            Some(r)
        }
        None => objectives
            .iter()
            .map(|o| default_reference(o, &problem))
            .collect(),
    };
    // Open the database before planning, so a bad path fails at once and loses nothing.
    let mut db = if args.no_db {
        None
    } else {
        Some(Database::open(&args.db)?)
    };
    let run_id = match db.as_mut() {
        Some(db) => Some(db.begin_run(
            &RunRecord {
                version: env!("CARGO_PKG_VERSION").into(),
                command: command_line(),
                config: serde_json::to_string(&args)?,
                seed: args.seed,
                algorithm: args.algorithm.clone(),
                particles: args.particles,
                iterations: args.iterations,
                objectives: objectives.clone(),
                reference: reference.clone(),
            },
            &hand_record,
            &object_record,
        )?),
        None => None,
    };
    let t = std::time::Instant::now();
    let result = match (db.as_mut(), run_id) {
        (Some(db), Some(run)) => {
            use graspswarm::mopso::Problem;
            let mut rec = Recorder {
                db,
                run,
                problem: &problem,
                ws: problem.new_workspace(),
                reference: reference.clone(),
                error: None,
            };
            let r = run_alg(&problem, &args, Some(&mut rec));
            match (r, rec.error.take()) {
                (Ok(r), None) => Ok(r),
                (Ok(_), Some(e)) => Err(anyhow::Error::from(e).context("storing the history")),
                (Err(e), _) => Err(e),
            }
        }
        _ => run_alg(&problem, &args, None),
    };
    let result = match result {
        Ok(r) => r,
        Err(e) => {
            if let (Some(db), Some(run)) = (db.as_mut(), run_id) {
                let _ = db.fail_run(run, &super::one_line(&e));
            }
            return Err(e);
        }
    };
    let seconds = t.elapsed().as_secs_f64();
    let records = archive_records(&problem, &result.archive);
    let stored = match (db.as_mut(), run_id) {
        (Some(db), Some(run)) => {
            Some(db.finish_run(run, &records, result.progress.evaluations, seconds)?)
        }
        _ => None,
    };
    let feasible = records.iter().filter(|g| g.feasible).count();
    let mut out = String::new();
    if args.format == "table" {
        outln!(
            out,
            "{} on {} with {}: {} grasps in the archive ({} feasible), {:.3} s",
            problem.hand().name(),
            problem.object().name(),
            args.algorithm,
            records.len(),
            feasible,
            seconds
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
                    g.metric(o)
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
            let other = if matches!(problem.settings().wrist, WristMode::Free { .. }) {
                "the fixed wrist (--wrist fixed) from some --approach"
            } else {
                "other approaches (--approach) or the searched wrist (--wrist free)"
            };
            outln!(
                out,
                "no feasible grasp: the least infeasible is shown ({}); try other seeds (--seed), {other}",
                infeasible_reason(g, &objectives, problem.settings().min_contacts)
            );
        }
        if let (Some(s), Some(run)) = (stored, run_id) {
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
        "hand": problem.hand().name(), "object": problem.object().name(), "algorithm": args.algorithm,
        "objectives": objectives, "seconds": seconds, "evaluations": result.progress.evaluations,
        "dof_names": hand_record.dof_names, "run": run_id,
        "grasps": records,
    });
    if args.format == "json" {
        outln!(out, "{}", serde_json::to_string_pretty(&doc)?);
    }
    if let Some(path) = &args.out {
        std::fs::write(path, serde_json::to_string_pretty(&doc)?)
            .with_context(|| format!("cannot write {}", path.display()))?;
        if args.format == "table" {
            outln!(out, "grasps written to {}", path.display());
        }
    }
    super::emit(&out)
}

/// Full records of the final archive (every metric, in parallel), sorted by the first
/// objective, with Pareto ranks.
fn archive_records(problem: &GraspProblem, archive: &[Solution]) -> Vec<GraspRecord> {
    use graspswarm::mopso::Problem;
    use rayon::prelude::*;
    let f: Vec<Vec<f64>> = archive.iter().map(|s| s.f.clone()).collect();
    let cv: Vec<f64> = archive.iter().map(|s| s.cv).collect();
    let ranks = graspswarm::db::record::pareto_ranks(&f, &cv);
    let mut records: Vec<GraspRecord> = archive
        .par_iter()
        .zip(ranks.par_iter())
        .map_init(
            || problem.new_workspace(),
            |ws, (s, r)| GraspRecord::full(problem, &problem.grasp(&s.x, ws), *r),
        )
        .collect();
    records.sort_by(|a, b| {
        a.violation
            .total_cmp(&b.violation)
            .then_with(|| a.objectives[0].total_cmp(&b.objectives[0]))
    });
    records
}

/// Why an archive grasp is infeasible, in words.
fn infeasible_reason(g: &GraspRecord, objectives: &[String], min_contacts: usize) -> String {
    let n = g.quality_input.contacts.len();
    let mut why = Vec::new();
    if n < min_contacts {
        why.push(format!(
            "{n} fingertip contacts, at least {min_contacts} needed"
        ));
    }
    for o in objectives {
        if let Some(m) = g
            .metrics
            .iter()
            .find(|m| &m.metric == o && m.value.is_none())
        {
            why.push(if o == "mngf" && m.status == "infeasible" {
                "mngf infeasible: some task wrench cannot be resisted, the contacts are on too few sides of the object".into()
            } else {
                format!("{o} {}", m.status.replace('_', " "))
            });
        }
    }
    // Undefined objectives cost less than a link contact or a penetration of a millimetre.
    if n >= min_contacts && (why.is_empty() || g.violation >= graspswarm::grasp::LINK_CONTACT) {
        why.push("a link other than a fingertip touches or penetrates the object".into());
    }
    why.join("; ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use graspswarm::mopso::Problem;
    use rand::SeedableRng;

    /// A grasp with enough fingertips whose link touches is said to fail by the link (the
    /// CLI tests cover too few fingertips and unresisted tasks, which whole runs end with).
    #[test]
    fn the_reasons_name_a_touching_link() {
        let o = graspswarm::object::Object::builtin("sphere").unwrap();
        let hand = graspswarm::hand::human::human_hand();
        let p = GraspProblem::new(hand, o.clone(), GraspSettings::for_object(&o)).unwrap();
        let objectives = p.settings().objectives.clone();
        let mut ws = p.new_workspace();
        let mut rng = graspswarm::mopso::SwarmRng::seed_from_u64(2);
        let open = p.initial_guesses().remove(0);
        let mut linked = 0;
        for _ in 0..300 {
            let x = graspswarm::mopso::sample_around(&p, &open, 0.6, &mut rng);
            let g = p.grasp(&x, &mut ws);
            let why = infeasible_reason(&GraspRecord::brief(&p, &g, 0), &objectives, 3);
            let link = why.contains("a link other than a fingertip touches or penetrates");
            if g.contacts.len() >= 3 && g.violation >= graspswarm::grasp::LINK_CONTACT {
                assert!(link, "{why}");
                linked += 1;
            }
        }
        assert!(linked >= 10, "{linked} with a link");
    }
}
