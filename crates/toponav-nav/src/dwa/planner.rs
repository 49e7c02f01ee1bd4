//! The DWA planner: generator + critics + normalised weighted sum.

use super::config::{DwaConfig, Normalization};
use super::critic::{Critic, DwaContext};
use super::critics::{
    FreeSpaceCritic, GoalDistanceCritic, GoalHeadingCritic, ObstacleCritic, SpeedCritic,
};
use super::generator::{DynamicWindow, TrajectoryGenerator};
use super::recovery::recovery_twist;
use crate::error::NavError;
use toponav_core::{Twist, Vec2};

/// Outcome of one planning cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DwaDecision {
    /// Command to send, robot frame (m/s, rad/s); inside the dynamic window.
    pub twist: Twist,
    /// Index of the winning trajectory in the generator's sample order;
    /// `None` when no trajectory was valid (recovery) or the inputs were not
    /// finite.
    pub best_index: Option<usize>,
    /// Total (weighted, normalised) cost of the winner; `None` without one.
    pub cost: Option<f64>,
    /// Number of sampled trajectories.
    pub n_samples: usize,
    /// Number of trajectories no critic rejected.
    pub n_valid: usize,
    /// Whether the command is the recovery (every trajectory rejected).
    pub recovery: bool,
}

/// The Dynamic Window Approach (Fox, Burgard & Thrun 1997) built like Nav2's
/// DWB: a [`TrajectoryGenerator`] and a list of [`Critic`]s.
///
/// Each cycle: sample the dynamic window around the current velocity, roll
/// out each sample, let every critic score or reject every trajectory,
/// normalise each critic's costs over the valid trajectories
/// ([`Normalization`]), and pick the lowest `Σ weight_i · cost_i` — the
/// first in sample order on ties.
///
/// Recovery: if every trajectory is rejected (only possible while the robot
/// is too fast to stop within one period, or with `v_min > 0`), the command
/// brakes as hard as the window allows and turns at `recovery_w` towards the
/// freest direction (the 10° sector whose nearest obstacle is farthest;
/// no turn if that is straight ahead).
///
/// Stall breaker: if the winner is the stop sample while the robot is at
/// rest away from the goal, the next cycle would see the same inputs and
/// stop again, for ever. The best valid trajectory that translates wins
/// instead, or, when only turns in place are valid, the turn in place
/// towards the freest direction (towards the goal's side when that is
/// straight ahead), at `recovery_w` clamped to the window.
pub struct DwaPlanner {
    config: DwaConfig,
    generator: TrajectoryGenerator,
    critics: Vec<Box<dyn Critic>>,
    /// Raw, then normalised costs, critic-major: `costs[c * n + i]`.
    costs: Vec<f64>,
    valid: Vec<bool>,
    totals: Vec<f64>,
}

impl std::fmt::Debug for DwaPlanner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let names: Vec<&str> = self.critics.iter().map(|c| c.name()).collect();
        f.debug_struct("DwaPlanner")
            .field("config", &self.config)
            .field("critics", &names)
            .finish_non_exhaustive()
    }
}

impl DwaPlanner {
    /// A planner with the default critics (obstacle, goal heading, goal
    /// distance, speed, free space) weighted by `config.weights`.
    pub fn new(config: DwaConfig) -> Result<Self, NavError> {
        let critics = Self::default_critics(&config);
        Self::with_critics(config, critics)
    }

    /// A planner with the given critics.
    pub fn with_critics(
        config: DwaConfig,
        critics: Vec<Box<dyn Critic>>,
    ) -> Result<Self, NavError> {
        config.validate()?;
        Ok(Self {
            config,
            generator: TrajectoryGenerator::new(),
            critics,
            costs: Vec::new(),
            valid: Vec::new(),
            totals: Vec::new(),
        })
    }

    /// The default critic list for `config`.
    pub fn default_critics(config: &DwaConfig) -> Vec<Box<dyn Critic>> {
        let w = &config.weights;
        vec![
            Box::new(ObstacleCritic::new(w.obstacle)),
            Box::new(GoalHeadingCritic::new(w.goal_heading)),
            Box::new(GoalDistanceCritic::new(w.goal_distance)),
            Box::new(SpeedCritic::new(w.speed)),
            Box::new(FreeSpaceCritic::new(w.free_space)),
        ]
    }

