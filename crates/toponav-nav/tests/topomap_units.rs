//! Unit tests of the `topomap` baseline's parts: the clustering and portals
//! on a hand-made grid (two rooms joined by a door), A* over the cluster
//! graph, the waypoint relaxation, and the agent's robustness. The closed
//! loop in the simulator is in `topomap_closed_loop.rs`.

mod common;

use common::{
    assert_garbage_gives_finite_commands, counter, obs, random_observation, scan, set, Lcg,
};
use toponav_core::{Agent, LaserScan, Pose2, Twist, Vec2};
use toponav_nav::frontier::{CellState, OccupancyGrid};
use toponav_nav::topomap::{
    pull_waypoints, Cluster, ClusterMap, FreeSpace, Portal, Route, RoutePlanner,
};
use toponav_nav::{DwaConfig, TopomapAgent, TopomapConfig};

const NX: usize = 40;
const NY: usize = 20;

/// Two rooms (x 0..4 m and 4.2..8 m) walled all round, the wall between
/// them at x = 4.0..4.2 m with a 1 m door at y = 1.6..2.6 m.
fn two_rooms(door: CellState) -> OccupancyGrid {
    use CellState::*;
    // An 8 m x 4 m grid of 0.2 m cells, cell (i, j) at global (i, j).
    let mut g = common::blank_grid(NX, NY);
    set(&mut g, 0..NX, 0..NY, Free);
    set(&mut g, 0..NX, 0..1, Occupied);
    set(&mut g, 0..NX, NY - 1..NY, Occupied);
    set(&mut g, 0..1, 0..NY, Occupied);
    set(&mut g, NX - 1..NX, 0..NY, Occupied);
    set(&mut g, 20..21, 0..NY, Occupied);
    set(&mut g, 20..21, 8..13, door);
    g
}

/// Whether a portal lies next to the door (x 3.6..4.6 m, y 1.6..2.6 m).
fn at_door(p: &Portal) -> bool {
    (3.6..=4.6).contains(&p.lo.x) && (3.6..=4.6).contains(&p.hi.x) && p.lo.y >= 1.6 && p.hi.y <= 2.6
}

fn segment(g: &OccupancyGrid, unknown_ok: bool) -> (FreeSpace, ClusterMap) {
    let mut space = FreeSpace::new(0.3, 0.8, unknown_ok);
    assert_eq!(space.update(g), None, "first snapshot");
    let mut map = ClusterMap::new();
    map.build(&space, 10, 0.8);
    (space, map)
}

/// Whether `q` lies in the closed rectangle of `cl` (0.2 m cells from the
/// origin), give or take 1e-9 m.
fn in_cluster(cl: &Cluster, q: Vec2) -> bool {
    let e = 1e-9;
    q.x >= cl.x0 as f64 * 0.2 - e
        && q.x <= cl.x1 as f64 * 0.2 + e
        && q.y >= cl.y0 as f64 * 0.2 - e
        && q.y <= cl.y1 as f64 * 0.2 + e
}

/// A* without penalties from the cluster of `start` to that of `goal`
/// (both must be in one).
fn plan(planner: &mut RoutePlanner, map: &ClusterMap, start: Vec2, goal: Vec2) -> Option<Route> {
    let (sc, gc) = (
        map.cluster_at(start).unwrap(),
        map.cluster_at(goal).unwrap(),
    );
    planner.plan(map, start, sc, goal, gc, |_| 0.0)
}

/// Where the segment `a`-`b` crosses the line x = 4.1 (the wall's middle).
fn crossing_y(a: Vec2, b: Vec2) -> Option<f64> {
    let x = 4.1;
    ((a.x - x) * (b.x - x) <= 0.0 && a.x != b.x)
        .then(|| a.y + (b.y - a.y) * (x - a.x) / (b.x - a.x))
}

