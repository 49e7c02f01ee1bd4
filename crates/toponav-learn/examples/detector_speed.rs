//! Forward and train-step time of the detector on one thread:
//! `cargo run --release -p toponav-learn --example detector_speed`.

use rand::SeedableRng;
use std::time::Instant;
use toponav_learn::detector::{CbamPlacement, DetectorConfig, DetectorModel, GtBox, Sampling};
use toponav_learn::nn::FeatureMap;

fn main() {
    for cbam in [
        CbamPlacement::EveryBlock,
        CbamPlacement::Final,
        CbamPlacement::None,
    ] {
        let cfg = DetectorConfig {
            cbam,
            ..Default::default()
        };
        let m = DetectorModel::new(&cfg).expect("config");
        let rgb: Vec<u8> = (0..128 * 64 * 3).map(|i| (i * 7 % 251) as u8).collect();
        let x = m.input(&rgb).expect("input");
        let _ = m.detect(&x);
        let n = 200;
        let t = Instant::now();
        for _ in 0..n {
            std::hint::black_box(m.detect(&x));
        }
        let fwd = t.elapsed().as_secs_f64() / n as f64 * 1e3;
        let gt = vec![GtBox {
            bbox: [40.0, 2.0, 52.0, 38.0],
            class: "tree".into(),
            instance_id: None,
            ignore: false,
        }];
        let mut g = m.store.zeros();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
        let t = Instant::now();
        for _ in 0..n {
            m.loss_grad(
                &m.store.data,
                &x,
                &gt,
                &Sampling::default(),
                &mut rng,
                &mut g,
            );
        }
        let tr = t.elapsed().as_secs_f64() / n as f64 * 1e3;
        println!(
            "{cbam:?}: params {} windows {} feature map {:?} MACs {:.1} M forward {fwd:.2} ms train(1 img) {tr:.2} ms",
            m.store.len(),
            m.windows.len(),
            m.feature_hw(),
            m.forward_macs() as f64 / 1e6
        );
        let _ = FeatureMap::default();
    }
}
