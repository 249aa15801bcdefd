//! `cargo run --release --example paper_pso`: the paper's sphere experiment (Walha et al.
//! 2012: pso, 100 particles x 50 iterations, fitness = stability index, `paper` contact mode,
//! fixed wrist approaching from above) on one thread, its median wall time over 21 runs
//! (target 5 ms, 200 times the paper's "under one second") and the best fitness found.

#![allow(clippy::unwrap_used)]

use graspswarm::grasp::{ContactMode, GraspProblem, GraspSettings, WristMode};
use graspswarm::hand::human::human_hand;
use graspswarm::math::{UnitVec3, Vec3};
use graspswarm::mopso::{Driver, Pso, Termination};
use graspswarm::object::Object;

fn main() {
    let settings = GraspSettings {
        contacts: ContactMode::Paper,
        wrist: WristMode::Fixed {
            approach: UnitVec3::new_normalize(-Vec3::z()),
        },
        objectives: vec![graspswarm::quality::Metric::Stability],
        ..Default::default()
    };
    let object = std::env::args().nth(1).unwrap_or_else(|| "sphere".into());
    let runs: usize = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(21);
    let p = GraspProblem::new(human_hand(), Object::builtin(&object).unwrap(), settings).unwrap();
    let driver = Driver::new(Termination::iterations(50));
    let mut ms = Vec::new();
    let mut best = Vec::new();
    for seed in 1..=runs as u64 {
        let t = std::time::Instant::now();
        let (_, r) = driver.run(&Pso::default(), &p, seed, &mut []);
        ms.push(t.elapsed().as_secs_f64() * 1e3);
        best.push(if r.archive[0].is_feasible() {
            r.archive[0].f[0]
        } else {
            f64::NAN
        });
    }
    let mut sorted = ms.clone();
    sorted.sort_by(|a, b| a.total_cmp(b));
    let feasible = best.iter().filter(|b| b.is_finite()).count();
    println!(
        "paper pso on the {object}: median {:.2} ms per run over {runs} seeds (min {:.2}, max {:.2}; target 5 ms), {feasible}/{runs} runs end feasible, best fitness seed 1: {:.4}",
        sorted[runs / 2],
        sorted[0],
        sorted[runs - 1],
        best[0]
    );
}
