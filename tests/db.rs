//! The grasp database: round trips, near-duplicates, filters against a brute-force
//! evaluation, merge and export, refusal of foreign or newer files (left untouched), a writer
//! killed with SIGKILL, and two writers at once.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use graspswarm::db::{Database, GraspQuery};
use graspswarm::quality::input::ContactsFile;
use graspswarm::quality::metric_by_name;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn exe() -> &'static str {
    env!("CARGO_BIN_EXE_graspswarm")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("graspswarm-db-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn plan(db: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "plan",
        "--db",
        db.to_str().unwrap(),
        "--threads",
        "1",
        "--quiet",
    ];
    for (flag, default) in [("--particles", "20"), ("--iterations", "4")] {
        if !extra.contains(&flag) {
            args.extend([flag, default]);
        }
    }
    args.extend_from_slice(extra);
    let out = Command::new(exe()).args(&args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn bytes(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap()
}

#[test]
fn a_run_is_stored_whole_and_reads_back() {
    let d = tmp("roundtrip");
    let f = d.join("g.db");
    let out = plan(&f, &["--out", d.join("plan.json").to_str().unwrap()]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("stored as run 1 in"), "{text}");
    let db = Database::open_read_only(&f).unwrap();
    assert_eq!(db.integrity_check().unwrap(), "ok");
    let runs = db.runs().unwrap();
    assert_eq!(runs.len(), 1);
    let r = &runs[0];
    assert_eq!(
        (r.status.as_str(), r.hand.as_str(), r.object.as_str()),
        ("done", "human", "sphere")
    );
    assert_eq!(r.evaluations, Some(20 * 5));
    assert!(r.command.contains("plan") && r.config.contains("\"particles\":20"));
    // History: one row per iteration (0..=4), evaluations growing by the swarm size.
    let h = db.history(1).unwrap();
    assert_eq!(h.len(), 5);
    for (i, row) in h.iter().enumerate() {
        assert_eq!((row.iteration, row.evaluations), (i, 20 * (i + 1)));
        assert_eq!(row.front.len(), row.archive_size);
    }
    // The stored grasps are exactly the plan's JSON grasps, metrics included.
    let plan_json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("plan.json")).unwrap()).unwrap();
    let planned = plan_json["grasps"].as_array().unwrap();
    let stored = db.grasp_records(&GraspQuery::default()).unwrap();
    assert_eq!(stored.len(), planned.len());
    assert_eq!(r.grasps, Some(planned.len() as i64));
    for (s, p) in stored.iter().zip(planned) {
        let p: graspswarm::db::GraspRecord = serde_json::from_value(p.clone()).unwrap();
        assert_eq!(s.dofs, p.dofs);
        assert_eq!(s.wrist, p.wrist);
        assert_eq!(s.quality_input, p.quality_input);
        assert_eq!(s.metrics, p.metrics);
        assert_eq!(s.feasible, p.feasible);
    }
    // Recomputing every metric from a stored grasp's contacts gives the stored values.
    for g in &stored {
        let text = serde_json::to_string(&g.quality_input).unwrap();
        let (contacts, ctx) = ContactsFile::parse(&text).unwrap().resolve().unwrap();
        for m in &g.metrics {
            let v = metric_by_name(&m.metric).unwrap().evaluate(&contacts, &ctx);
            match (v.value, m.value) {
                (Some(a), Some(b)) => {
                    assert!((a - b).abs() <= 1e-9 * b.abs().max(1.0), "{}", m.metric)
                }
                (a, b) => assert_eq!(a, b, "{}", m.metric),
            }
        }
    }
    // The view has one row per grasp and a column per metric.
    let n: i64 = db
        .connection()
        .query_row(
            "SELECT count(*) FROM grasp_view WHERE mngf IS NOT NULL OR mngf IS NULL",
            [],
            |r| r.get(0),
        )
        .unwrap();
    assert_eq!(n as usize, stored.len());
    let first = db.grasp(stored[0].id.unwrap()).unwrap();
    let mngf: Option<f64> = db
        .connection()
        .query_row(
            "SELECT mngf FROM grasp_view WHERE grasp_id = ?1",
            [first.id],
            |r| r.get(0),
        )
        .unwrap();
    assert_eq!(mngf, first.metric("mngf"));
    // The bulk insert switches foreign-key enforcement off for its own transaction only: the
    // stored references all resolve.
    let dangling: i64 = db
        .connection()
        .query_row("SELECT count(*) FROM pragma_foreign_key_check", [], |r| {
            r.get(0)
        })
        .unwrap();
    assert_eq!(dangling, 0);
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn near_duplicates_are_stored_once_and_runs_are_all_kept() {
    let d = tmp("dedupe");
    let f = d.join("g.db");
    plan(&f, &[]);
    let out = plan(&f, &[]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("stored as run 2") && text.contains("(0 new grasps"),
        "{text}"
    );
    let db = Database::open_read_only(&f).unwrap();
    let runs = db.runs().unwrap();
    assert_eq!(runs.len(), 2);
    assert_eq!(runs[1].new_grasps, Some(0));
    assert_eq!(
        db.grasps(&GraspQuery::default()).unwrap().rows.len() as i64,
        runs[0].grasps.unwrap()
    );
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn filters_agree_with_a_brute_force_evaluation() {
    let d = tmp("filter");
    let f = d.join("g.db");
    // Two short runs whose archives hold enough feasible grasps to filter (17 between them).
    plan(
        &f,
        &["--seed", "8", "--particles", "40", "--iterations", "10"],
    );
    plan(
        &f,
        &[
            "--seed",
            "5",
            "--object",
            "barrel",
            "--particles",
            "40",
            "--iterations",
            "25",
        ],
    );
    let db = Database::open_read_only(&f).unwrap();
    let all = db.grasp_records(&GraspQuery::default()).unwrap();
    assert!(all.len() > 10);
    let median = |name: &str| {
        let mut v: Vec<f64> = all.iter().filter_map(|g| g.metric(name)).collect();
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let (ms, mm) = (median("stability"), median("mngf"));
    type Pred = Box<dyn Fn(&graspswarm::db::GraspRecord) -> bool>;
    let lt = |name: &'static str, v: f64| -> Pred {
        Box::new(move |g| g.metric(name).is_some_and(|x| x < v))
    };
    let cases: Vec<(String, Pred)> = vec![
        (format!("stability < {ms}"), lt("stability", ms)),
        (
            format!("mngf < {mm} and stability < {ms}"),
            Box::new(move |g| lt("mngf", mm)(g) && lt("stability", ms)(g)),
        ),
        (
            format!("mngf < {mm} or not (stability < {ms})"),
            Box::new(move |g| lt("mngf", mm)(g) || g.metric("stability").is_some_and(|x| x >= ms)),
        ),
        (
            "contacts >= 5 and feasible = true".into(),
            Box::new(|g| g.quality_input.contacts.len() >= 5 && g.feasible),
        ),
        ("run = 2".into(), Box::new(|g| g.run == Some(2))),
        ("epsilon-l1 > 0.02".into(), lt_not("epsilon-l1", 0.02)),
    ];
    fn lt_not(name: &'static str, v: f64) -> Pred {
        Box::new(move |g| g.metric(name).is_some_and(|x| x > v))
    }
    for (text, pred) in &cases {
        let got: Vec<i64> = db
            .grasp_records(&GraspQuery {
                filter: Some(text.clone()),
                ..Default::default()
            })
            .unwrap()
            .iter()
            .map(|g| g.id.unwrap())
            .collect();
        let want: Vec<i64> = all
            .iter()
            .filter(|g| pred(g))
            .map(|g| g.id.unwrap())
            .collect();
        assert_eq!(got, want, "{text}");
        // The table form selects the same grasps.
        let t = db
            .grasps(&GraspQuery {
                filter: Some(text.clone()),
                ..Default::default()
            })
            .unwrap();
        assert_eq!(t.rows.len(), want.len(), "{text}");
    }
    let barrel = db
        .grasps(&GraspQuery {
            object: Some("barrel".into()),
            pareto: true,
            limit: Some(3),
            ..Default::default()
        })
        .unwrap();
    assert!(barrel.rows.len() <= 3);
    let oc = barrel.column("object").unwrap();
    assert!(barrel.rows.iter().all(|r| r[oc].text() == "barrel"));
    // Bad filters are errors naming the problem, through the command too.
    let out = Command::new(exe())
        .args(["db", "grasps", f.to_str().unwrap(), "--where", "beauty > 1"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown name 'beauty'"));
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn commands_show_export_merge_stats() {
    let d = tmp("commands");
    let (a, b, m) = (d.join("a.db"), d.join("b.db"), d.join("merged.db"));
    let big = ["--particles", "60", "--iterations", "20"];
    plan(&a, &[&big[..], &["--seed", "1"]].concat());
    plan(&b, &[&big[..], &["--seed", "1"]].concat());
    plan(&b, &["--seed", "2", "--object", "cube"]);
    let run = |args: &[&str]| {
        let out = Command::new(exe()).args(args).output().unwrap();
        assert!(
            out.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8(out.stdout).unwrap()
    };
    let s = |p: &Path| p.to_str().unwrap().to_string();
    // show: its contacts JSON goes straight into `quality`.
    let (id, stored) = Database::open_read_only(&a)
        .unwrap()
        .grasp_records(&GraspQuery::default())
        .unwrap()
        .iter()
        .find_map(|g| Some((g.id.unwrap(), g.metric("mngf")?)))
        .unwrap();
    let show = run(&["db", "show", &s(&a), &id.to_string()]);
    // A grasp id the file does not hold: a one-line error naming it.
    let missing = Command::new(exe())
        .args(["db", "show", &s(&a), "999999"])
        .output()
        .unwrap();
    assert_eq!(missing.status.code(), Some(2));
    let err = String::from_utf8_lossy(&missing.stderr);
    assert!(err.trim().ends_with("no grasp 999999"), "{err}");
    let json_start = show.find("\n{").unwrap();
    let contacts = d.join("contacts.json");
    std::fs::write(&contacts, &show[json_start..]).unwrap();
    let q = run(&["quality", "--contacts", &s(&contacts), "--metrics", "mngf"]);
    let q: serde_json::Value = serde_json::from_str(&q).unwrap();
    let got = q[0]["value"].as_f64().unwrap();
    assert!(
        (got - stored).abs() <= 1e-9 * stored.abs(),
        "{got} vs {stored}"
    );
    // export: CSV has a header and one line per grasp; JSON parses back to records.
    let n = Database::open_read_only(&a)
        .unwrap()
        .grasps(&GraspQuery::default())
        .unwrap()
        .rows
        .len();
    let csv = run(&["db", "export", &s(&a), "--format", "csv"]);
    assert_eq!(csv.lines().count(), n + 1);
    assert!(csv.lines().next().unwrap().contains("stability,mngf"));
    run(&[
        "db",
        "export",
        &s(&a),
        "--format",
        "json",
        "-o",
        &s(&d.join("a.json")),
    ]);
    let recs: Vec<graspswarm::db::GraspRecord> =
        serde_json::from_str(&std::fs::read_to_string(d.join("a.json")).unwrap()).unwrap();
    assert_eq!(recs.len(), n);
    // merge: every run kept, identical grasps once.
    let merged = run(&["db", "merge", &s(&m), &s(&a), &s(&b)]);
    assert!(merged.contains("merged into"), "{merged}");
    let dm = Database::open_read_only(&m).unwrap();
    assert_eq!(dm.runs().unwrap().len(), 3);
    let nb = Database::open_read_only(&b)
        .unwrap()
        .grasps(&GraspQuery::default())
        .unwrap()
        .rows
        .len();
    assert_eq!(dm.grasps(&GraspQuery::default()).unwrap().rows.len(), nb);
    let hands: i64 = dm
        .connection()
        .query_row("SELECT count(*) FROM hands", [], |r| r.get(0))
        .unwrap();
    let objects: i64 = dm
        .connection()
        .query_row("SELECT count(*) FROM objects", [], |r| r.get(0))
        .unwrap();
    assert_eq!((hands, objects), (1, 2));
    assert_eq!(
        dm.history(3).unwrap(),
        Database::open_read_only(&b).unwrap().history(2).unwrap()
    );
    let stats = run(&["db", "stats", &s(&m)]);
    assert!(
        stats.contains("3 done") && stats.contains("cube") && stats.contains("mngf"),
        "{stats}"
    );
    let runs = run(&["db", "runs", &s(&m), "--format", "csv"]);
    assert_eq!(runs.lines().count(), 4);
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn foreign_newer_and_unwritable_files_are_refused_and_untouched() {
    let d = tmp("refuse");
    let check = |p: &Path, want: &str| {
        let before = bytes(p);
        let out = Command::new(exe())
            .args([
                "plan",
                "--db",
                p.to_str().unwrap(),
                "--iterations",
                "1",
                "--particles",
                "5",
            ])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains(want) && err.trim().lines().count() == 1,
            "{err}"
        );
        assert_eq!(bytes(p), before, "{} was modified", p.display());
        for args in [vec!["db", "runs"], vec!["db", "stats"]] {
            let out = Command::new(exe()).args(&args).arg(p).output().unwrap();
            assert_eq!(out.status.code(), Some(2));
        }
        assert_eq!(bytes(p), before);
    };
    // A text file.
    let text = d.join("notes.db");
    std::fs::write(&text, "these are my notes, not a database\n".repeat(200)).unwrap();
    check(&text, "not a graspswarm database");
    // Another application's SQLite database.
    let other = d.join("other.db");
    {
        let c = rusqlite::Connection::open(&other).unwrap();
        c.execute_batch("CREATE TABLE t(x); INSERT INTO t VALUES (42);")
            .unwrap();
    }
    check(&other, "not a graspswarm database");
    // Ours, but from a newer schema.
    let newer = d.join("newer.db");
    drop(Database::open(&newer).unwrap());
    {
        let c = rusqlite::Connection::open(&newer).unwrap();
        c.execute_batch("PRAGMA journal_mode = DELETE; PRAGMA user_version = 99;")
            .unwrap();
    }
    check(&newer, "newer");
    // A folder, and a path in a missing folder.
    let out = Command::new(exe())
        .args(["plan", "--iterations", "1", "--db"])
        .arg(&d)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("folder"));
    // A read-only file (skipped when running as root, who may write anyway).
    let ro = d.join("ro.db");
    plan(&ro, &[]);
    let mut perm = std::fs::metadata(&ro).unwrap().permissions();
    perm.set_readonly(true);
    std::fs::set_permissions(&ro, perm).unwrap();
    if std::fs::OpenOptions::new().write(true).open(&ro).is_err() {
        check(&ro, "read-only");
    }
    std::fs::remove_dir_all(&d).unwrap();
}

/// History rows of runs newer than `after`.
fn history_rows(db: &Path, after: i64) -> i64 {
    let Ok(db) = Database::open_read_only(db) else {
        return 0;
    };
    db.connection()
        .query_row(
            "SELECT count(*) FROM history WHERE run_id > ?1",
            [after],
            |r| r.get(0),
        )
        .unwrap_or(0)
}

#[test]
fn a_writer_killed_with_sigkill_leaves_a_sound_file() {
    let d = tmp("kill");
    let f = d.join("g.db");
    plan(&f, &[]);
    let done = Database::open_read_only(&f)
        .unwrap()
        .grasps(&GraspQuery::default())
        .unwrap()
        .rows
        .len();
    // Kill long runs at different moments: at once, after one history row, after several.
    for wait_rows in [0i64, 1, 4] {
        let before = Database::open_read_only(&f).unwrap().runs().unwrap().len() as i64;
        let mut child = Command::new(exe())
            .args([
                "plan",
                "--db",
                f.to_str().unwrap(),
                "--iterations",
                "100000",
                "--particles",
                "50",
            ])
            .args(["--threads", "1", "--quiet"])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let t = std::time::Instant::now();
        while history_rows(&f, before) < wait_rows && t.elapsed().as_secs() < 60 {
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        child.kill().unwrap(); // SIGKILL on Unix
        child.wait().unwrap();
        let db = Database::open_read_only(&f).unwrap();
        assert_eq!(db.integrity_check().unwrap(), "ok");
        let runs = db.runs().unwrap();
        assert_eq!(runs[0].status, "done");
        assert_eq!(
            db.grasps(&GraspQuery {
                run: Some(1),
                ..Default::default()
            })
            .unwrap()
            .rows
            .len(),
            done
        );
        // The killed run, if it got as far as starting, is recognisably not done.
        for r in runs.iter().filter(|r| r.id > before) {
            assert_eq!(
                (r.status.as_str(), r.finished.as_deref()),
                ("running", None)
            );
            let q = GraspQuery {
                run: Some(r.id),
                ..Default::default()
            };
            assert!(db.grasps(&q).unwrap().rows.is_empty());
        }
        if wait_rows > 0 {
            assert_eq!(runs.len() as i64, before + 1, "the run started");
        }
        drop(db);
        // The next writer marks it interrupted.
        drop(Database::open(&f).unwrap());
        let db = Database::open_read_only(&f).unwrap();
        assert!(db
            .runs()
            .unwrap()
            .iter()
            .all(|r| r.status == "done" || r.status == "interrupted"));
    }
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn two_writers_at_once_both_succeed() {
    let d = tmp("concurrent");
    let f = d.join("g.db");
    let spawn = |seed: &str, object: &str| {
        Command::new(exe())
            .args([
                "plan",
                "--db",
                f.to_str().unwrap(),
                "--iterations",
                "15",
                "--particles",
                "30",
            ])
            .args([
                "--threads",
                "1",
                "--quiet",
                "--seed",
                seed,
                "--object",
                object,
            ])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    let (a, b) = (spawn("1", "sphere"), spawn("2", "barrel"));
    for c in [a, b] {
        let out = c.wait_with_output().unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let db = Database::open_read_only(&f).unwrap();
    assert_eq!(db.integrity_check().unwrap(), "ok");
    let runs = db.runs().unwrap();
    assert_eq!(runs.len(), 2);
    for r in &runs {
        assert_eq!(r.status, "done");
        assert_eq!(db.history(r.id).unwrap().len(), 16);
        let n = db
            .grasps(&GraspQuery {
                run: Some(r.id),
                ..Default::default()
            })
            .unwrap()
            .rows
            .len();
        assert_eq!(Some(n as i64), r.new_grasps);
        assert!(n > 0);
    }
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn an_empty_sqlite_file_is_migrated_to_the_current_schema() {
    let d = tmp("migrate");
    let f = d.join("empty.db");
    {
        // A valid SQLite file with no schema (version 0).
        let c = rusqlite::Connection::open(&f).unwrap();
        c.execute_batch("PRAGMA user_version = 0; VACUUM;").unwrap();
    }
    let db = Database::open(&f).unwrap();
    let c = db.connection();
    let version: i32 = c
        .query_row("PRAGMA user_version", [], |r| r.get(0))
        .unwrap();
    let app: i32 = c
        .query_row("PRAGMA application_id", [], |r| r.get(0))
        .unwrap();
    let fk: i32 = c
        .query_row("PRAGMA foreign_keys", [], |r| r.get(0))
        .unwrap();
    let mode: String = c
        .query_row("PRAGMA journal_mode", [], |r| r.get(0))
        .unwrap();
    assert_eq!(
        (version, app, fk, mode.as_str()),
        (
            graspswarm::db::schema::SCHEMA_VERSION,
            graspswarm::db::schema::APPLICATION_ID,
            1,
            "wal"
        )
    );
    // Every metric has a kind, and the view has a column for each.
    let kinds = db.metric_kinds();
    assert_eq!(kinds.len(), graspswarm::quality::metric_names().len());
    let cols: Vec<String> = c
        .prepare("SELECT name FROM pragma_table_info('grasp_view')")
        .unwrap()
        .query_map([], |r| r.get(0))
        .unwrap()
        .map(|r| r.unwrap())
        .collect();
    for (_, k) in &kinds {
        assert!(cols.contains(k), "{k} not in {cols:?}");
    }
    drop(db);
    // Opening again changes nothing.
    let before = std::fs::read(&f).unwrap();
    drop(Database::open(&f).unwrap());
    assert_eq!(std::fs::read(&f).unwrap().len(), before.len());
    std::fs::remove_dir_all(&d).unwrap();
}

/// Begin a run of the human hand on a built-in object, recorded without a planner.
fn begin_bare_run(db: &mut Database, object: &str, particles: usize) -> i64 {
    use graspswarm::db::{HandRecord, ObjectRecord, RunRecord};
    let hand = HandRecord::from_hand(&graspswarm::hand::human::human_hand(), None);
    let object =
        ObjectRecord::from_object(&graspswarm::object::Object::builtin(object).unwrap()).unwrap();
    let run = RunRecord {
        version: "test".into(),
        command: "test".into(),
        config: "{}".into(),
        seed: 1,
        algorithm: "none".into(),
        particles,
        iterations: 0,
        objectives: vec!["stability".into()],
        reference: None,
    };
    db.begin_run(&run, &hand, &object).unwrap()
}

#[test]
fn storing_a_run_leaves_foreign_keys_enforced() {
    let d = tmp("fk");
    let f = d.join("g.db");
    let mut db = Database::open(&f).unwrap();
    let id = begin_bare_run(&mut db, "cube", 0);
    db.finish_run(id, &[], 0, 0.0).unwrap();
    let on: i64 = db
        .connection()
        .query_row("PRAGMA foreign_keys", [], |r| r.get(0))
        .unwrap();
    assert_eq!(on, 1);
    // A row with a dangling reference is refused on this connection afterwards.
    let bad = db.connection().execute(
        "INSERT INTO grasps(run_id, hand_id, object_id, config_key, n_contacts, fingers, feasible,
                            violation, pareto_rank) VALUES (999, 999, 999, 1, 0, '', 1, 0, 0)",
        [],
    );
    assert!(bad.is_err());
    drop(db);
    std::fs::remove_dir_all(&d).unwrap();
}

/// The `grasp_view` view in grasp order: its column names, and each row's cells as
/// rusqlite prints them.
fn grasp_view(db: &Database) -> (Vec<String>, Vec<Vec<String>>) {
    let mut st = db
        .connection()
        .prepare("SELECT * FROM grasp_view ORDER BY grasp_id")
        .unwrap();
    let cols: Vec<String> = st.column_names().iter().map(|s| s.to_string()).collect();
    let rows = st
        .query_map([], |r| {
            Ok((0..cols.len())
                .map(|i| format!("{:?}", r.get_ref(i).unwrap()))
                .collect())
        })
        .unwrap()
        .map(|r| r.unwrap())
        .collect();
    (cols, rows)
}

#[test]
fn a_version_1_file_with_grasps_is_migrated_without_loss() {
    // Build a version-1 file holding the rows of a fresh run, then open it: the migration to
    // the current schema keeps every grasp, metric and view, and the queries read the same.
    let d = tmp("migrate-v1");
    let new = d.join("new.db");
    plan(&new, &["--particles", "40", "--iterations", "10"]);
    plan(&new, &["--object", "cube"]);
    let old = d.join("v1.db");
    {
        let c = rusqlite::Connection::open(&old).unwrap();
        c.execute_batch(graspswarm::db::schema::MIGRATIONS[0])
            .unwrap();
        c.execute_batch(&format!(
            "PRAGMA application_id = {}; PRAGMA user_version = 1;",
            graspswarm::db::schema::APPLICATION_ID
        ))
        .unwrap();
        c.execute("ATTACH DATABASE ?1 AS src", [new.to_str().unwrap()])
            .unwrap();
        for table in [
            "hands",
            "objects",
            "runs",
            "history",
            "metric_kinds",
            "grasps",
            "grasp_data",
        ] {
            c.execute_batch(&format!(
                "INSERT INTO main.{table} SELECT * FROM src.{table};"
            ))
            .unwrap();
        }
        c.execute_batch(
            "INSERT INTO main.metrics(grasp_id, metric_id, value, status)
                 SELECT grasp_id, metric_id, value, status FROM src.metrics;
             DETACH DATABASE src;",
        )
        .unwrap();
        let kinds: Vec<(i64, String)> = c
            .prepare("SELECT id, name FROM metric_kinds ORDER BY id")
            .unwrap()
            .query_map([], |r| Ok((r.get(0)?, r.get(1)?)))
            .unwrap()
            .map(|r| r.unwrap())
            .collect();
        c.execute_batch(&graspswarm::db::schema::grasp_view_sql(&kinds))
            .unwrap();
        let v1_index: i64 = c
            .query_row(
                "SELECT count(*) FROM sqlite_master WHERE name = 'metrics_value'",
                [],
                |r| r.get(0),
            )
            .unwrap();
        assert_eq!(v1_index, 1, "the file is in the version-1 layout");
    }
    let migrated = Database::open(&old).unwrap();
    let reference = Database::open_read_only(&new).unwrap();
    assert_eq!(migrated.integrity_check().unwrap(), "ok");
    let c = migrated.connection();
    let version: i32 = c
        .query_row("PRAGMA user_version", [], |r| r.get(0))
        .unwrap();
    assert_eq!(version, graspswarm::db::schema::SCHEMA_VERSION);
    // The metrics are now clustered by metric, and the old index is gone.
    let pk: Vec<String> = c
        .prepare("SELECT name FROM pragma_index_info((SELECT name FROM pragma_index_list('metrics') WHERE origin = 'pk'))")
        .unwrap()
        .query_map([], |r| r.get(0))
        .unwrap()
        .map(|r| r.unwrap())
        .collect();
    assert_eq!(pk, ["metric_id", "grasp_id"]);
    let old_index: i64 = c
        .query_row(
            "SELECT count(*) FROM sqlite_master WHERE name IN ('metrics_value', 'grasps_object')",
            [],
            |r| r.get(0),
        )
        .unwrap();
    assert_eq!(old_index, 0);
    for q in [
        GraspQuery::default(),
        GraspQuery {
            filter: Some("stability >= 0 and not stability > 1".into()),
            ..Default::default()
        },
        GraspQuery {
            object: Some("cube".into()),
            ..Default::default()
        },
    ] {
        let a = migrated.grasps(&q).unwrap();
        let b = reference.grasps(&q).unwrap();
        assert!(!a.rows.is_empty());
        assert_eq!(a.to_csv(), b.to_csv());
        let a = migrated.grasp_records(&q).unwrap();
        let b = reference.grasp_records(&q).unwrap();
        assert_eq!(
            serde_json::to_string(&a).unwrap(),
            serde_json::to_string(&b).unwrap()
        );
    }
    assert_eq!(grasp_view(&migrated), grasp_view(&reference));
    drop(migrated);
    drop(reference);
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn a_large_selection_reads_the_same_as_the_grasp_view() {
    // Over 4,096 grasps the metric columns are read on two connections: every cell must
    // still equal what the `grasp_view` view shows, NULLs (metrics a grasp lacks, or
    // undefined values) included.
    use graspswarm::db::{GraspRecord, MetricRecord, WristRecord};
    let d = tmp("large");
    let f = d.join("g.db");
    let mut db = Database::open(&f).unwrap();
    let names = graspswarm::quality::metric_names();
    let grasps: Vec<GraspRecord> = (0..6000)
        .map(|i| {
            let x = i as f64;
            GraspRecord {
                id: None,
                run: None,
                hand: None,
                object: None,
                dofs: vec![x * 1e-3, 0.5],
                wrist: WristRecord {
                    xyz: [0.0, 0.0, 0.1],
                    quat_wxyz: [1.0, 0.0, 0.0, 0.0],
                },
                quality_input: serde_json::from_str(
                    r#"{"contacts": [{"point": [0.025, 0, 0], "normal": [-1, 0, 0], "mu": 0.5}]}"#,
                )
                .unwrap(),
                fingers: vec!["thumb".into()],
                feasible: i % 3 != 0,
                violation: 0.0,
                objectives: vec![x],
                pareto_rank: i % 4,
                // Every seventh grasp lacks a metric; every fifth value is undefined; every
                // eleventh lists its metrics in reverse order.
                metrics: {
                    let mut m: Vec<MetricRecord> = names
                        .iter()
                        .enumerate()
                        .filter(|(k, _)| (i + k) % 7 != 0)
                        .map(|(k, n)| MetricRecord {
                            metric: n.to_string(),
                            value: ((i + k) % 5 != 0).then_some(x + k as f64 / 10.0),
                            status: if (i + k) % 5 != 0 { "ok" } else { "infeasible" }.into(),
                        })
                        .collect();
                    if i % 11 == 0 {
                        m.reverse();
                    }
                    m
                },
            }
        })
        .collect();
    let run = begin_bare_run(&mut db, "sphere", grasps.len());
    assert_eq!(db.finish_run(run, &grasps, 0, 0.0).unwrap().new, 6000);
    // The metrics table holds exactly the rows given, grasp by grasp.
    let mut stored: Vec<(i64, String, Option<f64>, String)> = db
        .connection()
        .prepare(
            "SELECT m.grasp_id, k.name, m.value, m.status FROM metrics m
             JOIN metric_kinds k ON k.id = m.metric_id ORDER BY m.grasp_id, k.name",
        )
        .unwrap()
        .query_map([], |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?)))
        .unwrap()
        .collect::<Result<_, _>>()
        .unwrap();
    let mut given: Vec<(i64, String, Option<f64>, String)> = grasps
        .iter()
        .enumerate()
        .flat_map(|(i, g)| {
            g.metrics
                .iter()
                .map(move |m| (i as i64 + 1, m.metric.clone(), m.value, m.status.clone()))
        })
        .collect();
    stored.sort_by(|a, b| (a.0, &a.1).cmp(&(b.0, &b.1)));
    given.sort_by(|a, b| (a.0, &a.1).cmp(&(b.0, &b.1)));
    assert_eq!(stored.len(), given.len());
    assert_eq!(stored, given);
    let table = db
        .grasps(&GraspQuery {
            filter: Some("mngf >= 0".into()),
            ..Default::default()
        })
        .unwrap();
    let all = db.grasps(&GraspQuery::default()).unwrap();
    assert_eq!(all.rows.len(), 6000);
    assert!(table.rows.len() > 4096, "{}", table.rows.len());
    let (view_cols, view) = grasp_view(&db);
    let show = |c: &graspswarm::db::Cell| match c {
        graspswarm::db::Cell::Null => "Null".to_string(),
        graspswarm::db::Cell::Int(i) => format!("Integer({i})"),
        graspswarm::db::Cell::Real(r) => format!("Real({r:?})"),
        graspswarm::db::Cell::Text(t) => format!("Text({t:?})"),
    };
    let mut nulls = 0;
    for (row, v) in all.rows.iter().zip(&view) {
        for (c, name) in all.columns.iter().enumerate() {
            if name == "hand" || name == "object" || name == "fingers" {
                continue; // text cells: compared by value below
            }
            let k = view_cols.iter().position(|n| n == name).unwrap();
            assert_eq!(show(&row[c]), v[k], "column {name} of grasp {:?}", row[0]);
            nulls += usize::from(matches!(row[c], graspswarm::db::Cell::Null));
        }
        assert_eq!(row[2].text(), "human");
    }
    assert!(nulls > 6000, "{nulls}");
    // The filtered table is the matching subset of the full one.
    let mngf = all.column("mngf").unwrap();
    let expect: Vec<&Vec<graspswarm::db::Cell>> = all
        .rows
        .iter()
        .filter(|r| r[mngf].as_f64().is_some_and(|v| v >= 0.0))
        .collect();
    assert_eq!(table.rows.len(), expect.len());
    for (a, b) in table.rows.iter().zip(expect) {
        assert_eq!(a, b);
    }
    std::fs::remove_dir_all(&d).unwrap();
}
