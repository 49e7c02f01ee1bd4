//! The REPORT.md sections that set our results against the paper's claims:
//! Table II (the ablations, on all three scenarios, the paper's Scenario 1
//! beside ours) and a plain statement of where we agree and where we do not,
//! generated from the results (no number typed in).

use crate::report::{cell, table_head, METRICS};
use crate::results::ResultRow;
use serde_json::Value;
use std::fmt::Write as _;

/// The paper's Table I methods.
const TABLE1: [&str; 5] = ["toponav", "placenav", "topomap", "ving", "ltvn"];
/// The paper's Table II rows.
const TABLE2: [&str; 4] = [
    "toponav",
    "toponav-no-map",
    "toponav-no-hierarchy",
    "toponav-no-attention",
];

fn row<'a>(rows: &'a [ResultRow], sc: &str, m: &str) -> Option<&'a ResultRow> {
    rows.iter().find(|r| r.scenario == sc && r.method == m)
}

fn pct(v: f64) -> String {
    format!("{:.0} %", v * 100.0)
}

/// Table II: the ablations in every scenario, with the paper's Scenario 1
/// figures beside `open`.
pub fn table2_section(rows: &[ResultRow], scenarios: &[String], paper: &Value) -> String {
    let present: Vec<&str> = TABLE2
        .iter()
        .copied()
        .filter(|m| rows.iter().any(|r| r.method == *m))
        .collect();
    if present.len() < 2 {
        return String::new();
    }
    let mut s = String::from("## Table II layout: ablations\n\n");
    s.push_str(
        "The paper's Table II covers Scenario 1 only (*paper* column beside `open`); we run the \
         ablations in every scenario. Success in percent, time and length over successful \
         episodes.\n\n",
    );
    // The Table I metrics the paper's Table II also has.
    for (title, key, scale, digits, paper_key) in METRICS.iter().filter(|m| !m.4.is_empty()) {
        let _ = writeln!(s, "### {title}\n");
        let _ = writeln!(s, "{}", table_head(scenarios, |sc| sc == "open"));
        for m in &present {
            let mut line = format!("| {m} |");
            for sc in scenarios {
                let text =
                    row(rows, sc, m).map_or("not run".into(), |r| cell(r, key, *scale, *digits));
                let _ = write!(line, " {text} |");
                if sc == "open" {
                    let p = paper
                        .get("table2_scenario1")
                        .and_then(|t| t.get(m))
                        .and_then(|t| t.get(paper_key))
                        .and_then(Value::as_f64);
                    let _ = write!(line, " {} |", p.map_or("—".into(), |v| format!("{v}")));
                }
            }
            let _ = writeln!(s, "{line}");
        }
        s.push('\n');
    }
    s
}

/// Methods of `set` ranked by success rate in `sc` (ties by SPL), best first.
fn ranking<'a>(rows: &[ResultRow], sc: &str, set: &[&'a str]) -> Vec<(&'a str, f64)> {
    let mut v: Vec<(&str, f64, f64)> = set
        .iter()
        .filter_map(|m| row(rows, sc, m).map(|r| (*m, r.success_rate, r.spl)))
        .collect();
    v.sort_by(|a, b| b.1.total_cmp(&a.1).then(b.2.total_cmp(&a.2)));
    v.into_iter().map(|(m, s, _)| (m, s)).collect()
}

