//! Episode recorders of `toponav run`: they watch every control step
//! (`toponav_eval::runner::run_episode_logged`'s observer) and write what
//! the robot saw, knew and did into files other tools open.
//!
//! - [`bag::BagRecorder`]: a rosbag2 file in MCAP storage (`--mcap`), for
//!   `ros2 bag play`, Foxglove and RViz.
//! - `rerun_rec::RerunRecorder` (feature `rerun`): a Rerun recording
//!   (`--rerun FILE.rrd`, `--rerun-connect [ADDR]`), with the agent's
//!   decisions from its [`toponav_core::AgentTrace`];
//!   `rerun_train::TrainRecorder`: `toponav train --rerun`'s curves.
//!
//! A recorder only reads: the episode is the same with or without it.

pub mod bag;
#[cfg(feature = "rerun")]
pub mod rerun_rec;
#[cfg(feature = "rerun")]
pub mod rerun_train;
#[cfg(feature = "rerun")]
mod rerun_world;

/// Refuses `--rerun` / `--rerun-connect` in a build without the `rerun`
/// feature (bad input: the message says how to build with it).
#[cfg(not(feature = "rerun"))]
pub fn refuse_rerun(file: bool, connect: bool) -> anyhow::Result<()> {
    if file || connect {
        return Err(crate::exit::bad(
            "--rerun / --rerun-connect: this toponav was built without Rerun; rebuild with \
             `cargo build --release --features rerun` (or run `cargo run --release --features rerun -- run ...`)",
        ));
    }
    Ok(())
}

/// The Rerun recorder `--rerun FILE` / `--rerun-connect ADDR` ask for
/// (tracing turned on in `agent`), or `None`.
#[cfg(feature = "rerun")]
pub fn rerun_recorder(
    file: Option<&std::path::Path>,
    connect: Option<&str>,
    cfg: &toponav_eval::TopoNavConfig,
    agent: &mut dyn toponav_core::Agent,
) -> anyhow::Result<Option<rerun_rec::RerunRecorder>> {
    use rerun_rec::{RerunRecorder, RerunSetup};
    let setup = || RerunSetup {
        robot_radius_m: cfg.sim.robot.limits.radius,
        camera: toponav_core::CameraIntrinsics::from_hfov(
            cfg.perception.camera.width,
            cfg.perception.camera.height,
            cfg.perception.camera.hfov_deg.to_radians(),
        ),
        primitives: cfg.hdqn.primitives.clone(),
    };
    let r = match (file, connect) {
        (Some(p), _) => Some(RerunRecorder::to_file(p, setup())?),
        (None, Some(addr)) => RerunRecorder::connect(addr, setup())?,
        (None, None) => None,
    };
    if r.is_some() {
        agent.set_tracing(true);
    }
    Ok(r)
}
