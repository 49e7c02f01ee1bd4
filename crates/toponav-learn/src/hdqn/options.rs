//! The meta-controller's side of [`HdqnAgent`]'s control step: when the
//! active option ends, the candidates and the meta-controller's state for
//! them, the choice of the next subgoal (with the finished option's SMDP
//! transition), and the bookkeeping of an option that ended.

use super::agent::HdqnAgent;
use super::candidates::{self, Candidate, CandidateContext};
use super::episode::ActiveOption;
use super::features::{meta_features, Category, MetaGlobal};
use super::rules::{algorithm1_slot, rescored, MetaRule};
use super::step::ODOM_GOAL_FRACTION;
use crate::rl::OptionRun;
use toponav_core::{Observation, Pose2, Twist, Vec2};
use toponav_map::NodeKind;
use toponav_nav::toponav::scan_space::scan_descriptor;

impl HdqnAgent {
    /// Whether the active option ends now: `Some(true)` reached,
    /// `Some(false)` timed out or stuck.
    pub(super) fn option_end(&mut self, p: Vec2, t: f64) -> Option<bool> {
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
        let timed_out = t - opt.started_s > opt.timeout_s;
        let stuck = t - opt.best_since_s > self.nav.stuck_timeout_s;
        (timed_out || stuck).then_some(false)
    }

    /// The candidates for the observation `obs` at `pose`.
    pub(super) fn candidates(&self, obs: &Observation, pose: Pose2) -> Vec<Candidate> {
        candidates::build(&CandidateContext {
            map: &self.ep.map,
            shaper: &self.ep.shaper,
            obs,
            pose,
            goal: self.ep.goal,
            goal_radius: self.ep.goal_radius * ODOM_GOAL_FRACTION,
            nav: &self.nav,
            robot_radius: self.dwa.limits.radius,
            max_candidates: self.cfg.max_candidates,
            candidate_radius_m: self.cfg.candidate_radius_m,
            use_map: self.cfg.use_map,
            prev_node: self.ep.prev_node,
            tried: &self.ep.tried,
            detections: &self.ep.detections,
            goal_failures: self.ep.goal_failures,
            grid: self.ep.grid.as_ref(),
        })
    }

    /// The meta-controller's state and slot mask for `cands` (the scan
    /// summary already in the scratch), into `scratch.meta_state`.
    pub(super) fn meta_state(
        &mut self,
        obs: &Observation,
        twist: Twist,
        cands: &[Candidate],
    ) -> Vec<bool> {
        let pose = obs.odom.pose;
        let use_map = self.cfg.use_map;
        let map = &self.ep.map;
        let g = MetaGlobal {
            goal_robot: pose.inverse_transform(self.ep.goal),
            twist,
            sectors: self.scratch.meta_sectors.clone(),
            nodes: if use_map { map.len() } else { 0 },
            frontiers: if use_map { map.frontier_count() } else { 0 },
            explored_m2: if use_map { map.explored_area_m2() } else { 0.0 },
            time_s: obs.time,
            last_option_failed: self.ep.last_option_failed,
        };
        meta_features(
            &g,
            cands,
            pose,
            self.ep.goal,
            &self.cfg,
            self.dwa.limits.v_max,
            self.dwa.limits.w_max,
            &self.proj,
            &mut self.scratch.meta_state,
        );
        (0..self.cfg.max_candidates)
            .map(|k| k < cands.len())
            .collect()
    }

