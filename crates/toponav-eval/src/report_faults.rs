//! The robustness table of `toponav eval --faults KIND=VALUE,...`: every
//! method on the same episodes again with each fault on its own (and, for
//! several, all of them together), beside the fault-free run: success rate,
//! collisions per episode and how often the harness stopped the robot on
//! stale or frozen data. The fault-free rows stay those of `results.json`;
//! these runs go to `robustness.json` and a REPORT.md section.

use crate::evaluate::{run_plan, EvalPlan};
use crate::results::{aggregate_all, ResultRow};
use crate::{EpisodeRecord, EvalError, TopoNavConfig};
use serde_json::{json, Value};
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
    let err = |e: toponav_sim::SimError| EvalError::Invalid(e.to_string());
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

fn mean_stops(records: &[EpisodeRecord]) -> Vec<(String, String, f64)> {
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
) -> Result<Vec<FaultRun>, EvalError> {
    let labels: Vec<String> = plan.scenarios.iter().map(|s| s.label()).collect();
    let mut out = Vec::new();
    for (i, case) in cases.iter().enumerate() {
        let mut c = cfg.clone();
        c.sim.faults = case.faults.clone();
        let records = run_plan(plan, &c, jobs, &|d, t| progress(i, d, t))?;
        out.push(FaultRun {
            case: case.clone(),
            rows: aggregate_all(&records, &labels, &plan.methods),
            stale_stops: mean_stops(&records),
        });
    }
    Ok(out)
}

fn cell(rows: &[ResultRow], stops: Option<&[(String, String, f64)]>, s: &str, m: &str) -> String {
    let Some(r) = rows.iter().find(|r| r.scenario == s && r.method == m) else {
        return "—".into();
    };
    let mut c = format!(
        "{:.0} % / {:.2}",
        100.0 * r.success_rate,
        r.collisions_per_episode
    );
    if let Some(st) = stops.and_then(|v| v.iter().find(|x| x.0 == s && x.1 == m)) {
        if st.2 > 0.0 {
            c.push_str(&format!(" / {:.1}", st.2));
        }
    }
    c
}

/// The REPORT.md section: per scenario, methods by rows, "no fault" and
/// each case by columns.
pub fn robustness_section(
    base_rows: &[ResultRow],
    base_records: &[EpisodeRecord],
    runs: &[FaultRun],
    scenarios: &[String],
    methods: &[String],
) -> String {
    let mut s = String::from("\n## Robustness to sensor faults\n\n");
    s.push_str(
        "Every method on the same episodes again with each fault on its own (`all`: \
         every fault together). Cells: success rate / collisions per episode, then, \
         where the harness stopped the robot on stale or frozen LiDAR or odometry \
         data (zero velocity until fresh data returns, `sim.episode.sensor_timeout_s`), \
         the mean number of such stops per episode. Faults draw from their own random \
         stream, so every other reading is the same as in the fault-free run.\n",
    );
    let base_stops = mean_stops(base_records);
    for sc in scenarios {
        s.push_str(&format!("\n### {sc}\n\n| method | no fault |"));
        for r in runs {
            s.push_str(&format!(" `{}` |", r.case.label));
        }
        s.push_str("\n|---|---|");
        for _ in runs {
            s.push_str("---|");
        }
        s.push('\n');
        for m in methods {
            s.push_str(&format!(
                "| {m} | {} |",
                cell(base_rows, Some(&base_stops), sc, m)
            ));
            for r in runs {
                s.push_str(&format!(
                    " {} |",
                    cell(&r.rows, Some(&r.stale_stops), sc, m)
                ));
            }
            s.push('\n');
        }
    }
    s
}

/// `robustness.json`: the cases with their rows.
pub fn robustness_json(runs: &[FaultRun]) -> Value {
    json!({
        "schema": 1,
        "cases": runs.iter().map(|r| json!({
            "label": r.case.label,
            "faults": r.case.faults,
            "rows": r.rows,
            "stale_stops_per_episode": r.stale_stops.iter()
                .map(|(s, m, v)| json!({"scenario": s, "method": m, "value": v}))
                .collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
    })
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
