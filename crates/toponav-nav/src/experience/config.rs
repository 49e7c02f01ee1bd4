//! Settings shared by the experience-based baselines (`placenav`, `ving`,
//! `ltvn`), TOML section `[experience]`.
//!
//! The papers tune for camera images on their own robots; every value here
//! is ours, chosen on training worlds for a Jackal-sized robot at 1 m/s
//! and the 0.5 m goal radius of our episodes.

use crate::error::{non_negative, positive, NavError};
use serde::{Deserialize, Serialize};

/// Settings of the experience-based baselines.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ExperienceConfig {
    /// Keyframes of the traversal become places at least this far apart
    /// along the traversal, metres.
    pub node_spacing_m: f64,
    /// A place counts as reached within this distance, metres (the
    /// waypoint-following controller's tolerance).
    pub reach_m: f64,
    /// Localisation and re-planning run every this many seconds.
    pub decision_period_s: f64,
    /// An edge is given up when, for this many seconds, no place was
    /// reached and the remaining distance (from the robot to the next
    /// place, then along the route's places to the goal) did not shrink by
    /// `progress_m` metres, or the robot stayed within `stuck_box_m` metres
    /// of one point.
    pub progress_timeout_s: f64,
    /// Progress that resets the edge timeout, metres.
    pub progress_m: f64,
    /// Radius of the "not moving" box, metres.
    pub stuck_box_m: f64,
    /// Waypoints at a bearing beyond this are turned to in place when slow,
    /// radians.
    pub rotate_in_place_rad: f64,
    /// The robot stops when odometry puts it within this fraction of the
    /// goal radius (odometry drifts; the episode ends on the true position).
    pub goal_stop_fraction: f64,
    /// `placenav`: places of the traversal closer than this (map frame)
    /// whose appearance distance is below `revisit_appearance` get a
    /// revisit edge (the loop closures of a route graph), metres.
    pub revisit_m: f64,
    /// `placenav`: largest appearance distance for a revisit edge, in
    /// `[0, 1]`.
    pub revisit_appearance: f64,
    /// `placenav`: the Bayesian filter's observation temperature: the
    /// likelihood of a place is `exp(-distance / filter_temperature)`.
    pub filter_temperature: f64,
    /// `placenav`: standard deviation of the filter's motion model, metres:
    /// how far the advance along the route may differ from the odometry
    /// displacement since the last update (about a quarter of the place
    /// spacing, so that one update rarely moves the belief by more than the
    /// odometry says). Ours: 0.5 m, tuned on validation seeds
    /// (`configs/tuning/placenav.toml`; 0.25 m before).
    pub motion_sigma_m: f64,
    /// Standard deviation of the initial belief around the given initial
    /// pose, metres (`placenav`; `ving` and `ltvn` localise by reachability).
    pub initial_sigma_m: f64,
    /// `ving`, `ltvn`: temporal-distance horizon of the reachability head,
    /// seconds (predictions are clipped to it; it means "not reachable").
    pub horizon_s: f64,
    /// `ving`, `ltvn`: negatives for the head are pairs this far to twice
    /// this far apart recorded more than `horizon_s` apart, metres.
    pub negative_radius_m: f64,
    /// `ving`, `ltvn`: an edge joins two places whose predicted temporal
    /// distance is at most this, seconds (longer ones are pruned as
    /// unreachable).
    pub edge_max_s: f64,
    /// `ving`, `ltvn`: only places this close are tested for an edge,
    /// metres (a pre-filter before the head; localisation searches within
    /// twice this). Tuned on validation seeds over 2, 3, 4 and 6 m
    /// (`configs/tuning/experience.edge_candidate_m.toml`): 3 m and more
    /// give the same episodes; 2 m scores higher only because `ltvn`'s graph
    /// falls apart and the robot drives straight at the goal.
    pub edge_candidate_m: f64,
    /// `ltvn`: a sampled place joins the sparse graph only when no place
    /// already in it is predicted within this many seconds.
    pub sparsify_s: f64,
    /// `ltvn`: places sampled from the traversal (at most; the rest is
    /// left to lifelong refinement).
    pub max_samples: usize,
    /// `ltvn`: while navigating, a place is added where the robot is when
    /// no place is predicted within this many seconds of it.
    pub add_place_s: f64,
    /// `ving`, `ltvn`: the temporal-distance model. `learned` (default):
    /// the network trained offline on teach tours of training worlds
    /// (`distance_weights`; `toponav train-distance`), as ViNG and LTVN
    /// train theirs on prior data; `ridge`: a ridge regression fitted on
    /// the world's own teach tour (the model before 2026-12-21).
    pub distance_model: DistanceModel,
    /// `ving`, `ltvn`: weights of the learned temporal-distance network
    /// (read by the harness; a relative path is looked up in the working
    /// folder, then in the repository).
    pub distance_weights: String,
    /// `ving`, `ltvn` with a model that judges appearance alone: a place
    /// farther than twice `edge_candidate_m` from the odometry pose is
    /// judged from appearance, and wins localisation only when predicted
    /// this many seconds closer than the best place near the pose, seconds
    /// (`horizon_s` or more: never).
    pub relocalise_margin_s: f64,
    /// `ving`, `ltvn` with the learned model: its edge threshold, seconds
    /// (in place of `edge_max_s`, which the ridge head keeps). Ours: 4 s,
    /// chosen on validation seeds over 3, 4 and 6 s
    /// (`configs/tuning/experience.distance_model.toml`): the network
    /// predicts short times more readily than the ridge head fitted on the
    /// world itself, and at 6 s joined places across terrain's barriers.
    pub learned_edge_max_s: f64,
    /// `placenav`: what its appearance term compares. `learned` (default):
    /// PlaceNav's place-recognition network on the camera frame
    /// (`place_weights`; `toponav train-place`) beside the LiDAR ring key;
    /// `features`: the ring key and the detector's mean `f_ROI` (the
    /// descriptor before 2026-12-21, and `ving`'s and `ltvn`'s).
    pub place_descriptor: PlaceAppearance,
    /// `placenav`: weights of the learned place descriptor (read by the
    /// harness; a relative path is looked up in the working folder, then in
    /// the repository).
    pub place_weights: String,
}