/// The plain statement: the paper's claims, each checked against this run.
pub fn agreement_section(rows: &[ResultRow], scenarios: &[String], paper: &Value) -> String {
    let mut s = String::from("## Where we agree with the paper and where we do not\n\n");
    let missing: Vec<&str> = TABLE1
        .iter()
        .copied()
        .filter(|m| !rows.iter().any(|r| r.method == *m))
        .collect();
    if !missing.is_empty() {
        let _ = writeln!(
            s,
            "Not run in this evaluation: {}. The paper's figures for them are shown for \
             reference only; no comparison with them is claimed.\n",
            missing.join(", ")
        );
    }
    let idx = |sc: &str| match sc {
        "open" => Some(0),
        "features" => Some(1),
        "terrain" => Some(2),
        _ => None,
    };
    for sc in scenarios {
        let ours = ranking(rows, sc, &TABLE1);
        if ours.len() < 2 || !ours.iter().any(|(m, _)| *m == "toponav") {
            continue;
        }
        let paper_rank: Vec<(&str, f64)> = {
            let mut v: Vec<(&str, f64)> = ours
                .iter()
                .filter_map(|(m, _)| {
                    let p = paper
                        .get("table1")?
                        .get("success_rate_pct")?
                        .get(*m)?
                        .get(idx(sc)?)?
                        .as_f64()?;
                    Some((*m, p))
                })
                .collect();
            v.sort_by(|a, b| b.1.total_cmp(&a.1));
            v
        };
        let pos = ours.iter().position(|(m, _)| *m == "toponav").unwrap_or(0) + 1;
        let list = |v: &[(&str, f64)], f: &dyn Fn(f64) -> String| {
            v.iter()
                .map(|(m, x)| format!("`{m}` {}", f(*x)))
                .collect::<Vec<_>>()
                .join(", ")
        };
        // Pairwise order agreement on success between the paper and us.
        let (mut agree, mut pairs) = (0, 0);
        for i in 0..ours.len() {
            for j in i + 1..ours.len() {
                let pa = paper_rank.iter().find(|p| p.0 == ours[i].0).map(|p| p.1);
                let pb = paper_rank.iter().find(|p| p.0 == ours[j].0).map(|p| p.1);
                if let (Some(pa), Some(pb)) = (pa, pb) {
                    if pa != pb && ours[i].1 != ours[j].1 {
                        pairs += 1;
                        agree += usize::from((pa > pb) == (ours[i].1 > ours[j].1));
                    }
                }
            }
        }
        let best = ours.iter().map(|o| o.1).fold(f64::NEG_INFINITY, f64::max);
        let mine = ours.iter().find(|o| o.0 == "toponav").map_or(0.0, |o| o.1);
        let tied = ours.iter().filter(|o| o.1 == best).count();
        let verdict = if mine < best {
            "does not agree: TopoNav is not the most successful Table I method here"
        } else if tied > 1 {
            "agrees only in part: TopoNav ties for the highest success rate"
        } else {
            "agrees: TopoNav has the highest success rate of the Table I methods"
        };
        let _ = writeln!(
            s,
            "- **{sc}** ({verdict}). Ours, by success: {}. Paper: {}. TopoNav ranks {pos} of {} \
             (ties broken by SPL); {agree} of {pairs} pairwise orders (ties left out) agree with \
             the paper's.",
            list(&ours, &|x| pct(x)),
            list(&paper_rank, &|x| format!("{x:.0} %")),
            ours.len()
        );
    }
    // Table II: the paper finds every ablation worse than the full method.
    for sc in scenarios {
        let Some(full) = row(rows, sc, "toponav") else {
            continue;
        };
        let worse: Vec<String> = TABLE2[1..]
            .iter()
            .filter_map(|m| row(rows, sc, m))
            .map(|r| {
                let cmp = if r.success_rate < full.success_rate {
                    "below"
                } else if r.success_rate > full.success_rate {
                    "above"
                } else {
                    "equal to"
                };
                format!("`{}` {} ({cmp})", r.method, pct(r.success_rate))
            })
            .collect();
        if worse.is_empty() {
            continue;
        }
        let n_below = worse.iter().filter(|w| w.ends_with("(below)")).count();
        let _ = writeln!(
            s,
            "- **Ablations, {sc}** ({} the paper, where every ablation is below the full method in \
             Scenario 1): `toponav` {}; {}.",
            if n_below == worse.len() {
                "agrees with"
            } else {
                "does not agree with"
            },
            pct(full.success_rate),
            worse.join(", ")
        );
    }
    s.push_str(
        "\nThe paired tests below say which of these differences are larger than chance. The \
         paper's numbers come from its own Unity and real-robot experiments, ours from this \
         simulator; the experience-based baselines here also get a teach traversal that TopoNav \
         does not (see Prior experience).\n\n",
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn r(sc: &str, m: &str, success: f64) -> ResultRow {
        ResultRow {
            scenario: sc.into(),
            method: m.into(),
            episodes: 10,
            success_rate: success,
            success_rate_ci95: [0.0, 0.0],
            nav_time_s: None,
            nav_time_s_ci95: None,
            trajectory_length_m: None,
            trajectory_length_m_ci95: None,
            coverage: 0.5,
            coverage_ci95: None,
            spl: success,
            spl_ci95: None,
            soft_spl: success,
            soft_spl_ci95: None,
            collisions_per_episode: 0.0,
            collisions_per_episode_ci95: None,
            timeout_rate: 0.0,
            map_nodes: None,
        }
    }

    #[test]
    fn the_statement_follows_the_results() {
        let paper: Value = serde_json::from_str(crate::report::PAPER_TABLES).unwrap();
        let sc = vec!["open".to_string(), "terrain".to_string()];
        let rows = vec![
            r("open", "toponav", 0.9),
            r("open", "topomap", 0.5),
            r("open", "toponav-no-map", 0.8),
            r("terrain", "toponav", 0.3),
            r("terrain", "topomap", 0.9),
            r("terrain", "toponav-no-map", 0.4),
        ];
        let s = agreement_section(&rows, &sc, &paper);
        assert!(s.contains("**open** (agrees"), "{s}");
        assert!(s.contains("**terrain** (does not agree"), "{s}");
        assert!(s.contains("TopoNav ranks 2 of 2"), "{s}");
        assert!(s.contains("Ablations, open** (agrees"), "{s}");
        assert!(s.contains("Ablations, terrain** (does not agree"), "{s}");
        let t2 = table2_section(&rows, &sc, &paper);
        assert!(t2.contains("| toponav | 90 [0, 0] | 98 |"), "{t2}");
    }
}