    /// The configuration in use.
    pub fn config(&self) -> &DwaConfig {
        &self.config
    }

    /// Changes the control period (seconds) that sizes the dynamic window.
    pub fn set_control_period(&mut self, dt: f64) -> Result<(), NavError> {
        let mut c = self.config.clone();
        c.limits.dt = dt;
        c.validate()?;
        self.config = c;
        Ok(())
    }

    /// The critics, in evaluation order.
    pub fn critics(&self) -> &[Box<dyn Critic>] {
        &self.critics
    }

    /// The critics, to add or remove some.
    pub fn critics_mut(&mut self) -> &mut Vec<Box<dyn Critic>> {
        &mut self.critics
    }

    /// The generator, holding the trajectories of the last cycle.
    pub fn generator(&self) -> &TrajectoryGenerator {
        &self.generator
    }

    /// Total cost of each trajectory of the last cycle (`+inf` if rejected).
    pub fn total_costs(&self) -> &[f64] {
        &self.totals
    }

    /// Normalised cost given by critic `critic` to trajectory `i` in the last
    /// cycle; `None` if the trajectory was rejected or an index is out of range.
    pub fn critic_cost(&self, critic: usize, i: usize) -> Option<f64> {
        let n = self.totals.len();
        if critic >= self.critics.len() || i >= n || !self.valid[i] {
            return None;
        }
        Some(self.costs[critic * n + i])
    }

    /// Plans one cycle.
    ///
    /// `current`: measured velocity, robot frame. `goal_robot`: goal,
    /// metres, robot frame. `obstacles`: obstacle points, metres, robot
    /// frame (non-finite points are ignored). A non-finite `current` or
    /// `goal_robot` yields `Twist::ZERO` with no trajectory evaluated.
    pub fn compute(&mut self, current: Twist, goal_robot: Vec2, obstacles: &[Vec2]) -> DwaDecision {
        let finite = current.v.is_finite() && current.w.is_finite() && goal_robot.is_finite();
        if !finite {
            self.totals.clear();
            self.valid.clear();
            return DwaDecision {
                twist: Twist::ZERO,
                best_index: None,
                cost: None,
                n_samples: 0,
                n_valid: 0,
                recovery: false,
            };
        }
        self.generator.generate(current, &self.config);
        let n = self.generator.len();
        let mut ctx = DwaContext::new(obstacles, goal_robot, current, &self.config);
        ctx.pose_bounds = self.generator.pose_bounds();
        for critic in &mut self.critics {
            critic.prepare(&ctx);
        }
        self.valid.clear();
        self.valid.resize(n, true);
        self.costs.clear();
        self.costs.resize(n * self.critics.len(), 0.0);
        for (c, critic) in self.critics.iter().enumerate() {
            let row = &mut self.costs[c * n..(c + 1) * n];
            for (i, traj) in self.generator.iter().enumerate() {
                if !self.valid[i] {
                    continue;
                }
                match critic.score(&traj, &ctx) {
                    Some(x) if x.is_finite() => row[i] = x,
                    _ => self.valid[i] = false,
                }
            }
        }
        let n_valid = self.valid.iter().filter(|&&v| v).count();
        self.totals.clear();
        self.totals.extend(
            self.valid
                .iter()
                .map(|&v| if v { 0.0 } else { f64::INFINITY }),
        );
        for (c, critic) in self.critics.iter().enumerate() {
            let row = &mut self.costs[c * n..(c + 1) * n];
            normalize(row, &self.valid, self.config.normalization);
            let w = critic.weight();
            for ((t, &x), &ok) in self.totals.iter_mut().zip(row.iter()).zip(&self.valid) {
                if ok {
                    *t += w * x;
                }
            }
        }
        let mut best: Option<(usize, f64)> = None;
        for (i, &t) in self.totals.iter().enumerate() {
            if self.valid[i] && best.is_none_or(|(_, b)| t < b) {
                best = Some((i, t));
            }
        }
        if let Some((i, _)) = best {
            if let Some(j) = self.unstall(i, current, goal_robot, obstacles) {
                best = Some((j, self.totals[j]));
            }
        }
        match best {
            Some((i, cost)) => DwaDecision {
                twist: self.generator.trajectory(i).twist,
                best_index: Some(i),
                cost: Some(cost),
                n_samples: n,
                n_valid,
                recovery: false,
            },
            None => {
                let win = DynamicWindow::new(current, &self.config);
                DwaDecision {
                    twist: recovery_twist(&win, obstacles, goal_robot, self.config.recovery_w),
                    best_index: None,
                    cost: None,
                    n_samples: n,
                    n_valid: 0,
                    recovery: true,
                }
            }
        }
    }

