//! The `Detector` seam of the environment: a plugged-in camera detector
//! replaces the oracle without disturbing the rest of the episode.

use std::sync::{Arc, Mutex};
use toponav_core::{
    range_at_bearing, CameraIntrinsics, Detection, Detections, Detector, Header, Image, LaserScan,
    Observation, Pose2, Twist,
};
use toponav_sim::sensors::{Camera, CameraConfig};
use toponav_sim::world::World;
use toponav_sim::{Env, Scenario, SimConfig, SimError};

/// What the test detector saw in one call.
#[derive(Debug, Clone, PartialEq)]
struct Call {
    image_header: Header,
    size: (u32, u32, usize),
    intrinsics: CameraIntrinsics,
    scan_seq: u64,
}

/// Reports one detection at the bearing of the brightest image column, with
/// the LiDAR range there, and logs every call.
struct Brightest {
    log: Arc<Mutex<Vec<Call>>>,
}

const FEATURE_LEN: usize = 4;

/// The detection [`Brightest`] reports for `image` and `scan`.
fn brightest(image: &Image, k: &CameraIntrinsics, scan: &LaserScan) -> Detection {
    let mut best = (0u32, 0u64);
    for c in 0..image.width {
        let sum: u64 = (0..image.height)
            .filter_map(|r| image.get_pixel(c, r))
            .map(|p| p.iter().map(|&v| v as u64).sum::<u64>())
            .sum();
        if sum > best.1 {
            best = (c, sum);
        }
    }
    let bearing = k.column_bearing(best.0 as f64 + 0.5);
    let range = range_at_bearing(scan, bearing, scan.angle_increment / 2.0);
    Detection {
        bearing,
        range: range.unwrap_or(f64::INFINITY),
        score: 0.5,
        feature: vec![best.0 as f32; FEATURE_LEN],
    }
}

impl Detector for Brightest {
    fn name(&self) -> &str {
        "brightest"
    }
    fn feature_len(&self) -> usize {
        FEATURE_LEN
    }
    fn detect(&mut self, image: &Image, k: &CameraIntrinsics, s: &LaserScan, out: &mut Detections) {
        if let Ok(mut log) = self.log.lock() {
            log.push(Call {
                image_header: image.header,
                size: (image.width, image.height, image.data.len()),
                intrinsics: *k,
                scan_seq: s.header.seq,
            });
        }
        out.items.clear();
        out.items.push(brightest(image, k, s));
        // Whatever a detector writes here, the env's header wins.
        out.header = Header::default();
    }
}

fn world() -> Arc<World> {
    Arc::new(
        Scenario::Features
            .generate(3, &SimConfig::default())
            .unwrap(),
    )
}

fn camera(rate_hz: f64) -> CameraConfig {
    CameraConfig {
        width: 48,
        height: 24,
        rate_hz,
        ..CameraConfig::default()
    }
}

fn plugged(w: &Arc<World>, rate_hz: f64) -> (Env, Arc<Mutex<Vec<Call>>>) {
    let mut env = Env::new(w.clone(), SimConfig::default()).unwrap();
    let log = Arc::new(Mutex::new(Vec::new()));
    let det = Brightest { log: log.clone() };
    env.set_detector(Box::new(det), camera(rate_hz)).unwrap();
    (env, log)
}

fn cmd(k: usize) -> Twist {
    Twist::new(0.5, if k % 10 < 5 { 0.4 } else { -0.4 })
}

/// Observations after reset and each of `steps` steps.
fn run(env: &mut Env, seed: u64, steps: usize) -> Vec<Observation> {
    let mut out = vec![env.reset(0, seed).unwrap().clone()];
    for k in 0..steps {
        env.step(cmd(k));
        out.push(env.observation().unwrap().clone());
    }
    out
}

#[test]
fn detector_runs_at_its_rate_on_frames_of_the_configured_size() {
    let w = world();
    // dt = 0.1 s: 2 Hz is every 5th step, starting with the reset.
    let (mut env, log) = plugged(&w, 2.0);
    assert_eq!(env.detector_name(), Some("brightest"));
    let k = env.detector_camera().unwrap().intrinsics();
    assert_eq!((k.width, k.height), (48, 24));
    let obs = run(&mut env, 9, 23);
    let calls = log.lock().unwrap().clone();
    let steps: Vec<u64> = calls.iter().map(|c| c.scan_seq).collect();
    assert_eq!(
        steps,
        [0, 5, 10, 15, 20],
        "called at 2 Hz with that step's scan"
    );
    for (i, c) in calls.iter().enumerate() {
        assert_eq!(c.size, (48, 24, 48 * 24 * 3));
        assert_eq!(c.intrinsics, k);
        assert_eq!(c.image_header.seq, i as u64);
        assert!((c.image_header.stamp - c.scan_seq as f64 * 0.1).abs() < 1e-9);
    }
    for (step, o) in obs.iter().enumerate() {
        let frame = (step / 5) as u64;
        let want = Header {
            stamp: (step / 5 * 5) as f64 * 0.1,
            seq: frame,
        };
        let h = o.detections.header;
        assert_eq!(h.seq, want.seq, "step {step}");
        assert!((h.stamp - want.stamp).abs() < 1e-9, "step {step}");
        let img = o.image.as_ref().expect("a frame with a detector");
        assert_eq!(img.header, h);
        assert_eq!((img.width, img.height), (48, 24));
        if step % 5 == 0 {
            // The detections are the detector's, on this very frame and scan.
            assert_eq!(o.detections.items, [brightest(img, &k, &o.scan)]);
            assert_eq!(o.detections.items[0].feature.len(), FEATURE_LEN);
        }
    }
    // 10 Hz: every step.
    let (mut env, log) = plugged(&w, 10.0);
    run(&mut env, 9, 7);
    assert_eq!(log.lock().unwrap().len(), 8);
}

