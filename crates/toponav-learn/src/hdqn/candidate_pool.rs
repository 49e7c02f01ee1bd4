//! The meta-controller's subgoal candidates ([`Candidate`]), in slot order
//! ([`build`]).
//!
//! Slot 0 is always the final goal. The others come from the sources
//! below; each source's best by Algorithm 1's score `w_N N(l) + w_GD
//! GD(l)` gets a slot first, then the remaining slots alternate between
//! the highest score and the fewest visits around (see `allocate`), so
//! the candidates are not cut by Euclidean goal-directedness alone (that
//! dropped exactly the away-from-goal points needed to leave a U-shaped
//! dead end). The sources:
//! - Algorithm 2's generated subgoal: toward the goal at the detection
//!   range (or the goal distance), pulled back to the free space the scan
//!   shows, when the goal is farther than `d_thresh`;
//! - with the map: its landmark and subgoal nodes within
//!   `candidate_radius_m` (frontier nodes are those next to unexplored
//!   space); without it: the landmarks of the current detection frame;
//! - openings of the current scan ([`super::openings`]): the LiDAR's
//!   frontier, where a beam runs on past its neighbour's wall (the gap in
//!   a barrier); without the map too, since they come from the scan alone;
//! - free directions (the heuristic agent's escape directions):
//!   `escape_directions` points at half the detection range, pulled back
//!   to free space, whose novelty counts the visits around them. They let
//!   the meta-controller leave a dead end where no landmark is in sight.
//!
//! Candidates the robot has already reached (within the reach radius) are
//! left out, and so is a point within two subgoal radii of one already in
//! the list. Each candidate also carries whether the scan sees it and the
//! visits around it (features of its slot).

use super::candidates::{Candidate, EdgeInfo, Source};
use super::features::Category;
use super::grid_memory::GridMemory;
use super::openings::{line_of_sight, scan_openings};
use std::collections::HashSet;
use toponav_core::{Observation, Pose2, Vec2};
use toponav_map::{NodeKind, TopoMap};
use toponav_nav::reward::RewardShaper;
use toponav_nav::toponav::scan_space::free_point;
use toponav_nav::TopoNavAgentConfig;

/// What [`build`] looks at.
pub struct CandidateContext<'a> {
    /// The agent's map.
    pub map: &'a TopoMap,
    /// The reward shaper (its state visit counts give free directions their novelty).
    pub shaper: &'a RewardShaper,
    /// The current observation.
    pub obs: &'a Observation,
    /// Robot pose, odom frame.
    pub pose: Pose2,
    /// Goal, odom frame.
    pub goal: Vec2,
    /// Goal radius, metres.
    pub goal_radius: f64,
    /// Agent settings (Algorithm 1 weights, ranges, radii).
    pub nav: &'a TopoNavAgentConfig,
    /// Robot radius, metres.
    pub robot_radius: f64,
    /// Slots.
    pub max_candidates: usize,
    /// Map nodes farther than this are left out, metres.
    pub candidate_radius_m: f64,
    /// Use the map (nodes, visits, frontiers, edges).
    pub use_map: bool,
    /// The last reached node (edges start there).
    pub prev_node: Option<u32>,
    /// Nodes that were subgoals this episode.
    pub tried: &'a HashSet<u32>,
    /// Landmarks of the current detection frame: odom position, feature
    /// (used without the map).
    pub detections: &'a [(Vec2, Vec<f32>)],
    /// Options toward the goal that failed this episode: the goal's
    /// `visits` (so `N(goal)` falls with each failure) and `tried` flag.
    pub goal_failures: u32,
    /// The occupancy grid's goal field (`toponav-grid` only): the grid
    /// path's candidate, and goal-directedness through the grid.
    pub grid: Option<&'a GridMemory>,
}

/// Height of the range jump that makes an opening, metres
/// ([`scan_openings`]). Ours: 1.5 m (more than a robot length).
pub const OPENING_JUMP_M: f64 = 1.5;
/// Openings of the current scan offered as candidates (widest first). Ours: 4.
pub const MAX_OPENINGS: usize = 4;

