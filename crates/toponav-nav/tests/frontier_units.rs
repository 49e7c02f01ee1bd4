//! Unit tests of the `frontier` baseline's parts: the occupancy grid from a
//! synthetic scan and elevation patch, frontier extraction on a hand-made
//! grid, A* around a wall, frontier choice (goal-directed `frontier`
//! against Yamauchi's nearest frontier, `frontier-nearest`), and the
//! agent's robustness.

mod common;

use common::{assert_garbage_gives_finite_commands, obs, random_observation, scan, set, Lcg};
use std::f64::consts::PI;
use toponav_core::{Agent, ElevationPatch, Header, LaserScan, Pose2, Twist, Vec2};
use toponav_nav::frontier::{
    choose_frontier, Blacklist, CellState, FrontierFinder, GridPlanner, OccupancyGrid,
    SelectionParams,
};
use toponav_nav::{DwaConfig, FrontierAgent, FrontierConfig, FrontierRule};

fn state_at(g: &OccupancyGrid, x: f64, y: f64) -> CellState {
    let k = g.geom().index_of(Vec2::new(x, y)).expect("inside the grid");
    g.state(k)
}

/// A wall `x = 3` within ±10° of ahead, `NaN` around +90° (left), `-inf`
/// behind, no return (`+inf`) elsewhere.
fn wall_scan() -> LaserScan {
    scan(|a| {
        let deg = a.to_degrees();
        if deg.abs() <= 10.5 {
            (3.0 / a.cos()) as f32
        } else if (deg - 90.0).abs() <= 15.5 {
            f32::NAN
        } else if deg.abs() >= 169.5 {
            f32::NEG_INFINITY
        } else {
            f32::INFINITY
        }
    })
}

#[test]
fn grid_follows_the_scan() {
    let cfg = FrontierConfig::default();
    let mut g = OccupancyGrid::new(&cfg);
    assert!(g.geom().is_empty());
    assert_eq!(
        g.integrate_scan(Pose2::default(), &wall_scan()),
        360 - 31 - 21
    );
    use CellState::*;
    // Free before the wall, occupied at it, unknown behind it.
    assert_eq!(state_at(&g, 1.5, 0.1), Free);
    assert_eq!(state_at(&g, 2.7, -0.3), Free);
    assert_eq!(state_at(&g, 3.05, 0.1), Occupied);
    assert_eq!(state_at(&g, 3.05, -0.4), Occupied);
    assert_eq!(state_at(&g, 4.0, 0.1), Unknown);
    // `+inf`: free up to max_range_m (10 m), unknown beyond.
    assert_eq!(state_at(&g, 0.1, -5.0), Free);
    assert_eq!(state_at(&g, 0.1, -9.7), Free);
    assert_eq!(state_at(&g, 0.1, -10.5), Unknown);
    // NaN sector (left) and -inf sector (behind) are ignored.
    assert_eq!(state_at(&g, 0.1, 5.0), Unknown);
    assert_eq!(state_at(&g, -3.0, 0.1), Unknown);
    // The grid covers the sensed disc, bounded by the configured extent.
    let geom = g.geom();
    assert!(geom.nx as f64 * 0.2 >= 20.0 && geom.nx as f64 * 0.2 <= cfg.max_extent_m);
    // A return keeps its cell occupied however many scans pass by it.
    for _ in 0..20 {
        g.integrate_scan(Pose2::new(0.0, 0.0, 0.05), &wall_scan());
    }
    assert_eq!(state_at(&g, 3.05, 0.1), Occupied);
    // The same scan seen from a robot turned by +90° lies rotated.
    let mut h = OccupancyGrid::new(&cfg);
    h.integrate_scan(Pose2::new(1.0, 1.0, PI / 2.0), &wall_scan());
    assert_eq!(state_at(&h, 1.1, 4.05), Occupied);
    assert_eq!(state_at(&h, 1.1, 2.5), Free);
}

