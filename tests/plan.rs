//! Planning: every reported grasp is real, recomputing its metrics from its JSON gives the
//! stored values, results do not depend on the thread count, and bad arguments fail cleanly.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use graspswarm::grasp::{ContactMode, GraspProblem, GraspSettings};
use graspswarm::hand::human::human_hand;
use graspswarm::mopso::{Driver, Problem, Pso, Smpso, Termination};
use graspswarm::object::Object;
use graspswarm::quality::input::ContactsFile;
use graspswarm::quality::metric_by_name;
use std::process::Command;

fn problem(object: &str, mode: ContactMode, objectives: &[&str]) -> GraspProblem {
    let settings = GraspSettings {
        contacts: mode,
        objectives: objectives.iter().map(|s| s.parse().unwrap()).collect(),
        ..Default::default()
    };
    GraspProblem::new(human_hand(), Object::builtin(object).unwrap(), settings).unwrap()
}

/// Contact detection of a grasp's configuration from scratch, at the problem's tolerance.
fn detect_again(
    p: &GraspProblem,
    g: &graspswarm::grasp::Grasp,
) -> graspswarm::contact::ContactReport {
    let pose = graspswarm::hand::HandPose {
        dofs: g.dofs.clone(),
        wrist: g.wrist,
    };
    let frames = p.hand().forward(&pose).unwrap();
    let opts = graspswarm::contact::ContactOptions {
        tolerance: p.settings().tolerance,
        ..Default::default()
    };
    graspswarm::contact::detect_contacts(p.hand(), &frames, p.object(), &opts)
}

#[test]
fn planned_grasps_are_real() {
    let p = problem("sphere", ContactMode::Close, &["stability", "mngf"]);
    let driver = Driver {
        threads: 2,
        ..Driver::new(Termination::iterations(50))
    };
    let (_, r) = driver.run(&Smpso::default(), &p, 3, &mut []);
    let mut ws = p.new_workspace();
    let mut feasible = 0;
    for s in &r.archive {
        let g = p.grasp(&s.x, &mut ws);
        // The archive's objectives are the grasp's.
        for (a, b) in g.objectives.iter().zip(&s.f) {
            assert!((a - b).abs() <= 1e-9 * a.abs().max(1.0), "{a} vs {b}");
        }
        if g.violation > 0.0 {
            continue;
        }
        feasible += 1;
        assert!(g.contacts.len() >= 3);
        for c in &g.contacts {
            // Contact points lie on the surface.
            assert!(p.object().signed_distance(&c.point).abs() < 1e-9);
        }
        // No link penetrates the object: recompute from the configuration.
        let rep = detect_again(&p, &g);
        assert!(
            rep.penetrations.is_empty() && rep.link_contacts.is_empty(),
            "{rep:?}"
        );
        assert_eq!(rep.contacts.len(), g.contacts.len());
        // The contacts as JSON give the same metric values.
        let text =
            serde_json::to_string(&ContactsFile::from_contacts(&g.contacts, p.context())).unwrap();
        let (cs, ctx) = ContactsFile::parse(&text).unwrap().resolve().unwrap();
        for (k, name) in ["stability", "mngf"].iter().enumerate() {
            let v = metric_by_name(name)
                .unwrap()
                .evaluate(&cs, &ctx)
                .value
                .unwrap();
            assert!(
                (v - g.metrics[k].value.unwrap()).abs() <= 1e-7 * v.abs().max(1e-3),
                "{name}: {v} vs {:?}",
                g.metrics[k]
            );
        }
    }
    assert!(feasible >= 5, "only {feasible} feasible grasps");
}

/// The same run on one thread and on two.
fn on_one_and_two_threads<A: graspswarm::mopso::Algorithm + Sync>(
    alg: &A,
    p: &GraspProblem,
    iterations: usize,
    seed: u64,
) -> [graspswarm::mopso::RunResult; 2] {
    let one = Driver::new(Termination::iterations(iterations));
    let two = Driver {
        threads: 2,
        ..one.clone()
    };
    [
        one.run(alg, p, seed, &mut []).1,
        two.run(alg, p, seed, &mut []).1,
    ]
}

