//! Reading: runs, grasps (filtered), one grasp, history, statistics, and merging files.

use super::filter::Filter;
use super::record::{GraspRecord, HandRecord, HistoryRow, MetricRecord, ObjectRecord, WristRecord};
use super::store::{insert_grasps, upsert_hand, upsert_object};
use super::Database;
use crate::error::Result;
use rusqlite::types::ValueRef;
use rusqlite::{params, params_from_iter, OptionalExtension};

/// One table cell.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// SQL NULL.
    Null,
    /// An integer.
    Int(i64),
    /// A real.
    Real(f64),
    /// Text.
    Text(String),
}

impl Cell {
    fn from_ref(v: ValueRef<'_>) -> Cell {
        match v {
            ValueRef::Null => Cell::Null,
            ValueRef::Integer(i) => Cell::Int(i),
            ValueRef::Real(r) => Cell::Real(r),
            ValueRef::Text(t) | ValueRef::Blob(t) => Cell::Text(String::from_utf8_lossy(t).into()),
        }
    }

    /// As JSON.
    pub fn to_json(&self) -> serde_json::Value {
        match self {
            Cell::Null => serde_json::Value::Null,
            Cell::Int(i) => (*i).into(),
            Cell::Real(r) => {
                serde_json::Number::from_f64(*r).map_or(serde_json::Value::Null, Into::into)
            }
            Cell::Text(t) => t.clone().into(),
        }
    }

    /// As text: empty for NULL, reals with full precision.
    pub fn text(&self) -> String {
        match self {
            Cell::Null => String::new(),
            Cell::Int(i) => i.to_string(),
            Cell::Real(r) => format!("{r}"),
            Cell::Text(t) => t.clone(),
        }
    }

    /// As a number, if it is one.
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            Cell::Int(i) => Some(*i as f64),
            Cell::Real(r) => Some(*r),
            _ => None,
        }
    }
}

/// Rows with named columns.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Table {
    /// Column names.
    pub columns: Vec<String>,
    /// Rows.
    pub rows: Vec<Vec<Cell>>,
}

impl Table {
    /// The column's index.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }

    /// Render as CSV (RFC 4180 quoting).
    pub fn to_csv(&self) -> String {
        fn field(s: &str) -> String {
            if s.contains([',', '"', '\n', '\r']) {
                format!("\"{}\"", s.replace('"', "\"\""))
            } else {
                s.to_string()
            }
        }
        let mut out = String::with_capacity(64 * (self.rows.len() + 1));
        out.push_str(
            &self
                .columns
                .iter()
                .map(|c| field(c))
                .collect::<Vec<_>>()
                .join(","),
        );
        out.push('\n');
        for r in &self.rows {
            let line: Vec<String> = r.iter().map(|c| field(&c.text())).collect();
            out.push_str(&line.join(","));
            out.push('\n');
        }
        out
    }

    /// Render as a JSON array of objects.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::Value::Array(
            self.rows
                .iter()
                .map(|r| {
                    serde_json::Value::Object(
                        self.columns
                            .iter()
                            .cloned()
                            .zip(r.iter().map(Cell::to_json))
                            .collect(),
                    )
                })
                .collect(),
        )
    }

    /// Render as an aligned text table; reals with 6 significant digits.
    pub fn to_text(&self) -> String {
        let cells: Vec<Vec<String>> = self
            .rows
            .iter()
            .map(|r| {
                r.iter()
                    .map(|c| match c {
                        Cell::Null => "-".into(),
                        Cell::Real(v) => format!("{v:.6}"),
                        c => c.text(),
                    })
                    .collect()
            })
            .collect();
        let mut w: Vec<usize> = self.columns.iter().map(String::len).collect();
        for r in &cells {
            for (i, c) in r.iter().enumerate() {
                w[i] = w[i].max(c.len());
            }
        }
        let mut out = String::new();
        let line = |cols: &[String], out: &mut String| {
            let s: Vec<String> = cols
                .iter()
                .enumerate()
                .map(|(i, c)| format!("{c:>width$}", width = w[i]))
                .collect();
            out.push_str(s.join("  ").trim_end());
            out.push('\n');
        };
        line(&self.columns, &mut out);
        for r in &cells {
            line(r, &mut out);
        }
        out
    }
}

