//! Criterion benches for the foundation's speed targets (issue: Foundation):
//! FK of the whole human hand <= 1 us; fingertip detection against the sphere <= 1 us and a
//! 2,000-triangle mesh <= 10 us; closing five fingers onto the sphere <= 20 us.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use criterion::{criterion_group, criterion_main, Criterion};
use graspswarm::contact::{
    detect_contacts_into, detect_fingertips_into, CloseOutcome, Closer, ClosingOptions,
    ContactOptions, ContactReport,
};
use graspswarm::hand::human::human_hand;
use graspswarm::math::{rpy, Iso3};
use graspswarm::object::Object;
use nalgebra as na;
use std::hint::black_box;

fn benches(c: &mut Criterion) {
    let hand = human_hand();
    let mut frames = hand.new_frames();
    let dofs: Vec<f64> = hand
        .dofs()
        .iter()
        .map(|d| 0.4 * d.min + 0.6 * d.max)
        .collect();
    let wrist = Iso3::from_parts(na::Translation3::new(0.1, -0.2, 0.3), rpy(0.3, -0.4, 1.2));
    c.bench_function("fk/human_15dof_plus_wrist", |b| {
        b.iter(|| {
            hand.forward_into(black_box(&dofs), black_box(&wrist), &mut frames)
                .unwrap()
        })
    });
    c.bench_function("fk/human_unchecked", |b| {
        b.iter(|| hand.forward_unchecked(black_box(&dofs), black_box(&wrist), &mut frames))
    });

    // A closed five-fingertip grasp of the sphere (see tests/closing.rs).
    let at = Iso3::translation(0.08, 0.0, 0.07);
    let sphere = Object::builtin("sphere").unwrap().with_pose(at);
    let mut closer = Closer::new(&hand);
    let opts = ClosingOptions::default();
    let mut out = [CloseOutcome::Fixed; 5];
    let mut closed = hand.zero_pose().dofs;
    closer
        .close_all(
            &hand,
            &mut closed,
            &Iso3::identity(),
            &sphere,
            &opts,
            &mut frames,
            &mut out,
        )
        .unwrap();
    let mut report = ContactReport::default();
    let copts = ContactOptions::default();
    c.bench_function("contact/fingertips_sphere", |b| {
        b.iter(|| detect_fingertips_into(&hand, &frames, black_box(&sphere), &copts, &mut report))
    });
    c.bench_function("contact/full_detection_sphere", |b| {
        b.iter(|| detect_contacts_into(&hand, &frames, black_box(&sphere), &copts, &mut report))
    });
    let apple = Object::from_mesh_file(
        concat!(env!("CARGO_MANIFEST_DIR"), "/assets/objects/013_apple.stl"),
        1.0,
    )
    .unwrap()
    .with_pose(at);
    c.bench_function("contact/fingertips_mesh_2000_triangles", |b| {
        b.iter(|| detect_fingertips_into(&hand, &frames, black_box(&apple), &copts, &mut report))
    });
    let zero = hand.zero_pose().dofs;
    let mut d = zero.clone();
    // The barrel's capsule distances are minimisations along each capsule's axis.
    let barrel = Object::builtin("barrel").unwrap().with_pose(at);
    for (name, object) in [
        ("sphere", &sphere),
        ("barrel", &barrel),
        ("mesh_2000_triangles", &apple),
    ] {
        c.bench_function(&format!("close/five_fingers_{name}"), |b| {
            b.iter(|| {
                d.copy_from_slice(&zero);
                closer
                    .close_all(
                        &hand,
                        &mut d,
                        &Iso3::identity(),
                        black_box(object),
                        &opts,
                        &mut frames,
                        &mut out,
                    )
                    .unwrap()
            })
        });
    }
}

criterion_group!(foundation, benches);
criterion_main!(foundation);