/// What `placenav` compares to recognise a place.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum PlaceAppearance {
    /// The learned global descriptor of the camera frame, with the ring key.
    #[default]
    Learned,
    /// The ring key and the detector's landmark features.
    Features,
}

/// Which temporal-distance model `ving` and `ltvn` use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum DistanceModel {
    /// The network trained offline on training worlds.
    #[default]
    Learned,
    /// A ridge head fitted on the world's teach tour.
    Ridge,
}

impl Default for ExperienceConfig {
    fn default() -> Self {
        Self {
            node_spacing_m: 1.0,
            reach_m: 0.6,
            decision_period_s: 0.5,
            progress_timeout_s: 8.0,
            progress_m: 0.3,
            stuck_box_m: 0.5,
            rotate_in_place_rad: 1.6,
            goal_stop_fraction: 0.5,
            revisit_m: 1.5,
            revisit_appearance: 0.25,
            filter_temperature: 0.1,
            motion_sigma_m: 0.5,
            initial_sigma_m: 1.0,
            horizon_s: 15.0,
            negative_radius_m: 5.0,
            edge_max_s: 6.0,
            edge_candidate_m: 4.0,
            sparsify_s: 2.0,
            max_samples: 400,
            add_place_s: 4.0,
            distance_model: DistanceModel::Learned,
            distance_weights: "assets/distance/temporal_distance.safetensors".into(),
            relocalise_margin_s: 4.0,
            learned_edge_max_s: 4.0,
            place_descriptor: PlaceAppearance::Learned,
            place_weights: "assets/place/place_descriptor.safetensors".into(),
        }
    }
}

impl ExperienceConfig {
    /// The edge threshold for a temporal-distance model of `kind`
    /// ([`crate::experience::TemporalDistance::kind`]), seconds.
    pub fn edge_max_for(&self, kind: DistanceModel) -> f64 {
        match kind {
            DistanceModel::Learned => self.learned_edge_max_s,
            DistanceModel::Ridge => self.edge_max_s,
        }
    }