#[test]
fn plugging_a_detector_leaves_lidar_odometry_and_oracle_unchanged() {
    let w = world();
    let mut plain = Env::new(w.clone(), SimConfig::default()).unwrap();
    let (mut env, _) = plugged(&w, 2.0);
    assert_eq!(plain.oracle_detections(), None);
    plain.reset(0, 4).unwrap();
    env.reset(0, 4).unwrap();
    let mut oracle_frames = 0;
    for k in 0..40 {
        let (a, b) = (plain.observation().unwrap(), env.observation().unwrap());
        assert_eq!(a.scan, b.scan, "step {k}");
        assert_eq!(a.odom, b.odom, "step {k}");
        assert_eq!(a.elevation, b.elevation, "step {k}");
        assert_eq!(Some(&a.detections), env.oracle_detections(), "step {k}");
        assert!(a.image.is_none());
        oracle_frames += usize::from(!a.detections.items.is_empty());
        assert_eq!(plain.step(cmd(k)), env.step(cmd(k)));
    }
    assert!(oracle_frames > 0, "the oracle sees landmarks in this world");
    assert_eq!(plain.stats(), env.stats());
}

#[test]
fn camera_noise_follows_the_episode_seed() {
    let w = world();
    let frames = |seed| {
        let (mut env, _) = plugged(&w, 2.0);
        run(&mut env, seed, 10)
            .into_iter()
            .map(|o| o.image.unwrap())
            .collect::<Vec<_>>()
    };
    let a = frames(9);
    assert_eq!(a, frames(9));
    assert_ne!(a, frames(10), "pixel noise depends on the seed");
}

#[test]
fn a_cleared_detector_gives_back_the_oracle_bit_for_bit() {
    let w = world();
    let mut plain = Env::new(w.clone(), SimConfig::default()).unwrap();
    let want = run(&mut plain, 9, 30);
    let (mut env, log) = plugged(&w, 2.0);
    run(&mut env, 9, 6);
    env.clear_detector();
    assert_eq!(env.detector_name(), None);
    assert!(env.observation().unwrap().image.is_none());
    let calls = log.lock().unwrap().len();
    assert_eq!(run(&mut env, 9, 30), want);
    assert_eq!(log.lock().unwrap().len(), calls, "no calls once cleared");
    assert!(want.iter().any(|o| !o.detections.items.is_empty()));
    assert!(want.iter().all(|o| o.image.is_none()));
}

#[test]
fn a_bad_camera_config_is_rejected() {
    let mut env = Env::new(world(), SimConfig::default()).unwrap();
    let det = Brightest {
        log: Arc::new(Mutex::new(Vec::new())),
    };
    let bad = CameraConfig {
        width: 0,
        ..CameraConfig::default()
    };
    match env.set_detector(Box::new(det), bad) {
        Err(SimError::Config { field, .. }) => assert_eq!(field, "camera.width"),
        other => panic!("expected a config error, got {other:?}"),
    }
    assert_eq!(env.detector_name(), None);
}

#[test]
fn intrinsics_agree_with_the_camera_bearings_exactly() {
    let w = world();
    for cfg in [
        CameraConfig::default(),
        CameraConfig {
            width: 77,
            height: 13,
            hfov_deg: 63.0,
            ..CameraConfig::default()
        },
    ] {
        let cam = Camera::new(&cfg, &w).unwrap();
        let k = cam.intrinsics();
        assert_eq!((k.width, k.height), (cfg.width, cfg.height));
        assert_eq!(k.cx, cfg.width as f64 / 2.0);
        assert!((k.hfov() - cfg.hfov_deg.to_radians()).abs() < 1e-12);
        for c in 0..cfg.width {
            assert_eq!(k.column_bearing(c as f64 + 0.5), cam.column_bearing(c));
        }
        // Box bearings are those of the box's centre column coordinate.
        let start = w.pairs[0].start;
        let mut n = 0;
        for i in 0..16 {
            let pose = Pose2::new(start.x, start.y, i as f64 * 0.4);
            let mut img = Image::default();
            let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(i);
            let cols = cam.render(&w, pose, &mut rng, &mut img);
            for b in cam.labels(&w, &cols) {
                let xc = (b.bbox[0] + b.bbox[2]) as f64 / 2.0;
                assert_eq!(b.bearing, k.column_bearing(xc));
                n += 1;
            }
        }
        assert!(n > 0, "some landmark in view");
    }
}
