//! Reproduce Walha, Bezine and Alimi (ICINCO 2012) and its MOPSO extension:
//! `cargo run --release --example walha2012 [OUT.md]`.
//!
//! 1. The paper's experiments: the human hand on the sphere (diameter 5 cm), the cube (7 cm)
//!    and the barrel, `pso` with 100 particles and 50 iterations, fitness = stability index,
//!    `paper` contact mode, fixed wrist: the best fitness at iterations 5, 20, 35 and 50, the
//!    fingers in contact at the end, and the wall time (median of 5 seeds, one thread).
//! 2. The extension: `close` mode and `smpso` on (stability, mngf), its Pareto front's
//!    hypervolume (reference point stability 1, mngf 10 m|g|) against the single-objective result
//!    and against random search with the same number of evaluations.
//!
//! Writes a Markdown table to OUT.md (default `papers/walha2012/results.md`).

#![allow(clippy::unwrap_used, clippy::expect_used)]

use graspswarm::grasp::{ContactMode, GraspProblem, GraspSettings};
use graspswarm::hand::human::human_hand;
use graspswarm::mopso::indicators::hypervolume;
use graspswarm::mopso::{
    pareto, Dominance, Driver, Problem, Pso, Smpso, Swarm, SwarmRng, Termination,
};
use graspswarm::object::Object;
use rand::SeedableRng;
use std::fmt::Write;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

fn problem(object: &str, mode: ContactMode, objectives: &[&str]) -> GraspProblem {
    // The paper's setup approaches from straight above; the extension uses `plan`'s default
    // (45 degrees from above, where the cube has feasible grasps; straight down the barrel).
    let object = Object::builtin(object).unwrap();
    let defaults = GraspSettings::for_object(&object);
    let wrist = if mode == ContactMode::Paper {
        graspswarm::grasp::WristMode::Fixed {
            approach: graspswarm::math::UnitVec3::new_normalize(-graspswarm::math::Vec3::z()),
        }
    } else {
        defaults.wrist
    };
    let settings = GraspSettings {
        contacts: mode,
        wrist,
        objectives: objectives.iter().map(|s| s.parse().unwrap()).collect(),
        ..defaults
    };
    GraspProblem::new(human_hand(), object, settings).unwrap()
}

/// Hypervolume against stability 1 and mngf 10 m|g| (the `plan` command's default reference),
/// counting only points that dominate the reference.
fn front_hv(points: &[Vec<f64>], weight: f64) -> f64 {
    let r = [1.0, 10.0 * weight];
    let inside: Vec<Vec<f64>> = points
        .iter()
        .filter(|p| p[0] < r[0] && p[1] < r[1])
        .cloned()
        .collect();
    hypervolume(&inside, &r)
}

