//! The grasp database: one SQLite file (bundled SQLite, WAL mode, foreign keys on) that
//! Python's `sqlite3`, pandas and the `sqlite3` shell read directly.
//!
//! It stores plain [`record`]s, never the problem or the swarm: runs with their configuration
//! and convergence history, the hands and objects they used (once each, by content hash), and
//! the grasps of every final archive with every quality metric, one row per grasp and metric
//! in `metrics`, and one row per grasp with a column per metric in the view `grasp_view`.
//! The schema is in [`schema`]; the README documents it with a pandas example.
//!
//! **Safety.** A run's row is written (status `running`) when it starts and its history as
//! it goes, each in its own transaction; its grasps are written in one transaction with the
//! status `done`. A process killed at any moment leaves a consistent file whose earlier runs
//! are complete; its run stays `running` until the next process that opens the file for
//! writing on the same host sees its process is gone and marks it `interrupted`. Concurrent
//! writers wait for each other (busy timeout, `BEGIN IMMEDIATE`). A file that is not a
//! graspswarm database, or one from a newer schema, is refused before anything is written.
//!
//! ```
//! use graspswarm::db::Database;
//! let dir = std::env::temp_dir().join(format!("gs-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir).unwrap();
//! let path = dir.join("doc.db");
//! let db = Database::open(&path).unwrap();
//! assert!(db.runs().unwrap().is_empty());
//! drop(db);
//! // A file that is not a database is refused and left as it was.
//! let text = dir.join("notes.txt");
//! std::fs::write(&text, "not a database, just notes").unwrap();
//! assert!(Database::open(&text).is_err());
//! assert_eq!(std::fs::read_to_string(&text).unwrap(), "not a database, just notes");
//! std::fs::remove_dir_all(&dir).unwrap();
//! ```

mod bulk;
pub mod filter;
mod kinds;
mod process;
pub mod query;
pub mod record;
pub mod schema;
mod store;

pub use filter::Filter;
pub use query::{Cell, GraspQuery, MergeSummary, MetricRange, RunSummary, Stats, Table};
pub use record::{
    GraspRecord, HandRecord, HistoryRow, MetricRecord, ObjectRecord, RunRecord, WristRecord,
};
pub use store::StoreSummary;

use crate::error::{Error, Result};
use rusqlite::{Connection, OpenFlags};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// How long a writer waits for another writer before giving up.
pub const BUSY_TIMEOUT: Duration = Duration::from_secs(120);

/// An open grasp database.
pub struct Database {
    conn: Connection,
    path: PathBuf,
    /// Metric name to `metric_kinds.id`.
    kinds: HashMap<String, i64>,
}

pub(crate) fn db_err(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Database {
        path: path.to_path_buf(),
        reason: e.to_string(),
    }
}

/// What the file's header says, read without writing.
struct Header {
    application_id: i32,
    user_version: i32,
    objects: i64,
}

/// A read-only connection that waits for writers.
fn read_only(path: &Path) -> Result<Connection> {
    let conn = Connection::open_with_flags(
        path,
        OpenFlags::SQLITE_OPEN_READ_ONLY | OpenFlags::SQLITE_OPEN_NO_MUTEX,
    )
    .map_err(|e| db_err(path, e))?;
    conn.busy_timeout(BUSY_TIMEOUT)
        .map_err(|e| db_err(path, e))?;
    conn.execute_batch("PRAGMA mmap_size = 17179869184;")
        .map_err(|e| db_err(path, e))?;
    Ok(conn)
}

fn read_header(path: &Path) -> Result<Header> {
    let conn = read_only(path)?;
    let not_db = |e: rusqlite::Error| {
        db_err(
            path,
            format!("not a graspswarm database (not an SQLite file: {e}); left untouched"),
        )
    };
    let application_id = conn
        .query_row("PRAGMA application_id", [], |r| r.get(0))
        .map_err(not_db)?;
    let user_version = conn
        .query_row("PRAGMA user_version", [], |r| r.get(0))
        .map_err(not_db)?;
    let objects = conn
        .query_row("SELECT count(*) FROM sqlite_master", [], |r| r.get(0))
        .map_err(not_db)?;
    Ok(Header {
        application_id,
        user_version,
        objects,
    })
}

