//! The REPORT.md section on the learned methods: how each one's weights
//! were made (from the `weights.json` sidecar `toponav train` writes next
//! to them), and their learning curves (validation success and SPL over
//! environment steps, from the `validation.csv` shipped beside the
//! weights), drawn into `learning_curves.png` of the evaluation folder.

use crate::config::TopoNavConfig;
use crate::learned::is_learned;
use crate::viz::plot::{LineChart, Series};
use serde_json::Value;
use std::fmt::Write;
use std::path::Path;

/// `(env_steps, success_rate, spl)` rows of a `validation.csv`.
pub fn read_validation(path: &Path) -> Vec<(f64, f64, f64)> {
    let text =
        toponav_core::fsutil::read_regular_string(path, toponav_core::fsutil::MAX_TEXT_BYTES)
            .unwrap_or_default();
    text.lines()
        .skip(1)
        .filter_map(|l| {
            let f: Vec<f64> = l.split(',').filter_map(|v| v.parse().ok()).collect();
            (f.len() >= 3).then(|| (f[0], f[1], f[2]))
        })
        .collect()
}

fn field<'a>(v: &'a Value, k: &str) -> &'a Value {
    v.get(k).unwrap_or(&Value::Null)
}

/// Markdown for the learned methods among `methods` (empty when there are
/// none); writes `out_dir/learning_curves.png` when any validation curve
/// is found. The picture is optional: failing to draw it is reported in
/// the text, not as an error.
pub fn learning_section(methods: &[String], cfg: &TopoNavConfig, out_dir: &Path) -> String {
    let learned: Vec<&String> = methods.iter().filter(|m| is_learned(m)).collect();
    if learned.is_empty() {
        return String::new();
    }
    let mut s = String::from("## Learned methods: training\n\n");
    let _ = writeln!(
        s,
        "Every learned method drives through the DWA safety shield (`hdqn.shield = {}`): a motion \
         primitive whose rollout would collide is masked, as on the paper's robot. Weights were \
         trained on the training seeds only and picked on the validation seeds; the evaluation \
         seeds above were never seen in training.\n",
        cfg.hdqn.shield
    );
    let _ = writeln!(
        s,
        "| Method | Steps trained | Wall time (s) | Best at steps | Best validation score | Weights |\n|---|---|---|---|---|---|"
    );
    let mut series = Vec::new();
    for m in &learned {
        let dir = cfg.learned.weights_dir(m);
        let side: Value = toponav_core::fsutil::read_regular_string(
            &dir.join("weights.json"),
            toponav_core::fsutil::MAX_TEXT_BYTES,
        )
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or(Value::Null);
        let num = |k: &str, d: usize| {
            field(&side, k)
                .as_f64()
                .map_or("—".into(), |x| format!("{x:.d$}"))
        };
        let _ = writeln!(
            s,
            "| {m} | {} | {} | {} | {} | `{}` |",
            num("steps", 0),
            if side.get("wall_time_s").is_some() {
                num("wall_time_s", 0)
            } else {
                num("wall_time_s_this_sitting", 0)
            },
            num("best_at_steps", 0),
            num("best_validation_score", 3),
            dir.display()
        );
        let v = read_validation(&dir.join("validation.csv"));
        if !v.is_empty() {
            series.push(Series::new(
                format!("{m}: validation success"),
                v.iter().map(|r| (r.0, r.1)).collect(),
            ));
            series.push(Series::new(
                format!("{m}: validation SPL"),
                v.iter().map(|r| (r.0, r.2)).collect(),
            ));
        }
    }
    let _ = writeln!(
        s,
        "\nScore = (success rate + SPL) / 2 over greedy validation episodes; the folder's \
         `train_log.csv` holds every training episode.\n"
    );
    if series.is_empty() {
        let _ = writeln!(
            s,
            "No `validation.csv` found beside the weights: no learning curves.\n"
        );
        return s;
    }
    let chart = LineChart {
        title: "learning curves (validation seeds)".into(),
        x_label: "environment steps".into(),
        y_label: "success rate / SPL".into(),
        series,
        log_x: false,
        width: 900,
        height: 520,
    };
    match chart.to_png(&out_dir.join("learning_curves.png")) {
        Ok(()) => {
            let _ = writeln!(s, "![learning curves](learning_curves.png)\n");
        }
        Err(e) => {
            let _ = writeln!(s, "(learning curves not drawn: {e})\n");
        }
    }
    s
}