/// The candidates in slot order (see the module documentation); never
/// empty (slot 0 is the goal).
pub fn build(ctx: &CandidateContext<'_>) -> Vec<Candidate> {
    let p = ctx.pose.position();
    let sel = &ctx.nav.selection;
    let nav = ctx.nav;
    let mut goal = Candidate::point(
        Category::Goal,
        ctx.goal,
        ctx.goal_failures,
        p,
        ctx.goal,
        sel,
    );
    goal.tried = ctx.goal_failures > 0;
    goal.source = Source::Goal;
    let mut out = vec![goal];
    let mut pool: Vec<Candidate> = Vec::new();
    let visits = |q: Vec2| if ctx.use_map { area_visits(ctx, q) } else { 0 };
    // A generated point: the farthest free point of the scan toward `dir`,
    // at most `reach` metres away.
    let generated = |dir: f64, reach: f64, source: Source| {
        free_point(&ctx.obs.scan, ctx.pose, dir, reach, ctx.robot_radius).map(|q| {
            let mut c = Candidate::point(Category::Generated, q, visits(q), p, ctx.goal, sel);
            c.source = source;
            c
        })
    };
    let dg = p.dist(ctx.goal);
    if dg > nav.d_thresh {
        pool.extend(generated(
            (ctx.goal - p).angle(),
            nav.detection_range.min(dg),
            Source::TowardGoal,
        ));
    }
    if ctx.use_map {
        map_nodes(ctx, &mut pool);
    } else {
        for (q, f) in ctx.detections {
            let mut c = Candidate::point(Category::Landmark, *q, 0, p, ctx.goal, sel);
            c.landmark = true;
            c.feature = f.clone();
            c.source = Source::Node;
            pool.push(c);
        }
    }
    let openings = scan_openings(
        &ctx.obs.scan,
        ctx.pose,
        ctx.robot_radius,
        nav.detection_range,
        OPENING_JUMP_M,
        MAX_OPENINGS,
    );
    for q in openings {
        let mut c = Candidate::point(Category::Frontier, q, visits(q), p, ctx.goal, sel);
        c.frontier = true;
        c.source = Source::Opening;
        pool.push(c);
    }
    let k = nav.escape_directions;
    for i in 0..k {
        let a = i as f64 * std::f64::consts::TAU / k as f64;
        pool.extend(generated(a, nav.detection_range * 0.5, Source::Escape));
    }
    if let Some(grid) = ctx.grid {
        if let Some(q) = grid.path_point(ctx.obs, ctx.pose, nav.detection_range) {
            let mut c = Candidate::point(Category::Generated, q, 0, p, ctx.goal, sel);
            c.source = Source::GridPath;
            pool.push(c);
        }
        for c in &mut pool {
            c.set_goal_directedness(grid.goal_directedness(p, c.anchor), sel);
        }
        out[0].set_goal_directedness(grid.goal_straightness(p), sel);
    }
    allocate(ctx, pool, &mut out);
    for c in &mut out {
        if let Some(n) = c.node.and_then(|id| ctx.map.node(id)) {
            c.feature.clone_from(&n.feature);
        }
        c.line_of_sight = line_of_sight(&ctx.obs.scan, ctx.pose, c.anchor);
        // Generated points and openings got theirs when made; a node's
        // slot feature is the visits around it, not its own count.
        if c.source == Source::Node {
            c.area_visits = visits(c.anchor);
        }
    }
    out
}

