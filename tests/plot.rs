//! Every figure kind renders from a small database (or a bench CSV) into PNG and SVG of the
//! requested size, and is not blank; bad requests fail with one line and exit code 2.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::Command;

fn exe() -> &'static str {
    env!("CARGO_BIN_EXE_graspswarm")
}

fn run(args: &[&str]) -> String {
    let out = Command::new(exe()).args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// Fraction of pixels that are not the white background.
fn ink(png: &Path, w: u32, h: u32) -> f64 {
    let img = image::open(png).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (w, h), "{}", png.display());
    let ink = img.pixels().filter(|p| p.0 != [255, 255, 255]).count();
    ink as f64 / (w * h) as f64
}

fn svg_check(svg: &Path, w: u32, h: u32) -> usize {
    let text = std::fs::read_to_string(svg).unwrap();
    assert!(
        text.contains(&format!("width=\"{w}\"")) && text.contains(&format!("height=\"{h}\"")),
        "{}",
        &text[..200.min(text.len())]
    );
    assert!(text.contains("<text"), "no text in {}", svg.display());
    [
        "<circle",
        "<line",
        "<polyline",
        "<path",
        "<polygon",
        "<rect",
    ]
    .iter()
    .map(|t| text.matches(t).count())
    .sum()
}

fn fixture(name: &str) -> (PathBuf, PathBuf) {
    let d = std::env::temp_dir().join(format!("graspswarm-plot-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let db = d.join("g.db");
    let s = db.to_str().unwrap();
    for (seed, object) in [("1", "sphere"), ("2", "sphere"), ("3", "barrel")] {
        run(&[
            "plan",
            "--db",
            s,
            "--particles",
            "60",
            "--iterations",
            "20",
            "--threads",
            "1",
            "--quiet",
            "--seed",
            seed,
            "--object",
            object,
        ]);
    }
    run(&[
        "plan",
        "--db",
        s,
        "--particles",
        "40",
        "--iterations",
        "10",
        "--threads",
        "1",
        "--quiet",
        "--seed",
        "4",
        "--objectives",
        "stability,mngf,isotropy",
        "--object",
        "cube",
    ]);
    (d, db)
}

#[test]
fn every_kind_renders_to_png_and_svg() {
    let (d, db) = fixture("kinds");
    let s = db.to_str().unwrap();
    let kinds: Vec<(&str, Vec<&str>, f64)> = vec![
        ("front", vec!["--run", "1"], 0.01),
        ("front-three", vec!["--run", "4"], 0.01),
        ("front-object", vec!["--object", "sphere"], 0.01),
        ("convergence", vec![], 0.01),
        ("grasp", vec!["--grasp", "1"], 0.03),
        (
            "grasp-iso",
            vec!["--grasp", "2", "--views", "iso,3d:120:-20"],
            0.03,
        ),
        (
            "snapshots",
            vec!["--run", "1", "--iterations", "5,10,20"],
            0.03,
        ),
        ("metrics", vec!["--where", "feasible = 1"], 0.02),
    ];
    for (name, extra, min_ink) in &kinds {
        let kind = name.split('-').next().unwrap();
        for (ext, w, h) in [("png", 900u32, 640u32), ("svg", 1000, 750)] {
            let out = d.join(format!("{name}.{ext}"));
            let mut args = vec!["plot", kind, "--db", s, "-o", out.to_str().unwrap()];
            let (ws, hs) = (w.to_string(), h.to_string());
            if ext == "png" {
                args.extend(["--width", &ws, "--height", &hs]);
            }
            args.extend(extra.iter().copied());
            let said = run(&args);
            assert!(said.contains("wrote"), "{said}");
            if ext == "png" {
                let f = ink(&out, w, h);
                assert!(f > *min_ink && f < 0.9, "{name}: ink {f}");
            } else {
                let shapes = svg_check(&out, w, h);
                assert!(shapes > 20, "{name}: {shapes} shapes");
            }
        }
    }
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn bench_front_csv_with_its_true_front() {
    let d = std::env::temp_dir().join(format!("graspswarm-plot-csv-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let csv = d.join("zdt1.csv");
    run(&[
        "bench",
        "--problem",
        "zdt1",
        "--evaluations",
        "2000",
        "--runs",
        "1",
        "--front-out",
        csv.to_str().unwrap(),
    ]);
    let png = d.join("zdt1.png");
    run(&[
        "plot",
        "front",
        "--csv",
        csv.to_str().unwrap(),
        "--problem",
        "zdt1",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert!(ink(&png, 1000, 750) > 0.01);
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn bad_plot_requests_fail_cleanly() {
    let (d, db) = fixture("bad");
    let s = db.to_str().unwrap();
    let out_bmp = d.join("x.bmp");
    let missing = d.join("no/such/folder/x.png");
    for args in [
        vec![
            "plot",
            "front",
            "--db",
            s,
            "--run",
            "1",
            "-o",
            out_bmp.to_str().unwrap(),
        ],
        vec!["plot", "front", "--db", s, "--run", "99"],
        vec![
            "plot", "grasp", "--db", s, "--grasp", "1", "--views", "sideways",
        ],
        vec![
            "plot", "grasp", "--db", s, "--grasp", "1", "--views", "3d:0:95",
        ],
        vec!["plot", "grasp", "--db", s, "--grasp", "100000"],
        vec![
            "plot",
            "snapshots",
            "--db",
            s,
            "--run",
            "1",
            "--iterations",
            "500",
        ],
        vec![
            "plot",
            "metrics",
            "--db",
            s,
            "--metrics",
            "stability,beauty",
        ],
        vec![
            "plot",
            "front",
            "--db",
            s,
            "--run",
            "1",
            "-o",
            missing.to_str().unwrap(),
        ],
        vec!["plot", "front", "--db", s, "--run", "1", "--width", "10"],
    ] {
        let out = Command::new(exe()).args(&args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.starts_with("error: ") && err.trim().lines().count() == 1,
            "{args:?}: {err}"
        );
    }
    std::fs::remove_dir_all(&d).unwrap();
}

/// Without a run, `plot front` and `plot snapshots` draw the latest done run (the same picture
/// as `--run` of it), and `db show` and `plot grasp` the best grasp of that run: no grasp it stored has a smaller violation, or
/// the same violation and a smaller first objective.
#[test]
fn the_latest_run_is_the_default() {
    let (d, db) = fixture("latest");
    let s = db.to_str().unwrap();
    let sphere = [
        "--particles",
        "40",
        "--iterations",
        "10",
        "--seed",
        "5",
        "--quiet",
    ];
    run(&[&["plan", "--db", s][..], &sphere].concat());
    let (by_id, latest) = (d.join("run5.png"), d.join("latest.png"));
    let by_id_args = ["plot", "front", "--db", s, "--run", "5", "-o"];
    run(&[&by_id_args[..], &[by_id.to_str().unwrap()]].concat());
    run(&["plot", "front", "--db", s, "-o", latest.to_str().unwrap()]);
    let png = |p: &Path| std::fs::read(p).unwrap();
    assert_eq!(png(&by_id), png(&latest));
    let shown = run(&["db", "show", s]);
    let head = shown.lines().next().unwrap();
    assert!(head.contains(", run 5 ("), "{head}");
    let id: i64 = head["grasp ".len()..head.find(':').unwrap()]
        .parse()
        .unwrap();
    let json = run(&["db", "export", s, "--format", "json", "--run", "5"]);
    let grasps: Vec<serde_json::Value> = serde_json::from_str(&json).unwrap();
    let key = |g: &serde_json::Value| {
        let v = g["violation"].as_f64().unwrap();
        (v, g["objectives"][0].as_f64().unwrap())
    };
    let shown_key = key(grasps.iter().find(|g| g["id"] == id).unwrap());
    assert!(grasps.len() > 1);
    for g in &grasps {
        assert!(
            key(g) >= shown_key,
            "{:?} better than {shown_key:?}",
            key(g)
        );
    }
    // `plot grasp` draws that grasp, `plot snapshots` that run.
    let id = id.to_string();
    let pictures = |kind: &str, chosen: &[&str], extra: &[&str]| {
        let (a, b) = (
            d.join(format!("{kind}-a.png")),
            d.join(format!("{kind}-b.png")),
        );
        let base = ["plot", kind, "--db", s];
        run(&[&base[..], &["-o", a.to_str().unwrap()], chosen, extra].concat());
        run(&[&base[..], &["-o", b.to_str().unwrap()], extra].concat());
        assert_eq!(png(&a), png(&b), "{kind}");
    };
    pictures("grasp", &["--grasp", &id], &[]);
    pictures("snapshots", &["--run", "5"], &["--iterations", "1,5,10"]);
    std::fs::remove_dir_all(&d).unwrap();
}
