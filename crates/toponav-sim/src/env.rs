//! The environment: Gymnasium-shaped `reset` / `step` over a [`World`].
//!
//! One control step: limit the command (velocity and acceleration), apply the
//! slope slowdown, integrate, resolve collisions (stop at contact), update
//! odometry, take a noisy LiDAR scan, and at their own rates the elevation
//! patch and the coverage grid. Ground truth is kept for metrics only.
//! Landmark detections come from the oracle, or from a camera-based
//! [`Detector`](toponav_core::Detector) plugged in with [`Env::set_detector`].

mod outcome;
mod plug;
mod step;

pub use outcome::{EpisodeStats, StepOutcome};

use crate::config::SimConfig;
use crate::coverage::{Coverage, FreeMask};
use crate::error::SimError;
use crate::faults::FaultState;
use crate::sensors::{elevation_into, Lidar, OdometryModel, OracleDetector};
use crate::world::{StartGoal, World};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;
use toponav_core::{Detections, Header, Observation, Odometry, Pose2, Twist};

struct Episode {
    pair: StartGoal,
    pose: Pose2,
    twist: Twist,
    odom: OdometryModel,
    coverage: Coverage,
    rng: ChaCha8Rng,
    /// Camera noise stream (plugged-in detector only), apart from `rng`.
    camera_rng: ChaCha8Rng,
    /// The oracle's detections while a detector is plugged in (the oracle
    /// still runs so `rng` advances exactly as without a detector).
    oracle_detections: Detections,
    obs: Observation,
    stats: EpisodeStats,
    in_contact: bool,
    /// End time (s) and place of the latest contact.
    last_contact: Option<(f64, toponav_core::Vec2)>,
    done: bool,
    trajectory: Vec<Pose2>,
    collision_points: Vec<(Pose2, bool)>,
    /// Injected sensor faults (own random stream).
    faults: FaultState,
    /// Scratch scan of a silent (frozen or stopped) LiDAR: the scan is
    /// still taken, so the noise stream advances as without the fault.
    silent_scan: toponav_core::LaserScan,
}

/// A simulator instance for one world; episodes are its start/goal pairs.
pub struct Env {
    world: Arc<World>,
    cfg: SimConfig,
    lidar: Lidar,
    mask: Arc<FreeMask>,
    coverage_every: u64,
    elevation_every: u64,
    coverage_enabled: bool,
    oracle: OracleDetector,
    detect_every: u64,
    plugged: Option<plug::Plugged>,
    ep: Option<Episode>,
}

fn every(rate_hz: f64, dt: f64) -> u64 {
    ((1.0 / (rate_hz * dt)).round() as u64).max(1)
}

impl Env {
    /// Creates an environment over `world` (validated config).
    pub fn new(world: Arc<World>, cfg: SimConfig) -> Result<Self, SimError> {
        let mask = Arc::new(FreeMask::new(&world, cfg.coverage.resolution));
        Self::with_free_mask(world, cfg, mask)
    }

    /// Like [`Env::new`] with the world's coverage grid computed once and
    /// shared (episodes of one world reuse it); the mask must have been built
    /// for this world at `cfg.coverage.resolution`.
    pub fn with_free_mask(
        world: Arc<World>,
        cfg: SimConfig,
        mask: Arc<FreeMask>,
    ) -> Result<Self, SimError> {
        cfg.validate()?;
        if mask.resolution != cfg.coverage.resolution || mask.origin != world.min {
            return Err(SimError::Config {
                field: "sim.coverage.resolution".into(),
                message: "the shared free-space mask was built for another world or resolution"
                    .into(),
            });
        }
        let oracle = OracleDetector::new(&world, &cfg.oracle);
        let detect_every = every(cfg.oracle.rate_hz, cfg.robot.limits.dt);
        Ok(Self {
            lidar: Lidar::new(&cfg.lidar),
            coverage_every: every(cfg.coverage.rate_hz, cfg.robot.limits.dt),
            elevation_every: every(cfg.elevation.rate_hz, cfg.robot.limits.dt),
            world,
            mask,
            cfg,
            coverage_enabled: true,
            oracle,
            detect_every,
            plugged: None,
            ep: None,
        })
    }

    /// The world.
    pub fn world(&self) -> &Arc<World> {
        &self.world
    }

    /// The configuration.
    pub fn config(&self) -> &SimConfig {
        &self.cfg
    }

    /// Coverage grid geometry (for pictures).
    pub fn free_mask(&self) -> &FreeMask {
        &self.mask
    }

    /// Turns coverage bookkeeping off (benchmarks measure it separately).
    pub fn set_coverage_enabled(&mut self, on: bool) {
        self.coverage_enabled = on;
    }

    /// Starts the episode of start/goal pair `pair` with `seed` (sensor noise,
    /// odometry drift). Same pair and seed give the same episode.
    pub fn reset(&mut self, pair: usize, seed: u64) -> Result<&Observation, SimError> {
        let sg = *self.world.pairs.get(pair).ok_or_else(|| SimError::Config {
            field: "pair".into(),
            message: format!(
                "the world has {} start/goal pairs, asked for index {pair}",
                self.world.pairs.len()
            ),
        })?;
        self.reset_with(sg, seed)
    }

