//! `graspswarm bench ...`: the engine on the standard benchmark problems.

use anyhow::{bail, Context as _, Result};
use clap::Args;
use graspswarm::benchmarks::{by_name, Benchmark, NAMES};
use graspswarm::mopso::indicators::{hypervolume, igd};
use graspswarm::mopso::{run_named, Driver, RunResult, Termination, ALGORITHMS};
use serde_json::json;

#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Problem: zdt1, zdt2, zdt3, zdt4, zdt6, dtlz1 ... dtlz7, or `all`.
    #[arg(long, default_value = "zdt1")]
    problem: String,
    /// Algorithm: smpso, omopso, mopso or pso.
    #[arg(long, default_value = "smpso")]
    algorithm: String,
    /// Swarm size.
    #[arg(long, default_value_t = 100)]
    particles: usize,
    /// Archive capacity.
    #[arg(long, default_value_t = 100)]
    archive: usize,
    /// Evaluation budget.
    #[arg(long, default_value_t = 25_000)]
    evaluations: usize,
    /// First seed; run r uses seed + r.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Independent runs.
    #[arg(long, default_value_t = 5)]
    runs: usize,
    /// Evaluation threads.
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// Write the last run's final archive objectives as CSV (`f1,f2,...`).
    #[arg(long)]
    front_out: Option<std::path::PathBuf>,
    /// Output format.
    #[arg(long, default_value = "table", value_parser = ["table", "json"])]
    format: String,
}

fn run_one(alg: &str, args: &BenchArgs, b: &Benchmark, seed: u64) -> Result<RunResult> {
    let driver = Driver {
        threads: args.threads,
        ..Driver::new(Termination::evaluations(args.evaluations))
    };
    let (n, a) = (args.particles, args.archive);
    let r = match b {
        Benchmark::Zdt(p) => run_named(alg, n, a, &driver, p, seed, &mut []),
        Benchmark::Dtlz(p) => run_named(alg, n, a, &driver, p, seed, &mut []),
    };
    r.with_context(|| {
        format!(
            "unknown algorithm '{alg}' (known: {})",
            ALGORITHMS.join(", ")
        )
    })
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

pub fn run(args: BenchArgs) -> Result<()> {
    if args.particles == 0
        || args.runs == 0
        || args.evaluations == 0
        || args.archive == 0
        || args.threads == 0
    {
        bail!("--particles, --archive, --runs, --evaluations and --threads must be positive");
    }
    let problems: Vec<&str> = if args.problem == "all" {
        NAMES.to_vec()
    } else {
        vec![args.problem.as_str()]
    };
    let mut out = String::new();
    let mut rows = Vec::new();
    if args.format == "table" {
        outln!(
            out,
            "{:<7} {:<7} {:>4} {:>6} {:>9} {:>10} {:>10} {:>6}",
            "problem",
            "algo",
            "run",
            "seed",
            "evals",
            "wall_ms",
            "HV",
            "IGD"
        );
    }
    for name in problems {
        let b = by_name(name).with_context(|| {
            format!(
                "unknown problem '{name}' (known: {}, all)",
                NAMES.join(", ")
            )
        })?;
        let front = b.front();
        let reference = vec![1.1; b.num_objectives()];
        let (mut hvs, mut igds, mut times) = (vec![], vec![], vec![]);
        let mut last = None;
        for r in 0..args.runs {
            let seed = args.seed + r as u64;
            let res = run_one(&args.algorithm, &args, &b, seed)?;
            let f: Vec<Vec<f64>> = res.archive.iter().map(|s| s.f.clone()).collect();
            let hv = hypervolume(&f, &reference);
            let ig = igd(&f, &front);
            if args.format == "table" {
                outln!(
                    out,
                    "{:<7} {:<7} {:>4} {:>6} {:>9} {:>10.2} {:>10.6} {:>10.6}",
                    name,
                    args.algorithm,
                    r,
                    seed,
                    res.progress.evaluations,
                    res.seconds * 1e3,
                    hv,
                    ig
                );
            }
            rows.push(json!({"problem": name, "algorithm": args.algorithm, "run": r, "seed": seed,
                "evaluations": res.progress.evaluations, "wall_ms": res.seconds * 1e3, "hv": hv, "igd": ig,
                "archive_size": res.archive.len()}));
            hvs.push(hv);
            igds.push(ig);
            times.push(res.seconds * 1e3);
            last = Some(f);
        }
        let (mh, mi, mt) = (median(&mut hvs), median(&mut igds), median(&mut times));
        if args.format == "table" {
            outln!(
                out,
                "{:<7} {:<7} {:>4} {:>6} {:>9} {:>10.2} {:>10.6} {:>10.6}",
                name,
                args.algorithm,
                "med",
                "",
                args.evaluations,
                mt,
                mh,
                mi
            );
        }
        rows.push(json!({"problem": name, "algorithm": args.algorithm, "run": "median", "wall_ms": mt, "hv": mh, "igd": mi}));
        if let (Some(path), Some(f)) = (&args.front_out, last) {
            let m = b.num_objectives();
            let mut csv = (1..=m)
                .map(|k| format!("f{k}"))
                .collect::<Vec<_>>()
                .join(",");
            csv.push('\n');
            for p in f {
                csv.push_str(
                    &p.iter()
                        .map(|v| format!("{v:.17e}"))
                        .collect::<Vec<_>>()
                        .join(","),
                );
                csv.push('\n');
            }
            std::fs::write(path, csv)
                .with_context(|| format!("cannot write {}", path.display()))?;
        }
    }
    if args.format == "json" {
        outln!(out, "{}", serde_json::to_string_pretty(&rows)?);
    }
    super::emit(&out)
}
