//! The REPORT.md section on perception: the shipped detectors' figures on
//! the held-out images (from `assets/detector/detector_eval.json`, written
//! by `toponav eval-detector`), and which detector each method used.

use crate::results::ResultRow;
use serde_json::Value;
use std::fmt::Write;
use std::path::Path;

fn num(v: &Value, digits: usize) -> String {
    v.as_f64().map_or("—".into(), |x| format!("{x:.digits$}"))
}

/// Markdown for the perception section, or a line saying the file is
/// missing. `methods` are the evaluated methods.
pub fn perception_section(eval_file: &Path, methods: &[String], rows: &[ResultRow]) -> String {
    let mut s = String::from("## Perception: the learned landmark detector\n\n");
    if rows
        .iter()
        .any(|r| r.method == "toponav" || r.method == "toponav-no-attention")
    {
        let _ = writeln!(
            s,
            "Navigation with the learned detector with and without CBAM (same episodes; `toponav` and `toponav-no-attention` are the learned h-DQN agent, `toponav-heuristic` is Algorithm 1 with the DWA over the same candidates and the same CNN + CBAM detector as `toponav`):\n\n| Scenario | Method (detector) | Success rate | SPL | Map nodes at the end |\n|---|---|---|---|---|"
        );
        let mut scen: Vec<&str> = Vec::new();
        for r in rows {
            if !scen.contains(&r.scenario.as_str()) {
                scen.push(&r.scenario);
            }
        }
        for sc in scen {
            for (m, d) in [
                ("toponav", "CNN + CBAM"),
                ("toponav-no-attention", "CNN, no CBAM"),
                ("toponav-heuristic", "CNN + CBAM"),
            ] {
                if let Some(r) = rows.iter().find(|r| r.scenario == sc && r.method == m) {
                    let _ = writeln!(
                        s,
                        "| {sc} | {m} ({d}) | {:.0} % [{:.0}, {:.0}] | {:.3} | {} |",
                        100.0 * r.success_rate,
                        100.0 * r.success_rate_ci95[0],
                        100.0 * r.success_rate_ci95[1],
                        r.spl,
                        r.map_nodes.map_or("—".into(), |n| format!("{n:.1}"))
                    );
                }
            }
        }
        let _ = writeln!(s);
    }
    let uses: Vec<String> = methods
        .iter()
        .map(|m| {
            let d = match crate::methods::detector_for(m) {
                _ if matches!(
                    m.as_str(),
                    "dwa" | "frontier" | "frontier-nearest" | "topomap" | "dqn"
                ) =>
                {
                    "none (ignores landmarks)"
                }
                crate::perception::DetectorChoice::Oracle => {
                    "oracle (simulator ground truth + noise)"
                }
                crate::perception::DetectorChoice::Cnn => "CNN + CBAM (camera)",
                crate::perception::DetectorChoice::CnnNoAttention => "CNN without CBAM (camera)",
            };
            format!("`{m}`: {d}")
        })
        .collect();
    let _ = writeln!(s, "Detectors used: {}.\n", uses.join("; "));
    let Some(v) = std::fs::read(eval_file)
        .ok()
        .and_then(|b| serde_json::from_slice::<Value>(&b).ok())
    else {
        let _ = writeln!(
            s,
            "No detector evaluation found at `{}` (run `toponav eval-detector`).\n",
            eval_file.display()
        );
        return s;
    };
    let _ = writeln!(
        s,
        "Held-out images: {} ({}), scored at IoU 0.5; {}. Made by `{}` (commit {}).\n",
        v["images"],
        v["data"].as_str().unwrap_or("?"),
        v["ignored_rule"].as_str().unwrap_or(""),
        v["command"].as_str().unwrap_or("?"),
        v["commit"].as_str().unwrap_or("?"),
    );
    let _ = writeln!(
        s,
        "| Detector | CBAM | AP@0.5 | Precision | Recall | Re-id accuracy | Best IsNewNode threshold on this split (same merged / different kept; the config uses the validation choice) |\n|---|---|---|---|---|---|---|"
    );
    for d in v["detectors"].as_array().into_iter().flatten() {
        let t = &d["feature_threshold"];
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} ({} / {}) |",
            d["name"].as_str().unwrap_or("?"),
            d["cbam"].as_str().unwrap_or("?"),
            num(&d["detection"]["ap"], 3),
            num(&d["detection"]["precision"], 3),
            num(&d["detection"]["recall"], 3),
            num(&d["reid"]["accuracy"], 3),
            num(&t["threshold"], 2),
            num(&t["same_merged"], 2),
            num(&t["different_kept"], 2),
        );
    }
    let _ = writeln!(
        s,
        "\nRe-identification: the fraction of (anchor, same landmark from another image, another landmark of the same world) triplets where the same landmark's `f_ROI` is nearer. The paper reports an 8 % gain in detection accuracy from CBAM; the table is what we measure.\n"
    );
    s
}