/// A run as listed by `db runs`.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSummary {
    /// Id.
    pub id: i64,
    /// Start time (UTC, ISO 8601).
    pub started: String,
    /// Finish time.
    pub finished: Option<String>,
    /// Status.
    pub status: String,
    /// Hand name.
    pub hand: String,
    /// Object name.
    pub object: String,
    /// Algorithm.
    pub algorithm: String,
    /// Seed.
    pub seed: u64,
    /// Objectives.
    pub objectives: Vec<String>,
    /// Evaluations.
    pub evaluations: Option<i64>,
    /// Wall time (s).
    pub seconds: Option<f64>,
    /// Grasps in the final archive.
    pub grasps: Option<i64>,
    /// Of which were new to the file.
    pub new_grasps: Option<i64>,
    /// Tool version.
    pub version: String,
    /// The command line.
    pub command: String,
    /// The configuration (JSON).
    pub config: String,
    /// Hypervolume reference.
    pub reference: Option<Vec<f64>>,
}

/// Which grasps to list.
#[derive(Debug, Clone, Default)]
pub struct GraspQuery {
    /// Only this grasp.
    pub id: Option<i64>,
    /// Only those stored by this run.
    pub run: Option<i64>,
    /// Only this object (name).
    pub object: Option<String>,
    /// Only this hand (name).
    pub hand: Option<String>,
    /// The `--where` filter text.
    pub filter: Option<String>,
    /// Only Pareto rank 0 (within their run) and feasible.
    pub pareto: bool,
    /// At most this many (by id).
    pub limit: Option<usize>,
}

/// What `db stats` reports.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Stats {
    /// Runs per status.
    pub runs: Vec<(String, i64)>,
    /// (hand, object, grasps, feasible grasps).
    pub per_pair: Vec<(String, String, i64, i64)>,
    /// The range of every metric.
    pub metrics: Vec<MetricRange>,
}

/// The values a metric takes over a database.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MetricRange {
    /// Metric name.
    pub metric: String,
    /// Grasps where it is defined.
    pub defined: i64,
    /// Smallest value.
    pub min: Option<f64>,
    /// Largest value.
    pub max: Option<f64>,
    /// Mean value.
    pub mean: Option<f64>,
}

/// What `db merge` did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct MergeSummary {
    /// Runs copied.
    pub runs: usize,
    /// Grasps offered.
    pub grasps: usize,
    /// Grasps new to the output.
    pub new_grasps: usize,
}

fn col<T: rusqlite::types::FromSql>(r: &rusqlite::Row<'_>, i: usize) -> rusqlite::Result<T> {
    r.get(i)
}

fn parse_json<T: serde::de::DeserializeOwned>(s: &str, what: &str) -> rusqlite::Result<T> {
    serde_json::from_str(s).map_err(|e| {
        rusqlite::Error::FromSqlConversionFailure(
            0,
            rusqlite::types::Type::Text,
            format!("{what}: {e}").into(),
        )
    })
}

const RUN_COLUMNS: &str =
    "r.id, r.started, r.finished, r.status, h.name, o.name, r.algorithm, r.seed,
    r.objectives, r.evaluations, r.seconds, r.grasps, r.new_grasps, r.version, r.command, r.config,
    r.reference";

