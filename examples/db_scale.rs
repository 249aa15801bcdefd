//! Scale of the grasp database: store 100,000 grasps with 8 metrics each in one run, grow the
//! file to 1,000,000 grasps, report its size, and time `db grasps --where ...` over it.
//!
//! `cargo run --release --example db_scale [-- GRASPS]` (default 1,000,000; CI runs 200,000).
//! Targets (issue #6): 100,000 grasps stored in at most 2 s; the filtered query over
//! 1,000,000 grasps in at most 1 s.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use graspswarm::db::{
    Database, GraspQuery, GraspRecord, HandRecord, MetricRecord, ObjectRecord, RunRecord,
    WristRecord,
};
use graspswarm::hand::human::human_hand;
use graspswarm::object::Object;
use graspswarm::quality::input::{ContactEntry, ContactsFile};
use rand::{RngExt, SeedableRng};
use std::f64::consts::FRAC_1_SQRT_2;
use std::time::Instant;

const BATCH: usize = 100_000;

fn synthetic(rng: &mut rand_xoshiro::Xoshiro256PlusPlus, names: &[String]) -> GraspRecord {
    let contacts = (0..5)
        .map(|k| {
            let (a, b): (f64, f64) = (
                rng.random_range(0.0..std::f64::consts::TAU),
                rng.random_range(-1.0..1.0),
            );
            let r = (1.0 - b * b).sqrt();
            let n = [r * a.cos(), r * a.sin(), b];
            ContactEntry {
                point: [0.025 * n[0], 0.025 * n[1], 0.025 * n[2]],
                normal: [-n[0], -n[1], -n[2]],
                mu: 0.5,
                model: "hard".into(),
                gamma: None,
                finger: Some(k),
            }
        })
        .collect();
    let stability: f64 = rng.random_range(0.0..0.6);
    let z: f64 = rng.random_range(-2.0..2.0);
    let mngf = (0.5 + 0.8 * z).exp();
    GraspRecord {
        id: None,
        run: None,
        hand: None,
        object: None,
        dofs: (0..15).map(|_| rng.random_range(0.0..1.5)).collect(),
        wrist: WristRecord {
            xyz: [0.0, 0.07, rng.random_range(0.05..0.07)],
            quat_wxyz: [0.0, -FRAC_1_SQRT_2, FRAC_1_SQRT_2, 0.0],
        },
        quality_input: ContactsFile {
            center: Some([0.0; 3]),
            torque_scale: Some(0.025),
            mass: Some(0.1),
            gravity: Some([0.0, 0.0, -9.81]),
            contacts,
        },
        fingers: ["thumb", "index", "middle", "ring", "little"]
            .iter()
            .map(|s| s.to_string())
            .collect(),
        feasible: true,
        violation: 0.0,
        objectives: vec![stability, mngf],
        pareto_rank: 0,
        metrics: names
            .iter()
            .enumerate()
            .map(|(i, n)| MetricRecord {
                metric: n.clone(),
                value: Some(match i {
                    0 => stability,
                    1 => mngf,
                    _ => rng.random_range(0.0..1.0),
                }),
                status: "ok".into(),
            })
            .collect(),
    }
}

