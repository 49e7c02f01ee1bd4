//! Tunes the NMS settings of a trained detector on a labelled split
//! (use the validation split): `cargo run --release -p toponav-learn
//! --example nms_sweep -- WEIGHTS DATASET`.

use toponav_learn::detector::{evaluate, load_detector, load_sim_dataset, MinBox};

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let (Some(w), Some(d)) = (a.get(1), a.get(2)) else {
        eprintln!("usage: nms_sweep WEIGHTS DATASET");
        std::process::exit(2);
    };
    let base = load_detector(std::path::Path::new(w))
        .expect("weights")
        .model;
    let imgs = load_sim_dataset(std::path::Path::new(d), MinBox::default()).expect("dataset");
    let args_iou: Vec<f32> = vec![0.2, 0.3, 0.4];
    for iou in args_iou {
        for mo in [0.6f32, 0.7, 1.0] {
            for thr in [0.4f32, 0.5, 0.6, 0.7] {
                let mut m = base.clone();
                m.cfg.nms_iou = iou;
                m.cfg.nms_min_overlap = mo;
                m.cfg.score_threshold = thr;
                let (_, s) = evaluate(&m, &imgs);
                println!(
                "nms_iou {iou:.1} nms_min_overlap {mo:.1} score {thr:.1}: AP {:.4} precision {:.3} recall {:.3} F1 {:.3}",
                s.ap, s.precision, s.recall, s.f1
            );
            }
        }
    }
}
