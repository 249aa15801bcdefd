//! Writing: hands, objects, runs, history, grasps and their metrics.

use super::bulk::{self, MetricRow, MetricRows};
use super::kinds::ensure_kinds;
use super::process::host;
use super::record::{GraspRecord, HandRecord, HistoryRow, ObjectRecord, RunRecord};
use super::Database;
use crate::error::Result;
use rusqlite::{params, Transaction};
use std::collections::HashMap;

/// What storing a run's grasps did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StoreSummary {
    /// Grasps offered.
    pub grasps: usize,
    /// Grasps stored (the others were near-duplicates of stored ones).
    pub new: usize,
}

fn json<T: serde::Serialize>(v: &T) -> String {
    // Serialising plain records cannot fail.
    serde_json::to_string(v).unwrap_or_else(|_| "null".into())
}

pub(crate) fn upsert_hand(tx: &Transaction<'_>, h: &HandRecord) -> rusqlite::Result<i64> {
    tx.execute(
        "INSERT INTO hands(hash, name, source, dof_names, fingers, description)
         VALUES (?1, ?2, ?3, ?4, ?5, ?6) ON CONFLICT(hash) DO NOTHING",
        params![
            h.hash,
            h.name,
            h.source,
            json(&h.dof_names),
            h.fingers as i64,
            h.description
        ],
    )?;
    tx.query_row("SELECT id FROM hands WHERE hash = ?1", [&h.hash], |r| {
        r.get(0)
    })
}

pub(crate) fn upsert_object(tx: &Transaction<'_>, o: &ObjectRecord) -> rusqlite::Result<i64> {
    tx.execute(
        "INSERT INTO objects(hash, name, source, kind, scale, size_x, size_y, size_z, volume, mass, mu, torque_scale)
         VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12) ON CONFLICT(hash) DO NOTHING",
        params![
            o.hash, o.name, o.source, o.kind, o.scale, o.size[0], o.size[1], o.size[2], o.volume,
            o.mass, o.mu, o.torque_scale
        ],
    )?;
    tx.query_row("SELECT id FROM objects WHERE hash = ?1", [&o.hash], |r| {
        r.get(0)
    })
}

/// Grasps serialised per chunk by the encoding thread of [`insert_grasps`].
const ENCODE_CHUNK: usize = 1024;

/// A grasp's columns that take work to compute: its JSON texts (dofs, wrist, contacts,
/// objectives), its near-duplicate key, and its finger list.
struct Encoded {
    text: [String; 4],
    key: i64,
    fingers: String,
}

impl Encoded {
    fn new(g: &GraspRecord) -> Encoded {
        Encoded {
            text: [
                json(&g.dofs),
                json(&g.wrist),
                json(&g.quality_input),
                json(&g.objectives),
            ],
            key: g.config_key(),
            fingers: g.fingers.join(","),
        }
    }
}

