//! Closed-loop tests of the `topomap` baseline in the simulator: a U-shaped
//! trap that holds the reactive DWA (see `common::u_trap`), which Topomap
//! leaves through the portals of its cluster graph.
//!
//! The ignored test measures success, SPL and `act` time against the
//! `frontier` baseline on the built-in scenarios at 20 m and 40 m (`cargo
//! test --release -p toponav-nav --test topomap_closed_loop -- --ignored
//! --nocapture`).

mod common;

use common::{counter, dwa_for, run, spl, u_trap};
use std::sync::Arc;
use toponav_core::Agent;
use toponav_nav::{DwaAgent, TopomapAgent, TopomapConfig};
use toponav_sim::SimConfig;

#[test]
fn topomap_escapes_the_u_trap_where_dwa_does_not() {
    let cfg = SimConfig::default();
    let world = u_trap(&cfg);
    let mut dwa = DwaAgent::new(dwa_for(&cfg)).unwrap();
    let (d, _) = run(&mut dwa, &world, &cfg, 0, 7);
    assert!(!d.success, "the trap must hold the reactive DWA: {d:?}");
    for seed in [7, 8] {
        let mut a = TopomapAgent::new(TopomapConfig::default(), dwa_for(&cfg)).unwrap();
        let (s, _) = run(&mut a, &world, &cfg, 0, seed);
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

#[test]
#[ignore = "measurement; run with --ignored --nocapture in release"]
fn measure_topomap_on_builtin_scenarios() {
    use toponav_nav::{FrontierAgent, FrontierConfig};
    use toponav_sim::Scenario;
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
                    let (s, mut t) = run(&mut a, &world, &cfg, pair, seed);
                    times.append(&mut t);
                    let mut f =
                        FrontierAgent::new(FrontierConfig::default(), dwa_for(&cfg)).unwrap();
                    let (sf, _) = run(&mut f, &world, &cfg, pair, seed);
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