#[test]
fn clusters_are_disjoint_convex_and_cover_the_free_cells() {
    let g = two_rooms(CellState::Free);
    let (space, map) = segment(&g, false);
    let pass = space.passable();
    assert!(map.clusters().len() >= 2, "{:?}", map.clusters());
    // Every passable cell is in exactly one cluster, and only those.
    let mut owners = vec![0u32; NX * NY];
    for (c, cl) in map.clusters().iter().enumerate() {
        assert!(
            cl.cells() > 0 && cl.x1 - cl.x0 <= 10 && cl.y1 - cl.y0 <= 10,
            "{cl:?}"
        );
        for y in cl.y0..cl.y1 {
            for x in cl.x0..cl.x1 {
                let k = y as usize * NX + x as usize;
                owners[k] += 1;
                assert!(pass[k], "cluster {c} holds a blocked cell ({x}, {y})");
                assert_eq!(map.cluster_of_cell(k), Some(c as u32));
            }
        }
    }
    for k in 0..NX * NY {
        assert_eq!(owners[k], pass[k] as u32, "cell {:?}", g.geom().xy(k));
    }
    // Inflation: 0.3 m keeps the robot's centre off the walls.
    assert!(!space.is_passable(NX + 1) && space.is_passable(2 * NX + 2));
    // Rooms 17 x 16 and 16 x 16 cells, the door 3 x 3.
    assert_eq!(pass.iter().filter(|&&p| p).count(), 17 * 16 + 16 * 16 + 9);
    // The door: portals next to it (x 3.6..4.6 m) within its y range; the
    // door's cells join the rooms through them.
    let door_portals: Vec<_> = map.portals().iter().filter(|p| at_door(p)).collect();
    assert!(!door_portals.is_empty(), "{:?}", map.portals());
    assert!(
        door_portals.iter().any(|p| p.lo.x <= 4.0) && door_portals.iter().any(|p| p.lo.x >= 4.2)
    );
    // Each portal joins two touching clusters and is listed by both.
    for (i, p) in map.portals().iter().enumerate() {
        assert_ne!(p.a, p.b);
        assert!(map.portals_of(p.a).contains(&(i as u32)));
        assert!(map.portals_of(p.b).contains(&(i as u32)));
        assert!(p.lo.x == p.hi.x || p.lo.y == p.hi.y, "axis-aligned {p:?}");
        for c in [p.a, p.b] {
            let cl = map.clusters()[c as usize];
            for q in [p.lo, p.hi] {
                assert!(in_cluster(&cl, q), "{p:?} not on {cl:?}");
            }
        }
    }
    // No portal lies in the wall outside the door.
    for p in map.portals() {
        for q in [p.lo, p.mid(), p.hi] {
            if (3.95..=4.25).contains(&q.x) {
                assert!((1.6..=2.6).contains(&q.y), "{p:?}");
            }
        }
    }
    // Deterministic: the same mask gives the same clusters.
    let (_, again) = segment(&g, false);
    assert_eq!(again.clusters(), map.clusters());
    assert_eq!(again.portals(), map.portals());
}

#[test]
fn astar_over_the_cluster_graph_goes_through_the_door() {
    let g = two_rooms(CellState::Free);
    let (_, map) = segment(&g, false);
    let (start, goal) = (Vec2::new(1.1, 3.1), Vec2::new(7.1, 0.7));
    let sc = map.cluster_at(start).unwrap();
    let gc = map.cluster_at(goal).unwrap();
    assert_ne!(sc, gc);
    let mut planner = RoutePlanner::new();
    let route = plan(&mut planner, &map, start, goal).expect("a route");
    assert_eq!(route.waypoints.first(), Some(&start));
    assert_eq!(route.waypoints.last(), Some(&goal));
    assert_eq!(route.waypoints.len(), route.portals.len() + 2);
    assert_eq!(route.clusters.first(), Some(&sc));
    assert_eq!(route.clusters.last(), Some(&gc));
    // The route crosses the wall once, through the door.
    let ys: Vec<f64> = route
        .waypoints
        .windows(2)
        .filter_map(|w| crossing_y(w[0], w[1]))
        .collect();
    assert_eq!(ys.len(), 1, "{:?}", route.waypoints);
    assert!((1.8..=2.4).contains(&ys[0]), "crosses at y = {}", ys[0]);
    // Every segment runs inside one cluster's closed rectangle (convex).
    let inside = |q: Vec2| map.clusters().iter().any(|cl| in_cluster(cl, q));
    for w in route.waypoints.windows(2) {
        let mid = (w[0] + w[1]) * 0.5;
        let c = map
            .clusters()
            .iter()
            .find(|cl| in_cluster(cl, w[0]) && in_cluster(cl, w[1]));
        assert!(
            c.is_some() && inside(mid),
            "segment {w:?} in no single cluster"
        );
    }
    // Relaxed waypoints: no longer than the midpoint route, and close to the
    // shortest polyline through the door's opening (x = 4.1, y 1.8..2.4).
    let len = route.length_m();
    assert!(len <= route.cost_m + 1e-9, "{len} vs {}", route.cost_m);
    let best = (0..=60)
        .map(|i| Vec2::new(4.1, 1.8 + 0.01 * i as f64))
        .map(|d| start.dist(d) + d.dist(goal))
        .fold(f64::INFINITY, f64::min);
    assert!(
        len >= best - 1e-6 && len < best + 0.5,
        "{len} vs {best}: {:?}",
        route.waypoints
    );
    // A penalty on the door's portals cannot remove the only way...
    let door_pen = |p: &Portal| if at_door(p) { 100.0 } else { 0.0 };
    let r2 = planner.plan(&map, start, sc, goal, gc, door_pen).unwrap();
    assert!(r2.cost_m >= route.cost_m + 100.0 - 1e-9);
    // ...but a closed door does.
    let closed = two_rooms(CellState::Occupied);
    let (_, cmap) = segment(&closed, false);
    assert!(plan(&mut planner, &cmap, start, goal).is_none());
    // An unknown door is passable only when planning optimistically.
    let unknown = two_rooms(CellState::Unknown);
    let (_, umap) = segment(&unknown, false);
    assert!(plan(&mut planner, &umap, start, goal).is_none());
    let (_, omap) = segment(&unknown, true);
    assert!(plan(&mut planner, &omap, start, goal).is_some());
}

