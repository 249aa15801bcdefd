//! Reproduce Walha, Bezine and Alimi (ICINCO 2012) and its MOPSO extension:
//! `cargo run --release --example walha2012 [OUT.md]`.
//!
//! 1. The paper's experiments: the human hand on the sphere (diameter 5 cm), the cube (7 cm)
//!    and the barrel, `pso` with 100 particles and 50 iterations, fitness = stability index,
//!    `paper` contact mode, fixed wrist, under the paper's feasibility rule and the project's
//!    strict one: the best fitness at iterations 5, 20, 35 and 50 (median and quartiles over
//!    21 seeds), the fingertips in contact at the end, the wall time (one thread), and a
//!    Mann-Whitney test of the two rules with Holm's correction.
//! 2. The extension: `close` mode and `smpso` on (stability, mngf), its Pareto front's
//!    hypervolume (reference point stability 1, mngf 10 m|g|) against the single-objective result
//!    and against random search with the same number of evaluations.
//!
//! Writes a Markdown table to OUT.md (default `papers/walha2012/results.md`).

#![allow(clippy::unwrap_used, clippy::expect_used)]

use graspswarm::grasp::{ContactMode, Feasibility, GraspProblem, GraspSettings, PAD_FACING};
use graspswarm::hand::human::human_hand;
use graspswarm::mopso::indicators::hypervolume;
use graspswarm::mopso::{
    pareto, Dominance, Driver, Problem, Pso, Smpso, Swarm, SwarmRng, Termination,
};
use graspswarm::object::Object;
use rand::SeedableRng;
use std::fmt::Write;

use graspswarm::math::stats::{holm, mann_whitney, median, quartiles};

/// Seeds per cell.
const SEEDS: u64 = 21;

/// `median [q1, q3]` of the finite values, with how many there are when some are not.
fn summary(v: &[f64]) -> String {
    let finite: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if finite.len() * 2 <= v.len() {
        return format!("- ({}/{})", finite.len(), v.len());
    }
    // Over every run, an infeasible one counting as the worst.
    let m = median(v);
    let (q1, q3) = quartiles(v);
    let q3 = if q3.is_finite() {
        format!("{q3:.4}")
    } else {
        "-".into()
    };
    format!("{m:.4} [{q1:.4}, {q3}]")
}

fn problem(
    object: &str,
    mode: ContactMode,
    feasibility: Feasibility,
    objectives: &[&str],
) -> GraspProblem {
    problem_with(object, mode, (feasibility, Some(PAD_FACING)), objectives)
}

