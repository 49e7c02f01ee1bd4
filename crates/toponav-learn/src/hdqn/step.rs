//! The control step of [`HdqnAgent`] (the `Agent::act` body): map and
//! reward bookkeeping, the sub-controller's decisions and the closing of
//! their transitions. The meta-controller's side (option ends, candidates,
//! subgoal choice) is in [`super::options`], the end of an episode in
//! [`super::episode_end`].

use super::agent::HdqnAgent;
use super::candidates::Candidate;
use super::episode::{ActiveOption, PendingDecision, TraceStep};
use super::features::{sector_ranges, sub_features, Category};
use super::rules::Driver;
use super::shield::ShieldVerdict;
use super::task_reward::TaskStep;
use crate::rl::Transition;
use toponav_core::{EpisodeStart, Observation, Pose2, Twist};
use toponav_nav::dwa::{add_elevation_obstacles, obstacles_from_scan};
use toponav_nav::reward::StepEvents;
use toponav_nav::toponav::{Exploration, MapBookkeeping};

/// While the episode runs, the agent trusts its odometry to have reached
/// the goal only within this fraction of the goal radius: odometry drifts,
/// and an agent that stopped as soon as its odometry said "within the
/// radius" sat still just outside it (true distance 0.52-0.59 m for a
/// 0.5 m radius) until the time limit in 5 of 30 validation episodes of
/// `open`. The environment, which checks the true pose, ends the episode
/// first in all but rare cases.
pub const ODOM_GOAL_FRACTION: f64 = 0.5;

/// `t` with non-finite components read as 0.
pub(super) fn clean_twist(t: Twist) -> Twist {
    let f = |x: f64| if x.is_finite() { x } else { 0.0 };
    Twist::new(f(t.v), f(t.w))
}

impl HdqnAgent {
    /// One control step (the `Agent::act` body).
    pub(super) fn step(&mut self, obs: &Observation) -> Twist {
        if !self.ep.started {
            self.begin_episode(&EpisodeStart {
                goal: obs.goal,
                goal_radius: 0.5,
                dt: 0.1,
                seed: 0,
            });
        }
        if self.ep.finished {
            return Twist::ZERO;
        }
        let pose = obs.odom.pose;
        if !pose.is_finite() || !self.ep.goal.is_finite() {
            return Twist::ZERO;
        }
        self.counters.env_steps += 1;
        let reached_goal = self.world_step(obs, None);
        self.store_last_obs(obs);
        if reached_goal {
            // As the odometry sees it, the episode is over.
            self.close_episode(Some(obs), true);
            self.ep.finished = true;
            return Twist::ZERO;
        }
        if self.cfg.driver == Driver::Dwa {
            self.rule_step(obs);
            self.ep.command = self.dwa_command(obs);
            return self.ep.command;
        }
        if self.ep.pending.is_none()
            || self.ep.since_decision >= self.ep.hold_steps
            || self.ep.option_reached
        {
            self.decide(obs);
        }
        self.ep.since_decision += 1;
        self.ep.command
    }

    pub(super) fn store_last_obs(&mut self, obs: &Observation) {
        let lo = self.ep.last_obs.get_or_insert_with(Observation::default);
        lo.time = obs.time;
        lo.scan.clone_from(&obs.scan);
        lo.odom = obs.odom;
        lo.elevation.clone_from(&obs.elevation);
        lo.goal = obs.goal;
        lo.detections.clone_from(&obs.detections);
        lo.image = None;
    }

