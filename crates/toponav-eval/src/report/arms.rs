//! The information arms side by side (`toponav eval --compare-arms`,
//! REPORT.md "Information arms", `arms.json`): every method the arm
//! changes anything for runs the same episodes once more in each other arm
//! ([`crate::arm::Arm`]).
//!
//! A method is arm-sensitive when it needs a teach tour, or can take one
//! or a prior topological map; the others (`dwa`, `frontier`, `dqn`,
//! `toponav-no-map`) see the same thing in every arm and are not rerun.

use crate::arm::Arm;
use crate::config::TopoNavConfig;
use crate::error::EvalError;
use crate::io::write_json;
use crate::metrics::EpisodeRecord;
use crate::models::Models;
use crate::plan::EvalPlan;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

/// One method in one arm and scenario.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ArmCell {
    /// Arm name.
    pub arm: String,
    /// Method.
    pub method: String,
    /// Scenario label.
    pub scenario: String,
    /// Episodes.
    pub episodes: usize,
    /// Success rate, fraction.
    pub success_rate: f64,
    /// Mean SPL.
    pub spl: f64,
}

/// The methods of `methods` whose information some arm changes (see the
/// [module docs](self)), in plan order, each with the arms that change it.
/// Learned methods other than the full `toponav` are left out: they were
/// trained without prior maps, and no arm changes anything else for them.
pub fn arm_methods(
    methods: &[String],
    cfg: &TopoNavConfig,
    models: &Models,
) -> Result<Vec<(String, Vec<Arm>)>, EvalError> {
    let mut out = Vec::new();
    for m in methods {
        if crate::learned::is_learned(m) && m != "toponav" {
            continue;
        }
        let a = crate::methods::make_agent(m, cfg, models)?;
        let arms: Vec<Arm> = Arm::ALL
            .into_iter()
            .filter(|&arm| arm.changes(a.as_ref()))
            .collect();
        if !arms.is_empty() {
            out.push((m.clone(), arms));
        }
    }
    Ok(out)
}

/// Success rate and mean SPL of `records` per (arm, method, scenario), as
/// their `results.json` rows have them.
pub fn cells(
    arm: Arm,
    records: &[EpisodeRecord],
    labels: &[String],
    methods: &[String],
) -> Vec<ArmCell> {
    crate::results::aggregate_all(records, labels, methods)
        .into_iter()
        .map(|r| ArmCell {
            arm: arm.name().to_string(),
            method: r.method,
            scenario: r.scenario,
            episodes: r.episodes,
            success_rate: r.success_rate,
            spl: r.spl,
        })
        .collect()
}

/// Runs the arm-sensitive methods of `plan` in every arm but `cfg`'s (the
/// run's own arm reuses `records`), writes `arms.json` into `out_dir` and
/// returns the REPORT.md section.
pub fn arms_section(
    plan: &EvalPlan,
    cfg: &TopoNavConfig,
    jobs: usize,
    records: &[EpisodeRecord],
    out_dir: &Path,
    progress: &(dyn Fn(usize, usize) + Sync),
    models: &Models,
) -> Result<String, EvalError> {
    let changed = arm_methods(&plan.methods, cfg, models)?;
    if changed.is_empty() {
        return Ok(String::new());
    }
    let methods: Vec<String> = changed.iter().map(|c| c.0.clone()).collect();
    let labels = plan.labels();
    let own = cfg.teach.arm;
    // Method m runs again in arm X when X or the run's own arm tells it
    // something the reference arm does not; else its episodes in X are
    // the run's own.
    let differs = |m: &str, x: Arm| {
        changed
            .iter()
            .any(|(n, arms)| n == m && (arms.contains(&x) || arms.contains(&own)))
    };
    let runs: Vec<(Arm, Vec<String>)> = Arm::ALL
        .into_iter()
        .filter(|&a| a != own)
        .map(|a| {
            (
                a,
                methods.iter().filter(|m| differs(m, a)).cloned().collect(),
            )
        })
        .collect();
    eprintln!(
        "information arms: {} on the same {} episodes per scenario",
        runs.iter()
            .map(|(a, ms)| format!("{} in {}", ms.join(", "), a.name()))
            .collect::<Vec<_>>()
            .join("; "),
        plan.episodes
    );
    let total: usize = runs.iter().map(|r| r.1.len()).sum::<usize>() * plan.episodes * labels.len();
    let mut offset = 0;
    let mut all = cells(own, records, &labels, &methods);
    for (arm, ms) in &runs {
        let mut c = cfg.clone();
        c.teach.arm = *arm;
        let p = EvalPlan {
            methods: ms.clone(),
            ..plan.clone()
        };
        let recs = if ms.is_empty() {
            Vec::new()
        } else {
            crate::evaluate::run_plan_with(
                &p,
                &c,
                jobs,
                &|d, _| progress(offset + d, total),
                crate::evaluate::RunOptions {
                    models: Some(models),
                    ..Default::default()
                },
            )?
        };
        offset += ms.len() * plan.episodes * labels.len();
        let same: Vec<String> = methods
            .iter()
            .filter(|m| !ms.contains(m))
            .cloned()
            .collect();
        all.extend(cells(*arm, &recs, &labels, ms));
        all.extend(cells(*arm, records, &labels, &same));
    }
    write_json(
        &out_dir.join("arms.json"),
        &serde_json::json!({"schema": 1, "plan": plan.record(), "run_arm": own.name(), "cells": all}),
    )?;
    Ok(render_section(&all, own, &labels, &methods, plan.episodes))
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
