//! `graspswarm db ...`: list, query, show, export, merge and summarise grasp databases.

use anyhow::{bail, Context as _, Result};
use clap::Subcommand;
use graspswarm::db::{Cell, Database, GraspQuery, GraspRecord, RunSummary, Table};
use std::path::PathBuf;

#[derive(Subcommand, Debug)]
pub enum DbCommand {
    /// List the runs: status, hand, object, algorithm, seed, evaluations, time, grasps.
    Runs {
        /// Database file.
        file: PathBuf,
        /// Output format.
        #[arg(long, default_value = "table", value_parser = ["table", "json", "csv"])]
        format: String,
    },
    /// List grasps, one row per grasp with a column per metric.
    Grasps {
        /// Database file.
        file: PathBuf,
        #[command(flatten)]
        select: Select,
        /// Output format.
        #[arg(long, default_value = "table", value_parser = ["table", "json", "csv"])]
        format: String,
    },
    /// Everything about one grasp, with its contacts ready for `graspswarm quality`.
    Show {
        /// Database file.
        file: PathBuf,
        /// Grasp id (default: the best grasp of the latest done run).
        grasp: Option<i64>,
    },
    /// Export grasps: CSV (one row per grasp) or JSON (full records).
    Export {
        /// Database file.
        file: PathBuf,
        /// Format.
        #[arg(long, value_parser = ["csv", "json"])]
        format: String,
        /// Output file (default: standard output).
        #[arg(short = 'o', long)]
        out: Option<PathBuf>,
        #[command(flatten)]
        select: Select,
    },
    /// Merge databases into OUT (created if missing): hands, objects and identical grasps
    /// are stored once; every run is kept.
    Merge {
        /// Output database.
        out: PathBuf,
        /// Input databases.
        #[arg(required = true)]
        inputs: Vec<PathBuf>,
    },
    /// Counts per status, hand and object, and the range of every metric.
    Stats {
        /// Database file.
        file: PathBuf,
    },
}

/// Which grasps.
#[derive(clap::Args, Debug)]
pub struct Select {
    /// Only grasps stored by this run.
    #[arg(long)]
    run: Option<i64>,
    /// Only this object (name).
    #[arg(long)]
    object: Option<String>,
    /// Only this hand (name).
    #[arg(long)]
    hand: Option<String>,
    /// Filter, e.g. 'mngf < 2 and stability < 0.1' (metrics, contacts, feasible, violation,
    /// rank, run, seed; and, or, not, parentheses).
    #[arg(long = "where")]
    filter: Option<String>,
    /// Only feasible grasps of Pareto rank 0 in their run.
    #[arg(long)]
    pareto: bool,
    /// At most N grasps.
    #[arg(long)]
    limit: Option<usize>,
}

impl Select {
    pub fn query(&self) -> GraspQuery {
        GraspQuery {
            id: None,
            run: self.run,
            object: self.object.clone(),
            hand: self.hand.clone(),
            filter: self.filter.clone(),
            pareto: self.pareto,
            limit: self.limit,
        }
    }
}

fn render(t: &Table, format: &str) -> Result<String> {
    Ok(match format {
        "json" => serde_json::to_string_pretty(&t.to_json())? + "\n",
        "csv" => t.to_csv(),
        _ => t.to_text(),
    })
}