    /// Map, visits, detections, contact and reward terms of one control
    /// step, as the heuristic agent keeps them. Returns whether the goal is
    /// reached (`reached_override`, else by odometry).
    pub(super) fn world_step(&mut self, obs: &Observation, reached_override: Option<bool>) -> bool {
        let nav = &self.nav;
        let ep = &mut self.ep;
        let pose = obs.odom.pose;
        let p = pose.position();
        let t = if obs.time.is_finite() { obs.time } else { 0.0 };
        if let Some(g) = ep.grid.as_mut() {
            g.observe(pose, obs, t);
        }
        // Distance, U(s) before marking, frontiers reached, explored area,
        // visits: the heuristic agent's bookkeeping.
        let Exploration {
            uncertainty,
            frontiers_reached,
            explored_gain_m2: gain,
        } = ep
            .book
            .step(&mut ep.map, pose, nav.sensing_radius, nav.visit_radius);
        // Every detection of a new frame goes through IsNewNode.
        let mut new_subgoals = std::mem::take(&mut ep.pending_new_subgoals);
        if ep.book.new_detection_frame(obs) {
            ep.detections.clear();
            for d in &obs.detections.items {
                if !MapBookkeeping::usable(d, nav.min_detection_score) {
                    continue;
                }
                let pos = toponav_map::landmark_position(pose, d.bearing, d.range);
                if !pos.is_finite() {
                    continue;
                }
                if let Ok(o) = ep.map.observe_landmark(pos, &d.feature, t, None) {
                    new_subgoals += o.is_new() as u32;
                    ep.detections.push((pos, d.feature.clone()));
                }
            }
        }
        // The subgoal reached (a milestone).
        let mut milestone = false;
        let mut first_milestone = false;
        if let Some(opt) = &ep.option {
            if !ep.option_reached
                && opt.target.category != Category::Goal
                && opt.target.reached(p, nav, ep.goal_radius)
            {
                ep.option_reached = true;
                milestone = true;
                first_milestone = opt.target.node.is_none_or(|id| ep.reached_nodes.insert(id));
            }
        }
        let new_hit = ep.book.new_contact(obs, self.dwa.limits.radius);
        let reached_goal =
            reached_override.unwrap_or(p.dist(ep.goal) <= ep.goal_radius * ODOM_GOAL_FRACTION);
        let selected = ep.pending_selected.take();
        let terms = ep.shaper.step(&StepEvents {
            time_s: t,
            pose,
            reached_goal,
            reached_milestone: milestone,
            new_subgoals,
            frontier_nodes_reached: frontiers_reached,
            total_nodes: ep.map.len(),
            explored_area_gain_m2: gain,
            total_area_m2: nav.area_total_m2,
            uncertainty,
            selected_subgoal: selected.as_deref(),
            hit_obstacle: new_hit,
        });
        ep.acc_meta += ep.task.step(
            &self.cfg.task_reward,
            &nav.reward,
            &terms,
            TaskStep {
                dt: ep.dt,
                reached_goal,
                first_milestone,
            },
        );
        if terms.r_ex.is_finite() {
            ep.acc_extrinsic += terms.r_ex;
        }
        if new_hit {
            ep.acc_hits += 1;
            self.counters.collisions += 1;
        }
        reached_goal
    }

    /// Scan and elevation obstacle points (robot frame) into the scratch.
    pub(super) fn fill_obstacles(&mut self, obs: &Observation) {
        let o = &mut self.scratch.obstacles;
        o.clear();
        obstacles_from_scan(&obs.scan, o);
        add_elevation_obstacles(&obs.elevation, o);
        sector_ranges(
            o,
            self.cfg.scan_sectors,
            self.cfg.scan_clip_m,
            &mut self.scratch.sectors,
        );
        sector_ranges(
            o,
            self.cfg.meta_scan_sectors,
            self.cfg.scan_clip_m,
            &mut self.scratch.meta_sectors,
        );
    }

    /// The shield's verdict (all allowed when the shield is off).
    pub(super) fn shield_mask(&mut self, twist: Twist) -> ShieldVerdict {
        let n = self.cfg.primitives.len();
        if !self.cfg.shield {
            return ShieldVerdict {
                allowed: vec![true; n],
                all_masked: false,
                masked: 0,
            };
        }
        self.shield
            .check(twist, &self.cfg.primitives, &self.scratch.obstacles)
    }

    /// A decision: close the pending transition, switch options when due,
    /// pick the primitive.
    fn decide(&mut self, obs: &Observation) {
        let pose = obs.odom.pose;
        let p = pose.position();
        let t = if obs.time.is_finite() { obs.time } else { 0.0 };
        let twist = clean_twist(obs.odom.twist);
        self.fill_obstacles(obs);
        let verdict = self.shield_mask(twist);
        if verdict.masked > 0 {
            self.counters.shield_masked_decisions += 1;
            self.ep.shield_masked += 1;
        }
        if verdict.all_masked {
            self.counters.shield_all_masked += 1;
        }
        self.close_decision(pose, twist, &verdict.allowed, false);
        if self.cfg.hierarchy && !self.probing() {
            let end = self.option_end(p, t);
            if self.ep.option.is_none() || end.is_some() {
                self.switch_option(obs, end.unwrap_or(false), twist, Some(&verdict.allowed));
            }
        } else if self.ep.option.is_none() {
            let goal = Candidate::goal(self.ep.goal);
            self.ep.option = Some(ActiveOption {
                run: None,
                target: goal,
                started_s: t,
                best_d: f64::INFINITY,
                best_since_s: t,
                decisions: 0,
                timeout_s: f64::INFINITY,
                trace: Vec::new(),
            });
        }
        let Some(opt) = self.ep.option.as_ref() else {
            return;
        };
        let category = opt.target.category;
        let target = opt.target.target_point(p, self.nav.landmark_standoff);
        let rel = pose.inverse_transform(target);
        sub_features(
            &self.scratch.sectors,
            rel,
            twist,
            self.dwa.limits.v_max,
            self.dwa.limits.w_max,
            &mut self.scratch.sub_state,
        );
        let fallback = verdict.allowed.iter().position(|&a| a).unwrap_or(0);
        let ext = self.external_sub(&verdict.allowed, rel, category, pose, t);
        let mask = &verdict.allowed;
        let state = &self.scratch.sub_state;
        let a = if let Some(a) = ext {
            Some(a)
        } else if self.training {
            let eps = self.sub_exploration(category);
            self.sub
                .act_with_epsilon(state, Some(mask), eps, &mut self.explore_rng)
        } else {
            self.sub.greedy(state, Some(mask))
        }
        .unwrap_or(fallback);
        let d_start = if rel.is_finite() { rel.norm() } else { 0.0 };
        let phi_start = self.cfg.task_reward.potential(self.ep.distance_to_go(p));
        if self.training && self.cfg.hindsight && self.cfg.hierarchy {
            if let Some(opt) = self.ep.option.as_mut() {
                opt.trace.push(TraceStep {
                    sectors: self.scratch.sectors.clone(),
                    pose,
                    twist,
                    action: a,
                    mask: verdict.allowed.clone(),
                });
            }
        }
        self.ep.pending = Some(PendingDecision {
            state: state.clone(),
            action: a,
            d_start,
            phi_start,
        });
        let prim = self.cfg.primitives[a];
        self.ep.command = Twist::new(prim[0], prim[1]);
        if self.trace.is_some() {
            self.trace_sub(a, self.ep.command, &verdict.allowed, target);
        }
        self.ep.since_decision = 0;
        self.counters.decisions += 1;
        self.ep.decisions += 1;
        if self.training
            && self.cfg.hierarchy
            && self.cfg.meta_replay_ratio == 0.0
            && self
                .counters
                .decisions
                .is_multiple_of(self.cfg.meta_update_every as u64)
        {
            if let Some(s) = self.meta.update(&mut self.learn_rng) {
                self.counters.meta_loss.push(s.loss);
            }
        }
    }

