//! Tests of the `topomap` baseline: the clustering and portals on a
//! hand-made grid (two rooms joined by a door), A* over the cluster graph,
//! the waypoint relaxation, the agent's robustness, and a closed loop in the
//! simulator through a U-shaped trap that holds the reactive DWA.
//!
//! The ignored test measures success, SPL and `act` time against the
//! `frontier` baseline on the built-in scenarios at 20 m and 40 m (`cargo
//! test --release -p toponav-nav --test topomap -- --ignored --nocapture`).

use std::f64::consts::PI;
use std::sync::Arc;
use toponav_core::Vec2;
use toponav_core::{Agent, EpisodeStart, Header, LaserScan, Observation, Odometry, Pose2, Twist};
use toponav_nav::frontier::{CellState, FrontierConfig, OccupancyGrid};
use toponav_nav::topomap::{pull_waypoints, ClusterMap, FreeSpace, Portal, RoutePlanner};
use toponav_nav::{DwaAgent, DwaConfig, TopomapAgent, TopomapConfig};
use toponav_sim::scenario::assign_pairs;
use toponav_sim::world::{Polygon, World};
use toponav_sim::{Env, EpisodeStats, SimConfig};

const NX: usize = 40;
const NY: usize = 20;

/// An 8 m x 4 m grid of 0.2 m cells, all unknown, cell (i, j) at global (i, j).
fn blank_grid() -> OccupancyGrid {
    let cfg = FrontierConfig {
        grow_margin_m: 0.0,
        ..FrontierConfig::default()
    };
    let mut g = OccupancyGrid::new(&cfg);
    g.reserve(Vec2::new(0.01, 0.01), Vec2::new(7.99, 3.99));
    assert_eq!((g.geom().nx, g.geom().ny, g.geom().x0), (NX, NY, 0));
    g
}

fn set(
    g: &mut OccupancyGrid,
    xs: std::ops::Range<usize>,
    ys: std::ops::Range<usize>,
    s: CellState,
) {
    for y in ys {
        for x in xs.clone() {
            g.set_state(y * NX + x, s);
        }
    }
}