    /// The stall breaker: `Some(replacement)` when the winner `best` is the
    /// stop sample while the robot is at rest away from the goal.
    ///
    /// Every input of the next cycle would then be the same (the robot does
    /// not move) and so would the decision: the robot would stand there for
    /// good. Instead the best valid trajectory that translates wins; when
    /// only turns in place are valid, the turn in place towards the freest
    /// direction ([`recovery_twist`]'s choice, at `recovery_w` clamped to
    /// the window), or towards the goal's side when that direction is
    /// straight ahead, wins.
    fn unstall(
        &self,
        best: usize,
        current: Twist,
        goal_robot: Vec2,
        obstacles: &[Vec2],
    ) -> Option<usize> {
        let still = |t: Twist| t.v.abs() <= STILL && t.w.abs() <= STILL;
        if !still(self.generator.trajectory(best).twist)
            || !still(current)
            || goal_robot.norm() <= AT_GOAL
        {
            return None;
        }
        let twists = || {
            self.generator
                .iter()
                .enumerate()
                .filter(|&(i, _)| self.valid[i])
                .map(|(i, t)| (i, t.twist))
        };
        let moving = twists()
            .filter(|(_, t)| t.v.abs() > STILL)
            .min_by(|a, b| self.totals[a.0].total_cmp(&self.totals[b.0]));
        if let Some((i, _)) = moving {
            return Some(i);
        }
        let win = DynamicWindow::new(current, &self.config);
        let mut w = recovery_twist(&win, obstacles, goal_robot, self.config.recovery_w).w;
        if w.abs() <= STILL {
            let side = if goal_robot.y < 0.0 { -1.0 } else { 1.0 };
            w = win.clamp(Twist::new(0.0, side * self.config.recovery_w)).w;
        }
        // The valid turn in place closest to `w` (a turn in place never
        // changes the clearance, so some are valid whenever the stop is).
        twists()
            .filter(|(_, t)| t.v.abs() <= STILL && t.w.abs() > STILL && t.w * w > 0.0)
            .min_by(|a, b| (a.1.w - w).abs().total_cmp(&(b.1.w - w).abs()))
            .map(|(i, _)| i)
    }
}

/// Speeds at or below this are zero, m/s or rad/s.
const STILL: f64 = 1e-9;
/// Goal distances at or below this mean "at the goal", metres.
const AT_GOAL: f64 = 1e-6;

