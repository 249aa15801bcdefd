//! `graspswarm plot KIND ...`: figures from a database or a benchmark front CSV.

use anyhow::{bail, Context as _, Result};
use clap::{Args, Subcommand};
use graspswarm::db::{Database, GraspRecord, HistoryRow, RunSummary};
use graspswarm::hand::Hand;
use graspswarm::object::Object;
use graspswarm::plot::{
    render, ConvergenceFigure, ConvergenceGroup, ConvergenceRun, FrontFigure, FrontSeries,
    GraspFigure, GraspPanel, MetricsFigure, Size, SnapshotsFigure, View,
};
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct Common {
    /// Output file, .png or .svg (default: KIND.png).
    #[arg(short = 'o', long)]
    out: Option<PathBuf>,
    /// Width in pixels.
    #[arg(long, default_value_t = 1000)]
    width: u32,
    /// Height in pixels.
    #[arg(long, default_value_t = 750)]
    height: u32,
    /// Title (default: made from the data).
    #[arg(long)]
    title: Option<String>,
}

#[derive(Subcommand, Debug)]
pub enum PlotCommand {
    /// The Pareto front of a run, of all runs on an object, or of a `bench --front-out` CSV.
    Front {
        /// Database file.
        #[arg(long, required_unless_present = "csv")]
        db: Option<PathBuf>,
        /// Run id (default: the latest done run).
        #[arg(long)]
        run: Option<i64>,
        /// Every done run on this object, coloured by run.
        #[arg(long)]
        object: Option<String>,
        /// With --object: only runs of this algorithm.
        #[arg(long)]
        algorithm: Option<String>,
        /// A front CSV (`bench --front-out`) instead of a database.
        #[arg(long, conflicts_with = "db")]
        csv: Option<PathBuf>,
        /// Benchmark problem whose true front is drawn (with --csv).
        #[arg(long)]
        problem: Option<String>,
        #[command(flatten)]
        common: Common,
    },
    /// Hypervolume and best objective values against evaluations.
    Convergence {
        /// Database file.
        #[arg(long)]
        db: PathBuf,
        /// Run ids, comma-separated (default: every done run, or those of --object).
        #[arg(long)]
        runs: Option<String>,
        /// Only runs on this object.
        #[arg(long)]
        object: Option<String>,
        /// Only runs of this algorithm.
        #[arg(long)]
        algorithm: Option<String>,
        #[command(flatten)]
        common: Common,
    },
    /// One grasp: object, hand, contacts, normals, friction cones, contact polygon.
    Grasp {
        /// Database file.
        #[arg(long)]
        db: PathBuf,
        /// Grasp id (default: the best grasp of the latest done run).
        #[arg(long)]
        grasp: Option<i64>,
        /// Views: front, side, top, iso, or 3d:AZIMUTH:ELEVATION in degrees (comma-separated).
        #[arg(long, default_value = "front,side,top")]
        views: String,
        #[command(flatten)]
        common: Common,
    },
    /// The best grasp of a run at chosen iterations, side by side (the paper's Figures 3-5).
    Snapshots {
        /// Database file.
        #[arg(long)]
        db: PathBuf,
        /// Run id (default: the latest done run).
        #[arg(long)]
        run: Option<i64>,
        /// Iterations.
        #[arg(long, default_value = "5,20,35,50")]
        iterations: String,
        /// View: front, side, top, iso or 3d:AZIMUTH:ELEVATION (degrees).
        #[arg(long, default_value = "iso")]
        view: String,
        #[command(flatten)]
        common: Common,
    },
    /// A scatter-plot matrix of quality metrics with Spearman rank correlations.
    Metrics {
        /// Database file.
        #[arg(long)]
        db: PathBuf,
        #[command(flatten)]
        select: super::db::Select,
        /// Metrics (default: every stored metric with values).
        #[arg(long)]
        metrics: Option<String>,
        /// At most this many points drawn per panel, an even stride (correlations use all).
        #[arg(long, default_value_t = 2_000)]
        max_points: usize,
        #[command(flatten)]
        common: Common,
    },
}

fn out_path(common: &Common, kind: &str) -> PathBuf {
    common
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("{kind}.png")))
}

fn size(c: &Common) -> Size {
    Size {
        width: c.width,
        height: c.height,
    }
}

