//! Reading: runs, grasps (filtered), one grasp, history, statistics, and merging files.

use super::filter::{Filter, Op, COLUMNS};
use super::record::{GraspRecord, HandRecord, HistoryRow, MetricRecord, ObjectRecord, WristRecord};
use super::store::{insert_grasps, upsert_hand, upsert_object};
use super::Database;
use crate::error::Result;
use rusqlite::types::ValueRef;
use rusqlite::{params, OptionalExtension};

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

    /// Render as CSV (RFC 4180 quoting, by the `csv` crate).
    ///
    /// ```
    /// use graspswarm::db::{Cell, Table};
    /// let t = Table {
    ///     columns: vec!["name".into(), "value".into()],
    ///     rows: vec![
    ///         vec![Cell::Text("a, \"b\"".into()), Cell::Real(0.5)],
    ///         vec![Cell::Text("two\nlines".into()), Cell::Null],
    ///     ],
    /// };
    /// assert_eq!(t.to_csv(), "name,value\n\"a, \"\"b\"\"\",0.5\n\"two\nlines\",\n");
    /// ```
    pub fn to_csv(&self) -> String {
        let mut w = csv::Writer::from_writer(Vec::with_capacity(64 * (self.rows.len() + 1)));
        // Writing into memory cannot fail, and the cells are UTF-8 text.
        let _ = w.write_record(&self.columns);
        for r in &self.rows {
            let _ = w.write_record(r.iter().map(Cell::text));
        }
        let bytes = w.into_inner().unwrap_or_default();
        String::from_utf8(bytes).unwrap_or_default()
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
        use rayon::prelude::*;
        // Every cell is formatted once into a buffer per block of rows (no allocation per
        // cell), the blocks in parallel; then the lines are padded, again per block.
        let ncol = self.columns.len();
        let header = Cells::of(self.columns.iter().map(|c| c.as_str()), ncol);
        let blocks: Vec<Cells> = self
            .rows
            .par_chunks(TEXT_BLOCK)
            .map(|rows| Cells::format(rows, ncol))
            .collect();
        let mut w = header.widths(ncol);
        for b in &blocks {
            for (x, y) in w.iter_mut().zip(b.widths(ncol)) {
                *x = (*x).max(y);
            }
        }
        let mut out = header.lines(&w);
        let lines: Vec<String> = blocks.par_iter().map(|b| b.lines(&w)).collect();
        out.reserve(lines.iter().map(String::len).sum());
        for l in &lines {
            out.push_str(l);
        }
        out
    }
}

/// Rows of a text table per [`Table::to_text`] block.
const TEXT_BLOCK: usize = 4096;

/// Formatted cells of some rows: one buffer and each cell's end in it.
struct Cells {
    buf: String,
    ends: Vec<usize>,
}

