//! The control step of [`HdqnAgent`]: map and reward bookkeeping, the
//! decisions of both levels, and the closing of transitions.

use super::agent::{ActiveOption, HdqnAgent, PendingDecision};
use super::candidates::{self, Candidate, CandidateContext};
use super::features::{meta_features, sector_ranges, sub_features, Category, MetaGlobal};
use super::shield::ShieldVerdict;
use crate::rl::{OptionRun, Transition};
use toponav_core::{EpisodeStart, Observation, Pose2, Twist, Vec2};
use toponav_map::NodeKind;
use toponav_nav::dwa::{add_elevation_obstacles, arc_pose, obstacles_from_scan};
use toponav_nav::reward::StepEvents;
use toponav_nav::toponav::scan_space::scan_descriptor;

/// Slack on the goal radius when the end of an episode is judged from
/// the odometry alone (the environment checks the ground-truth pose),
/// metres.
pub const REACH_TOLERANCE_M: f64 = 0.1;

/// While the episode runs, the agent trusts its odometry to have reached
/// the goal only within this fraction of the goal radius: odometry drifts,
/// and an agent that stopped as soon as its odometry said "within the
/// radius" sat still just outside it (true distance 0.52-0.59 m for a
/// 0.5 m radius) until the time limit in 5 of 30 validation episodes of
/// `open`. The environment, which checks the true pose, ends the episode
/// first in all but rare cases.
pub const ODOM_GOAL_FRACTION: f64 = 0.5;