/// Split a run's final archive (its last history row) into the front and the rest.
fn run_series(db: &Database, run: &RunSummary) -> Result<FrontSeries> {
    let history = db.history(run.id)?;
    let Some(last) = history.last() else {
        bail!(
            "run {} has no history (was it stored by graspswarm plan?)",
            run.id
        );
    };
    let cv: Vec<f64> = (0..last.front.len())
        .map(|i| if i < last.feasible { 0.0 } else { 1.0 })
        .collect();
    let ranks = graspswarm::mopso::pareto_ranks(&last.front, &cv);
    let signs = natural_signs(&run.objectives);
    // The planner's value for an objective without one is no point to draw.
    let points: Vec<Vec<Option<f64>>> = (last.front.iter())
        .map(|f| {
            let value =
                |v: &f64| (v.to_bits() != graspswarm::grasp::UNDEFINED.to_bits()).then_some(*v);
            f.iter().map(value).collect()
        })
        .collect();
    Ok(FrontSeries::from_archive(
        format!("run {}: {} seed {}", run.id, run.algorithm, run.seed),
        &points,
        &ranks,
        &cv,
        &signs,
    ))
}

/// -1 for objectives that are negated higher-is-better metrics, else 1.
fn natural_signs(objectives: &[String]) -> Vec<f64> {
    objectives
        .iter()
        .map(
            |o| match graspswarm::quality::metric_by_name(o).map(|m| m.direction()) {
                Some(graspswarm::quality::Direction::Higher) => -1.0,
                _ => 1.0,
            },
        )
        .collect()
}

/// The run's object, where it can be rebuilt (a drawing goes on without it).
fn rebuild_object(db: &Database, run: i64) -> Option<Object> {
    db.object_of_run(run).ok()?.to_object().ok()
}

fn rebuild_hand(db: &Database, run: i64) -> Result<Hand> {
    Ok(db.hand_of_run(run)?.to_hand()?)
}

fn caption(g: &GraspRecord, names: &[&str]) -> String {
    let mut parts: Vec<String> = names
        .iter()
        .filter_map(|n| g.metrics.iter().find(|m| m.metric == *n))
        .map(|m| match m.value {
            Some(v) => format!("{} {v:.4}", m.metric),
            None => format!("{} - ({})", m.metric, m.status),
        })
        .collect();
    parts.push(format!(
        "{} contacts ({})",
        g.quality_input.contacts.len(),
        g.fingers.join(", ")
    ));
    if !g.feasible {
        parts.push(format!("infeasible, violation {:.2e}", g.violation));
    }
    parts.join(" | ")
}

