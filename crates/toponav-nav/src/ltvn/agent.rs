//! The `ltvn` agent: a sparse graph sampled from the traversal, refined
//! over the episodes of one world (failed edges removed, traversals added).

use crate::dwa::DwaConfig;
use crate::error::NavError;
use crate::experience::{
    connect_place, edge_time, graph_summary, localise, places_and_head, ExperienceConfig,
    PlaceDescriptor, PlaceGraph, PlaceNode, RouteEvent, RouteFollower, TemporalDistance,
};
use toponav_core::{Agent, AgentSummary, EpisodeStart, Experience, Observation, Pose2, Twist};

/// Failures (without a success in between) after which an edge is removed.
const MAX_FAILURES: u32 = 2;

/// Contract method name of this agent.
pub const LTVN_AGENT_NAME: &str = "ltvn";

/// Lifelong counters (kept across episodes).
#[derive(Debug, Clone, Copy, Default)]
struct Lifelong {
    episodes: u64,
    edges_removed: u64,
    edges_penalised: u64,
    edges_confirmed: u64,
    edges_added: u64,
    places_added: u64,
}

/// LTVN (Wiyatno et al. 2022) on our sensors (see the [module docs](super)).
#[derive(Debug)]
pub struct LtvnAgent {
    cfg: ExperienceConfig,
    speed_mps: f64,
    graph: PlaceGraph,
    /// The temporal-distance model given at construction (the learned
    /// network); `None`: a ridge head is fitted on each traversal.
    model: Option<std::sync::Arc<dyn TemporalDistance>>,
    /// The model in use (set with the traversal).
    head: Option<std::sync::Arc<dyn TemporalDistance>>,
    /// Failures per edge `(min, max)` since its last success.
    failures: std::collections::BTreeMap<(usize, usize), u32>,
    follow: RouteFollower,
    life: Lifelong,
}

/// A fixed pseudo-random order of `n` items (a multiplicative hash, so the
/// sample does not follow the traversal's order and needs no RNG state).
fn sample_order(n: usize) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..n).collect();
    idx.sort_by_key(|&i| {
        (i as u64)
            .wrapping_mul(0x9E37_79B9_7F4A_7C15)
            .rotate_left(17)
    });
    idx
}

impl LtvnAgent {
    /// An agent with `cfg`, driving with a DWA of `dwa`. It needs a prior
    /// traversal ([`Agent::set_experience`]) and keeps its graph across
    /// the episodes of one world.
    pub fn new(cfg: ExperienceConfig, dwa: DwaConfig) -> Result<Self, NavError> {
        Self::with_model(cfg, dwa, None)
    }

    /// [`LtvnAgent::new`] with a temporal-distance model trained offline
    /// (`None`: a ridge head fitted on the traversal).
    pub fn with_model(
        cfg: ExperienceConfig,
        dwa: DwaConfig,
        model: Option<std::sync::Arc<dyn TemporalDistance>>,
    ) -> Result<Self, NavError> {
        cfg.validate()?;
        Ok(Self {
            model,
            speed_mps: dwa.limits.v_max,
            follow: RouteFollower::new(&cfg, dwa)?,
            graph: PlaceGraph::new(),
            head: None,
            failures: std::collections::BTreeMap::new(),
            life: Lifelong::default(),
            cfg,
        })
    }

    /// The graph (map frame; weights in seconds).
    pub fn graph(&self) -> &PlaceGraph {
        &self.graph
    }

    /// Sparsifies the traversal: places in a fixed shuffled order join the
    /// graph when no place already in it is predicted within `sparsify_s`.
    fn sample_graph(
        places: &[PlaceNode],
        head: &dyn TemporalDistance,
        cfg: &ExperienceConfig,
    ) -> PlaceGraph {
        let mut g = PlaceGraph::new();
        for i in sample_order(places.len()) {
            if g.len() >= cfg.max_samples {
                break;
            }
            let p = &places[i];
            let close = g.nodes().iter().any(|n| {
                n.pose.position().dist(p.pose.position()) <= cfg.edge_candidate_m
                    && edge_time(head, n, p) < cfg.sparsify_s
            });
            if !close {
                g.add_node(p.clone());
            }
        }
        for i in 0..g.len() {
            connect_place(&mut g, head, cfg, i);
        }
        g
    }