#[test]
fn grid_grows_within_its_bound_and_survives_garbage() {
    let cfg = FrontierConfig {
        max_extent_m: 60.0,
        ..FrontierConfig::default()
    };
    let mut g = OccupancyGrid::new(&cfg);
    let s = wall_scan();
    // Drive far: the grid slides, never exceeding 60 m per side.
    for i in 0..40 {
        g.integrate_scan(Pose2::new(i as f64 * 5.0, 0.0, 0.0), &s);
        let geom = g.geom();
        assert!(geom.nx as f64 * 0.2 <= 60.0 + 1e-9 && geom.ny as f64 * 0.2 <= 60.0 + 1e-9);
    }
    assert_eq!(state_at(&g, 197.0, 0.1), CellState::Free);
    assert!(
        g.geom().index_of(Vec2::new(0.0, 0.0)).is_none(),
        "far end forgotten"
    );
    // Garbage in: nothing happens, nothing panics.
    let bad = LaserScan {
        angle_min: f64::NAN,
        angle_increment: 1e300,
        range_min: f32::NAN,
        range_max: f32::INFINITY,
        ranges: vec![f32::INFINITY, f32::NAN, 1e30, -1.0, f32::NEG_INFINITY],
        ..LaserScan::default()
    };
    assert_eq!(g.integrate_scan(Pose2::default(), &bad), 0);
    let huge = scan(|_| 1e30);
    g.integrate_scan(Pose2::new(1e12, -1e12, 0.0), &huge);
    g.integrate_scan(Pose2::new(f64::NAN, 0.0, 0.0), &huge);
    g.integrate_scan(Pose2::default(), &LaserScan::default());
}

#[test]
fn elevation_marks_non_traversable_cells_occupied() {
    let cfg = FrontierConfig::default();
    let mut g = OccupancyGrid::new(&cfg);
    let cells = 9;
    let mut patch = ElevationPatch {
        resolution: 0.5,
        cells,
        heights: vec![0.0; cells * cells],
        traversable: vec![true; cells * cells],
        ..ElevationPatch::default()
    };
    // Row 4 (y = 0), column 7 (x = +1.5 m robot frame).
    patch.traversable[4 * cells + 7] = false;
    // Robot at (2, 1) facing +y: robot-frame (1.5, 0) is odom (2, 2.5).
    let pose = Pose2::new(2.0, 1.0, PI / 2.0);
    assert!(g.integrate_elevation(pose, &patch) > 0);
    assert_eq!(state_at(&g, 2.05, 2.45), CellState::Occupied);
    assert_eq!(state_at(&g, 2.05, 1.45), CellState::Unknown);
    // The latest patch wins.
    patch.traversable[4 * cells + 7] = true;
    g.integrate_elevation(pose, &patch);
    assert_eq!(state_at(&g, 2.05, 2.45), CellState::Unknown);
    // Malformed patches are ignored.
    patch.traversable.pop();
    assert_eq!(g.integrate_elevation(pose, &patch), 0);
    assert_eq!(g.integrate_elevation(pose, &ElevationPatch::default()), 0);
}

/// A 4 m x 4 m grid of 0.2 m cells, all unknown, cell (i, j) at global (i, j).
fn blank_grid() -> OccupancyGrid {
    common::blank_grid(20, 20)
}

#[test]
fn frontier_regions_on_a_hand_made_grid() {
    use CellState::*;
    let mut g = blank_grid();
    // A free room x 2..10, y 2..10 with a wall on its right (x = 10).
    set(&mut g, 2..10, 2..10, Free);
    set(&mut g, 10..11, 1..11, Occupied);
    // An isolated free pair (too small) and a free strip of 4 cells.
    set(&mut g, 15..17, 15..16, Free);
    set(&mut g, 13..17, 5..6, Free);
    let mut f = FrontierFinder::new();
    let regions = f.find(&g, 3, 0, None).to_vec();
    assert_eq!(regions.len(), 2, "{regions:?}");
    // The room's frontier: its left, bottom and top edges, one 8-connected
    // region (8 + 8 + 8 cells, corners shared: 22); not the walled side.
    let room = &regions[0];
    assert_eq!(room.cells.len(), 22);
    for &k in &room.cells {
        let (x, y) = g.geom().xy(k);
        assert!(x == 2 || y == 2 || y == 9, "({x}, {y})");
        assert!(FrontierFinder::is_frontier_cell(&g, k));
    }
    // Interior cells are not frontier; nor are cells along the wall.
    assert!(!FrontierFinder::is_frontier_cell(&g, 5 * 20 + 5));
    assert!(!FrontierFinder::is_frontier_cell(&g, 5 * 20 + 9));
    assert_eq!(regions[1].cells.len(), 4);
    assert!(regions[1].centroid.dist(Vec2::new(3.0, 1.1)) < 1e-9);
    // A larger minimum drops the strip.
    assert_eq!(f.find(&g, 5, 0, None).len(), 1);
}