fn run_row(r: &rusqlite::Row<'_>) -> rusqlite::Result<RunSummary> {
    let objectives: String = col(r, 8)?;
    let reference: Option<String> = col(r, 16)?;
    Ok(RunSummary {
        id: col(r, 0)?,
        started: col(r, 1)?,
        finished: col(r, 2)?,
        status: col(r, 3)?,
        hand: col(r, 4)?,
        object: col(r, 5)?,
        algorithm: col(r, 6)?,
        seed: col::<i64>(r, 7)? as u64,
        objectives: parse_json(&objectives, "objectives")?,
        evaluations: col(r, 9)?,
        seconds: col(r, 10)?,
        grasps: col(r, 11)?,
        new_grasps: col(r, 12)?,
        version: col(r, 13)?,
        command: col(r, 14)?,
        config: col(r, 15)?,
        reference: reference.map(|s| parse_json(&s, "reference")).transpose()?,
    })
}

impl Database {
    /// Every run, oldest first.
    pub fn runs(&self) -> Result<Vec<RunSummary>> {
        let sql = format!(
            "SELECT {RUN_COLUMNS} FROM runs r JOIN hands h ON h.id = r.hand_id
             JOIN objects o ON o.id = r.object_id ORDER BY r.id"
        );
        let mut st = self.conn.prepare(&sql).map_err(|e| self.err(e))?;
        let rows = st
            .query_map([], run_row)
            .map_err(|e| self.err(e))?
            .collect::<rusqlite::Result<Vec<_>>>()
            .map_err(|e| self.err(e))?;
        Ok(rows)
    }

    /// One run.
    pub fn run(&self, id: i64) -> Result<RunSummary> {
        let sql = format!(
            "SELECT {RUN_COLUMNS} FROM runs r JOIN hands h ON h.id = r.hand_id
             JOIN objects o ON o.id = r.object_id WHERE r.id = ?1"
        );
        self.conn
            .query_row(&sql, [id], run_row)
            .optional()
            .map_err(|e| self.err(e))?
            .ok_or_else(|| self.err(format!("no run {id}")))
    }

    /// A run's history, in iteration order.
    pub fn history(&self, run: i64) -> Result<Vec<HistoryRow>> {
        let mut st = self
            .conn
            .prepare(
                "SELECT iteration, evaluations, archive_size, feasible, hypervolume, best, front, snapshot
                 FROM history WHERE run_id = ?1 ORDER BY iteration",
            )
            .map_err(|e| self.err(e))?;
        let rows = st
            .query_map([run], |r| {
                let best: String = col(r, 5)?;
                let front: String = col(r, 6)?;
                let snap: Option<String> = col(r, 7)?;
                Ok(HistoryRow {
                    iteration: col::<i64>(r, 0)? as usize,
                    evaluations: col::<i64>(r, 1)? as usize,
                    archive_size: col::<i64>(r, 2)? as usize,
                    feasible: col::<i64>(r, 3)? as usize,
                    hypervolume: col(r, 4)?,
                    best: parse_json(&best, "best")?,
                    front: parse_json(&front, "front")?,
                    snapshot: snap.map(|s| parse_json(&s, "snapshot")).transpose()?,
                })
            })
            .map_err(|e| self.err(e))?
            .collect::<rusqlite::Result<Vec<_>>>()
            .map_err(|e| self.err(e))?;
        Ok(rows)
    }

    /// The hand a run used.
    pub fn hand_of_run(&self, run: i64) -> Result<HandRecord> {
        self.conn
            .query_row(
                "SELECT h.hash, h.name, h.source, h.dof_names, h.fingers, h.description
                 FROM hands h JOIN runs r ON r.hand_id = h.id WHERE r.id = ?1",
                [run],
                |r| {
                    let names: String = col(r, 3)?;
                    Ok(HandRecord {
                        hash: col(r, 0)?,
                        name: col(r, 1)?,
                        source: col(r, 2)?,
                        dof_names: parse_json(&names, "dof_names")?,
                        fingers: col::<i64>(r, 4)? as usize,
                        description: col(r, 5)?,
                    })
                },
            )
            .optional()
            .map_err(|e| self.err(e))?
            .ok_or_else(|| self.err(format!("no run {run}")))
    }

