//! `cargo run --release --example eps_timing`: the exact Ferrari-Canny epsilon (L1 and Linf)
//! on five contacts spread over a sphere, with its time per evaluation (target 200 us for L1),
//! then L1's mean time over 100 random rigid motions of that grasp (the same value). With
//! `--features qhull` it also times GraspIt's linearised-cone epsilon through Qhull on the same
//! contacts (8 and 32 edges per cone): the computation the usual tools make instead.

#![allow(clippy::unwrap_used)]

use graspswarm::math::{rpy, Iso3, Vec3};
use graspswarm::quality::epsilon::{epsilon, ray_length, Norm};
use graspswarm::quality::GraspContext;

fn main() {
    let cs = graspswarm::contact::sphere_contacts(5, 0.03, 0.3, 0.5);
    let ctx = GraspContext::new(Vec3::zeros(), 0.03);
    // The first evaluation builds the sampled direction set, once per process.
    let t = std::time::Instant::now();
    epsilon(&cs, &ctx, Norm::L1);
    println!(
        "first evaluation (building the direction set): {:.1} ms",
        t.elapsed().as_secs_f64() * 1e3
    );
    for norm in [Norm::L1, Norm::Linf] {
        let t = std::time::Instant::now();
        let n = 20;
        let mut r = epsilon(&cs, &ctx, norm);
        for _ in 1..n {
            r = epsilon(&cs, &ctx, norm);
        }
        let us = t.elapsed().as_secs_f64() / n as f64 * 1e6;
        let ray = ray_length(&cs, &ctx, &r.direction, norm).unwrap();
        let target = if norm == Norm::L1 {
            " (target 200 us)"
        } else {
            ""
        };
        println!("epsilon {norm:?}: {:.9} (ray along the minimiser {:.9}), {us:.0} us per evaluation{target}", r.value, ray);
    }
    // The same grasp moved rigidly (epsilon is invariant): the sampled directions are fixed in
    // the world, so the search's path, and its time, depend on the pose.
    let mut seed: u64 = 5;
    let mut rnd = move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let moved: Vec<_> = (0..100)
        .map(|_| {
            let iso = Iso3::from_parts(
                nalgebra::Translation3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5),
                rpy(6.0 * rnd() - 3.0, 3.0 * rnd() - 1.5, 6.0 * rnd() - 3.0),
            );
            let ctx = GraspContext::new(iso.translation.vector, 0.03);
            (cs.iter().map(|c| c.moved(&iso)).collect::<Vec<_>>(), ctx)
        })
        .collect();
    let t = std::time::Instant::now();
    let worst = moved
        .iter()
        .map(|(m, ctx)| epsilon(m, ctx, Norm::L1).value)
        .fold(0.0, f64::max);
    println!(
        "epsilon L1 of the same grasp under 100 random rigid motions: at most {worst:.9}, {:.0} us per evaluation on average",
        t.elapsed().as_secs_f64() / moved.len() as f64 * 1e6
    );
    #[cfg(feature = "qhull")]
    for edges in [8, 32] {
        use graspswarm::quality::linearized::epsilon_linearized;
        let t = std::time::Instant::now();
        let n = 20;
        let mut e = None;
        for _ in 0..n {
            e = epsilon_linearized(&cs, &ctx, edges);
        }
        let us = t.elapsed().as_secs_f64() / n as f64 * 1e6;
        println!(
            "epsilon L1 linearised, {edges} edges per cone (Qhull, as GraspIt): {:.9}, {us:.0} us per evaluation",
            e.unwrap_or(f64::NAN)
        );
    }
}
