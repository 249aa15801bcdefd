//! `graspswarm quality ...`: metrics on contacts from outside the planner.

use anyhow::{bail, Result};
use clap::Args;
use graspswarm::quality::input::ContactsFile;
use graspswarm::quality::{metric_by_name, metric_names, TaskSet};
use serde_json::json;

#[derive(Args, Debug)]
pub struct QualityArgs {
    /// The contacts file (JSON; see the README).
    #[arg(long)]
    contacts: std::path::PathBuf,
    /// Metrics, comma-separated.
    #[arg(
        long,
        default_value = "stability,mngf,sigma-min,isotropy,force-closure"
    )]
    metrics: String,
    /// Task wrenches for mngf: gravity, gravity6 or ball:N.
    #[arg(long, default_value = "gravity6")]
    tasks: String,
    /// Output format.
    #[arg(long, default_value = "json", value_parser = ["json", "table"])]
    format: String,
}

pub fn run(args: QualityArgs) -> Result<()> {
    let Some(tasks) = TaskSet::parse(&args.tasks) else {
        bail!(
            "unknown task set '{}' (expected gravity, gravity6 or ball:N with {} <= N <= {})",
            args.tasks,
            TaskSet::MIN_BALL,
            TaskSet::MAX_BALL
        );
    };
    let metrics: Vec<&str> = args
        .metrics
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .collect();
    if metrics.is_empty() {
        bail!("--metrics lists no metric");
    }
    let mut evaluators = Vec::new();
    for m in &metrics {
        match metric_by_name(m) {
            Some(e) => evaluators.push(e),
            None => bail!(
                "unknown metric '{m}' (known: {})",
                metric_names().join(", ")
            ),
        }
    }
    let (contacts, ctx) = ContactsFile::load(&args.contacts)?.resolve_with(&tasks)?;
    let mut out = String::new();
    let mut rows = Vec::new();
    if args.format == "table" {
        outln!(out, "{:<14} {:>16}  status", "metric", "value");
    }
    for e in &evaluators {
        let v = e.evaluate(&contacts, &ctx);
        let status = v.status.name();
        if args.format == "table" {
            let val = v.value.map_or("-".to_string(), |x| format!("{x:.9}"));
            outln!(out, "{:<14} {:>16}  {}", e.name(), val, status);
        }
        rows.push(json!({"metric": e.name(), "value": v.value, "status": status}));
    }
    if args.format == "json" {
        outln!(out, "{}", serde_json::to_string_pretty(&rows)?);
    }
    super::emit(&out)
}
