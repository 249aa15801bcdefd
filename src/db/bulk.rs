//! Bulk insertion of metric rows in one SQL statement.
//!
//! One `INSERT` statement per metric row costs a statement execution (bind, step, reset) and
//! a descent of the `metrics` B-tree from its root for every row: most of the time of storing
//! a large run. Here the rows, sorted by the table's key `(metric_id, grasp_id)`, are handed
//! to SQLite as the eponymous virtual table `graspswarm_metric_rows` and stored by one
//! `INSERT INTO metrics ... SELECT ... FROM graspswarm_metric_rows`: one statement, and every
//! row lands just after the previous one, where SQLite's cursor already is.
//!
//! The rows travel through a thread-local slot: [`insert_metric_rows`] fills it and runs the
//! statement on the same thread, and the table's cursor takes them when SQLite starts the
//! scan. The table is registered on every connection that writes ([`register`]).

use rusqlite::vtab::{
    eponymous_only_module, Context, Filters, IndexInfo, VTab, VTabConnection, VTabCursor,
};
use rusqlite::{ffi, Connection};
use std::cell::RefCell;
use std::ffi::c_int;
use std::marker::PhantomData;

/// One metric row: grasp id, metric kind id, value (`None` is SQL NULL), index of the status
/// in [`MetricRows::statuses`].
pub(crate) type MetricRow = (i64, i64, Option<f64>, u32);

/// Metric rows in the order they are to be stored, with their distinct status texts.
#[derive(Debug, Default)]
pub(crate) struct MetricRows {
    /// The rows.
    pub rows: Vec<MetricRow>,
    /// Status texts, indexed by the rows.
    pub statuses: Vec<String>,
}

impl MetricRows {
    /// The index of `status` in [`MetricRows::statuses`], added when new.
    pub fn status(&mut self, status: &str) -> u32 {
        match self.statuses.iter().position(|s| s == status) {
            Some(i) => i as u32,
            None => {
                self.statuses.push(status.to_string());
                (self.statuses.len() - 1) as u32
            }
        }
    }
}

thread_local! {
    static PENDING: RefCell<Option<MetricRows>> = const { RefCell::new(None) };
}

const MODULE: &std::ffi::CStr = c"graspswarm_metric_rows";

/// Register the `graspswarm_metric_rows` table on a connection.
pub(crate) fn register(conn: &Connection) -> rusqlite::Result<()> {
    conn.create_module(MODULE, eponymous_only_module::<RowsTab>(), None)
}

/// Store `rows` into `metrics` with one statement; returns how many were stored.
pub(crate) fn insert_metric_rows(conn: &Connection, rows: MetricRows) -> rusqlite::Result<usize> {
    if rows.rows.is_empty() {
        return Ok(0);
    }
    PENDING.with(|p| *p.borrow_mut() = Some(rows));
    let out = conn
        .prepare_cached(
            "INSERT INTO metrics(grasp_id, metric_id, value, status)
             SELECT grasp_id, metric_id, value, status FROM graspswarm_metric_rows",
        )
        .and_then(|mut st| st.execute([]));
    // Whatever happened, nothing is left behind for a later statement.
    PENDING.with(|p| p.borrow_mut().take());
    out
}

/// The table (no state: its rows come through [`PENDING`]).
#[repr(C)]
struct RowsTab {
    /// Base class; must be first.
    base: ffi::sqlite3_vtab,
}

// SAFETY: `RowsTab` is `#[repr(C)]` with `sqlite3_vtab` first, as rusqlite requires.
unsafe impl<'vtab> VTab<'vtab> for RowsTab {
    type Aux = ();
    type Cursor = RowsCursor<'vtab>;

    fn connect(
        _: &mut VTabConnection,
        _aux: Option<&()>,
        _args: &[&[u8]],
    ) -> rusqlite::Result<(String, Self)> {
        Ok((
            "CREATE TABLE x(grasp_id INTEGER, metric_id INTEGER, value REAL, status TEXT)".into(),
            RowsTab {
                base: ffi::sqlite3_vtab::default(),
            },
        ))
    }

