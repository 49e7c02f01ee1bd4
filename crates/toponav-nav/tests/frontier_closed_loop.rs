//! Closed-loop tests of the `frontier` baseline in the simulator: a U-shaped
//! trap whose bottom blocks the straight line to the goal. The reactive
//! `dwa` agent drives into the trap and stays there; the frontier agent
//! maps the trap, leaves through its mouth and goes around; so does
//! `frontier-nearest`.
//!
//! The ignored tests measure (`cargo test --release -p toponav-nav --test
//! frontier_closed_loop -- --ignored --nocapture`): time per `act` on a 40 m
//! world, and success over 20 episodes of each built-in scenario.

mod common;

use common::{counter, dwa_for, run, spl, u_trap};
use std::sync::Arc;
use toponav_core::{Agent, Pose2, Vec2};
use toponav_nav::{DwaAgent, FrontierAgent, FrontierConfig, FrontierRule};
use toponav_sim::scenario::assign_pairs;
use toponav_sim::world::World;
use toponav_sim::{Scenario, SimConfig};

fn frontier(cfg: &SimConfig) -> FrontierAgent {
    FrontierAgent::new(FrontierConfig::default(), dwa_for(cfg)).expect("valid config")
}

#[test]
fn frontier_escapes_the_u_trap_where_dwa_does_not() {
    let cfg = SimConfig::default();
    let world = u_trap(&cfg);
    let mut dwa = DwaAgent::new(dwa_for(&cfg)).unwrap();
    let (d, _) = run(&mut dwa, &world, &cfg, 0, 7);
    eprintln!("dwa: {d:?}");
    assert!(!d.success, "the trap must hold the reactive DWA: {d:?}");
    for seed in [7, 8] {
        let mut f = frontier(&cfg);
        let (s, times) = run(&mut f, &world, &cfg, 0, seed);
        eprintln!(
            "frontier seed {seed}: {s:?}\n  counters {:?}\n  mean act {:.3} ms",
            f.summary().counters,
            1e3 * times.iter().sum::<f64>() / times.len() as f64
        );
        assert!(s.success, "seed {seed}: {s:?}");
        assert!(s.time_s < s.time_limit_s);
        assert!(s.collisions <= 1, "seed {seed}: {s:?}");
        assert!(counter(&f, "frontier_targets") >= 1.0);
        assert!(counter(&f, "goal_plans") >= 1.0);
    }
}

#[test]
fn frontier_drives_straight_to_a_visible_goal() {
    // Open 20 m arena, goal 12 m ahead: known free space reaches it within
    // the first seconds, so the run is close to the straight line.
    let cfg = SimConfig::default();
    let mut w = World::with_shapes(Vec2::new(0.0, 0.0), Vec2::new(20.0, 20.0), vec![], vec![]);
    let pairs = [(Pose2::new(4.0, 10.0, 0.5), Vec2::new(16.0, 10.0))];
    w.pairs = assign_pairs(&w, &cfg, &pairs).unwrap();
    let world = Arc::new(w);
    let mut f = frontier(&cfg);
    let (s, _) = run(&mut f, &world, &cfg, 0, 3);
    eprintln!("open: {s:?} {:?}", f.summary().counters);
    assert!(s.success && s.collisions == 0, "{s:?}");
    assert!(s.path_length_m < 13.5, "{s:?}");
}