fn check_header(path: &Path, h: &Header) -> Result<()> {
    if h.application_id != schema::APPLICATION_ID && (h.application_id != 0 || h.objects > 0) {
        return Err(db_err(
            path,
            format!(
                "not a graspswarm database (application_id {:#x}, {} schema objects); left untouched",
                h.application_id, h.objects
            ),
        ));
    }
    if h.user_version > schema::SCHEMA_VERSION {
        return Err(db_err(
            path,
            format!(
                "schema version {} is newer than this graspswarm's ({}); upgrade graspswarm. Left untouched",
                h.user_version,
                schema::SCHEMA_VERSION
            ),
        ));
    }
    Ok(())
}

fn nonempty_file(path: &Path) -> Result<bool> {
    match std::fs::metadata(path) {
        Ok(m) if m.is_dir() => Err(db_err(path, "is a folder, not a database file")),
        Ok(m) => Ok(m.len() > 0),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(false),
        Err(e) => Err(db_err(path, e)),
    }
}

impl Database {
    /// Open for reading and writing, creating the file (and migrating an older schema) as
    /// needed. A file that is not ours, or from a newer schema, is an error and untouched.
    pub fn open(path: impl AsRef<Path>) -> Result<Database> {
        let path = path.as_ref();
        if nonempty_file(path)? {
            check_header(path, &read_header(path)?)?;
        } else if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            if !dir.is_dir() {
                return Err(db_err(
                    path,
                    format!("cannot create: folder {} does not exist", dir.display()),
                ));
            }
        }
        let conn = Connection::open_with_flags(
            path,
            OpenFlags::SQLITE_OPEN_READ_WRITE
                | OpenFlags::SQLITE_OPEN_CREATE
                | OpenFlags::SQLITE_OPEN_NO_MUTEX,
        )
        .map_err(|e| db_err(path, format!("cannot open for writing: {e}")))?;
        if conn.is_readonly("main").map_err(|e| db_err(path, e))? {
            return Err(db_err(path, "cannot write: the file is read-only"));
        }
        let mut db = Database {
            conn,
            path: path.to_path_buf(),
            kinds: HashMap::new(),
        };
        db.configure()?;
        db.migrate()?;
        db.load_kinds()?;
        db.mark_stale_runs()?;
        Ok(db)
    }

    /// Open an existing database for reading only; nothing is ever written.
    pub fn open_read_only(path: impl AsRef<Path>) -> Result<Database> {
        let path = path.as_ref();
        if !nonempty_file(path)? {
            return Err(db_err(path, "no such database (missing or empty file)"));
        }
        let h = read_header(path)?;
        check_header(path, &h)?;
        if h.user_version < schema::SCHEMA_VERSION {
            // An older schema: bring it up to date first (writes), then read.
            drop(Database::open(path)?);
        }
        let conn = read_only(path)?;
        conn.execute_batch("PRAGMA cache_size = -131072;")
            .map_err(|e| db_err(path, e))?;
        let mut db = Database {
            conn,
            path: path.to_path_buf(),
            kinds: HashMap::new(),
        };
        db.load_kinds()?;
        Ok(db)
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The underlying connection, for queries of your own (the schema is documented).
    pub fn connection(&self) -> &Connection {
        &self.conn
    }

    pub(crate) fn err(&self, e: impl std::fmt::Display) -> Error {
        db_err(&self.path, e)
    }

    fn configure(&mut self) -> Result<()> {
        // 16 KiB pages for new files: grasp rows of about 1.5 kB, shallower indexes.
        self.conn
            .execute_batch("PRAGMA page_size = 16384;")
            .map_err(|e| self.err(e))?;
        self.conn
            .busy_timeout(BUSY_TIMEOUT)
            .map_err(|e| self.err(e))?;
        self.conn
            .execute_batch(
                "PRAGMA foreign_keys = ON; PRAGMA synchronous = NORMAL; PRAGMA cache_size = -131072;",
            )
            .map_err(|e| self.err(e))?;
        let mode: String = self
            .conn
            .query_row("PRAGMA journal_mode = WAL", [], |r| r.get(0))
            .map_err(|e| self.err(e))?;
        if !mode.eq_ignore_ascii_case("wal") {
            return Err(self.err(format!("cannot use WAL mode (got {mode})")));
        }
        bulk::register(&self.conn).map_err(|e| self.err(e))?;
        Ok(())
    }

    fn migrate(&mut self) -> Result<()> {
        let path = self.path.clone();
        let tx = self
            .conn
            .transaction_with_behavior(rusqlite::TransactionBehavior::Immediate)
            .map_err(|e| db_err(&path, e))?;
        // Read again under the write lock: another process may have created the schema.
        let version: i32 = tx
            .query_row("PRAGMA user_version", [], |r| r.get(0))
            .map_err(|e| db_err(&path, e))?;
        if version == schema::SCHEMA_VERSION {
            return Ok(());
        }
        for (v, sql) in schema::MIGRATIONS
            .iter()
            .enumerate()
            .skip(version.max(0) as usize)
        {
            tx.execute_batch(sql)
                .map_err(|e| db_err(&path, format!("migration {v} -> {}: {e}", v + 1)))?;
        }
        tx.execute_batch(&format!(
            "PRAGMA application_id = {}; PRAGMA user_version = {};",
            schema::APPLICATION_ID,
            schema::SCHEMA_VERSION
        ))
        .map_err(|e| db_err(&path, e))?;
        kinds::ensure_kinds(&tx, &crate::quality::metric_names(), &mut HashMap::new())
            .map_err(|e| db_err(&path, e))?;
        tx.commit().map_err(|e| db_err(&path, e))
    }

    fn load_kinds(&mut self) -> Result<()> {
        let mut st = self
            .conn
            .prepare("SELECT id, name FROM metric_kinds")
            .map_err(|e| db_err(&self.path, e))?;
        let rows = st
            .query_map([], |r| Ok((r.get::<_, String>(1)?, r.get::<_, i64>(0)?)))
            .map_err(|e| db_err(&self.path, e))?;
        let mut kinds = HashMap::new();
        for r in rows {
            let (n, id) = r.map_err(|e| db_err(&self.path, e))?;
            kinds.insert(n, id);
        }
        drop(st);
        self.kinds = kinds;
        Ok(())
    }

    /// Metric names stored, in id order.
    pub fn metric_kinds(&self) -> Vec<(i64, String)> {
        let mut v: Vec<(i64, String)> = self.kinds.iter().map(|(n, i)| (*i, n.clone())).collect();
        v.sort();
        v
    }

    /// Runs left `running` by a process of this host that no longer exists become
    /// `interrupted`.
    fn mark_stale_runs(&mut self) -> Result<()> {
        let Some(host) = process::host() else {
            return Ok(());
        };
        let mut st = self
            .conn
            .prepare("SELECT id, pid FROM runs WHERE status = 'running' AND host = ?1")
            .map_err(|e| self.err(e))?;
        let rows: Vec<(i64, Option<i64>)> = st
            .query_map([&host], |r| Ok((r.get(0)?, r.get(1)?)))
            .map_err(|e| db_err(&self.path, e))?
            .collect::<std::result::Result<_, _>>()
            .map_err(|e| db_err(&self.path, e))?;
        drop(st);
        for (id, pid) in rows {
            if let Some(pid) = pid {
                if !process::process_alive(pid) {
                    self.conn
                        .execute(
                            "UPDATE runs SET status = 'interrupted', error = 'process ended before the run finished' WHERE id = ?1 AND status = 'running'",
                            [id],
                        )
                        .map_err(|e| self.err(e))?;
                }
            }
        }
        Ok(())
    }

    /// `PRAGMA integrity_check` (`"ok"` when sound).
    pub fn integrity_check(&self) -> Result<String> {
        self.conn
            .query_row("PRAGMA integrity_check", [], |r| r.get(0))
            .map_err(|e| self.err(e))
    }
}