    /// The object a run used.
    pub fn object_of_run(&self, run: i64) -> Result<ObjectRecord> {
        self.conn
            .query_row(
                "SELECT o.hash, o.name, o.source, o.kind, o.scale, o.size_x, o.size_y, o.size_z,
                        o.volume, o.mass, o.mu, o.torque_scale
                 FROM objects o JOIN runs r ON r.object_id = o.id WHERE r.id = ?1",
                [run],
                object_row,
            )
            .optional()
            .map_err(|e| self.err(e))?
            .ok_or_else(|| self.err(format!("no run {run}")))
    }

    /// The SQL `FROM ... WHERE ...` of a grasp query and its parameters.
    fn grasp_selection(&self, q: &GraspQuery) -> Result<(String, Vec<rusqlite::types::Value>)> {
        use rusqlite::types::Value;
        let mut params: Vec<Value> = Vec::new();
        let mut conds: Vec<String> = Vec::new();
        let mut joins = String::new();
        if let Some(text) = &q.filter {
            let c = Filter::parse(text)?.compile(text, &self.metric_kinds())?;
            joins = c.joins;
            params.extend(c.metric_ids.iter().map(|i| Value::Integer(*i)));
            conds.push(c.condition);
            params.extend(c.params.iter().map(|v| Value::Real(*v)));
        }
        if let Some(id) = q.id {
            conds.push("g.id = ?".into());
            params.push(Value::Integer(id));
        }
        if let Some(run) = q.run {
            conds.push("g.run_id = ?".into());
            params.push(Value::Integer(run));
        }
        if let Some(o) = &q.object {
            conds.push("o.name = ?".into());
            params.push(Value::Text(o.clone()));
        }
        if let Some(h) = &q.hand {
            conds.push("h.name = ?".into());
            params.push(Value::Text(h.clone()));
        }
        if q.pareto {
            conds.push("g.pareto_rank = 0 AND g.feasible = 1".into());
        }
        let mut sql = format!(
            " FROM grasps g JOIN hands h ON h.id = g.hand_id JOIN objects o ON o.id = g.object_id
              JOIN runs r ON r.id = g.run_id{joins}"
        );
        if !conds.is_empty() {
            sql.push_str(" WHERE ");
            sql.push_str(&conds.join(" AND "));
        }
        sql.push_str(" ORDER BY g.id");
        if let Some(l) = q.limit {
            sql.push_str(&format!(" LIMIT {l}"));
        }
        Ok((sql, params))
    }

