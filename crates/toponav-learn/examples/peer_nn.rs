//! Our side of the PyTorch comparisons of `bench/run` (issue 7): prints one
//! JSON line per call, to be read beside `bench/torch_nn.py`.
//!
//! - `peer_nn mlp [STEPS] [WARMUP]`: gradient updates per second of the
//!   reference Q-network (`toponav_learn::rl::bench::reference_setup`: MLP
//!   64-256-256-7, batch 128, Adam lr 1e-4, Huber, gradient clipping at 10,
//!   target forward on the next states, no Double DQN), one thread.
//! - `peer_nn detector [REPS] [--dump PATH]`: the default detector (128x64
//!   input, CBAM on the final map, 640 windows): median time of the network
//!   alone on one image (backbone, ROI pooling of the 640 windows, fc and
//!   both heads: `forward_net_ms`, what the PyTorch side runs), of the whole
//!   `DetectorModel::detect` (plus sigmoid, decoding, NMS: `forward_ms`, the
//!   `toponav bench` figure) and of a training step
//!   (`DetectorModel::loss_grad`: window sampling, forward, BCE + smooth-L1,
//!   backward; no optimiser step), one thread. `--dump` writes the shapes,
//!   the 2x2 ROI bins of every window and one sampled set of 64 windows
//!   with their box targets, so the PyTorch side runs the same work.

use rand::SeedableRng;
use std::fmt::Write as _;
use std::time::Instant;
use toponav_learn::detector::backbone::BackboneCache;
use toponav_learn::detector::head::Bin;
use toponav_learn::detector::windows::sample;
use toponav_learn::detector::{DetectorConfig, DetectorModel, GtBox, Sampling};
use toponav_learn::rl::bench::reference_setup;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn arg(args: &[String], i: usize, default: usize) -> usize {
    args.get(i).and_then(|s| s.parse().ok()).unwrap_or(default)
}

fn mlp(args: &[String]) {
    let steps = arg(args, 2, 2000).max(1);
    let warmup = arg(args, 3, 50);
    let (mut net, batch, settings) = reference_setup(0);
    for _ in 0..warmup {
        net.update(&batch, &settings);
    }
    let mut sink = 0.0f32;
    let t0 = Instant::now();
    for _ in 0..steps {
        sink += net.update(&batch, &settings).loss;
    }
    let dt = t0.elapsed().as_secs_f64();
    std::hint::black_box(sink);
    println!(
        "{{\"peer\": \"toponav\", \"bench\": \"mlp_update\", \"version\": \"{}\", \"steps\": {steps}, \"updates_per_s\": {:.3}, \"ms_per_update\": {:.5}, \"params\": {}}}",
        env!("CARGO_PKG_VERSION"),
        steps as f64 / dt,
        dt * 1e3 / steps as f64,
        net.mlp.param_count()
    );
}

fn detector(args: &[String]) {
    let reps = arg(args, 2, 300).max(3);
    let dump = args
        .iter()
        .position(|a| a == "--dump")
        .and_then(|i| args.get(i + 1));
    let cfg = DetectorConfig::default();
    let m = DetectorModel::new(&cfg).expect("default detector");
    let rgb: Vec<u8> = (0..128 * 64 * 3).map(|i| (i * 37 % 251) as u8).collect();
    let x = m.input(&rgb).expect("input");
    let gt = vec![GtBox {
        bbox: [40.0, 2.0, 52.0, 38.0],
        class: "tree".into(),
        instance_id: None,
        ignore: false,
    }];
    let sampling = Sampling::default();
    if let Some(path) = dump {
        let (fh, fw) = m.feature_hw();
        let mut s = String::new();
        write!(
            s,
            "{{\"input\": [3, {}, {}], \"widths\": {:?}, \"cbam_reduction\": {}, \"feature_hw\": [{fh}, {fw}], \"feature_len\": {}, \"params\": {}, \"macs\": {}, \"bins\": [",
            cfg.input_height, cfg.input_width, cfg.widths, cfg.cbam_reduction, cfg.feature_len,
            m.store.len(), m.forward_macs()
        )
        .unwrap();
        for (i, w) in m.windows.iter().enumerate() {
            let bins = m.head.bins_of(w, m.backbone.stride, fh, fw);
            let b: Vec<String> = bins
                .iter()
                .map(|b| format!("[{}, {}, {}, {}]", b.y0, b.y1, b.x0, b.x1))
                .collect();
            write!(s, "{}[{}]", if i > 0 { ", " } else { "" }, b.join(", ")).unwrap();
        }
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
        let picked = sample(&m.windows, &gt, &sampling, &mut rng);
        let idx: Vec<String> = picked.iter().map(|p| p.window.to_string()).collect();
        let tgt: Vec<String> = picked
            .iter()
            .map(|p| match p.target {
                Some(t) => format!("[{}, {}, {}, {}]", t[0], t[1], t[2], t[3]),
                None => "null".into(),
            })
            .collect();
        write!(
            s,
            "], \"sampled\": [{}], \"targets\": [{}]}}",
            idx.join(", "),
            tgt.join(", ")
        )
        .unwrap();
        std::fs::write(path, s).expect("write dump");
    }
    // The network alone (backbone, ROI pooling of all windows, fc and both
    // heads; no sigmoid, box decoding or NMS), what the PyTorch side runs.
    let (fh, fw) = m.feature_hw();
    let bins: Vec<Vec<Bin>> = m
        .windows
        .iter()
        .map(|w| m.head.bins_of(w, m.backbone.stride, fh, fw))
        .collect();
    let all: Vec<&[Bin]> = bins.iter().map(Vec::as_slice).collect();
    let net = |p: &[f32]| {
        let mut cache = BackboneCache::default();
        let f = m.backbone.forward(p, &x, &mut cache);
        m.head.forward(p, &f, &all)
    };
    let _ = net(&m.store.data);
    let mut netf = Vec::with_capacity(reps);
    for _ in 0..reps {
        let t0 = Instant::now();
        std::hint::black_box(net(&m.store.data));
        netf.push(t0.elapsed().as_secs_f64() * 1e3);
    }
    let _ = m.detect(&x);
    let mut fwd = Vec::with_capacity(reps);
    for _ in 0..reps {
        let t0 = Instant::now();
        std::hint::black_box(m.detect(&x));
        fwd.push(t0.elapsed().as_secs_f64() * 1e3);
    }
    let mut g = m.store.zeros();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
    let _ = m.loss_grad(&m.store.data, &x, &gt, &sampling, &mut rng, &mut g);
    let mut train = Vec::with_capacity(reps);
    for _ in 0..reps {
        g.fill(0.0);
        let t0 = Instant::now();
        std::hint::black_box(m.loss_grad(&m.store.data, &x, &gt, &sampling, &mut rng, &mut g));
        train.push(t0.elapsed().as_secs_f64() * 1e3);
    }
    println!(
        "{{\"peer\": \"toponav\", \"bench\": \"detector\", \"version\": \"{}\", \"reps\": {reps}, \"forward_net_ms\": {:.5}, \"forward_ms\": {:.5}, \"train_step_ms\": {:.5}}}",
        env!("CARGO_PKG_VERSION"),
        median(netf),
        median(fwd),
        median(train)
    );
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    match args.get(1).map(String::as_str) {
        Some("mlp") => mlp(&args),
        Some("detector") => detector(&args),
        _ => {
            eprintln!(
                "usage: peer_nn mlp [STEPS] [WARMUP] | peer_nn detector [REPS] [--dump PATH]"
            );
            std::process::exit(2);
        }
    }
}
