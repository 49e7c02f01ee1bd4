//! The files of an evaluation run: `results.json` and `episodes.csv`
//! ([`write_results`], which `toponav eval` uses too), and for a run from
//! code (a method of one's own in Rust, a Python policy through the
//! binding) also `toponav eval`'s `REPORT.md` with paired significance
//! tests against a reference method ([`write_run_files`]).

use crate::io::{write_atomic, write_json};
use crate::journal::fingerprint;
use crate::plan::EvalPlan;
use crate::report::full::{write_report, ReportInput, ReportParts};
use crate::{aggregate_all, EpisodeRecord, EvalError, ResultRow, ResultsFile, TopoNavConfig};
use std::path::Path;

/// Writes `out/results.json` (rows of `records` in plan order, the config
/// and plan as [`fingerprint`]) and `out/episodes.csv`, as `toponav eval`
/// does; returns the rows.
pub fn write_results(
    out: &Path,
    plan: &EvalPlan,
    cfg: &TopoNavConfig,
    records: &[EpisodeRecord],
) -> Result<Vec<ResultRow>, EvalError> {
    let labels = plan.labels();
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

/// [`write_results`], then `out/REPORT.md` as `toponav eval` writes it
/// ([`crate::report::full::write_report`]: the same sections and side
/// files), every method compared to `reference` (paired tests on the same
/// episodes), without the example pictures (a registered method cannot be
/// rebuilt outside its run) and without faults or other arms. Returns the
/// rows of `results.json`.
pub fn write_run_files(
    out: &Path,
    plan: &EvalPlan,
    cfg: &TopoNavConfig,
    records: &[EpisodeRecord],
    reference: &str,
    models: &crate::Models,
) -> Result<Vec<ResultRow>, EvalError> {
    let rows = write_results(out, plan, cfg, records)?;
    let input = ReportInput {
        plan,
        cfg,
        jobs: rayon::current_num_threads(),
        records,
        rows: &rows,
        dir: out,
        reference,
        models,
    };
    let parts = ReportParts {
        pictures: false,
        compare_arms: false,
        faults: &[],
        progress: &|_, _| {},
        fault_progress: &|_, _, _, _, _| {},
        pass_done: &|| {},
    };
    write_report(input, parts)?;
    Ok(rows)
}
