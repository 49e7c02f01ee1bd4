//! Tests of the place descriptor on synthetic worlds: a floor strewn with
//! coloured discs, seen by a forward camera, under a per-tour colour cast.

use super::*;
use crate::nn::weights;
use crate::LearnError;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeMap;
use std::path::PathBuf;

/// Discs on the floor: centre x, y (m), radius (m), colour.
struct World {
    discs: Vec<(f64, f64, f64, [f32; 3])>,
}

impl World {
    fn new(seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let discs = (0..140)
            .map(|_| {
                let c = [0, 1, 2].map(|_| rng.random_range(0.0..1.0f32));
                let x = rng.random_range(-5.0..19.0);
                let y = rng.random_range(-5.0..13.0);
                (x, y, rng.random_range(0.3..0.9), c)
            })
            .collect();
        Self { discs }
    }

    fn floor(&self, x: f64, y: f64) -> [f32; 3] {
        let mut c = [0.45f32; 3];
        for &(dx, dy, r, col) in &self.discs {
            if (x - dx).powi(2) + (y - dy).powi(2) <= r * r {
                c = col;
            }
        }
        c
    }

    /// The floor seen from `(x, y, heading)` (90 degree field of view, rows
    /// from 6 m ahead at the top to 0.5 m at the bottom) under a colour
    /// cast (`gain`, `offset` per channel), with pixel noise.
    #[allow(clippy::too_many_arguments)]
    fn render(
        &self,
        w: usize,
        h: usize,
        pose: (f64, f64, f64),
        cast: &[[f32; 3]; 2],
        rng: &mut ChaCha8Rng,
    ) -> Vec<u8> {
        let (x, y, th) = pose;
        let mut out = Vec::with_capacity(w * h * 3);
        for v in 0..h {
            let r = 0.5 * 12f64.powf((h - 1 - v) as f64 / (h - 1) as f64);
            for u in 0..w {
                let a = th + ((u as f64 + 0.5) / w as f64 - 0.5) * std::f64::consts::FRAC_PI_2;
                let c = self.floor(x + r * a.cos(), y + r * a.sin());
                for ch in 0..3 {
                    let noise = rng.random_range(-0.04..0.04f32);
                    let v = cast[0][ch] * c[ch] + cast[1][ch] + noise;
                    out.push((v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8);
                }
            }
        }
        out
    }
}

/// A point `s` metres along the loop around the rectangle (0, 0)-(14, 8),
/// anticlockwise, with its heading.
fn along_loop(s: f64) -> (f64, f64, f64) {
    let s = s.rem_euclid(44.0);
    match s {
        s if s < 14.0 => (s, 0.0, 0.0),
        s if s < 22.0 => (14.0, s - 14.0, std::f64::consts::FRAC_PI_2),
        s if s < 36.0 => (36.0 - s, 8.0, std::f64::consts::PI),
        s => (0.0, 44.0 - s, -std::f64::consts::FRAC_PI_2),
    }
}

/// Two tours (ids `2 * world`, `2 * world + 1`) of each world around the
/// loop, 0.4 m apart, at 1 m/s, each tour with its own colour cast and a
/// small lateral offset.
fn tours(worlds: std::ops::Range<usize>, cfg: &PlaceNetConfig, seed: u64) -> Vec<PlaceSample> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::new();
    for world in worlds {
        let map = World::new(1000 + world as u64);
        for k in 0..2 {
            let gain = [0, 1, 2].map(|_| rng.random_range(0.6..1.3f32));
            let offset = [0, 1, 2].map(|_| rng.random_range(-0.15..0.15f32));
            let (ox, oy) = (rng.random_range(-0.3..0.3), rng.random_range(-0.3..0.3));
            let phase = rng.random_range(0.0..0.4);
            for i in 0..110 {
                let s = phase + 0.4 * i as f64;
                let (x, y, th) = along_loop(s);
                let (x, y) = (x + ox, y + oy);
                let (w, h) = (cfg.input_width, cfg.input_height);
                let image = map.render(w, h, (x, y, th), &[gain, offset], &mut rng);
                out.push(PlaceSample {
                    tour: 2 * world + k,
                    world,
                    x_m: x,
                    y_m: y,
                    heading_rad: th,
                    time_s: s,
                    image,
                });
            }
        }
    }
    out
}