#[test]
fn astar_goes_around_a_wall() {
    use CellState::*;
    let mut g = blank_grid();
    set(&mut g, 0..20, 0..20, Free);
    // Wall at x = 2.0..2.2 m from y = 0 to y = 2.8 m.
    set(&mut g, 10..11, 0..14, Occupied);
    let mut pl = GridPlanner::new(0.3, 0.3, 0.0);
    pl.prepare(&g);
    let geom = pl.geom();
    let s = geom.index_of(Vec2::new(0.5, 0.5)).unwrap();
    let e = geom.index_of(Vec2::new(3.5, 0.5)).unwrap();
    assert!(pl.search(s, Some(e)));
    let path = pl.path_to(e);
    assert_eq!(path.first(), Some(&geom.center(s)));
    assert_eq!(path.last(), Some(&geom.center(e)));
    let len: f64 = path.windows(2).map(|w| w[0].dist(w[1])).sum();
    assert!(
        (len - pl.cost(e) as f64).abs() < 1e-3,
        "{len} vs {}",
        pl.cost(e)
    );
    // Around the wall's end (2.8 m) plus the inflation, never through it.
    assert!(path.iter().any(|p| p.y > 3.0), "{path:?}");
    for p in &path[1..] {
        let k = geom.index_of(*p).unwrap();
        assert!(pl.is_traversable(k));
        assert!(
            !(p.x > 1.75 && p.x < 2.45 && p.y < 3.0),
            "{p:?} too close to the wall"
        );
    }
    // Lower bound: around the wall tip at (2.1, 3.1).
    let tip = Vec2::new(2.1, 3.1);
    assert!(len >= Vec2::new(0.5, 0.5).dist(tip) + tip.dist(Vec2::new(3.5, 0.5)) - 0.2);
    assert!(!pl.line_of_sight(Vec2::new(0.5, 0.5), Vec2::new(3.5, 0.5)));
    assert!(pl.line_of_sight(Vec2::new(0.5, 0.5), Vec2::new(0.5, 3.5)));
    // Dijkstra gives the same cost.
    assert!(pl.search(s, None));
    let c = pl.cost(e);
    pl.search(s, Some(e));
    assert!((pl.cost(e) - c).abs() < 1e-4);
    // A wall across the whole grid: no path; unknown cells are never entered.
    set(&mut g, 10..11, 0..20, Occupied);
    pl.prepare(&g);
    assert!(!pl.search(s, Some(e)));
    set(&mut g, 10..11, 0..20, Unknown);
    pl.prepare(&g);
    assert!(!pl.search(s, Some(e)));
    assert!(pl.nearest_traversable(Vec2::new(2.1, 2.0), 0.1).is_none());
}

#[test]
fn w_goal_turns_nearest_frontier_into_goal_directed_choice() {
    use CellState::*;
    let mut g = blank_grid();
    // A free corridor (rows 8..12) between walls, unknown at both ends.
    set(&mut g, 1..19, 8..12, Free);
    set(&mut g, 0..20, 7..8, Occupied);
    set(&mut g, 0..20, 12..13, Occupied);
    let mut pl = GridPlanner::new(0.1, 0.1, 0.0);
    pl.prepare(&g);
    let robot = Vec2::new(1.3, 2.0);
    let s = pl.geom().index_of(robot).unwrap();
    assert!(pl.search(s, None));
    let mut f = FrontierFinder::new();
    let regions = f.find(&g, 3, 0, None).to_vec();
    let goal = Vec2::new(10.0, 2.0);
    let mut sel = SelectionParams {
        goal,
        robot,
        w_goal: 0.0,
        min_distance_m: 0.0,
        current: None,
        current_radius_m: 1.0,
        hysteresis_m: 1.0,
    };
    let bl = Blacklist::new(1.0);
    let near = choose_frontier(&regions, &pl, &bl, &sel).unwrap();
    assert!(near.point.x < 1.5, "{near:?}");
    sel.w_goal = 1.0;
    let towards = choose_frontier(&regions, &pl, &bl, &sel).unwrap();
    assert!(towards.point.x > 3.5, "{towards:?}");
    // Hysteresis keeps a current target that is nearly as good...
    sel.current = Some(near.point);
    sel.hysteresis_m = 10.0;
    let kept = choose_frontier(&regions, &pl, &bl, &sel).unwrap();
    assert!(kept.point.x < 1.5);
    // ...and the blacklist removes it.
    let mut bl = Blacklist::new(1.0);
    bl.add(near.point);
    let other = choose_frontier(&regions, &pl, &bl, &sel).unwrap();
    assert!(other.point.x > 3.5);
}

