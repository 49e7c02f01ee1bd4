//! Scenario generation and environment behaviour.

use std::sync::Arc;
use toponav_core::{Pose2, Twist, Vec2};
use toponav_sim::world::{Polygon, StartGoal, World};
use toponav_sim::{Env, Scenario, SimConfig};

#[test]
fn every_scenario_generates_solvable_pairs() {
    let cfg = SimConfig::default();
    for s in Scenario::ALL {
        for seed in [0u64, 1, 2_000_000] {
            let w = s.generate(seed, &cfg).unwrap();
            assert_eq!(w.pairs.len(), 10, "{s:?}");
            for p in &w.pairs {
                assert!(w.is_free(p.start.position(), cfg.robot.limits.radius));
                let straight = p.start.position().dist(p.goal);
                assert!(
                    p.shortest_path_m >= straight - 1e-6,
                    "{} < {}",
                    p.shortest_path_m,
                    straight
                );
                assert!(straight >= 0.45 * 20.0 - 1e-9);
            }
            if s == Scenario::Open {
                assert!(
                    w.circles.len() + w.polygons.len() > 5,
                    "open needs edge landmarks"
                );
            } else {
                assert!(w.landmarks.len() > 5, "{s:?} has landmarks");
            }
        }
    }
    let f = Scenario::Features.generate(5, &cfg).unwrap();
    assert!(f.terrain.is_some(), "features has hills");
}

#[test]
fn same_seed_same_world_different_seed_different_world() {
    let cfg = SimConfig::default();
    let a = Scenario::Terrain.generate(42, &cfg).unwrap();
    let b = Scenario::Terrain.generate(42, &cfg).unwrap();
    let c = Scenario::Terrain.generate(43, &cfg).unwrap();
    assert_eq!(a.pairs, b.pairs);
    assert_eq!(a.polygons, b.polygons);
    assert_ne!(a.pairs, c.pairs);
}

#[test]
fn large_arenas_generate() {
    let mut cfg = SimConfig::default();
    cfg.scenario.size = 100.0;
    cfg.scenario.pairs_per_world = 2;
    let w = Scenario::Terrain.generate(7, &cfg).unwrap();
    assert!(w.circles.len() > 100);
}

fn corridor_world() -> World {
    let wall = Polygon::wall(Vec2::new(5.0, 0.0), Vec2::new(5.0, 10.0), 0.2);
    let mut w = World::with_shapes(
        Vec2::new(0.0, 0.0),
        Vec2::new(10.0, 10.0),
        vec![],
        vec![wall],
    );
    w.pairs = vec![StartGoal {
        start: Pose2::new(2.0, 5.0, 0.0),
        goal: Vec2::new(8.0, 5.0),
        shortest_path_m: 6.0,
    }];
    w
}

#[test]
fn collision_stops_at_contact_and_is_counted_once() {
    let mut env = Env::new(Arc::new(corridor_world()), SimConfig::default()).unwrap();
    env.reset(0, 1).unwrap();
    for _ in 0..80 {
        env.step(Twist::new(1.0, 0.0));
    }
    let p = env.true_pose().unwrap();
    // Contact: centre at 4.9 - 0.3 = 4.6 (within bisection tolerance).
    assert!(p.x <= 4.6 + 1e-9 && p.x > 4.59, "{}", p.x);
    let s = env.stats();
    assert_eq!(s.collisions, 1, "one contact event while pushing");
    assert!(s.contact_steps > 10);
    assert!(!s.success);
}

#[test]
fn same_seed_same_episode() {
    let cfg = SimConfig::default();
    let w = Arc::new(Scenario::Features.generate(3, &cfg).unwrap());
    let run = |seed| {
        let mut env = Env::new(w.clone(), cfg.clone()).unwrap();
        env.reset(0, seed).unwrap();
        let mut scans = Vec::new();
        for k in 0..50 {
            env.step(Twist::new(0.5, if k % 10 < 5 { 0.4 } else { -0.4 }));
            scans.push(env.observation().unwrap().clone());
        }
        (scans, env.stats())
    };
    let (a, sa) = run(9);
    let (b, sb) = run(9);
    assert_eq!(a, b);
    assert_eq!(sa, sb);
    let (c, _) = run(10);
    assert_ne!(a, c, "sensor noise depends on the seed");
}

#[test]
fn goal_reached_terminates_with_reward_and_time_limit_truncates() {
    let mut w = World::with_shapes(Vec2::new(0.0, 0.0), Vec2::new(10.0, 10.0), vec![], vec![]);
    w.pairs = vec![StartGoal {
        start: Pose2::new(2.0, 5.0, 0.0),
        goal: Vec2::new(5.0, 5.0),
        shortest_path_m: 3.0,
    }];
    let mut env = Env::new(Arc::new(w), SimConfig::default()).unwrap();
    env.reset(0, 1).unwrap();
    let mut out = Default::default();
    for _ in 0..100 {
        out = env.step(Twist::new(1.0, 0.0));
        if out.terminated {
            break;
        }
    }
    assert!(out.terminated && out.reached_goal && out.reward == 1.0);
    assert!(env.stats().success);
    env.reset(0, 1).unwrap();
    let mut n = 0;
    loop {
        n += 1;
        let o = env.step(Twist::ZERO);
        if o.truncated {
            break;
        }
        assert!(n < 10_000);
    }
    assert_eq!(n, 600, "60 s minimum time limit at 10 Hz");
    assert!(env.stats().timed_out);
}

#[test]
fn bumping_the_same_spot_is_one_incident_coming_back_later_is_another() {
    let mut cfg = SimConfig::default();
    cfg.robot.limits.v_reverse_max = 1.0;
    let mut env = Env::new(Arc::new(corridor_world()), cfg).unwrap();
    env.reset(0, 1).unwrap();
    let drive = |env: &mut Env, v: f64, steps: usize| {
        for _ in 0..steps {
            env.step(Twist::new(v, 0.0));
        }
    };
    drive(&mut env, 1.0, 40); // into the wall
    drive(&mut env, 0.0, 3); // pause 0.3 s (separate from contact)
    drive(&mut env, 0.3, 5); // creep into it again
    assert_eq!(
        env.stats().collisions,
        1,
        "creeping against one spot is one incident"
    );
    drive(&mut env, -0.5, 40); // back off 2 m for 4 s
    drive(&mut env, 1.0, 60); // and hit it again
    assert_eq!(env.stats().collisions, 2);
    assert!(env.stats().contact_steps > 20);
}
