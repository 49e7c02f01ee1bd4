//! Settings of the learned TopoNav agent ([`super::HdqnAgent`]).
//!
//! The paper fixes the optimiser (Adam, learning rate 1e-4), the batch size
//! (128) and "separate replay buffers and target networks for each level"
//! (Sec. III-B, IV "Implementation Details"); every other value here is ours
//! and documented as such.

use super::rules::{Driver, MetaRule};
pub use super::sub_config::{IntrinsicConfig, SubEpsilonConfig};
use super::task_reward::TaskRewardConfig;
use crate::error::LearnError;
use crate::rl::{DqnConfig, LinearSchedule};
use serde::{Deserialize, Serialize};

/// Settings of the learned TopoNav agent.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HdqnConfig {
    /// The meta-controller `Q^mu(s, g)`: one Q-value per candidate slot.
    /// Its transitions are options (SMDP); its epsilon schedule counts
    /// options. Defaults: the paper's Adam 1e-4 and batch 128; ours: hidden
    /// `[256, 256]` (of the scorer shared by the slots, see
    /// [`super::slotq`]), replay 3 000 options (a 1 M-step run collects
    /// about 10 000, so the buffer turns over about three times and stops
    /// holding the options of the near-random early sub-controller),
    /// learning from 256 options, epsilon 1 -> 0.05 over 4 000 options
    /// (about 40 % of what a 1 M-step run collects), Double DQN, discount
    /// 0.998 per decision (horizon 1 / (1 - gamma) = 500 decisions = 150 s,
    /// longer than the 120 s time limit; it was 0.99, a 30 s horizon).
    pub meta: DqnConfig,
    /// The sub-controller `Q(s, a; g)`: one Q-value per motion primitive.
    /// Defaults: [`DqnConfig::default`] (paper's Adam 1e-4, batch 128;
    /// learning from 1 000 decisions, an update every 4) except: replay
    /// 1 000 000 decisions (more than a 1 M-step run makes, about 430 000)
    /// and Double DQN. Why: with 100 000 decisions, both the `toponav` and
    /// the `toponav-no-map` run collapsed within 50 000 steps of the buffer
    /// starting to overwrite (~230 000 and ~290 000 steps): option success
    /// fell from 60 % to almost none and validation success from 70-83 %
    /// to 40-47 %, once the buffer held only recent near-greedy data. Its `epsilon` schedule is used only by the flat variant
    /// (`hierarchy = false`); the hierarchical agent explores by
    /// `sub_epsilon`.
    pub sub: DqnConfig,
    /// Discrete motion primitives `[v m/s, w rad/s]`, the sub-controller's
    /// actions; each must lie within the DWA config's limits (`v_min..=v_max`,
    /// `|w| <= w_max`). Ours, for the default 1 m/s, 2 rad/s robot: forward
    /// at full speed (as fast as the DWA drives; an earlier 0.8 m/s made
    /// every learned run slower than the DWA's), forward arcs left / right,
    /// slow sharp turns left / right, turns in place left / right.
    #[serde(deserialize_with = "exact_pairs")]
    pub primitives: Vec<[f64; 2]>,
    /// The sub-controller picks a primitive every `decision_period_s` and
    /// holds it (rounded to whole control periods, at least one). Ours: 0.3 s
    /// (3 periods of the 10 Hz loop, like DQN's action repeat): long enough
    /// that one decision moves the robot visibly (up to 0.24 m, or 0.36 rad)
    /// and an option spans tens of decisions rather than hundreds, short
    /// enough to react to an obstacle well within the shield's 1.5 s rollout.
    pub decision_period_s: f64,
    /// The DWA as a safety shield: a primitive whose rollout (from the
    /// measured velocity under the DWA's acceleration limits, over its
    /// `sim_time`) fails the DWA's obstacle check on the scan and elevation
    /// points is masked; when every primitive is masked the one of largest
    /// clearance is taken.
    pub shield: bool,
    /// Candidate slots of the meta-controller (goal, generated subgoal,
    /// map nodes, free directions; unused slots are masked). Ours: 8.
    pub max_candidates: usize,
    /// Sectors of the sub-controller's scan summary (minimum range per
    /// sector, all around the robot). Ours: 24 (15 degrees each).
    pub scan_sectors: usize,
    /// Sectors of the meta-controller's scan summary. Ours: 8.
    pub meta_scan_sectors: usize,
    /// Ranges are clipped here before normalising to `[0, 1]`, metres.
    /// Ours: 5 m (what matters to a 1 m/s robot within a few seconds).
    pub scan_clip_m: f64,
    /// Node features `f` (64) are L2-normalised and projected by a fixed
    /// Gaussian random matrix to this many values per candidate slot (a
    /// Johnson-Lindenstrauss sketch: distances between features are kept
    /// approximately, at an eighth of the input width). Ours: 8.
    pub feature_dims: usize,
    /// Seed of that projection (part of the model, not of the run).
    pub projection_seed: u64,
    /// An option (subgoal) is abandoned after this long, seconds. It is
    /// also abandoned, earlier, when the distance to the subgoal has not
    /// shrunk by `toponav.stuck_progress_m` within `toponav.stuck_timeout_s`.
    /// Ours: 20 s. The timeout of an option is
    /// `min(option_timeout_s, option_timeout_base_s + option_timeout_per_m_s
    /// * d)` for a subgoal `d` metres away when chosen.
    pub option_timeout_s: f64,
    /// Timeout of an option at distance 0, seconds. Ours: 5 s.
    pub option_timeout_base_s: f64,
    /// Timeout per metre of distance to the subgoal, seconds per metre.
    /// Ours: 2.5 s/m (2.5 times the time at the 1 m/s top speed).
    pub option_timeout_per_m_s: f64,
    /// Map nodes farther than this from the robot are not candidates,
    /// metres. Ours: 20 m (twice the default detection range).
    pub candidate_radius_m: f64,
    /// Sub-controller decisions between meta-controller updates (Kulkarni
    /// et al. update both levels every step; the meta-controller's own
    /// transitions are too rare to drive its updates). Used only when
    /// `meta_replay_ratio` is 0 (the rule of the weights before the task
    /// reward).
    pub meta_update_every: u32,
    /// Meta-controller updates per new option (the replay ratio): the
    /// learner keeps pace with its data instead of with the
    /// sub-controller's decisions. Ours: 2 (with batch 128, each option is
    /// sampled about 256 times in its life in the buffer; the per-decision
    /// rule replayed each option about 900 times). 0: `meta_update_every`.
    pub meta_replay_ratio: f64,
    /// What the meta-controller (and the flat ablation) maximises: see
    /// [`super::task_reward`].
    pub task_reward: TaskRewardConfig,
    /// Hindsight relabelling (Andrychowicz et al. 2017) for the
    /// sub-controller: the decisions of an option that failed are stored
    /// a second time with the point actually reached as their subgoal, so
    /// a failed option still teaches how to get somewhere. Ours: on.
    pub hindsight: bool,
    /// Legacy, not used: the meta-controller's goal bonus before the task
    /// reward (`task_reward.goal_bonus` replaces it); kept so that the
    /// `state.json` of older weights still reads.
    pub meta_goal_bonus: f64,
    /// Legacy, not used (`task_reward.shaped_weight` replaces it). Before
    /// the task reward: the weight of the shaped total (all of the paper's
    /// terms, `R_goal` and `R_milestone` included) in the meta-controller's
    /// reward. Why it was 0.1:
    /// with the default reward weights, new ground pays about 0.7 per metre
    /// (`beta * r_in` over the visit cells), so wandering until the time
    /// limit earns about what reaching the goal does, and reaching it ends
    /// the income. On the test world (tests/hdqn_agent.rs, `learning_probe`,
    /// 500 training episodes) the greedy agent reached the goal in 1-5 of 10
    /// validation episodes with weight 1 and bonus 10 (or bonus 50), and in
    /// 10 of 10 from episode 375 on with weight 0.1 and bonus 10.
    pub meta_shaped_weight: f64,
    /// The sub-controller's intrinsic reward.
    pub intrinsic: IntrinsicConfig,
    /// The sub-controller's per-category exploration.
    pub sub_epsilon: SubEpsilonConfig,
    /// `false`: the "w/o Hierarchy" ablation, a flat DQN over the
    /// primitives driving to the goal (no meta-controller). It learns from
    /// the task reward per decision, the meta-controller's reward of the
    /// same trajectory (the harness also gives it the meta-controller's
    /// discount, `hdqn.meta.gamma`).
    pub hierarchy: bool,
    /// `false`: the "w/o Topo Map" ablation: candidates only from the
    /// current detections, the generated subgoal, free directions and the
    /// goal, and no visits, frontiers, edges or map summary in the state.
    /// (The map is still built for the reward terms and the summary.)
    pub use_map: bool,
    /// `true`: the `toponav-grid` variant, a deviation from the paper. The
    /// agent also keeps a metric occupancy grid built from the LiDAR (and
    /// the elevation patch) and its optimistic distance to the goal
    /// (unknown space free; [`super::grid_memory`]): that distance replaces
    /// the straight line in every candidate's goal-directedness and in the
    /// task reward's potential, and the grid's path toward the goal is one
    /// more candidate source. The paper's topological map has no
    /// geometric memory of where the robot cannot pass; this variant
    /// credits a win to the grid, not to the map. Default `false`.
    pub grid: bool,
    /// `true` (flat variant only, `hierarchy = false`): the sub-controller
    /// learns from the paper's sparse extrinsic reward `r_ex` alone
    /// (`R_goal` on reaching the goal; a flat agent has no milestones): no
    /// progress, reach, step or collision terms and no shaped terms. This
    /// is the `dqn` method, the paper's starting point. Default `false`.
    pub extrinsic_only: bool,
    /// `true` (flat variants only, `hierarchy = false`): the flat learner
    /// explores as the hierarchical sub-controller does, by `sub_epsilon`'s
    /// adaptive tracker with the whole episode as one attempt at the goal
    /// (the ramp over `anneal_attempts` episodes, then epsilon follows the
    /// failure rate of the last `window` episodes up to
    /// `adaptive_ceiling`), instead of `sub.epsilon`'s fixed schedule.
    /// Default `false`. Tried against the flat learners' collapse (with the
    /// fixed schedule, `toponav-no-hierarchy` fell from 0.85 validation
    /// success at 300 000 steps to 0.36-0.47 from 600 000 on) in two pilot
    /// runs of 1 M steps (seeds 0 and 1, 2026-12-21): both still collapsed,
    /// sooner and further (0.87 and 0.85 at 300 000-400 000 steps, 0.21
    /// and 0.28 at 800 000), while their own training episodes, exploring
    /// at 0.15-0.19, held 99 % in `open` until 500 000 steps and then fell
    /// too: exploration is not what fails. Kept for the record and for
    /// experiments; see `assets/hdqn/README.md`.
    pub flat_adaptive_epsilon: bool,
    /// `true`: at every meta decision the scan's openings (the LiDAR's
    /// frontier, `super::openings`) become subgoal nodes of the map unless
    /// a node lies within `toponav.d_thresh`, so the map itself remembers
    /// where unexplored space was seen (the paper's frontier nodes) after
    /// the scan stops showing it. Default `false` (the shipped weights
    /// were trained without); an experiment toward issue 16's dead-end
    /// memory.
    pub remember_openings: bool,
    /// The meta-policy: learned (default) or Algorithm 1 over the same
    /// candidates (`toponav-heuristic`); see [`super::rules`].
    pub meta_rule: MetaRule,
    /// The driver: the learned sub-controller (default) or the DWA
    /// (`toponav-heuristic`).
    pub driver: Driver,
    /// Algorithm 1's weights for the rule's choice only (`meta_rule =
    /// "algorithm1"`), tunable without touching the candidate slots, which
    /// keep `[toponav.selection]` so that the learned agent and the rule
    /// choose from the same candidates. `None`: the same weights as the
    /// slots. Ours: `[toponav.selection]`'s defaults with
    /// `w_goal_directedness = 2`, tuned on validation seeds
    /// (`configs/tuning/toponav-heuristic.toml`; 1 before).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rule_selection: Option<toponav_nav::toponav::SelectionConfig>,
}