    /// Grasps as a table: one row per grasp, a column per stored metric kind.
    pub fn grasps(&self, q: &GraspQuery) -> Result<Table> {
        let (from, params) = self.grasp_selection(q)?;
        let kinds = self.metric_kinds();
        let mut columns: Vec<String> = [
            "grasp_id",
            "run_id",
            "hand",
            "object",
            "n_contacts",
            "fingers",
            "feasible",
            "violation",
            "pareto_rank",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        columns.extend(kinds.iter().map(|k| k.1.clone()));
        let base = 9;
        let mut table = Table {
            columns,
            rows: Vec::new(),
        };
        let mut index = std::collections::HashMap::new();
        {
            let sql = format!(
                "SELECT g.id, g.run_id, h.name, o.name, g.n_contacts, g.fingers, g.feasible, g.violation,
                        g.pareto_rank{from}"
            );
            let mut st = self.conn.prepare(&sql).map_err(|e| self.err(e))?;
            let mut rows = st
                .query(params_from_iter(params.iter()))
                .map_err(|e| self.err(e))?;
            while let Some(r) = rows.next().map_err(|e| self.err(e))? {
                let mut row = Vec::with_capacity(base + kinds.len());
                for i in 0..base {
                    row.push(Cell::from_ref(r.get_ref(i).map_err(|e| self.err(e))?));
                }
                row.resize(base + kinds.len(), Cell::Null);
                if let Cell::Int(id) = row[0] {
                    index.insert(id, table.rows.len());
                }
                table.rows.push(row);
            }
        }
        // The metrics of the selected grasps, in one pass over the metrics table by grasp.
        if !table.rows.is_empty() {
            let kind_col: std::collections::HashMap<i64, usize> = kinds
                .iter()
                .enumerate()
                .map(|(i, k)| (k.0, base + i))
                .collect();
            let (lo, hi) = match (table.rows.first(), table.rows.last()) {
                (Some(a), Some(b)) => (a[0].clone(), b[0].clone()),
                _ => (Cell::Null, Cell::Null),
            };
            let (Cell::Int(lo), Cell::Int(hi)) = (lo, hi) else {
                return Ok(table);
            };
            let mut st = self
                .conn
                .prepare("SELECT grasp_id, metric_id, value FROM metrics WHERE grasp_id BETWEEN ?1 AND ?2")
                .map_err(|e| self.err(e))?;
            let dense = index.len() as i64 * 4 > hi - lo;
            if dense {
                let mut rows = st.query(params![lo, hi]).map_err(|e| self.err(e))?;
                while let Some(r) = rows.next().map_err(|e| self.err(e))? {
                    let (g, k, v): (i64, i64, Option<f64>) = (
                        r.get(0).map_err(|e| self.err(e))?,
                        r.get(1).map_err(|e| self.err(e))?,
                        r.get(2).map_err(|e| self.err(e))?,
                    );
                    if let (Some(&row), Some(&c)) = (index.get(&g), kind_col.get(&k)) {
                        table.rows[row][c] = v.map_or(Cell::Null, Cell::Real);
                    }
                }
            } else {
                let mut one = self
                    .conn
                    .prepare_cached("SELECT metric_id, value FROM metrics WHERE grasp_id = ?1")
                    .map_err(|e| self.err(e))?;
                for row in &mut table.rows {
                    let Cell::Int(g) = row[0] else { continue };
                    let mut rs = one.query([g]).map_err(|e| self.err(e))?;
                    while let Some(r) = rs.next().map_err(|e| self.err(e))? {
                        let (k, v): (i64, Option<f64>) = (
                            r.get(0).map_err(|e| self.err(e))?,
                            r.get(1).map_err(|e| self.err(e))?,
                        );
                        if let Some(&c) = kind_col.get(&k) {
                            row[c] = v.map_or(Cell::Null, Cell::Real);
                        }
                    }
                }
            }
        }
        Ok(table)
    }

    /// Full records of the grasps a query selects.
    pub fn grasp_records(&self, q: &GraspQuery) -> Result<Vec<GraspRecord>> {
        let (from, params) = self.grasp_selection(q)?;
        let sql = format!(
            "SELECT g.id, g.run_id, h.name, o.name, g.dofs, g.wrist, g.contacts, g.fingers, g.feasible,
                    g.violation, g.objectives, g.pareto_rank{from}"
        );
        let mut st = self.conn.prepare(&sql).map_err(|e| self.err(e))?;
        let mut out: Vec<GraspRecord> = st
            .query_map(params_from_iter(params.iter()), |r| {
                let dofs: String = col(r, 4)?;
                let wrist: String = col(r, 5)?;
                let contacts: String = col(r, 6)?;
                let fingers: String = col(r, 7)?;
                let objectives: String = col(r, 10)?;
                Ok(GraspRecord {
                    id: Some(col(r, 0)?),
                    run: Some(col(r, 1)?),
                    hand: Some(col(r, 2)?),
                    object: Some(col(r, 3)?),
                    dofs: parse_json(&dofs, "dofs")?,
                    wrist: parse_json::<WristRecord>(&wrist, "wrist")?,
                    quality_input: parse_json(&contacts, "contacts")?,
                    fingers: if fingers.is_empty() {
                        Vec::new()
                    } else {
                        fingers.split(',').map(str::to_string).collect()
                    },
                    feasible: col(r, 8)?,
                    violation: col(r, 9)?,
                    objectives: parse_json(&objectives, "objectives")?,
                    pareto_rank: col::<i64>(r, 11)? as usize,
                    metrics: Vec::new(),
                })
            })
            .map_err(|e| self.err(e))?
            .collect::<rusqlite::Result<_>>()
            .map_err(|e| self.err(e))?;
        let mut st = self
            .conn
            .prepare_cached(
                "SELECT k.name, m.value, m.status FROM metrics m JOIN metric_kinds k ON k.id = m.metric_id
                 WHERE m.grasp_id = ?1 ORDER BY k.id",
            )
            .map_err(|e| self.err(e))?;
        for g in &mut out {
            g.metrics = st
                .query_map([g.id], |r| {
                    Ok(MetricRecord {
                        metric: col(r, 0)?,
                        value: col(r, 1)?,
                        status: col(r, 2)?,
                    })
                })
                .map_err(|e| self.err(e))?
                .collect::<rusqlite::Result<_>>()
                .map_err(|e| self.err(e))?;
        }
        Ok(out)
    }

    /// One grasp, everything about it.
    pub fn grasp(&self, id: i64) -> Result<GraspRecord> {
        self.grasp_records(&GraspQuery {
            id: Some(id),
            ..Default::default()
        })?
        .into_iter()
        .next()
        .ok_or_else(|| self.err(format!("no grasp {id}")))
    }

    /// Counts per status, per hand and object, and metric ranges.
    pub fn stats(&self) -> Result<Stats> {
        let mut s = Stats::default();
        let q = |sql: &str| -> Result<Vec<Vec<Cell>>> {
            let mut st = self.conn.prepare(sql).map_err(|e| self.err(e))?;
            let n = st.column_count();
            let mut rows = st.query([]).map_err(|e| self.err(e))?;
            let mut out = Vec::new();
            while let Some(r) = rows.next().map_err(|e| self.err(e))? {
                let mut row = Vec::with_capacity(n);
                for i in 0..n {
                    row.push(Cell::from_ref(r.get_ref(i).map_err(|e| self.err(e))?));
                }
                out.push(row);
            }
            Ok(out)
        };
        let int = |c: &Cell| if let Cell::Int(i) = c { *i } else { 0 };
        for r in q("SELECT status, count(*) FROM runs GROUP BY status ORDER BY status")? {
            s.runs.push((r[0].text(), int(&r[1])));
        }
        for r in q(
            "SELECT h.name, o.name, count(*), sum(g.feasible) FROM grasps g
                    JOIN hands h ON h.id = g.hand_id JOIN objects o ON o.id = g.object_id
                    GROUP BY g.hand_id, g.object_id ORDER BY h.name, o.name",
        )? {
            s.per_pair
                .push((r[0].text(), r[1].text(), int(&r[2]), int(&r[3])));
        }
        for r in q(
            "SELECT k.name, count(m.value), min(m.value), max(m.value), avg(m.value)
                    FROM metric_kinds k LEFT JOIN metrics m ON m.metric_id = k.id
                    GROUP BY k.id ORDER BY k.id",
        )? {
            s.metrics.push(MetricRange {
                metric: r[0].text(),
                defined: int(&r[1]),
                min: r[2].as_f64(),
                max: r[3].as_f64(),
                mean: r[4].as_f64(),
            });
        }
        Ok(s)
    }

    /// Copy every run of `other` (with its history, hand, object and grasps) into this file.
    /// Hands and objects are matched by content hash, grasps by near-duplicate key; runs are
    /// all kept, with new ids. One transaction per input file.
    pub fn merge_from(&mut self, other: &Database) -> Result<MergeSummary> {
        let mut summary = MergeSummary::default();
        let runs = other.runs()?;
        let mut plan = Vec::new();
        for run in &runs {
            let hand = other.hand_of_run(run.id)?;
            let object = other.object_of_run(run.id)?;
            let history = other.history(run.id)?;
            let grasps = other.grasp_records(&GraspQuery {
                run: Some(run.id),
                ..Default::default()
            })?;
            let (status, particles, iterations, host, pid, error): (
                String,
                i64,
                i64,
                Option<String>,
                Option<i64>,
                Option<String>,
            ) = other
                .conn
                .query_row(
                    "SELECT status, particles, iterations, host, pid, error FROM runs WHERE id = ?1",
                    [run.id],
                    |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?, r.get(4)?, r.get(5)?)),
                )
                .map_err(|e| other.err(e))?;
            plan.push((
                run.clone(),
                hand,
                object,
                history,
                grasps,
                (status, particles, iterations, host, pid, error),
            ));
        }
        let path = self.path.clone();
        let mut kinds = self.kinds.clone();
        let tx = self
            .conn
            .transaction_with_behavior(rusqlite::TransactionBehavior::Immediate)
            .map_err(|e| super::db_err(&path, e))?;
        let e = |e: rusqlite::Error| super::db_err(&path, e);
        for (run, hand, object, history, grasps, extra) in &plan {
            let h = upsert_hand(&tx, hand).map_err(e)?;
            let o = upsert_object(&tx, object).map_err(e)?;
            tx.execute(
                "INSERT INTO runs(started, finished, version, command, config, seed, algorithm, particles,
                                  iterations, objectives, reference, hand_id, object_id, status, host, pid,
                                  evaluations, seconds, grasps, new_grasps, error)
                 VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18, ?19, ?20, ?21)",
                params![
                    run.started, run.finished, run.version, run.command, run.config, run.seed as i64,
                    run.algorithm, extra.1, extra.2,
                    serde_json::to_string(&run.objectives).unwrap_or_default(),
                    run.reference.as_ref().map(|r| serde_json::to_string(r).unwrap_or_default()),
                    h, o, extra.0, extra.3, extra.4, run.evaluations, run.seconds, run.grasps,
                    run.new_grasps, extra.5
                ],
            )
            .map_err(e)?;
            let id = tx.last_insert_rowid();
            for row in history {
                tx.execute(
                    "INSERT INTO history(run_id, iteration, evaluations, archive_size, feasible, hypervolume,
                                         best, front, snapshot) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)",
                    params![
                        id, row.iteration as i64, row.evaluations as i64, row.archive_size as i64,
                        row.feasible as i64, row.hypervolume,
                        serde_json::to_string(&row.best).unwrap_or_default(),
                        serde_json::to_string(&row.front).unwrap_or_default(),
                        row.snapshot.as_ref().map(|s| serde_json::to_string(s).unwrap_or_default())
                    ],
                )
                .map_err(e)?;
            }
            let new = insert_grasps(&tx, id, h, o, grasps, &mut kinds).map_err(e)?;
            summary.runs += 1;
            summary.grasps += grasps.len();
            summary.new_grasps += new;
        }
        tx.commit().map_err(e)?;
        self.kinds = kinds;
        Ok(summary)
    }
}

fn object_row(r: &rusqlite::Row<'_>) -> rusqlite::Result<ObjectRecord> {
    Ok(ObjectRecord {
        hash: col(r, 0)?,
        name: col(r, 1)?,
        source: col(r, 2)?,
        kind: col(r, 3)?,
        scale: col(r, 4)?,
        size: [col(r, 5)?, col(r, 6)?, col(r, 7)?],
        volume: col(r, 8)?,
        mass: col(r, 9)?,
        mu: col(r, 10)?,
        torque_scale: col(r, 11)?,
    })
}