fn main() {
    let out_path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "papers/walha2012/results.md".into());
    let mut md = String::new();
    writeln!(md, "# Measured results\n\nProduced by `cargo run --release --example walha2012` (graspswarm {}).\n", env!("CARGO_PKG_VERSION")).unwrap();
    writeln!(md, "## The paper's experiments (pso, 100 particles x 50 iterations, stability, paper mode, fixed wrist)\n").unwrap();
    writeln!(md, "Median over seeds 1-5; one thread.\n").unwrap();
    writeln!(
        md,
        "| object | best at it. 5 | 20 | 35 | 50 | fingers in contact (seed 1) | wall ms |"
    )
    .unwrap();
    writeln!(md, "|---|---|---|---|---|---|---|").unwrap();
    for object in ["sphere", "cube", "barrel"] {
        let p = problem(object, ContactMode::Paper, &["stability"]);
        let mut at = vec![vec![]; 4];
        let mut ms = vec![];
        let mut fingers = String::new();
        for seed in 1..=5 {
            let t = std::time::Instant::now();
            let (_, r) =
                Driver::new(Termination::iterations(50)).run(&Pso::default(), &p, seed, &mut []);
            ms.push(t.elapsed().as_secs_f64() * 1e3);
            for (k, it) in [5usize, 20, 35, 50].iter().enumerate() {
                let h = r.history.iter().find(|h| h.iteration == *it).unwrap();
                at[k].push(h.best[0]);
            }
            if seed == 1 {
                let mut ws = p.new_workspace();
                let g = p.grasp(&r.archive[0].x, &mut ws);
                let names: Vec<&str> = g
                    .contacts
                    .iter()
                    .map(|c| p.hand().fingers()[c.finger].name.as_str())
                    .collect();
                fingers = format!("{} ({})", names.len(), names.join(", "));
            }
        }
        let v: Vec<String> = at
            .into_iter()
            // "-": no feasible grasp (3 fingertip contacts, no penetration) yet in most runs.
            .map(|x| {
                let m = median(x);
                if m.is_finite() {
                    format!("{m:.4}")
                } else {
                    "-".into()
                }
            })
            .collect();
        writeln!(
            md,
            "| {object} | {} | {} | {} | {} | {fingers} | {:.1} |",
            v[0],
            v[1],
            v[2],
            v[3],
            median(ms)
        )
        .unwrap();
    }
    writeln!(
        md,
        "\n## The extension: smpso on (stability, mngf), close mode, 100 x 50\n"
    )
    .unwrap();
    writeln!(md, "Hypervolume with reference point (stability 1, mngf 10 m|g|, ten times the object's weight) over the feasible archive; seed 1, two threads. The single-objective row is pso on stability (close mode), scored on both objectives; random search evaluates as many pre-shapes as smpso does, the swarm's starting guess (the open hand) and then uniform ones.\n").unwrap();
    writeln!(md, "| object | smpso front size | smpso HV | pso (stability only) HV | random search HV | smpso wall s |").unwrap();
    writeln!(md, "|---|---|---|---|---|---|").unwrap();
    for object in ["sphere", "cube", "barrel"] {
        let p = problem(object, ContactMode::Close, &["stability", "mngf"]);
        let weight = p.context().mass * p.context().gravity.norm();
        let driver = Driver {
            threads: 2,
            ..Driver::new(Termination::iterations(50))
        };
        let t = std::time::Instant::now();
        let (_, r) = driver.run(&Smpso::default(), &p, 1, &mut []);
        let secs = t.elapsed().as_secs_f64();
        let feasible: Vec<Vec<f64>> = r
            .archive
            .iter()
            .filter(|s| s.is_feasible())
            .map(|s| s.f.clone())
            .collect();
        // Single objective: pso on stability, then its best grasp scored on both objectives.
        let p1 = problem(object, ContactMode::Close, &["stability"]);
        let (_, r1) = driver.run(&Pso::default(), &p1, 1, &mut []);
        let mut f = vec![0.0; 2];
        let mut ws = p.new_workspace();
        let cv = p.evaluate(&r1.archive[0].x, &mut f, &mut ws);
        let single = if cv <= 0.0 {
            front_hv(&[f.clone()], weight)
        } else {
            0.0
        };
        // Random search with the same evaluations: a swarm's uniform start, the problem's
        // starting guesses (the open hand) first, as large as smpso's evaluations.
        let mut rng = SwarmRng::seed_from_u64(1);
        let mut nd: Vec<Vec<f64>> = Vec::new();
        let samples = Swarm::random(&p, r.progress.evaluations, &mut rng);
        for x in samples.x.chunks(samples.n) {
            let cv = p.evaluate(x, &mut f, &mut ws);
            if cv > 0.0
                || nd
                    .iter()
                    .any(|q| pareto(q, &f) == Dominance::First || *q == f)
            {
                continue;
            }
            nd.retain(|q| pareto(&f, q) != Dominance::First);
            nd.push(f.clone());
        }
        writeln!(
            md,
            "| {object} | {} | {:.4} | {:.4} | {:.4} | {:.2} |",
            feasible.len(),
            front_hv(&feasible, weight),
            single,
            front_hv(&nd, weight),
            secs
        )
        .unwrap();
    }
    std::fs::write(&out_path, &md).unwrap();
    print!("{md}");
}
