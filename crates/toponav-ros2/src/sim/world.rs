//! The simulated episode: the same worlds `toponav run --scenario S --seed N
//! --pair P` drives (same generator, same episode seed), and the camera
//! that renders `/camera/image_raw`.

use crate::error::bad;
use crate::params::SimParams;
use anyhow::Result;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;
use toponav_core::{Image, Pose2};
use toponav_eval::runner::episode_seed;
use toponav_eval::TopoNavConfig;
use toponav_sim::sensors::Camera;
use toponav_sim::{Env, Scenario};

/// Xor'ed into the episode seed for the published camera's noise.
const CAMERA_SEED_XOR: u64 = 0x0C0A_3E2A_05F0_0001;

/// One running episode and its camera.
pub struct SimWorld {
    /// The environment (reset to the episode).
    pub env: Env,
    /// Scenario label, for the status lines.
    pub label: String,
    camera: Option<(Camera, ChaCha8Rng)>,
}

impl SimWorld {
    /// Generates the world of `p.scenario`/`p.seed` and resets pair `p.pair`
    /// with the episode seed `toponav run` uses. With `p.camera`, a camera
    /// configured as `cfg.perception.camera`.
    pub fn new(p: &SimParams, cfg: &TopoNavConfig) -> Result<Self> {
        let scenario = Scenario::parse(p.scenario.trim()).ok_or_else(|| {
            bad(format!(
                "--scenario: unknown scenario `{}`; expected open, features or terrain",
                p.scenario
            ))
        })?;
        let world = Arc::new(scenario.generate(p.seed, &cfg.sim)?);
        if p.pair >= world.pairs.len() {
            return Err(bad(format!(
                "--pair: the world has {} start/goal pairs (0..{}), got {}",
                world.pairs.len(),
                world.pairs.len(),
                p.pair
            )));
        }
        let mut env = Env::new(world.clone(), cfg.sim.clone())?;
        let seed = episode_seed(p.seed, p.pair);
        env.reset(p.pair, seed)?;
        let camera = if p.camera {
            Some((
                Camera::new(&cfg.perception.camera, &world)?,
                ChaCha8Rng::seed_from_u64(seed ^ CAMERA_SEED_XOR),
            ))
        } else {
            None
        };
        Ok(Self {
            env,
            label: format!("{} seed {} pair {}", scenario.name(), p.seed, p.pair),
            camera,
        })
    }

    /// Camera frames per second (`None` without a camera).
    pub fn camera_rate_hz(&self) -> Option<f64> {
        self.camera.as_ref().map(|(c, _)| c.config().rate_hz)
    }

    /// Renders the camera at the true pose, stamped `t_s` with sequence `seq`.
    pub fn render(&mut self, t_s: f64, seq: u64) -> Option<Image> {
        let pose = self.env.true_pose()?;
        let (cam, rng) = self.camera.as_mut()?;
        let mut img = Image::default();
        cam.render(self.env.world(), pose, rng, &mut img);
        img.header = toponav_core::Header { stamp: t_s, seq };
        Some(img)
    }

    /// Ground-truth `map -> odom` transform: where the odom frame lies in
    /// the world, corrected for odometry drift (true pose composed with the
    /// inverse of the odometry pose).
    pub fn map_to_odom(&self) -> Option<Pose2> {
        let truth = self.env.true_pose()?;
        let odom = self.env.observation()?.odom.pose;
        Some(truth.compose(&odom.inverse()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builds_the_cli_world_and_refuses_bad_input() {
        let cfg = TopoNavConfig::default();
        let p = SimParams {
            camera: true,
            ..SimParams::default()
        };
        let mut w = SimWorld::new(&p, &cfg).expect("open world");
        let obs = w.env.observation().expect("reset").clone();
        assert_eq!(obs.scan.ranges.len(), cfg.sim.lidar.beams);
        let img = w.render(0.0, 0).expect("camera");
        assert_eq!(img.width, cfg.perception.camera.width);
        let m2o = w.map_to_odom().expect("running");
        let start = w.env.pair().expect("pair").start;
        assert!(
            m2o.position().dist(start.position()) < 1e-6,
            "odom = start at reset"
        );
        let e = SimWorld::new(
            &SimParams {
                scenario: "moon".into(),
                ..SimParams::default()
            },
            &cfg,
        )
        .err()
        .expect("unknown scenario");
        assert_eq!(crate::error::code_for(&e), 2);
        let e = SimWorld::new(
            &SimParams {
                pair: 10_000,
                ..SimParams::default()
            },
            &cfg,
        )
        .err()
        .expect("no such pair");
        assert!(e.to_string().contains("--pair"));
    }
}