    fn best_index(&self, info: &mut IndexInfo) -> rusqlite::Result<()> {
        info.set_estimated_cost(1e6);
        Ok(())
    }

    fn open(&'vtab mut self) -> rusqlite::Result<RowsCursor<'vtab>> {
        Ok(RowsCursor {
            base: ffi::sqlite3_vtab_cursor::default(),
            rows: MetricRows::default(),
            at: 0,
            phantom: PhantomData,
        })
    }
}

/// A scan over the pending rows.
#[repr(C)]
struct RowsCursor<'vtab> {
    /// Base class; must be first.
    base: ffi::sqlite3_vtab_cursor,
    rows: MetricRows,
    at: usize,
    phantom: PhantomData<&'vtab RowsTab>,
}

// SAFETY: `RowsCursor` is `#[repr(C)]` with `sqlite3_vtab_cursor` first, as rusqlite requires.
unsafe impl VTabCursor for RowsCursor<'_> {
    fn filter(&mut self, _: c_int, _: Option<&str>, _: &Filters<'_>) -> rusqlite::Result<()> {
        self.rows = PENDING.with(|p| p.borrow_mut().take()).unwrap_or_default();
        self.at = 0;
        Ok(())
    }

    fn next(&mut self) -> rusqlite::Result<()> {
        self.at += 1;
        Ok(())
    }

    fn eof(&self) -> bool {
        self.at >= self.rows.rows.len()
    }

    fn column(&self, ctx: &mut Context, i: c_int) -> rusqlite::Result<()> {
        let (grasp, kind, value, status) = self.rows.rows[self.at];
        match i {
            0 => ctx.set_result(&grasp),
            1 => ctx.set_result(&kind),
            2 => ctx.set_result(&value),
            _ => ctx.set_result(&self.rows.statuses[status as usize].as_str()),
        }
    }

    fn rowid(&self) -> rusqlite::Result<i64> {
        Ok(self.at as i64 + 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_arrive_in_order_with_nulls_and_statuses() {
        let conn = Connection::open_in_memory().unwrap();
        register(&conn).unwrap();
        conn.execute_batch(
            "CREATE TABLE metrics(metric_id INTEGER, grasp_id INTEGER, value REAL, status TEXT,
                                  PRIMARY KEY (metric_id, grasp_id)) WITHOUT ROWID;",
        )
        .unwrap();
        let mut rows = MetricRows::default();
        let ok = rows.status("ok");
        let bad = rows.status("infeasible");
        assert_eq!(rows.status("ok"), ok);
        rows.rows = vec![
            (1, 1, Some(0.5), ok),
            (2, 1, None, bad),
            (1, 2, Some(-3.0), ok),
        ];
        assert_eq!(insert_metric_rows(&conn, rows).unwrap(), 3);
        let got: Vec<(i64, i64, Option<f64>, String)> = conn
            .prepare("SELECT metric_id, grasp_id, value, status FROM metrics")
            .unwrap()
            .query_map([], |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?)))
            .unwrap()
            .collect::<rusqlite::Result<_>>()
            .unwrap();
        assert_eq!(
            got,
            vec![
                (1, 1, Some(0.5), "ok".to_string()),
                (1, 2, None, "infeasible".to_string()),
                (2, 1, Some(-3.0), "ok".to_string()),
            ]
        );
        // A duplicate key fails the statement (and so the caller's transaction) and leaves
        // nothing pending for the next one.
        let mut dup = MetricRows::default();
        let s = dup.status("ok");
        dup.rows = vec![(1, 1, Some(9.0), s)];
        assert!(insert_metric_rows(&conn, dup).is_err());
        assert!(PENDING.with(|p| p.borrow().is_none()));
        assert_eq!(insert_metric_rows(&conn, MetricRows::default()).unwrap(), 0);
    }
}
