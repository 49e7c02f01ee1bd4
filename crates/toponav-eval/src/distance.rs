//! The learned temporal-distance model of `ving` and `ltvn`: its training
//! data (teach tours of training worlds, recorded here because the agents'
//! crates have no simulator), its training run, and the process-wide copy
//! the method builder hands to the agents.
//!
//! A tour is the harness's teach traversal (the reference arm: legs
//! registered at their start, CNN detector), so the pairs look like what
//! the methods see in their own worlds. Training worlds only; the held-out
//! error that picks the epoch comes from tours of validation worlds.

use crate::error::EvalError;
use crate::models::Models;
use crate::offline::{check_world_seeds, teach_tour};
use crate::TopoNavConfig;
use rayon::prelude::*;
use std::sync::Arc;
use toponav_core::detector::range_at_bearing;
use toponav_core::LaserScan;
use toponav_core::SeedRange;
use toponav_learn::distance::{
    train_distance, DistanceNet, DistanceNetConfig, DistanceTrainConfig, EpochLog, PairSampling,
    PairSet,
};
use toponav_nav::experience::{places_with_keyframes, PlaceNode};
use toponav_sim::Scenario;

/// What one training run of the model uses.
#[derive(Debug, Clone, PartialEq)]
pub struct DistanceRun {
    /// First world seed of the training tours (training range).
    pub seed: u64,
    /// Training worlds per scenario.
    pub worlds: u64,
    /// First world seed of the held-out tours (validation range).
    pub val_seed: u64,
    /// Held-out worlds per scenario.
    pub val_worlds: u64,
    /// Pairs kept per tour (at most).
    pub max_pairs_per_tour: usize,
    /// Hidden layer widths.
    pub hidden: Vec<usize>,
    /// Optimiser settings.
    pub train: DistanceTrainConfig,
}

impl Default for DistanceRun {
    fn default() -> Self {
        Self {
            seed: 0,
            worlds: 20,
            val_seed: SeedRange::Validation.start(),
            val_worlds: 5,
            max_pairs_per_tour: 6000,
            hidden: vec![64, 64],
            train: DistanceTrainConfig::default(),
        }
    }
}

impl DistanceRun {
    /// Checks ranges; messages name the option.
    pub fn validate(&self) -> Result<(), EvalError> {
        check_world_seeds((self.seed, self.worlds), (self.val_seed, self.val_worlds))?;
        if !(100..=1_000_000).contains(&self.max_pairs_per_tour) {
            return Err(EvalError::Argument {
                message: "max_pairs_per_tour: must be in 100..=1000000".into(),
            });
        }
        Ok(self.train.validate()?)
    }
}

/// What a training run produced.
#[derive(Debug, Clone)]
pub struct DistanceOutcome {
    /// The network of the best epoch.
    pub net: DistanceNet,
    /// Every epoch's figures.
    pub log: Vec<EpochLog>,
    /// The epoch whose network is kept, from 1.
    pub best_epoch: usize,
    /// Training pairs.
    pub train_pairs: usize,
    /// Held-out pairs.
    pub val_pairs: usize,
    /// Tours recorded (training, held-out).
    pub tours: (usize, usize),
}

/// One tour's places and each place's LiDAR scan.
type Tour = (Vec<PlaceNode>, Vec<LaserScan>);

/// Robot half-width the way between two places must leave free, metres.
const CORRIDOR_M: f64 = 0.3;

/// Whether place `b` is in line of sight of place `a` in `a`'s own scan:
/// no return nearer than `b` within the bearings a robot-wide corridor to
/// `b` spans (the laser frame is `base_link`'s).
fn in_sight(a: &PlaceNode, scan: &LaserScan, b: &PlaceNode) -> bool {
    let local = a.pose.inverse_transform(b.pose.position());
    let d = local.norm();
    if d < 1e-6 {
        return true;
    }
    let half = (CORRIDOR_M / d)
        .atan()
        .max(0.5 * scan.angle_increment.abs());
    range_at_bearing(scan, local.angle(), half).is_none_or(|r| r >= d)
}

/// The places (with their scans) of the teach tours of `worlds` worlds
/// per scenario from `seed` on, in a fixed order (recorded in parallel).
fn tours(
    cfg: &TopoNavConfig,
    seed: u64,
    worlds: u64,
    on_tour: &(dyn Fn() + Sync),
    models: &Models,
) -> Result<Vec<Tour>, EvalError> {
    let jobs: Vec<(Scenario, u64)> = Scenario::ALL
        .iter()
        .flat_map(|&sc| (0..worlds).map(move |w| (sc, seed + w)))
        .collect();
    jobs.par_iter()
        .map(|&(sc, s)| {
            let e = teach_tour(cfg, sc, s, s, models)?;
            on_tour();
            let (places, scans) = places_with_keyframes(&e, cfg.experience.node_spacing_m)
                .into_iter()
                .map(|(p, k)| (p, e.keyframes[k].scan.clone()))
                .unzip();
            Ok((places, scans))
        })
        .collect()
}

/// Records the tours, builds the pairs and trains the network. `on_tour`
/// is called after each tour, `on_epoch` after each epoch.
pub fn train_model(
    cfg: &TopoNavConfig,
    run: &DistanceRun,
    on_tour: &(dyn Fn() + Sync),
    on_epoch: impl FnMut(&EpochLog),
) -> Result<DistanceOutcome, EvalError> {
    run.validate()?;
    let mut teach_cfg = cfg.clone();
    teach_cfg.teach.arm = crate::arm::Arm::Reference;
    // The tours' detector, loaded once for this training run.
    let models = Models::new();
    let train_tours = tours(&teach_cfg, run.seed, run.worlds, on_tour, &models)?;
    let val_tours = tours(&teach_cfg, run.val_seed, run.val_worlds, on_tour, &models)?;
    let feature_len = train_tours
        .iter()
        .flat_map(|t| &t.0)
        .map(|p| p.descriptor.feature.len())
        .max()
        .unwrap_or(0);
    let sampling = PairSampling {
        horizon_s: cfg.experience.horizon_s,
        negative_radius_m: cfg.experience.negative_radius_m,
        max_pairs_per_tour: run.max_pairs_per_tour,
    };
    let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(run.train.seed);
    let mut build = |ts: &[Tour]| {
        let mut set = PairSet::new(feature_len);
        for (places, scans) in ts {
            let visible = |i: usize, j: usize| in_sight(&places[i], &scans[i], &places[j]);
            set.add_tour(places, &sampling, feature_len, &visible, &mut rng);
        }
        set
    };
    let (train, val) = (build(&train_tours), build(&val_tours));
    let net_cfg = DistanceNetConfig {
        feature_len,
        hidden: run.hidden.clone(),
        horizon_s: cfg.experience.horizon_s,
        range_m: 2.0 * cfg.experience.negative_radius_m,
        rmse_pose_s: f64::NAN,
        rmse_appearance_s: f64::NAN,
    };
    let t = train_distance(net_cfg, &run.train, &train, &val, on_epoch)?;
    Ok(DistanceOutcome {
        net: t.net,
        log: t.log,
        best_epoch: t.best_epoch,
        train_pairs: train.len(),
        val_pairs: val.len(),
        tours: (train_tours.len(), val_tours.len()),
    })
}

/// The temporal-distance network stored at `path`, loaded once per
/// [`Models`] ([`Models::distance_net`]).
pub fn shared_distance_model(path: &str, models: &Models) -> Result<Arc<DistanceNet>, EvalError> {
    models.distance_net(path)
}
