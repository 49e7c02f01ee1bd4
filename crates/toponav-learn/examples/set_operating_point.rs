//! Rewrites a detector file with another operating point (score threshold
//! and NMS settings; the weights are unchanged):
//! `cargo run --release -p toponav-learn --example set_operating_point -- IN OUT SCORE NMS_IOU NMS_MIN_OVERLAP`.

use std::collections::BTreeMap;
use toponav_learn::detector::{load_detector, save_detector};

fn main() {
    let a: Vec<String> = std::env::args().collect();
    if a.len() != 6 {
        eprintln!("usage: set_operating_point IN OUT SCORE NMS_IOU NMS_MIN_OVERLAP");
        std::process::exit(2);
    }
    let num = |s: &str| -> f32 {
        s.parse().unwrap_or_else(|_| {
            eprintln!("{s}: not a number");
            std::process::exit(2)
        })
    };
    let mut l = load_detector(std::path::Path::new(&a[1])).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(2)
    });
    l.model.cfg.score_threshold = num(&a[3]);
    l.model.cfg.nms_iou = num(&a[4]);
    l.model.cfg.nms_min_overlap = num(&a[5]);
    if let Err(e) = l.model.cfg.validate() {
        eprintln!("{e}");
        std::process::exit(2);
    }
    let meta: BTreeMap<String, String> = l
        .metadata
        .into_iter()
        .filter(|(k, _)| {
            !k.starts_with("adam.") && k != "config" && k != "format" && k != "version"
        })
        .collect();
    save_detector(std::path::Path::new(&a[2]), &l.model, None, &meta).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(1)
    });
}