/// Two rooms (x 0..4 m and 4.2..8 m) walled all round, the wall between
/// them at x = 4.0..4.2 m with a 1 m door at y = 1.6..2.6 m.
fn two_rooms(door: CellState) -> OccupancyGrid {
    use CellState::*;
    let mut g = blank_grid();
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
        let eps = 1e-9;
        assert!(p.lo.x == p.hi.x || p.lo.y == p.hi.y, "axis-aligned {p:?}");
        for c in [p.a, p.b] {
            let cl = map.clusters()[c as usize];
            let (x0, x1) = (cl.x0 as f64 * 0.2 - eps, cl.x1 as f64 * 0.2 + eps);
            let (y0, y1) = (cl.y0 as f64 * 0.2 - eps, cl.y1 as f64 * 0.2 + eps);
            for q in [p.lo, p.hi] {
                assert!(
                    q.x >= x0 && q.x <= x1 && q.y >= y0 && q.y <= y1,
                    "{p:?} not on {cl:?}"
                );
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
    let route = planner
        .plan(&map, start, sc, goal, gc, |_| 0.0)
        .expect("a route");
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
    let inside = |q: Vec2| {
        map.clusters().iter().any(|cl| {
            let e = 1e-9;
            q.x >= cl.x0 as f64 * 0.2 - e
                && q.x <= cl.x1 as f64 * 0.2 + e
                && q.y >= cl.y0 as f64 * 0.2 - e
                && q.y <= cl.y1 as f64 * 0.2 + e
        })
    };
    for w in route.waypoints.windows(2) {
        let mid = (w[0] + w[1]) * 0.5;
        let c = map.clusters().iter().find(|cl| {
            [w[0], w[1]].iter().all(|q| {
                let e = 1e-9;
                q.x >= cl.x0 as f64 * 0.2 - e
                    && q.x <= cl.x1 as f64 * 0.2 + e
                    && q.y >= cl.y0 as f64 * 0.2 - e
                    && q.y <= cl.y1 as f64 * 0.2 + e
            })
        });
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
    let (sc, gc) = (
        cmap.cluster_at(start).unwrap(),
        cmap.cluster_at(goal).unwrap(),
    );
    assert!(planner.plan(&cmap, start, sc, goal, gc, |_| 0.0).is_none());
    // An unknown door is passable only when planning optimistically.
    let unknown = two_rooms(CellState::Unknown);
    let (_, umap) = segment(&unknown, false);
    let (sc, gc) = (
        umap.cluster_at(start).unwrap(),
        umap.cluster_at(goal).unwrap(),
    );
    assert!(planner.plan(&umap, start, sc, goal, gc, |_| 0.0).is_none());
    let (_, omap) = segment(&unknown, true);
    let (sc, gc) = (
        omap.cluster_at(start).unwrap(),
        omap.cluster_at(goal).unwrap(),
    );
    assert!(planner.plan(&omap, start, sc, goal, gc, |_| 0.0).is_some());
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

fn scan(f: impl Fn(f64) -> f32) -> LaserScan {
    let inc = 2.0 * PI / 360.0;
    LaserScan {
        angle_min: -PI,
        angle_increment: inc,
        range_min: 0.1,
        range_max: 30.0,
        ranges: (0..360).map(|i| f(-PI + i as f64 * inc)).collect(),
        ..LaserScan::default()
    }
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

fn obs(pose: Pose2, goal: Vec2, scan: LaserScan, t: f64, seq: u64) -> Observation {
    let mut scan = scan;
    scan.header = Header { stamp: t, seq };
    Observation {
        time: t,
        scan,
        odom: Odometry {
            pose,
            twist: Twist::new(0.3, 0.0),
            ..Odometry::default()
        },
        goal,
        ..Observation::default()
    }
}

fn agent() -> TopomapAgent {
    let mut a = TopomapAgent::new(TopomapConfig::default(), DwaConfig::default()).unwrap();
    a.reset(&EpisodeStart {
        goal: Vec2::new(8.0, 0.0),
        goal_radius: 0.5,
        dt: 0.1,
        seed: 1,
    });
    a
}

fn counter(a: &TopomapAgent, name: &str) -> f64 {
    let s = a.summary();
    let v = s.counters.iter().find(|(k, _)| k == name).map(|(_, v)| *v);
    v.unwrap_or_else(|| panic!("no counter {name}: {:?}", s.counters))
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
    let garbage = [
        LaserScan::default(),
        scan(|_| f32::NAN),
        scan(|_| 1e30),
        scan(|_| f32::NEG_INFINITY),
        LaserScan {
            angle_increment: f64::INFINITY,
            range_max: f32::NAN,
            ..wall_scan()
        },
    ];
    for (i, s) in garbage.iter().enumerate() {
        let t = a.act(&obs(
            Pose2::default(),
            goal,
            s.clone(),
            i as f64 * 0.1,
            i as u64,
        ));
        assert!(t.v.is_finite() && t.w.is_finite(), "{t:?}");
    }
    assert_eq!(
        a.act(&Observation::default()),
        Twist::ZERO,
        "at the goal (0, 0)"
    );
    for pose in [
        Pose2::new(f64::NAN, 0.0, 0.0),
        Pose2::new(1e300, 0.0, 0.0),
        Pose2::new(0.0, 0.0, f64::INFINITY),
    ] {
        let t = a.act(&obs(pose, goal, wall_scan(), 1.0, 99));
        assert!(t.v.is_finite() && t.w.is_finite());
    }
    let t = a.act(&obs(
        Pose2::default(),
        Vec2::new(f64::NAN, 1.0),
        wall_scan(),
        f64::NAN,
        100,
    ));
    assert_eq!(t, Twist::ZERO);
}

/// Deterministic uniform numbers in `[0, 1)` (LCG), no RNG dependency.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[test]
fn agent_survives_random_garbage() {
    let mut rng = Lcg(7);
    let cfg = TopomapConfig {
        max_extent_m: 60.0,
        ..TopomapConfig::default()
    };
    let mut a = TopomapAgent::new(cfg, DwaConfig::default()).unwrap();
    let specials = [
        f32::NAN,
        f32::INFINITY,
        f32::NEG_INFINITY,
        0.0,
        -1.0,
        1e30,
        f32::MAX,
    ];
    for i in 0..200u64 {
        let mut pick = |scale: f64| (rng.next() - 0.5) * scale;
        // Small jumps (the grid is kept), far jumps (it slides), absurd ones.
        let scale = [1.0, 40.0, 2e6, 1e300][i as usize % 4];
        let pose = Pose2::new(pick(scale), pick(scale), pick(100.0));
        let goal = Vec2::new(pick(scale), pick(scale));
        let n = (rng.next() * 400.0) as usize;
        let ranges = (0..n)
            .map(|_| {
                if rng.next() < 0.3 {
                    specials[(rng.next() * specials.len() as f64) as usize]
                } else {
                    (rng.next() * 40.0) as f32
                }
            })
            .collect();
        let s = LaserScan {
            angle_min: (rng.next() - 0.5) * 10.0,
            angle_increment: (rng.next() - 0.5) * 0.1,
            range_min: (rng.next() * 0.5) as f32,
            range_max: specials[i as usize % specials.len()]
                .abs()
                .max(30.0 * rng.next() as f32),
            ranges,
            ..LaserScan::default()
        };
        let t = a.act(&obs(pose, goal, s, i as f64 * 0.1, i));
        assert!(t.v.is_finite() && t.w.is_finite(), "step {i}: {t:?}");
    }
    a.summary();
}

/// The DWA config matched to the simulated robot (as the eval harness does).
fn dwa_for(cfg: &SimConfig) -> DwaConfig {
    let r = &cfg.robot;
    DwaConfig {
        v_max: r.v_max,
        v_min: -r.v_reverse_max,
        w_max: r.w_max,
        acc_v: r.acc_v,
        acc_w: r.acc_w,
        robot_radius: r.radius,
        dt: r.dt,
        ..DwaConfig::default()
    }
}

fn run(agent: &mut dyn Agent, world: &Arc<World>, cfg: &SimConfig, seed: u64) -> EpisodeStats {
    let mut env = Env::new(world.clone(), cfg.clone()).expect("valid sim config");
    env.set_coverage_enabled(false);
    let obs = env.reset(0, seed).expect("pair exists").clone();
    agent.reset(&EpisodeStart {
        goal: obs.goal,
        goal_radius: cfg.episode.goal_radius,
        dt: cfg.robot.dt,
        seed,
    });
    let mut cmd = agent.act(&obs);
    loop {
        let out = env.step(cmd);
        if out.terminated || out.truncated {
            break;
        }
        cmd = agent.act(env.observation().expect("episode running"));
    }
    env.stats()
}

/// A 30 m x 20 m arena with a U open to the left: the bottom at x = 15
/// (y 4..16), arms along y = 4 and y = 16 from x = 7. The robot starts deep
/// inside facing the bottom, the goal is 12 m ahead behind it.
fn u_trap(cfg: &SimConfig) -> Arc<World> {
    let t = 0.2;
    let walls = vec![
        Polygon::wall(Vec2::new(15.0, 4.0), Vec2::new(15.0, 16.0), t),
        Polygon::wall(Vec2::new(7.0, 4.0), Vec2::new(15.0, 4.0), t),
        Polygon::wall(Vec2::new(7.0, 16.0), Vec2::new(15.0, 16.0), t),
    ];
    let mut w = World::with_shapes(Vec2::new(0.0, 0.0), Vec2::new(30.0, 20.0), vec![], walls);
    let pairs = [(Pose2::new(12.0, 10.0, 0.0), Vec2::new(24.0, 10.0))];
    w.pairs = assign_pairs(&w, cfg, &pairs).expect("the goal is reachable around the U");
    Arc::new(w)
}

#[test]
fn topomap_escapes_the_u_trap_where_dwa_does_not() {
    let cfg = SimConfig::default();
    let world = u_trap(&cfg);
    let mut dwa = DwaAgent::new(dwa_for(&cfg)).unwrap();
    let d = run(&mut dwa, &world, &cfg, 7);
    assert!(!d.success, "the trap must hold the reactive DWA: {d:?}");
    for seed in [7, 8] {
        let mut a = TopomapAgent::new(TopomapConfig::default(), dwa_for(&cfg)).unwrap();
        let s = run(&mut a, &world, &cfg, seed);
        eprintln!(
            "topomap seed {seed}: {s:?}\n  counters {:?}",
            a.summary().counters
        );
        assert!(s.success, "seed {seed}: {s:?}");
        assert!(s.time_s < s.time_limit_s);
        assert!(s.collisions <= 1, "seed {seed}: {s:?}");
        assert!(counter(&a, "clusters") >= 2.0 && counter(&a, "portals") >= 1.0);
        assert!(
            counter(&a, "portals_passed") >= 2.0,
            "the route went through portals"
        );
        assert!(!a.summary().subgoals.is_empty());
    }
}

fn run_pair(
    agent: &mut dyn Agent,
    world: &Arc<World>,
    cfg: &SimConfig,
    pair: usize,
    seed: u64,
) -> (EpisodeStats, Vec<f64>) {
    let mut env = Env::new(world.clone(), cfg.clone()).expect("valid sim config");
    env.set_coverage_enabled(false);
    let obs = env.reset(pair, seed).expect("pair exists").clone();
    agent.reset(&EpisodeStart {
        goal: obs.goal,
        goal_radius: cfg.episode.goal_radius,
        dt: cfg.robot.dt,
        seed,
    });
    let mut times = Vec::new();
    let mut cmd = agent.act(&obs);
    loop {
        let out = env.step(cmd);
        if out.terminated || out.truncated {
            break;
        }
        let t0 = std::time::Instant::now();
        cmd = agent.act(env.observation().expect("episode running"));
        if cmd != Twist::ZERO {
            times.push(t0.elapsed().as_secs_f64());
        }
    }
    (env.stats(), times)
}

#[test]
#[ignore = "measurement; run with --ignored --nocapture in release"]
fn measure_topomap_on_builtin_scenarios() {
    use toponav_nav::{FrontierAgent, FrontierConfig};
    use toponav_sim::Scenario;
    let spl = |s: &EpisodeStats| {
        if s.success {
            s.shortest_path_m / s.path_length_m.max(s.shortest_path_m)
        } else {
            0.0
        }
    };
    for size in [20.0, 40.0] {
        let mut cfg = SimConfig::default();
        cfg.scenario.size = size;
        for sc in Scenario::ALL {
            let (mut ok, mut ok_f, mut n, mut s_t, mut s_f) = (0, 0, 0, 0.0, 0.0);
            let mut times = Vec::new();
            for world_seed in 0..2u64 {
                let world = Arc::new(sc.generate(world_seed, &cfg).unwrap());
                for pair in 0..world.pairs.len() {
                    let seed = world_seed * 1000 + pair as u64;
                    let mut a = TopomapAgent::new(TopomapConfig::default(), dwa_for(&cfg)).unwrap();
                    let (s, mut t) = run_pair(&mut a, &world, &cfg, pair, seed);
                    times.append(&mut t);
                    let mut f =
                        FrontierAgent::new(FrontierConfig::default(), dwa_for(&cfg)).unwrap();
                    let (sf, _) = run_pair(&mut f, &world, &cfg, pair, seed);
                    if !s.success {
                        eprintln!(
                            "{} {size} m world {world_seed} pair {pair}: topomap failed {s:?} {:?}",
                            sc.name(),
                            a.summary().counters
                        );
                    }
                    ok += s.success as usize;
                    ok_f += sf.success as usize;
                    s_t += spl(&s);
                    s_f += spl(&sf);
                    n += 1;
                }
            }
            times.sort_by(f64::total_cmp);
            eprintln!(
                "{} {size} m: topomap {ok}/{n} (SPL {:.3}), frontier {ok_f}/{n} (SPL {:.3}); topomap act median {:.3} ms, p99 {:.3} ms, max {:.2} ms",
                sc.name(),
                s_t / n as f64,
                s_f / n as f64,
                1e3 * times[times.len() / 2],
                1e3 * times[times.len() * 99 / 100],
                1e3 * times.last().unwrap()
            );
        }
    }
}
