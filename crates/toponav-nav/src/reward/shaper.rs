//! The total reward (paper, Eq. total reward):
//! `r = alpha*r_ex + beta*(r_in + r_sg + r_fe + r_ep + r_ue) + gamma*(r_p + r_sd + r_te + r_ob)`.
//!
//! The shaper is pure bookkeeping over what the agent itself knows (odometry,
//! its topological map, its explored grid); the caller reports each step's
//! events and gets every term back, so a run can show what each contributed.

use super::config::RewardConfig;
use super::terms;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use toponav_core::{Pose2, Vec2};

/// What happened in one control step, as the agent sees it.
#[derive(Debug, Clone, Default)]
pub struct StepEvents<'a> {
    /// Episode time, seconds.
    pub time_s: f64,
    /// Robot pose, odom frame.
    pub pose: Pose2,
    /// The final goal was reached.
    pub reached_goal: bool,
    /// A subgoal (milestone) was reached.
    pub reached_milestone: bool,
    /// New subgoals (map nodes) discovered this step.
    pub new_subgoals: u32,
    /// Frontier nodes reached this step (`N_fn`).
    pub frontier_nodes_reached: u32,
    /// Nodes in the topological map (`N_tn`).
    pub total_nodes: usize,
    /// Increase of the explored area this step, m^2 (`dA`).
    pub explored_area_gain_m2: f64,
    /// Area of the environment, m^2 (`A_total`).
    pub total_area_m2: f64,
    /// `U(s)`: unexplored fraction of the sensing disk, [0, 1].
    pub uncertainty: f64,
    /// Feature of a subgoal selected this step (`g_t` of `r_sd`).
    pub selected_subgoal: Option<&'a [f32]>,
    /// The robot hit an obstacle this step.
    pub hit_obstacle: bool,
}

/// The value of every term (one step, or summed over an episode).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct RewardTerms {
    /// Extrinsic reward.
    pub r_ex: f64,
    /// State novelty `1/sqrt(N)`.
    pub r_in: f64,
    /// New subgoal discovered.
    pub r_sg: f64,
    /// Frontier exploration.
    pub r_fe: f64,
    /// Exploration progress.
    pub r_ep: f64,
    /// Uncertainty-driven exploration.
    pub r_ue: f64,
    /// Revisit penalty.
    pub r_p: f64,
    /// Subgoal diversity penalty.
    pub r_sd: f64,
    /// Temporal exploration penalty.
    pub r_te: f64,
    /// Obstacle penalty.
    pub r_ob: f64,
    /// The weighted total.
    pub total: f64,
}

impl RewardTerms {
    /// Every term by its paper name, then the weighted `total`, as
    /// `(name, value)` (what an agent's summary reports).
    pub fn named(&self) -> Vec<(String, f64)> {
        [
            ("r_ex", self.r_ex),
            ("r_in", self.r_in),
            ("r_sg", self.r_sg),
            ("r_fe", self.r_fe),
            ("r_ep", self.r_ep),
            ("r_ue", self.r_ue),
            ("r_p", self.r_p),
            ("r_sd", self.r_sd),
            ("r_te", self.r_te),
            ("r_ob", self.r_ob),
            ("total", self.total),
        ]
        .iter()
        .map(|(k, v)| (k.to_string(), *v))
        .collect()
    }

    fn add(&mut self, o: &RewardTerms) {
        self.r_ex += o.r_ex;
        self.r_in += o.r_in;
        self.r_sg += o.r_sg;
        self.r_fe += o.r_fe;
        self.r_ep += o.r_ep;
        self.r_ue += o.r_ue;
        self.r_p += o.r_p;
        self.r_sd += o.r_sd;
        self.r_te += o.r_te;
        self.r_ob += o.r_ob;
        self.total += o.total;
    }
}

/// Stateful reward shaper for one episode.
#[derive(Debug, Clone)]
pub struct RewardShaper {
    cfg: RewardConfig,
    visits: HashMap<(i64, i64, u32), u32>,
    history: Vec<Vec<f32>>,
    t_last_exploration_s: f64,
    sums: RewardTerms,
}

impl RewardShaper {
    /// A shaper with the given weights.
    pub fn new(cfg: RewardConfig) -> Self {
        Self {
            cfg,
            visits: HashMap::new(),
            history: Vec::new(),
            t_last_exploration_s: 0.0,
            sums: RewardTerms::default(),
        }
    }