    fn decide(&mut self, obs: &Observation, now: f64) {
        let Some(head) = self.head.as_deref() else {
            return;
        };
        let desc = PlaceDescriptor::new(&obs.scan, &obs.detections.items);
        let pose = self.follow.map_pose(obs);
        let Some((here, t)) = localise(&self.graph, head, &self.cfg, pose, &desc) else {
            return;
        };
        if let Some(from) = self
            .follow
            .last_place()
            .filter(|_| t > self.cfg.add_place_s)
        {
            // Nowhere the graph knows: the robot's place joins the graph,
            // linked to the place it came from by the time it took.
            let node = PlaceNode {
                pose,
                descriptor: desc,
                time_s: f64::NAN,
            };
            let n = self.graph.add_node(node);
            let dt = self.follow.since_last_place(now).max(0.0);
            self.graph.set_edge(from, n, dt);
            connect_place(&mut self.graph, head, &self.cfg, n);
            self.life.places_added += 1;
            let had_route = !self.follow.route().is_empty();
            self.follow.set_last_place(n, now);
            if had_route {
                self.follow.plan(&self.graph, n, now);
            }
            return;
        }
        let last = self.follow.last_place();
        let since = self.follow.since_last_place(now);
        if self.follow.localised(&self.graph, here, now) {
            // Confidently at a place the graph does not join to the one
            // the robot came from: the robot just drove that way, so the
            // traversal becomes an edge weighted by the time it took
            // (LTVN adds edges from its own successful traversals; a bad
            // one loses confidence and goes like any other).
            if let Some(a) = last.filter(|&a| {
                a != here && t <= self.cfg.sparsify_s && self.graph.edge(a, here).is_none()
            }) {
                self.graph.set_edge(a, here, since.max(0.0));
                self.life.edges_added += 1;
            }
        }
    }
}

impl Agent for LtvnAgent {
    fn name(&self) -> &str {
        LTVN_AGENT_NAME
    }

    fn needs_experience(&self) -> bool {
        true
    }

    fn lifelong(&self) -> bool {
        true
    }

    fn set_experience(&mut self, experience: &Experience) -> Result<(), toponav_core::AgentError> {
        self.follow.take_experience("ltvn", experience)?;
        let (places, head) =
            places_and_head(experience, &self.cfg, self.model.as_ref(), self.speed_mps);
        self.graph = Self::sample_graph(&places, head.as_ref(), &self.cfg);
        self.failures.clear();
        self.head = Some(head);
        self.life = Lifelong::default();
        Ok(())
    }

    fn set_initial_pose(&mut self, pose_in_map: Pose2) {
        self.follow.set_initial_pose(pose_in_map);
    }

    fn reset(&mut self, start: &EpisodeStart) {
        // The graph is kept: that is the lifelong part.
        // A bad control period keeps the last one.
        let _ = self.follow.reset(start);
        self.life.episodes += 1;
    }

    fn act(&mut self, obs: &Observation) -> Twist {
        let Some((now, due)) = self.follow.begin_step(obs) else {
            return Twist::ZERO;
        };
        if due {
            self.decide(obs, now);
        }
        let (cmd, event) = self.follow.step(&self.graph, obs, now);
        match event {
            Some(RouteEvent::Failed { from: Some(a), to }) => {
                // Less confidence in the edge: it costs `horizon_s` more;
                // after `MAX_FAILURES` failures without a success it goes.
                let key = (a.min(to), a.max(to));
                let n = self.failures.entry(key).or_insert(0);
                *n += 1;
                if *n >= MAX_FAILURES {
                    if self.graph.remove_edge(a, to) {
                        self.life.edges_removed += 1;
                    }
                    self.failures.remove(&key);
                } else if let Some(w) = self.graph.edge(a, to) {
                    self.graph.set_edge(a, to, w + self.cfg.horizon_s);
                    self.life.edges_penalised += 1;
                }
                self.follow.plan(&self.graph, a, now);
            }
            Some(RouteEvent::Reached {
                from: Some(a),
                to,
                elapsed_s,
            }) if a != to => {
                // A successful traversal of a route edge: the edge now
                // carries the time it really took.
                self.graph.set_edge(a, to, elapsed_s.max(0.0));
                self.failures.remove(&(a.min(to), a.max(to)));
                self.life.edges_confirmed += 1;
            }
            _ => {}
        }
        cmd
    }

    fn summary(&self) -> AgentSummary {
        graph_summary(
            &self.graph,
            self.follow.start_in_map(),
            &self.follow.subgoals,
            &[
                ("places", self.graph.len() as f64),
                ("edges", self.graph.edge_count() as f64),
                ("lifelong_episodes", self.life.episodes as f64),
                ("edges_removed", self.life.edges_removed as f64),
                ("edges_penalised", self.life.edges_penalised as f64),
                ("edges_confirmed", self.life.edges_confirmed as f64),
                ("edges_added", self.life.edges_added as f64),
                ("places_added", self.life.places_added as f64),
            ],
        )
    }
}

#[cfg(test)]
mod tests {
    use super::sample_order;

    #[test]
    fn the_sample_order_is_a_fixed_permutation() {
        let o = sample_order(50);
        let mut s = o.clone();
        s.sort_unstable();
        assert_eq!(s, (0..50).collect::<Vec<_>>());
        assert_ne!(o, s);
        assert_eq!(o, sample_order(50));
    }
}
