//! `toponav-ros2 node`: a thin adapter. Messages in are converted to core
//! types ([`crate::convert`]), the agent is the one `toponav run` builds
//! (`toponav_eval::methods::make_agent` with the same configuration), and
//! its commands go out on `/cmd_vel`.

mod io;
pub mod mapfile;
#[cfg(feature = "rerun")]
mod record;
/// The map as RViz markers (`toponav-rosmsg`).
pub use toponav_rosmsg::markers;
pub mod navigator;
pub mod perception;
mod runner;

pub use navigator::{Command, GoalUpdate, Navigator, NavigatorConfig, StopReason};
pub use perception::Perception;

use crate::error::bad;
use crate::params::RosParams;
use crate::participant::{self, Interfaces};
use crate::shutdown::Shutdown;
use crate::warn::Warnings;
use anyhow::Result;
use io::NodeIo;
use runner::NodeLoop;
use std::time::{Duration, Instant};
use toponav_eval::methods::make_agent;
use toponav_eval::TopoNavConfig;

/// Loop period: how often subscriptions are polled, seconds.
const POLL: Duration = Duration::from_millis(5);

/// Builds the navigator for `p.node.method` with `cfg` (loads the prior
/// map, if any).
pub fn build_navigator(p: &RosParams, cfg: &TopoNavConfig) -> Result<Navigator> {
    let agent = make_agent(&p.node.method, cfg, &toponav_eval::Models::new())
        .map_err(|e| bad(format!("--method: {e}")))?;
    let perception = if p.node.use_camera {
        Perception::for_method(&p.node.method, cfg, p.node.camera_hfov_deg)?
    } else {
        Perception::none()
    };
    let e = &cfg.sim.elevation;
    let mut nav = Navigator::new(
        agent,
        perception,
        NavigatorConfig {
            stale_timeout: Duration::from_secs_f64(p.node.stale_timeout_s),
            goal_radius: cfg.sim.episode.goal_radius,
            dt: cfg.sim.robot.limits.dt,
            seed: p.node.seed,
            elevation: NavigatorConfig::flat_patch(e.cells, e.resolution),
        },
    );
    if let Some(path) = &p.node.map_in {
        let text = mapfile::load(path)?;
        nav.set_prior_map(&text)
            .map_err(|e| bad(format!("{}: {e}", path.display())))?;
    }
    Ok(nav)
}

/// Where `--rerun` / `--rerun-connect` send a recording of the node.
#[derive(Debug, Clone, Default, PartialEq)]
pub enum RerunTarget {
    /// No recording (the default).
    #[default]
    None,
    /// Write a `.rrd` file.
    File(std::path::PathBuf),
    /// Stream to the viewer at `HOST:PORT`.
    Connect(String),
}

/// The recorder for `target` (`None` when there is none, or when no
/// viewer listens: a warning). A build without the `rerun` feature
/// refuses a target as bad input.
#[cfg(feature = "rerun")]
fn recorder(
    target: &RerunTarget,
    cfg: &TopoNavConfig,
    warn: &mut Warnings,
) -> Result<Option<record::NodeRecorder>> {
    use anyhow::Context;
    let prims = cfg.hdqn.primitives.clone();
    let rec = match target {
        RerunTarget::None => return Ok(None),
        RerunTarget::File(path) => {
            std::fs::File::create(path).map_err(|e| {
                bad(format!(
                    "--rerun {}: cannot write here: {e}",
                    path.display()
                ))
            })?;
            toponav_rerun::save("toponav-ros2", path)
                .with_context(|| format!("--rerun {}", path.display()))?
        }
        RerunTarget::Connect(addr) => {
            use std::net::ToSocketAddrs;
            let sock = addr
                .to_socket_addrs()
                .ok()
                .and_then(|mut a| a.next())
                .ok_or_else(|| bad(format!("--rerun-connect: `{addr}` is not HOST:PORT")))?;
            match toponav_rerun::connect("toponav-ros2", sock)? {
                Some(r) => r,
                None => {
                    warn.warn("rerun_connect", || {
                        format!("--rerun-connect: no Rerun viewer listens at {addr}; running unrecorded")
                    });
                    return Ok(None);
                }
            }
        }
    };
    Ok(Some(record::NodeRecorder::new(rec, prims)))
}

/// Runs the node until SIGINT/SIGTERM, recording to `rerun` if asked.
pub fn run(
    p: &RosParams,
    cfg: &TopoNavConfig,
    shutdown: &Shutdown,
    rerun: &RerunTarget,
) -> Result<()> {
    let mut warn = Warnings::new("toponav-ros2 node", Duration::from_secs(2));
    #[cfg(not(feature = "rerun"))]
    if *rerun != RerunTarget::None {
        return Err(bad(
            "--rerun / --rerun-connect: this toponav-ros2 was built without Rerun; rebuild with `cargo build --release -p toponav-ros2 --features rerun`",
        ));
    }
    #[cfg(feature = "rerun")]
    let rec = recorder(rerun, cfg, &mut warn)?;
    let nav = build_navigator(p, cfg)?;
    if p.node.map_out.is_some() && nav.summary().topomap_json.is_none() {
        warn.warn("map_out", || {
            format!(
                "method `{}` keeps no topological map: --map-out writes nothing",
                p.node.method
            )
        });
    }
    let domain = p.domain_id()?;
    let interfaces = Interfaces::from_params(p)?;
    let ctx = participant::context(domain, &interfaces)?;
    let mut node = participant::node(&ctx, "toponav")?;
    let io = NodeIo::new(&mut node, p)?;
    let t = &p.topics;
    let image = if p.node.use_camera {
        format!(" {}", t.image)
    } else {
        String::new()
    };
    warn.info(&format!(
        "up: method {} (detector: {}), ROS domain {domain}, {}; in {} {} {}{image}, out {} {} {}",
        p.node.method,
        detector_line(&nav, p),
        interfaces.describe(),
        t.scan,
        t.odom,
        t.goal,
        t.cmd_vel,
        t.graph,
        t.subgoal,
    ));
    let mut lp = NodeLoop::new(p, nav, io, warn);
    #[cfg(feature = "rerun")]
    if let Some(r) = rec {
        lp.set_recorder(r);
    }
    while !shutdown.requested() {
        lp.step(Instant::now());
        std::thread::sleep(POLL);
    }
    lp.shutdown();
    Ok(())
}

fn detector_line(nav: &Navigator, p: &RosParams) -> String {
    match nav.detector_name() {
        Some(name) => format!("{name} on {}", p.topics.image),
        None if !p.node.use_camera => "none (node.use_camera = false)".into(),
        None => "none: this method reads the simulator's oracle in evaluation".into(),
    }
}
