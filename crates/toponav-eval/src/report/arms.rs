//! The information arms side by side (REPORT.md "Information arms",
//! `arms.json`), from the experiment of [`crate::experiments::arms`].

use crate::arm::Arm;
use crate::config::TopoNavConfig;
use crate::error::EvalError;
use crate::experiments::arms::{run_arms, ArmCell};
use crate::io::write_json;
use crate::metrics::EpisodeRecord;
use crate::models::Models;
use crate::plan::EvalPlan;
use std::fmt::Write as _;
use std::path::Path;

/// Runs the arm-sensitive methods of `plan` in every arm but `cfg`'s
/// ([`run_arms`]), writes `arms.json` into `out_dir` and returns the
/// REPORT.md section (empty when no method is arm-sensitive).
pub fn arms_section(
    plan: &EvalPlan,
    cfg: &TopoNavConfig,
    jobs: usize,
    records: &[EpisodeRecord],
    out_dir: &Path,
    progress: &(dyn Fn(usize, usize) + Sync),
    models: &Models,
) -> Result<String, EvalError> {
    let Some(runs) = run_arms(plan, cfg, jobs, records, progress, models)? else {
        return Ok(String::new());
    };
    let own = cfg.teach.arm;
    write_json(
        &out_dir.join("arms.json"),
        &serde_json::json!({"schema": 1, "plan": plan.record(), "run_arm": own.name(), "cells": runs.cells}),
    )?;
    Ok(render_section(
        &runs.cells,
        own,
        &plan.labels(),
        &runs.methods,
        plan.episodes,
    ))
}

/// The paragraph above Table I: the arm its numbers come from.
pub fn arm_paragraph(arm: Arm) -> String {
    format!(
        "Information arm of every table below: `{}` ({}; `toponav eval --arm NAME` picks \
         another, `--compare-arms` adds the \"Information arms\" section).\n\n",
        arm.name(),
        arm.describe()
    )
}

/// The section: one row per method and scenario, success and SPL per arm.
pub fn render_section(
    cells: &[ArmCell],
    own: Arm,
    labels: &[String],
    methods: &[String],
    episodes: usize,
) -> String {
    let mut s = String::from("## Information arms\n\n");
    let _ = writeln!(
        s,
        "What each method is told, three ways (`toponav eval --arm NAME`; the tables above are \
         the `{}` arm). The methods below are those an arm changes anything for, on the same \
         {episodes} episodes per scenario (where an arm tells a method nothing new, its \
         episodes are the same as in the other arm and were run once); `arms.json` holds \
         the numbers. Learned methods other than `toponav` are left out: they were trained \
         without prior maps, and no arm changes anything else for them.\n",
        own.name()
    );
    for a in Arm::ALL {
        let _ = writeln!(s, "- `{}`: {}.", a.name(), a.describe());
    }
    s.push_str("\n| method | scenario |");
    for a in Arm::ALL {
        let _ = write!(s, " {} success | SPL |", a.name());
    }
    s.push_str("\n|---|---|");
    for _ in Arm::ALL {
        s.push_str("---|---|");
    }
    s.push('\n');
    for m in methods {
        for sc in labels {
            let _ = write!(s, "| {m} | {sc} |");
            for a in Arm::ALL {
                match cells
                    .iter()
                    .find(|c| c.arm == a.name() && &c.method == m && &c.scenario == sc)
                {
                    Some(c) => {
                        let _ = write!(s, " {:.0} % | {:.2} |", c.success_rate * 100.0, c.spl);
                    }
                    None => s.push_str(" — | — |"),
                }
            }
            s.push('\n');
        }
    }
    s.push_str(
        "\nThe learned `toponav` was trained without prior maps: its `same-prior` row is \
         untrained for that arm (`toponav-heuristic`, which does not learn, is not).\n\n",
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiments::arms::cells;

    fn rec(method: &str, success: bool) -> EpisodeRecord {
        EpisodeRecord {
            scenario: "open".into(),
            method: method.into(),
            world_seed: 1,
            pair: 0,
            episode_seed: 1000,
            success,
            time_s: 10.0,
            path_length_m: 10.0,
            coverage: 0.5,
            collisions: 0,
            timed_out: !success,
            shortest_path_m: 5.0,
            start_goal_distance_m: 5.0,
            final_goal_distance_m: if success { 0.1 } else { 3.0 },
            time_limit_s: 100.0,
            map_nodes: None,
            stale_stops: 0,
        }
    }

    #[test]
    fn cells_count_success_and_spl_and_the_table_has_a_column_per_arm() {
        let recs = vec![rec("ving", true), rec("ving", false), rec("dwa", true)];
        let labels = vec!["open".to_string()];
        let c = cells(Arm::SamePrior, &recs, &labels, &["ving".to_string()]);
        assert_eq!(c.len(), 1);
        assert_eq!(c[0].episodes, 2);
        assert!((c[0].success_rate - 0.5).abs() < 1e-12);
        assert!((c[0].spl - 0.25).abs() < 1e-12);
        let s = render_section(&c, Arm::Reference, &labels, &["ving".to_string()], 2);
        assert!(
            s.contains("| ving | open | — | — | 50 % | 0.25 | — | — |"),
            "{s}"
        );
        assert!(s.contains("reference success"));
    }
}