impl Cells {
    fn of<'a>(cells: impl Iterator<Item = &'a str>, ncol: usize) -> Cells {
        let mut c = Cells {
            buf: String::new(),
            ends: Vec::with_capacity(ncol),
        };
        for s in cells {
            c.buf.push_str(s);
            c.ends.push(c.buf.len());
        }
        c
    }

    /// Reals with 6 decimals, NULL as `-`.
    fn format(rows: &[Vec<Cell>], ncol: usize) -> Cells {
        use std::fmt::Write;
        let mut c = Cells {
            buf: String::with_capacity(12 * ncol * rows.len()),
            ends: Vec::with_capacity(ncol * rows.len()),
        };
        for r in rows {
            for i in 0..ncol {
                match r.get(i).unwrap_or(&Cell::Null) {
                    Cell::Null => c.buf.push('-'),
                    Cell::Real(v) => {
                        let _ = write!(c.buf, "{v:.6}");
                    }
                    Cell::Int(v) => {
                        let _ = write!(c.buf, "{v}");
                    }
                    Cell::Text(t) => c.buf.push_str(t),
                }
                c.ends.push(c.buf.len());
            }
        }
        c
    }

    fn cell(&self, k: usize) -> &str {
        &self.buf[if k == 0 { 0 } else { self.ends[k - 1] }..self.ends[k]]
    }

    /// The widest cell of each column, in characters.
    fn widths(&self, ncol: usize) -> Vec<usize> {
        let mut w = vec![0; ncol];
        for k in 0..self.ends.len() {
            let i = k % ncol;
            w[i] = w[i].max(self.cell(k).chars().count());
        }
        w
    }

    /// The rows as lines, right-aligned to `w`, two spaces apart, without trailing blanks.
    fn lines(&self, w: &[usize]) -> String {
        let ncol = w.len();
        let rows = self.ends.len().checked_div(ncol).unwrap_or(0);
        let mut out = String::with_capacity((w.iter().sum::<usize>() + 2 * ncol + 1) * rows);
        for line in 0..rows {
            let start = out.len();
            for (i, width) in w.iter().enumerate() {
                let c = self.cell(line * ncol + i);
                if i > 0 {
                    out.push_str("  ");
                }
                for _ in c.chars().count()..*width {
                    out.push(' ');
                }
                out.push_str(c);
            }
            let trimmed = out[start..].trim_end().len();
            out.truncate(start + trimmed);
            out.push('\n');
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

impl GraspQuery {
    /// The grasps of one object (by name).
    ///
    /// ```
    /// use graspswarm::db::GraspQuery;
    /// let q = GraspQuery::of_object("sphere").pareto_only();
    /// assert_eq!((q.object.as_deref(), q.pareto, q.run), (Some("sphere"), true, None));
    /// ```
    pub fn of_object(name: &str) -> GraspQuery {
        GraspQuery {
            object: Some(name.to_string()),
            ..Default::default()
        }
    }
    /// The grasps one run stored.
    pub fn of_run(run: i64) -> GraspQuery {
        GraspQuery {
            run: Some(run),
            ..Default::default()
        }
    }
    /// Only feasible grasps of Pareto rank 0 within their run.
    pub fn pareto_only(mut self) -> GraspQuery {
        self.pareto = true;
        self
    }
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

    /// The latest run whose status is `done` (the highest id), if any: what a command shows
    /// when no run is chosen.
    pub fn latest_run(&self) -> Result<Option<RunSummary>> {
        let sql = format!(
            "SELECT {RUN_COLUMNS} FROM runs r JOIN hands h ON h.id = r.hand_id
             JOIN objects o ON o.id = r.object_id WHERE r.status = 'done'
             ORDER BY r.id DESC LIMIT 1"
        );
        (self.conn.query_row(&sql, [], run_row).optional()).map_err(|e| self.err(e))
    }

    /// The best grasp a run stored: the least violation, then the least first objective
    /// (its archive's order); `None` when it stored none (every grasp it found was already in
    /// the file).
    pub fn best_grasp_of_run(&self, run: i64) -> Result<Option<GraspRecord>> {
        let best = (self.grasp_records(&GraspQuery::of_run(run))?.into_iter()).min_by(|a, b| {
            let first = |g: &GraspRecord| g.objectives.first().copied().unwrap_or(f64::INFINITY);
            (a.violation.total_cmp(&b.violation)).then_with(|| first(a).total_cmp(&first(b)))
        });
        Ok(best)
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

    /// Sorted ids from a query returning one integer column.
    fn ids(&self, sql: &str, params: &[&dyn rusqlite::ToSql], sorted: bool) -> Result<Vec<i64>> {
        let mut st = self.conn.prepare_cached(sql).map_err(|e| self.err(e))?;
        let mut rows = st.query(params).map_err(|e| self.err(e))?;
        let mut out = Vec::new();
        while let Some(r) = rows.next().map_err(|e| self.err(e))? {
            out.push(r.get::<_, i64>(0).map_err(|e| self.err(e))?);
        }
        if !sorted {
            out.sort_unstable();
            out.dedup();
        }
        Ok(out)
    }

    fn metric_id(&self, name: &str, text: &str) -> Result<i64> {
        self.kinds.get(name).copied().ok_or_else(|| {
            let mut known: Vec<String> = COLUMNS.iter().map(|c| c.0.to_string()).collect();
            known.extend(self.metric_kinds().into_iter().map(|k| k.1));
            crate::Error::Filter {
                filter: text.to_string(),
                reason: format!("unknown name '{name}' (known: {})", known.join(", ")),
            }
        })
    }

    /// Grasps where a name is defined.
    fn defined(&self, name: &str, text: &str) -> Result<Vec<i64>> {
        if COLUMNS.iter().any(|c| c.0 == name) {
            return self.ids("SELECT id FROM grasps ORDER BY id", &[], true);
        }
        let id = self.metric_id(name, text)?;
        self.ids(
            "SELECT grasp_id FROM metrics WHERE metric_id = ?1 AND value IS NOT NULL ORDER BY grasp_id",
            &[&id],
            true,
        )
    }

    /// The sorted ids of the grasps a filter selects. Each metric comparison reads that
    /// metric's rows only (`metrics` is clustered by `(metric_id, grasp_id)`), in grasp
    /// order; `and`, `or` and `not` are merges of sorted id lists.
    fn eval(&self, f: &Filter, text: &str) -> Result<Vec<i64>> {
        Ok(match f {
            Filter::Compare(name, op, v) => {
                let cmp = if *op == Op::Ne {
                    "(value < ?2 OR value > ?2)".to_string()
                } else {
                    format!("value {} ?2", op.sql())
                };
                if let Some((_, col)) = COLUMNS.iter().find(|c| c.0 == name) {
                    let sql = format!(
                        "SELECT g.id FROM grasps g JOIN runs r ON r.id = g.run_id WHERE {} ORDER BY g.id",
                        cmp.replace("value", col).replace("?2", "?1")
                    );
                    self.ids(&sql, &[v], true)?
                } else {
                    let id = self.metric_id(name, text)?;
                    let sql = format!(
                        "SELECT grasp_id FROM metrics WHERE metric_id = ?1 AND {cmp} ORDER BY grasp_id"
                    );
                    self.ids(&sql, &[&id, v], true)?
                }
            }
            Filter::And(a, b) => intersect(&self.eval(a, text)?, &self.eval(b, text)?),
            Filter::Or(a, b) => union(&self.eval(a, text)?, &self.eval(b, text)?),
            Filter::Not(a) => {
                let mut universe: Option<Vec<i64>> = None;
                for n in a.names() {
                    let d = self.defined(n, text)?;
                    universe = Some(match universe {
                        Some(u) => intersect(&u, &d),
                        None => d,
                    });
                }
                difference(&universe.unwrap_or_default(), &self.eval(a, text)?)
            }
        })
    }

    /// The sorted ids a query selects (limit applied).
    pub fn select(&self, q: &GraspQuery) -> Result<Vec<i64>> {
        let mut sets: Vec<Vec<i64>> = Vec::new();
        if let Some(id) = q.id {
            sets.push(self.ids("SELECT id FROM grasps WHERE id = ?1", &[&id], true)?);
        }
        if let Some(run) = q.run {
            sets.push(self.ids(
                "SELECT id FROM grasps WHERE run_id = ?1 ORDER BY id",
                &[&run],
                true,
            )?);
        }
        if let Some(o) = &q.object {
            sets.push(self.ids(
                // Object, then hand (a handful), then the `(hand_id, object_id, ..)` key.
                "SELECT g.id FROM objects o CROSS JOIN hands h CROSS JOIN grasps g
                 WHERE o.name = ?1 AND g.hand_id = h.id AND g.object_id = o.id",
                &[o],
                false,
            )?);
        }
        if let Some(h) = &q.hand {
            sets.push(self.ids(
                "SELECT g.id FROM grasps g JOIN hands h ON h.id = g.hand_id WHERE h.name = ?1",
                &[h],
                false,
            )?);
        }
        if q.pareto {
            sets.push(self.ids(
                "SELECT id FROM grasps WHERE pareto_rank = 0 AND feasible = 1 ORDER BY id",
                &[],
                true,
            )?);
        }
        if let Some(text) = &q.filter {
            sets.push(self.eval(&Filter::parse(text)?, text)?);
        }
        let mut ids = match sets.pop() {
            Some(s) => sets.iter().fold(s, |acc, t| intersect(&acc, t)),
            None => self.ids("SELECT id FROM grasps ORDER BY id", &[], true)?,
        };
        if let Some(l) = q.limit {
            ids.truncate(l);
        }
        Ok(ids)
    }

    /// The grasp columns of `grasp_view` for sorted ids, in rows of `width` cells (the metric
    /// cells left NULL), with the ids found.
    fn grasp_rows(&self, ids: &[i64], width: usize) -> Result<(Vec<Vec<Cell>>, Vec<i64>)> {
        let hands = self.names_by_id("hands")?;
        let objects = self.names_by_id("objects")?;
        let mut rows: Vec<Vec<Cell>> = Vec::with_capacity(ids.len());
        let mut row_ids: Vec<i64> = Vec::with_capacity(ids.len());
        // Batches of ids in `IN (...)` lists: one statement per batch, a seek per id.
        for chunk in ids.chunks(CHUNK) {
            let list = vec!["?"; chunk.len()].join(",");
            let mut g = self
                .conn
                .prepare_cached(&format!(
                    "SELECT id, run_id, hand_id, object_id, n_contacts, fingers, feasible, violation,
                            pareto_rank FROM grasps WHERE id IN ({list}) ORDER BY id"
                ))
                .map_err(|e| self.err(e))?;
            let mut rs = g
                .query(rusqlite::params_from_iter(chunk.iter()))
                .map_err(|e| self.err(e))?;
            while let Some(r) = rs.next().map_err(|e| self.err(e))? {
                let e = |e| self.err(e);
                let mut row = vec![Cell::Null; width];
                let id: i64 = r.get(0).map_err(e)?;
                row[0] = Cell::Int(id);
                row[1] = Cell::Int(r.get(1).map_err(e)?);
                let (h, o): (i64, i64) = (r.get(2).map_err(e)?, r.get(3).map_err(e)?);
                row[2] = Cell::Text(hands.get(&h).cloned().unwrap_or_default());
                row[3] = Cell::Text(objects.get(&o).cloned().unwrap_or_default());
                for (c, cell) in row.iter_mut().enumerate().take(9).skip(4) {
                    *cell = Cell::from_ref(r.get_ref(c).map_err(e)?);
                }
                row_ids.push(id);
                rows.push(row);
            }
        }
        Ok((rows, row_ids))
    }

    fn names_by_id(&self, table: &str) -> Result<std::collections::HashMap<i64, String>> {
        let mut st = self
            .conn
            .prepare(&format!("SELECT id, name FROM {table}"))
            .map_err(|e| self.err(e))?;
        let rows = st
            .query_map([], |r| Ok((r.get(0)?, r.get(1)?)))
            .map_err(|e| self.err(e))?
            .collect::<rusqlite::Result<_>>()
            .map_err(|e| self.err(e))?;
        Ok(rows)
    }

    /// Grasps as a table: one row per grasp, a column per stored metric kind.
    pub fn grasps(&self, q: &GraspQuery) -> Result<Table> {
        let ids = self.select(q)?;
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
        let kind_ids: Vec<i64> = kinds.iter().map(|k| k.0).collect();
        // A large selection reads half of the metric columns on a second connection (WAL
        // readers run in parallel; grasps are never changed once stored, so both read the
        // same values) while this one reads the grasp rows and the other half.
        let split = if ids.len() >= PARALLEL_ROWS {
            kind_ids.len() / 2
        } else {
            0
        };
        let path = &self.path;
        let (mut rows, row_ids, mut cols) = std::thread::scope(|scope| -> Result<_> {
            let helper = (split > 0).then(|| {
                let (ids, kinds) = (&ids, &kind_ids[..split]);
                scope.spawn(move || -> Result<Vec<Vec<Cell>>> {
                    let conn = super::read_only(path)?;
                    metric_columns(&conn, ids, kinds).map_err(|e| super::db_err(path, e))
                })
            });
            let (rows, row_ids) = self.grasp_rows(&ids, base + kinds.len())?;
            let rest =
                metric_columns(&self.conn, &ids, &kind_ids[split..]).map_err(|e| self.err(e))?;
            let mut cols = match helper {
                Some(h) => h
                    .join()
                    .map_err(|_| self.err("the metric reader thread failed"))??,
                None => Vec::new(),
            };
            cols.extend(rest);
            Ok((rows, row_ids, cols))
        })?;
        // Grasps that vanished between the selection and the read are left out.
        let mut j = 0;
        for (row, id) in rows.iter_mut().zip(&row_ids) {
            while ids[j] != *id {
                j += 1;
            }
            for (k, col) in cols.iter_mut().enumerate() {
                row[base + k] = std::mem::replace(&mut col[j], Cell::Null);
            }
        }
        Ok(Table { columns, rows })
    }

    /// Full records of the grasps a query selects.
    pub fn grasp_records(&self, q: &GraspQuery) -> Result<Vec<GraspRecord>> {
        let ids = self.select(q)?;
        let mut st = self
            .conn
            .prepare_cached(
                "SELECT g.id, g.run_id, h.name, o.name, d.dofs, d.wrist, d.contacts, g.fingers, g.feasible,
                        g.violation, d.objectives, g.pareto_rank
                 FROM grasps g JOIN hands h ON h.id = g.hand_id JOIN objects o ON o.id = g.object_id
                      JOIN grasp_data d ON d.grasp_id = g.id WHERE g.id = ?1",
            )
            .map_err(|e| self.err(e))?;
        let mut out = Vec::with_capacity(ids.len());
        for id in ids {
            let g = st
                .query_row([id], |r| {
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
                .map_err(|e| self.err(e))?;
            out.push(g);
        }
        let mut st = self
            .conn
            .prepare_cached(
                "SELECT k.name, m.value, m.status FROM metric_kinds k
                 JOIN metrics m ON m.metric_id = k.id AND m.grasp_id = ?1 ORDER BY k.id",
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
        self.write(|tx, kinds| {
            for (run, hand, object, history, grasps, extra) in &plan {
                let h = upsert_hand(tx, hand)?;
                let o = upsert_object(tx, object)?;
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
                ?;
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
                    ?;
                }
                let new = insert_grasps(tx, id, h, o, grasps, kinds)?;
                summary.runs += 1;
                summary.grasps += grasps.len();
                summary.new_grasps += new;
            }
            Ok(summary)
        })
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

/// Ids per `IN (...)` batch.
const CHUNK: usize = 500;

/// Selections at least this large read their metric columns on two connections.
const PARALLEL_ROWS: usize = 4096;

/// The values of metric kinds for sorted grasp ids: `out[k][i]` is kind `kinds[k]` of grasp
/// `ids[i]` (NULL where it has none). Both `IN` lists make one primary-key seek per (kind,
/// grasp); kind ids are integers read from the file, written into the text as such.
fn metric_columns(
    conn: &rusqlite::Connection,
    ids: &[i64],
    kinds: &[i64],
) -> rusqlite::Result<Vec<Vec<Cell>>> {
    let mut out = vec![vec![Cell::Null; ids.len()]; kinds.len()];
    if kinds.is_empty() {
        return Ok(out);
    }
    let kind_list = kinds
        .iter()
        .map(|k| k.to_string())
        .collect::<Vec<_>>()
        .join(",");
    for (c, chunk) in ids.chunks(CHUNK).enumerate() {
        let list = vec!["?"; chunk.len()].join(",");
        let mut m = conn.prepare_cached(&format!(
            "SELECT grasp_id, metric_id, value FROM metrics
             WHERE metric_id IN ({kind_list}) AND grasp_id IN ({list})"
        ))?;
        let mut rs = m.query(rusqlite::params_from_iter(chunk.iter()))?;
        // Rows come kind by kind, each in grasp order.
        let mut kind = (i64::MIN, None);
        while let Some(r) = rs.next()? {
            let (g, k): (i64, i64) = (r.get(0)?, r.get(1)?);
            if kind.0 != k {
                kind = (k, kinds.iter().position(|&x| x == k));
            }
            if let (Ok(i), Some(j)) = (chunk.binary_search(&g), kind.1) {
                out[j][c * CHUNK + i] = Cell::from_ref(r.get_ref(2)?);
            }
        }
    }
    Ok(out)
}

/// Intersection of sorted id lists.
fn intersect(a: &[i64], b: &[i64]) -> Vec<i64> {
    let (mut i, mut j, mut out) = (0, 0, Vec::with_capacity(a.len().min(b.len())));
    while i < a.len() && j < b.len() {
        match a[i].cmp(&b[j]) {
            std::cmp::Ordering::Less => i += 1,
            std::cmp::Ordering::Greater => j += 1,
            std::cmp::Ordering::Equal => {
                out.push(a[i]);
                i += 1;
                j += 1;
            }
        }
    }
    out
}

/// Union of sorted id lists.
fn union(a: &[i64], b: &[i64]) -> Vec<i64> {
    let mut out = Vec::with_capacity(a.len() + b.len());
    out.extend_from_slice(a);
    out.extend_from_slice(b);
    out.sort_unstable();
    out.dedup();
    out
}

/// Sorted `a` minus sorted `b`.
fn difference(a: &[i64], b: &[i64]) -> Vec<i64> {
    let (mut j, mut out) = (0, Vec::with_capacity(a.len()));
    for &x in a {
        while j < b.len() && b[j] < x {
            j += 1;
        }
        if j >= b.len() || b[j] != x {
            out.push(x);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_tables_align_every_block_to_the_widest_cell() {
        let t = Table {
            columns: vec!["id".into(), "name".into(), "value".into()],
            rows: vec![
                vec![Cell::Int(1), Cell::Text("a".into()), Cell::Real(0.5)],
                vec![Cell::Int(22), Cell::Null, Cell::Real(-1.25)],
            ],
        };
        assert_eq!(
            t.to_text(),
            "id  name      value\n 1     a   0.500000\n22     -  -1.250000\n"
        );
        // Rows over several blocks: a wide cell in the last block widens the first block's
        // lines too, and every line keeps its row.
        let n = 3 * TEXT_BLOCK + 7;
        let mut rows: Vec<Vec<Cell>> = (0..n)
            .map(|i| vec![Cell::Int(i as i64), Cell::Text("x".into())])
            .collect();
        rows[n - 1][1] = Cell::Text("wide-text".into());
        let big = Table {
            columns: vec!["i".into(), "t".into()],
            rows,
        };
        let text = big.to_text();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), n + 1);
        let w = format!("{}", n - 1).len();
        assert_eq!(lines[1], format!("{:>w$}  {:>9}", 0, "x"));
        assert_eq!(lines[n], format!("{:>w$}  wide-text", n - 1));
        assert!(lines[1..].iter().all(|l| l.len() == w + 11));
    }
}