#[test]
fn same_front_for_any_thread_count() {
    let p = problem("barrel", ContactMode::Close, &["stability", "mngf"]);
    let [a, b] = on_one_and_two_threads(&Smpso::default(), &p, 4, 11);
    assert_eq!(a.archive, b.archive);
}

/// A mesh with the searched wrist: the mesh's distance grid is first needed inside the
/// parallel evaluation (the fixed wrist's placement search would make it before), and the
/// run ends with the same archive on one thread and on two.
#[test]
fn mesh_grid_made_inside_the_parallel_evaluation() {
    let apple = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/objects/013_apple.stl");
    let make = || {
        let settings = GraspSettings {
            wrist: graspswarm::grasp::WristMode::Free { start: None },
            objectives: vec![graspswarm::quality::Metric::Stability],
            ..Default::default()
        };
        let object = Object::from_mesh_file(apple, 1.0).unwrap();
        GraspProblem::new(human_hand(), object, settings).unwrap()
    };
    let alg = Smpso {
        params: graspswarm::mopso::SmpsoParams {
            swarm_size: 16,
            ..Default::default()
        },
    };
    // A fresh problem (and grid) for each thread count.
    let one = Driver::new(Termination::iterations(2));
    let two = Driver {
        threads: 2,
        ..one.clone()
    };
    let a = one.run(&alg, &make(), 5, &mut []).1;
    let b = two.run(&alg, &make(), 5, &mut []).1;
    assert_eq!(a.archive, b.archive);
}

#[test]
fn paper_pso_regenerates_identically_for_any_thread_count() {
    // Each particle regenerates from its own generator right after its evaluation, so the
    // run (regenerations included) is the same on one thread and on two.
    let p = problem("cube", ContactMode::Paper, &["stability"]);
    let [a, b] = on_one_and_two_threads(&Pso::default(), &p, 10, 4);
    assert!(a.progress.evaluations > 11 * 100, "regeneration ran");
    assert_eq!(a.progress, b.progress);
    assert_eq!(a.archive, b.archive);
}

/// A workspace right after an evaluation of `x` (holding what it found).
fn used_clone(p: &GraspProblem, x: &[f64]) -> <GraspProblem as Problem>::Workspace {
    let mut ws = p.new_workspace();
    p.evaluate(x, &mut vec![0.0; p.num_objectives()], &mut ws);
    ws
}

