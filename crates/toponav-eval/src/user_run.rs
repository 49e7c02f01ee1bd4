//! The files of an evaluation run: `results.json` and `episodes.csv`
//! ([`write_results`], which `toponav eval` uses too), and for a run from
//! code (a method of one's own in Rust, a Python policy through the
//! binding) also `REPORT.md` with the tables and paired significance
//! tests against a reference method ([`write_run_files`]), without
//! `toponav eval`'s pictures, seed spread and teach sections.

use crate::io::{write_atomic, write_json};
use crate::journal::fingerprint;
use crate::plan::EvalPlan;
use crate::report::render_report;
use crate::significance::{compare_all, significance_section};
use crate::{aggregate_all, EpisodeRecord, EvalError, ResultRow, ResultsFile, TopoNavConfig};
use std::path::Path;

/// Bootstrap resamples of the significance tests (as `toponav eval`).
const RESAMPLES: usize = 20_000;

/// Writes `out/results.json` (rows of `records` in plan order, the config
/// and plan as [`fingerprint`]) and `out/episodes.csv`, as `toponav eval`
/// does; returns the rows.
pub fn write_results(
    out: &Path,
    plan: &EvalPlan,
    cfg: &TopoNavConfig,
    records: &[EpisodeRecord],
) -> Result<Vec<ResultRow>, EvalError> {
    let labels: Vec<String> = plan.scenarios.iter().map(|s| s.label()).collect();
    let rows = aggregate_all(records, &labels, &plan.methods);
    let results = ResultsFile {
        schema: 1,
        rows: rows.clone(),
        config: fingerprint(plan, cfg)?,
    };
    write_json(&out.join("results.json"), &results)?;
    let mut csv = String::from(EpisodeRecord::CSV_HEADER);
    csv.push('\n');
    for r in records {
        csv.push_str(&r.csv_line());
        csv.push('\n');
    }
    write_atomic(&out.join("episodes.csv"), csv.as_bytes())?;
    Ok(rows)
}

/// [`write_results`], then `out/REPORT.md` with every method compared to
/// `reference` (paired tests on the same episodes; skipped when
/// `reference` is not in the plan). Returns the rows of `results.json`.
pub fn write_run_files(
    out: &Path,
    plan: &EvalPlan,
    cfg: &TopoNavConfig,
    records: &[EpisodeRecord],
    reference: &str,
) -> Result<Vec<ResultRow>, EvalError> {
    let rows = write_results(out, plan, cfg, records)?;
    let labels: Vec<String> = plan.scenarios.iter().map(|s| s.label()).collect();
    let mut report = render_report(&rows, &labels, &plan.methods, plan.episodes, &[]);
    if plan.methods.iter().any(|m| m == reference) && plan.methods.len() > 1 {
        let comparisons = compare_all(records, reference, RESAMPLES, 1);
        report.push_str(&significance_section(&comparisons));
    }
    write_atomic(&out.join("REPORT.md"), report.as_bytes())?;
    Ok(rows)
}