#[test]
fn free_space_counts_changed_cells() {
    let mut g = two_rooms(CellState::Free);
    let mut space = FreeSpace::new(0.3, 0.8, false);
    assert_eq!(space.update(&g), None);
    assert_eq!(space.update(&g), Some(0));
    // One obstacle cell in the open: itself and its 8 neighbours.
    set(&mut g, 10..11, 10..11, CellState::Occupied);
    assert_eq!(space.update(&g), Some(9));
    assert!(!space.is_passable(10 * NX + 11) && space.is_passable(10 * NX + 12));
    assert!(!space.line_of_sight(Vec2::new(1.5, 2.1), Vec2::new(3.5, 2.1)));
    assert!(space.line_of_sight(Vec2::new(1.5, 1.1), Vec2::new(3.5, 1.1)));
}

#[test]
fn waypoints_slide_along_their_portals() {
    // Two vertical portals at x = 1 and x = 2 spanning y 0..4; from (0, 0)
    // to (3, 3) the shortest polyline is the straight line.
    let p = |x: f64| Portal {
        a: 0,
        b: 1,
        lo: Vec2::new(x, 0.0),
        hi: Vec2::new(x, 4.0),
        safe_lo: Vec2::new(x, 0.0),
        safe_hi: Vec2::new(x, 4.0),
        vertical: true,
    };
    let portals = [p(1.0), p(2.0)];
    let mut pts = vec![
        Vec2::new(0.0, 0.0),
        Vec2::new(1.0, 2.0),
        Vec2::new(2.0, 2.0),
        Vec2::new(3.0, 3.0),
    ];
    pull_waypoints(&mut pts, &portals);
    assert!(pts[1].dist(Vec2::new(1.0, 1.0)) < 1e-3, "{pts:?}");
    assert!(pts[2].dist(Vec2::new(2.0, 2.0)) < 1e-3, "{pts:?}");
    // A short portal clamps: y in 3..4 forces a bend.
    let short = [
        Portal {
            safe_lo: Vec2::new(1.0, 3.0),
            ..p(1.0)
        },
        p(2.0),
    ];
    let mut pts = vec![
        Vec2::new(0.0, 0.0),
        Vec2::new(1.0, 3.5),
        Vec2::new(2.0, 2.0),
        Vec2::new(3.0, 0.0),
    ];
    pull_waypoints(&mut pts, &short);
    assert!((pts[1].y - 3.0).abs() < 1e-9 && pts[1].x == 1.0, "{pts:?}");
    assert!(pts[2].y > 0.0 && pts[2].y < 3.0 && pts[2].x == 2.0);
}

/// A wall 3 m ahead (x = 3), 6 m wide; nothing elsewhere.
fn wall_scan() -> LaserScan {
    scan(|a| {
        let r = 3.0 / a.cos();
        if a.cos() > 0.0 && (r * a.sin()).abs() <= 3.0 {
            r as f32
        } else {
            f32::INFINITY
        }
    })
}

fn agent() -> TopomapAgent {
    let mut a = TopomapAgent::new(TopomapConfig::default(), DwaConfig::default()).unwrap();
    a.reset(&common::unit_start());
    a
}

#[test]
fn agent_plans_around_a_wall_and_survives_garbage() {
    let mut a = agent();
    assert_eq!(a.name(), "topomap");
    let bad = TopomapConfig {
        lookahead_m: 0.0,
        ..TopomapConfig::default()
    };
    assert!(TopomapAgent::new(bad, DwaConfig::default()).is_err());
    let goal = Vec2::new(8.0, 0.0);
    // Determinism, and a route around the wall (through unknown space).
    let (mut b, mut c) = (agent(), agent());
    for i in 0..20 {
        let o = obs(Pose2::default(), goal, wall_scan(), i as f64 * 0.1, i);
        assert_eq!(b.act(&o), c.act(&o));
    }
    assert_eq!(b.summary(), c.summary());
    let route = b.route().expect("a route around the wall");
    assert!(
        route.waypoints.iter().any(|w| w.y.abs() > 3.0),
        "{:?}",
        route.waypoints
    );
    assert!(counter(&b, "clusters") >= 2.0 && counter(&b, "portals") >= 1.0);
    assert!(counter(&b, "route_portals") >= 1.0);
    // Garbage in: finite commands out.
    assert_garbage_gives_finite_commands(&mut a, goal, &wall_scan());
    let t = a.act(&obs(
        Pose2::default(),
        Vec2::new(f64::NAN, 1.0),
        wall_scan(),
        f64::NAN,
        100,
    ));
    assert_eq!(t, Twist::ZERO);
}

#[test]
fn agent_survives_random_garbage() {
    let mut rng = Lcg(7);
    let cfg = TopomapConfig {
        max_extent_m: 60.0,
        ..TopomapConfig::default()
    };
    let mut a = TopomapAgent::new(cfg, DwaConfig::default()).unwrap();
    // Small jumps (the grid is kept), far jumps (it slides), absurd ones.
    for i in 0..200u64 {
        let t = a.act(&random_observation(&mut rng, i));
        assert!(t.v.is_finite() && t.w.is_finite(), "step {i}: {t:?}");
    }
    a.summary();
}