#[test]
fn paper_mode_reuses_unchanged_fingers_exactly() {
    // An evaluation after another in the same workspace recomputes only the fingers (and,
    // when the wrist moved, the palm) that changed: it must give exactly what a fresh
    // workspace gives, for a finger changed, for the wrist moved, for nothing changed.
    use graspswarm::grasp::WristMode;
    for (object, wrist) in [
        ("sphere", GraspSettings::default().wrist),
        ("cube", WristMode::Free { start: None }),
    ] {
        let settings = GraspSettings {
            contacts: ContactMode::Paper,
            wrist,
            objectives: vec![graspswarm::quality::Metric::Stability],
            ..Default::default()
        };
        let p =
            GraspProblem::new(human_hand(), Object::builtin(object).unwrap(), settings).unwrap();
        let n = p.num_variables();
        let dofs = p.hand().dofs().to_vec();
        let mut rng = <graspswarm::mopso::SwarmRng as rand::SeedableRng>::seed_from_u64(7);
        let mut rnd = move || rand::RngExt::random::<f64>(&mut rng);
        let mut used = p.new_workspace();
        let mut x: Vec<f64> = (0..n)
            .map(|i| {
                let (l, u) = p.bounds(i);
                l + (u - l) * rnd()
            })
            .collect();
        let (mut checked, mut screened) = (0, 0);
        for step in 0..80 {
            match step % 4 {
                // One finger's variables redrawn.
                0 => {
                    let finger = step / 4 % p.hand().fingers().len();
                    for (i, d) in dofs.iter().enumerate() {
                        if d.finger == finger {
                            x[i] = d.min + (d.max - d.min) * rnd();
                        }
                    }
                }
                // Everything, the wrist too (when it is free).
                1 => {
                    for (i, v) in x.iter_mut().enumerate() {
                        let (l, u) = p.bounds(i);
                        *v = l + (u - l) * rnd();
                    }
                }
                // The wrist only (when it is free).
                2 => {
                    for (i, v) in x.iter_mut().enumerate().skip(dofs.len()) {
                        let (l, u) = p.bounds(i);
                        *v = l + (u - l) * rnd();
                    }
                }
                _ => {}
            }
            let mut f = [0.0];
            let cv = p.evaluate(&x, &mut f, &mut used);
            let mut fresh_f = [0.0];
            let fresh_cv = p.evaluate(&x, &mut fresh_f, &mut p.new_workspace());
            assert_eq!(cv.to_bits(), fresh_cv.to_bits(), "{object} step {step}");
            assert_eq!(f[0].to_bits(), fresh_f[0].to_bits(), "{object} step {step}");
            // Regenerating right after the evaluation (from what it kept in the workspace)
            // draws what regenerating in a fresh workspace (detecting again) draws.
            let draws = || <graspswarm::mopso::SwarmRng as rand::SeedableRng>::seed_from_u64(1);
            let (mut y, mut z) = (x.clone(), x.clone());
            let mut after = used_clone(&p, &x);
            let redraws = p.regenerate(&mut y, &mut after, &mut draws());
            let fresh = p.regenerate(&mut z, &mut p.new_workspace(), &mut draws());
            assert_eq!((redraws, &y), (fresh, &z), "{object} step {step}");
            // The screen says a row will be regenerated exactly when regenerating changes
            // it (these `x` are within bounds, never clamped), in a used workspace or a
            // fresh one, and regenerating after the screen draws the same; the evaluation
            // after a screen is unchanged.
            assert_eq!(
                p.screen(&x, &mut p.new_workspace()),
                redraws,
                "{object} {step}"
            );
            assert_eq!(p.screen(&x, &mut used), redraws, "{object} step {step}");
            if redraws {
                let mut w = x.clone();
                let mut screened_ws = p.new_workspace();
                assert!(p.screen(&x, &mut screened_ws));
                assert!(p.regenerate(&mut w, &mut screened_ws, &mut draws()));
                assert_eq!(w, y, "{object} step {step}");
            }
            screened += usize::from(redraws);
            let mut again = [0.0];
            let cv2 = p.evaluate(&x, &mut again, &mut used);
            assert_eq!(cv2.to_bits(), cv.to_bits(), "{object} {step}");
            assert_eq!(again[0].to_bits(), f[0].to_bits(), "{object} step {step}");
            let (g, h) = (p.grasp(&x, &mut used), p.grasp(&x, &mut p.new_workspace()));
            assert_eq!(g.contacts, h.contacts, "{object} step {step}");
            checked += usize::from(!g.contacts.is_empty());
        }
        assert!(checked > 0, "{object}: some evaluations touched the object");
        assert!(screened > 0, "{object}: some evaluations penetrated");
    }
}

