//! Criterion benches for the quality metrics' speed targets: stability for 5 contacts
//! (<= 200 ns), mngf with one task wrench (<= 100 us) and with gravity6 (<= 300 us), the exact
//! epsilon-l1 (<= 200 us: 186-199 us in quiet minutes on this machine, and 16 rigid motions of
//! the grasp in 3.3-3.4 ms), on five hard contacts spread over a sphere; the planner's
//! task-cone distance (the graded violation of grasps that cannot resist their task wrenches).

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use criterion::{criterion_group, criterion_main, Criterion};

use graspswarm::math::Vec3;
use graspswarm::quality::epsilon::{Epsilon, Norm};
use graspswarm::quality::{mngf::Mngf, stability::Stability, GraspContext, QualityMetric, TaskSet};
use std::hint::black_box;

fn benches(c: &mut Criterion) {
    let contacts = graspswarm::contact::sphere_contacts(5, 0.025, 0.3, 0.5);
    let ctx = GraspContext::new(Vec3::zeros(), 0.025).with_mass(0.0327, &TaskSet::Gravity6);
    let one = GraspContext {
        tasks: vec![ctx.tasks[5]],
        ..ctx.clone()
    };
    c.bench_function("stability/5_contacts", |b| {
        b.iter(|| Stability.evaluate(black_box(&contacts), &ctx))
    });
    c.bench_function("mngf/5_hard_contacts_one_wrench", |b| {
        b.iter(|| Mngf.evaluate(black_box(&contacts), &one))
    });
    c.bench_function("mngf/5_hard_contacts_gravity6", |b| {
        b.iter(|| Mngf.evaluate(black_box(&contacts), &ctx))
    });
    c.bench_function("epsilon_l1/5_hard_contacts", |b| {
        b.iter(|| Epsilon(Norm::L1).evaluate(black_box(&contacts), &ctx))
    });
    // The same grasp in 16 rigid motions (the value is invariant; the search's sampled
    // directions are fixed in the world, so its path depends on the pose): 16 evaluations.
    let moved: Vec<(Vec<_>, GraspContext)> = (0..16)
        .map(|i| {
            let a = 0.4 * i as f64;
            let iso = graspswarm::math::Iso3::from_parts(
                nalgebra::Translation3::new(0.1 * a.sin(), -0.05 * a, 0.02),
                graspswarm::math::rpy(a, 0.7 * a.cos(), 1.3 * a),
            );
            let c = GraspContext::new(iso.translation.vector, 0.025);
            (contacts.iter().map(|k| k.moved(&iso)).collect(), c)
        })
        .collect();
    c.bench_function("epsilon_l1/5_hard_contacts_16_motions", |b| {
        b.iter(|| {
            for (cs, c) in &moved {
                black_box(Epsilon(Norm::L1).evaluate(black_box(cs), c));
            }
        })
    });
    // The planner's grading of grasps that cannot resist their tasks: six cone distances.
    let one_side: Vec<_> = contacts
        .iter()
        .map(|c| graspswarm::contact::Contact {
            point: Vec3::new(c.point.x.abs(), c.point.y, c.point.z),
            normal: Vec3::new(-c.normal.x.abs(), c.normal.y, c.normal.z),
            ..*c
        })
        .collect();
    let mut buf = Vec::new();
    c.bench_function("hull_distance/5_one_sided_contacts_gravity6", |b| {
        b.iter(|| {
            graspswarm::quality::hull_distance::task_cone_distance(
                black_box(&one_side),
                &ctx,
                &mut buf,
            )
        })
    });
}

criterion_group!(quality, benches);
criterion_main!(quality);
