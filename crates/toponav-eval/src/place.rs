//! The learned place descriptor of `placenav`: its training data (camera
//! frames of teach tours of training worlds, recorded here because the
//! agents' crates have no simulator), its training run, and the
//! process-wide copy the method builder hands to the agent.
//!
//! Each world gets [`PlaceRun::tours_per_world`] teach tours with different
//! waypoints (the reference arm: legs registered at their start, so the
//! keyframes' poses are world-frame truth up to a leg's drift), so the same
//! place is seen on different passes, as CosPlace's training images of one
//! place come from different drives. Training worlds only; the held-out
//! recall@1 that picks the epoch comes from tours of validation worlds.

use crate::error::EvalError;
use crate::models::Models;
use crate::offline::{check_world_seeds, teach_tour};
use crate::TopoNavConfig;
use rayon::prelude::*;
use std::sync::Arc;
use toponav_core::SeedRange;
use toponav_learn::place::{
    downsample_rgb, train_place, PlaceEpochLog, PlaceNet, PlaceNetConfig, PlaceSample,
    PlaceTrainConfig,
};
use toponav_sim::Scenario;

/// Seed offset of a world's second (third, ...) tour: other waypoints.
const TOUR_SEED_XOR: u64 = 0x5EED_0000;

/// What one training run of the descriptor uses.
#[derive(Debug, Clone, PartialEq)]
pub struct PlaceRun {
    /// First world seed of the training tours (training range).
    pub seed: u64,
    /// Training worlds per scenario.
    pub worlds: u64,
    /// First world seed of the held-out tours (validation range).
    pub val_seed: u64,
    /// Held-out worlds per scenario.
    pub val_worlds: u64,
    /// Teach tours per world (different waypoints), at least 2.
    pub tours_per_world: u64,
    /// The network.
    pub net: PlaceNetConfig,
    /// Optimiser and triplet settings.
    pub train: PlaceTrainConfig,
}

impl Default for PlaceRun {
    fn default() -> Self {
        Self {
            seed: 0,
            worlds: 15,
            val_seed: SeedRange::Validation.start(),
            val_worlds: 4,
            tours_per_world: 2,
            net: PlaceNetConfig::default(),
            train: PlaceTrainConfig::default(),
        }
    }
}

impl PlaceRun {
    /// Checks ranges; messages name the option.
    pub fn validate(&self) -> Result<(), EvalError> {
        check_world_seeds((self.seed, self.worlds), (self.val_seed, self.val_worlds))?;
        if !(2..=8).contains(&self.tours_per_world) {
            return Err(EvalError::Argument {
                message: "--tours-per-world: must be in 2..=8".into(),
            });
        }
        self.net.validate()?;
        Ok(self.train.validate()?)
    }
}

/// What a training run produced.
#[derive(Debug, Clone)]
pub struct PlaceOutcome {
    /// The network of the best epoch.
    pub net: PlaceNet,
    /// Every epoch's figures.
    pub log: Vec<PlaceEpochLog>,
    /// The epoch whose network is kept, from 1.
    pub best_epoch: usize,
    /// Training frames.
    pub train_samples: usize,
    /// Held-out frames.
    pub val_samples: usize,
    /// Tours recorded (training, held-out).
    pub tours: (usize, usize),
}

/// The camera frames (at the network's input size) of the teach tours of
/// `worlds` worlds per scenario from `seed` on, `tours` tours each, in a
/// fixed order (recorded in parallel). World indices start at `world0`.
pub fn tour_samples(
    cfg: &TopoNavConfig,
    net: &PlaceNetConfig,
    (seed, worlds, tours): (u64, u64, u64),
    on_tour: &(dyn Fn() + Sync),
    models: &Models,
) -> Result<Vec<PlaceSample>, EvalError> {
    let jobs: Vec<(usize, Scenario, u64, u64)> = Scenario::ALL
        .iter()
        .flat_map(|&sc| (0..worlds).map(move |w| (sc, seed + w)))
        .enumerate()
        .flat_map(|(world, (sc, s))| (0..tours).map(move |k| (world, sc, s, k)))
        .collect();
    let per_tour: Vec<Vec<PlaceSample>> = jobs
        .par_iter()
        .enumerate()
        .map(|(tour, &(world, sc, s, k))| {
            let tour_seed = if k == 0 { s } else { s ^ (TOUR_SEED_XOR * k) };
            let e = teach_tour(cfg, sc, s, tour_seed, models)?;
            on_tour();
            Ok(e.keyframes
                .iter()
                .filter_map(|kf| {
                    let im = kf.image.as_ref()?;
                    let (iw, ih) = (im.width as usize, im.height as usize);
                    let image = downsample_rgb(iw, ih, &im.data, net.input_width, net.input_height);
                    (!image.is_empty() && kf.pose.is_finite()).then_some(PlaceSample {
                        tour,
                        world,
                        x_m: kf.pose.x,
                        y_m: kf.pose.y,
                        heading_rad: kf.pose.theta,
                        time_s: kf.time_s,
                        image,
                    })
                })
                .collect())
        })
        .collect::<Result<_, EvalError>>()?;
    Ok(per_tour.into_iter().flatten().collect())
}

/// Records the tours and trains the network. `on_tour` is called after
/// each tour, `on_epoch` after each epoch.
pub fn train_place_model(
    cfg: &TopoNavConfig,
    run: &PlaceRun,
    on_tour: &(dyn Fn() + Sync),
    on_epoch: impl FnMut(&PlaceEpochLog),
) -> Result<PlaceOutcome, EvalError> {
    run.validate()?;
    let mut teach_cfg = cfg.clone();
    teach_cfg.teach.arm = crate::arm::Arm::Reference;
    let k = run.tours_per_world;
    // The tours' detector, loaded once for this training run.
    let models = Models::new();
    let train = tour_samples(
        &teach_cfg,
        &run.net,
        (run.seed, run.worlds, k),
        on_tour,
        &models,
    )?;
    let val = tour_samples(
        &teach_cfg,
        &run.net,
        (run.val_seed, run.val_worlds, 2),
        on_tour,
        &models,
    )?;
    if train.is_empty() {
        return Err(EvalError::Config {
            message:
                "train-place: the tours recorded no camera frames (is the camera off in [sim]?)"
                    .into(),
        });
    }
    let t = train_place(run.net.clone(), &run.train, &train, &val, on_epoch)?;
    Ok(PlaceOutcome {
        net: t.net,
        log: t.log,
        best_epoch: t.best_epoch,
        train_samples: train.len(),
        val_samples: val.len(),
        tours: (
            (3 * run.worlds * k) as usize,
            (3 * run.val_worlds * 2) as usize,
        ),
    })
}

/// The place descriptor stored at `path`, loaded once per [`Models`]
/// ([`Models::place_net`]).
pub fn shared_place_model(path: &str, models: &Models) -> Result<Arc<PlaceNet>, EvalError> {
    models.place_net(path)
}