/// The rule's goal-directedness weight (`configs/tuning/toponav-heuristic.toml`).
pub const RULE_W_GOAL_DIRECTEDNESS: f64 = 2.0;

/// A list of `[v, w]` pairs of exactly two numbers each.
fn exact_pairs<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<[f64; 2]>, D::Error> {
    toponav_core::exact::exact_rows(d, "primitive", "[v, w]")
}

/// The default primitives (see [`HdqnConfig::primitives`]).
pub fn default_primitives() -> Vec<[f64; 2]> {
    vec![
        [1.0, 0.0],
        [0.6, 0.6],
        [0.6, -0.6],
        [0.25, 1.2],
        [0.25, -1.2],
        [0.0, 1.2],
        [0.0, -1.2],
    ]
}

impl Default for HdqnConfig {
    fn default() -> Self {
        Self {
            meta: DqnConfig {
                replay_capacity: 3_000,
                learning_starts: 256,
                train_every: 1,
                gamma: 0.998,
                epsilon: LinearSchedule::new(1.0, 0.05, 4_000),
                double_dqn: true,
                ..DqnConfig::default()
            },
            sub: DqnConfig {
                replay_capacity: 1_000_000,
                double_dqn: true,
                ..DqnConfig::default()
            },
            primitives: default_primitives(),
            decision_period_s: 0.3,
            shield: true,
            max_candidates: 8,
            scan_sectors: 24,
            meta_scan_sectors: 8,
            scan_clip_m: 5.0,
            feature_dims: 8,
            projection_seed: 0x70_90_4a_76,
            option_timeout_s: 20.0,
            option_timeout_base_s: 5.0,
            option_timeout_per_m_s: 2.5,
            candidate_radius_m: 20.0,
            meta_update_every: 4,
            meta_replay_ratio: 2.0,
            task_reward: TaskRewardConfig::default(),
            hindsight: true,
            meta_goal_bonus: 10.0,
            meta_shaped_weight: 0.1,
            intrinsic: IntrinsicConfig::default(),
            sub_epsilon: SubEpsilonConfig::default(),
            hierarchy: true,
            use_map: true,
            grid: false,
            extrinsic_only: false,
            flat_adaptive_epsilon: false,
            remember_openings: false,
            meta_rule: MetaRule::Learned,
            driver: Driver::Learned,
            rule_selection: Some(toponav_nav::toponav::SelectionConfig {
                w_goal_directedness: RULE_W_GOAL_DIRECTEDNESS,
                ..toponav_nav::toponav::SelectionConfig::default()
            }),
        }
    }
}

