//! `toponav-ros2`: the TopoNav navigation node and the simulator, on ROS 2.
//!
//! Exit status: 0 ok, 2 bad input (the message names the file or field),
//! 1 internal error.

use anyhow::Result;
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;
use toponav_eval::TopoNavConfig;
use toponav_ros2::error::{bad, code_for, message};
use toponav_ros2::params::RosParams;
use toponav_ros2::shutdown::Shutdown;

/// TopoNav on ROS 2 (pure-Rust DDS; no ROS installation needed).
///
/// Run the simulator and the node in two terminals:
///
///   toponav-ros2 sim --scenario open --seed 1000000
///
///   toponav-ros2 node --method toponav
///
/// By default all DDS traffic stays on this machine (unicast to 127.0.0.1,
/// no multicast): set `[dds] loopback_only = false` in a --params file to
/// reach other machines. The ROS domain is --domain-id, else ROS_DOMAIN_ID,
/// else 0. Messages use the ROS 2 Jazzy layouts.
///
/// Exit status: 0 ok, 2 bad input (the message names the file or field),
/// 1 internal error.
#[derive(Parser)]
#[command(name = "toponav-ros2", version, about, verbatim_doc_comment)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// The navigation node: /scan, /odom, /goal_pose (+ /camera/image_raw) in;
    /// /cmd_vel, /toponav/graph, /toponav/subgoal out.
    Node(NodeArgs),
    /// The simulator as a ROS 2 robot: /scan, /odom, /clock, /tf, /tf_static,
    /// /goal_pose (+ /camera/image_raw) out; /cmd_vel in.
    Sim(SimArgs),
}

/// Flags both subcommands share.
#[derive(Args, Debug)]
struct Common {
    /// Parameter file (TOML: [dds], [topics], [frames], [node], [sim]);
    /// unknown keys are rejected. Flags override it.
    #[arg(long)]
    params: Option<PathBuf>,
    /// TopoNav configuration (the TOML of `toponav run --config`): robot
    /// limits, agents, detector weights.
    #[arg(long)]
    config: Option<PathBuf>,
    /// ROS domain id (0..=232); default: ROS_DOMAIN_ID, else 0.
    #[arg(long)]
    domain_id: Option<u16>,
    /// Print the resolved parameters as TOML and exit.
    #[arg(long)]
    print_params: bool,
}

#[derive(Args, Debug)]
struct NodeArgs {
    #[command(flatten)]
    common: Common,
    /// Method: toponav (learned h-DQN, default), toponav-heuristic, dwa, or
    /// any other name of `toponav eval --methods`.
    #[arg(long)]
    method: Option<String>,
    /// Start from this topological map (topomap.json, in this odom frame).
    #[arg(long)]
    map_in: Option<PathBuf>,
    /// Save the topological map here (atomically: periodically, when a goal
    /// is reached and on shutdown).
    #[arg(long)]
    map_out: Option<PathBuf>,
    /// Zero velocity when /scan or /odom is older than this, seconds.
    #[arg(long)]
    stale_timeout: Option<f64>,
    /// Do not subscribe to images (no detections).
    #[arg(long)]
    no_camera: bool,
    /// Seed of the agent's randomness.
    #[arg(long)]
    seed: Option<u64>,
    /// Record the node into a Rerun file (`rerun FILE.rrd` opens it): the
    /// scans and odometry it acted on, its commands, stops, the agent's
    /// map and decisions, on a `ros_time` timeline. Needs a build with
    /// `--features rerun`.
    #[arg(long, value_name = "FILE.rrd")]
    rerun: Option<PathBuf>,
    /// Stream that recording to a running Rerun viewer instead (HOST:PORT,
    /// default 127.0.0.1:9876; nobody listening: a warning).
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = "127.0.0.1:9876", conflicts_with = "rerun")]
    rerun_connect: Option<String>,
}

#[derive(Args, Debug)]
struct SimArgs {
    #[command(flatten)]
    common: Common,
    /// Built-in scenario: open, features or terrain.
    #[arg(long)]
    scenario: Option<String>,
    /// World seed (the world of `toponav run --seed`).
    #[arg(long)]
    seed: Option<u64>,
    /// Start/goal pair of the world.
    #[arg(long)]
    pair: Option<usize>,
    /// Simulated seconds per wall-clock second (1 = real time).
    #[arg(long)]
    speed: Option<f64>,
    /// Arena edge, metres.
    #[arg(long)]
    size: Option<f64>,
    /// Render and publish camera images.
    #[arg(long)]
    camera: bool,
    /// Do not publish the episode's goal.
    #[arg(long)]
    no_goal: bool,
    /// Exit when the episode ends.
    #[arg(long)]
    exit_on_done: bool,
}

fn load(c: &Common) -> Result<(RosParams, TopoNavConfig)> {
    let mut p = RosParams::load_or_default(c.params.as_deref())?;
    if c.domain_id.is_some() {
        p.dds.domain_id = c.domain_id;
    }
    let cfg = match &c.config {
        Some(f) => TopoNavConfig::load(f)?,
        None => TopoNavConfig::default(),
    };
    Ok((p, cfg))
}

fn node(a: NodeArgs) -> Result<()> {
    let (mut p, cfg) = load(&a.common)?;
    let n = &mut p.node;
    if let Some(m) = a.method {
        n.method = m;
    }
    if a.map_in.is_some() {
        n.map_in = a.map_in;
    }
    if a.map_out.is_some() {
        n.map_out = a.map_out;
    }
    if let Some(t) = a.stale_timeout {
        n.stale_timeout_s = t;
    }
    if a.no_camera {
        n.use_camera = false;
    }
    if let Some(s) = a.seed {
        n.seed = s;
    }
    p.validate()?;
    if a.common.print_params {
        println!("{}", toml::to_string_pretty(&p)?);
        return Ok(());
    }
    let rerun = match (a.rerun, a.rerun_connect) {
        (Some(f), _) => toponav_ros2::node::RerunTarget::File(f),
        (None, Some(addr)) => toponav_ros2::node::RerunTarget::Connect(addr),
        (None, None) => toponav_ros2::node::RerunTarget::None,
    };
    let shutdown = Shutdown::install()?;
    toponav_ros2::node::run(&p, &cfg, &shutdown, &rerun)
}

fn sim(a: SimArgs) -> Result<()> {
    let (mut p, mut cfg) = load(&a.common)?;
    let s = &mut p.sim;
    if let Some(v) = a.scenario {
        s.scenario = v;
    }
    if let Some(v) = a.seed {
        s.seed = v;
    }
    if let Some(v) = a.pair {
        s.pair = v;
    }
    if let Some(v) = a.speed {
        s.speed = v;
    }
    s.camera |= a.camera;
    s.publish_goal &= !a.no_goal;
    s.exit_on_done |= a.exit_on_done;
    if let Some(size) = a.size {
        if !(size.is_finite() && (5.0..=1000.0).contains(&size)) {
            return Err(bad(format!(
                "--size: must be between 5 and 1000 metres, got {size}"
            )));
        }
        cfg.sim.scenario.size = size;
    }
    p.validate()?;
    if a.common.print_params {
        println!("{}", toml::to_string_pretty(&p)?);
        return Ok(());
    }
    let shutdown = Shutdown::install()?;
    toponav_ros2::sim::run(&p, &cfg, &shutdown)
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Node(a) => node(a),
        Command::Sim(a) => sim(a),
    };
    if let Err(e) = result {
        eprintln!("error: {}", message(&e));
        std::process::exit(code_for(&e));
    }
}
