//! `hdqn.remember_openings`: the scan's openings become subgoal nodes of
//! the map at meta decisions, so an episode's map holds more nodes; off
//! (the default) the agent is the one the shipped weights were trained
//! as.

use std::sync::Arc;
use toponav_eval::methods::make_agent;
use toponav_eval::runner::{run_episode, EpisodeId};
use toponav_eval::TopoNavConfig;
use toponav_sim::{Env, Scenario};

/// Map nodes at the end of each of the first pairs of a terrain world.
fn map_nodes(remember: bool) -> Vec<u32> {
    let mut cfg = TopoNavConfig::default();
    cfg.hdqn.remember_openings = remember;
    let seed = 1_000_002;
    let world = Arc::new(Scenario::Terrain.generate(seed, &cfg.sim).unwrap());
    (0..3)
        .map(|pair| {
            let mut env = Env::new(world.clone(), cfg.sim.clone()).unwrap();
            cfg.perception
                .plug(&mut env, "toponav-heuristic", &toponav_eval::Models::new())
                .unwrap();
            let mut agent =
                make_agent("toponav-heuristic", &cfg, &toponav_eval::Models::new()).unwrap();
            let id = EpisodeId::new("terrain", seed, pair);
            run_episode(&mut env, agent.as_mut(), &id)
                .unwrap()
                .map_nodes
                .unwrap()
        })
        .collect()
}

#[test]
fn remembered_openings_grow_the_map_and_the_default_leaves_it() {
    assert!(!TopoNavConfig::default().hdqn.remember_openings);
    let (off, on) = (map_nodes(false), map_nodes(true));
    assert_eq!(off, map_nodes(false));
    let (a, b): (u32, u32) = (off.iter().sum(), on.iter().sum());
    assert!(b > a, "off {off:?} on {on:?}");
}
