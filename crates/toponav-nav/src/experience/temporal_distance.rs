//! The temporal-distance seam of `ving` and `ltvn`: a model that predicts
//! how many seconds of driving separate two places, from their descriptors
//! and (when known) their relative pose.
//!
//! Two models implement it:
//! - [`ReachabilityHead`], a ridge regression fitted on the one teach tour
//!   the method is given (`experience.distance_model = "ridge"`);
//! - the learned temporal-distance network of `toponav-learn`
//!   (`toponav_learn::distance::DistanceNet`, the default), a small MLP
//!   trained offline on teach tours of *training* worlds, as ViNG and LTVN
//!   train their distance networks on prior data and then build the graph
//!   in a new place. Its input is [`pair_features`].
//!
//! A model that can judge a pair from appearance alone (no pose) lets
//! localisation look at every place of the graph, not only those near the
//! odometry pose ([`crate::experience::localise`]).

use super::config::DistanceModel;
use super::descriptor::{PlaceDescriptor, RINGS};
use super::graph::PlaceNode;
use super::reachability::ReachabilityHead;
use toponav_core::{normalize_angle, Pose2};

/// Temporal distance between places.
pub trait TemporalDistance: std::fmt::Debug + Send + Sync {
    /// Predicted driving time from place `a` to place `b` (map-frame poses,
    /// as recorded on the tour or estimated by odometry), seconds, in
    /// `[0, horizon_s]` (the horizon means "not reachable directly").
    fn predict(&self, a: &Pose2, da: &PlaceDescriptor, b: &Pose2, db: &PlaceDescriptor) -> f64;

    /// [`TemporalDistance::predict`] from one observation to each place of
    /// `to` (a batch: models may evaluate it in one pass).
    fn predict_to(&self, a: &Pose2, da: &PlaceDescriptor, to: &[&PlaceNode]) -> Vec<f64> {
        to.iter()
            .map(|n| self.predict(a, da, &n.pose, &n.descriptor))
            .collect()
    }

    /// The predicted time from the observation `da` to each place of `to`
    /// from appearance alone, seconds in `[0, horizon_s]`; `None` when the
    /// model needs poses (the ridge head).
    fn predict_appearance_to(&self, _da: &PlaceDescriptor, _to: &[&PlaceNode]) -> Option<Vec<f64>> {
        None
    }

    /// The prediction horizon, seconds.
    fn horizon_s(&self) -> f64;

    /// Root-mean-square error of the model on its own fit or held-out
    /// pairs, seconds (NaN: unknown).
    fn rmse_s(&self) -> f64;

    /// Which kind of model this is (it picks the edge threshold,
    /// [`crate::experience::ExperienceConfig::edge_max_for`]).
    fn kind(&self) -> DistanceModel;
}

impl TemporalDistance for ReachabilityHead {
    fn predict(&self, a: &Pose2, da: &PlaceDescriptor, b: &Pose2, db: &PlaceDescriptor) -> f64 {
        ReachabilityHead::predict(self, a, da, b, db)
    }

    fn horizon_s(&self) -> f64 {
        ReachabilityHead::horizon_s(self)
    }

    fn rmse_s(&self) -> f64 {
        self.rmse_s
    }

    fn kind(&self) -> DistanceModel {
        DistanceModel::Ridge
    }
}

/// Pose features of a pair: a flag (1: the relative pose is known), then
/// the distance and its square (scaled by [`POSE_SCALE_M`]), the heading
/// change over pi, and `b`'s forward and (absolute) lateral offset in `a`'s
/// frame, scaled.
pub const POSE_FEATURES: usize = 6;
/// Distances in the pose features are divided by this, metres.
pub const POSE_SCALE_M: f64 = 8.0;

/// Inputs of the learned model for `feature_len`-dimensional `f_ROI`
/// descriptors: [`POSE_FEATURES`], then three ring blocks
/// (`a`, `b`, `|a - b|`, `RINGS + 1` each), then the landmark features'
/// elementwise product and absolute difference (`feature_len` each) and
/// two flags (each place has detections).
pub const fn pair_feature_len(feature_len: usize) -> usize {
    POSE_FEATURES + 3 * (RINGS + 1) + 2 * feature_len + 2
}

