//! The fields a scenario file may have, checked before it is read, so that a typo (`sped`,
//! `failAt`) is an error naming the field and the known one it resembles instead of a value
//! silently left at its default.

use serde_json::Value;

use crate::SimError;
use crate::error::short;

const TOP: &[&str] = &[
    "name",
    "description",
    "source",
    "world",
    "mission_ticks",
    "affinity_table",
    "robots",
    "tasks",
    "base_station",
];
const WORLD: &[&str] = &["width", "height"];
const BASE: &[&str] = &["x", "y"];
const TABLE: &[&str] = &["rows", "columns", "values"];
const ROBOT: &[&str] = &["id", "as_combinations", "x", "y", "speed", "fail_at"];
const TASK: &[&str] = &[
    "id",
    "target_type",
    "x",
    "y",
    "execution_ticks",
    "stimulus",
    "arrival_tick",
    "deadline_tick",
];

/// Checks every object of the file against the fields its place allows. Values of the wrong
/// type are left to the typed reader, which names their line and column.
pub(crate) fn check(v: &Value, name: &str) -> Result<(), SimError> {
    object(v, TOP, "the top level", name)?;
    if let Some(w) = v.get("world") {
        object(w, WORLD, "world", name)?;
    }
    if let Some(b) = v.get("base_station") {
        object(b, BASE, "base_station", name)?;
    }
    if let Some(t) = v.get("affinity_table") {
        object(t, TABLE, "affinity_table", name)?;
    }
    for (list, known) in [("robots", ROBOT), ("tasks", TASK)] {
        if let Some(Value::Array(items)) = v.get(list) {
            for (k, item) in items.iter().enumerate() {
                object(item, known, &format!("{list}[{k}]"), name)?;
            }
        }
    }
    Ok(())
}

fn object(v: &Value, known: &[&str], path: &str, name: &str) -> Result<(), SimError> {
    let Value::Object(map) = v else {
        return Ok(());
    };
    match map.keys().find(|k| !known.contains(&k.as_str())) {
        None => Ok(()),
        Some(field) => Err(SimError::UnknownField {
            name: name.to_owned(),
            path: path.to_owned(),
            field: short(field),
            suggestion: resembles(field, known).map(str::to_owned),
        }),
    }
}

/// The known field `field` most resembles: the same letters ignoring case and `_`, or at
/// most two edits away.
fn resembles<'a>(field: &str, known: &[&'a str]) -> Option<&'a str> {
    let plain = |s: &str| -> String {
        s.chars()
            .filter(|c| *c != '_' && *c != '-')
            .flat_map(char::to_lowercase)
            .collect()
    };
    let f = plain(field);
    if f.len() > 64 {
        return None;
    }
    known
        .iter()
        .map(|k| (edits(&f, &plain(k)), *k))
        .filter(|(d, _)| *d <= 2)
        .min_by_key(|(d, _)| *d)
        .map(|(_, k)| k)
}

/// Levenshtein distance (both strings short: the caller bounds them).
fn edits(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = if ca == *cb {
                prev
            } else {
                1 + prev.min(cur).min(row[j])
            };
            prev = cur;
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn typos_are_matched() {
        assert_eq!(resembles("sped", ROBOT), Some("speed"));
        assert_eq!(resembles("failAt", ROBOT), Some("fail_at"));
        assert_eq!(resembles("colour", ROBOT), None);
        assert_eq!(edits("kitten", "sitting"), 3);
    }
}