    /// Ends the active option (if any) with `success`, stores its SMDP
    /// transition (training), lets the meta-controller choose the next
    /// subgoal and starts it. `sub_mask`: the shield's mask at this
    /// decision (the sub-controller's view for hindsight relabelling; `None`
    /// with the DWA driver, which records no decisions).
    pub(super) fn switch_option(
        &mut self,
        obs: &Observation,
        success: bool,
        twist: Twist,
        sub_mask: Option<&[bool]>,
    ) {
        let pose = obs.odom.pose;
        let p = pose.position();
        let t = if obs.time.is_finite() { obs.time } else { 0.0 };
        let finished = self.ep.option.take();
        let had_option = finished.as_ref().map(|o| o.target.category);
        if let Some(opt) = &finished {
            self.end_option(opt, success, true);
            if let (true, true, false, Some(m)) =
                (self.training, self.cfg.hindsight, success, sub_mask)
            {
                let sectors = self.scratch.sectors.clone();
                self.relabel_failed(opt, pose, &sectors, twist, m);
            }
        }
        if let Some(g) = self.ep.grid.as_mut() {
            g.prepare(pose.position());
        }
        if self.cfg.remember_openings && self.cfg.use_map {
            self.remember_openings(obs, pose, t);
        }
        let cands = self.candidates(obs, pose);
        let mask = self.meta_state(obs, twist, &cands);
        let state = &self.scratch.meta_state;
        if let Some(run) = finished.and_then(|o| o.run) {
            if self.training {
                let tr = run.finish(state.clone(), false, Some(mask.clone()));
                self.meta_observe(&tr);
            }
        }
        let ext = self.external_meta(&mask, &cands, success, pose, t);
        let state = &self.scratch.meta_state;
        let slot = if let Some(s) = ext {
            Some(s)
        } else if self.cfg.meta_rule == MetaRule::Algorithm1 {
            let goal_next = had_option.is_none_or(|_| success);
            match &self.cfg.rule_selection {
                None => Some(algorithm1_slot(&cands, goal_next)),
                Some(sel) => Some(algorithm1_slot(&rescored(&cands, sel), goal_next)),
            }
        } else if self.training {
            self.meta.act(state, Some(&mask), &mut self.explore_rng)
        } else {
            self.meta.greedy(state, Some(&mask))
        }
        .filter(|&s| s < cands.len())
        .unwrap_or(0);
        // A rule (Algorithm 1) learns nothing, in training mode too.
        let run = (self.training && self.cfg.meta_rule == MetaRule::Learned)
            .then(|| OptionRun::start(state.clone(), slot, self.meta.learner.cfg.gamma));
        let outcome = had_option.map(|_| success);
        self.trace_meta(&cands, slot, outcome, t, ext.is_some());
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
        let target = c.target_point(p, self.nav.landmark_standoff);
        let d = p.dist(target);
        let timeout_s = if d.is_finite() {
            (self.cfg.option_timeout_base_s + self.cfg.option_timeout_per_m_s * d)
                .min(self.cfg.option_timeout_s)
        } else {
            self.cfg.option_timeout_s
        };
        self.ep.subgoals.push(target);
        self.counters.options_started[c.category.index()] += 1;
        self.ep.options += 1;
        self.ep.option_reached = false;
        self.ep.book.restart_leg();
        self.ep.option = Some(ActiveOption {
            run,
            target: c,
            started_s: t,
            best_d: f64::INFINITY,
            best_since_s: t,
            decisions: 0,
            timeout_s,
            trace: Vec::new(),
        });
    }

    /// Adds the current scan's openings ([`super::openings`]) to the map as
    /// subgoal nodes, each unless a node lies within `d_thresh` of it, so
    /// that a gap seen once stays a candidate (a frontier node while the
    /// map's explored grid says its neighbourhood is unexplored) after it
    /// leaves the scan (`remember_openings`).
    fn remember_openings(&mut self, obs: &Observation, pose: Pose2, t: f64) {
        let openings = super::openings::scan_openings(
            &obs.scan,
            pose,
            self.dwa.limits.radius,
            self.nav.detection_range,
            super::candidate_pool::OPENING_JUMP_M,
            super::candidate_pool::MAX_OPENINGS,
        );
        let d = self.nav.d_thresh;
        for q in openings {
            let near = self.ep.map.nearest(q).is_some_and(|(_, dist)| dist < d);
            if !near {
                let f = vec![0.0; self.nav.map.feature_len];
                let _ = self.ep.map.add_node(NodeKind::Subgoal, q, f, t, None);
            }
        }
    }

    /// Map, exploration and counter bookkeeping of an option that ended
    /// (`record`: the outcome is a real success or failure, not a cut).
    pub(super) fn end_option(&mut self, opt: &ActiveOption, success: bool, record: bool) {
        let cat = opt.target.category;
        if record {
            if let Some(id) = opt.target.node {
                // Reached or abandoned, the node counts as visited (the
                // heuristic agent's rule: its novelty drops).
                let _ = self.ep.map.record_visit(id);
                if let Some(prev) = self.ep.prev_node.filter(|&q| q != id) {
                    let _ =
                        self.ep
                            .map
                            .record_traversal(prev, id, success, self.ep.book.driven_m());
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
}
