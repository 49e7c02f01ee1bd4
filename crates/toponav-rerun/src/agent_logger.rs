//! [`AgentLogger`]: per control step, what the agent reports through
//! [`toponav_core::Agent::trace`] and [`toponav_core::Agent::summary`].

use crate::geom::p3;
use crate::map_view::{log_grid, log_map, log_meta, log_sub, log_summary_map, MapNode};
use crate::rerun::{self, Color, RecordingStream};
use crate::Result;
use std::collections::BTreeMap;
use toponav_core::{Agent, AgentTrace, Vec2};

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
    /// The map's nodes as last logged.
    nodes: Vec<MapNode>,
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
            nodes: Vec::new(),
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

    /// The landmark node nearest to `p` (odom frame) within `max_m`
    /// metres in the map as last logged: its id and distance.
    pub fn nearest_landmark(&self, p: Vec2, max_m: f64) -> Option<(u64, f64)> {
        self.nodes
            .iter()
            .filter(|(_, _, k)| k == "landmark")
            .map(|(id, q, _)| (*id, q.dist(p)))
            .filter(|(_, d)| *d <= max_m)
            .min_by(|a, b| a.1.total_cmp(&b.1))
    }

    /// The map (a topological map, else the summary's graph), when it
    /// changed.
    fn map(&mut self, rec: &RecordingStream, agent: &dyn Agent) -> Result<()> {
        let s = agent.summary();
        if s.topomap_json.is_none() && s.nodes.is_empty() {
            return Ok(());
        }
        let last = s.subgoals.last();
        let subgoal_bits = last.map_or(0, |p| p.x.to_bits() ^ p.y.to_bits().rotate_left(1));
        let sig = (s.nodes.len(), s.edges.len(), subgoal_bits);
        if self.map_sig == Some(sig) {
            return Ok(());
        }
        self.map_sig = Some(sig);
        self.nodes = match &s.topomap_json {
            Some(json) => log_map(rec, &self.frame, json, last.copied())?,
            None => log_summary_map(rec, &self.frame, &s)?,
        };
        Ok(())
    }
}
