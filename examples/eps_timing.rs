//! `cargo run --release --example eps_timing`: the exact Ferrari-Canny epsilon (L1 and Linf)
//! on five contacts spread over a sphere, with its time per evaluation (target 200 us). With
//! `--features qhull` it also times GraspIt's linearised-cone epsilon through Qhull on the same
//! contacts (8 and 32 edges per cone): the computation the usual tools make instead.

#![allow(clippy::unwrap_used)]

use graspswarm::math::Vec3;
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
        let mut r = (0.0, [0.0; 6]);
        for _ in 0..n {
            r = epsilon(&cs, &ctx, norm);
        }
        let us = t.elapsed().as_secs_f64() / n as f64 * 1e6;
        let ray = ray_length(&cs, &ctx, &r.1, norm).unwrap();
        println!("epsilon {norm:?}: {:.9} (ray along the minimiser {:.9}), {us:.0} us per evaluation (target 200 us)", r.0, ray);
    }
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
