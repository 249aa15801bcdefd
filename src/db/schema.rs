//! The database schema, its version, and the migrations from every earlier version.
//!
//! The version lives in `PRAGMA user_version` and the file is marked as ours by
//! `PRAGMA application_id` ([`APPLICATION_ID`], the bytes `GSWM`). Version 0 is an empty file;
//! [`MIGRATIONS`]`[i]` takes a database from version `i` to `i + 1`, so a file of any earlier
//! version is brought up to [`SCHEMA_VERSION`] step by step, each step in one transaction.

/// `PRAGMA application_id` of a graspswarm database (ASCII `GSWM`).
pub const APPLICATION_ID: i32 = 0x4753_574D;

/// The schema version this build writes.
pub const SCHEMA_VERSION: i32 = 2;

/// Version 0 (empty) to 1: the whole schema.
const V1: &str = r#"
CREATE TABLE hands (
    id          INTEGER PRIMARY KEY,
    hash        TEXT NOT NULL UNIQUE,
    name        TEXT NOT NULL,
    source      TEXT,
    dof_names   TEXT NOT NULL,
    fingers     INTEGER NOT NULL,
    description TEXT NOT NULL
);
CREATE TABLE objects (
    id           INTEGER PRIMARY KEY,
    hash         TEXT NOT NULL UNIQUE,
    name         TEXT NOT NULL,
    source       TEXT,
    kind         TEXT NOT NULL,
    scale        REAL NOT NULL,
    size_x       REAL NOT NULL,
    size_y       REAL NOT NULL,
    size_z       REAL NOT NULL,
    volume       REAL NOT NULL,
    mass         REAL NOT NULL,
    mu           REAL NOT NULL,
    torque_scale REAL NOT NULL
);
CREATE TABLE runs (
    id          INTEGER PRIMARY KEY,
    started     TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
    finished    TEXT,
    version     TEXT NOT NULL,
    command     TEXT NOT NULL,
    config      TEXT NOT NULL,
    seed        INTEGER NOT NULL,
    algorithm   TEXT NOT NULL,
    particles   INTEGER NOT NULL,
    iterations  INTEGER NOT NULL,
    objectives  TEXT NOT NULL,
    reference   TEXT,
    hand_id     INTEGER NOT NULL REFERENCES hands(id),
    object_id   INTEGER NOT NULL REFERENCES objects(id),
    status      TEXT NOT NULL CHECK (status IN ('running', 'done', 'failed', 'interrupted')),
    host        TEXT,
    pid         INTEGER,
    evaluations INTEGER,
    seconds     REAL,
    grasps      INTEGER,
    new_grasps  INTEGER,
    error       TEXT
);
CREATE TABLE history (
    run_id       INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
    iteration    INTEGER NOT NULL,
    evaluations  INTEGER NOT NULL,
    archive_size INTEGER NOT NULL,
    feasible     INTEGER NOT NULL,
    hypervolume  REAL,
    best         TEXT NOT NULL,
    front        TEXT NOT NULL,
    snapshot     TEXT,
    PRIMARY KEY (run_id, iteration)
) WITHOUT ROWID;
CREATE TABLE metric_kinds (
    id   INTEGER PRIMARY KEY,
    name TEXT NOT NULL UNIQUE
);
CREATE TABLE grasps (
    id          INTEGER PRIMARY KEY,
    run_id      INTEGER NOT NULL REFERENCES runs(id),
    hand_id     INTEGER NOT NULL REFERENCES hands(id),
    object_id   INTEGER NOT NULL REFERENCES objects(id),
    config_key  INTEGER NOT NULL,
    n_contacts  INTEGER NOT NULL,
    fingers     TEXT NOT NULL,
    feasible    INTEGER NOT NULL,
    violation   REAL NOT NULL,
    pareto_rank INTEGER NOT NULL,
    UNIQUE (hand_id, object_id, config_key)
);
CREATE TABLE grasp_data (
    grasp_id    INTEGER PRIMARY KEY REFERENCES grasps(id) ON DELETE CASCADE,
    dofs        TEXT NOT NULL,
    wrist       TEXT NOT NULL,
    contacts    TEXT NOT NULL,
    objectives  TEXT NOT NULL
);
CREATE INDEX grasps_run ON grasps(run_id);
CREATE INDEX grasps_object ON grasps(object_id, hand_id);
CREATE TABLE metrics (
    grasp_id  INTEGER NOT NULL REFERENCES grasps(id) ON DELETE CASCADE,
    metric_id INTEGER NOT NULL REFERENCES metric_kinds(id),
    value     REAL,
    status    TEXT NOT NULL,
    PRIMARY KEY (grasp_id, metric_id)
) WITHOUT ROWID;
CREATE INDEX metrics_value ON metrics(metric_id, value);
CREATE VIEW metric_values AS
    SELECT m.grasp_id, k.name AS metric, m.value, m.status
    FROM metrics m JOIN metric_kinds k ON k.id = m.metric_id;
