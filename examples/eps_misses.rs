//! `cargo run --release --example eps_misses [MOTIONS] [SEED]`: how often the exact Ferrari-Canny
//! epsilon misses its global minimum. Two symmetric five-contact grasps with many close local
//! minima (and a four- and a six-contact one) are moved rigidly at random (default 1,500 motions each); epsilon is invariant, so
//! every value above the smallest found (by more than 1e-6 relative) is a miss.

#![allow(clippy::unwrap_used)]

use graspswarm::contact::{sphere_contacts, Contact};
use graspswarm::math::{rpy, Iso3};
use graspswarm::quality::epsilon::{epsilon, Norm};
use graspswarm::quality::GraspContext;

fn main() {
    let motions: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1500);
    let mut seed: u64 = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);
    let mut rnd = move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for norm in [Norm::L1, Norm::Linf] {
        for (k, tilt, mu) in [(5, 0.3, 0.5), (5, 0.1, 0.8), (4, 0.2, 0.6), (6, 0.25, 0.4)] {
            let cs = sphere_contacts(k, 0.03, tilt, mu);
            let t = std::time::Instant::now();
            let values: Vec<f64> = (0..motions)
                .map(|_| {
                    let iso = Iso3::from_parts(
                        nalgebra::Translation3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5),
                        rpy(6.0 * rnd() - 3.0, 3.0 * rnd() - 1.5, 6.0 * rnd() - 3.0),
                    );
                    let moved: Vec<Contact> = cs.iter().map(|c| c.moved(&iso)).collect();
                    let ctx = GraspContext::new(iso.translation.vector, 0.03);
                    epsilon(&moved, &ctx, norm).value
                })
                .collect();
            let us = t.elapsed().as_secs_f64() / motions as f64 * 1e6;
            let best = values.iter().copied().fold(f64::INFINITY, f64::min);
            let excess: Vec<f64> = values.iter().map(|v| (v - best) / best).collect();
            let misses = excess.iter().filter(|e| **e > 1e-6).count();
            let worst = excess.iter().copied().fold(0.0, f64::max);
            println!(
                "{norm:?} {k} contacts, tilt {tilt} mu {mu}: {misses}/{motions} motions miss the smallest ({:.2}%), worst {worst:.1e} above; {us:.0} us per evaluation",
                100.0 * misses as f64 / motions as f64
            );
        }
    }
}
