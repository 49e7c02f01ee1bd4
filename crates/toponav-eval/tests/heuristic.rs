//! The `toponav-heuristic` method (Algorithms 1 and 2 with DWA) end to end.

use std::collections::HashSet;
use std::path::Path;
use std::sync::Arc;
use toponav_eval::methods::make_agent;
use toponav_eval::runner::{episode_seed, run_episode, EpisodeId};
use toponav_eval::TopoNavConfig;
use toponav_sim::scenario::load_world_file;
use toponav_sim::{Env, Scenario};

/// Entries into 0.5 m cells the robot had already been in (ground truth).
fn revisits(env: &Env) -> usize {
    let mut seen = HashSet::new();
    let mut last = None;
    let mut n = 0;
    for p in env.trajectory() {
        let c = ((p.x / 0.5).floor() as i64, (p.y / 0.5).floor() as i64);
        if last != Some(c) {
            if !seen.insert(c) {
                n += 1;
            }
            last = Some(c);
        }
    }
    n
}

#[test]
fn heuristic_reaches_the_goal_in_open_arenas_on_most_seeds() {
    let cfg = TopoNavConfig::default();
    let mut ok = 0;
    let mut total = 0;
    for seed in [11u64, 12] {
        // Training seeds: this test pins behaviour, it reports nothing.
        let w = Arc::new(Scenario::Open.generate(seed, &cfg.sim).unwrap());
        for pair in 0..5 {
            let mut env = Env::new(w.clone(), cfg.sim.clone()).unwrap();
            let mut agent =
                make_agent("toponav-heuristic", &cfg, &toponav_eval::Models::new()).unwrap();
            let id = EpisodeId {
                scenario: "open".into(),
                world_seed: seed,
                pair,
                episode_seed: episode_seed(seed, pair),
            };
            let r = run_episode(&mut env, agent.as_mut(), &id).unwrap();
            total += 1;
            ok += r.success as usize;
            let s = agent.summary();
            assert!(
                s.topomap_json.is_some() && s.nodes.len() >= 2,
                "start and goal nodes at least"
            );
            assert_eq!(s.reward_terms.len(), 11, "ten terms and the total");
        }
    }
    assert!(ok >= 8, "reached the goal in {ok} of {total} open episodes");
}

#[test]
fn heuristic_escapes_a_dead_end_that_traps_dwa_and_revisits_less() {
    let cfg = TopoNavConfig::default();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/dead_end.toml");
    let w = Arc::new(load_world_file(&path, &cfg.sim, 0).unwrap());
    let mut out = Vec::new();
    for m in ["dwa", "toponav-heuristic"] {
        let (mut ok, mut rev) = (0, 0);
        for seed in 0..6u64 {
            let mut env = Env::new(w.clone(), cfg.sim.clone()).unwrap();
            let mut agent = make_agent(m, &cfg, &toponav_eval::Models::new()).unwrap();
            let id = EpisodeId {
                scenario: "world:dead_end".into(),
                world_seed: 0,
                pair: 0,
                episode_seed: seed,
            };
            let r = run_episode(&mut env, agent.as_mut(), &id).unwrap();
            ok += r.success as usize;
            rev += revisits(&env);
        }
        out.push((m, ok, rev));
    }
    let (dwa, heur) = (out[0], out[1]);
    // Measured with these seeds: dwa 0 of 6 (793 revisits), heuristic 2 of 6
    // (213 revisits): escapes work, but often too slowly for the time limit.
    assert_eq!(
        dwa.1, 0,
        "driving straight at the goal stays in the dead end: {out:?}"
    );
    assert!(
        heur.1 >= 2,
        "the heuristic gets out and reaches the goal: {out:?}"
    );
    assert!(heur.2 < dwa.2, "fewer revisited cells: {out:?}");
}