fn main() {
    let total: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1_000_000);
    if let Some(p) = std::env::var_os("DB_SCALE_QUERY") {
        // Query an existing file only.
        let db = Database::open_read_only(&p).unwrap();
        let n: i64 = db
            .connection()
            .query_row("SELECT count(*) FROM grasps", [], |r| r.get(0))
            .unwrap();
        query(&db, n as usize);
        return;
    }
    let dir = std::env::temp_dir().join(format!("graspswarm-db-scale-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("scale.db");
    let mut db = Database::open(&path).unwrap();
    let hand = HandRecord::from_hand(&human_hand(), None);
    let object = ObjectRecord::from_object(&Object::builtin("sphere").unwrap()).unwrap();
    let mut names: Vec<String> = graspswarm::quality::metric_names()
        .iter()
        .map(|s| s.to_string())
        .collect();
    while names.len() < 8 {
        names.push(format!("synthetic-{}", names.len()));
    }
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(7);
    let mut stored = 0;
    let mut first = None;
    while stored < total {
        let n = BATCH.min(total - stored);
        let grasps: Vec<GraspRecord> = (0..n).map(|_| synthetic(&mut rng, &names)).collect();
        let run = db
            .begin_run(
                &RunRecord {
                    version: "scale".into(),
                    command: "db_scale".into(),
                    config: "{}".into(),
                    seed: 7,
                    algorithm: "synthetic".into(),
                    particles: n,
                    iterations: 0,
                    objectives: vec!["stability".into(), "mngf".into()],
                    reference: None,
                },
                &hand,
                &object,
            )
            .unwrap();
        let t = Instant::now();
        let s = db.finish_run(run, &grasps, n, 0.0).unwrap();
        let secs = t.elapsed().as_secs_f64();
        assert_eq!(s.new, n);
        first.get_or_insert(secs);
        stored += n;
        eprintln!("{stored:>9} grasps stored ({n} in {secs:.3} s)");
    }
    println!(
        "store {BATCH} grasps x {} metrics in one transaction: {:.3} s (target 2 s)",
        names.len(),
        first.unwrap_or_default()
    );
    drop(db);
    let db = Database::open(&path).unwrap();
    db.connection()
        .execute_batch("PRAGMA wal_checkpoint(TRUNCATE);")
        .unwrap();
    let size = std::fs::metadata(&path).unwrap().len();
    println!(
        "file of {stored} grasps: {:.0} MB ({:.0} bytes per grasp)",
        size as f64 / 1e6,
        size as f64 / stored as f64
    );
    query(&db, stored);
    plots(&db, &dir);
    drop(db);
    if std::env::var_os("KEEP").is_some() {
        eprintln!("kept {}", path.display());
    } else {
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

/// Time figures over the first run's 100,000 grasps: the metric matrix and a front.
fn plots(db: &Database, dir: &std::path::Path) {
    use graspswarm::plot::{render, FrontFigure, FrontSeries, MetricsFigure, Size};
    let t = Instant::now();
    let table = db
        .grasps(&GraspQuery {
            run: Some(1),
            ..Default::default()
        })
        .unwrap();
    let names = ["stability", "mngf", "epsilon-l1", "sigma-min"];
    let cols: Vec<usize> = names.iter().map(|n| table.column(n).unwrap()).collect();
    let rows: Vec<Vec<Option<f64>>> = table
        .rows
        .iter()
        .map(|r| cols.iter().map(|c| r[*c].as_f64()).collect())
        .collect();
    let n = rows.len();
    let fig = MetricsFigure {
        title: "metrics".into(),
        names: names.iter().map(|s| s.to_string()).collect(),
        rows,
        max_points: 20_000,
    };
    render(&fig, &dir.join("metrics.png"), Size::default()).unwrap();
    println!(
        "plot metrics (4 x 4 matrix) of {n} grasps from the database: {:.3} s (target 2 s)",
        t.elapsed().as_secs_f64()
    );
    let t = Instant::now();
    let front: Vec<Vec<f64>> = table
        .rows
        .iter()
        .map(|r| vec![r[cols[0]].as_f64().unwrap(), r[cols[1]].as_f64().unwrap()])
        .collect();
    let nd = graspswarm::benchmarks::nondominated(&front);
    let fig = FrontFigure {
        title: "front".into(),
        labels: vec!["stability".into(), "mngf".into()],
        series: vec![FrontSeries {
            name: "synthetic".into(),
            front: nd,
            dominated: front,
        }],
        reference: None,
    };
    render(&fig, &dir.join("front.png"), Size::default()).unwrap();
    println!(
        "plot front of {n} grasps: {:.3} s (target 2 s)",
        t.elapsed().as_secs_f64()
    );
}

/// Time the filtered listing, as `db grasps --where` runs it (query and table text).
fn query(db: &Database, stored: usize) {
    let filter = "mngf < 2 and stability < 0.1";
    for round in 0..2 {
        let t = Instant::now();
        let table = db
            .grasps(&GraspQuery {
                filter: Some(filter.into()),
                ..Default::default()
            })
            .unwrap();
        let text = table.to_text();
        let secs = t.elapsed().as_secs_f64();
        if round == 1 {
            println!(
                "db grasps --where '{filter}' over {stored} grasps: {} rows ({} MB of table) in {secs:.3} s (target 1 s)",
                table.rows.len(),
                text.len() / 1_000_000
            );
        }
    }
    let t = Instant::now();
    let table = db
        .grasps(&GraspQuery {
            filter: Some("mngf < 0.5 and stability < 0.01".into()),
            ..Default::default()
        })
        .unwrap();
    println!(
        "db grasps --where 'mngf < 0.5 and stability < 0.01': {} rows in {:.3} s",
        table.rows.len(),
        t.elapsed().as_secs_f64()
    );
}
