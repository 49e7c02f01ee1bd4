//! The learned temporal-distance model of the `ving` and `ltvn` baselines.
//!
//! ViNG (Shah et al. 2021) and LTVN (Wiyatno et al. 2022) learn a network
//! that predicts the temporal distance between two observations from prior
//! trajectories, offline, and then build the graph of a new place with it.
//! Here:
//! - [`PairSet`] turns the places of teach tours of *training* worlds into
//!   labelled pairs ([`pairs`] has the rules);
//! - [`DistanceNet`] is a small MLP over
//!   [`toponav_nav::experience::pair_features`]: the two places' range ring
//!   keys, their landmark features' elementwise product and difference,
//!   and, when known, their relative pose (the pose block is zero and its
//!   flag 0 otherwise, so one network also judges a pair from appearance
//!   alone, which lets localisation search the whole graph);
//! - [`train_distance`] fits it (MSE, Adam) and keeps the epoch with the
//!   lowest held-out error on validation-world tours.
//!
//! The harness records the tours and ships the weights
//! (`toponav train-distance`; `assets/distance/`). The model implements
//! [`toponav_nav::experience::TemporalDistance`], the seam `ving` and
//! `ltvn` use.

pub mod net;
pub mod pairs;
pub mod train;

pub use net::{DistanceNet, DistanceNetConfig, DISTANCE_FORMAT};
pub use pairs::{PairSampling, PairSet};
pub use train::{rmse_s, train_distance, DistanceTrainConfig, EpochLog, TrainedDistance};