fn agent() -> FrontierAgent {
    let mut a = FrontierAgent::new(FrontierConfig::default(), DwaConfig::default()).unwrap();
    a.reset(&common::unit_start());
    a
}

#[test]
fn agent_is_robust_and_deterministic() {
    let mut a = agent();
    assert_eq!(a.name(), "frontier");
    assert!(FrontierAgent::new(
        FrontierConfig {
            lookahead_m: 0.0,
            ..FrontierConfig::default()
        },
        DwaConfig::default()
    )
    .is_err());
    let goal = Vec2::new(8.0, 0.0);
    assert_garbage_gives_finite_commands(&mut a, goal, &wall_scan());
    let mut o = obs(Pose2::default(), goal, wall_scan(), f64::NAN, 100);
    o.elevation = ElevationPatch {
        resolution: -1.0,
        cells: 1 << 20,
        ..ElevationPatch::default()
    };
    a.act(&o);
    // Determinism: two agents fed the same observations agree.
    let (mut a, mut b) = (agent(), agent());
    for i in 0..30 {
        let mut o = obs(Pose2::default(), goal, wall_scan(), i as f64 * 0.1, i);
        o.odom.twist = Twist::new(0.02 * i as f64, 0.0);
        assert_eq!(a.act(&o), b.act(&o));
    }
    assert_eq!(a.summary(), b.summary());
    assert!(a.path().len() > 1, "a path around the wall");
    assert!(!a.targets_goal(), "the goal behind the wall is unknown");
}

#[test]
fn agent_survives_random_garbage() {
    let mut rng = Lcg(42);
    // A small grid: the pose jumps around, and every jump rebuilds it.
    let cfg = FrontierConfig {
        max_extent_m: 60.0,
        ..FrontierConfig::default()
    };
    let mut a = FrontierAgent::new(cfg, DwaConfig::default()).unwrap();
    for i in 0..300u64 {
        let mut o = random_observation(&mut rng, i);
        let cells = (rng.next() * 40.0) as usize;
        o.elevation = ElevationPatch {
            header: Header { stamp: 0.0, seq: i },
            resolution: (rng.next() - 0.2) * 2.0,
            cells,
            heights: vec![0.0; cells * cells],
            traversable: (0..cells * cells).map(|_| rng.next() < 0.8).collect(),
        };
        let t = a.act(&o);
        assert!(t.v.is_finite() && t.w.is_finite(), "step {i}: {t:?}");
    }
    a.summary();
}

/// A corridor along x (walls at y = +-1 m) seen from the origin; the beams
/// within 12 degrees of straight behind return nothing usable (`NaN`), so
/// an unknown wedge starts just behind the robot, while the corridor ahead
/// is known up to 10 m (the integration range).
fn corridor_scan() -> LaserScan {
    scan(|a| {
        if a.to_degrees().abs() >= 168.0 {
            f32::NAN
        } else if a.sin().abs() < 1e-3 {
            f32::INFINITY
        } else {
            (1.0 / a.sin().abs()) as f32
        }
    })
}

#[test]
fn frontier_nearest_ignores_the_goal_that_frontier_heads_for() {
    // The goal lies 20 m ahead, beyond the known corridor.
    let goal = Vec2::new(20.0, 0.0);
    // w_goal = 1 in the config: `frontier-nearest` must ignore it.
    let target = |rule| {
        let mut a = FrontierAgent::with_rule(FrontierConfig::default(), DwaConfig::default(), rule)
            .unwrap();
        a.reset(&common::unit_start());
        for i in 0..3 {
            a.act(&obs(
                Pose2::default(),
                goal,
                corridor_scan(),
                i as f64 * 0.1,
                i,
            ));
        }
        assert!(!a.targets_goal(), "{rule:?}: the goal is unknown");
        (a.name().to_string(), a.frontier_target())
    };
    let (name, ahead) = target(FrontierRule::GoalDirected);
    assert_eq!(name, "frontier");
    let ahead = ahead.expect("a frontier target");
    assert!(ahead.x > 5.0, "towards the goal: {ahead:?}");
    let (name, behind) = target(FrontierRule::Nearest);
    assert_eq!(name, "frontier-nearest");
    let behind = behind.expect("a frontier target");
    assert!(
        behind.x < 0.0 && behind.dist(Vec2::default()) < 2.0,
        "the nearer frontier, just behind: {behind:?}"
    );
    assert_eq!(FrontierRule::Nearest.goal_weight(1.0), 0.0);
    assert_eq!(FrontierRule::GoalDirected.goal_weight(1.0), 1.0);
}
