//! The learned temporal-distance network of `ving` and `ltvn`: a short
//! training run on teach tours of training worlds learns, its weights
//! round-trip, bad seed ranges are refused, and the shipped weights fit
//! the default configuration.

use toponav_core::{Pose2, SeedRange};
use toponav_eval::distance::{shared_distance_model, train_model, DistanceRun};
use toponav_eval::TopoNavConfig;
use toponav_learn::distance::{DistanceNet, DistanceTrainConfig};
use toponav_nav::experience::{PlaceDescriptor, TemporalDistance, RINGS};

#[test]
fn a_short_training_run_learns_and_its_weights_round_trip() {
    let mut cfg = TopoNavConfig::default();
    cfg.teach.duration_s = 120.0; // short tours keep the test fast
    let run = DistanceRun {
        seed: 4300,
        worlds: 1,
        val_worlds: 1,
        train: DistanceTrainConfig {
            epochs: 4,
            ..DistanceTrainConfig::default()
        },
        ..DistanceRun::default()
    };
    let out = train_model(&cfg, &run, &|| {}, |_| {}).unwrap();
    assert_eq!(out.tours, (3, 3));
    assert!(out.train_pairs > 1000 && out.val_pairs > 100);
    let (first, last) = (out.log[0], out.log[3]);
    assert!(
        last.train_mse < first.train_mse,
        "training loss {} -> {}",
        first.train_mse,
        last.train_mse
    );
    let h = cfg.experience.horizon_s;
    assert!(out.net.cfg.rmse_pose_s < 0.35 * h, "{:?}", out.net.cfg);
    assert_eq!(out.net.cfg.feature_len, 64, "the CNN's f_ROI");
    // The file gives back the same predictions.
    let dir = std::env::temp_dir().join(format!("toponav-distance-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("d.safetensors");
    out.net.save(&p, &Default::default()).unwrap();
    let back = DistanceNet::load(&p).unwrap();
    let mut ring = vec![0f32; RINGS + 1];
    ring[2] = 1.0;
    let d = PlaceDescriptor {
        ring,
        feature: vec![0.125; 64],
        code: Vec::new(),
    };
    let (a, b) = (Pose2::new(0.0, 0.0, 0.0), Pose2::new(2.0, 1.0, 0.5));
    assert_eq!(
        out.net.predict(&a, &d, &b, &d),
        back.predict(&a, &d, &b, &d)
    );
    let _ = std::fs::remove_dir_all(&dir);
    // Evaluation seeds are refused for training, training seeds for the
    // held-out set.
    for bad in [
        DistanceRun {
            seed: SeedRange::Evaluation.start(),
            ..DistanceRun::default()
        },
        DistanceRun {
            val_seed: 10,
            ..DistanceRun::default()
        },
    ] {
        assert!(bad.validate().is_err());
    }
}

#[test]
fn the_shipped_weights_fit_the_default_configuration() {
    let cfg = TopoNavConfig::default();
    let net = shared_distance_model(
        &cfg.experience.distance_weights,
        &toponav_eval::Models::new(),
    )
    .unwrap();
    assert_eq!(net.cfg.horizon_s, cfg.experience.horizon_s);
    assert_eq!(net.cfg.feature_len, 64);
    assert!(net.cfg.rmse_pose_s.is_finite() && net.cfg.rmse_pose_s < net.cfg.horizon_s);
    // A place and itself are close; a place 9 m away behind the robot is
    // farther.
    let mut ring = vec![0f32; RINGS + 1];
    ring[3] = 1.0;
    let d = PlaceDescriptor {
        ring,
        feature: Vec::new(),
        code: Vec::new(),
    };
    let a = Pose2::new(0.0, 0.0, 0.0);
    let near = net.predict(&a, &d, &Pose2::new(0.5, 0.0, 0.0), &d);
    let far = net.predict(&a, &d, &Pose2::new(-9.0, 0.0, 0.0), &d);
    assert!(near < far, "{near} {far}");
    for m in ["ving", "ltvn"] {
        toponav_eval::methods::make_agent(m, &cfg, &toponav_eval::Models::new()).unwrap();
    }
}
