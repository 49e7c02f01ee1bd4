//! The episode journal of an evaluation (`episodes.jsonl` in the output
//! folder), so that an interrupted `toponav eval` can be resumed
//! (`--resume DIR`) without rerunning the episodes it finished.
//!
//! Format: JSON lines. The first line is a [`JournalHeader`]: the
//! fingerprint of the plan and configuration (exactly the `config` value of
//! `results.json`, see [`fingerprint`]) and, opaque to this crate, how the
//! caller built the plan (the CLI keeps its flags there). Every further line
//! is one finished episode, `{"episode": K, "record": {...}, "check": H}`,
//! where `K` is the episode's index (0-based, plan order) within its
//! (scenario, method), `record` the [`EpisodeRecord`] and `H` its checksum
//! (FNV-1a, 64 bits, in hex, of the line's `{"episode", "record"}` as this
//! crate serialises them). Resuming refuses a record that does not match its
//! checksum (edited or corrupt), one outside the plan of the header's
//! fingerprint (scenario, method or episode index), and two lines for one
//! episode that disagree; an episode may appear twice only with the same
//! record (a lifelong method's world run again whole). The checksum detects
//! edits and corruption, not a forger: it is not a signature. Each line is written with one
//! `write` and synced before the run goes on, so a run killed at any moment
//! loses at most the episodes in flight; a last line cut short by the kill
//! is ignored with a warning (and cut off before new lines are appended).
//! Floats are written in shortest round-trip form and parsed exactly
//! (`serde_json`'s `float_roundtrip`), so a record read back equals the one
//! written and a resumed run's `results.json` is byte-identical to an
//! uninterrupted one.
//!
//! The journal is kept when the run completes: resuming a finished run
//! reruns nothing and rewrites the same outputs.

use crate::config::TopoNavConfig;
use crate::error::EvalError;
use crate::metrics::EpisodeRecord;
use crate::plan::EvalPlan;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::{BufRead, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// File name of the journal inside an evaluation's output folder.
pub const JOURNAL_FILE: &str = "episodes.jsonl";

/// Value of [`JournalHeader::journal`].
const KIND: &str = "toponav-eval-journal";

/// Byte cap of a journal read back: 8 GiB (a record is under 1 kB: ten
/// million episodes).
const MAX_JOURNAL_BYTES: u64 = 8 << 30;

/// Format version: 2 (records carry checksums; 1 had none).
const SCHEMA: u32 = 2;

/// The fingerprint of a plan and configuration: the `config` value of
/// `results.json`, `{"toponav": <config>, "plan": <plan record>}`.
pub fn fingerprint(plan: &EvalPlan, cfg: &TopoNavConfig) -> Result<Value, EvalError> {
    let encode = |e: serde_json::Error| EvalError::Encode {
        message: e.to_string(),
    };
    let toponav = serde_json::to_value(cfg).map_err(encode)?;
    let plan = serde_json::to_value(plan.record()).map_err(encode)?;
    Ok(serde_json::json!({ "toponav": toponav, "plan": plan }))
}

/// The first line of a journal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JournalHeader {
    /// Always `"toponav-eval-journal"`.
    pub journal: String,
    /// Format version (2).
    pub schema: u32,
    /// [`fingerprint`] of the plan and configuration the episodes belong to.
    pub fingerprint: Value,
    /// How the caller built the plan (free-form; the CLI keeps its flags).
    #[serde(default)]
    pub invocation: Value,
}

/// One finished episode, a line after the header.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Entry {
    episode: usize,
    record: EpisodeRecord,
    /// [`checksum`] of `episode` and `record`.
    check: String,
}

/// What a line's checksum covers, serialised as the line holds it.
#[derive(Serialize)]
struct Checked<'a> {
    episode: usize,
    record: &'a EpisodeRecord,
}

/// The checksum of one journal record: FNV-1a (64 bits) of
/// `{"episode": K, "record": {...}}` as serialised here, in hex.
fn checksum(episode: usize, record: &EpisodeRecord) -> Result<String, String> {
    let text = serde_json::to_string(&Checked { episode, record }).map_err(|e| e.to_string())?;
    Ok(format!("{:016x}", crate::stats::stable_hash(&text)))
}

