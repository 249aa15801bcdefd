//! `cargo run --release --example mngf_timing [OUT_DIR]`: stability and mngf with timings
//! against the targets (stability <= 200 ns for 5 contacts; mngf with one task wrench
//! <= 100 us, with gravity6 <= 300 us), on the human hand's fingertip grasps (closed onto
//! the sphere, the cube and the barrel) and on two force-closure grasps. With `OUT_DIR`, each
//! grasp's contacts are written as `<name>.json` for `benches/cvxpy_mngf.py`.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use graspswarm::contact::{
    detect_contacts, CloseOutcome, Closer, ClosingOptions, Contact, ContactModel, ContactOptions,
};
use graspswarm::hand::human::human_hand;
use graspswarm::math::{Iso3, Vec3};
use graspswarm::object::Object;
use graspswarm::quality::input::ContactsFile;
use graspswarm::quality::{mngf::Mngf, stability::Stability, GraspContext, QualityMetric, TaskSet};
use std::hint::black_box;
use std::time::Instant;

/// Consume a value so the optimiser keeps the computation.
fn sink<T>(t: T) {
    black_box(t);
}

fn time_us(mut f: impl FnMut(), iters: usize) -> f64 {
    let mut v: Vec<f64> = (0..9)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..iters {
                f();
            }
            t.elapsed().as_secs_f64() * 1e6 / iters as f64
        })
        .collect();
    v.sort_by(|a, b| a.total_cmp(b));
    v[4]
}

fn report(name: &str, contacts: &[Contact], ctx: &GraspContext, out: Option<&std::path::Path>) {
    let one = GraspContext {
        tasks: vec![ctx.tasks[5]],
        ..ctx.clone()
    };
    let s = Stability.evaluate(contacts, ctx);
    let m = Mngf.evaluate(contacts, ctx);
    let ts = time_us(
        || {
            sink(black_box(
                Stability.evaluate(black_box(contacts), ctx).value,
            ))
        },
        100_000,
    ) * 1e3;
    let t1 = time_us(
        || sink(black_box(Mngf.evaluate(black_box(contacts), &one).value)),
        200,
    );
    let t6 = time_us(
        || sink(black_box(Mngf.evaluate(black_box(contacts), ctx).value)),
        100,
    );
    let show = |v: Option<f64>| v.map_or("-".to_string(), |x| format!("{x:.9}"));
    println!(
        "{name:<8} {:>12} {:>10.1} {:>14} {:>12?} {:>10.1} {:>10.1}",
        show(s.value),
        ts,
        show(m.value),
        m.status,
        t1,
        t6
    );
    if let Some(dir) = out {
        std::fs::create_dir_all(dir).unwrap();
        let file = ContactsFile::from_contacts(contacts, ctx);
        std::fs::write(
            dir.join(format!("{name}.json")),
            serde_json::to_string_pretty(&file).unwrap(),
        )
        .unwrap();
    }
}

fn main() {
    let out = std::env::args().nth(1).map(std::path::PathBuf::from);
    let hand = human_hand();
    println!(
        "{:<8} {:>12} {:>10} {:>14} {:>12} {:>10} {:>10}",
        "grasp", "stability", "stab ns", "mngf g6 (N)", "status", "mngf1 us", "g6 us"
    );
    for (name, at) in [
        // Placements where closing touches with every fingertip but, on the small sphere, the
        // thumb's (tests/closing.rs).
        ("sphere", [0.075, 0.01, 0.08]),
        ("cube", [0.075, 0.0, 0.095]),
        ("barrel", [0.09, 0.0, 0.09]),
    ] {
        let obj = Object::builtin(name)
            .unwrap()
            .with_pose(Iso3::translation(at[0], at[1], at[2]));
        let mut closer = Closer::new(&hand);
        let mut frames = hand.new_frames();
        let mut dofs = hand.zero_pose().dofs;
        let mut outc = [CloseOutcome::Fixed; 5];
        closer
            .close_all(
                &hand,
                &mut dofs,
                &Iso3::identity(),
                &obj,
                &ClosingOptions::default(),
                &mut frames,
                &mut outc,
            )
            .unwrap();
        let contacts = detect_contacts(&hand, &frames, &obj, &ContactOptions::default()).contacts;
        assert!(contacts.len() >= 4, "{name}: {} contacts", contacts.len());
        let ctx = GraspContext::new(obj.center_of_mass(), obj.torque_scale())
            .with_mass(obj.mass(), &TaskSet::Gravity6);
        report(name, &contacts, &ctx, out.as_deref());
    }
    // Two force-closure grasps: five contacts spread over a sphere, and two off-centre
    // antipodal pairs on the cube.
    let sphere5 = graspswarm::contact::sphere_contacts(5, 0.025, 0.3, 0.5);
    let h = 0.035;
    let hard = |p: [f64; 3], n: Vec3, i| Contact {
        point: Vec3::new(p[0], p[1], p[2]),
        normal: n,
        mu: 0.5,
        finger: i,
        model: ContactModel::Hard,
        gap: 0.0,
    };
    let cube4 = vec![
        hard([h, 0.01, 0.01], -Vec3::x(), 0),
        hard([-h, 0.01, 0.01], Vec3::x(), 1),
        hard([-0.01, h, -0.01], -Vec3::y(), 2),
        hard([-0.01, -h, -0.01], Vec3::y(), 3),
    ];
    for (name, contacts, rho, mass) in [
        ("sphere5", sphere5, 0.025, 0.0327),
        ("cube4", cube4, h * 3f64.sqrt(), 0.1715),
    ] {
        let ctx = GraspContext::new(Vec3::zeros(), rho).with_mass(mass, &TaskSet::Gravity6);
        report(name, &contacts, &ctx, out.as_deref());
    }
    println!(
        "targets: stability <= 200 ns (5 contacts); mngf one wrench <= 100 us; gravity6 <= 300 us"
    );
    println!("(the hand's closed grasps put every fingertip on one side: some gravity6 wrench is infeasible)");
}
