//! Helpers shared by the integration tests (`mod common;` in each test
//! file): deterministic random numbers, synthetic scans and observations,
//! hand-made occupancy grids, the garbage-in checks of the map-based agents,
//! and closed-loop episodes in the simulator.

// Every test file compiles its own copy and uses only some of the helpers.
#![allow(dead_code)]

use std::f64::consts::PI;
use std::sync::Arc;
use std::time::Instant;
use toponav_core::{
    Agent, EpisodeStart, Header, LaserScan, Observation, Odometry, Pose2, Twist, Vec2,
};
use toponav_nav::frontier::{CellState, OccupancyGrid};
use toponav_nav::{DwaConfig, FrontierConfig};
use toponav_sim::scenario::assign_pairs;
use toponav_sim::world::{Polygon, World};
use toponav_sim::{Env, EpisodeStats, SimConfig};

/// Deterministic uniform numbers in `[0, 1)` (LCG), no RNG dependency.
pub struct Lcg(pub u64);

impl Lcg {
    pub fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// 360 beams over the full circle from `-pi`; `f(angle)` gives each range.
pub fn scan(f: impl Fn(f64) -> f32) -> LaserScan {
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

/// An observation at `pose` driving at 0.3 m/s towards `goal`, with `scan`
/// stamped `t` and numbered `seq`.
pub fn obs(pose: Pose2, goal: Vec2, scan: LaserScan, t: f64, seq: u64) -> Observation {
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

/// The episode start of the agent unit tests: goal (8, 0), radius 0.5 m,
/// 0.1 s control period, seed 1.
pub fn unit_start() -> EpisodeStart {
    EpisodeStart {
        goal: Vec2::new(8.0, 0.0),
        goal_radius: 0.5,
        dt: 0.1,
        seed: 1,
    }
}

/// A grid of `nx` x `ny` cells of 0.2 m, all unknown, cell (i, j) at global
/// (i, j) (its corner at the odom origin).
pub fn blank_grid(nx: usize, ny: usize) -> OccupancyGrid {
    let cfg = FrontierConfig {
        grow_margin_m: 0.0,
        ..FrontierConfig::default()
    };
    let mut g = OccupancyGrid::new(&cfg);
    let far = Vec2::new(nx as f64 * 0.2 - 0.01, ny as f64 * 0.2 - 0.01);
    g.reserve(Vec2::new(0.01, 0.01), far);
    assert_eq!((g.geom().nx, g.geom().ny, g.geom().x0), (nx, ny, 0));
    g
}

/// Sets the cells `xs` x `ys` (local columns and rows) of `g` to `s`.
pub fn set(
    g: &mut OccupancyGrid,
    xs: std::ops::Range<usize>,
    ys: std::ops::Range<usize>,
    s: CellState,
) {
    let nx = g.geom().nx;
    for y in ys {
        for x in xs.clone() {
            g.set_state(y * nx + x, s);
        }
    }
}

/// Malformed scans: empty, all `NaN`, absurdly far, all `-inf`, and `wall`
/// with an infinite increment and a `NaN` maximum range.
pub fn garbage_scans(wall: &LaserScan) -> [LaserScan; 5] {
    [
        LaserScan::default(),
        scan(|_| f32::NAN),
        scan(|_| 1e30),
        scan(|_| f32::NEG_INFINITY),
        LaserScan {
            angle_increment: f64::INFINITY,
            range_max: f32::NAN,
            ..wall.clone()
        },
    ]
}

/// Garbage in, finite commands out: `a` (set up for `goal`) is fed the
/// [`garbage_scans`], then an observation at the goal (0, 0), then `wall`
/// from non-finite and absurd poses.
pub fn assert_garbage_gives_finite_commands(a: &mut dyn Agent, goal: Vec2, wall: &LaserScan) {
    for (i, s) in garbage_scans(wall).iter().enumerate() {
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
        let t = a.act(&obs(pose, goal, wall.clone(), 1.0, 99));
        assert!(t.v.is_finite() && t.w.is_finite());
    }
}

/// Step `i` of a random-garbage run: a pose and goal that jump by small,
/// far and absurd amounts (cycling with `i`), and a scan of random length,
/// limits and ranges with special values mixed in.
pub fn random_observation(rng: &mut Lcg, i: u64) -> Observation {
    let specials = [
        f32::NAN,
        f32::INFINITY,
        f32::NEG_INFINITY,
        0.0,
        -1.0,
        1e30,
        f32::MAX,
    ];
    let mut pick = |scale: f64| (rng.next() - 0.5) * scale;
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
    obs(pose, goal, s, i as f64 * 0.1, i)
}

/// Counter `name` of the agent's summary; panics when it has none.
pub fn counter(a: &dyn Agent, name: &str) -> f64 {
    let s = a.summary();
    let v = s.counters.iter().find(|(k, _)| k == name).map(|(_, v)| *v);
    v.unwrap_or_else(|| panic!("no counter {name}: {:?}", s.counters))
}

/// The DWA config matched to the simulated robot (as the eval harness does).
pub fn dwa_for(cfg: &SimConfig) -> DwaConfig {
    DwaConfig::for_robot(cfg.robot.limits)
}

/// Runs pair `pair` of `world` to the end; returns the ground-truth stats
/// and the wall-clock seconds of every `act` call that returned a non-zero
/// command (an agent that believes it is at the goal, when odometry drift
/// put it just outside, returns at once for the rest of the episode).
pub fn run(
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
        dt: cfg.robot.limits.dt,
        seed,
    });
    let mut times = Vec::new();
    let mut timed_act = |agent: &mut dyn Agent, obs: &Observation| {
        let t0 = Instant::now();
        let cmd = agent.act(obs);
        let dt = t0.elapsed().as_secs_f64();
        if cmd != Twist::ZERO {
            times.push(dt);
        }
        cmd
    };
    let mut cmd = timed_act(agent, &obs);
    loop {
        let out = env.step(cmd);
        if out.terminated || out.truncated {
            break;
        }
        cmd = timed_act(agent, env.observation().expect("episode running"));
    }
    (env.stats(), times)
}

/// A 30 m x 20 m arena with a U open to the left: the bottom at x = 15
/// (y 4..16), arms along y = 4 and y = 16 from x = 7. The robot starts deep
/// inside facing the bottom, at (12, 10); the goal is at (24, 10), 9 m
/// behind the bottom.
pub fn u_trap(cfg: &SimConfig) -> Arc<World> {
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

/// Success weighted by path length of one episode (0 on failure).
pub fn spl(s: &EpisodeStats) -> f64 {
    if s.success {
        s.shortest_path_m / s.path_length_m.max(s.shortest_path_m)
    } else {
        0.0
    }
}
