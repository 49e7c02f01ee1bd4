//! The output contract, checked: what `results.json`, `scale.json`,
//! `bench.json`, `episode.json` and `topomap.json` must hold for other
//! tools to read them (ARCHITECTURE.md, "Contracts"). It checks shape, not
//! quality: keys, types, ranges and names, never whether a method did well.
//! `toponav check DIR...` and `.ci/run` use it.

use crate::methods::is_contract_method;
use serde_json::{Map, Value};
use std::path::{Path, PathBuf};

/// The files a folder is checked for, in the order they are reported.
pub const CONTRACT_FILES: [&str; 5] = [
    "results.json",
    "scale.json",
    "bench.json",
    "episode.json",
    "topomap.json",
];

/// The most bytes read from one file (an `episode.json` of a long
/// episode holds its whole trajectory).
pub const MAX_CONTRACT_BYTES: u64 = 256 << 20;

/// Keys every `results.json` row carries.
pub const ROW_KEYS: [&str; 10] = [
    "scenario",
    "method",
    "episodes",
    "success_rate",
    "nav_time_s",
    "trajectory_length_m",
    "coverage",
    "spl",
    "soft_spl",
    "collisions_per_episode",
];

/// Row fields that are fractions, in [0, 1] (null where undefined).
const FRACTIONS: [&str; 5] = [
    "success_rate",
    "coverage",
    "spl",
    "soft_spl",
    "timeout_rate",
];

/// Row fields that are non-negative (null where undefined: no success).
const NON_NEGATIVE: [&str; 3] = [
    "nav_time_s",
    "trajectory_length_m",
    "collisions_per_episode",
];

/// Scenario names of the contract; rows from a ROS map, a world file or
/// BARN carry `map:NAME`, `world:NAME` or `barn...` labels instead.
pub const CONTRACT_SCENARIOS: [&str; 3] = ["open", "features", "terrain"];

/// What one file was found to be.
#[derive(Debug, Clone, PartialEq)]
pub struct FileVerdict {
    /// The file checked.
    pub path: PathBuf,
    /// Breaches of the contract (empty: the file holds).
    pub problems: Vec<String>,
    /// Remarks that are not breaches: method names outside the contract
    /// (a registered custom method), figures not measured by this run.
    pub notes: Vec<String>,
}

impl FileVerdict {
    /// Whether the file holds.
    pub fn holds(&self) -> bool {
        self.problems.is_empty()
    }
}

/// Checks every contract file present in `dir`. A folder holding none of
/// them gives one verdict for the folder itself, with a problem.
pub fn check_folder(dir: &Path) -> Vec<FileVerdict> {
    let mut out: Vec<FileVerdict> = CONTRACT_FILES
        .iter()
        .map(|name| dir.join(name))
        .filter(|p| p.is_file())
        .map(|p| check_file(&p))
        .collect();
    if out.is_empty() {
        out.push(FileVerdict {
            path: dir.to_path_buf(),
            problems: vec![format!("holds none of {}", CONTRACT_FILES.join(", "))],
            notes: vec![],
        });
    }
    out
}

/// Checks one file by its name (`results.json`, ...).
pub fn check_file(path: &Path) -> FileVerdict {
    let mut v = FileVerdict {
        path: path.to_path_buf(),
        problems: vec![],
        notes: vec![],
    };
    let text = match toponav_core::fsutil::read_regular_string(path, MAX_CONTRACT_BYTES) {
        Ok(t) => t,
        Err(e) => {
            v.problems.push(format!("cannot be read: {e}"));
            return v;
        }
    };
    let doc: Value = match serde_json::from_str(&text) {
        Ok(d) => d,
        Err(e) => {
            v.problems.push(format!("not JSON: {e}"));
            return v;
        }
    };
    let Some(obj) = doc.as_object() else {
        v.problems.push("is not a JSON object".into());
        return v;
    };
    if !obj.get("schema").is_some_and(Value::is_u64) {
        v.problems
            .push("has no `schema` (a non-negative integer)".into());
    }
    match path.file_name().and_then(|n| n.to_str()) {
        Some("results.json") | Some("scale.json") => rows(obj, &mut v),
        Some("bench.json") => bench(obj, &mut v),
        Some("episode.json") => episode(obj, &mut v),
        Some("topomap.json") => topomap(obj, &mut v),
        _ => v
            .notes
            .push("not a contract file name; only `schema` checked".into()),
    }
    v
}

fn rows(obj: &Map<String, Value>, v: &mut FileVerdict) {
    let Some(rows) = obj.get("rows").and_then(Value::as_array) else {
        v.problems.push("has no `rows` list".into());
        return;
    };
    if rows.is_empty() {
        v.problems.push("`rows` is empty".into());
    }
    for (i, row) in rows.iter().enumerate() {
        let Some(r) = row.as_object() else {
            v.problems.push(format!("rows[{i}] is not an object"));
            continue;
        };
        row_fields(i, r, v);
    }
}

