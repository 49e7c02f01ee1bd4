//! The whole `REPORT.md` of an evaluation, assembled in one place: Table I
//! and II with the example pictures, the paired significance tests
//! (`significance.json`), the claims table, perception, the spread across
//! training seeds (`seeds.json`), the information arms (with
//! `--compare-arms`), prior experience, early and late episodes, learning,
//! and the robustness table (`robustness.json`, with faults). `toponav
//! eval` and a run from code ([`crate::user_run::write_run_files`]) both
//! write it with [`write_report`].

use crate::config::TopoNavConfig;
use crate::error::EvalError;
use crate::experiments::faults::{cases, run_cases};
use crate::io::{write_atomic, write_json};
use crate::metrics::EpisodeRecord;
use crate::models::Models;
use crate::plan::EvalPlan;
use crate::results::ResultRow;
use crate::significance::{compare_all, significance_section};
use crate::stats::stable_hash;
use serde_json::json;
use std::path::Path;

/// The method `toponav eval`'s significance tests compare every other
/// method with.
pub const REFERENCE: &str = "toponav";

/// Bootstrap resamples of the significance tests: more than the intervals
/// use, since with Holm over ~70 tests 2 000 would put a floor of ~0.035
/// under every adjusted p.
pub const SIGNIFICANCE_RESAMPLES: usize = 20_000;

/// What the report is about: the finished main run.
#[derive(Clone, Copy)]
pub struct ReportInput<'a> {
    /// The plan that ran.
    pub plan: &'a EvalPlan,
    /// Its configuration.
    pub cfg: &'a TopoNavConfig,
    /// Worker threads for the report's own runs (seeds, arms, faults).
    pub jobs: usize,
    /// Its episodes, sorted as [`crate::evaluate::run_plan`] sorts them.
    pub records: &'a [EpisodeRecord],
    /// The rows of `results.json`.
    pub rows: &'a [ResultRow],
    /// The method every other one is compared with (paired tests on the
    /// same episodes), [`REFERENCE`] for `toponav eval`.
    pub reference: &'a str,
    /// The output folder (pictures, `significance.json`, `seeds.json`,
    /// `arms.json`, `robustness.json`, `REPORT.md`).
    pub dir: &'a Path,
    /// The models and teach traversals of the run (the report's own runs
    /// use them too, and its "Prior experience" section lists the
    /// traversals they hold).
    pub models: &'a Models,
}

/// Which optional parts to add, and how to show their progress.
#[derive(Clone, Copy)]
pub struct ReportParts<'a> {
    /// Re-run and draw each (scenario, method)'s first episode (built-in
    /// methods only: a registered one cannot be rebuilt here).
    pub pictures: bool,
    /// Rerun the arm-sensitive methods in the other information arms.
    pub compare_arms: bool,
    /// Faults to run the plan again with, one case each (`KIND`, value).
    pub faults: &'a [(String, f64)],
    /// Progress of a pass of extra runs: `(done, total)`, `done == 0`
    /// starting a pass.
    pub progress: &'a (dyn Fn(usize, usize) + Sync),
    /// Progress of fault case `k` of `n`: `(k, n, its label, done, total)`.
    pub fault_progress: &'a (dyn Fn(usize, usize, &str, usize, usize) + Sync),
    /// A pass of extra runs is over.
    pub pass_done: &'a dyn Fn(),
}

/// Writes `REPORT.md` and the side files its sections make.
pub fn write_report(input: ReportInput, parts: ReportParts) -> Result<(), EvalError> {
    let ReportInput {
        plan,
        cfg,
        jobs,
        records,
        rows,
        dir,
        reference,
        models,
    } = input;
    let labels = plan.labels();
    let images = if parts.pictures {
        crate::viz::examples::example_pictures(plan, cfg, dir, models)?
    } else {
        Vec::new()
    };
    let notes = [
        super::seed_paragraph(plan.seed),
        super::arms::arm_paragraph(cfg.teach.arm),
    ];
    let mut report =
        super::render_report_with(rows, &labels, &plan.methods, plan.episodes, &images, &notes);
    let comparisons = compare_all(
        records,
        reference,
        SIGNIFICANCE_RESAMPLES,
        stable_hash("significance"),
    );
    report.push_str(&significance_section(&comparisons));
    report.push_str(&super::claims::claims_section(records, &labels));
    write_json(
        &dir.join("significance.json"),
        &json!({"schema": 1, "reference": reference, "comparisons": comparisons}),
    )?;
    report.push_str(&super::perception::perception_section(
        &crate::paths::resolve("assets/detector/detector_eval.json"),
        &plan.methods,
        rows,
    ));
    report.push_str(&super::seeds::seed_spread_section(
        plan,
        cfg,
        jobs,
        records,
        dir,
        parts.progress,
        models,
    )?);
    (parts.pass_done)();
    if parts.compare_arms {
        report.push_str(&super::arms::arms_section(
            plan,
            cfg,
            jobs,
            records,
            dir,
            parts.progress,
            models,
        )?);
        (parts.pass_done)();
    }
    report.push_str(&super::teach::teach_section(
        &plan.methods,
        cfg,
        &crate::teach::taught_worlds(models),
        models,
    ));
    report.push_str(&super::lifelong::lifelong_section(
        records,
        &labels,
        &plan.methods,
        cfg,
        models,
    ));
    report.push_str(&super::learning::learning_section(&plan.methods, cfg, dir));
    if !parts.faults.is_empty() {
        report.push_str(&fault_section(input, parts, &labels)?);
    }
    write_atomic(&dir.join("REPORT.md"), report.as_bytes())?;
    Ok(())
}

/// The robustness section, with `robustness.json`.
fn fault_section(
    input: ReportInput,
    parts: ReportParts,
    labels: &[String],
) -> Result<String, EvalError> {
    let list = cases(parts.faults)?;
    let progress = |case: usize, done: usize, total: usize| {
        (parts.fault_progress)(case, list.len(), &list[case].label, done, total)
    };
    let runs = run_cases(
        input.plan,
        input.cfg,
        input.jobs,
        &list,
        &progress,
        input.models,
    )?;
    (parts.pass_done)();
    write_json(
        &input.dir.join("robustness.json"),
        &super::faults::robustness_json(&runs),
    )?;
    Ok(super::faults::robustness_section(
        input.rows,
        input.records,
        &runs,
        labels,
        &input.plan.methods,
    ))
}
