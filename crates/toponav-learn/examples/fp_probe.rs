//! Probe: where the detector's false positives come from (development aid):
//! `cargo run --release -p toponav-learn --example fp_probe -- WEIGHTS DATASET`.
use toponav_learn::detector::*;
use toponav_learn::nn::FeatureMap;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let m = load_detector(std::path::Path::new(&args[1])).expect("weights").model;
    let imgs = load_sim_dataset(std::path::Path::new(&args[2]), MinBox::default()).expect("data");
    for nms in [0.2f32, 0.3, 0.4] {
        for thr in [0.5f32, 0.7, 0.85] {
            let (mut tp, mut dup, mut ign, mut near, mut bg, mut gt) = (0, 0, 0, 0, 0, 0);
            for img in &imgs {
                let mut mm = m.clone();
                mm.cfg.nms_iou = nms;
                let x = FeatureMap::from_rgb8(img.width as usize, img.height as usize, &img.rgb);
                let d = mm.detect_with_threshold(&x, thr);
                gt += img.boxes.iter().filter(|b| !b.ignore).count();
                let mut used = vec![false; img.boxes.len()];
                for det in &d {
                    let best = img.boxes.iter().enumerate().map(|(i, b)| (iou(&det.bbox, &b.bbox), i)).max_by(|a, b| a.0.total_cmp(&b.0));
                    match best {
                        Some((v, i)) if v >= 0.5 && !img.boxes[i].ignore && !used[i] => { used[i] = true; tp += 1 }
                        Some((v, i)) if v >= 0.5 && !img.boxes[i].ignore => dup += 1,
                        Some((v, i)) if v >= 0.5 && img.boxes[i].ignore => ign += 1,
                        Some((v, _)) if v > 0.1 => near += 1,
                        _ => bg += 1,
                    }
                }
            }
            println!("nms {nms} thr {thr}: gt {gt} tp {tp} dup {dup} ignored {ign} near(0.1-0.5) {near} background {bg}");
        }
    }
}
