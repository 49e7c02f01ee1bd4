//! Decision tracing (`Agent::set_tracing`, `Agent::trace`): the learned
//! agent reports each meta decision's slots with their Q-values and the
//! slot it chose, Algorithm 1 its scores, `frontier` its grid; and an
//! episode is the same with tracing on or off.

use std::sync::Arc;
use toponav_core::{Agent, AgentTrace};
use toponav_eval::methods::make_agent;
use toponav_eval::runner::{run_episode_observed, EpisodeId};
use toponav_eval::TopoNavConfig;
use toponav_sim::{Env, Scenario};

/// The record (as JSON) and the traces seen at each step.
fn episode(method: &str, tracing: bool) -> (String, Vec<AgentTrace>) {
    let cfg = TopoNavConfig::default();
    let seed = 1_000_002;
    let world = Arc::new(Scenario::Features.generate(seed, &cfg.sim).unwrap());
    let mut env = Env::new(world, cfg.sim.clone()).unwrap();
    cfg.perception
        .plug(&mut env, method, &toponav_eval::Models::new())
        .unwrap();
    let mut agent = make_agent(method, &cfg, &toponav_eval::Models::new()).unwrap();
    agent.set_tracing(tracing);
    let id = EpisodeId::new("features", seed, 0);
    let mut traces = Vec::new();
    let rec = run_episode_observed(
        &mut env,
        agent.as_mut(),
        &id,
        &mut |_, a: &dyn Agent, _, _| {
            traces.extend(a.trace());
        },
    )
    .unwrap();
    (serde_json::to_string(&rec).unwrap(), traces)
}

#[test]
fn learned_agent_traces_its_decisions_and_tracing_changes_nothing() {
    let (plain, none) = episode("toponav", false);
    assert!(none.is_empty(), "no trace while tracing is off");
    let (traced, traces) = episode("toponav", true);
    assert_eq!(plain, traced, "tracing changed the episode");
    let last = traces.last().unwrap();
    let meta = last.meta.as_ref().expect("meta decisions");
    assert!(meta.index >= 1);
    assert!(meta.chosen < meta.candidates.len());
    assert!(meta
        .candidates
        .iter()
        .all(|c| c.q.is_some_and(f64::is_finite)));
    let sub = last.sub.as_ref().expect("sub decisions");
    assert!(sub.allowed[sub.action], "the chosen primitive is allowed");
    assert!(last.reward_terms.iter().any(|(k, _)| k == "total"));
    // Decision indices count up, one per decision.
    let idx: Vec<u64> = traces
        .iter()
        .filter_map(|t| t.meta.as_ref().map(|m| m.index))
        .collect();
    assert!(idx.windows(2).all(|w| w[1] == w[0] || w[1] == w[0] + 1));
}

#[test]
fn algorithm1_shows_scores_and_frontier_its_grid() {
    let (_, traces) = episode("toponav-heuristic", true);
    let meta = traces.last().unwrap().meta.as_ref().unwrap();
    assert!(meta.candidates.iter().all(|c| c.q.is_none()));
    let (_, traces) = episode("frontier", true);
    let g = traces
        .last()
        .unwrap()
        .grid
        .as_ref()
        .expect("frontier's grid");
    assert_eq!(g.cells.len(), g.width * g.height);
    assert!(g.cells.contains(&0) && g.cells.contains(&100));
}