/// Writes the features of the pair `(a, b)` into `out` (length
/// [`pair_feature_len`]`(feature_len)`). `poses`: the two map-frame poses
/// when the relative pose is known; `None` leaves the pose block at zero
/// (appearance only). A descriptor whose ring or feature length does not
/// match counts as empty.
pub fn pair_features(
    poses: Option<(&Pose2, &Pose2)>,
    da: &PlaceDescriptor,
    db: &PlaceDescriptor,
    feature_len: usize,
    out: &mut [f32],
) {
    assert_eq!(
        out.len(),
        pair_feature_len(feature_len),
        "pair_features: output length"
    );
    out.iter_mut().for_each(|v| *v = 0.0);
    if let Some((a, b)) = poses {
        let d = a.position().dist(b.position()) / POSE_SCALE_M;
        let local = a.inverse_transform(b.position());
        let th = normalize_angle(b.theta - a.theta).abs() / std::f64::consts::PI;
        let pose = [
            1.0,
            d,
            d * d,
            th,
            local.x / POSE_SCALE_M,
            local.y.abs() / POSE_SCALE_M,
        ];
        for (o, v) in out.iter_mut().zip(pose) {
            *o = if v.is_finite() { v as f32 } else { 0.0 };
        }
    }
    let r = RINGS + 1;
    let base = POSE_FEATURES;
    if da.ring.len() == r && db.ring.len() == r {
        let (ra, rb) = (&da.ring, &db.ring);
        for k in 0..r {
            out[base + k] = ra[k];
            out[base + r + k] = rb[k];
            out[base + 2 * r + k] = (ra[k] - rb[k]).abs();
        }
    }
    let base = base + 3 * r;
    let fa = (feature_len > 0 && da.feature.len() == feature_len).then_some(da.feature.as_slice());
    let fb = (feature_len > 0 && db.feature.len() == feature_len).then_some(db.feature.as_slice());
    if let (Some(fa), Some(fb)) = (fa, fb) {
        for k in 0..feature_len {
            out[base + k] = fa[k] * fb[k];
            out[base + feature_len + k] = (fa[k] - fb[k]).abs();
        }
    }
    let flags = base + 2 * feature_len;
    out[flags] = f32::from(u8::from(fa.is_some()));
    out[flags + 1] = f32::from(u8::from(fb.is_some()));
}

#[cfg(test)]
mod tests {
    use super::*;

    fn desc(ring0: f32, f: Vec<f32>) -> PlaceDescriptor {
        let mut ring = vec![0.0; RINGS + 1];
        ring[0] = ring0;
        ring[1] = 1.0 - ring0;
        PlaceDescriptor {
            ring,
            feature: f,
            code: Vec::new(),
        }
    }

    #[test]
    fn features_have_the_documented_layout() {
        let n = pair_feature_len(2);
        assert_eq!(n, 6 + 27 + 4 + 2);
        let mut out = vec![9.0; n];
        let a = Pose2::new(0.0, 0.0, 0.0);
        let b = Pose2::new(4.0, -4.0, std::f64::consts::FRAC_PI_2);
        let da = desc(0.25, vec![1.0, 0.0]);
        let db = desc(0.75, vec![0.6, 0.8]);
        pair_features(Some((&a, &b)), &da, &db, 2, &mut out);
        assert_eq!(out[0], 1.0);
        assert!((out[1] as f64 - 32f64.sqrt() / 8.0).abs() < 1e-6);
        assert!((out[3] - 0.5).abs() < 1e-6);
        assert!((out[4] - 0.5).abs() < 1e-6);
        assert!((out[5] - 0.5).abs() < 1e-6);
        assert_eq!(out[6], 0.25);
        assert_eq!(out[6 + 9], 0.75);
        assert_eq!(out[6 + 18], 0.5);
        assert!((out[33] - 0.6).abs() < 1e-6 && out[34] == 0.0);
        assert!((out[35] - 0.4).abs() < 1e-6 && (out[36] - 0.8).abs() < 1e-6);
        assert_eq!(&out[37..], &[1.0, 1.0]);
        // Appearance only: no pose block; a place without detections
        // leaves the feature block empty and its flag at 0.
        pair_features(None, &da, &desc(0.5, vec![]), 2, &mut out);
        assert!(out[..6].iter().all(|&v| v == 0.0));
        assert!(out[33..37].iter().all(|&v| v == 0.0));
        assert_eq!(&out[37..], &[1.0, 0.0]);
    }

    #[test]
    fn the_ridge_head_needs_poses() {
        let head = ReachabilityHead::distance_only(0.5, 10.0);
        let d = PlaceDescriptor::default();
        let n = PlaceNode {
            pose: Pose2::new(1.0, 0.0, 0.0),
            descriptor: d.clone(),
            time_s: 0.0,
        };
        let m: &dyn TemporalDistance = &head;
        assert_eq!(m.predict_appearance_to(&d, &[&n]), None);
        assert_eq!(m.predict_to(&Pose2::default(), &d, &[&n]), vec![2.0]);
        assert_eq!(m.kind(), DistanceModel::Ridge);
    }
}