fn problem_with(
    object: &str,
    mode: ContactMode,
    (feasibility, pad_facing): (Feasibility, Option<f64>),
    objectives: &[&str],
) -> GraspProblem {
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
        feasibility,
        pad_facing,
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
    writeln!(md, "## The paper's experiments (pso, 100 particles x 50 iterations, stability, paper contacts, fixed wrist)\n").unwrap();
    writeln!(md, "Seeds 1-{SEEDS} per row, one thread. The best stability (lower is better) at iterations 5, 20, 35 and 50: median [first quartile, third quartile] over every run, a run without a feasible grasp yet counting as the worst (`-`: most runs have none; in brackets, how many have one). `paper`: the planner as the paper states it (the fingertips in contact make the polygon, a finger that enters the object is regenerated, other links may touch); `strict`: the project's rule (no link but a fingertip touches). Fingertips: the median count in contact at the end, over the feasible runs.\n").unwrap();
    writeln!(
        md,
        "| object | rule | feasible at 50 | best at it. 5 | 20 | 35 | 50 | fingertips | fingers (seed 1) | ms per run |"
    )
    .unwrap();
    writeln!(md, "|---|---|---|---|---|---|---|---|---|---|").unwrap();
    // The final best of each run, per object and rule, for the tests below.
    let mut finals: Vec<(&str, Vec<f64>, Vec<f64>)> = Vec::new();
    for object in ["sphere", "cube", "barrel"] {
        let mut by_rule = Vec::new();
        for (rule, feasibility) in [
            ("paper", Feasibility::Paper),
            ("strict", Feasibility::Strict),
        ] {
            let p = problem(object, ContactMode::Paper, feasibility, &["stability"]);
            let mut at = vec![vec![]; 4];
            let (mut ms, mut tips) = (vec![], vec![]);
            let mut fingers = String::from("-");
            for seed in 1..=SEEDS {
                let t = std::time::Instant::now();
                let (_, r) = Driver::new(Termination::iterations(50)).run(
                    &Pso::default(),
                    &p,
                    seed,
                    &mut [],
                );
                ms.push(t.elapsed().as_secs_f64() * 1e3);
                for (k, it) in [5usize, 20, 35, 50].iter().enumerate() {
                    let h = r.history.iter().find(|h| h.iteration == *it).unwrap();
                    let v = h.best[0];
                    at[k].push(if v.is_finite() { v } else { f64::INFINITY });
                }
                let mut ws = p.new_workspace();
                let g = p.grasp(&r.archive[0].x, &mut ws);
                if g.violation <= 0.0 {
                    tips.push(g.contacts.len() as f64);
                }
                if seed == 1 && g.violation <= 0.0 {
                    let names: Vec<&str> = (g.contacts.iter())
                        .map(|c| p.hand().fingers()[c.finger].name.as_str())
                        .collect();
                    fingers = format!("{} ({})", names.len(), names.join(", "));
                }
            }
            let feasible = at[3].iter().filter(|v| v.is_finite()).count();
            writeln!(
                md,
                "| {object} | {rule} | {feasible}/{SEEDS} | {} | {} | {} | {} | {} | {fingers} | {:.1} |",
                summary(&at[0]),
                summary(&at[1]),
                summary(&at[2]),
                summary(&at[3]),
                if tips.is_empty() { "-".into() } else { format!("{}", median(&tips)) },
                median(&ms)
            )
            .unwrap();
            by_rule.push(at[3].clone());
        }
        finals.push((object, by_rule[0].clone(), by_rule[1].clone()));
    }
    writeln!(md, "\nThe two rules' final best stability, per object: two-sided Mann-Whitney U test over the {SEEDS} seeds (a run without a feasible grasp ranks last), Holm's correction over the three objects.\n").unwrap();
    writeln!(
        md,
        "| object | median paper | median strict | p | p (Holm) |"
    )
    .unwrap();
    writeln!(md, "|---|---|---|---|---|").unwrap();
    let ps: Vec<f64> = finals.iter().map(|(_, a, b)| mann_whitney(a, b)).collect();
    let adjusted = holm(&ps);
    for ((object, a, b), (p, q)) in finals.iter().zip(ps.iter().zip(&adjusted)) {
        let m = |v: &[f64]| {
            let m = median(v);
            if m.is_finite() {
                format!("{m:.4}")
            } else {
                "-".into()
            }
        };
        writeln!(md, "| {object} | {} | {} | {p:.3} | {q:.3} |", m(a), m(b)).unwrap();
    }
    writeln!(md, "\nThe paper's rule with a fingertip touching on any side (no pad check): the runs that end with a grasp, and of the fingertip contacts of the {SEEDS} final grasps, how many lie more than 90 and more than 120 degrees from the pad's normal (the angle between it and the direction into the surface).\n").unwrap();
    writeln!(
        md,
        "| object | feasible at 50 | contacts | beyond 90 deg | beyond 120 deg |"
    )
    .unwrap();
    writeln!(md, "|---|---|---|---|---|").unwrap();
    for object in ["sphere", "cube", "barrel"] {
        let p = problem_with(
            object,
            ContactMode::Paper,
            (Feasibility::Paper, None),
            &["stability"],
        );
        let (mut feasible, mut angles) = (0, Vec::new());
        for seed in 1..=SEEDS {
            let (_, r) =
                Driver::new(Termination::iterations(50)).run(&Pso::default(), &p, seed, &mut []);
            let mut ws = p.new_workspace();
            let g = p.grasp(&r.archive[0].x, &mut ws);
            feasible += usize::from(g.violation <= 0.0);
            let pose = graspswarm::hand::HandPose {
                dofs: g.dofs.clone(),
                wrist: g.wrist,
            };
            let frames = p.hand().forward(&pose).unwrap();
            for c in &g.contacts {
                let pad = frames.fingertips()[c.finger].normal;
                angles.push(pad.dot(&c.normal).clamp(-1.0, 1.0).acos().to_degrees());
            }
        }
        let beyond = |a: f64| angles.iter().filter(|x| **x > a).count();
        writeln!(
            md,
            "| {object} | {feasible}/{SEEDS} | {} | {} | {} |",
            angles.len(),
            beyond(90.0),
            beyond(120.0)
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
        let p = problem(
            object,
            ContactMode::Close,
            Feasibility::Strict,
            &["stability", "mngf"],
        );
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
        let p1 = problem(
            object,
            ContactMode::Close,
            Feasibility::Strict,
            &["stability"],
        );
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