fn clean_twist(t: Twist) -> Twist {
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
        if self.ep.pending.is_none()
            || self.ep.since_decision >= self.ep.hold_steps
            || self.ep.option_reached
        {
            self.decide(obs);
        }
        self.ep.since_decision += 1;
        self.ep.command
    }

    fn store_last_obs(&mut self, obs: &Observation) {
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
        if let Some(lp) = ep.last_pose {
            ep.driven_m += lp.position().dist(p);
        }
        ep.last_pose = Some(pose);
        // U(s) before marking, then the frontiers reached.
        let r = nav.sensing_radius;
        let uncertainty = ep.map.unexplored_fraction(p, r);
        let frontiers_reached = ep
            .map
            .mark_explored(p, r)
            .map(|v| v.len() as u32)
            .unwrap_or(0);
        let explored = ep.map.explored_area_m2();
        let gain = explored - ep.last_explored_m2;
        ep.last_explored_m2 = explored;
        let now: std::collections::HashSet<u32> =
            ep.map.within(p, nav.visit_radius).into_iter().collect();
        for &id in now.difference(&ep.near) {
            let _ = ep.map.record_visit(id);
        }
        ep.near = now;
        // Every detection of a new frame goes through IsNewNode.
        let mut new_subgoals = std::mem::take(&mut ep.pending_new_subgoals);
        if ep.last_det_seq != Some(obs.detections.header.seq) {
            ep.last_det_seq = Some(obs.detections.header.seq);
            ep.detections.clear();
            for d in &obs.detections.items {
                if !(d.score >= nav.min_detection_score as f32
                    && d.range.is_finite()
                    && d.bearing.is_finite())
                {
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
        if let Some(opt) = &ep.option {
            if !ep.option_reached
                && opt.target.category != Category::Goal
                && opt.target.reached(p, nav, ep.goal_radius)
            {
                ep.option_reached = true;
                milestone = true;
            }
        }
        let hit = obs.scan.min_range() < (self.dwa.robot_radius + 0.03) as f32;
        let new_hit = hit && !ep.in_contact;
        ep.in_contact = hit;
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
        if terms.total.is_finite() {
            ep.acc_meta += self.cfg.meta_shaped_weight * terms.total;
        }
        if terms.r_ex.is_finite() {
            ep.acc_extrinsic += terms.r_ex;
        }
        if reached_goal {
            ep.acc_meta += self.cfg.meta_goal_bonus;
        }
        if new_hit {
            ep.acc_hits += 1;
            self.counters.collisions += 1;
        }
        reached_goal
    }

    /// Scan and elevation obstacle points (robot frame) into the scratch.
    fn fill_obstacles(&mut self, obs: &Observation) {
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
    fn shield_mask(&mut self, twist: Twist) -> ShieldVerdict {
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
        if self.cfg.hierarchy {
            let end = self.option_end(p, t);
            if self.ep.option.is_none() || end.is_some() {
                self.switch_option(obs, end.unwrap_or(false), twist);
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
            self.dwa.v_max,
            self.dwa.w_max,
            &mut self.scratch.sub_state,
        );
        let mask = &verdict.allowed;
        let fallback = mask.iter().position(|&a| a).unwrap_or(0);
        let state = &self.scratch.sub_state;
        let a = if self.training {
            let eps = if self.cfg.hierarchy {
                self.goal_eps.epsilon(category.index())
            } else {
                self.sub.epsilon()
            };
            self.sub
                .act_with_epsilon(state, Some(mask), eps, &mut self.explore_rng)
        } else {
            self.sub.greedy(state, Some(mask))
        }
        .unwrap_or(fallback);
        let d_start = if rel.is_finite() { rel.norm() } else { 0.0 };
        self.ep.pending = Some(PendingDecision {
            state: state.clone(),
            action: a,
            d_start,
        });
        let prim = self.cfg.primitives[a];
        self.ep.command = Twist::new(prim[0], prim[1]);
        self.ep.since_decision = 0;
        self.counters.decisions += 1;
        self.ep.decisions += 1;
        if self.training
            && self.cfg.hierarchy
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
    fn close_decision(
        &mut self,
        pose: Pose2,
        twist: Twist,
        next_mask: &[bool],
        goal_reached: bool,
    ) {
        let hits = std::mem::take(&mut self.ep.acc_hits);
        let acc = std::mem::take(&mut self.ep.acc_meta);
        let extrinsic = std::mem::take(&mut self.ep.acc_extrinsic);
        let Some(pend) = self.ep.pending.take() else {
            return;
        };
        let Some(opt) = self.ep.option.as_mut() else {
            return;
        };
        let p = pose.position();
        let target = opt.target.target_point(p, self.nav.landmark_standoff);
        let d_now = p.dist(target);
        let d_now = if d_now.is_finite() {
            d_now
        } else {
            pend.d_start
        };
        let reached =
            self.ep.option_reached || (opt.target.category == Category::Goal && goal_reached);
        let ic = &self.cfg.intrinsic;
        let mut r = -ic.step_cost + ic.progress_weight * (pend.d_start - d_now);
        if reached {
            r += ic.reach_bonus;
        }
        r += ic.collision_weight * self.nav.reward.r_obstacle * hits as f64;
        if !self.cfg.hierarchy {
            // The flat variants: the meta-controller's reward too, or
            // (`dqn`) the sparse extrinsic reward alone.
            r = if self.cfg.extrinsic_only {
                extrinsic
            } else {
                r + acc
            };
        }
        if let Some(run) = opt.run.as_mut() {
            run.add(acc as f32);
        }
        opt.decisions += 1;
        if self.training {
            sub_features(
                &self.scratch.sectors,
                pose.inverse_transform(target),
                twist,
                self.dwa.v_max,
                self.dwa.w_max,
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

    /// Whether the active option ends now: `Some(true)` reached,
    /// `Some(false)` timed out or stuck.
    fn option_end(&mut self, p: Vec2, t: f64) -> Option<bool> {
        let standoff = self.nav.landmark_standoff;
        let opt = self.ep.option.as_mut()?;
        if self.ep.option_reached {
            return Some(true);
        }
        let d = p.dist(opt.target.target_point(p, standoff));
        if d < opt.best_d - self.nav.stuck_progress_m {
            opt.best_d = d;
            opt.best_since_s = t;
        }
        let timed_out = t - opt.started_s > self.cfg.option_timeout_s;
        let stuck = t - opt.best_since_s > self.nav.stuck_timeout_s;
        (timed_out || stuck).then_some(false)
    }

    /// The candidates for the observation `obs` at `pose`.
    fn candidates(&self, obs: &Observation, pose: Pose2) -> Vec<Candidate> {
        candidates::build(&CandidateContext {
            map: &self.ep.map,
            shaper: &self.ep.shaper,
            obs,
            pose,
            goal: self.ep.goal,
            goal_radius: self.ep.goal_radius * ODOM_GOAL_FRACTION,
            nav: &self.nav,
            robot_radius: self.dwa.robot_radius,
            max_candidates: self.cfg.max_candidates,
            candidate_radius_m: self.cfg.candidate_radius_m,
            use_map: self.cfg.use_map,
            prev_node: self.ep.prev_node,
            tried: &self.ep.tried,
            detections: &self.ep.detections,
            goal_failures: self.ep.goal_failures,
        })
    }

    /// The meta-controller's state and slot mask for `cands` (the scan
    /// summary already in the scratch), into `scratch.meta_state`.
    fn meta_state(&mut self, obs: &Observation, twist: Twist, cands: &[Candidate]) -> Vec<bool> {
        let pose = obs.odom.pose;
        let use_map = self.cfg.use_map;
        let map = &self.ep.map;
        let g = MetaGlobal {
            goal_robot: pose.inverse_transform(self.ep.goal),
            twist,
            sectors: self.scratch.meta_sectors.clone(),
            nodes: if use_map { map.len() } else { 0 },
            frontiers: if use_map { map.frontiers().len() } else { 0 },
            explored_fraction: if use_map {
                map.explored_area_m2() / self.nav.area_total_m2
            } else {
                0.0
            },
            time_s: obs.time,
            last_option_failed: self.ep.last_option_failed,
        };
        meta_features(
            &g,
            cands,
            pose,
            self.ep.goal,
            &self.cfg,
            self.dwa.v_max,
            self.dwa.w_max,
            &self.proj,
            &mut self.scratch.meta_state,
        );
        (0..self.cfg.max_candidates)
            .map(|k| k < cands.len())
            .collect()
    }

    /// Ends the active option (if any) with `success`, stores its SMDP
    /// transition (training), lets the meta-controller choose the next
    /// subgoal and starts it.
    fn switch_option(&mut self, obs: &Observation, success: bool, twist: Twist) {
        let pose = obs.odom.pose;
        let p = pose.position();
        let t = if obs.time.is_finite() { obs.time } else { 0.0 };
        let finished = self.ep.option.take();
        if let Some(opt) = &finished {
            self.end_option(opt, success, true);
        }
        let cands = self.candidates(obs, pose);
        let mask = self.meta_state(obs, twist, &cands);
        let state = &self.scratch.meta_state;
        if let Some(run) = finished.and_then(|o| o.run) {
            if self.training {
                self.meta
                    .observe(&run.finish(state.clone(), false, Some(mask.clone())));
            }
        }
        let slot = if self.training {
            self.meta.act(state, Some(&mask), &mut self.explore_rng)
        } else {
            self.meta.greedy(state, Some(&mask))
        }
        .filter(|&s| s < cands.len())
        .unwrap_or(0);
        let run = self
            .training
            .then(|| OptionRun::start(state.clone(), slot, self.meta.learner.cfg.gamma));
        let mut c = cands
            .into_iter()
            .nth(slot)
            .expect("slot within the candidates");
        if c.node.is_none() && c.category == Category::Generated {
            let f = scan_descriptor(&obs.scan, self.nav.map.feature_len);
            if let Ok(id) = self
                .ep
                .map
                .add_node(NodeKind::Subgoal, c.anchor, f.clone(), t, None)
            {
                c.node = Some(id);
                c.feature = f;
                self.ep.generated += 1;
                self.ep.pending_new_subgoals += 1;
            }
        }
        if c.landmark {
            self.ep.landmark_subgoals += 1;
        }
        if c.category != Category::Goal && !c.feature.is_empty() {
            self.ep.pending_selected = Some(c.feature.clone());
        }
        if let Some(id) = c.node {
            self.ep.tried.insert(id);
        }
        self.ep
            .subgoals
            .push(c.target_point(p, self.nav.landmark_standoff));
        self.counters.options_started[c.category.index()] += 1;
        self.ep.options += 1;
        self.ep.option_reached = false;
        self.ep.driven_m = 0.0;
        self.ep.option = Some(ActiveOption {
            run,
            target: c,
            started_s: t,
            best_d: f64::INFINITY,
            best_since_s: t,
            decisions: 0,
        });
    }

    /// Map, exploration and counter bookkeeping of an option that ended
    /// (`record`: the outcome is a real success or failure, not a cut).
    fn end_option(&mut self, opt: &ActiveOption, success: bool, record: bool) {
        let cat = opt.target.category;
        if record {
            if let Some(id) = opt.target.node {
                // Reached or abandoned, the node counts as visited (the
                // heuristic agent's rule: its novelty drops).
                let _ = self.ep.map.record_visit(id);
                if let Some(prev) = self.ep.prev_node.filter(|&q| q != id) {
                    let _ = self
                        .ep
                        .map
                        .record_traversal(prev, id, success, self.ep.driven_m);
                }
                if success {
                    self.ep.prev_node = Some(id);
                }
            }
            if self.training && self.cfg.hierarchy {
                self.goal_eps.record(cat.index(), success);
            }
            self.ep.last_option_failed = !success;
            if !success && cat == Category::Goal {
                self.ep.goal_failures += 1;
            }
        }
        if success {
            self.counters.options_succeeded[cat.index()] += 1;
            self.ep.options_reached += 1;
        }
    }

    /// Ends the episode for the learner: closes the pending decision and
    /// option (terminal when `reached_goal`, else a bootstrapped time-out)
    /// with `final_obs` as the last observation, when given (its step's
    /// map and reward bookkeeping is done here), else with the last one
    /// seen. `reached_goal`: what the environment said; `None` = judge by
    /// the odometry (with `final_obs`), or predict it from the last pose
    /// and command over one control period (without). Idempotent; `reset`
    /// calls it too.
    pub fn end_episode(&mut self, final_obs: Option<&Observation>, reached_goal: Option<bool>) {
        if !self.ep.started || self.ep.finished {
            return;
        }
        match final_obs {
            Some(obs) if obs.odom.pose.is_finite() => {
                let reached = self.world_step(obs, reached_goal);
                self.store_last_obs(obs);
                self.close_episode(Some(obs), reached);
            }
            _ => {
                let reached = reached_goal.unwrap_or_else(|| self.predicted_reach());
                if reached {
                    let rc = &self.nav.reward;
                    self.ep.acc_meta +=
                        self.cfg.meta_shaped_weight * rc.weight_extrinsic * rc.r_goal
                            + self.cfg.meta_goal_bonus;
                }
                self.close_episode(None, reached);
            }
        }
        self.ep.finished = true;
    }

    /// Whether the last pose, driven one control period with the last
    /// command under the acceleration limits, is within the goal radius
    /// (plus [`REACH_TOLERANCE_M`] for odometry drift).
    fn predicted_reach(&self) -> bool {
        let Some(o) = &self.ep.last_obs else {
            return false;
        };
        let dt = self.ep.dt;
        let cur = clean_twist(o.odom.twist);
        let cmd = self.ep.command;
        let (dv, dw) = (self.dwa.acc_v * dt, self.dwa.acc_w * dt);
        let v = cmd.v.clamp(cur.v - dv, cur.v + dv);
        let w = cmd.w.clamp(cur.w - dw, cur.w + dw);
        let next = o.odom.pose.compose(&arc_pose(v, w, dt));
        let r = self.ep.goal_radius + REACH_TOLERANCE_M;
        o.odom.pose.position().dist(self.ep.goal) <= r || next.position().dist(self.ep.goal) <= r
    }

    /// Closes the pending decision and the active option at the end of the
    /// episode (see [`HdqnAgent::end_episode`]).
    pub(super) fn close_episode(&mut self, obs: Option<&Observation>, reached_goal: bool) {
        if self.ep.pending.is_none() && self.ep.option.is_none() {
            return;
        }
        let owned;
        let obs = match obs {
            Some(o) => o,
            None => match self.ep.last_obs.take() {
                Some(o) => {
                    owned = o;
                    &owned
                }
                None => {
                    self.ep.pending = None;
                    self.ep.option = None;
                    return;
                }
            },
        };
        let pose = obs.odom.pose;
        let twist = clean_twist(obs.odom.twist);
        self.fill_obstacles(obs);
        let verdict = self.shield_mask(twist);
        self.close_decision(pose, twist, &verdict.allowed, reached_goal);
        if let Some(opt) = self.ep.option.take() {
            let own =
                self.ep.option_reached || (opt.target.category == Category::Goal && reached_goal);
            // A cut option (time limit, or the goal reached on the way to
            // another subgoal) is neither a success nor a failure of its own.
            self.end_option(&opt, own, own);
            if let (true, true, Some(run)) = (self.training, self.cfg.hierarchy, opt.run) {
                let cands = self.candidates(obs, pose);
                let mask = self.meta_state(obs, twist, &cands);
                let next = self.scratch.meta_state.clone();
                self.meta
                    .observe(&run.finish(next, reached_goal, Some(mask)));
            }
        }
    }
}