/// Insert grasps (and their metrics) for a run; near-duplicates of stored grasps of the same
/// hand and object are skipped. Returns how many were new.
pub(crate) fn insert_grasps(
    tx: &Transaction<'_>,
    run: i64,
    hand: i64,
    object: i64,
    grasps: &[GraspRecord],
    kinds: &mut HashMap<String, i64>,
) -> rusqlite::Result<usize> {
    let mut names: Vec<&str> = Vec::new();
    for g in grasps {
        for m in &g.metrics {
            if !kinds.contains_key(&m.metric) && !names.contains(&m.metric.as_str()) {
                names.push(&m.metric);
            }
        }
    }
    ensure_kinds(tx, &names, kinds)?;
    let mut ins = tx.prepare_cached(
        "INSERT INTO grasps(run_id, hand_id, object_id, config_key, n_contacts, fingers, feasible,
                            violation, pareto_rank)
         VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)
         ON CONFLICT(hand_id, object_id, config_key) DO NOTHING",
    )?;
    let mut data = tx.prepare_cached(
        "INSERT INTO grasp_data(grasp_id, dofs, wrist, contacts, objectives) VALUES (?1, ?2, ?3, ?4, ?5)",
    )?;
    // The metric rows of the stored grasps, one bucket per kind, each in grasp-id order:
    // stored kind by kind in ascending kind order, they follow the `(metric_id, grasp_id)`
    // key of the table, and go in with one statement (see [`bulk`]).
    let first: Vec<(&str, i64)> = grasps.first().map_or(Vec::new(), |g| {
        g.metrics
            .iter()
            .map(|m| {
                let kind = kinds.get(&m.metric).copied().unwrap_or_default();
                (m.metric.as_str(), kind)
            })
            .collect()
    });
    let mut buckets: Vec<(i64, Vec<MetricRow>)> = first
        .iter()
        .map(|(_, k)| (*k, Vec::with_capacity(grasps.len())))
        .collect();
    let mut rows = MetricRows::default();
    let mut last_status: Option<(&str, u32)> = None;
    let mut new = 0;
    // A second thread serialises the JSON columns (and near-duplicate keys) chunk by chunk
    // while this one inserts: the text of later grasps is ready by the time SQLite needs it.
    std::thread::scope(|scope| -> rusqlite::Result<()> {
        let (send, receive) = std::sync::mpsc::sync_channel::<Vec<Encoded>>(4);
        scope.spawn(move || {
            for chunk in grasps.chunks(ENCODE_CHUNK) {
                if send.send(chunk.iter().map(Encoded::new).collect()).is_err() {
                    return; // the inserting side stopped on an error
                }
            }
        });
        for (chunk, encoded) in grasps.chunks(ENCODE_CHUNK).zip(receive.iter()) {
            for (g, e) in chunk.iter().zip(&encoded) {
                let n = ins.execute(params![
                    run,
                    hand,
                    object,
                    e.key,
                    g.quality_input.contacts.len() as i64,
                    e.fingers,
                    g.feasible,
                    g.violation,
                    g.pareto_rank as i64
                ])?;
                if n == 0 {
                    continue;
                }
                new += 1;
                let id = tx.last_insert_rowid();
                data.execute(params![id, e.text[0], e.text[1], e.text[2], e.text[3]])?;
                for (j, m) in g.metrics.iter().enumerate() {
                    // The kind (and bucket) in the same position of the first grasp when the
                    // name matches; a lookup otherwise.
                    let kind = match first.get(j) {
                        Some((name, kind)) if *name == m.metric => *kind,
                        _ => kinds.get(&m.metric).copied().unwrap_or_default(),
                    };
                    let b = match buckets.get(j) {
                        Some((k, _)) if *k == kind => j,
                        _ => match buckets.iter().position(|(k, _)| *k == kind) {
                            Some(b) => b,
                            None => {
                                buckets.push((kind, Vec::new()));
                                buckets.len() - 1
                            }
                        },
                    };
                    let status = match last_status {
                        Some((text, i)) if text == m.status => i,
                        _ => {
                            let i = rows.status(&m.status);
                            last_status = Some((&m.status, i));
                            i
                        }
                    };
                    buckets[b]
                        .1
                        .push((id, kind, m.value.filter(|v| v.is_finite()), status));
                }
            }
        }
        Ok(())
    })?;
    buckets.sort_by_key(|(k, _)| *k);
    rows.rows = Vec::with_capacity(buckets.iter().map(|(_, b)| b.len()).sum());
    for (_, bucket) in &buckets {
        rows.rows.extend_from_slice(bucket);
    }
    drop(buckets);
    bulk::insert_metric_rows(tx, rows)?;
    Ok(new)
}

