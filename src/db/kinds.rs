//! The metric kinds: one row per metric name in `metric_kinds`, and the `grasp_view` with a
//! column per kind, rebuilt when a kind is added.

use super::schema;
use rusqlite::{OptionalExtension, Transaction};
use std::collections::HashMap;

/// Metric names must be plain identifiers: they become view columns.
fn valid_metric_name(n: &str) -> bool {
    !n.is_empty()
        && n.chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-' || c == '_')
}

/// Insert missing metric kinds (rebuilding `grasp_view` when one is added).
pub(crate) fn ensure_kinds<S: AsRef<str>>(
    tx: &Transaction<'_>,
    names: &[S],
    cache: &mut HashMap<String, i64>,
) -> rusqlite::Result<bool> {
    let mut added = false;
    for n in names {
        let n = n.as_ref();
        if cache.contains_key(n) {
            continue;
        }
        if !valid_metric_name(n) {
            return Err(rusqlite::Error::InvalidParameterName(format!(
                "metric name '{n}' (expected lower-case letters, digits, '-' and '_')"
            )));
        }
        let id: Option<i64> = tx
            .query_row("SELECT id FROM metric_kinds WHERE name = ?1", [n], |r| {
                r.get(0)
            })
            .optional()?;
        let id = match id {
            Some(id) => id,
            None => {
                tx.execute("INSERT INTO metric_kinds(name) VALUES (?1)", [n])?;
                added = true;
                tx.last_insert_rowid()
            }
        };
        cache.insert(n.to_string(), id);
    }
    let view_exists: i64 = tx.query_row(
        "SELECT count(*) FROM sqlite_master WHERE type = 'view' AND name = 'grasp_view'",
        [],
        |r| r.get(0),
    )?;
    if added || view_exists == 0 {
        let mut st = tx.prepare("SELECT id, name FROM metric_kinds ORDER BY id")?;
        let kinds: Vec<(i64, String)> = st
            .query_map([], |r| Ok((r.get(0)?, r.get(1)?)))?
            .collect::<rusqlite::Result<_>>()?;
        tx.execute_batch(&schema::grasp_view_sql(&kinds))?;
    }
    Ok(added)
}
