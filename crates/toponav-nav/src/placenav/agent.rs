//! The `placenav` agent: route graph from the teach traversal, Bayesian
//! place filter, the next place on the route as subgoal.

use super::filter::PlaceFilter;
use crate::dwa::DwaConfig;
use crate::error::NavError;
use crate::experience::{
    graph_summary, places_with_keyframes, ExperienceConfig, PlaceDescriptor, PlaceEncoder,
    PlaceGraph, RouteEvent, RouteFollower,
};
use std::sync::Arc;
use toponav_core::{
    Agent, AgentSummary, EpisodeStart, Experience, Observation, Pose2, Twist, Vec2,
};

/// Contract method name of this agent.
pub const PLACENAV_AGENT_NAME: &str = "placenav";

/// PlaceNav (Suomela et al. 2024) on our sensors (see the [module docs](super)).
#[derive(Debug)]
pub struct PlaceNavAgent {
    cfg: ExperienceConfig,
    graph: PlaceGraph,
    /// Edges given up in this episode (restored at reset).
    removed: Vec<(usize, usize, f64)>,
    filter: Option<PlaceFilter>,
    follow: RouteFollower,
    started: bool,
    /// Map-frame position at the last filter update, metres (odometry
    /// displacements are taken from it).
    last_position: Vec2,
    relocalisations: u64,
    failed_edges: u64,
    /// The learned place descriptor (PlaceNav's place-recognition network);
    /// `None`: the ring key and landmark features alone.
    encoder: Option<Arc<dyn PlaceEncoder>>,
}

impl PlaceNavAgent {
    /// An agent with `cfg`, driving with a DWA of `dwa`. It needs a prior
    /// traversal ([`Agent::set_experience`]) before its first episode.
    pub fn new(cfg: ExperienceConfig, dwa: DwaConfig) -> Result<Self, NavError> {
        cfg.validate()?;
        Ok(Self {
            follow: RouteFollower::new(&cfg, dwa)?,
            graph: PlaceGraph::new(),
            removed: Vec::new(),
            filter: None,
            started: false,
            last_position: Vec2::new(0.0, 0.0),
            relocalisations: 0,
            failed_edges: 0,
            encoder: None,
            cfg,
        })
    }

    /// [`PlaceNavAgent::new`] recognising places with `encoder`'s codes of
    /// the camera frames as well (`None`: as [`PlaceNavAgent::new`]).
    pub fn with_encoder(
        cfg: ExperienceConfig,
        dwa: DwaConfig,
        encoder: Option<Arc<dyn PlaceEncoder>>,
    ) -> Result<Self, NavError> {
        let mut agent = Self::new(cfg, dwa)?;
        agent.encoder = encoder;
        Ok(agent)
    }

    /// The route graph (map frame).
    pub fn graph(&self) -> &PlaceGraph {
        &self.graph
    }

    /// Builds the route graph of a traversal: its places in order joined by
    /// edges (metres), plus revisit edges between places recorded close to
    /// each other that look alike. With an `encoder`, each place also
    /// carries the code of its keyframe's camera frame.
    pub fn build_graph(
        exp: &Experience,
        cfg: &ExperienceConfig,
        encoder: Option<&dyn PlaceEncoder>,
    ) -> PlaceGraph {
        let mut g = PlaceGraph::new();
        for (mut p, k) in places_with_keyframes(exp, cfg.node_spacing_m) {
            if let (Some(enc), Some(im)) = (encoder, exp.keyframes[k].image.as_ref()) {
                p.descriptor.code = enc.encode(im);
            }
            g.add_node(p);
        }
        let nodes = g.nodes().to_vec();
        for i in 1..nodes.len() {
            let d = nodes[i - 1].pose.position().dist(nodes[i].pose.position());
            g.set_edge(i - 1, i, d);
        }
        for i in 0..nodes.len() {
            for j in i + 2..nodes.len() {
                let d = nodes[i].pose.position().dist(nodes[j].pose.position());
                if d <= cfg.revisit_m
                    && nodes[i].descriptor.distance(&nodes[j].descriptor) <= cfg.revisit_appearance
                {
                    g.set_edge(i, j, d);
                }
            }
        }
        g
    }

    /// The places the filter follows: the last place reached, then the
    /// route's places.
    fn route_places(follow: &RouteFollower) -> Vec<usize> {
        follow
            .last_place()
            .into_iter()
            .chain(follow.route().iter().copied())
            .collect()
    }

    fn decide(&mut self, obs: &Observation, now: f64) {
        let Some(filter) = self.filter.as_mut() else {
            return;
        };
        let mut desc = PlaceDescriptor::new(&obs.scan, &obs.detections.items);
        if let (Some(enc), Some(im)) = (self.encoder.as_ref(), obs.image.as_ref()) {
            desc.code = enc.encode(im);
        }
        let p = self.follow.map_pose(obs).position();
        let here = if self.started {
            let moved = p - self.last_position;
            filter.set_route(&self.graph, &Self::route_places(&self.follow));
            filter.update(&self.graph, &desc, moved);
            filter.best()
        } else {
            self.started = true;
            filter.initial_place(&self.graph, p, self.cfg.initial_sigma_m, &desc)
        };
        self.last_position = p;
        let Some(here) = here else { return };
        if self.follow.localised(&self.graph, here, now) {
            self.relocalisations += 1;
        }
        filter.set_route(&self.graph, &Self::route_places(&self.follow));
    }
}

impl Agent for PlaceNavAgent {
    fn name(&self) -> &str {
        PLACENAV_AGENT_NAME
    }

    fn needs_experience(&self) -> bool {
        true
    }

    fn set_experience(&mut self, experience: &Experience) -> Result<(), toponav_core::AgentError> {
        self.follow.take_experience("placenav", experience)?;
        self.graph = Self::build_graph(experience, &self.cfg, self.encoder.as_deref());
        self.removed.clear();
        self.filter = None;
        Ok(())
    }

    fn set_initial_pose(&mut self, pose_in_map: Pose2) {
        self.follow.set_initial_pose(pose_in_map);
    }

    fn reset(&mut self, start: &EpisodeStart) {
        for (a, b, w) in self.removed.drain(..) {
            self.graph.set_edge(a, b, w);
        }
        self.filter = (!self.graph.is_empty())
            .then(|| PlaceFilter::new(self.cfg.filter_temperature, self.cfg.motion_sigma_m));
        // A bad control period keeps the last one.
        let _ = self.follow.reset(start);
        self.started = false;
        self.relocalisations = 0;
        self.failed_edges = 0;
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
            // PlaceNav has no map repair; the edge is avoided for the rest
            // of this episode only, and the route re-planned.
            if let Some(w) = self.graph.edge(a, to) {
                self.graph.remove_edge(a, to);
                self.removed.push((a, to, w));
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
                ("relocalisations", self.relocalisations as f64),
                ("failed_edges", self.failed_edges as f64),
            ],
        )
    }
}