/// The map's landmark and subgoal nodes within `candidate_radius_m`.
fn map_nodes(ctx: &CandidateContext<'_>, pool: &mut Vec<Candidate>) {
    let p = ctx.pose.position();
    // The spatial hash with a hair of slack, then the exact test below:
    // the same nodes in the same order as a pass over every node.
    let r = ctx.candidate_radius_m;
    for n in ctx.map.nodes_within(p, r + 1e-9 * (1.0 + r.abs())) {
        if !matches!(n.kind, NodeKind::Landmark | NodeKind::Subgoal) {
            continue;
        }
        if n.position.dist(p) > ctx.candidate_radius_m {
            continue;
        }
        let category = if n.frontier {
            Category::Frontier
        } else if n.kind == NodeKind::Landmark {
            Category::Landmark
        } else {
            Category::Generated
        };
        let edge = ctx
            .prev_node
            .and_then(|a| ctx.map.edge(a, n.id))
            .map(|e| EdgeInfo {
                attempts: e.attempts,
                successes: e.successes,
                traversable: e.traversable,
            });
        let mut c = Candidate::point(
            category,
            n.position,
            n.visits,
            p,
            ctx.goal,
            &ctx.nav.selection,
        );
        c.node = Some(n.id);
        c.landmark = n.kind == NodeKind::Landmark;
        c.frontier = n.frontier;
        c.edge = edge;
        c.tried = ctx.tried.contains(&n.id);
        c.source = Source::Node;
        pool.push(c);
    }
}

/// Fills `out` (the goal already in slot 0) from `pool`: first the best
/// candidate (by Algorithm 1's score) of each source, so that no source is
/// crowded out by Euclidean goal-directedness; then the rest, alternating
/// between the highest score and the highest novelty (fewest visits
/// around, then score), so that the away-from-goal points needed to leave
/// a dead end keep their slots. Reached points, non-finite ones and
/// node-less points within two subgoal radii of one already in are left
/// out.
fn allocate(ctx: &CandidateContext<'_>, mut pool: Vec<Candidate>, out: &mut Vec<Candidate>) {
    let p = ctx.pose.position();
    // Highest score first; the sort is stable, so ties keep the order above.
    pool.sort_by(|a, b| b.score.total_cmp(&a.score));
    let mut by_novelty: Vec<usize> = (0..pool.len()).collect();
    by_novelty.sort_by(|&a, &b| {
        (pool[a].area_visits.cmp(&pool[b].area_visits))
            .then(pool[b].score.total_cmp(&pool[a].score))
    });
    let gap = 2.0 * ctx.nav.subgoal_radius;
    let mut taken = vec![false; pool.len()];
    let fits = |c: &Candidate, out: &[Candidate]| {
        !c.reached(p, ctx.nav, ctx.goal_radius)
            && c.anchor.is_finite()
            && (c.node.is_some() || out.iter().all(|o| o.anchor.dist(c.anchor) >= gap))
    };
    for src in [
        Source::TowardGoal,
        Source::GridPath,
        Source::Opening,
        Source::Node,
        Source::Escape,
    ] {
        if out.len() >= ctx.max_candidates {
            return;
        }
        if let Some(i) =
            (0..pool.len()).find(|&i| !taken[i] && pool[i].source == src && fits(&pool[i], out))
        {
            taken[i] = true;
            out.push(pool[i].clone());
        }
    }
    // Both orders hold every index, so when one runs dry every candidate
    // has been taken.
    let mut by_score = 0..pool.len();
    let mut by_novelty = by_novelty.into_iter();
    let mut novelty_turn = false;
    while out.len() < ctx.max_candidates {
        let order: &mut dyn Iterator<Item = usize> = if novelty_turn {
            &mut by_novelty
        } else {
            &mut by_score
        };
        let Some(i) = first_untaken(order, &taken) else {
            break;
        };
        novelty_turn = !novelty_turn;
        taken[i] = true;
        if fits(&pool[i], out) {
            out.push(pool[i].clone());
        }
    }
}

/// The next index of `order` not yet taken.
fn first_untaken(order: &mut dyn Iterator<Item = usize>, taken: &[bool]) -> Option<usize> {
    loop {
        let i = order.next()?;
        if !taken[i] {
            return Some(i);
        }
    }
}

/// Visits around a point: the shaper's count of its state cell plus the
/// visits of map nodes within `visit_radius` (the heuristic's escape novelty).
fn area_visits(ctx: &CandidateContext<'_>, q: Vec2) -> u32 {
    ctx.shaper.visits_at(q)
        + ctx
            .map
            .within(q, ctx.nav.visit_radius)
            .iter()
            .filter_map(|&id| ctx.map.node(id))
            .map(|n| n.visits)
            .sum::<u32>()
}

