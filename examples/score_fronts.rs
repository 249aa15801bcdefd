//! Score fronts written by another tool (for example `benches/jmetalpy_smpso.py`) with the same
//! indicators and reference fronts as `graspswarm bench`, beside graspswarm's own SMPSO on the
//! same problems and seeds:
//!
//! `cargo run --release --example score_fronts -- DIR [RUNS]`
//!
//! `DIR` holds `<problem>_<seed>.csv` files (header `f1,f2,...`, optionally followed by the
//! decision variables `x1,x2,...`) and optionally `times.csv` (`problem,seed,wall_s`). HV uses
//! the reference point 1.1 in every objective on the raw objectives (as pymoo); IGD the
//! analytic front. Per-run values go to `DIR/scores.csv`.
//!
//! Where the decision variables are given, the other tool's points are scored on their
//! objectives as graspswarm's problem definitions compute them, so both tools are judged on the
//! same functions; the objectives the tool reported are scored too (`hv_reported`). The two
//! differ where a tool evaluates a problem differently in floating point: jMetalPy's ZDT6
//! computes `g` from `sum(x) - x1`, which rounds a tail sum below about `1e-17 x1` to exactly
//! zero and so reports such points exactly on the Pareto front.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::float_cmp)]

use graspswarm::benchmarks::{by_name, Benchmark, NAMES};
use graspswarm::mopso::indicators::{hypervolume, igd};
use graspswarm::mopso::{Driver, Problem, Smpso, Termination};

fn median(v: Vec<f64>) -> f64 {
    graspswarm::math::stats::median(&v)
}

use graspswarm::math::stats::mann_whitney;

/// `better`, `worse` (the medians differ that way with p < 0.05) or `same`.
fn verdict(ours: &[f64], theirs: &[f64], higher_is_better: bool) -> (f64, &'static str) {
    let p = mann_whitney(ours, theirs);
    let (mo, mt) = (median(ours.to_vec()), median(theirs.to_vec()));
    let ours_ahead = if higher_is_better { mo > mt } else { mo < mt };
    let word = if p.is_nan() || p >= 0.05 || mo == mt {
        "same"
    } else if ours_ahead {
        "better"
    } else {
        "worse"
    };
    (p, word)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let dir = std::path::PathBuf::from(args.get(1).expect("usage: score_fronts DIR [RUNS]"));
    let runs: u64 = args.get(2).map_or(5, |s| s.parse().unwrap());
    let times = std::fs::read_to_string(dir.join("times.csv")).unwrap_or_default();
    let mut scores =
        String::from("problem,seed,hv_ours,hv_theirs,igd_ours,igd_theirs,hv_reported\n");
    println!(
        "{:<7} {:>10} {:>10} {:>10} {:>7} {:>6}  {:>9} {:>9} {:>7} {:>6}  {:>8} {:>9}",
        "problem",
        "HV ours",
        "HV theirs",
        "reported",
        "p",
        "HV",
        "IGD ours",
        "IGD thrs",
        "p",
        "IGD",
        "ms ours",
        "ms theirs"
    );
    for name in NAMES {
        let b = by_name(name).unwrap();
        let front = b.front();
        let r = vec![1.1; b.num_objectives()];
        let (mut hv_t, mut igd_t, mut hv_o, mut igd_o, mut ms_o, mut ms_t) =
            (vec![], vec![], vec![], vec![], vec![], vec![]);
        let mut hv_rep = vec![];
        for seed in 1..=runs {
            let path = dir.join(format!("{name}_{seed}.csv"));
            let Ok(text) = std::fs::read_to_string(&path) else {
                continue;
            };
            let header: Vec<&str> = text.lines().next().unwrap_or("").split(',').collect();
            let m = header.iter().filter(|h| h.starts_with('f')).count();
            let has_x = header.iter().any(|h| h.starts_with('x'));
            let rows: Vec<Vec<f64>> = text
                .lines()
                .skip(1)
                .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
                .collect();
            let reported: Vec<Vec<f64>> = rows.iter().map(|row| row[..m].to_vec()).collect();
            let pts: Vec<Vec<f64>> = if has_x {
                rows.iter()
                    .map(|row| {
                        let mut f = vec![0.0; m];
                        match &b {
                            Benchmark::Zdt(p) => {
                                p.evaluate(&row[m..], &mut f, &mut p.new_workspace())
                            }
                            Benchmark::Dtlz(p) => {
                                p.evaluate(&row[m..], &mut f, &mut p.new_workspace())
                            }
                        };
                        f
                    })
                    .collect()
            } else {
                reported.clone()
            };
            hv_t.push(hypervolume(&pts, &r));
            hv_rep.push(hypervolume(&reported, &r));
            igd_t.push(igd(&pts, &front));
            for line in times.lines().skip(1) {
                let c: Vec<&str> = line.split(',').collect();
                if c.len() == 3 && c[0] == name && c[1] == seed.to_string() {
                    ms_t.push(c[2].parse::<f64>().unwrap() * 1e3);
                }
            }
            let d = Driver::new(Termination::evaluations(25_000));
            let res = match &b {
                Benchmark::Zdt(p) => d.run(&Smpso::default(), p, seed, &mut []).1,
                Benchmark::Dtlz(p) => d.run(&Smpso::default(), p, seed, &mut []).1,
            };
            let f: Vec<Vec<f64>> = res.archive.iter().map(|s| s.f.clone()).collect();
            hv_o.push(hypervolume(&f, &r));
            igd_o.push(igd(&f, &front));
            let last = |v: &Vec<f64>| v[v.len() - 1];
            scores.push_str(&format!(
                "{name},{seed},{},{},{},{},{}\n",
                last(&hv_o),
                last(&hv_t),
                last(&igd_o),
                last(&igd_t),
                last(&hv_rep)
            ));
            ms_o.push(res.seconds * 1e3);
        }
        if hv_t.is_empty() {
            continue;
        }
        let (ph, vh) = verdict(&hv_o, &hv_t, true);
        let (pi, vi) = verdict(&igd_o, &igd_t, false);
        println!(
            "{:<7} {:>10.6} {:>10.6} {:>10.6} {:>7.3} {:>6}  {:>9.6} {:>9.6} {:>7.3} {:>6}  {:>8.1} {:>9.1}",
            name,
            median(hv_o),
            median(hv_t),
            median(hv_rep),
            ph,
            vh,
            median(igd_o),
            median(igd_t),
            pi,
            vi,
            median(ms_o),
            median(ms_t),
        );
    }
    std::fs::write(dir.join("scores.csv"), scores).unwrap();
    println!("per-run values: {}", dir.join("scores.csv").display());
}
