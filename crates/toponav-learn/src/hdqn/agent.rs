//! [`HdqnAgent`]: the learned TopoNav agent. Algorithm 2's map building is
//! the heuristic agent's; the meta-controller replaces Algorithm 1 as the
//! subgoal selector and the sub-controller replaces the DWA as the driver
//! (the DWA stays on as a safety shield).
//!
//! Per control step (`act`): the map and the reward terms are updated as
//! in the heuristic agent (explored area, visits, every detection through
//! `IsNewNode`, the `RewardShaper` terms, contact inferred from the scan);
//! the step's shaped reward is added to the running option; a subgoal
//! reached ends the option. Every `decision_period_s` (or at once when the
//! option ended) the agent decides: it closes the pending sub-controller
//! transition, ends the option when its subgoal was reached, it timed out
//! or it made no progress (`toponav.stuck_timeout_s`), lets the
//! meta-controller pick the next subgoal among the candidates (storing the
//! finished option as an SMDP transition), and lets the sub-controller pick
//! a primitive among those the shield allows; the primitive is held until
//! the next decision. In training mode both learners store transitions and
//! update (the sub-controller by its `train_every` cadence, the
//! meta-controller `meta_replay_ratio` times per new option).
//!
//! Time is counted in decisions: an option of `k` decisions is one
//! meta-controller transition with discount exponent `k`, its reward the
//! per-decision sums of the task reward ([`super::task_reward`])
//! discounted within the option (`OptionRun` with `gamma_within = meta.gamma`, the exact SMDP
//! return).
//!
//! Episode ends: the agent is not told that the episode ended. When its
//! odometry puts it well within `goal_radius` of the goal (within
//! [`super::step::ODOM_GOAL_FRACTION`] of it; the environment checks the
//! full radius with the ground-truth pose), it closes its option as
//! terminal at once and stops. Otherwise [`HdqnAgent::end_episode`] (for a training
//! loop that knows the outcome and has the final observation) or the next
//! `reset` closes it: terminal when the goal was reached (told, or
//! predicted from the last odometry pose and command over one control
//! period), else a bootstrapped time-out whose next state is the last
//! observation seen.
//!
//! This file holds the agent, its constructor, accessors and `Agent` impl;
//! `episode.rs` holds the per-episode state, `step.rs`, `options.rs` and
//! `episode_end.rs` the control step.

use super::config::HdqnConfig;
use super::episode::Episode;
use super::external::{Level, SharedPolicy};
use super::features::{meta_global_dim, meta_slot_dim, sub_state_dim, Category, N_CATEGORIES};
use super::meta_state::Projection;
use super::rules::{Driver, DwaDriver};
use super::shield::Shield;
use super::slotq::SlotQ;
use super::stats::{Counters, HdqnStats};
use crate::error::LearnError;
use crate::rl::{DqnLearner, GoalEpsilon};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use toponav_core::{Agent, AgentSummary, EpisodeStart, Observation, Twist, Vec2};
use toponav_map::TopoMap;
use toponav_nav::reward::RewardShaper;
use toponav_nav::{DwaConfig, TopoNavAgentConfig};

/// Reused buffers.
#[derive(Debug, Clone, Default)]
pub(super) struct Scratch {
    pub obstacles: Vec<Vec2>,
    pub sectors: Vec<f32>,
    pub meta_sectors: Vec<f32>,
    pub sub_state: Vec<f32>,
    pub sub_next: Vec<f32>,
    pub meta_state: Vec<f32>,
}

/// The learned TopoNav agent (h-DQN, Kulkarni et al. 2016); see the
/// module documentation.
#[derive(Clone)]
pub struct HdqnAgent {
    pub(super) name: String,
    pub(super) cfg: HdqnConfig,
    pub(super) nav: TopoNavAgentConfig,
    pub(super) dwa: DwaConfig,
    pub(super) seed: u64,
    pub(super) meta: SlotQ,
    pub(super) sub: DqnLearner,
    pub(super) goal_eps: GoalEpsilon,
    pub(super) learn_rng: ChaCha8Rng,
    pub(super) explore_rng: ChaCha8Rng,
    pub(super) proj: Projection,
    pub(super) shield: Shield,
    pub(super) training: bool,
    pub(super) counters: Counters,
    pub(super) prior: Option<TopoMap>,
    pub(super) ep: Episode,
    pub(super) scratch: Scratch,
    /// A caller's policy replacing one level ([`super::external`]).
    pub(super) external: Option<(Level, SharedPolicy)>,
    /// The DWA driver (with `driver = dwa`).
    pub(super) dwa_driver: Option<DwaDriver>,
    /// In probe mode ([`super::probe`]): what probe mode restores when it
    /// ends. `None`: not probing.
    pub(super) probe: Option<Box<super::probe::ProbeSaved>>,
    /// The decision trace while tracing is on ([`super::tracing`]).
    pub(super) trace: Option<Box<toponav_core::AgentTrace>>,
}