fn runs_table(db: &Database) -> Result<Table> {
    let mut t = Table {
        columns: [
            "id",
            "status",
            "started",
            "finished",
            "hand",
            "object",
            "algorithm",
            "seed",
            "objectives",
            "evaluations",
            "seconds",
            "grasps",
            "new_grasps",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect(),
        rows: Vec::new(),
    };
    for r in db.runs()? {
        let opt_i = |v: Option<i64>| v.map_or(Cell::Null, Cell::Int);
        t.rows.push(vec![
            Cell::Int(r.id),
            Cell::Text(r.status),
            Cell::Text(r.started),
            r.finished.map_or(Cell::Null, Cell::Text),
            Cell::Text(r.hand),
            Cell::Text(r.object),
            Cell::Text(r.algorithm),
            Cell::Int(r.seed as i64),
            Cell::Text(r.objectives.join(",")),
            opt_i(r.evaluations),
            r.seconds.map_or(Cell::Null, Cell::Real),
            opt_i(r.grasps),
            opt_i(r.new_grasps),
        ]);
    }
    Ok(t)
}

pub fn run(cmd: DbCommand) -> Result<()> {
    match cmd {
        DbCommand::Runs { file, format } => {
            let db = Database::open_read_only(&file)?;
            super::emit(&render(&runs_table(&db)?, &format)?)
        }
        DbCommand::Grasps {
            file,
            select,
            format,
        } => {
            let db = Database::open_read_only(&file)?;
            let t = db.grasps(&select.query())?;
            super::emit(&render(&t, &format)?)
        }
        DbCommand::Show { file, grasp } => {
            let db = Database::open_read_only(&file)?;
            let g = match grasp {
                Some(id) => db.grasp(id)?,
                None => best_of_latest_run(&db, &file)?,
            };
            let grasp = g.id.unwrap_or_default();
            let run = db.run(g.run.unwrap_or_default())?;
            let hand = db.hand_of_run(run.id)?;
            let mut out = String::new();
            outln!(
                out,
                "grasp {grasp}: {} on {}, run {} ({} seed {}), {} contacts ({}), {}, Pareto rank {}",
                hand.name,
                run.object,
                run.id,
                run.algorithm,
                run.seed,
                g.quality_input.contacts.len(),
                g.fingers.join(","),
                if g.feasible { "feasible" } else { "infeasible" },
                g.pareto_rank
            );
            outln!(out, "metrics:");
            for m in &g.metrics {
                let v = m.value.map_or("-".to_string(), |v| format!("{v:.9}"));
                outln!(out, "  {:<16} {:>16}  {}", m.metric, v, m.status);
            }
            outln!(out, "configuration (deg):");
            for (n, v) in hand.dof_names.iter().zip(&g.dofs) {
                outln!(out, "  {:<16} {:>10.4}", n, v.to_degrees());
            }
            let w = g.wrist;
            outln!(
                out,
                "wrist: xyz [{:.6}, {:.6}, {:.6}] m, quaternion wxyz [{:.6}, {:.6}, {:.6}, {:.6}]",
                w.xyz[0],
                w.xyz[1],
                w.xyz[2],
                w.quat_wxyz[0],
                w.quat_wxyz[1],
                w.quat_wxyz[2],
                w.quat_wxyz[3]
            );
            outln!(out, "contacts (for `graspswarm quality --contacts FILE`):");
            outln!(out, "{}", serde_json::to_string_pretty(&g.quality_input)?);
            super::emit(&out)
        }
        DbCommand::Export {
            file,
            format,
            out,
            select,
        } => {
            let db = Database::open_read_only(&file)?;
            let text = if format == "json" {
                serde_json::to_string_pretty(&db.grasp_records(&select.query())?)? + "\n"
            } else {
                db.grasps(&select.query())?.to_csv()
            };
            match out {
                Some(p) => std::fs::write(&p, text)
                    .with_context(|| format!("cannot write {}", p.display())),
                None => super::emit(&text),
            }
        }
        DbCommand::Merge { out, inputs } => {
            for i in &inputs {
                if std::fs::canonicalize(i).ok() == std::fs::canonicalize(&out).ok()
                    && std::fs::canonicalize(i).is_ok()
                {
                    bail!("cannot merge {} into itself", i.display());
                }
            }
            // Check every input before writing anything.
            let sources: Vec<Database> = inputs
                .iter()
                .map(Database::open_read_only)
                .collect::<graspswarm::Result<_>>()?;
            let mut db = Database::open(&out)?;
            let mut text = String::new();
            for (path, src) in inputs.iter().zip(&sources) {
                let s = db.merge_from(src)?;
                outln!(
                    text,
                    "{}: {} runs, {} grasps ({} new)",
                    path.display(),
                    s.runs,
                    s.grasps,
                    s.new_grasps
                );
            }
            outln!(text, "merged into {}", out.display());
            super::emit(&text)
        }
        DbCommand::Stats { file } => {
            let db = Database::open_read_only(&file)?;
            let s = db.stats()?;
            let mut out = String::new();
            let runs: Vec<String> = s.runs.iter().map(|(k, n)| format!("{n} {k}")).collect();
            outln!(
                out,
                "{}: runs: {}",
                file.display(),
                if runs.is_empty() {
                    "none".into()
                } else {
                    runs.join(", ")
                }
            );
            outln!(
                out,
                "{:<16} {:<24} {:>10} {:>10}",
                "hand",
                "object",
                "grasps",
                "feasible"
            );
            for (h, o, n, f) in &s.per_pair {
                outln!(out, "{h:<16} {o:<24} {n:>10} {f:>10}");
            }
            outln!(
                out,
                "{:<16} {:>10} {:>14} {:>14} {:>14}",
                "metric",
                "defined",
                "min",
                "max",
                "mean"
            );
            let f = |v: &Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.6}"));
            for m in &s.metrics {
                outln!(
                    out,
                    "{:<16} {:>10} {:>14} {:>14} {:>14}",
                    m.metric,
                    m.defined,
                    f(&m.min),
                    f(&m.max),
                    f(&m.mean)
                );
            }
            super::emit(&out)
        }
    }
}

/// The latest done run of a database, for a command given no run.
pub(crate) fn latest_run(db: &Database, file: &std::path::Path) -> Result<RunSummary> {
    db.latest_run()?
        .with_context(|| format!("{}: no done run", file.display()))
}

/// The best grasp of the latest done run, for a command given no grasp.
pub(crate) fn best_of_latest_run(db: &Database, file: &std::path::Path) -> Result<GraspRecord> {
    let run = latest_run(db, file)?;
    db.best_grasp_of_run(run.id)?.with_context(|| {
        format!(
            "{}: the latest run ({}) stored no grasp of its own; give a grasp id",
            file.display(),
            run.id
        )
    })
}
