//! The detector learns: on synthetic 128x64 images (sky/ground backdrop,
//! pixel noise, and 0-2 upright coloured bars standing on the ground as
//! landmarks) a fresh model has near-zero AP, and a few epochs of training
//! raise the held-out AP@0.5 well above it. Also: training is deterministic
//! for a seed, whatever the thread count.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use toponav_learn::detector::{
    evaluate, DetectorConfig, DetectorModel, DetectorTrainer, GtBox, LabeledImage, TrainConfig,
};

fn synthetic(n: usize, seed: u64) -> Vec<LabeledImage> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|i| {
            let (w, h) = (128usize, 64usize);
            let mut rgb = vec![0u8; w * h * 3];
            for y in 0..h {
                for x in 0..w {
                    let base = if y < 32 {
                        [150.0, 180.0, 220.0]
                    } else {
                        [90.0, 110.0, 60.0]
                    };
                    for c in 0..3 {
                        let v: f32 = base[c] + rng.random_range(-12.0..12.0);
                        rgb[(y * w + x) * 3 + c] = v.clamp(0.0, 255.0) as u8;
                    }
                }
            }
            let mut boxes = Vec::new();
            for _ in 0..rng.random_range(0..=2u32) {
                let bw = rng.random_range(6..24usize);
                let x0 = rng.random_range(0..w - bw);
                if boxes
                    .iter()
                    .any(|b: &GtBox| (b.bbox[0] - x0 as f32).abs() < 30.0)
                {
                    continue;
                }
                let top = rng.random_range(2..26usize);
                let bottom = rng.random_range(36..50usize);
                let col = [
                    rng.random_range(20..120u8),
                    rng.random_range(0..80u8),
                    rng.random_range(0..60u8),
                ];
                for y in top..bottom {
                    for x in x0..x0 + bw {
                        rgb[(y * w + x) * 3..(y * w + x) * 3 + 3].copy_from_slice(&col);
                    }
                }
                boxes.push(GtBox {
                    bbox: [x0 as f32, top as f32, (x0 + bw) as f32, bottom as f32],
                    class: "tree".into(),
                    instance_id: None,
                    ignore: false,
                });
            }
            LabeledImage {
                source: format!("synthetic {i}"),
                width: w as u32,
                height: h as u32,
                rgb,
                boxes,
                world_seed: None,
            }
        })
        .collect()
}

fn train(images: &[LabeledImage], epochs: usize, threads: usize) -> DetectorTrainer {
    let model = DetectorModel::new(&DetectorConfig::default()).unwrap();
    let mut t = DetectorTrainer::new(
        model,
        TrainConfig {
            epochs,
            batch_size: 4,
            adam: toponav_learn::nn::AdamConfig {
                lr: 2e-3,
                ..Default::default()
            },
            ..Default::default()
        },
    )
    .unwrap();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        for _ in 0..epochs {
            t.train_epoch(images, &mut |_, _| {});
        }
    });
    t
}

#[test]
fn training_raises_heldout_average_precision() {
    let train_set = synthetic(240, 1);
    let heldout = synthetic(60, 2);
    let fresh = DetectorModel::new(&DetectorConfig::default()).unwrap();
    let (_, before) = evaluate(&fresh, &heldout);
    let t = train(&train_set, 16, 2);
    let (_, after) = evaluate(&t.model, &heldout);
    eprintln!(
        "AP@0.5 before {:.3}, after {:.3} (recall {:.3})",
        before.ap, after.ap, after.recall
    );
    assert!(
        before.ap < 0.2,
        "an untrained detector should not detect: {before:?}"
    );
    assert!(
        after.ap > 0.3 && after.ap > before.ap + 0.25,
        "did not learn: {after:?}"
    );
}

#[test]
fn training_is_the_same_on_one_and_two_threads() {
    let images = synthetic(24, 3);
    let a = train(&images, 1, 1);
    let b = train(&images, 1, 2);
    assert_eq!(a.model.store.data, b.model.store.data);
}