/// SplitMix64 finaliser, to derive independent seeds.
pub(super) fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

fn cfg_err(field: &str, message: impl Into<String>) -> LearnError {
    LearnError::Config {
        field: field.into(),
        message: message.into(),
    }
}

impl HdqnAgent {
    /// A learned TopoNav agent reporting under `name`, with both networks
    /// initialised from `seed`. `toponav` gives the map, Algorithm 1/2 and
    /// reward settings (as for the heuristic agent), `dwa` the robot limits
    /// and the shield's rollout. Starts in evaluation mode (greedy, no
    /// learning); see [`HdqnAgent::set_training`].
    pub fn new(
        name: &str,
        cfg: HdqnConfig,
        toponav: TopoNavAgentConfig,
        dwa: DwaConfig,
        seed: u64,
    ) -> Result<Self, LearnError> {
        cfg.validate()?;
        toponav.validate().map_err(|m| cfg_err("toponav", m))?;
        dwa.validate().map_err(|e| cfg_err("dwa", e.to_string()))?;
        cfg.check_primitives(dwa.limits.v_min(), dwa.limits.v_max, dwa.limits.w_max)?;
        let map =
            TopoMap::new(toponav.map.clone()).map_err(|e| cfg_err("toponav.map", e.to_string()))?;
        let mut learn_rng = ChaCha8Rng::seed_from_u64(seed);
        let rename = |lvl: &str, e: LearnError| match e {
            LearnError::Config { field, message } => cfg_err(
                &format!("hdqn.{lvl}.{}", field.trim_start_matches("dqn.")),
                message,
            ),
            e => e,
        };
        let meta = SlotQ::new(
            cfg.meta.clone(),
            meta_global_dim(&cfg),
            meta_slot_dim(&cfg),
            cfg.max_candidates,
            &mut learn_rng,
        )
        .map_err(|e| rename("meta", e))?;
        let sub = DqnLearner::new(
            cfg.sub.clone(),
            sub_state_dim(&cfg),
            cfg.primitives.len(),
            &mut learn_rng,
        )
        .map_err(|e| rename("sub", e))?;
        let proj = Projection::new(
            toponav.map.feature_len,
            cfg.feature_dims,
            cfg.projection_seed,
        );
        Ok(Self {
            name: name.to_string(),
            goal_eps: cfg.sub_epsilon.build(N_CATEGORIES),
            explore_rng: ChaCha8Rng::seed_from_u64(mix(seed)),
            learn_rng,
            proj,
            shield: Shield::new(dwa.clone()),
            training: false,
            counters: Counters::default(),
            prior: None,
            ep: Episode::new(map, RewardShaper::new(toponav.reward.clone())),
            scratch: Scratch::default(),
            external: None,
            probe: None,
            trace: None,
            dwa_driver: (cfg.driver == Driver::Dwa)
                .then(|| DwaDriver::new(&dwa))
                .flatten(),
            meta,
            sub,
            cfg,
            nav: toponav,
            dwa,
            seed,
        })
    }

    /// Training mode: epsilon-greedy at both levels, transitions stored,
    /// updates made inside `act`. Off (the default): greedy, no learning,
    /// no replay growth. Switching modes ends the current episode for the
    /// learner ([`HdqnAgent::end_episode`] with the outcome predicted), so
    /// its pending option is stored under the mode it was collected in:
    /// switch between episodes.
    pub fn set_training(&mut self, on: bool) {
        if on != self.training {
            self.end_episode(None, None);
        }
        self.training = on;
    }

    /// Whether training mode is on.
    pub fn training(&self) -> bool {
        self.training
    }

    /// The settings.
    pub fn config(&self) -> &HdqnConfig {
        &self.cfg
    }

    /// The meta-controller (shared-scorer network; replay and counters
    /// in its `learner`).
    pub fn meta_learner(&self) -> &SlotQ {
        &self.meta
    }

    /// The sub-controller's learner.
    pub fn sub_learner(&self) -> &DqnLearner {
        &self.sub
    }

    /// Length of the meta-controller's state vector.
    pub fn meta_state_dim(&self) -> usize {
        self.meta.state_dim()
    }

    /// Length of the sub-controller's state vector.
    pub fn sub_state_dim(&self) -> usize {
        self.sub.state_dim
    }

    /// Parameters of the (online) meta- and sub-controller networks.
    pub fn param_counts(&self) -> (usize, usize) {
        (self.meta.param_count(), self.sub.net.mlp.param_count())
    }

    /// The topological map of the current episode (odom frame).
    pub fn map(&self) -> &TopoMap {
        &self.ep.map
    }

    /// The meta-controller state computed at the last subgoal choice.
    pub fn last_meta_state(&self) -> Option<&[f32]> {
        (!self.scratch.meta_state.is_empty()).then_some(self.scratch.meta_state.as_slice())
    }

    /// The sub-controller state computed at the last decision.
    pub fn last_sub_state(&self) -> Option<&[f32]> {
        (!self.scratch.sub_state.is_empty()).then_some(self.scratch.sub_state.as_slice())
    }

