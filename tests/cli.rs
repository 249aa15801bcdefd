//! The command line: outputs, and one-line errors with exit code 2.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::process::Command;

fn run(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_graspswarm"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A test's scratch folder, removed with what it holds when the test ends.
struct Scratch(std::path::PathBuf);

impl Scratch {
    fn new(test: &str) -> Scratch {
        let dir =
            std::env::temp_dir().join(format!("graspswarm-cli-{}-{test}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Scratch(dir)
    }

    /// A file of the folder holding `bytes`.
    fn file(&self, name: &str, bytes: &[u8]) -> std::path::PathBuf {
        let p = self.0.join(name);
        std::fs::write(&p, bytes).unwrap();
        p
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn assert_one_line_error(args: &[&str], needle: &str) {
    let (code, out, err) = run(args);
    assert_eq!(code, 2, "{args:?}: stdout {out} stderr {err}");
    assert!(out.is_empty(), "{args:?}: {out}");
    assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
    assert!(
        err.starts_with("error: ") && err.contains(needle),
        "{args:?}: {err}"
    );
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn hand_show_human_table_and_json() {
    let (code, out, _) = run(&["hand", "show", "human"]);
    assert_eq!(code, 0);
    assert!(out.contains("15 DOF + 6 wrist DOF"), "{out}");
    assert!(out.contains("index_pip = 1.5*index_dip"), "{out}");
    let (code, out, _) = run(&[
        "hand",
        "show",
        "human",
        "--config",
        "index_mcp=90",
        "--json",
    ]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["dof"], 15);
    let tip = &v["fingertips"][1]["point"];
    // Index flexed 90 degrees at the MCP: the finger points out of the palm (+z).
    assert!(
        (tip[0].as_f64().unwrap() - 0.374 * 0.19).abs() < 1e-9,
        "{tip}"
    );
    assert!(tip[2].as_f64().unwrap() > 0.08);
}

#[test]
fn hand_file_round_trip_through_the_cli() {
    let scratch = Scratch::new("hand_file_round_trip_through_the_cli");
    let (_, toml, _) = run(&["hand", "show", "human", "--toml"]);
    let p = scratch.file("human.toml", toml.as_bytes());
    let (code, a, _) = run(&[
        "hand",
        "show",
        "human",
        "--json",
        "--config",
        "thumb_cmc=20,ring_dip=30",
    ]);
    assert_eq!(code, 0);
    let (code, b, _) = run(&[
        "hand",
        "show",
        p.to_str().unwrap(),
        "--json",
        "--config",
        "thumb_cmc=20,ring_dip=30",
    ]);
    assert_eq!(code, 0);
    let (a, b): (serde_json::Value, serde_json::Value) = (
        serde_json::from_str(&a).unwrap(),
        serde_json::from_str(&b).unwrap(),
    );
    for i in 0..5 {
        for k in 0..3 {
            let (x, y) = (
                a["fingertips"][i]["point"][k].as_f64().unwrap(),
                b["fingertips"][i]["point"][k].as_f64().unwrap(),
            );
            assert!((x - y).abs() < 1e-12);
        }
    }
}

#[test]
fn object_show_builtin_and_mesh() {
    let (code, out, _) = run(&["object", "show", "sphere", "--json"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!((v["torque_scale_m"].as_f64().unwrap() - 0.025).abs() < 1e-15);
    let apple = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/objects/013_apple.stl");
    let (code, out, _) = run(&["object", "show", apple]);
    assert_eq!(code, 0);
    assert!(out.contains("2000") && out.contains("watertight"), "{out}");
    let (code, out, _) = run(&[
        "object", "show", "cube", "--mass", "0.2", "--mu", "0.8", "--json",
    ]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["mass_kg"], 0.2);
    assert_eq!(v["friction"], 0.8);
}

#[test]
fn bad_input_gives_one_line_errors_and_exit_code_2() {
    let scratch = Scratch::new("bad_input_gives_one_line_errors_and_exit_code_2");
    assert_one_line_error(&["object", "show", "teapot"], "unknown object 'teapot'");
    assert_one_line_error(
        &["object", "show", "/nonexistent/x.stl"],
        "/nonexistent/x.stl",
    );
    assert_one_line_error(&["object", "show", "x.dae"], "unknown mesh extension");
    let empty = scratch.file("empty.stl", b"");
    assert_one_line_error(&["object", "show", empty.to_str().unwrap()], "empty");
    let mut stl = vec![0u8; 80];
    stl.extend_from_slice(&10u32.to_le_bytes());
    stl.extend_from_slice(&[0u8; 120]);
    let trunc = scratch.file("trunc.stl", &stl);
    assert_one_line_error(&["object", "show", trunc.to_str().unwrap()], "truncated");
    let nan = scratch.file(
        "nan.obj",
        b"v 0 0 0\nv 1 0 0\nv nan 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
    );
    assert_one_line_error(&["object", "show", nan.to_str().unwrap()], "not finite");
    let open = scratch.file(
        "open.obj",
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\n",
    );
    assert_one_line_error(
        &["object", "show", open.to_str().unwrap()],
        "not watertight",
    );
    let flat = scratch.file("flat.obj", b"v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n");
    assert_one_line_error(&["object", "show", flat.to_str().unwrap()], "degenerate");
    assert_one_line_error(&["object", "show", "sphere", "--mu", "-1"], "friction");
    assert_one_line_error(&["hand", "show", "robot"], "unknown hand 'robot'");
    assert_one_line_error(
        &["hand", "show", "human", "--config", "index_mcp=120"],
        "index_mcp",
    );
    assert_one_line_error(
        &["hand", "show", "human", "--wrist", "0,0,nan,0,0,0"],
        "--wrist",
    );
    assert_one_line_error(&["hand", "show", "human", "--wrist", "0,0,0"], "6 numbers");
    let bad = scratch.file(
        "bad.toml",
        b"name = \"b\"\n[[finger]]\nname = \"f\"\ntip = { point = [0.0, 0.0, 0.0], normal = [0.0, 1.0, 0.0] }\n[[finger.joint]]\nname = \"j\"\ndh = { a = 0.05 }\nmin_deg = 10.0\nmax_deg = 0.0\n",
    );
    assert_one_line_error(&["hand", "show", bad.to_str().unwrap()], "min 10 > max 0");
}

#[test]
fn output_into_a_closed_pipe_is_not_a_crash() {
    use std::io::Read;
    let mut child = Command::new(env!("CARGO_BIN_EXE_graspswarm"))
        .args(["hand", "show", "human", "--toml"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let status = child.wait().unwrap();
    let mut err = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    assert!(!err.contains("panicked"), "{err}");
    assert!(status.code().is_some());
}

#[test]
fn bench_runs_and_writes_the_front() {
    let scratch = Scratch::new("bench_runs_and_writes_the_front");
    let csv = scratch.0.join("front.csv");
    let (code, out, err) = run(&[
        "bench",
        "--problem",
        "zdt1",
        "--algorithm",
        "smpso",
        "--evaluations",
        "10000",
        "--runs",
        "2",
        "--format",
        "json",
        "--front-out",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let rows = v.as_array().unwrap();
    assert_eq!(rows.len(), 3, "two runs and the median");
    assert_eq!(rows[0]["evaluations"], 10000);
    assert!(rows[2]["hv"].as_f64().unwrap() > 0.7);
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("f1,f2"));
    let pts: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert!(!pts.is_empty() && pts.iter().all(|p| p.len() == 2));
    let (code, out, _) = run(&[
        "bench",
        "--problem",
        "dtlz2",
        "--algorithm",
        "omopso",
        "--evaluations",
        "2000",
        "--runs",
        "1",
    ]);
    assert_eq!(code, 0);
    assert!(out.contains("dtlz2") && out.contains("med"), "{out}");
    assert_one_line_error(&["bench", "--problem", "zdt5"], "unknown problem 'zdt5'");
    assert_one_line_error(
        &[
            "bench",
            "--algorithm",
            "nsga2",
            "--evaluations",
            "200",
            "--runs",
            "1",
        ],
        "unknown algorithm 'nsga2'",
    );
    assert_one_line_error(&["bench", "--particles", "0"], "must be positive");
    assert_one_line_error(&["bench", "--threads", "0"], "must be positive");
}

#[test]
fn quality_on_contacts_from_a_file() {
    let scratch = Scratch::new("quality_on_contacts_from_a_file");
    let good = scratch.file(
        "contacts.json",
        br#"{ "center": [0, 0, 0], "torque_scale": 0.025, "mass": 0.1, "gravity": [0, 0, -9.81],
  "contacts": [ { "point": [0.025, 0, 0], "normal": [-1, 0, 0], "mu": 0.5, "model": "hard" },
                { "point": [0, 0.025, 0], "normal": [0, -1, 0], "mu": 0.5, "model": "soft", "gamma": 0.1 },
                { "point": [-0.025, 0, 0], "normal": [1, 0, 0], "mu": 0.5 },
                { "point": [0, -0.025, 0], "normal": [0, 1, 0], "mu": 0.5 } ] }"#,
    );
    let (code, out, err) = run(&["quality", "--contacts", good.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let get = |m: &str| {
        v.as_array()
            .unwrap()
            .iter()
            .find(|r| r["metric"] == m)
            .unwrap()
            .clone()
    };
    assert_eq!(get("stability")["status"], "ok");
    assert!(
        get("stability")["value"].as_f64().unwrap().abs() < 1e-12,
        "a square scores 0"
    );
    // 4 equatorial contacts, weight along z: m g / (k mu) = 0.981 / 2.
    assert!((get("mngf")["value"].as_f64().unwrap() - 0.4905).abs() < 1e-6);
    assert_eq!(get("force-closure")["value"], 1.0);
    let (code, out, _) = run(&[
        "quality",
        "--contacts",
        good.to_str().unwrap(),
        "--metrics",
        "stability",
        "--format",
        "table",
    ]);
    assert_eq!(code, 0);
    assert!(out.contains("stability") && !out.contains("mngf"), "{out}");
    // A metric whose status is not ok reports a null value.
    let two = scratch.file("two.json", br#"{"contacts": [{"point": [0.02, 0, 0], "normal": [-1, 0, 0], "mu": 0.5}, {"point": [-0.02, 0, 0], "normal": [1, 0, 0], "mu": 0.5}]}"#);
    let (code, out, _) = run(&[
        "quality",
        "--contacts",
        two.to_str().unwrap(),
        "--metrics",
        "stability,mngf",
        "--tasks",
        "ball:20",
    ]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v[0]["status"], "not_applicable");
    assert!(v[0]["value"].is_null());
    assert_eq!(
        v[1]["status"], "infeasible",
        "two hard contacts cannot resist torque about their axis"
    );
    assert!(v[1]["value"].is_null());
}

#[test]
fn quality_rejects_bad_contact_files() {
    let scratch = Scratch::new("quality_rejects_bad_contact_files");
    let cases: [(&str, &[u8], &str); 6] = [
        ("malformed.json", b"{ not json", "malformed.json"),
        ("zero.json", br#"{"contacts": [{"point": [0, 0, 0.01], "normal": [0, 0, 0], "mu": 0.5}]}"#, "zero normal"),
        ("mu.json", br#"{"contacts": [{"point": [0, 0, 0.01], "normal": [0, 0, 1], "mu": -0.5}]}"#, "mu = -0.5"),
        ("nan.json", br#"{"contacts": [{"point": [0, 0, 0.01], "normal": [0, 0, 1], "mu": 0.5}], "mass": -1}"#, "mass"),
        ("empty.json", br#"{"contacts": []}"#, "no contacts"),
        ("key.json", br#"{"contacts": [{"point": [0, 0, 0.01], "normal": [0, 0, 1], "mu": 0.5, "colour": 1}]}"#, "colour"),
    ];
    for (name, text, needle) in cases {
        let p = scratch.file(name, text);
        assert_one_line_error(&["quality", "--contacts", p.to_str().unwrap()], needle);
    }
    let ok = scratch.file(
        "ok1.json",
        br#"{"contacts": [{"point": [0, 0, 0.01], "normal": [0, 0, 1], "mu": 0.5}]}"#,
    );
    assert_one_line_error(
        &[
            "quality",
            "--contacts",
            ok.to_str().unwrap(),
            "--metrics",
            "bogus",
        ],
        "unknown metric 'bogus'",
    );
    assert_one_line_error(
        &[
            "quality",
            "--contacts",
            ok.to_str().unwrap(),
            "--tasks",
            "wind",
        ],
        "unknown task set",
    );
    assert_one_line_error(
        &["quality", "--contacts", "/nonexistent/c.json"],
        "/nonexistent/c.json",
    );
    // A task set too large to allocate was an abort; now the limit is named.
    let huge = ["quality", "--contacts", ok.to_str().unwrap(), "--tasks"];
    assert_one_line_error(&[&huge[..], &["ball:100000000000"]].concat(), "N <= 10000");
}

/// Bad `plan` numbers and settings: the checks' own messages (negative numbers are values,
/// not unknown flags), exit code 2.
#[test]
fn plan_bad_settings_give_one_line_errors() {
    fn plan<'a>(extra: &[&'a str]) -> Vec<&'a str> {
        [&["plan", "--no-db", "--quiet"][..], extra].concat()
    }
    assert_one_line_error(&plan(&["--object-scale", "-1"]), "scale must be positive");
    assert_one_line_error(&plan(&["--mass", "-0.5"]), "mass must be positive");
    assert_one_line_error(
        &plan(&["--mu", "-0.1"]),
        "friction coefficient must be >= 0",
    );
    assert_one_line_error(
        &plan(&["--objectives", ","]),
        "invalid settings: a grasp problem needs at least one objective",
    );
    assert_one_line_error(&plan(&["--tasks", "ball:10001"]), "N <= 10000");
    // Fewer than the 12 signed axes would leave a direction of force or torque out.
    assert_one_line_error(&plan(&["--tasks", "ball:11"]), "12 <= N");
}

#[cfg(feature = "qhull")]
#[test]
fn quality_linearised_epsilon_with_qhull() {
    let scratch = Scratch::new("quality_linearised_epsilon_with_qhull");
    let f = scratch.file(
        "lin.json",
        br#"{"contacts": [
            {"point": [0.03, 0, 0.01], "normal": [-1, 0, 0], "mu": 0.5},
            {"point": [0, 0.03, -0.01], "normal": [0, -1, 0], "mu": 0.5},
            {"point": [-0.03, 0, 0.01], "normal": [1, 0, 0], "mu": 0.5},
            {"point": [0, -0.03, -0.01], "normal": [0, 1, 0], "mu": 0.5}]}"#,
    );
    let (code, out, err) = run(&[
        "quality",
        "--contacts",
        f.to_str().unwrap(),
        "--metrics",
        "epsilon-l1,epsilon-l1-lin",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let exact = v[0]["value"].as_f64().unwrap();
    let lin = v[1]["value"].as_f64().unwrap();
    assert!(
        lin > 0.0 && lin <= exact * (1.0 + 1e-6),
        "linearised {lin} <= exact {exact}"
    );
}

#[test]
fn plan_without_a_feasible_grasp_says_why() {
    let plan = |extra: &[&str]| {
        let mut args = vec![
            "plan",
            "--object",
            "cube",
            "--no-db",
            "--quiet",
            "--iterations",
            "1",
        ];
        args.extend_from_slice(extra);
        let (code, out, err) = run(&args);
        assert_eq!(code, 0, "{err}");
        out
    };
    // Two particles, one iteration, the fingertips where the joint angles put them: fewer
    // than three fingertips touch. (Closing fingers start from the open hand, which touches
    // with all five.)
    let out = plan(&["--particles", "2", "--seed", "5", "--contact-mode", "paper"]);
    assert!(out.contains("(0 feasible)"), "{out}");
    assert!(
        out.contains("no feasible grasp: the least infeasible is shown ("),
        "{out}"
    );
    assert!(
        out.contains(" fingertip contacts, at least 3 needed;"),
        "{out}"
    );
    // It suggests what else to try: the searched wrist from a fixed one, and back.
    assert!(out.contains("try other seeds (--seed), other approaches (--approach) or the searched wrist (--wrist free)"), "{out}");
    let out = plan(&["--particles", "2", "--seed", "3", "--wrist", "free"]);
    assert!(out.contains("(0 feasible)"), "{out}");
    assert!(
        out.contains("the fixed wrist (--wrist fixed) from some --approach"),
        "{out}"
    );
    // Three particles of the searched wrist, one at the open hand placed at the default
    // approach: fingertips on too few sides to hold the cube's weight in every direction.
    // (A touching link is named by the unit test of the reasons.)
    let out = plan(&["--particles", "3", "--seed", "5", "--wrist", "free"]);
    assert!(
        out.contains("mngf infeasible: some task wrench cannot be resisted"),
        "{out}"
    );
    // A run with feasible grasps says nothing of the kind.
    let (code, out, _) = run(&[
        "plan",
        "--no-db",
        "--quiet",
        "--iterations",
        "5",
        "--particles",
        "30",
    ]);
    assert_eq!(code, 0);
    assert!(
        !out.contains("(0 feasible)") && !out.contains("no feasible grasp"),
        "{out}"
    );
}

/// `--approach auto` (the default): the palm faces down a mesh (resting z up) and the barrel,
/// and 45 degrees down the other built-in shapes; an explicit direction is taken as given.
#[test]
fn default_approach_is_straight_down_for_meshes_and_the_barrel() {
    let scratch = Scratch::new("default_approach_is_straight_down_for_meshes_and_the_barrel");
    let banana = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/objects/011_banana.stl");
    let out = scratch.file("approach.json", b"");
    let palm_z = |extra: &[&str]| {
        let o = out.to_str().unwrap();
        let mut args = vec!["plan", "--particles", "8", "--iterations", "1", "--no-db"];
        args.extend_from_slice(&["--quiet", "--objectives", "stability", "--out", o]);
        args.extend_from_slice(extra);
        let (code, _, err) = run(&args);
        assert_eq!(code, 0, "{err}");
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
        let q: Vec<f64> = v["grasps"][0]["wrist"]["quat_wxyz"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let (w, x, y, z) = (q[0], q[1], q[2], q[3]);
        [
            2.0 * (x * z + w * y),
            2.0 * (y * z - w * x),
            1.0 - 2.0 * (x * x + y * y),
        ]
    };
    let near = |a: [f64; 3], b: [f64; 3]| (0..3).all(|i| (a[i] - b[i]).abs() < 1e-12);
    let h = std::f64::consts::FRAC_1_SQRT_2;
    assert!(near(palm_z(&["--object", banana]), [0.0, 0.0, -1.0]));
    assert!(near(palm_z(&["--object", "cube"]), [0.0, h, -h]));
    assert!(near(palm_z(&["--object", "sphere"]), [0.0, h, -h]));
    assert!(near(palm_z(&["--object", "barrel"]), [0.0, 0.0, -1.0]));
    let given = palm_z(&["--object", banana, "--approach", "0,1,-1"]);
    assert!(near(given, [0.0, h, -h]), "{given:?}");
    assert!(near(
        palm_z(&["--object", "cube", "--approach=1,0,0"]),
        [1.0, 0.0, 0.0]
    ));
}