#[cfg(test)]
mod tests {
    use super::*;
    use toponav_core::LaserScan;
    use toponav_map::TopoMapConfig;

    fn open_scan() -> LaserScan {
        LaserScan {
            angle_min: -std::f64::consts::PI,
            angle_increment: std::f64::consts::TAU / 360.0,
            range_min: 0.1,
            range_max: 30.0,
            ranges: vec![f32::INFINITY; 360],
            ..Default::default()
        }
    }

    #[test]
    fn goal_first_every_source_kept_reached_ones_left_out() {
        let nav = TopoNavAgentConfig::default();
        let mut map = TopoMap::new(TopoMapConfig::default()).unwrap();
        let f = |i: usize| {
            let mut v = vec![0.0f32; 64];
            v[i] = 1.0;
            v
        };
        let ahead = map
            .observe_landmark(Vec2::new(5.0, 0.5), &f(0), 0.0, None)
            .unwrap()
            .id();
        let behind = map
            .observe_landmark(Vec2::new(-5.0, 0.0), &f(1), 0.0, None)
            .unwrap()
            .id();
        let here = map
            .observe_landmark(Vec2::new(0.5, 0.0), &f(2), 0.0, None)
            .unwrap()
            .id();
        let far = map
            .observe_landmark(Vec2::new(50.0, 0.0), &f(3), 0.0, None)
            .unwrap()
            .id();
        let obs = Observation {
            scan: open_scan(),
            ..Default::default()
        };
        let shaper = RewardShaper::new(nav.reward.clone());
        let tried = HashSet::from([behind]);
        let ctx = CandidateContext {
            map: &map,
            shaper: &shaper,
            obs: &obs,
            pose: Pose2::default(),
            goal: Vec2::new(12.0, 0.0),
            goal_radius: 0.5,
            nav: &nav,
            robot_radius: 0.3,
            max_candidates: 8,
            candidate_radius_m: 20.0,
            use_map: true,
            prev_node: None,
            tried: &tried,
            detections: &[],
            goal_failures: 2,
            grid: None,
        };
        let c = build(&ctx);
        assert_eq!(c.len(), 8);
        assert_eq!(c[0].category, Category::Goal);
        assert!(c[0].tried && c[0].novelty < 1.0, "two failed goal options");
        // Every source has a slot (no opening in an open scan).
        for src in [Source::TowardGoal, Source::Node, Source::Escape] {
            assert!(c.iter().any(|x| x.source == src), "{src:?}");
        }
        assert!(c.iter().all(|x| x.source != Source::Opening));
        assert!(
            c.iter().all(|x| x.line_of_sight),
            "an open scan sees every point"
        );
        // Algorithm 2's subgoal toward the goal, 10 m ahead, scores highest.
        assert_eq!(c[1].category, Category::Generated);
        assert!(c[1].anchor.dist(Vec2::new(10.0, 0.0)) < 1e-9);
        let ids: Vec<Option<u32>> = c.iter().map(|x| x.node).collect();
        assert!(ids.contains(&Some(ahead)));
        assert!(!ids.contains(&Some(here)), "within the stand-off: reached");
        assert!(!ids.contains(&Some(far)), "beyond candidate_radius_m");
        let a = c.iter().find(|x| x.node == Some(ahead)).unwrap();
        assert!(a.landmark && a.frontier && a.feature == f(0));
        assert_eq!(a.category, Category::Frontier);
        if let Some(b) = c.iter().find(|x| x.node == Some(behind)) {
            assert!(b.tried);
        }
        // Without the map: the detections, no node, no visits.
        let dets = vec![(Vec2::new(3.0, 3.0), f(5))];
        let c = build(&CandidateContext {
            use_map: false,
            detections: &dets,
            ..ctx
        });
        assert!(c
            .iter()
            .all(|x| x.node.is_none() && !x.frontier && x.edge.is_none()));
        let d = c.iter().find(|x| x.category == Category::Landmark).unwrap();
        assert!(d.landmark && d.feature == f(5) && d.novelty == 1.0);
    }
}