    /// Forgets the episode.
    pub fn reset(&mut self) {
        self.visits.clear();
        self.history.clear();
        self.t_last_exploration_s = 0.0;
        self.sums = RewardTerms::default();
    }

    /// The state cell of a pose (documented discretisation of `N(s_t)`).
    pub fn state_key(&self, pose: Pose2) -> (i64, i64, u32) {
        let c = self.cfg.visit_cell_m;
        let bins = self.cfg.visit_heading_bins;
        let h = if bins <= 1 {
            0
        } else {
            let a = (pose.theta + std::f64::consts::PI) / std::f64::consts::TAU;
            ((a * bins as f64) as u32).min(bins - 1)
        };
        ((pose.x / c).floor() as i64, (pose.y / c).floor() as i64, h)
    }

    /// Visit count of the cell at `p` (heading bin 0), for diagnostics.
    pub fn visits_at(&self, p: Vec2) -> u32 {
        let k = self.state_key(Pose2::new(p.x, p.y, -std::f64::consts::PI));
        self.visits.get(&k).copied().unwrap_or(0)
    }

    /// Scores one step and adds it to the episode sums.
    pub fn step(&mut self, e: &StepEvents) -> RewardTerms {
        let c = &self.cfg;
        let key = self.state_key(e.pose);
        let n = {
            let v = self.visits.entry(key).or_insert(0);
            *v += 1;
            *v
        };
        if e.explored_area_gain_m2 > 0.0 || e.new_subgoals > 0 {
            self.t_last_exploration_s = e.time_s;
        }
        let r_sd = match e.selected_subgoal {
            Some(f) => {
                let r = terms::r_sd(
                    f,
                    &self.history,
                    c.subgoal_similarity,
                    c.similarity_scale,
                    c.lambda_sd,
                );
                self.history.push(f.to_vec());
                r
            }
            None => 0.0,
        };
        let mut t = RewardTerms {
            r_ex: terms::r_ex(e.reached_goal, e.reached_milestone, c.r_goal, c.r_milestone),
            r_in: terms::r_in(n),
            r_sg: terms::r_sg(e.new_subgoals, c.r_sg),
            r_fe: terms::r_fe(e.frontier_nodes_reached, e.total_nodes, c.lambda_fe),
            r_ep: terms::r_ep(e.explored_area_gain_m2, e.total_area_m2, c.lambda_ep),
            r_ue: terms::r_ue(e.uncertainty, c.lambda_ue),
            r_p: terms::r_p(n, c.lambda_p),
            r_sd,
            r_te: terms::r_te(e.time_s, self.t_last_exploration_s, c.lambda_te),
            r_ob: terms::r_ob(e.hit_obstacle, c.r_obstacle),
            total: 0.0,
        };
        t.total = c.weight_extrinsic * t.r_ex
            + c.weight_intrinsic * (t.r_in + t.r_sg + t.r_fe + t.r_ep + t.r_ue)
            + c.weight_penalty * (t.r_p + t.r_sd + t.r_te + t.r_ob);
        self.sums.add(&t);
        t
    }

    /// Per-term sums over the episode so far.
    pub fn sums(&self) -> RewardTerms {
        self.sums
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn total_is_the_weighted_sum_and_revisits_are_penalised() {
        let cfg = RewardConfig::default();
        let mut s = RewardShaper::new(cfg.clone());
        let e = StepEvents {
            time_s: 1.0,
            total_area_m2: 400.0,
            explored_area_gain_m2: 4.0,
            ..Default::default()
        };
        let t1 = s.step(&e);
        assert_eq!(t1.r_in, 1.0);
        assert_eq!(t1.r_p, 0.0);
        let expect = cfg.weight_intrinsic * (1.0 + 0.1) + cfg.weight_penalty * 0.0;
        assert!(
            (t1.total - expect).abs() < 1e-12,
            "{} vs {expect}",
            t1.total
        );
        let t2 = s.step(&StepEvents {
            time_s: 5.0,
            ..Default::default()
        });
        assert!(
            t2.r_in < 1.0 && t2.r_p < 0.0,
            "second visit of the same cell"
        );
        assert!(
            (t2.r_te + cfg.lambda_te * 4.0).abs() < 1e-12,
            "4 s since the last progress"
        );
        let sums = s.sums();
        assert!((sums.total - (t1.total + t2.total)).abs() < 1e-12);
    }
}