fn small_cfg() -> PlaceNetConfig {
    PlaceNetConfig {
        input_width: 32,
        input_height: 16,
        channels: vec![8, 16, 32],
        dim: 16,
        ..PlaceNetConfig::default()
    }
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("toponav-place-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn db_and_queries(val: &[PlaceSample]) -> (Vec<PlaceSample>, Vec<PlaceSample>) {
    val.iter().cloned().partition(|s| s.tour % 2 == 0)
}

#[test]
fn save_load_round_trips_and_refuses_other_files() {
    let cfg = small_cfg();
    let net = PlaceNet::new(cfg.clone(), 7).unwrap();
    let imgs = tours(0..1, &cfg, 1);
    let d = temp_dir("io");
    let p = d.join("place.safetensors");
    let meta = BTreeMap::from([("note".to_string(), "test".to_string())]);
    net.save(&p, &meta).unwrap();
    let back = PlaceNet::load(&p).unwrap();
    assert!(back.cfg.val_recall_at_1.is_nan(), "NaN must round-trip");
    assert_eq!(back.store.data, net.store.data);
    for s in imgs.iter().step_by(37) {
        assert_eq!(back.encode_small(&s.image), net.encode_small(&s.image));
    }
    let mut trained = net.clone();
    trained.cfg.val_recall_at_1 = 0.75;
    trained.save(&p, &meta).unwrap();
    assert_eq!(PlaceNet::load(&p).unwrap().cfg, trained.cfg);
    let field = |r: Result<PlaceNet, LearnError>| match r {
        Err(LearnError::BadFile { field, .. }) => field,
        other => panic!("expected BadFile, got {other:?}"),
    };
    // Another format.
    let q = d.join("other.safetensors");
    let other = BTreeMap::from([(
        "format".to_string(),
        "toponav-temporal-distance-1".to_string(),
    )]);
    weights::save(&q, &net.store, &[], &other).unwrap();
    assert_eq!(field(PlaceNet::load(&q)), "__metadata__.format");
    // Truncated.
    let bytes = std::fs::read(&p).unwrap();
    std::fs::write(&q, &bytes[..bytes.len() - 10]).unwrap();
    assert_eq!(field(PlaceNet::load(&q)), "layout");
    // Tensors of another shape than the configuration says.
    let wider = PlaceNetConfig {
        channels: vec![8, 24, 32],
        ..cfg
    };
    let mut m = BTreeMap::from([("format".to_string(), PLACE_FORMAT.to_string())]);
    m.insert("config".into(), serde_json::to_string(&wider).unwrap());
    weights::save(&q, &net.store, &[], &m).unwrap();
    assert_eq!(field(PlaceNet::load(&q)), "place.conv1.weight");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn descriptors_have_unit_norm_and_bad_images_give_none() {
    let net = PlaceNet::new(PlaceNetConfig::default(), 3).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    for (w, h) in [(128, 64), (64, 32), (1, 1), (333, 17)] {
        let rgb: Vec<u8> = (0..w * h * 3).map(|_| rng.random()).collect();
        let d = net.encode_rgb(w, h, &rgb);
        assert_eq!(d.len(), 32, "{w}x{h}");
        let n: f32 = d.iter().map(|v| v * v).sum::<f32>().sqrt();
        assert!((n - 1.0).abs() < 1e-5, "{w}x{h}: norm {n}");
        if (w, h) == (64, 32) {
            assert_eq!(d, net.encode_small(&rgb));
        }
    }
    assert!(net.encode_rgb(0, 4, &[]).is_empty());
    assert!(net.encode_rgb(4, 4, &[0; 47]).is_empty());
    assert!(net.encode_rgb(4, 4, &[0; 49]).is_empty());
    assert!(net.encode_small(&[0; 64 * 32 * 3 - 1]).is_empty());
}

/// 24 training worlds, 4 held-out ones. The untrained net (the same
/// initialisation) retrieves about 0.17 of the queries (chance is about
/// 0.1; the two tours of a world differ by a colour cast); trained,
/// 0.75 to 0.82 over training seeds 5 to 7 (0.82 with seed 5), so the
/// thresholds leave a wide margin.
#[test]
fn training_raises_held_out_recall() {
    let cfg = small_cfg();
    let train = tours(0..24, &cfg, 11);
    let val = tours(100..104, &cfg, 12);
    let (db, q) = db_and_queries(&val);
    let untrained = PlaceNet::new(cfg.clone(), 5).unwrap();
    let (before, n) = recall_at_1(&untrained, &db, &q, VAL_RADIUS_M, VAL_HEADING_RAD);
    assert!(n > 400, "{n} queries");
    let t = PlaceTrainConfig {
        epochs: 15,
        triplets_per_epoch: 4000,
        learning_rate: 3e-3,
        seed: 5,
        ..PlaceTrainConfig::default()
    };
    let mut seen = 0;
    let out = train_place(cfg, &t, &train, &val, |e| {
        seen += 1;
        eprintln!("{e:?}");
    })
    .unwrap();
    assert_eq!((seen, out.log.len()), (15, 15));
    let after = out.net.cfg.val_recall_at_1;
    assert_eq!(after, out.log[out.best_epoch - 1].val_recall_at_1);
    assert!(out.log.iter().all(|e| e.val_recall_at_1 <= after));
    let (again, _) = recall_at_1(&out.net, &db, &q, VAL_RADIUS_M, VAL_HEADING_RAD);
    assert_eq!(again, after, "recall_at_1 and the training split agree");
    eprintln!(
        "recall@1 {before:.3} -> {after:.3} (best epoch {})",
        out.best_epoch
    );
    assert!(
        after >= before + 0.2 && after >= 0.5,
        "recall@1 {before} -> {after}"
    );
    assert!(out.log[0].active_fraction > out.log[14].active_fraction);
}

/// One thread or three: the same weights, bit for bit.
#[test]
fn training_is_deterministic_whatever_the_thread_count() {
    let cfg = PlaceNetConfig {
        channels: vec![4, 8],
        dim: 8,
        ..small_cfg()
    };
    let train = tours(0..2, &cfg, 21);
    let t = PlaceTrainConfig {
        epochs: 2,
        triplets_per_epoch: 96,
        batch: 16,
        seed: 9,
        ..PlaceTrainConfig::default()
    };
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| train_place(cfg.clone(), &t, &train, &[], |_| {}).unwrap())
    };
    let (a, b) = (run(1), run(3));
    assert_eq!(a.net.store.data, b.net.store.data);
    assert_eq!(format!("{:?}", a.log), format!("{:?}", b.log));
    assert_eq!(a.best_epoch, 2, "no validation set: the last epoch");
    let fresh = PlaceNet::new(cfg, 9).unwrap();
    assert_ne!(
        a.net.store.data, fresh.store.data,
        "training changed nothing"
    );
}