    /// Starts an episode from an explicit start/goal pair.
    pub fn reset_with(&mut self, sg: StartGoal, seed: u64) -> Result<&Observation, SimError> {
        let rng = ChaCha8Rng::seed_from_u64(seed);
        let camera_rng = ChaCha8Rng::seed_from_u64(seed ^ plug::CAMERA_SEED_XOR);
        let odom = OdometryModel::new(&self.cfg.odometry, sg.start);
        let coverage = Coverage::new(&self.mask, &self.cfg.coverage, sg.start.position());
        let ep_cfg = &self.cfg.episode;
        let time_limit_s = (ep_cfg.time_limit_factor * sg.shortest_path_m
            / self.cfg.robot.limits.v_max)
            .max(ep_cfg.min_time_limit_s);
        let obs = Observation {
            goal: sg.start.inverse_transform(sg.goal),
            ..Default::default()
        };
        let stats = EpisodeStats {
            shortest_path_m: sg.shortest_path_m,
            time_limit_s,
            final_goal_distance_m: sg.start.position().dist(sg.goal),
            ..Default::default()
        };
        self.ep = Some(Episode {
            pair: sg,
            pose: sg.start,
            twist: Twist::ZERO,
            odom,
            coverage,
            rng,
            camera_rng,
            oracle_detections: Detections::default(),
            obs,
            stats,
            in_contact: false,
            last_contact: None,
            done: false,
            trajectory: vec![sg.start],
            collision_points: Vec::new(),
            faults: FaultState::new(&self.cfg.faults, seed),
            silent_scan: Default::default(),
        });
        self.sense(true);
        Ok(&self.ep.as_ref().expect("episode just set").obs)
    }

    fn sense(&mut self, first: bool) {
        let Some(ep) = self.ep.as_mut() else { return };
        let step = ep.stats.steps;
        let t = ep.stats.time_s;
        let header = Header {
            stamp: t,
            seq: step,
        };
        let det_seq = ep.obs.detections.header.seq;
        if first || !ep.faults.lidar_silent(t) {
            self.lidar
                .scan_into(&self.world, ep.pose, header, &mut ep.rng, &mut ep.obs.scan);
            ep.faults.corrupt_scan(&mut ep.obs.scan);
        } else {
            // Frozen or stopped: the last scan stays the latest message.
            self.lidar.scan_into(
                &self.world,
                ep.pose,
                header,
                &mut ep.rng,
                &mut ep.silent_scan,
            );
        }
        if first || !ep.faults.odom_silent(t) {
            ep.obs.odom = Odometry {
                header,
                pose: ep.odom.pose(),
                twist: ep.odom.twist(),
            };
        }
        ep.obs.time = t;
        if first || step % self.elevation_every == 0 {
            let h = Header {
                stamp: t,
                seq: step / self.elevation_every,
            };
            elevation_into(
                &self.world,
                ep.pose,
                &self.cfg.elevation,
                h,
                &mut ep.obs.elevation,
            );
        }
        if first || step % self.detect_every == 0 {
            let h = Header {
                stamp: t,
                seq: step / self.detect_every,
            };
            let out = if self.plugged.is_some() {
                &mut ep.oracle_detections
            } else {
                &mut ep.obs.detections
            };
            self.oracle
                .detect_into(&self.world, ep.pose, h, &mut ep.rng, out);
        }
        if let Some(p) = self.plugged.as_mut().filter(|p| p.due(first, step)) {
            p.frame(
                &self.world,
                ep.pose,
                t,
                step,
                &mut ep.camera_rng,
                &mut ep.obs,
            );
        }
        if ep.faults.any() && (first || ep.obs.detections.header.seq != det_seq) {
            let fov = match &self.plugged {
                Some(p) => p.fov_deg(),
                None => self.cfg.oracle.fov_deg,
            };
            ep.faults
                .corrupt_detections(&mut ep.obs.detections, fov, self.cfg.oracle.feature_len);
        }
        if self.coverage_enabled && (first || step % self.coverage_every == 0) {
            ep.coverage.observe(&self.world, &self.mask, ep.pose);
            ep.stats.coverage = ep.coverage.fraction();
        }
    }

    fn blocked(&self, p: Pose2) -> bool {
        !self
            .world
            .is_free(p.position(), self.cfg.robot.limits.radius)
    }

    /// The latest observation (default before the first reset).
    pub fn observation(&self) -> Option<&Observation> {
        self.ep.as_ref().map(|e| &e.obs)
    }

    /// Ground-truth statistics of the current episode.
    pub fn stats(&self) -> EpisodeStats {
        self.ep.as_ref().map(|e| e.stats).unwrap_or_default()
    }

    /// Ground-truth pose, world frame (metrics and pictures only).
    pub fn true_pose(&self) -> Option<Pose2> {
        self.ep.as_ref().map(|e| e.pose)
    }

    /// The running episode's start/goal pair.
    pub fn pair(&self) -> Option<StartGoal> {
        self.ep.as_ref().map(|e| e.pair)
    }

    /// Ground-truth poses at every step so far, world frame.
    pub fn trajectory(&self) -> &[Pose2] {
        self.ep.as_ref().map_or(&[], |e| &e.trajectory)
    }

    /// Where each collision event began (world frame) and whether it was
    /// steep terrain (true) rather than an obstacle.
    pub fn collision_points(&self) -> &[(Pose2, bool)] {
        self.ep.as_ref().map_or(&[], |e| &e.collision_points)
    }

    /// Seen flags of the coverage grid (row-major over [`Env::free_mask`]).
    pub fn seen(&self) -> &[bool] {
        self.ep.as_ref().map_or(&[], |e| e.coverage.seen())
    }

    /// The odom frame in the world frame (the start pose), for drawing
    /// odom-frame agent data (for example a topological map) in the world.
    pub fn odom_frame(&self) -> Option<Pose2> {
        self.ep.as_ref().map(|e| e.odom.frame())
    }
}
