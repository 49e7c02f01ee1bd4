//! The flat learners (`toponav-no-hierarchy`, `dqn`) explore as the
//! hierarchical sub-controller does (`hdqn.flat_adaptive_epsilon`): the
//! ramp counts whole episodes as attempts at the goal, a time limit counts
//! as a failure, and once the ramp has run out epsilon follows the failure
//! rate up to the adaptive ceiling, instead of sitting at the fixed
//! schedule's floor.

use std::sync::Arc;
use toponav_eval::learners::make_learner;
use toponav_eval::runner::{run_episode, EpisodeId};
use toponav_eval::TopoNavConfig;
use toponav_sim::{Env, Scenario};

/// `sub_epsilon` after `episodes` training episodes that all time out.
fn epsilon_after_failures(method: &str, adaptive: bool, episodes: usize) -> f64 {
    let mut cfg = TopoNavConfig::default();
    cfg.hdqn.flat_adaptive_epsilon = adaptive;
    cfg.hdqn.sub_epsilon.window = 4;
    cfg.hdqn.sub_epsilon.anneal_attempts = 2;
    // Episodes too short to arrive: every one fails.
    cfg.sim.episode.time_limit_factor = 0.01;
    cfg.sim.episode.min_time_limit_s = 1.0;
    let mut agent = make_learner(method, &cfg, 1).unwrap();
    agent.set_training(true);
    let seed = 7;
    let world = Arc::new(Scenario::Open.generate(seed, &cfg.sim).unwrap());
    for pair in 0..episodes {
        let mut env = Env::new(world.clone(), cfg.sim.clone()).unwrap();
        let id = EpisodeId::new("open", seed, pair);
        let r = run_episode(&mut env, agent.as_mut(), &id).unwrap();
        assert!(!r.success);
        agent.end_episode(env.observation(), r.success);
    }
    agent.stats()["sub_epsilon"].as_f64().unwrap()
}

#[test]
fn a_failing_flat_learner_explores_at_the_adaptive_ceiling_not_the_schedule() {
    for method in ["toponav-no-hierarchy", "dqn"] {
        // Before any attempt: the ceiling of an untried goal.
        assert!((epsilon_after_failures(method, true, 0) - 1.0).abs() < 1e-6);
        // The ramp (2 episodes) has run out and every episode failed: the
        // failure rate (1) capped by the adaptive ceiling (0.3).
        let e = epsilon_after_failures(method, true, 3);
        assert!((e - 0.3).abs() < 1e-6, "{method}: {e}");
        // The fixed schedule (1 -> 0.05 over 100 000 decisions) has barely
        // moved after 3 one-second episodes.
        let e = epsilon_after_failures(method, false, 3);
        assert!(e > 0.99, "{method}: {e}");
    }
}