pub fn run(cmd: PlotCommand) -> Result<()> {
    let (path, fig_size) = match &cmd {
        PlotCommand::Front { common, .. } => (out_path(common, "front"), size(common)),
        PlotCommand::Convergence { common, .. } => (out_path(common, "convergence"), size(common)),
        PlotCommand::Grasp { common, .. } => (out_path(common, "grasp"), size(common)),
        PlotCommand::Snapshots { common, .. } => (out_path(common, "snapshots"), size(common)),
        PlotCommand::Metrics { common, .. } => (out_path(common, "metrics"), size(common)),
    };
    match cmd {
        PlotCommand::Front {
            db,
            run,
            object,
            algorithm,
            csv,
            problem,
            common,
        } => {
            let fig = if let Some(csv) = csv {
                let text = std::fs::read_to_string(&csv)
                    .with_context(|| format!("cannot read {}", csv.display()))?;
                let mut lines = text.lines();
                let header: Vec<String> = lines
                    .next()
                    .context("empty front CSV")?
                    .split(',')
                    .map(|s| s.trim().to_string())
                    .collect();
                let mut pts = Vec::new();
                for (i, l) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
                    let v = super::parse_list(l, &format!("{} line {}", csv.display(), i + 2))?;
                    if v.len() != header.len() {
                        bail!(
                            "{} line {}: {} values for {} columns",
                            csv.display(),
                            i + 2,
                            v.len(),
                            header.len()
                        );
                    }
                    pts.push(v);
                }
                let reference = match &problem {
                    Some(p) => Some(
                        graspswarm::benchmarks::by_name(p)
                            .with_context(|| {
                                format!(
                                    "unknown problem '{p}' (known: {})",
                                    graspswarm::benchmarks::NAMES.join(", ")
                                )
                            })?
                            .front(),
                    ),
                    None => None,
                };
                let front = graspswarm::benchmarks::nondominated(&pts);
                let dominated = pts.iter().filter(|p| !front.contains(p)).cloned().collect();
                FrontFigure {
                    title: common.title.clone().unwrap_or_else(|| {
                        format!(
                            "{}: {} archive points",
                            problem.as_deref().unwrap_or("front"),
                            pts.len()
                        )
                    }),
                    labels: header,
                    series: vec![FrontSeries {
                        name: csv
                            .file_name()
                            .map_or("front".into(), |n| n.to_string_lossy().into()),
                        front,
                        dominated,
                    }],
                    reference,
                }
            } else {
                let db_path = db.context("--db or --csv is needed")?;
                let db = Database::open_read_only(&db_path)?;
                let runs: Vec<RunSummary> = match (run, &object) {
                    (Some(r), _) => vec![db.run(r)?],
                    (None, Some(o)) => db
                        .runs()?
                        .into_iter()
                        .filter(|r| &r.object == o && r.status == "done")
                        .filter(|r| algorithm.as_ref().is_none_or(|a| &r.algorithm == a))
                        .collect(),
                    (None, None) => vec![super::db::latest_run(&db, &db_path)?],
                };
                if runs.is_empty() {
                    bail!("no done run on object '{}'", object.unwrap_or_default());
                }
                let labels = runs[0].objectives.clone();
                if runs.iter().any(|r| r.objectives != labels) {
                    bail!("the runs have different objectives; choose with --algorithm or --run");
                }
                let series = runs
                    .iter()
                    .map(|r| run_series(&db, r))
                    .collect::<Result<Vec<_>>>()?;
                FrontFigure {
                    title: common.title.clone().unwrap_or_else(|| {
                        format!("Pareto front: {} on {}", runs[0].hand, runs[0].object)
                    }),
                    labels,
                    series,
                    reference: None,
                }
            };
            render(&fig, &path, fig_size)?;
        }
        PlotCommand::Convergence {
            db,
            runs,
            object,
            algorithm,
            common,
        } => {
            let db = Database::open_read_only(&db)?;
            let all = db.runs()?;
            let chosen: Vec<RunSummary> = match &runs {
                Some(list) => list
                    .split(',')
                    .map(|s| {
                        let id: i64 = s
                            .trim()
                            .parse()
                            .with_context(|| format!("--runs: '{s}' is not a run id"))?;
                        Ok(db.run(id)?)
                    })
                    .collect::<Result<_>>()?,
                None => all
                    .into_iter()
                    .filter(|r| {
                        r.status == "done" && object.as_ref().is_none_or(|o| &r.object == o)
                    })
                    .filter(|r| algorithm.as_ref().is_none_or(|a| &r.algorithm == a))
                    .collect(),
            };
            if chosen.is_empty() {
                bail!("no runs to plot");
            }
            let objectives = chosen[0].objectives.clone();
            // Runs sharing a configuration but the seed form a group.
            let mut groups: Vec<(String, ConvergenceGroup)> = Vec::new();
            for r in &chosen {
                let size = serde_json::from_str::<serde_json::Value>(&r.config)
                    .ok()
                    .and_then(|c| Some((c["particles"].as_u64()?, c["iterations"].as_u64()?)));
                let name = format!(
                    "{} on {} ({}){}",
                    r.algorithm,
                    r.object,
                    r.objectives.join(", "),
                    size.map_or(String::new(), |(p, i)| format!(", {p} x {i}"))
                );
                // A configuration is everything but the seed and where output went.
                let mut cfg: serde_json::Value =
                    serde_json::from_str(&r.config).unwrap_or(serde_json::Value::Null);
                if let Some(m) = cfg.as_object_mut() {
                    for k in ["seed", "db", "no_db", "out", "format", "quiet", "threads"] {
                        m.remove(k);
                    }
                }
                let key = format!("{name} {cfg}");
                let h: Vec<HistoryRow> = db.history(r.id)?;
                let signs = natural_signs(&r.objectives);
                let run = ConvergenceRun {
                    evaluations: h.iter().map(|x| x.evaluations as f64).collect(),
                    hypervolume: h.iter().map(|x| x.hypervolume).collect(),
                    best: h
                        .iter()
                        .map(|x| x.best.iter().zip(&signs).map(|(v, s)| v * s).collect())
                        .collect(),
                };
                match groups.iter_mut().find(|(k, _)| *k == key) {
                    Some((_, g)) => g.runs.push(run),
                    None => groups.push((
                        key.clone(),
                        ConvergenceGroup {
                            name,
                            runs: vec![run],
                        },
                    )),
                }
            }
            let fig = ConvergenceFigure {
                title: common.title.clone().unwrap_or_else(|| "Convergence".into()),
                objectives,
                groups: groups.into_iter().map(|g| g.1).collect(),
            };
            render(&fig, &path, fig_size)?;
        }
        PlotCommand::Grasp {
            db,
            grasp,
            views,
            common,
        } => {
            let views: Vec<View> = views
                .split(',')
                .map(|v| {
                    View::parse(v.trim()).with_context(|| {
                        format!("unknown view '{v}' (known: front, side, top, iso, 3d:AZIMUTH:ELEVATION)")
                    })
                })
                .collect::<Result<_>>()?;
            let db_file = db;
            let db = Database::open_read_only(&db_file)?;
            let g = match grasp {
                Some(id) => db.grasp(id)?,
                None => super::db::best_of_latest_run(&db, &db_file)?,
            };
            let (grasp, run) = (g.id.unwrap_or_default(), g.run.unwrap_or_default());
            let hand = rebuild_hand(&db, run)?;
            let object = rebuild_object(&db, run);
            let names = ["stability", "mngf", "epsilon-l1", "force-closure"];
            let panel = GraspPanel::from_record(&hand, object.as_ref(), &g, caption(&g, &names))?;
            let fig = GraspFigure {
                title: common.title.clone().unwrap_or_else(|| {
                    format!(
                        "grasp {grasp}: {} on {} (run {run})",
                        g.hand.clone().unwrap_or_default(),
                        g.object.clone().unwrap_or_default()
                    )
                }),
                panel,
                views,
            };
            render(&fig, &path, fig_size)?;
        }
        PlotCommand::Snapshots {
            db,
            run,
            iterations,
            view,
            common,
        } => {
            let view = View::parse(&view).with_context(|| {
                format!(
                    "unknown view '{view}' (known: front, side, top, iso, 3d:AZIMUTH:ELEVATION)"
                )
            })?;
            let its: Vec<usize> = iterations
                .split(',')
                .map(|s| {
                    s.trim()
                        .parse()
                        .with_context(|| format!("--iterations: '{s}' is not a number"))
                })
                .collect::<Result<_>>()?;
            let db_file = db;
            let db = Database::open_read_only(&db_file)?;
            let info = match run {
                Some(r) => db.run(r)?,
                None => super::db::latest_run(&db, &db_file)?,
            };
            let run = info.id;
            let hand = rebuild_hand(&db, run)?;
            let object = rebuild_object(&db, run);
            let history = db.history(run)?;
            let mut panels = Vec::new();
            for it in its {
                let Some(row) = history.iter().find(|h| h.iteration == it) else {
                    bail!(
                        "run {run} has no history row for iteration {it} (it has 0..={})",
                        history.len().saturating_sub(1)
                    );
                };
                let Some(g) = &row.snapshot else {
                    bail!("run {run} kept no snapshot at iteration {it}");
                };
                let names: Vec<&str> = info.objectives.iter().map(String::as_str).collect();
                let panel = GraspPanel::from_record(&hand, object.as_ref(), g, caption(g, &names))?;
                panels.push((
                    format!("iteration {it} ({} evaluations)", row.evaluations),
                    panel,
                ));
            }
            let fig = SnapshotsFigure {
                title: common.title.clone().unwrap_or_else(|| {
                    format!(
                        "best grasp by {}: {} on {}, {} (run {run})",
                        info.objectives[0], info.hand, info.object, info.algorithm
                    )
                }),
                panels,
                view,
            };
            render(&fig, &path, fig_size)?;
        }
        PlotCommand::Metrics {
            db,
            select,
            metrics,
            max_points,
            common,
        } => {
            let db = Database::open_read_only(&db)?;
            let table = db.grasps(&select.query())?;
            if table.rows.is_empty() {
                bail!("no grasps selected");
            }
            let names: Vec<String> = match metrics {
                Some(m) => m.split(',').map(|s| s.trim().to_string()).collect(),
                None => db
                    .metric_kinds()
                    .into_iter()
                    .map(|k| k.1)
                    .filter(|n| {
                        table.column(n).is_some_and(|c| {
                            let mut vals = table.rows.iter().filter_map(|r| r[c].as_f64());
                            let first = vals.next();
                            first.is_some_and(|f| vals.any(|v| (v - f).abs() > 0.0))
                        })
                    })
                    .collect(),
            };
            let mut cols = Vec::new();
            for n in &names {
                cols.push(table.column(n).with_context(|| {
                    format!(
                        "unknown metric '{n}' (known: {})",
                        db.metric_kinds()
                            .into_iter()
                            .map(|k| k.1)
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                })?);
            }
            if cols.len() < 2 {
                bail!("need at least two metrics that vary over the selected grasps");
            }
            let rows = table
                .rows
                .iter()
                .map(|r| cols.iter().map(|c| r[*c].as_f64()).collect())
                .collect();
            let fig = MetricsFigure {
                title: common
                    .title
                    .clone()
                    .unwrap_or_else(|| "Quality metrics".into()),
                names,
                rows,
                max_points,
            };
            render(&fig, &path, fig_size)?;
        }
    }
    println!("wrote {}", path.display());
    Ok(())
}