#[test]
fn regeneration_redraws_each_penetrating_finger_once_in_finger_order() {
    // The paper's Step 1: a finger that collides gets new joint angles, uniform within their
    // limits, however many of its bodies (pad, links) penetrate; the fingers in order.
    use graspswarm::contact::LinkId;
    use graspswarm::mopso::SwarmRng;
    use rand::{RngExt, SeedableRng};
    let mut multi = 0;
    for object in ["sphere", "cube", "barrel"] {
        let p = problem(object, ContactMode::Paper, &["stability"]);
        let dofs = p.hand().dofs().to_vec();
        let mut ws = p.new_workspace();
        let mut rng = SwarmRng::seed_from_u64(11);
        let mut regenerated = 0;
        for trial in 0..300u64 {
            let x: Vec<f64> = dofs
                .iter()
                .map(|d| d.min + (d.max - d.min) * rng.random::<f64>())
                .collect();
            let report = detect_again(&p, &p.grasp(&x, &mut ws));
            let mut bodies = vec![0usize; p.hand().fingers().len()];
            for hit in &report.penetrations {
                if let LinkId::Fingertip { finger } | LinkId::Link { finger, .. } = hit.link {
                    bodies[finger] += 1;
                }
            }
            multi += bodies.iter().filter(|&&b| b > 1).count();
            let mut expected = x.clone();
            let mut draws = SwarmRng::seed_from_u64(trial);
            for (finger, _) in bodies.iter().enumerate().filter(|(_, &b)| b > 0) {
                for (v, d) in expected.iter_mut().zip(&dofs) {
                    if d.finger == finger {
                        *v = d.min + (d.max - d.min) * draws.random::<f64>();
                    }
                }
            }
            // Regenerated from scratch (a fresh workspace detects again) and from what the
            // evaluation kept alike.
            let mut y = x.clone();
            let mut fresh = p.new_workspace();
            let changed = p.regenerate(&mut y, &mut fresh, &mut SwarmRng::seed_from_u64(trial));
            assert_eq!(changed, bodies.iter().any(|&b| b > 0), "{object} {trial}");
            assert_eq!(y, expected, "{object} {trial}");
            p.evaluate(&x, &mut [0.0], &mut ws);
            let mut z = x.clone();
            p.regenerate(&mut z, &mut ws, &mut SwarmRng::seed_from_u64(trial));
            assert_eq!(z, expected, "{object} {trial}");
            regenerated += usize::from(changed);
        }
        assert!(
            regenerated > 30,
            "{object}: {regenerated} of 300 regenerated"
        );
    }
    assert!(
        multi > 10,
        "{multi} fingers penetrated with more than one body"
    );
}

/// The grasp problem without its screen and without what an evaluation keeps for the
/// regeneration: every row is evaluated in full, and regeneration (in a fresh workspace)
/// finds the penetrating fingers again.
struct WithoutNotes(GraspProblem);

impl Problem for WithoutNotes {
    type Workspace = <GraspProblem as Problem>::Workspace;
    fn name(&self) -> &str {
        self.0.name()
    }
    fn num_variables(&self) -> usize {
        self.0.num_variables()
    }
    fn num_objectives(&self) -> usize {
        self.0.num_objectives()
    }
    fn bounds(&self, i: usize) -> (f64, f64) {
        self.0.bounds(i)
    }
    fn new_workspace(&self) -> Self::Workspace {
        self.0.new_workspace()
    }
    fn evaluate(&self, x: &[f64], f: &mut [f64], ws: &mut Self::Workspace) -> f64 {
        self.0.evaluate(x, f, ws)
    }
    fn regenerate(
        &self,
        x: &mut [f64],
        ws: &mut Self::Workspace,
        rng: &mut graspswarm::mopso::SwarmRng,
    ) -> bool {
        let _ = ws;
        self.0.regenerate(x, &mut self.0.new_workspace(), rng)
    }
}

#[test]
fn regeneration_from_the_evaluations_notes_changes_nothing() {
    // The paper's PSO regenerates colliding fingers from what each evaluation noted, or the
    // screen found (without the metrics); with neither, every row is evaluated in full and
    // its collisions detected again: the runs must be identical.
    for object in ["sphere", "cube", "barrel"] {
        let p = problem(object, ContactMode::Paper, &["stability"]);
        let d = Driver::new(Termination::iterations(20));
        let (_, a) = d.run(&Pso::default(), &p, 3, &mut []);
        let q = WithoutNotes(problem(object, ContactMode::Paper, &["stability"]));
        let (_, b) = d.run(&Pso::default(), &q, 3, &mut []);
        let evals = a.progress.evaluations;
        assert!(evals > 21 * 100, "{object}: regeneration ran ({evals})");
        assert_eq!(evals, b.progress.evaluations, "{object}");
        assert_eq!(a.archive.len(), b.archive.len());
        for (x, y) in a.archive.iter().zip(&b.archive) {
            assert_eq!(x.x, y.x, "{object}");
            assert_eq!(x.f, y.f, "{object}");
        }
        let best = |r: &graspswarm::mopso::RunResult| -> Vec<Vec<f64>> {
            r.history.iter().map(|h| h.best.clone()).collect()
        };
        assert_eq!(best(&a), best(&b), "{object}");
    }
}