#[test]
fn frontier_nearest_reaches_the_goal_of_the_open_arena_and_the_u_trap() {
    // Yamauchi's rule ignores the goal until known space reaches it, then
    // plans to it (`goal_plans`): it still gets there on both worlds.
    let cfg = SimConfig::default();
    let mut w = World::with_shapes(Vec2::new(0.0, 0.0), Vec2::new(20.0, 20.0), vec![], vec![]);
    let pairs = [(Pose2::new(4.0, 10.0, 0.5), Vec2::new(16.0, 10.0))];
    w.pairs = assign_pairs(&w, &cfg, &pairs).unwrap();
    for (name, world) in [("open", Arc::new(w)), ("u-trap", u_trap(&cfg))] {
        let mut f = FrontierAgent::with_rule(
            FrontierConfig::default(),
            dwa_for(&cfg),
            FrontierRule::Nearest,
        )
        .expect("valid config");
        let (s, _) = run(&mut f, &world, &cfg, 0, 7);
        eprintln!("{name}: {s:?} {:?}", f.summary().counters);
        assert!(s.success && s.collisions <= 1, "{name}: {s:?}");
        assert!(counter(&f, "goal_plans") >= 1.0, "{name}");
    }
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

#[test]
#[ignore = "measurement; run with --ignored --nocapture in release"]
fn measure_act_time_on_a_40m_world() {
    let mut cfg = SimConfig::default();
    cfg.scenario.size = 40.0;
    cfg.scenario.pairs_per_world = 5;
    for sc in [Scenario::Features, Scenario::Terrain] {
        let world = Arc::new(sc.generate(1, &cfg).unwrap());
        let mut all = Vec::new();
        let mut ok = 0;
        for pair in 0..world.pairs.len() {
            let mut f = frontier(&cfg);
            let (s, mut t) = run(&mut f, &world, &cfg, pair, 100 + pair as u64);
            ok += s.success as usize;
            eprintln!(
                "{} pair {pair}: success {} time {:.1}/{:.1} s, median act {:.3} ms, max {:.2} ms, grid {} cells",
                sc.name(),
                s.success,
                s.time_s,
                s.time_limit_s,
                1e3 * median(&mut t.clone()),
                1e3 * t.iter().cloned().fold(0.0, f64::max),
                counter(&f, "grid_cells")
            );
            all.append(&mut t);
        }
        let mean = all.iter().sum::<f64>() / all.len() as f64;
        eprintln!(
            "{} 40 m: {ok}/{} success; act over {} calls: median {:.3} ms, mean {:.3} ms, p99 {:.3} ms",
            sc.name(),
            world.pairs.len(),
            all.len(),
            1e3 * median(&mut all),
            1e3 * mean,
            1e3 * all[all.len() * 99 / 100]
        );
    }
}

#[test]
#[ignore = "measurement; run with --ignored --nocapture in release"]
fn measure_success_on_builtin_scenarios() {
    let cfg = SimConfig::default();
    for sc in Scenario::ALL {
        let (mut ok_f, mut ok_d, mut n) = (0, 0, 0);
        let (mut coll_f, mut coll_d) = (0, 0);
        let (mut spl_f, mut spl_d) = (0.0, 0.0);
        for world_seed in 0..2u64 {
            let world = Arc::new(sc.generate(world_seed, &cfg).unwrap());
            for pair in 0..world.pairs.len() {
                let seed = world_seed * 1000 + pair as u64;
                let mut f = frontier(&cfg);
                let (s, _) = run(&mut f, &world, &cfg, pair, seed);
                let mut d = DwaAgent::new(dwa_for(&cfg)).unwrap();
                let (sd, _) = run(&mut d, &world, &cfg, pair, seed);
                if !s.success {
                    eprintln!(
                        "{} world {world_seed} pair {pair}: frontier failed {s:?} {:?}",
                        sc.name(),
                        f.summary().counters
                    );
                }
                ok_f += s.success as usize;
                ok_d += sd.success as usize;
                coll_f += s.collisions;
                coll_d += sd.collisions;
                spl_f += spl(&s);
                spl_d += spl(&sd);
                n += 1;
            }
        }
        eprintln!(
            "{}: frontier {ok_f}/{n} (SPL {:.3}, collisions {coll_f}), \
             dwa {ok_d}/{n} (SPL {:.3}, collisions {coll_d})",
            sc.name(),
            spl_f / n as f64,
            spl_d / n as f64
        );
    }
}
