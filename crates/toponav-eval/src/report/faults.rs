//! The robustness table of `toponav eval --faults KIND=VALUE,...`: every
//! method on the same episodes again with each fault on its own (and, for
//! several, all of them together), beside the fault-free run: success rate,
//! collisions per episode and how often the harness stopped the robot on
//! stale or frozen data. The fault-free rows stay those of `results.json`;
//! these runs ([`crate::experiments::faults`]) go to `robustness.json` and a
//! REPORT.md section.

use crate::experiments::faults::{mean_stops, FaultRun};
use crate::results::ResultRow;
use crate::EpisodeRecord;
use serde_json::{json, Value};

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