fn row_fields(i: usize, r: &Map<String, Value>, v: &mut FileVerdict) {
    let missing: Vec<&str> = ROW_KEYS
        .iter()
        .copied()
        .filter(|k| !r.contains_key(*k))
        .collect();
    if !missing.is_empty() {
        v.problems
            .push(format!("rows[{i}] lacks {}", missing.join(", ")));
    }
    match r.get("method").and_then(Value::as_str) {
        Some(m) if is_contract_method(m) => {}
        Some(m) => v.notes.push(format!(
            "rows[{i}].method `{m}` is not a contract name (a registered method?)"
        )),
        None => v.problems.push(format!("rows[{i}].method is not a string")),
    }
    match r.get("scenario").and_then(Value::as_str) {
        Some(s) if scenario_ok(s) => {}
        Some(s) => v.problems.push(format!(
            "rows[{i}].scenario `{s}` is not one of {} nor a map:/world:/barn label",
            CONTRACT_SCENARIOS.join(", ")
        )),
        None => v
            .problems
            .push(format!("rows[{i}].scenario is not a string")),
    }
    if !r.get("episodes").is_some_and(Value::is_u64) {
        v.problems
            .push(format!("rows[{i}].episodes is not a non-negative integer"));
    }
    for k in FRACTIONS {
        number_in(i, r, k, 0.0, 1.0, v);
    }
    for k in NON_NEGATIVE {
        number_in(i, r, k, 0.0, f64::INFINITY, v);
    }
    for (k, val) in r.iter().filter(|(k, _)| k.ends_with("_ci95")) {
        if !interval_ok(val) {
            v.problems.push(format!(
                "rows[{i}].{k} is not [lo, hi] with lo <= hi (or null)"
            ));
        }
    }
}

fn scenario_ok(s: &str) -> bool {
    CONTRACT_SCENARIOS.contains(&s)
        || s.starts_with("map:")
        || s.starts_with("world:")
        || s.starts_with("barn")
}

/// A present numeric field must be finite and within `[lo, hi]`; null is
/// allowed (a metric over no successful episode).
fn number_in(i: usize, r: &Map<String, Value>, k: &str, lo: f64, hi: f64, v: &mut FileVerdict) {
    match r.get(k) {
        None | Some(Value::Null) => {}
        Some(Value::Number(n)) => {
            let x = n.as_f64().unwrap_or(f64::NAN);
            if !(x.is_finite() && x >= lo && x <= hi) {
                v.problems
                    .push(format!("rows[{i}].{k} = {x} is outside [{lo}, {hi}]"));
            }
        }
        Some(_) => v.problems.push(format!("rows[{i}].{k} is not a number")),
    }
}

fn interval_ok(val: &Value) -> bool {
    match val {
        Value::Null => true,
        Value::Array(a) if a.len() == 2 => match (a[0].as_f64(), a[1].as_f64()) {
            (Some(lo), Some(hi)) => lo.is_finite() && hi.is_finite() && lo <= hi,
            _ => false,
        },
        _ => false,
    }
}

/// The figure names of the contract that `toponav bench` measures.
pub const BENCH_NAMES: [&str; 10] = [
    "sim.steps_per_s.reference",
    "sim.steps_per_s.obstacles_50",
    "sim.steps_per_s.obstacles_5000",
    "lidar.rays_per_s.obstacles_5000",
    "map.update_us.nodes_1000",
    "map.update_us.nodes_100000",
    "map.plan_ms.nodes_100000",
    "learn.updates_per_s.reference_mlp",
    "detector.forward_ms.single",
    "decision.p99_ms.nodes_100000",
];

fn bench(obj: &Map<String, Value>, v: &mut FileVerdict) {
    if !obj.get("machine").is_some_and(Value::is_string) {
        v.problems.push("has no `machine` string".into());
    }
    let Some(figs) = obj.get("figures").and_then(Value::as_array) else {
        v.problems.push("has no `figures` list".into());
        return;
    };
    let mut names = Vec::new();
    for (i, f) in figs.iter().enumerate() {
        let name = f.get("name").and_then(Value::as_str);
        let value = f.get("value").and_then(Value::as_f64);
        let unit = f.get("unit").and_then(Value::as_str);
        match (name, value, unit) {
            (Some(n), Some(x), Some(_)) if x.is_finite() => names.push(n),
            (Some(n), _, Some(_)) => v
                .problems
                .push(format!("figures[{i}] `{n}`: value is not a finite number")),
            _ => v.problems.push(format!(
                "figures[{i}] lacks a string name, a number value or a string unit"
            )),
        }
    }
    let absent: Vec<&str> = BENCH_NAMES
        .iter()
        .copied()
        .filter(|n| !names.contains(n))
        .collect();
    if !absent.is_empty() {
        v.notes.push(format!(
            "figures not measured by this run: {}",
            absent.join(", ")
        ));
    }
}

fn episode(obj: &Map<String, Value>, v: &mut FileVerdict) {
    if !obj.get("success").is_some_and(Value::is_boolean) {
        v.problems.push("has no `success` boolean".into());
    }
    match obj.get("coverage").and_then(Value::as_f64) {
        Some(c) if (0.0..=1.0).contains(&c) => {}
        _ => v
            .problems
            .push("has no `coverage` fraction in [0, 1]".into()),
    }
    for k in ["method", "scenario"] {
        if !obj.get(k).is_some_and(Value::is_string) {
            v.problems.push(format!("has no `{k}` string"));
        }
    }
    if !obj.get("trajectory").is_some_and(Value::is_array) {
        v.problems.push("has no `trajectory` list".into());
    }
}

fn topomap(obj: &Map<String, Value>, v: &mut FileVerdict) {
    for k in ["nodes", "edges"] {
        if !obj.get(k).is_some_and(Value::is_array) {
            v.problems.push(format!("has no `{k}` list"));
        }
    }
}