/// The paper's PSO on the sphere from the default approach ends with three fingertip pads on
/// it, a polygon far from degenerate, for seed 13 (seeds 6 and 9 reach three pads with
/// stability 0.59; most seeds end with fewer pads: papers/walha2012/README.md).
#[test]
fn paper_mode_pso_finds_fingertip_contacts() {
    let p = problem("sphere", ContactMode::Paper, &["stability"]);
    let (_, r) = Driver::new(Termination::iterations(50)).run(&Pso::default(), &p, 13, &mut []);
    let best = &r.archive[0];
    let mut ws = p.new_workspace();
    let g = p.grasp(&best.x, &mut ws);
    assert!(
        g.contacts.len() >= 3,
        "{} contacts, violation {}",
        g.contacts.len(),
        g.violation
    );
    assert!(g.violation <= 0.0);
    assert!(best.f[0] < 0.5, "stability {}", best.f[0]);
}

#[test]
fn the_portable_paths_give_the_same_grasps() {
    // Every SIMD kernel (the hand's lanes and its one-finger kernel, the epsilon search's
    // supports) against the portable paths, end to end: the paper's PSO on the cube and
    // plan's defaults on the sphere give the same JSON (every metric of every grasp, to the
    // last digit) when the environment keeps the process to its portable paths.
    let exe = env!("CARGO_BIN_EXE_graspswarm");
    let common = ["plan", "--no-db", "--quiet", "--format", "json"];
    let paper = [
        "--algorithm",
        "pso",
        "--objectives",
        "stability",
        "--contact-mode",
        "paper",
        "--object",
        "cube",
        "--iterations",
        "20",
    ];
    let defaults = ["--particles", "40", "--iterations", "10"];
    for extra in [&paper[..], &defaults[..]] {
        let run = |portable: bool| {
            let mut c = Command::new(exe);
            c.args(common).args(extra);
            if portable {
                c.env(graspswarm::math::PORTABLE_ENV, "1");
            } else {
                c.env_remove(graspswarm::math::PORTABLE_ENV);
            }
            let out = c.output().unwrap();
            assert!(
                out.status.success(),
                "{}",
                String::from_utf8_lossy(&out.stderr)
            );
            let mut v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
            v.as_object_mut().unwrap().remove("seconds");
            v
        };
        let (fast, portable) = (run(false), run(true));
        assert!(!fast["grasps"].as_array().unwrap().is_empty(), "{extra:?}");
        assert_eq!(fast, portable, "{extra:?}");
    }
}