/// The journal line of finished episode `episode` (0-based, plan order
/// within its scenario and method): what [`Journal::record`] appends, less
/// the newline.
pub fn entry_line(episode: usize, record: &EpisodeRecord) -> Result<String, EvalError> {
    serde_json::to_string(&Entry {
        episode,
        record: record.clone(),
        check: checksum(episode, record).map_err(|message| EvalError::Encode { message })?,
    })
    .map_err(|e| EvalError::Encode {
        message: e.to_string(),
    })
}

/// The plan a journal's fingerprint describes: scenario labels, methods and
/// episodes per (scenario, method); `None` when the fingerprint holds no
/// plan record.
fn plan_of(fingerprint: &Value) -> Option<(Vec<String>, Vec<String>, usize)> {
    let plan = fingerprint.get("plan")?;
    let names = |k: &str| -> Option<Vec<String>> {
        plan.get(k)?
            .as_array()?
            .iter()
            .map(|v| v.as_str().map(str::to_string))
            .collect()
    };
    let episodes = usize::try_from(plan.get("episodes")?.as_u64()?).ok()?;
    Some((names("scenarios")?, names("methods")?, episodes))
}

/// (scenario, method, episode index within them).
type Key = (String, String, usize);

/// An open journal: the episodes finished so far, and the file each newly
/// finished one is appended to. Shared by the harness's threads.
pub struct Journal {
    path: PathBuf,
    header: JournalHeader,
    file: Mutex<File>,
    finished: Mutex<BTreeMap<Key, EpisodeRecord>>,
    warnings: Vec<String>,
}

impl std::fmt::Debug for Journal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Journal")
            .field("path", &self.path)
            .field("finished", &self.len())
            .finish()
    }
}

