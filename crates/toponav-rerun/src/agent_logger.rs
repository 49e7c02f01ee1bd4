//! [`AgentLogger`]: per control step, what the agent reports through
//! [`toponav_core::Agent::trace`] and [`toponav_core::Agent::summary`].

use crate::geom::p3;
use crate::map_view::{log_grid, log_map, log_meta, log_sub};
use crate::Result;
use rerun::{Color, RecordingStream};
use std::collections::BTreeMap;
use toponav_core::{Agent, AgentTrace};

/// The map is checked for changes every this many steps, the baselines'
/// grid redrawn every [`AgentLogger::slow_every`].
const MAP_EVERY_STEPS: u64 = 5;

/// Logs one agent's trace and map, step after step.
pub struct AgentLogger {
    /// Entity of the agent's odom frame (`world/odom`, `odom`).
    pub frame: String,
    /// Entity of the robot (its pose), under which the primitives go.
    pub robot: String,
    /// The sub-controller's primitives `[v m/s, w rad/s]` (empty: none).
    pub primitives: Vec<[f64; 2]>,
    /// Grids are logged every this many steps (they are large).
    pub slow_every: u64,
    terms: BTreeMap<String, f64>,
    meta_index: u64,
    map_sig: Option<(usize, usize, u64)>,
}

impl AgentLogger {
    /// A logger writing under `frame` and `robot` (entity paths).
    pub fn new(frame: &str, robot: &str, primitives: Vec<[f64; 2]>) -> Self {
        Self {
            frame: frame.into(),
            robot: robot.into(),
            primitives,
            slow_every: 10,
            terms: BTreeMap::new(),
            meta_index: 0,
            map_sig: None,
        }
    }

    /// Logs step `step` (the recording's time already set): the trace
    /// every step, the map every few steps when it changed and at the
    /// `last` step.
    pub fn log_step(
        &mut self,
        rec: &RecordingStream,
        agent: &dyn Agent,
        step: u64,
        last: bool,
    ) -> Result<()> {
        if let Some(t) = agent.trace() {
            self.trace(rec, &t, step)?;
        }
        if last || step.is_multiple_of(MAP_EVERY_STEPS) {
            self.map(rec, agent)?;
        }
        Ok(())
    }

    /// Reward increments (`reward/<term>`, summing to the agent's sums),
    /// a new meta decision, the sub decision, route, frontiers and grid.
    fn trace(&mut self, rec: &RecordingStream, t: &AgentTrace, step: u64) -> Result<()> {
        for (k, v) in &t.reward_terms {
            let before = self.terms.insert(k.clone(), *v).unwrap_or(0.0);
            let inc = v - before;
            if inc != 0.0 {
                rec.log(format!("reward/{k}"), &rerun::Scalars::single(inc))?;
            }
        }
        let f = &self.frame;
        if let Some(m) = &t.meta {
            if m.index != self.meta_index {
                self.meta_index = m.index;
                log_meta(rec, f, m)?;
            }
        }
        if let Some(s) = &t.sub {
            log_sub(rec, &self.robot, s, &self.primitives)?;
        }
        if !t.route.is_empty() {
            let route: Vec<[f32; 3]> = t.route.iter().map(|p| p3(*p, 0.04)).collect();
            rec.log(
                format!("{f}/route"),
                &rerun::LineStrips3D::new([route]).with_colors([Color::from_rgb(0, 220, 220)]),
            )?;
        }
        if !t.frontiers.is_empty() {
            rec.log(
                format!("{f}/frontiers"),
                &rerun::Points3D::new(t.frontiers.iter().map(|p| p3(*p, 0.05)))
                    .with_radii([0.15])
                    .with_colors([Color::from_rgb(255, 140, 0)]),
            )?;
        }
        if let Some(g) = &t.grid {
            if step.is_multiple_of(self.slow_every) && g.width > 0 && g.height > 0 {
                log_grid(rec, f, g)?;
            }
        }
        Ok(())
    }

    /// The topological map, when it changed.
    fn map(&mut self, rec: &RecordingStream, agent: &dyn Agent) -> Result<()> {
        let s = agent.summary();
        let Some(json) = &s.topomap_json else {
            return Ok(());
        };
        let last = s.subgoals.last();
        let subgoal_bits = last.map_or(0, |p| p.x.to_bits() ^ p.y.to_bits().rotate_left(1));
        let sig = (s.nodes.len(), s.edges.len(), subgoal_bits);
        if self.map_sig == Some(sig) {
            return Ok(());
        }
        self.map_sig = Some(sig);
        log_map(rec, &self.frame, json, last.copied())
    }
}
