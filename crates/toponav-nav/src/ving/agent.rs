//! The `ving` agent: reachability-weighted graph from the traversal,
//! pruned, Dijkstra, waypoint following; failed edges are removed.

use crate::dwa::DwaConfig;
use crate::error::NavError;
use crate::experience::{
    connect_place, graph_summary, localise, places_and_head, ExperienceConfig, PlaceDescriptor,
    PlaceGraph, RouteEvent, RouteFollower, TemporalDistance,
};
use std::sync::Arc;
use toponav_core::{Agent, AgentSummary, EpisodeStart, Experience, Observation, Pose2, Twist};

/// Contract method name of this agent.
pub const VING_AGENT_NAME: &str = "ving";

/// ViNG (Shah et al. 2021) on our sensors (see the [module docs](super)).
#[derive(Debug)]
pub struct VingAgent {
    cfg: ExperienceConfig,
    speed_mps: f64,
    /// The graph as built from the traversal.
    base: PlaceGraph,
    /// This episode's copy (failed edges removed).
    graph: PlaceGraph,
    /// The temporal-distance model given at construction (the learned
    /// network); `None`: a ridge head is fitted on each traversal.
    model: Option<Arc<dyn TemporalDistance>>,
    /// The model in use (set with the traversal).
    head: Option<Arc<dyn TemporalDistance>>,
    follow: RouteFollower,
    failed_edges: u64,
    replans: u64,
}

impl VingAgent {
    /// An agent with `cfg`, driving with a DWA of `dwa`. It needs a prior
    /// traversal ([`Agent::set_experience`]) before its first episode.
    pub fn new(cfg: ExperienceConfig, dwa: DwaConfig) -> Result<Self, NavError> {
        Self::with_model(cfg, dwa, None)
    }

    /// [`VingAgent::new`] with a temporal-distance model trained offline
    /// (`None`: a ridge head fitted on the traversal).
    pub fn with_model(
        cfg: ExperienceConfig,
        dwa: DwaConfig,
        model: Option<Arc<dyn TemporalDistance>>,
    ) -> Result<Self, NavError> {
        cfg.validate()?;
        Ok(Self {
            model,
            speed_mps: dwa.limits.v_max,
            follow: RouteFollower::new(&cfg, dwa)?,
            base: PlaceGraph::new(),
            graph: PlaceGraph::new(),
            head: None,
            failed_edges: 0,
            replans: 0,
            cfg,
        })
    }

    /// The temporal-distance model in use (after the traversal is given).
    pub fn head(&self) -> Option<&dyn TemporalDistance> {
        self.head.as_deref()
    }

    /// The graph of this episode (map frame; weights in seconds).
    pub fn graph(&self) -> &PlaceGraph {
        &self.graph
    }

    fn decide(&mut self, obs: &Observation, now: f64) {
        let Some(head) = self.head.as_deref() else {
            return;
        };
        let desc = PlaceDescriptor::new(&obs.scan, &obs.detections.items);
        let pose = self.follow.map_pose(obs);
        let Some((here, _)) = localise(&self.graph, head, &self.cfg, pose, &desc) else {
            return;
        };
        if self.follow.localised(&self.graph, here, now) {
            self.replans += 1;
        }
    }
}

impl Agent for VingAgent {
    fn name(&self) -> &str {
        VING_AGENT_NAME
    }

    fn needs_experience(&self) -> bool {
        true
    }

    fn set_experience(&mut self, experience: &Experience) -> Result<(), toponav_core::AgentError> {
        self.follow.take_experience("ving", experience)?;
        let (places, head) =
            places_and_head(experience, &self.cfg, self.model.as_ref(), self.speed_mps);
        let mut g = PlaceGraph::new();
        for p in places {
            g.add_node(p);
        }
        for i in 0..g.len() {
            connect_place(&mut g, head.as_ref(), &self.cfg, i);
        }
        self.base = g;
        self.graph = self.base.clone();
        self.head = Some(head);
        Ok(())
    }

    fn set_initial_pose(&mut self, pose_in_map: Pose2) {
        self.follow.set_initial_pose(pose_in_map);
    }

    fn reset(&mut self, start: &EpisodeStart) {
        self.graph = self.base.clone();
        // A bad control period keeps the last one.
        let _ = self.follow.reset(start);
        self.failed_edges = 0;
        self.replans = 0;
    }

    fn act(&mut self, obs: &Observation) -> Twist {
        let Some((now, due)) = self.follow.begin_step(obs) else {
            return Twist::ZERO;
        };
        if due {
            self.decide(obs, now);
        }
        let (cmd, event) = self.follow.step(&self.graph, obs, now);
        if let Some(RouteEvent::Failed { from: Some(a), to }) = event {
            // ViNG removes an edge it failed to traverse and re-plans.
            if self.graph.remove_edge(a, to) {
                self.failed_edges += 1;
            }
            self.follow.plan(&self.graph, a, now);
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
                ("failed_edges", self.failed_edges as f64),
                ("replans", self.replans as f64),
                (
                    "head_rmse_s",
                    self.head.as_ref().map_or(f64::NAN, |h| h.rmse_s()),
                ),
            ],
        )
    }
}