fn err(field: &str, message: impl Into<String>) -> LearnError {
    LearnError::Config {
        field: format!("hdqn.{field}"),
        message: message.into(),
    }
}

impl HdqnConfig {
    /// Checks ranges; errors name the field as `hdqn.<field>`. The
    /// primitives are checked against the robot limits by
    /// [`HdqnConfig::check_primitives`] (the agent does both).
    pub fn validate(&self) -> Result<(), LearnError> {
        self.meta.validate("hdqn.meta")?;
        self.sub.validate("hdqn.sub")?;
        if let Some(sel) = &self.rule_selection {
            for (k, v) in [
                ("novelty_decay", sel.novelty_decay),
                ("w_novelty", sel.w_novelty),
                ("w_goal_directedness", sel.w_goal_directedness),
            ] {
                if !(v.is_finite() && v >= 0.0) {
                    return Err(err(
                        &format!("rule_selection.{k}"),
                        format!("must be a finite number >= 0, got {v}"),
                    ));
                }
            }
        }
        if self.primitives.is_empty() || self.primitives.len() > 64 {
            return Err(err("primitives", "must hold 1..=64 primitives"));
        }
        if let Some(i) = self
            .primitives
            .iter()
            .position(|p| !(p[0].is_finite() && p[1].is_finite()))
        {
            return Err(err("primitives", format!("primitive {i} is not finite")));
        }
        let pos = |f: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(err(f, format!("must be a finite number > 0, got {v}")))
            }
        };
        pos("decision_period_s", self.decision_period_s)?;
        if self.decision_period_s > 10.0 {
            return Err(err("decision_period_s", "must be at most 10 s"));
        }
        pos("scan_clip_m", self.scan_clip_m)?;
        pos("option_timeout_s", self.option_timeout_s)?;
        pos("option_timeout_base_s", self.option_timeout_base_s)?;
        if !(self.option_timeout_per_m_s.is_finite()
            && (0.0..=100.0).contains(&self.option_timeout_per_m_s))
        {
            return Err(err(
                "option_timeout_per_m_s",
                "must be a finite number in [0, 100]",
            ));
        }
        if !(self.meta_replay_ratio.is_finite() && (0.0..=64.0).contains(&self.meta_replay_ratio)) {
            return Err(err(
                "meta_replay_ratio",
                "must be a finite number in [0, 64]",
            ));
        }
        self.task_reward.validate("hdqn.task_reward")?;
        pos("candidate_radius_m", self.candidate_radius_m)?;
        if !(2..=64).contains(&self.max_candidates) {
            return Err(err("max_candidates", "must be 2..=64 (slot 0 is the goal)"));
        }
        if !(1..=360).contains(&self.scan_sectors) {
            return Err(err("scan_sectors", "must be 1..=360"));
        }
        if !(1..=360).contains(&self.meta_scan_sectors) {
            return Err(err("meta_scan_sectors", "must be 1..=360"));
        }
        if !(1..=64).contains(&self.feature_dims) {
            return Err(err("feature_dims", "must be 1..=64"));
        }
        if self.extrinsic_only && self.hierarchy {
            return Err(err(
                "extrinsic_only",
                "applies to the flat variant only (set hierarchy = false)",
            ));
        }
        if !self.hierarchy
            && (self.meta_rule != MetaRule::Learned || self.driver != Driver::Learned)
        {
            return Err(err(
                "meta_rule",
                "meta_rule = algorithm1 and driver = dwa need the hierarchy (hierarchy = true)",
            ));
        }
        if self.meta_update_every == 0 {
            return Err(err("meta_update_every", "must be at least 1"));
        }
        if !(self.meta_goal_bonus.is_finite() && self.meta_goal_bonus >= 0.0) {
            return Err(err("meta_goal_bonus", "must be a finite number >= 0"));
        }
        if !(self.meta_shaped_weight.is_finite() && self.meta_shaped_weight >= 0.0) {
            return Err(err("meta_shaped_weight", "must be a finite number >= 0"));
        }
        let i = &self.intrinsic;
        for (k, v) in [
            ("intrinsic.reach_bonus", i.reach_bonus),
            ("intrinsic.step_cost", i.step_cost),
            ("intrinsic.progress_weight", i.progress_weight),
            ("intrinsic.collision_weight", i.collision_weight),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(err(k, format!("must be a finite number >= 0, got {v}")));
            }
        }
        let e = &self.sub_epsilon;
        if e.window == 0 {
            return Err(err("sub_epsilon.window", "must be at least 1"));
        }
        if !((0.0..=1.0).contains(&e.eps_min)
            && (0.0..=1.0).contains(&e.eps_max)
            && (0.0..=1.0).contains(&e.adaptive_ceiling)
            && e.eps_min <= e.eps_max)
        {
            return Err(err(
                "sub_epsilon",
                "eps_min, eps_max and adaptive_ceiling must be in [0, 1], eps_min <= eps_max",
            ));
        }
        Ok(())
    }

    /// Checks that every primitive lies within the robot's limits
    /// (`v_min..=v_max`, `|w| <= w_max`, from the DWA config).
    pub fn check_primitives(&self, v_min: f64, v_max: f64, w_max: f64) -> Result<(), LearnError> {
        for (i, p) in self.primitives.iter().enumerate() {
            let tol = 1e-9;
            if p[0] < v_min - tol || p[0] > v_max + tol || p[1].abs() > w_max + tol {
                return Err(err(
                    "primitives",
                    format!(
                        "primitive {i} ({}, {}) is outside the robot limits v in [{v_min}, {v_max}], |w| <= {w_max}",
                        p[0], p[1]
                    ),
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_validate_and_errors_name_the_field() {
        let c = HdqnConfig::default();
        c.validate().unwrap();
        c.check_primitives(0.0, 1.0, 2.0).unwrap();
        assert_eq!(c.primitives.len(), 7);
        assert_eq!((c.meta.lr, c.meta.batch_size), (1e-4, 128));
        assert_eq!((c.sub.lr, c.sub.batch_size), (1e-4, 128));
        let bad = HdqnConfig {
            max_candidates: 1,
            ..c.clone()
        };
        let e = bad.validate().unwrap_err();
        assert!(
            matches!(&e, LearnError::Config { field, .. } if field == "hdqn.max_candidates"),
            "{e}"
        );
        let mut bad = c.clone();
        bad.meta.gamma = 2.0;
        let e = bad.validate().unwrap_err();
        assert!(e.to_string().starts_with("hdqn.meta.gamma"), "{e}");
        let e = c.check_primitives(0.0, 0.5, 2.0).unwrap_err();
        assert!(e.to_string().starts_with("hdqn.primitives"), "{e}");
        let e = serde_json::from_str::<HdqnConfig>(r#"{"bogus": 1}"#).unwrap_err();
        assert!(e.to_string().contains("bogus"));
        let p: HdqnConfig = serde_json::from_str(r#"{"scan_sectors": 12}"#).unwrap();
        assert_eq!((p.scan_sectors, p.max_candidates), (12, 8));
        let back: HdqnConfig = serde_json::from_str(&serde_json::to_string(&c).unwrap()).unwrap();
        assert_eq!(back, c);
    }
}