    /// Closes the pending sub-controller decision with the observation at
    /// `pose` (its scan summary already in the scratch): intrinsic reward,
    /// the transition (training), the option's reward for the decision.
    /// `goal_reached` ends the episode (terminal).
    pub(super) fn close_decision(
        &mut self,
        pose: Pose2,
        twist: Twist,
        next_mask: &[bool],
        goal_reached: bool,
    ) {
        let hits = std::mem::take(&mut self.ep.acc_hits);
        let mut acc = std::mem::take(&mut self.ep.acc_meta);
        let extrinsic = std::mem::take(&mut self.ep.acc_extrinsic);
        let Some(pend) = self.ep.pending.take() else {
            return;
        };
        let p = pose.position();
        let to_go = self.ep.distance_to_go(p);
        let Some(opt) = self.ep.option.as_mut() else {
            return;
        };
        let target = opt.target.target_point(p, self.nav.landmark_standoff);
        let d_now = p.dist(target);
        let d_now = if d_now.is_finite() {
            d_now
        } else {
            pend.d_start
        };
        let reached =
            self.ep.option_reached || (opt.target.category == Category::Goal && goal_reached);
        // Potential-based goal progress (Phi = 0 at the goal, terminal).
        let phi_now = if goal_reached {
            0.0
        } else {
            self.cfg.task_reward.potential(to_go)
        };
        // The discount of the learner the shaping is paid to (the flat
        // learner's own, the meta-controller's otherwise), so that it is
        // potential-based for that learner's return.
        let gamma = if self.cfg.hierarchy {
            self.meta.learner.cfg.gamma
        } else {
            self.sub.cfg.gamma
        };
        let shaping = gamma as f64 * phi_now - pend.phi_start;
        if shaping.is_finite() {
            acc += shaping;
            self.ep.task.add_progress(shaping);
        }
        let ic = &self.cfg.intrinsic;
        let mut r = -ic.step_cost + ic.progress_weight * (pend.d_start - d_now);
        if reached {
            r += ic.reach_bonus;
        }
        r += ic.collision_weight * self.nav.reward.r_obstacle * hits as f64;
        if !self.cfg.hierarchy {
            // The flat variants: the meta-controller's reward of the same
            // trajectory, or (`dqn`) the sparse extrinsic reward alone.
            r = if self.cfg.extrinsic_only {
                extrinsic
            } else {
                acc
            };
        }
        if let Some(run) = opt.run.as_mut() {
            run.add(acc as f32);
        }
        let ext = &mut self.ep.ext;
        ext.sub += r;
        ext.meta += acc;
        ext.decisions += 1;
        ext.subgoal_reached = reached;
        opt.decisions += 1;
        if self.training {
            sub_features(
                &self.scratch.sectors,
                pose.inverse_transform(target),
                twist,
                self.dwa.limits.v_max,
                self.dwa.limits.w_max,
                &mut self.scratch.sub_next,
            );
            let tr = Transition {
                state: pend.state,
                action: pend.action,
                reward: r as f32,
                next_state: self.scratch.sub_next.clone(),
                steps: 1,
                done: reached || goal_reached,
                next_mask: Some(next_mask.to_vec()),
            };
            self.sub.observe(&tr);
            if let Some(s) = self.sub.train_step(&mut self.learn_rng) {
                self.counters.sub_loss.push(s.loss);
            }
        }
    }
}