    /// Checks ranges; the error names the field.
    pub fn validate(&self) -> Result<(), NavError> {
        positive("experience.node_spacing_m", self.node_spacing_m)?;
        positive("experience.reach_m", self.reach_m)?;
        positive("experience.decision_period_s", self.decision_period_s)?;
        positive("experience.progress_timeout_s", self.progress_timeout_s)?;
        non_negative("experience.progress_m", self.progress_m)?;
        non_negative("experience.stuck_box_m", self.stuck_box_m)?;
        positive("experience.rotate_in_place_rad", self.rotate_in_place_rad)?;
        positive("experience.revisit_m", self.revisit_m)?;
        positive("experience.filter_temperature", self.filter_temperature)?;
        positive("experience.initial_sigma_m", self.initial_sigma_m)?;
        positive("experience.motion_sigma_m", self.motion_sigma_m)?;
        positive("experience.horizon_s", self.horizon_s)?;
        positive("experience.negative_radius_m", self.negative_radius_m)?;
        positive("experience.edge_max_s", self.edge_max_s)?;
        positive("experience.edge_candidate_m", self.edge_candidate_m)?;
        positive("experience.sparsify_s", self.sparsify_s)?;
        positive("experience.add_place_s", self.add_place_s)?;
        non_negative("experience.relocalise_margin_s", self.relocalise_margin_s)?;
        positive("experience.learned_edge_max_s", self.learned_edge_max_s)?;
        if self.learned_edge_max_s > self.horizon_s {
            return Err(NavError::config(
                "experience.learned_edge_max_s",
                "must not exceed experience.horizon_s",
            ));
        }
        for (field, v) in [
            ("experience.goal_stop_fraction", self.goal_stop_fraction),
            ("experience.revisit_appearance", self.revisit_appearance),
        ] {
            if !(v.is_finite() && (0.0..=1.0).contains(&v)) {
                return Err(NavError::config(field, "must be in [0, 1]"));
            }
        }
        if self.edge_max_s > self.horizon_s {
            return Err(NavError::config(
                "experience.edge_max_s",
                "must not exceed experience.horizon_s",
            ));
        }
        if self.distance_model == DistanceModel::Learned && self.distance_weights.trim().is_empty()
        {
            return Err(NavError::config(
                "experience.distance_weights",
                "must name the learned model's weights file (or set distance_model = \"ridge\")",
            ));
        }
        if self.place_descriptor == PlaceAppearance::Learned && self.place_weights.trim().is_empty()
        {
            return Err(NavError::config(
                "experience.place_weights",
                "must name the learned place descriptor's weights file (or set place_descriptor = \"features\")",
            ));
        }
        if self.max_samples == 0 {
            return Err(NavError::config(
                "experience.max_samples",
                "must be at least 1",
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::testing::{assert_serde_round_trip, bad_field};

    #[test]
    fn defaults_are_valid_and_bad_values_name_their_field() {
        ExperienceConfig::default().validate().unwrap();
        let bad = |c: ExperienceConfig| bad_field(c.validate());
        let d = ExperienceConfig::default;
        let c = ExperienceConfig {
            revisit_appearance: 1.5,
            ..d()
        };
        assert_eq!(bad(c), "experience.revisit_appearance");
        let c = ExperienceConfig {
            motion_sigma_m: 0.0,
            ..d()
        };
        assert_eq!(bad(c), "experience.motion_sigma_m");
        let c = ExperienceConfig {
            edge_max_s: 100.0,
            ..d()
        };
        assert_eq!(bad(c), "experience.edge_max_s");
        let c = ExperienceConfig {
            learned_edge_max_s: 20.0,
            ..d()
        };
        assert_eq!(bad(c), "experience.learned_edge_max_s");
        let c = ExperienceConfig {
            distance_weights: " ".into(),
            ..d()
        };
        assert_eq!(bad(c), "experience.distance_weights");
        let c = ExperienceConfig {
            place_weights: String::new(),
            ..d()
        };
        assert_eq!(bad(c), "experience.place_weights");
        let c = ExperienceConfig {
            place_weights: String::new(),
            place_descriptor: PlaceAppearance::Features,
            ..d()
        };
        c.validate().unwrap();
        assert_serde_round_trip::<ExperienceConfig>(r#"{"nope": 1}"#);
    }
}
