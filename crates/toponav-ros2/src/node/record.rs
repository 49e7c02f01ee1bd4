//! `toponav-ros2 node --rerun FILE.rrd` / `--rerun-connect [ADDR]`: a
//! Rerun recording of the live node, on a `ros_time` timeline (the
//! newest scan's stamp, seconds) and `action` (the agent's actions).
//!
//! Entities (the node's odom frame is `odom`, metres, z up):
//! - `odom/robot` (odometry pose), `odom/robot/scan` (the scan the agent
//!   acted on, in the laser frame), `odom/goal`;
//! - `cmd_vel/v`, `cmd_vel/w` (each command, m/s and rad/s) and
//!   `log/events` (stops: stale data, goal reached, bad commands);
//! - what the agent knows and chooses, from `toponav-rerun`: `odom/map/*`,
//!   `odom/decision/*`, `odom/robot/primitives`, `reward/<term>`,
//!   `odom/grid`, `odom/route`.

use super::navigator::{Command, Navigator};
use anyhow::{Context, Result};
use toponav_rerun::geom::{p3, scan_points, transform};
use toponav_rerun::rerun::{self, Color, RecordingStream};
use toponav_rerun::AgentLogger;

/// Records what the node sees and decides.
pub struct NodeRecorder {
    rec: RecordingStream,
    agent: AgentLogger,
    actions: u64,
    /// The stop last logged (a stop lasts many ticks: logged once).
    stopped: Option<super::navigator::StopReason>,
}

impl NodeRecorder {
    /// Wraps an open stream; `primitives` are the sub-controller's.
    pub fn new(rec: RecordingStream, primitives: Vec<[f64; 2]>) -> Self {
        Self {
            rec,
            agent: AgentLogger::new("odom", "odom/robot", primitives),
            actions: 0,
            stopped: None,
        }
    }

    fn at(&self, nav: &Navigator) {
        self.rec.set_duration_secs("ros_time", nav.stamp());
        self.rec.set_time_sequence("action", self.actions as i64);
    }

    /// Logs one tick's command (actions and stops; waits are not logged).
    pub fn on_command(&mut self, nav: &Navigator, cmd: &Command) -> Result<()> {
        match cmd {
            Command::Drive(t) => {
                self.stopped = None;
                self.at(nav);
                let (scan, odom) = nav.latest();
                if let Some(o) = odom {
                    self.rec.log("odom/robot", &transform(o.pose))?;
                }
                if let Some(s) = scan {
                    self.rec.log(
                        "odom/robot/scan",
                        &rerun::Points3D::new(scan_points(s, 0.1))
                            .with_radii([0.03])
                            .with_colors([Color::from_rgb(255, 60, 200)]),
                    )?;
                }
                if let Some(g) = nav.goal() {
                    self.rec.log(
                        "odom/goal",
                        &rerun::Points3D::new([p3(g, 0.05)])
                            .with_radii([0.3])
                            .with_colors([Color::from_rgb(230, 30, 30)]),
                    )?;
                }
                self.rec.log("cmd_vel/v", &rerun::Scalars::single(t.v))?;
                self.rec.log("cmd_vel/w", &rerun::Scalars::single(t.w))?;
                self.agent
                    .log_step(&self.rec, nav.agent(), self.actions, false)
                    .context("Rerun recording")?;
                self.actions += 1;
            }
            Command::Stop(reason) => {
                if self.stopped == Some(*reason) {
                    return Ok(());
                }
                self.stopped = Some(*reason);
                self.at(nav);
                self.rec.log(
                    "log/events",
                    &rerun::TextLog::new(format!("stop: {reason:?}")).with_level("WARN"),
                )?;
            }
            Command::Wait => {}
        }
        Ok(())
    }

    /// Logs the final map and flushes.
    pub fn finish(mut self, nav: &Navigator) -> Result<()> {
        self.at(nav);
        self.agent
            .log_step(&self.rec, nav.agent(), self.actions, true)
            .context("Rerun recording")?;
        self.rec
            .flush_blocking()
            .context("Rerun recording: flushing")?;
        Ok(())
    }
}
