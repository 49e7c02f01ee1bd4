//! `toponav eval-detector`: precision, recall and AP at IoU 0.5 of trained
//! detectors on a labelled split (normally `--split heldout` of `toponav
//! dataset`), re-identification from `f_ROI`, the `IsNewNode` threshold
//! that separates same/different landmarks best, and a precision-recall
//! picture. Writes `detector_eval.json`, `pr.png` and `examples.png`
//! (the first detector on the first 12 images: truth green, detections red).

use super::common::commit;
use crate::exit::bad;
use anyhow::Result;
use clap::Args;
use serde_json::json;
use std::path::PathBuf;
use std::time::Instant;
use toponav_eval::viz::plot::{LineChart, Series};
use toponav_learn::detector::{assess, load_detector, load_sim_dataset, MinBox};

/// Arguments of `toponav eval-detector`.
#[derive(Args, Debug)]
pub struct EvalDetectorArgs {
    /// Weight files to compare (`NAME=PATH` or `PATH`).
    #[arg(long, required = true, num_args = 1..)]
    weights: Vec<String>,
    /// Labelled images (a `toponav dataset` folder).
    #[arg(long)]
    data: PathBuf,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    /// Seed of the re-identification triplets.
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

/// Runs the command.
pub fn run(a: EvalDetectorArgs) -> Result<()> {
    let images = load_sim_dataset(&a.data, MinBox::default())?;
    if images.is_empty() {
        return Err(bad(format!("{}: no images", a.data.display())));
    }
    let mut rows = Vec::new();
    let mut series = Vec::new();
    for w in &a.weights {
        let (name, path) = match w.split_once('=') {
            Some((n, p)) => (n.to_string(), PathBuf::from(p)),
            None => (w.clone(), PathBuf::from(w)),
        };
        let model = load_detector(&path)?.model;
        if rows.is_empty() {
            // Example detections of the first detector on the first images.
            write_examples(&model, &images, &a.out)?;
        }
        let t0 = Instant::now();
        let r = assess(&model, &images, a.seed);
        let secs = t0.elapsed().as_secs_f64();
        let d = &r.detection;
        log_scores(&name, &model, &r);
        series.push(Series {
            name: format!("{name} (AP {:.3})", d.ap),
            points: r
                .pr_curve
                .iter()
                .map(|p| (p.0 as f64, p.1 as f64))
                .collect(),
        });
        rows.push(json!({
            "name": name,
            "weights": path.display().to_string(),
            "cbam": model.cfg.cbam,
            "arch": model.cfg.arch,
            "parameters": model.store.len(),
            "detection": r.detection,
            "reid": r.reid,
            "feature_threshold": r.feature_threshold,
            "matched_boxes": r.matched,
            "seconds": secs,
        }));
    }
    std::fs::create_dir_all(&a.out).map_err(|e| bad(format!("{}: {e}", a.out.display())))?;
    LineChart {
        title: "precision-recall at IoU 0.5".into(),
        x_label: "recall".into(),
        y_label: "precision".into(),
        series,
        log_x: false,
        width: 640,
        height: 480,
    }
    .to_png(&a.out.join("pr.png"))?;
    toponav_eval::io::write_json(
        &a.out.join("detector_eval.json"),
        &json!({
            "schema": 1,
            "command": std::env::args().collect::<Vec<_>>().join(" "),
            "commit": commit(),
            "data": a.data.display().to_string(),
            "images": images.len(),
            "ignored_rule": "boxes under 4 px wide or 8 px high are neither required nor false alarms",
            "detectors": rows,
        }),
    )?;
    Ok(())
}

/// `examples.png`: the detections of `model` on the first 12 images.
fn write_examples(
    model: &toponav_learn::detector::DetectorModel,
    images: &[toponav_learn::detector::LabeledImage],
    out: &std::path::Path,
) -> Result<()> {
    use toponav_eval::viz::detection_picture::{contact_sheet, Sheet};
    let sheets: Vec<Sheet> = images
        .iter()
        .take(12)
        .map(|img| {
            let x = toponav_learn::nn::FeatureMap::from_rgb8(
                img.width as usize,
                img.height as usize,
                &img.rgb,
            );
            Sheet {
                width: img.width,
                height: img.height,
                rgb: &img.rgb,
                truth: img.boxes.iter().map(|b| (b.bbox, b.ignore)).collect(),
                detections: model
                    .detect(&x)
                    .into_iter()
                    .map(|d| (d.bbox, d.score))
                    .collect(),
            }
        })
        .collect();
    if let Some(pm) = contact_sheet(&sheets, 3, 3) {
        std::fs::create_dir_all(out).map_err(|e| bad(format!("{}: {e}", out.display())))?;
        let p = out.join("examples.png");
        toponav_eval::viz::render::save_png(&pm, &p)
            .map_err(|e| bad(format!("{}: {e}", p.display())))?;
    }
    Ok(())
}

/// One detector's scores, on one line.
fn log_scores(
    name: &str,
    model: &toponav_learn::detector::DetectorModel,
    r: &toponav_learn::detector::Assessment,
) {
    let d = &r.detection;
    eprintln!(
        "{name}: AP@0.5 {:.3}  precision {:.3}  recall {:.3} (score >= {})  re-id {:.3} (cosine {:.3})  threshold {:.2} ({:.0} % same merged, {:.0} % different kept)",
        d.ap,
        d.precision,
        d.recall,
        model.cfg.score_threshold,
        r.reid.accuracy,
        r.reid.cosine_accuracy,
        r.feature_threshold.threshold,
        100.0 * r.feature_threshold.same_merged,
        100.0 * r.feature_threshold.different_kept
    );
}