    /// The current subgoal's category and odom-frame anchor, if an option
    /// is active.
    pub fn current_subgoal(&self) -> Option<(Category, Vec2)> {
        self.ep
            .option
            .as_ref()
            .map(|o| (o.target.category, o.target.anchor))
    }

    /// The sub-controller's training epsilon for an option of `category`:
    /// the per-category adaptive tracker (hierarchical), the same tracker
    /// over whole episodes (flat, `flat_adaptive_epsilon`), or the fixed
    /// schedule `sub.epsilon` (flat, otherwise).
    pub(super) fn sub_exploration(&self, category: Category) -> f32 {
        if self.cfg.hierarchy {
            self.goal_eps.epsilon(category.index())
        } else if self.cfg.flat_adaptive_epsilon {
            self.goal_eps.epsilon(Category::Goal.index())
        } else {
            self.sub.epsilon()
        }
    }

    /// Counters and learning state.
    pub fn stats(&self) -> HdqnStats {
        let c = &self.counters;
        let eps = |cat: Category| self.goal_eps.epsilon(cat.index());
        let sub_epsilon = if self.cfg.hierarchy {
            Category::ALL.iter().map(|&k| eps(k)).sum::<f32>() / N_CATEGORIES as f32
        } else {
            self.sub_exploration(Category::Goal)
        };
        HdqnStats {
            training: self.training,
            episodes: c.episodes,
            env_steps: c.env_steps,
            decisions: c.decisions,
            options: c.options_started.iter().sum(),
            meta_transitions: self.meta.learner.env_steps,
            sub_transitions: self.sub.env_steps,
            meta_updates: self.meta.updates(),
            sub_updates: self.sub.updates(),
            meta_replay: self.meta.learner.replay.len(),
            sub_replay: self.sub.replay.len(),
            meta_epsilon: self.meta.epsilon(),
            sub_epsilon,
            last_meta_loss: c.meta_loss.last,
            mean_meta_loss: c.meta_loss.mean,
            last_sub_loss: c.sub_loss.last,
            mean_sub_loss: c.sub_loss.mean,
            categories: c.categories(eps),
            shield_masked_decisions: c.shield_masked_decisions,
            shield_all_masked: c.shield_all_masked,
            collisions: c.collisions,
            hindsight_transitions: c.hindsight_transitions,
            last_task_reward: c.last_task_reward,
        }
    }
}

impl Agent for HdqnAgent {
    fn name(&self) -> &str {
        &self.name
    }

    fn reset(&mut self, start: &EpisodeStart) {
        self.end_episode(None, None);
        self.begin_episode(start);
    }

    fn act(&mut self, obs: &Observation) -> Twist {
        self.step(obs)
    }

    /// Every variant that keeps a map (`toponav-no-map` does not use one).
    fn accepts_prior_map(&self) -> bool {
        self.cfg.use_map
    }

    fn set_prior_map(&mut self, topomap_json: &str) -> Result<(), toponav_core::AgentError> {
        let m = TopoMap::from_json(topomap_json, "prior map").map_err(|e| {
            toponav_core::AgentError::BadPriorMap {
                message: e.to_string(),
            }
        })?;
        if m.config().feature_len != self.nav.map.feature_len {
            return Err(toponav_core::AgentError::PriorMapFeatureLen {
                found: m.config().feature_len,
                expected: self.nav.map.feature_len,
            });
        }
        self.prior = Some(m);
        Ok(())
    }

    fn set_tracing(&mut self, on: bool) {
        self.trace = on.then(Default::default);
    }

    fn trace(&self) -> Option<toponav_core::AgentTrace> {
        self.current_trace()
    }

    fn summary(&self) -> AgentSummary {
        let s = self.ep.shaper.sums();
        let map = &self.ep.map;
        let ep = &self.ep;
        AgentSummary {
            reward_terms: s.named(),
            topomap_json: Some(map.to_json()),
            nodes: map
                .nodes()
                .map(|n| (n.position, n.kind.as_str().to_string()))
                .collect(),
            edges: map
                .edges()
                .filter_map(|e| Some((map.node(e.a)?.position, map.node(e.b)?.position)))
                .collect(),
            subgoals: ep.subgoals.clone(),
            counters: vec![
                ("map_nodes".into(), map.len() as f64),
                ("options".into(), ep.options as f64),
                ("options_reached".into(), ep.options_reached as f64),
                ("decisions".into(), ep.decisions as f64),
                ("generated_subgoals".into(), ep.generated as f64),
                ("landmark_subgoals".into(), ep.landmark_subgoals as f64),
                ("shield_masked_decisions".into(), ep.shield_masked as f64),
                ("training".into(), self.training as u8 as f64),
                ("meta_updates".into(), self.meta.updates() as f64),
                ("sub_updates".into(), self.sub.updates() as f64),
            ],
        }
    }
}