fn input(path: &Path, message: impl Into<String>) -> EvalError {
    EvalError::Input {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

fn io(path: &Path, source: std::io::Error) -> EvalError {
    EvalError::Io {
        path: path.to_path_buf(),
        source,
    }
}

fn parse_header(path: &Path, line: &[u8]) -> Result<JournalHeader, EvalError> {
    let h: JournalHeader = toponav_core::parse::from_json_slice(line)
        .map_err(|e| input(path, format!("line 1: not an eval journal header: {e}")))?;
    if h.journal == KIND && h.schema == 1 {
        return Err(input(
            path,
            "line 1: a journal of schema 1, written by an older toponav (its records carry no checksums, so they cannot be checked); start afresh without --resume",
        ));
    }
    if h.journal != KIND || h.schema != SCHEMA {
        return Err(input(
            path,
            format!(
                "line 1: `{}` schema {}, expected `{KIND}` schema {SCHEMA}",
                h.journal, h.schema
            ),
        ));
    }
    Ok(h)
}

/// Where two JSON values first differ, as `field: A there, B here`.
fn first_difference(there: &Value, here: &Value, at: &str) -> Option<String> {
    let name = if at.is_empty() { "(top level)" } else { at };
    match (there, here) {
        (Value::Object(a), Value::Object(b)) => {
            let keys: std::collections::BTreeSet<&String> = a.keys().chain(b.keys()).collect();
            keys.into_iter().find_map(|k| {
                let sub = if at.is_empty() {
                    k.clone()
                } else {
                    format!("{at}.{k}")
                };
                match (a.get(k), b.get(k)) {
                    (Some(x), Some(y)) => first_difference(x, y, &sub),
                    (x, y) => Some(format!(
                        "{sub}: {} in the journal, {} in this command",
                        x.map_or("absent".into(), Value::to_string),
                        y.map_or("absent".into(), Value::to_string)
                    )),
                }
            })
        }
        (Value::Array(a), Value::Array(b)) if a.len() == b.len() => a
            .iter()
            .zip(b)
            .enumerate()
            .find_map(|(i, (x, y))| first_difference(x, y, &format!("{at}[{i}]"))),
        (a, b) if a == b => None,
        (a, b) => Some(format!("{name}: {a} in the journal, {b} in this command")),
    }
}

/// Range checks of a journal record: what no finished episode can hold.
/// Errors name the field (`record.coverage`) and the expected range.
fn check_record(r: &EpisodeRecord) -> Result<(), String> {
    let nonneg = [
        ("time_s", r.time_s),
        ("path_length_m", r.path_length_m),
        ("shortest_path_m", r.shortest_path_m),
        ("start_goal_distance_m", r.start_goal_distance_m),
        ("final_goal_distance_m", r.final_goal_distance_m),
        ("time_limit_s", r.time_limit_s),
    ];
    for (f, v) in nonneg {
        if !(v.is_finite() && v >= 0.0) {
            return Err(format!(
                "field `record.{f}`: expected a finite number >= 0, got {v}"
            ));
        }
    }
    if !(0.0..=1.0).contains(&r.coverage) {
        return Err(format!(
            "field `record.coverage`: expected a fraction in [0, 1], got {}",
            r.coverage
        ));
    }
    Ok(())
}

/// A parsed line against its checksum and the plan (scenario labels,
/// methods, episodes per pair of them).
fn check_entry(e: &Entry, plan: Option<&(Vec<String>, Vec<String>, usize)>) -> Result<(), String> {
    let want = checksum(e.episode, &e.record)?;
    if e.check != want {
        return Err(format!(
            "field `check`: the record does not match its checksum ({} written, {want} for what the line holds): it was edited or corrupted; start afresh without --resume",
            e.check
        ));
    }
    if let Some((scenarios, methods, episodes)) = plan {
        let r = &e.record;
        if !scenarios.contains(&r.scenario)
            || !methods.contains(&r.method)
            || e.episode >= *episodes
        {
            return Err(format!(
                "episode {} of `{}` on `{}` is outside this evaluation's plan (scenarios {}, methods {}, episodes 0..{episodes})",
                e.episode,
                r.method,
                r.scenario,
                scenarios.join(", "),
                methods.join(", ")
            ));
        }
    }
    Ok(())
}

impl Journal {
    /// Starts a new journal at `path` (replacing any file there) for the
    /// plan and configuration with [`fingerprint`] `fingerprint`.
    pub fn create(path: &Path, fingerprint: Value, invocation: Value) -> Result<Self, EvalError> {
        let header = JournalHeader {
            journal: KIND.into(),
            schema: SCHEMA,
            fingerprint,
            invocation,
        };
        let mut line = serde_json::to_string(&header).map_err(|e| input(path, e.to_string()))?;
        line.push('\n');
        // Atomically: a journal on disk always has its whole header.
        crate::io::write_atomic(path, line.as_bytes())?;
        let file = OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(|e| io(path, e))?;
        Ok(Journal {
            path: path.to_path_buf(),
            header,
            file: Mutex::new(file),
            finished: Mutex::new(BTreeMap::new()),
            warnings: Vec::new(),
        })
    }

    /// Reads only the header of the journal at `path` (to learn how its
    /// plan was built before building it). Errors name the file.
    pub fn read_header(path: &Path) -> Result<JournalHeader, EvalError> {
        let f = toponav_core::fsutil::regular_file(path)
            .and_then(|_| File::open(path))
            .map_err(|e| {
                input(
                    path,
                    format!("cannot read the journal ({e}); nothing to resume here"),
                )
            })?;
        let mut line = Vec::new();
        std::io::BufReader::new(f)
            .read_until(b'\n', &mut line)
            .map_err(|e| input(path, format!("cannot read: {e}")))?;
        parse_header(path, &line)
    }

    /// Opens the journal at `path` to resume the run whose plan and
    /// configuration have [`fingerprint`] `fingerprint`: refuses (an
    /// [`EvalError::Input`] naming the file) a missing or corrupt journal
    /// or one of another plan or configuration (naming the first field that
    /// differs). A last line cut short is dropped with a warning
    /// ([`Journal::warnings`]).
    pub fn resume(path: &Path, fingerprint: &Value) -> Result<Self, EvalError> {
        let header = Journal::read_header(path)?;
        if let Some(d) = first_difference(&header.fingerprint, fingerprint, "") {
            return Err(input(
                path,
                format!(
                    "the journal was written by a different evaluation ({d}); resume with \
                     the original settings, or start afresh without --resume"
                ),
            ));
        }
        let bytes = toponav_core::fsutil::read_regular(path, MAX_JOURNAL_BYTES)
            .map_err(|e| input(path, format!("cannot read: {e}")))?;
        let plan = plan_of(fingerprint);
        let mut finished: BTreeMap<Key, (EpisodeRecord, usize)> = BTreeMap::new();
        let mut warnings = Vec::new();
        let mut keep = bytes.len();
        let mut start = bytes
            .iter()
            .position(|&b| b == b'\n')
            .map_or(bytes.len(), |i| i + 1);
        let mut line_no = 1;
        while start < bytes.len() {
            line_no += 1;
            let end = bytes[start..]
                .iter()
                .position(|&b| b == b'\n')
                .map_or(bytes.len(), |i| start + i);
            let line = &bytes[start..end];
            if !line.iter().all(u8::is_ascii_whitespace) {
                match toponav_core::parse::from_json_slice::<Entry>(line)
                    .and_then(|e| check_record(&e.record).map(|()| e))
                {
                    Ok(e) => {
                        let line_err = |m: String| input(path, format!("line {line_no}: {m}"));
                        check_entry(&e, plan.as_ref()).map_err(line_err)?;
                        let key = (
                            e.record.scenario.clone(),
                            e.record.method.clone(),
                            e.episode,
                        );
                        if let Some((earlier, at)) = finished.get(&key) {
                            if *earlier != e.record {
                                return Err(line_err(format!(
                                    "episode {} of `{}` on `{}` contradicts line {at} (two different records for one episode)",
                                    e.episode, e.record.method, e.record.scenario
                                )));
                            }
                        }
                        finished.insert(key, (e.record, line_no));
                    }
                    // Cut short: the last line, without its newline (each
                    // line is written whole with its newline in one write).
                    // A complete line that does not parse is corrupt.
                    Err(_) if end == bytes.len() => {
                        warnings.push(format!(
                            "{}: line {line_no} is cut short (the run was stopped while \
                             writing it); ignored, that episode runs again",
                            path.display()
                        ));
                        keep = start;
                    }
                    Err(e) => return Err(input(path, format!("line {line_no}: corrupt: {e}"))),
                }
            }
            start = end + 1;
        }
        let file = OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(|e| io(path, e))?;
        if keep < bytes.len() {
            file.set_len(keep as u64).map_err(|e| io(path, e))?;
            file.sync_data().map_err(|e| io(path, e))?;
        }
        Ok(Journal {
            path: path.to_path_buf(),
            header,
            file: Mutex::new(file),
            finished: Mutex::new(finished.into_iter().map(|(k, (r, _))| (k, r)).collect()),
            warnings,
        })
    }

    /// The journal's file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Its header.
    pub fn header(&self) -> &JournalHeader {
        &self.header
    }

    /// What [`Journal::resume`] had to ignore (a truncated last line).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// Episodes finished so far.
    pub fn len(&self) -> usize {
        self.finished.lock().map_or(0, |f| f.len())
    }

    /// Whether no episode is finished yet.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The record of episode `episode` (0-based, plan order) of `method` on
    /// `scenario`, if it finished.
    pub fn finished(&self, scenario: &str, method: &str, episode: usize) -> Option<EpisodeRecord> {
        let f = self.finished.lock().ok()?;
        f.get(&(scenario.to_string(), method.to_string(), episode))
            .cloned()
    }

    /// Appends a finished episode (one line, synced). An episode that is
    /// there already (a lifelong method's world run again whole) is
    /// appended again (with the same record: a resumed journal refuses two
    /// lines for one episode that disagree).
    pub fn record(&self, episode: usize, rec: &EpisodeRecord) -> Result<(), EvalError> {
        let key = (rec.scenario.clone(), rec.method.clone(), episode);
        let mut line = entry_line(episode, rec)?;
        line.push('\n');
        {
            let mut f = self.file.lock().map_err(|_| EvalError::Internal {
                message: "journal lock poisoned".into(),
            })?;
            f.write_all(line.as_bytes())
                .and_then(|_| f.sync_data())
                .map_err(|e| io(&self.path, e))?;
        }
        if let Ok(mut f) = self.finished.lock() {
            f.insert(key, rec.clone());
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn records_out_of_range_are_named() {
        let r: EpisodeRecord = serde_json::from_value(json!({
            "scenario": "open", "method": "dwa", "world_seed": 1, "pair": 0,
            "episode_seed": 1, "success": true, "time_s": 9.3, "path_length_m": 8.8,
            "coverage": 0.5, "collisions": 0, "timed_out": false, "shortest_path_m": 9.2,
            "start_goal_distance_m": 9.1, "final_goal_distance_m": 0.4, "time_limit_s": 60.0
        }))
        .unwrap();
        assert_eq!(check_record(&r), Ok(()));
        let mut bad = r.clone();
        bad.coverage = 7.5;
        assert!(check_record(&bad).unwrap_err().contains("record.coverage"));
        let mut bad = r;
        bad.time_s = -1.0;
        assert!(check_record(&bad).unwrap_err().contains("record.time_s"));
    }

    #[test]
    fn the_first_difference_is_named() {
        let a = json!({"plan": {"episodes": 10, "methods": ["dwa"]}, "toponav": {"x": 1.5}});
        let b = json!({"plan": {"episodes": 2, "methods": ["dwa"]}, "toponav": {"x": 1.5}});
        assert_eq!(
            first_difference(&a, &b, "").unwrap(),
            "plan.episodes: 10 in the journal, 2 in this command"
        );
        let c = json!({"plan": {"episodes": 10, "methods": ["dwa", "frontier"]}, "toponav": {"x": 1.5}});
        assert!(first_difference(&a, &c, "")
            .unwrap()
            .starts_with("plan.methods: [\"dwa\"] in the journal"));
        assert_eq!(first_difference(&a, &a.clone(), ""), None);
    }

    fn rec(method: &str) -> EpisodeRecord {
        serde_json::from_value(json!({
            "scenario": "open", "method": method, "world_seed": 1, "pair": 0,
            "episode_seed": 1, "success": true, "time_s": 9.3, "path_length_m": 8.8,
            "coverage": 0.5, "collisions": 0, "timed_out": false, "shortest_path_m": 9.2,
            "start_goal_distance_m": 9.1, "final_goal_distance_m": 0.4, "time_limit_s": 60.0
        }))
        .unwrap()
    }

    /// Resumes a journal of plan (open; dwa; 2 episodes) whose lines after
    /// the header are `lines`; the error text, or the episodes it holds.
    fn resume_with(name: &str, lines: &[String]) -> Result<usize, String> {
        let dir =
            std::env::temp_dir().join(format!("toponav-journal-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(JOURNAL_FILE);
        let fp =
            json!({"plan": {"scenarios": ["open"], "methods": ["dwa"], "episodes": 2, "seed": 1}});
        Journal::create(&path, fp.clone(), Value::Null).unwrap();
        let mut text = std::fs::read_to_string(&path).unwrap();
        for l in lines {
            text.push_str(l);
            text.push('\n');
        }
        std::fs::write(&path, text).unwrap();
        let r = Journal::resume(&path, &fp)
            .map(|j| j.len())
            .map_err(|e| e.to_string());
        let _ = std::fs::remove_dir_all(&dir);
        r
    }

    #[test]
    fn a_resumed_journal_believes_only_what_checks_out() {
        let good = entry_line(0, &rec("dwa")).unwrap();
        assert_eq!(resume_with("good", &[good.clone(), good.clone()]), Ok(1));
        // An edited record no longer matches its checksum.
        let flipped = good.replacen("\"success\":true", "\"success\":false", 1);
        let e = resume_with("flipped", &[flipped]).unwrap_err();
        assert!(e.contains("line 2") && e.contains("checksum"), "{e}");
        // Two different records for one episode, each with a valid checksum.
        let mut other = rec("dwa");
        other.time_s = 12.0;
        let e = resume_with(
            "contradiction",
            &[good.clone(), entry_line(0, &other).unwrap()],
        )
        .unwrap_err();
        assert!(
            e.contains("line 3") && e.contains("contradicts line 2"),
            "{e}"
        );
        // Records outside the plan: another method, an episode index past it.
        let e = resume_with("method", &[entry_line(0, &rec("frontier")).unwrap()]).unwrap_err();
        assert!(e.contains("outside this evaluation's plan"), "{e}");
        let e = resume_with("index", &[entry_line(5, &rec("dwa")).unwrap()]).unwrap_err();
        assert!(
            e.contains("episode 5") && e.contains("episodes 0..2"),
            "{e}"
        );
        // A line without its checksum (schema 1's) is refused.
        let e = resume_with(
            "unchecked",
            &[json!({"episode": 0, "record": rec("dwa")}).to_string()],
        )
        .unwrap_err();
        assert!(e.contains("line 2") && e.contains("check"), "{e}");
    }
}