impl Database {
    pub(crate) fn write<T>(
        &mut self,
        f: impl FnOnce(&Transaction<'_>, &mut HashMap<String, i64>) -> rusqlite::Result<T>,
    ) -> Result<T> {
        let path = self.path.clone();
        let mut kinds = self.kinds.clone();
        let tx = self
            .conn
            .transaction_with_behavior(rusqlite::TransactionBehavior::Immediate)
            .map_err(|e| super::db_err(&path, e))?;
        let out = f(&tx, &mut kinds).map_err(|e| super::db_err(&path, e))?;
        tx.commit().map_err(|e| super::db_err(&path, e))?;
        self.kinds = kinds;
        Ok(out)
    }

    /// [`Database::write`] with foreign-key enforcement off for this connection while the
    /// transaction runs (and on again after), for bulk inserts whose references the caller
    /// guarantees: rows that reference the run, hand, object and metric kinds this
    /// transaction itself reads or creates, and grasps it has just inserted. Other
    /// connections, and every other write of this one, still enforce them.
    pub(crate) fn write_trusted<T>(
        &mut self,
        f: impl FnOnce(&Transaction<'_>, &mut HashMap<String, i64>) -> rusqlite::Result<T>,
    ) -> Result<T> {
        let path = self.path.clone();
        self.conn
            .execute_batch("PRAGMA foreign_keys = OFF;")
            .map_err(|e| super::db_err(&path, e))?;
        let out = self.write(f);
        let on = self
            .conn
            .execute_batch("PRAGMA foreign_keys = ON;")
            .map_err(|e| super::db_err(&path, e));
        let out = out?;
        on?;
        Ok(out)
    }

    /// Record a run as started (status `running`), with its hand and object; returns its id.
    pub fn begin_run(
        &mut self,
        run: &RunRecord,
        hand: &HandRecord,
        object: &ObjectRecord,
    ) -> Result<i64> {
        let host = host();
        self.write(|tx, _| {
            let h = upsert_hand(tx, hand)?;
            let o = upsert_object(tx, object)?;
            tx.execute(
                "INSERT INTO runs(version, command, config, seed, algorithm, particles, iterations,
                                  objectives, reference, hand_id, object_id, status, host, pid)
                 VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, 'running', ?12, ?13)",
                params![
                    run.version,
                    run.command,
                    run.config,
                    run.seed as i64,
                    run.algorithm,
                    run.particles as i64,
                    run.iterations as i64,
                    json(&run.objectives),
                    run.reference.as_ref().map(json),
                    h,
                    o,
                    host,
                    i64::from(std::process::id())
                ],
            )?;
            Ok(tx.last_insert_rowid())
        })
    }

    /// Append one history row to a running run (its own transaction).
    pub fn add_history(&mut self, run: i64, row: &HistoryRow) -> Result<()> {
        self.write(|tx, _| {
            tx.execute(
                "INSERT OR REPLACE INTO history(run_id, iteration, evaluations, archive_size, feasible,
                                               hypervolume, best, front, snapshot)
                 VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)",
                params![
                    run,
                    row.iteration as i64,
                    row.evaluations as i64,
                    row.archive_size as i64,
                    row.feasible as i64,
                    row.hypervolume.filter(|v| v.is_finite()),
                    json(&row.best),
                    json(&row.front),
                    row.snapshot.as_ref().map(json)
                ],
            )?;
            Ok(())
        })
    }

    /// Store a run's final archive and mark it `done`, in one transaction.
    pub fn finish_run(
        &mut self,
        run: i64,
        grasps: &[GraspRecord],
        evaluations: usize,
        seconds: f64,
    ) -> Result<StoreSummary> {
        self.write_trusted(|tx, kinds| {
            let (hand, object): (i64, i64) = tx.query_row(
                "SELECT hand_id, object_id FROM runs WHERE id = ?1",
                [run],
                |r| Ok((r.get(0)?, r.get(1)?)),
            )?;
            let new = insert_grasps(tx, run, hand, object, grasps, kinds)?;
            tx.execute(
                "UPDATE runs SET status = 'done', finished = strftime('%Y-%m-%dT%H:%M:%fZ', 'now'),
                 evaluations = ?2, seconds = ?3, grasps = ?4, new_grasps = ?5 WHERE id = ?1",
                params![
                    run,
                    evaluations as i64,
                    seconds,
                    grasps.len() as i64,
                    new as i64
                ],
            )?;
            Ok(StoreSummary {
                grasps: grasps.len(),
                new,
            })
        })
    }

    /// Mark a run `failed` with the reason.
    pub fn fail_run(&mut self, run: i64, error: &str) -> Result<()> {
        self.write(|tx, _| {
            tx.execute(
                "UPDATE runs SET status = 'failed', finished = strftime('%Y-%m-%dT%H:%M:%fZ', 'now'),
                 error = ?2 WHERE id = ?1",
                params![run, error],
            )?;
            Ok(())
        })
    }
}
