//! The information-arms experiment (`toponav eval --compare-arms`): every
//! method an arm changes anything for runs the main plan's episodes once
//! more in each other arm ([`crate::arm::Arm`]); REPORT.md's section is
//! [`crate::report::arms`].
//!
//! A method is arm-sensitive when it needs a teach tour, or can take one
//! or a prior topological map; the others (`dwa`, `frontier`, `dqn`,
//! `toponav-no-map`) see the same thing in every arm and are not rerun.

use crate::arm::Arm;
use crate::config::TopoNavConfig;
use crate::error::EvalError;
use crate::metrics::EpisodeRecord;
use crate::models::Models;
use crate::plan::EvalPlan;
use serde::Serialize;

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

/// What [`run_arms`] found: the arm-sensitive methods, in plan order, and
/// their cells in every arm (the run's own arm from its records).
#[derive(Debug, Clone, PartialEq)]
pub struct ArmRuns {
    /// The methods some arm changes.
    pub methods: Vec<String>,
    /// Every (arm, method, scenario) cell.
    pub cells: Vec<ArmCell>,
}

/// Runs the arm-sensitive methods of `plan` in every arm but `cfg`'s (the
/// run's own arm reuses `records`); `None` when no method is
/// arm-sensitive.
pub fn run_arms(
    plan: &EvalPlan,
    cfg: &TopoNavConfig,
    jobs: usize,
    records: &[EpisodeRecord],
    progress: &(dyn Fn(usize, usize) + Sync),
    models: &Models,
) -> Result<Option<ArmRuns>, EvalError> {
    let changed = arm_methods(&plan.methods, cfg, models)?;
    if changed.is_empty() {
        return Ok(None);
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
            crate::evaluate::run_plan_sharing(
                &p,
                &c,
                jobs,
                &|d, _| progress(offset + d, total),
                models,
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
    Ok(Some(ArmRuns {
        methods,
        cells: all,
    }))
}