#[test]
fn validation_errors_name_the_field() {
    let field = |r: Result<(), LearnError>| match r {
        Err(LearnError::Config { field, .. }) => field,
        other => panic!("expected a Config error, got {other:?}"),
    };
    let net = |f: fn(&mut PlaceNetConfig)| {
        let mut c = PlaceNetConfig::default();
        f(&mut c);
        field(c.validate())
    };
    assert_eq!(net(|c| c.input_width = 4), "place.input_width");
    assert_eq!(net(|c| c.input_height = 513), "place.input_height");
    assert_eq!(net(|c| c.channels.clear()), "place.channels");
    assert_eq!(net(|c| c.channels = vec![8; 7]), "place.channels");
    assert_eq!(net(|c| c.channels[1] = 257), "place.channels");
    assert_eq!(net(|c| c.dim = 0), "place.dim");
    assert_eq!(net(|c| c.val_recall_at_1 = 1.5), "place.val_recall_at_1");
    assert!(PlaceNetConfig::default().validate().is_ok());
    let tr = |f: fn(&mut PlaceTrainConfig)| {
        let mut c = PlaceTrainConfig::default();
        f(&mut c);
        field(c.validate())
    };
    assert_eq!(tr(|c| c.epochs = 0), "place.train.epochs");
    assert_eq!(
        tr(|c| c.triplets_per_epoch = 0),
        "place.train.triplets_per_epoch"
    );
    assert_eq!(tr(|c| c.batch = 0), "place.train.batch");
    assert_eq!(
        tr(|c| c.learning_rate = f32::NAN),
        "place.train.learning_rate"
    );
    assert_eq!(tr(|c| c.margin = 0.0), "place.train.margin");
    assert_eq!(
        tr(|c| c.positive_radius_m = -1.0),
        "place.train.positive_radius_m"
    );
    assert_eq!(
        tr(|c| c.positive_heading_rad = 4.0),
        "place.train.positive_heading_rad"
    );
    assert_eq!(
        tr(|c| c.positive_min_time_s = f64::INFINITY),
        "place.train.positive_min_time_s"
    );
    assert_eq!(
        tr(|c| c.negative_radius_m = 0.5),
        "place.train.negative_radius_m"
    );
    assert!(PlaceTrainConfig::default().validate().is_ok());
    // Samples that do not fit the net, and a set without triplets.
    let cfg = small_cfg();
    let mut train = tours(0..1, &cfg, 2);
    let t = PlaceTrainConfig::default();
    let run = |s: &[PlaceSample]| field(train_place(cfg.clone(), &t, s, &[], |_| {}).map(|_| ()));
    train[3].image.pop();
    assert_eq!(run(&train), "place.train[3].image");
    train[3].image.push(0);
    train[5].y_m = f64::NAN;
    assert_eq!(run(&train), "place.train[5].y_m");
    assert_eq!(run(&train[..1]), "place.train");
    let bad = PlaceNetConfig {
        dim: 0,
        ..small_cfg()
    };
    assert_eq!(
        field(train_place(bad, &t, &train[..1], &[], |_| {}).map(|_| ())),
        "place.dim"
    );
}
