//! The temporal-distance network: an MLP from [`pair_features`] to the
//! driving time between two places, as a fraction of the horizon.

use crate::error::LearnError;
use crate::nn::weights;
use crate::nn::ParamStore;
use crate::rl::Mlp;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;
use toponav_core::Pose2;
use toponav_nav::experience::{
    pair_feature_len, pair_features, DistanceModel, PlaceDescriptor, PlaceNode, TemporalDistance,
};

/// The metadata `format` value of temporal-distance weight files.
pub const DISTANCE_FORMAT: &str = "toponav-temporal-distance-1";

/// What a weight file says about its model (its `__metadata__.config`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DistanceNetConfig {
    /// Length of the `f_ROI` features the descriptors carry (the
    /// detector's; 64 for the shipped one).
    pub feature_len: usize,
    /// Hidden layer widths.
    pub hidden: Vec<usize>,
    /// Predictions are fractions of this, seconds (the training targets
    /// are clipped to it; it means "not reachable directly").
    pub horizon_s: f64,
    /// Pairs whose known poses are farther apart than this were never in
    /// the training data and are predicted at the horizon, metres.
    pub range_m: f64,
    /// Held-out root-mean-square error with poses known, seconds.
    pub rmse_pose_s: f64,
    /// Held-out root-mean-square error from appearance alone, seconds.
    pub rmse_appearance_s: f64,
}

impl DistanceNetConfig {
    /// Checks what a loaded file says; errors name the field.
    pub fn validate(&self) -> Result<(), LearnError> {
        let bad = |f: &str, m: &str| LearnError::Config {
            field: format!("distance.{f}"),
            message: m.into(),
        };
        if self.feature_len > 4096 {
            return Err(bad("feature_len", "must be at most 4096"));
        }
        if self.hidden.is_empty() || self.hidden.iter().any(|&h| h == 0 || h > 4096) {
            return Err(bad(
                "hidden",
                "must hold 1..=4096 per layer, at least one layer",
            ));
        }
        if !(self.horizon_s.is_finite() && self.horizon_s > 0.0 && self.horizon_s <= 1e4) {
            return Err(bad("horizon_s", "must be in (0, 10000] seconds"));
        }
        if !(self.range_m.is_finite() && self.range_m > 0.0 && self.range_m <= 1e4) {
            return Err(bad("range_m", "must be in (0, 10000] metres"));
        }
        Ok(())
    }
}

/// The network and its parameters.
#[derive(Debug, Clone)]
pub struct DistanceNet {
    /// What the model is.
    pub cfg: DistanceNetConfig,
    /// The MLP (`pair_feature_len(feature_len)` inputs, one output).
    pub mlp: Mlp,
    /// Its parameters.
    pub store: ParamStore,
}

impl DistanceNet {
    /// A freshly initialised network (seeded).
    pub fn new(cfg: DistanceNetConfig, seed: u64) -> Result<Self, LearnError> {
        cfg.validate()?;
        let mut sizes = vec![pair_feature_len(cfg.feature_len)];
        sizes.extend(&cfg.hidden);
        sizes.push(1);
        let mut store = ParamStore::new();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mlp = Mlp::new(&mut store, "distance", &sizes, &mut rng);
        Ok(Self { cfg, mlp, store })
    }

    /// Inputs per pair.
    pub fn inputs(&self) -> usize {
        self.mlp.inputs()
    }

    /// Raw outputs (fractions of the horizon) for `rows` feature rows.
    pub fn forward(&self, x: &[f32], rows: usize) -> Vec<f32> {
        self.mlp.forward(&self.store.data, x, rows)
    }

    fn to_seconds(&self, y: f32) -> f64 {
        let y = y as f64;
        if y.is_finite() {
            y.clamp(0.0, 1.0) * self.cfg.horizon_s
        } else {
            self.cfg.horizon_s
        }
    }

    /// Predictions for the pairs `(a, to[k])` (pose and descriptor of each
    /// place), with poses or without.
    fn batch(
        &self,
        a: Option<&Pose2>,
        da: &PlaceDescriptor,
        to: &[(&Pose2, &PlaceDescriptor)],
    ) -> Vec<f64> {
        if to.is_empty() {
            return Vec::new();
        }
        let n = self.inputs();
        let mut x = vec![0f32; n * to.len()];
        for (row, (pb, db)) in x.chunks_exact_mut(n).zip(to) {
            let poses = a.map(|a| (a, *pb));
            pair_features(poses, da, db, self.cfg.feature_len, row);
        }
        self.forward(&x, to.len())
            .iter()
            .zip(to)
            .map(|(&v, (pb, _))| match a {
                Some(a) if a.position().dist(pb.position()) > self.cfg.range_m => {
                    self.cfg.horizon_s
                }
                _ => self.to_seconds(v),
            })
            .collect()
    }

    /// Writes the weights with their configuration and `meta` (which may
    /// not override `format` or `config`), atomically.
    pub fn save(&self, path: &Path, meta: &BTreeMap<String, String>) -> Result<(), LearnError> {
        weights::save_model(path, &self.store, DISTANCE_FORMAT, &self.cfg, meta)
    }

    /// Loads a file written by [`DistanceNet::save`]; refuses another format,
    /// a bad configuration, a truncated file or tensors of another shape.
    pub fn load(path: &Path) -> Result<Self, LearnError> {
        let file = weights::load(path)?;
        let cfg: DistanceNetConfig = file.model_config(
            DISTANCE_FORMAT,
            "temporal-distance model",
            DistanceNetConfig::validate,
        )?;
        let mut net = Self::new(cfg, 0)?;
        file.fill(&mut net.store, &[])?;
        Ok(net)
    }
}

/// The pose and descriptor of each place.
fn views<'a>(to: &[&'a PlaceNode]) -> Vec<(&'a Pose2, &'a PlaceDescriptor)> {
    to.iter().map(|n| (&n.pose, &n.descriptor)).collect()
}

impl TemporalDistance for DistanceNet {
    fn predict(&self, a: &Pose2, da: &PlaceDescriptor, b: &Pose2, db: &PlaceDescriptor) -> f64 {
        self.batch(Some(a), da, &[(b, db)])[0]
    }

    fn predict_to(&self, a: &Pose2, da: &PlaceDescriptor, to: &[&PlaceNode]) -> Vec<f64> {
        self.batch(Some(a), da, &views(to))
    }

    fn predict_appearance_to(&self, da: &PlaceDescriptor, to: &[&PlaceNode]) -> Option<Vec<f64>> {
        Some(self.batch(None, da, &views(to)))
    }

    fn horizon_s(&self) -> f64 {
        self.cfg.horizon_s
    }

    fn rmse_s(&self) -> f64 {
        self.cfg.rmse_pose_s
    }

    fn kind(&self) -> DistanceModel {
        DistanceModel::Learned
    }
}
