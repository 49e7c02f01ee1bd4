//! Fault cases: the plan run again with each injected fault on its own
//! (and all together), for the robustness table of `toponav eval --faults`
//! ([`crate::report::faults`]).

use crate::models::Models;
use crate::plan::EvalPlan;
use crate::results::{aggregate_all, ResultRow};
use crate::{EpisodeRecord, EvalError, TopoNavConfig};
use toponav_sim::faults::FaultConfig;

/// One column of the table: a label and the faults on.
#[derive(Debug, Clone)]
pub struct FaultCase {
    /// `KIND=VALUE`, or `all` for every fault together.
    pub label: String,
    /// The faults.
    pub faults: FaultConfig,
}

/// The columns for `list`: each fault alone, then all together when
/// there are several.
pub fn cases(list: &[(String, f64)]) -> Result<Vec<FaultCase>, EvalError> {
    let err = EvalError::Sim;
    let mut out = Vec::new();
    for (k, v) in list {
        out.push(FaultCase {
            label: format!("{k}={v}"),
            faults: FaultConfig::from_list(&[(k.clone(), *v)]).map_err(err)?,
        });
    }
    if list.len() > 1 {
        out.push(FaultCase {
            label: "all".into(),
            faults: FaultConfig::from_list(list).map_err(err)?,
        });
    }
    Ok(out)
}

/// Results of one fault case.
#[derive(Debug, Clone)]
pub struct FaultRun {
    /// The case.
    pub case: FaultCase,
    /// Rows as in `results.json`.
    pub rows: Vec<ResultRow>,
    /// Mean stale-data stops per episode, by (scenario, method).
    pub stale_stops: Vec<(String, String, f64)>,
}

/// Mean stale-data stops per episode, by (scenario, method), in order of
/// first appearance.
pub fn mean_stops(records: &[EpisodeRecord]) -> Vec<(String, String, f64)> {
    let mut out: Vec<(String, String, f64, usize)> = Vec::new();
    for r in records {
        match out
            .iter_mut()
            .find(|o| o.0 == r.scenario && o.1 == r.method)
        {
            Some(o) => {
                o.2 += r.stale_stops as f64;
                o.3 += 1;
            }
            None => out.push((
                r.scenario.clone(),
                r.method.clone(),
                r.stale_stops as f64,
                1,
            )),
        }
    }
    out.into_iter()
        .map(|(s, m, sum, n)| (s, m, sum / n.max(1) as f64))
        .collect()
}

/// Runs `plan` once per case (the config's own faults replaced by the
/// case's), calling `progress(case, done, total)`.
pub fn run_cases(
    plan: &EvalPlan,
    cfg: &TopoNavConfig,
    jobs: usize,
    cases: &[FaultCase],
    progress: &(dyn Fn(usize, usize, usize) + Sync),
    models: &Models,
) -> Result<Vec<FaultRun>, EvalError> {
    let labels = plan.labels();
    let mut out = Vec::new();
    for (i, case) in cases.iter().enumerate() {
        let mut c = cfg.clone();
        c.sim.faults = case.faults.clone();
        let records =
            crate::evaluate::run_plan_sharing(plan, &c, jobs, &|d, t| progress(i, d, t), models)?;
        out.push(FaultRun {
            case: case.clone(),
            rows: aggregate_all(&records, &labels, &plan.methods),
            stale_stops: mean_stops(&records),
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_case_per_fault_and_all_together() {
        let l = FaultConfig::parse_list("lidar-dropout=0.3,odom-drift=0.02").unwrap();
        let c = cases(&l).unwrap();
        let labels: Vec<&str> = c.iter().map(|c| c.label.as_str()).collect();
        assert_eq!(labels, ["lidar-dropout=0.3", "odom-drift=0.02", "all"]);
        assert_eq!(c[0].faults.odom_drift, 0.0);
        assert_eq!(c[2].faults.odom_drift, 0.02);
        assert_eq!(c[2].faults.lidar_dropout, 0.3);
        assert_eq!(cases(&l[..1]).unwrap().len(), 1);
    }
}