/// Normalises `row` in place over the entries with `valid[i]`.
fn normalize(row: &mut [f64], valid: &[bool], mode: Normalization) {
    let vals = || row.iter().zip(valid).filter(|(_, &v)| v).map(|(&x, _)| x);
    match mode {
        Normalization::None => {}
        Normalization::MinMax => {
            let lo = vals().fold(f64::INFINITY, f64::min);
            let hi = vals().fold(f64::NEG_INFINITY, f64::max);
            let span = hi - lo;
            for x in row.iter_mut() {
                *x = if span > 1e-12 { (*x - lo) / span } else { 0.0 };
            }
        }
        Normalization::Sum => {
            let sum: f64 = vals().sum();
            for x in row.iter_mut() {
                *x = if sum > 1e-12 { *x / sum } else { 0.0 };
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn wall_ahead(x: f64, half_width: f64) -> Vec<Vec2> {
        let n = (half_width / 0.02) as i32;
        (-n..=n).map(|i| Vec2::new(x, i as f64 * 0.02)).collect()
    }

    #[test]
    fn drives_straight_to_a_free_goal() {
        let mut p = DwaPlanner::new(DwaConfig::default()).unwrap();
        let d = p.compute(Twist::new(0.5, 0.0), Vec2::new(10.0, 0.0), &[]);
        assert!(!d.recovery);
        assert_eq!(d.n_valid, d.n_samples);
        assert!((d.twist.v - 0.6).abs() < 1e-12, "{:?}", d.twist);
        assert_eq!(d.twist.w, 0.0);
    }

    #[test]
    fn turns_towards_a_goal_on_the_left() {
        let mut p = DwaPlanner::new(DwaConfig::default()).unwrap();
        let d = p.compute(Twist::new(0.5, 0.0), Vec2::new(0.0, 5.0), &[]);
        assert!(d.twist.w > 0.2, "{:?}", d.twist);
    }

    #[test]
    fn wall_in_front_is_never_driven_into() {
        let cfg = DwaConfig::default();
        // Goal behind a wall 1.2 m ahead; speeds the robot could have had while
        // approaching it under the same planner.
        let wall = wall_ahead(1.2, 1.5);
        let mut p = DwaPlanner::new(cfg.clone()).unwrap();
        for v in [0.0, 0.3, 0.5] {
            let d = p.compute(Twist::new(v, 0.0), Vec2::new(3.0, 0.0), &wall);
            let i = d.best_index.expect("a valid trajectory exists");
            let traj = p.generator().trajectory(i);
            for pose in traj.poses {
                let clear = wall
                    .iter()
                    .map(|q| q.dist(pose.position()))
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    clear >= cfg.reject_distance(),
                    "v0={v}: {:?} at {clear}",
                    d.twist
                );
            }
            if v == 0.5 {
                assert!(
                    d.n_valid < d.n_samples,
                    "some trajectories must be rejected"
                );
            }
            // Every rejected trajectory really came too close.
            for (j, t) in p.generator().iter().enumerate() {
                if p.total_costs()[j].is_infinite() {
                    let clear = t
                        .poses
                        .iter()
                        .flat_map(|q| wall.iter().map(move |w| w.dist(q.position())))
                        .fold(f64::INFINITY, f64::min);
                    assert!(clear < cfg.reject_distance());
                }
            }
        }
    }

    #[test]
    fn recovery_brakes_and_turns_towards_free_side() {
        let cfg = DwaConfig::default();
        // Moving at full speed with a wall 0.6 m ahead, open on the left only.
        let mut obs = wall_ahead(0.6, 3.0);
        obs.extend((0..100).map(|i| Vec2::new(-1.0 + i as f64 * 0.02, -0.5)));
        let mut p = DwaPlanner::new(cfg.clone()).unwrap();
        let d = p.compute(Twist::new(1.0, 0.0), Vec2::new(5.0, 0.0), &obs);
        assert!(d.recovery && d.best_index.is_none() && d.n_valid == 0);
        assert!(
            (d.twist.v - 0.9).abs() < 1e-12,
            "max braking: {:?}",
            d.twist
        );
        assert!(d.twist.w > 0.0, "turns left (free side): {:?}", d.twist);
        assert!(p.generator().window().unwrap().contains(d.twist));
    }

    #[test]
    fn ties_break_on_sample_order_and_normalisation_is_unit() {
        let mut p = DwaPlanner::new(DwaConfig::default()).unwrap();
        // Goal at the robot: heading/distance costs tie for the stop sample.
        let d = p.compute(Twist::ZERO, Vec2::new(0.0, 0.0), &[]);
        let first = p
            .total_costs()
            .iter()
            .position(|&t| t == d.cost.unwrap())
            .unwrap();
        assert_eq!(d.best_index, Some(first));
        assert_eq!(d.best_index, Some(0), "(v, w) = (0, -0.3) is first");
        for c in 0..p.critics().len() {
            for i in 0..d.n_samples {
                let x = p.critic_cost(c, i).unwrap();
                assert!((0.0..=1.0).contains(&x));
            }
        }
        assert_eq!(p.critic_cost(99, 0), None);
    }

    #[test]
    fn a_robot_at_rest_does_not_choose_to_stay_put() {
        let cfg = DwaConfig::default();
        // Without the free-space critic (nothing then prefers one turn in
        // place to another but the heading to the goal).
        let critics: Vec<Box<dyn Critic>> = vec![
            Box::new(ObstacleCritic::new(1.0)),
            Box::new(GoalHeadingCritic::new(1.0)),
            Box::new(SpeedCritic::new(1.0)),
        ];
        let mut p = DwaPlanner::with_critics(cfg.clone(), critics).unwrap();
        // Boxed in by a ring of points 0.34 m away (inside the margin), goal
        // straight ahead: every forward arc gets closer and the heading is
        // already the best, so the critics' winner is the stop sample, which
        // would repeat for ever.
        let ring: Vec<Vec2> = (0..720)
            .map(|i| Vec2::from_angle(i as f64 * PI / 360.0) * 0.34)
            .collect();
        let d = p.compute(Twist::ZERO, Vec2::new(3.0, 0.0), &ring);
        assert!(!d.recovery);
        let valid = |p: &DwaPlanner| -> Vec<Twist> {
            p.generator()
                .iter()
                .zip(p.total_costs())
                .filter(|(_, c)| c.is_finite())
                .map(|(t, _)| t.twist)
                .collect()
        };
        assert!(valid(&p).iter().all(|t| t.v == 0.0), "only turns are valid");
        let i = d.best_index.expect("a valid turn");
        assert_eq!(p.generator().trajectory(i).twist, d.twist);
        // The stop would have won on cost; a brisk turn in place wins
        // instead (freest direction: a tie, so towards the goal's side;
        // the goal is dead ahead, so left).
        let stop = p.generator().iter().position(|t| t.twist == Twist::ZERO);
        let stop_cost = p.total_costs()[stop.unwrap()];
        assert!(stop_cost <= d.cost.unwrap(), "{stop_cost} vs {:?}", d.cost);
        assert!(
            d.twist.v == 0.0 && (d.twist.w - 0.3).abs() < 1e-12,
            "{:?}",
            d.twist
        );
        // Goal on the right: the critics turn right by themselves.
        let d = p.compute(Twist::ZERO, Vec2::new(2.0, -0.5), &ring);
        assert!(d.twist.v == 0.0 && d.twist.w < 0.0, "{:?}", d.twist);
        // At the goal, standing still is fine.
        let d = p.compute(Twist::ZERO, Vec2::new(0.0, 0.0), &ring);
        assert_eq!(p.generator().trajectory(d.best_index.unwrap()).twist.v, 0.0);

        // Open space, goal dead ahead, only the heading critic: driving
        // straight ties with the stop, which comes first in sample order.
        // With a valid forward path, the robot drives.
        let critics: Vec<Box<dyn Critic>> = vec![Box::new(GoalHeadingCritic::new(1.0))];
        let mut p = DwaPlanner::with_critics(cfg, critics).unwrap();
        let d = p.compute(Twist::ZERO, Vec2::new(5.0, 0.0), &[]);
        assert!(d.twist.v > 0.0 && d.twist.w == 0.0, "{:?}", d.twist);
        // Already moving: the stop may win (it is not a stall).
        let d = p.compute(Twist::new(0.05, 0.0), Vec2::new(5.0, 0.0), &[]);
        assert_eq!(d.twist, Twist::ZERO);
    }

    #[test]
    fn non_finite_inputs_stop() {
        let mut p = DwaPlanner::new(DwaConfig::default()).unwrap();
        let d = p.compute(Twist::new(f64::NAN, 0.0), Vec2::new(1.0, 0.0), &[]);
        assert_eq!(d.twist, Twist::ZERO);
        let d = p.compute(Twist::ZERO, Vec2::new(f64::INFINITY, 0.0), &[]);
        assert_eq!((d.twist, d.n_samples), (Twist::ZERO, 0));
        assert!(p.set_control_period(-1.0).is_err());
        assert!(p.set_control_period(0.05).is_ok());
        assert_eq!(p.config().limits.dt, 0.05);
    }
}
