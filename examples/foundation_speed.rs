//! Prints the foundation's speed numbers against their targets:
//! `cargo run --release --example foundation_speed`.
//!
//! FK of the human hand (15 DOF + wrist), fingertip detection against the sphere and a
//! 2,000-triangle mesh, and closing five fingers onto the sphere. Each figure is the median
//! of 15 batches. Also a smoke test: it checks that the grasp it times is a real one.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use graspswarm::contact::{
    detect_fingertips_into, CloseOutcome, Closer, ClosingOptions, ContactOptions, ContactReport,
};
use graspswarm::hand::human::human_hand;
use graspswarm::math::{rpy, Iso3};
use graspswarm::object::Object;
use nalgebra as na;
use std::time::Instant;

fn median_ns(mut f: impl FnMut(), iters: usize) -> f64 {
    let mut v: Vec<f64> = (0..15)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..iters {
                f();
            }
            t.elapsed().as_secs_f64() * 1e9 / iters as f64
        })
        .collect();
    v.sort_by(|a, b| a.total_cmp(b));
    v[7]
}

fn row(name: &str, ns: f64, target_ns: f64) {
    let verdict = if ns <= target_ns { "ok" } else { "OVER" };
    println!(
        "{name:<48} {:>10.3} us   target <= {:>6.1} us   {verdict}",
        ns / 1e3,
        target_ns / 1e3
    );
}

fn main() {
    let hand = human_hand();
    let mut frames = hand.new_frames();
    let dofs: Vec<f64> = hand
        .dofs()
        .iter()
        .map(|d| 0.4 * d.min + 0.6 * d.max)
        .collect();
    let wrist = Iso3::from_parts(na::Translation3::new(0.1, -0.2, 0.3), rpy(0.3, -0.4, 1.2));
    let fk = median_ns(
        || {
            hand.forward_into(std::hint::black_box(&dofs), &wrist, &mut frames)
                .unwrap()
        },
        20_000,
    );

    // Where closing the open hand touches the sphere with four fingertips (with Table 2's
    // limits no placement gives five: tests/closing.rs).
    let at = Iso3::translation(0.075, 0.01, 0.08);
    let sphere = Object::builtin("sphere").unwrap().with_pose(at);
    let apple = Object::from_mesh_file(
        concat!(env!("CARGO_MANIFEST_DIR"), "/assets/objects/013_apple.stl"),
        1.0,
    )
    .unwrap()
    .with_pose(at);
    let mut closer = Closer::new(&hand);
    let opts = ClosingOptions::default();
    let mut out = [CloseOutcome::Fixed; 5];
    let zero = hand.zero_pose().dofs;
    let mut d = zero.clone();
    closer
        .close_all(
            &hand,
            &mut d,
            &Iso3::identity(),
            &sphere,
            &opts,
            &mut frames,
            &mut out,
        )
        .unwrap();
    assert!(
        out.iter().filter(|o| o.is_fingertip()).count() >= 4,
        "the timed grasp touches with four fingertips: {out:?}"
    );
    let copts = ContactOptions::default();
    let mut report = ContactReport::default();
    let tips_sphere = median_ns(
        || detect_fingertips_into(&hand, &frames, &sphere, &copts, &mut report),
        20_000,
    );
    assert!(report.contacts.len() >= 4);
    let tips_mesh = median_ns(
        || detect_fingertips_into(&hand, &frames, &apple, &copts, &mut report),
        2_000,
    );
    let mut close_onto = |obj: &Object| {
        d.copy_from_slice(&zero);
        closer
            .close_all(
                &hand,
                &mut d,
                &Iso3::identity(),
                obj,
                &opts,
                &mut frames,
                &mut out,
            )
            .unwrap();
    };
    let close = median_ns(|| close_onto(&sphere), 500);
    // The same closing onto the apple mesh (its distance grid is made by the first batch,
    // which the median leaves out).
    let close_mesh = median_ns(|| close_onto(&apple), 50);
    println!("graspswarm foundation speed (median of 15 batches, one thread)");
    row("FK, human hand (15 DOF + 6 wrist DOF)", fk, 1_000.0);
    row(
        "fingertip contacts, 5 fingers vs sphere",
        tips_sphere,
        1_000.0,
    );
    row(
        "fingertip contacts, 5 fingers vs 2,000-tri mesh",
        tips_mesh,
        10_000.0,
    );
    row(
        "close 5 fingers onto the sphere (first touch)",
        close,
        20_000.0,
    );
    println!(
        "{:<48} {:>10.3} us   (no target)",
        "close 5 fingers onto the 2,000-tri mesh",
        close_mesh / 1e3
    );
}