#[test]
fn plan_command_table_json_and_errors() {
    let exe = env!("CARGO_BIN_EXE_graspswarm");
    let out = Command::new(exe)
        .args([
            "plan",
            "--particles",
            "30",
            "--iterations",
            "8",
            "--format",
            "json",
            "--no-db",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["hand"], "human");
    assert_eq!(v["object"], "sphere");
    assert!(!v["grasps"].as_array().unwrap().is_empty());
    let g = &v["grasps"][0];
    assert!(
        g["quality_input"]["contacts"].is_array()
            && g["metrics"].is_array()
            && g["dofs"].as_array().unwrap().len() == v["dof_names"].as_array().unwrap().len()
    );
    for args in [
        vec!["plan", "--no-db", "--object", "teapot"],
        vec!["plan", "--no-db", "--objectives", "beauty"],
        vec!["plan", "--no-db", "--particles", "0"],
        vec!["plan", "--no-db", "--threads", "0"],
        vec!["plan", "--no-db", "--object-scale", "nan"],
        vec![
            "plan",
            "--no-db",
            "--objectives",
            "stability,mngf,stability",
        ],
        vec![
            "plan",
            "--no-db",
            "--algorithm",
            "nsga2",
            "--iterations",
            "1",
        ],
        vec![
            "plan",
            "--db",
            "/nonexistent-folder/grasps.db",
            "--iterations",
            "1",
        ],
    ] {
        let out = Command::new(exe).args(&args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.starts_with("error: ") && err.trim().lines().count() == 1,
            "{args:?}: {err}"
        );
    }
}

#[test]
fn defaults_give_ten_distinct_non_dominated_feasible_grasps_on_each_object() {
    // The `plan` defaults: smpso, 100 particles, 50 iterations, (stability, mngf), close
    // mode, the fixed wrist at the object's default approach, seed 1.
    for object in ["sphere", "cube", "barrel"] {
        let o = Object::builtin(object).unwrap();
        let settings = GraspSettings::for_object(&o);
        let p = GraspProblem::new(human_hand(), o, settings).unwrap();
        let driver = Driver {
            threads: 2,
            ..Driver::new(Termination::iterations(50))
        };
        let (_, r) = driver.run(&Smpso::default(), &p, 1, &mut []);
        let feasible: Vec<&graspswarm::mopso::Solution> =
            r.archive.iter().filter(|s| s.is_feasible()).collect();
        // Distinct and mutually non-dominated.
        for (i, a) in feasible.iter().enumerate() {
            for b in &feasible[i + 1..] {
                assert_ne!(a.f, b.f, "{object}: duplicate objectives");
                assert_eq!(
                    graspswarm::mopso::pareto(&a.f, &b.f),
                    graspswarm::mopso::Dominance::Neither
                );
            }
        }
        assert!(
            feasible.len() >= 10,
            "{object}: {} feasible",
            feasible.len()
        );
    }
}

#[test]
fn close_mode_with_the_fixed_wrist_starts_from_the_open_hand() {
    let o = Object::builtin("cube").unwrap();
    let p = GraspProblem::new(human_hand(), o.clone(), GraspSettings::for_object(&o)).unwrap();
    assert_eq!(p.initial_guesses(), vec![human_hand().zero_pose().dofs]);
    // The paper's PSO starts at random (Step 1).
    assert!(problem("cube", ContactMode::Paper, &["stability"])
        .initial_guesses()
        .is_empty());
    // Seeds of the cube whose random swarms found no feasible grasp in 50 iterations find
    // several from that start.
    assert_feasible_fronts(&p, &[6, 8, 15], 5);
}

/// `plan`'s defaults (smpso, 50 iterations) give at least `least` feasible grasps for every
/// seed.
fn assert_feasible_fronts(p: &GraspProblem, seeds: &[u64], least: usize) {
    let driver = Driver {
        threads: 2,
        ..Driver::new(Termination::iterations(50))
    };
    for &seed in seeds {
        let (_, r) = driver.run(&Smpso::default(), p, seed, &mut []);
        let feasible = r.archive.iter().filter(|s| s.is_feasible()).count();
        assert!(feasible >= least, "seed {seed}: {feasible} feasible");
    }
}

/// The searched wrist starts one particle at the open hand placed at the object's default
/// approach, at the stand-off the placement search finds for the free wrist's reach: the
/// guess decodes to that pose (or to the one placed from a given start), and its closing
/// touches with several fingertips and nothing else; from it the swarm finds fronts of ten
/// feasible grasps and more on the cube (seeds 3, 4 and 6; seeds 1 and 7 find none).
#[test]
fn close_mode_with_the_free_wrist_starts_from_the_placed_open_hand() {
    use graspswarm::grasp::{default_approach, WristMode};
    let o = Object::builtin("cube").unwrap();
    let free = GraspSettings {
        wrist: WristMode::Free { start: None },
        ..GraspSettings::for_object(&o)
    };
    let pf = GraspProblem::new(human_hand(), o.clone(), free).unwrap();
    let guesses = pf.initial_guesses();
    assert_eq!(guesses.len(), 1);
    let x = &guesses[0];
    let n = human_hand().dof_count();
    assert_eq!(x.len(), pf.num_variables());
    assert_eq!(&x[..n], &human_hand().zero_pose().dofs[..]);
    let (reach, standoff) = pf.placement();
    assert_eq!(reach.to_bits(), pf.settings().reach.to_bits());
    let expected = pf.wrist_pose(&default_approach(&o), 0.0, standoff);
    let mut ws = pf.new_workspace();
    let g = pf.grasp(x, &mut ws);
    let d = (g.wrist.translation.vector - expected.translation.vector).norm();
    assert!(d < 1e-12, "the guess sits {d} m from the placement's pose");
    assert!(g.wrist.rotation.angle_to(&expected.rotation) < 1e-12);
    assert!(g.contacts.len() >= 3, "{} contacts", g.contacts.len());
    assert!(detect_again(&pf, &g).is_clean());
    // A given start: the guess is placed from it.
    let down = graspswarm::math::UnitVec3::new_normalize(-graspswarm::math::Vec3::z());
    let from_top = GraspSettings {
        wrist: WristMode::Free { start: Some(down) },
        ..GraspSettings::for_object(&o)
    };
    let pt = GraspProblem::new(human_hand(), o.clone(), from_top).unwrap();
    let g = pt.grasp(&pt.initial_guesses()[0], &mut ws);
    let expected = pt.wrist_pose(&down, 0.0, pt.placement().1);
    assert!((g.wrist.translation.vector - expected.translation.vector).norm() < 1e-12);
    assert!(g.wrist.rotation.angle_to(&expected.rotation) < 1e-12);
    // Paper mode starts at random whatever the wrist.
    let paper_free = GraspSettings {
        wrist: WristMode::Free { start: None },
        contacts: ContactMode::Paper,
        ..GraspSettings::for_object(&o)
    };
    let pp = GraspProblem::new(human_hand(), o.clone(), paper_free).unwrap();
    assert!(pp.initial_guesses().is_empty());
    // ... so its placement is not searched: the default stand-off from the default approach.
    let (reach, standoff) = pp.placement();
    assert_eq!(reach.to_bits(), pp.settings().reach.to_bits());
    let default = pp.default_standoff(&default_approach(&o));
    assert_eq!(standoff.to_bits(), default.to_bits());
    assert_feasible_fronts(&pf, &[3, 4, 6], 10);
}

/// A grasp with a touching link is infeasible whatever its metrics: its mngf is not solved
/// (undefined, graded by the hull distance as a grasp that cannot resist the tasks), while a
/// clean grasp's is, and the full evaluation (`grasp`) still reports every metric.
#[test]
fn expensive_metrics_are_not_solved_for_grasps_with_touching_links() {
    use graspswarm::grasp::{LINK_CONTACT, UNDEFINED};
    use rand::SeedableRng;
    let p = problem("sphere", ContactMode::Close, &["stability", "mngf"]);
    let mut ws = p.new_workspace();
    let mut rng = graspswarm::mopso::SwarmRng::seed_from_u64(2);
    let (mut unclean, mut clean) = (0, 0);
    // Pre-shapes around the open hand, which touches with every fingertip.
    let open = p.initial_guesses().remove(0);
    for _ in 0..400 {
        let x = graspswarm::mopso::sample_around(&p, &open, 0.6, &mut rng);
        let g = p.grasp(&x, &mut ws);
        let rep = detect_again(&p, &g);
        if g.contacts.len() < 3 || !rep.penetrations.is_empty() {
            continue;
        }
        let Some(stability) = g.metrics[0].value else {
            continue;
        };
        assert_eq!(g.objectives[0].to_bits(), stability.to_bits());
        if rep.link_contacts.is_empty() {
            // Solved: the objective is the metric, when it has a value.
            if let Some(v) = g.metrics[1].value {
                assert_eq!(g.objectives[1].to_bits(), v.to_bits());
                clean += 1;
            }
            continue;
        }
        unclean += 1;
        assert_eq!(g.objectives[1].to_bits(), UNDEFINED.to_bits());
        let d = graspswarm::quality::hull_distance::task_cone_distance(
            &g.contacts,
            p.context(),
            &mut Vec::new(),
        );
        let expected = LINK_CONTACT * rep.link_contacts.len() as f64 + 1e-4 + 1e-4 * d;
        assert!(
            (g.violation - expected).abs() <= 1e-15,
            "{} vs {expected}",
            g.violation
        );
        // The full evaluation reports the metric anyway.
        assert!(g.metrics[1].status != graspswarm::quality::Status::NotApplicable);
    }
    assert!(
        unclean >= 20 && clean >= 5,
        "{unclean} unclean, {clean} clean"
    );
}