"#;

/// Version 1 to 2: `metrics` clustered by `(metric_id, grasp_id)` instead of
/// `(grasp_id, metric_id)` plus a `(metric_id, value)` index. A run's new grasps then append
/// at the end of each metric's range (a value index takes random inserts, which made large
/// stores several times slower; docs/performance.md), and a
/// filter on a metric reads only that metric's rows, in grasp order. Columns and views are
/// unchanged (`grasp_view` is rebuilt by the caller). The `(object_id, hand_id)` index goes
/// too: the near-duplicate key `UNIQUE (hand_id, object_id, config_key)` serves those lookups.
const V2: &str = r#"
DROP INDEX IF EXISTS grasps_object;
DROP VIEW IF EXISTS metric_values;
DROP VIEW IF EXISTS grasp_view;
CREATE TABLE metrics_v2 (
    grasp_id  INTEGER NOT NULL REFERENCES grasps(id) ON DELETE CASCADE,
    metric_id INTEGER NOT NULL REFERENCES metric_kinds(id),
    value     REAL,
    status    TEXT NOT NULL,
    PRIMARY KEY (metric_id, grasp_id)
) WITHOUT ROWID;
INSERT INTO metrics_v2(grasp_id, metric_id, value, status)
    SELECT grasp_id, metric_id, value, status FROM metrics ORDER BY metric_id, grasp_id;
DROP TABLE metrics;
ALTER TABLE metrics_v2 RENAME TO metrics;
CREATE VIEW metric_values AS
    SELECT m.grasp_id, k.name AS metric, m.value, m.status
    FROM metrics m JOIN metric_kinds k ON k.id = m.metric_id;
"#;

/// The migrations: `MIGRATIONS[i]` takes version `i` to `i + 1`.
pub const MIGRATIONS: &[&str] = &[V1, V2];

/// SQL that (re)creates the `grasp_view` view: one row per grasp, a column per metric kind.
/// Metric names are identifiers we control (checked to be `[a-z0-9_-]`), quoted anyway.
pub fn grasp_view_sql(metric_kinds: &[(i64, String)]) -> String {
    let mut cols = String::new();
    for (id, name) in metric_kinds {
        let col = name.replace('"', "");
        cols.push_str(&format!(
            ",\n    (SELECT value FROM metrics WHERE grasp_id = g.id AND metric_id = {id}) AS \"{col}\""
        ));
    }
    format!(
        "DROP VIEW IF EXISTS grasp_view;
CREATE VIEW grasp_view AS SELECT
    g.id AS grasp_id, g.run_id, h.name AS hand, o.name AS object, r.algorithm, r.seed,
    g.n_contacts, g.fingers, g.feasible, g.violation, g.pareto_rank{cols}
FROM grasps g JOIN hands h ON h.id = g.hand_id JOIN objects o ON o.id = g.object_id
    JOIN runs r ON r.id = g.run_id;"
    )
}
