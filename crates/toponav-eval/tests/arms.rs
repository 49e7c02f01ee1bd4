//! The information arms (`toponav eval --arm NAME`): the no-ground-truth
//! tour drifts and is drawn apart from the evaluation pairs, the global
//! localiser finds the robot on it without an initial pose, and the
//! same-prior arm hands topomap and TopoNav the tour. Training seeds only.

use std::sync::Arc;
use toponav_core::Agent;
use toponav_eval::arm::Arm;
use toponav_eval::methods::detector_for;
use toponav_eval::methods::make_agent;
use toponav_eval::teach::{prepare_agent, teach_traversal};
use toponav_eval::TopoNavConfig;
use toponav_nav::experience::GlobalLocaliser;
use toponav_sim::coverage::FreeMask;
use toponav_sim::world::World;
use toponav_sim::{Env, Scenario};

const SEED: u64 = 4243; // a training seed

fn cfg(arm: Arm) -> TopoNavConfig {
    let mut c = TopoNavConfig::default();
    c.teach.duration_s = 150.0; // a shorter budget keeps the test fast
    c.teach.arm = arm;
    c
}

/// The episode start the harness gives for `obs` (seed 1).
fn start_of(obs: &toponav_core::Observation, c: &TopoNavConfig) -> toponav_core::EpisodeStart {
    toponav_core::EpisodeStart {
        goal: obs.goal,
        goal_radius: c.sim.episode.goal_radius,
        dt: c.sim.robot.limits.dt,
        seed: 1,
    }
}

fn world(cfg: &TopoNavConfig) -> (Arc<World>, Arc<FreeMask>) {
    let w = Arc::new(Scenario::Features.generate(SEED, &cfg.sim).unwrap());
    let mask = Arc::new(FreeMask::new(&w, cfg.sim.coverage.resolution));
    (w, mask)
}

#[test]
fn the_no_ground_truth_tour_differs_from_the_reference_tour_and_same_prior_keeps_it() {
    let (w, mask) = world(&cfg(Arm::Reference));
    let d = detector_for("placenav");
    let reference = teach_traversal(
        &w,
        &mask,
        &cfg(Arm::Reference),
        SEED,
        d,
        &toponav_eval::Models::new(),
    )
    .unwrap();
    let same = teach_traversal(
        &w,
        &mask,
        &cfg(Arm::SamePrior),
        SEED,
        d,
        &toponav_eval::Models::new(),
    )
    .unwrap();
    let blind = teach_traversal(
        &w,
        &mask,
        &cfg(Arm::NoGroundTruth),
        SEED,
        d,
        &toponav_eval::Models::new(),
    )
    .unwrap();
    assert_eq!(reference, same);
    assert!(!blind.is_empty());
    assert!(blind.duration_s >= 149.0, "{}", blind.duration_s);
    // Other waypoints: the tours start elsewhere.
    let (a, b) = (reference.keyframes[0].pose, blind.keyframes[0].pose);
    assert!(a.position().dist(b.position()) > 0.5, "{a:?} {b:?}");
}

#[test]
fn the_global_localiser_finds_the_start_of_most_episodes_on_a_dead_reckoned_tour() {
    let mut c = cfg(Arm::NoGroundTruth);
    c.teach.duration_s = 300.0; // the evaluation's budget
    let (w, mask) = world(&c);
    let exp = teach_traversal(
        &w,
        &mask,
        &c,
        SEED,
        detector_for("placenav"),
        &toponav_eval::Models::new(),
    )
    .unwrap();
    let loc = GlobalLocaliser::new(&exp);
    let mut env = Env::with_free_mask(w.clone(), c.sim.clone(), mask.clone()).unwrap();
    c.perception
        .plug(&mut env, "placenav", &toponav_eval::Models::new())
        .unwrap();
    let mut errors = Vec::new();
    for pair in 0..w.pairs.len() {
        let obs = env.reset(pair, 7 + pair as u64).unwrap().clone();
        let got = loc.locate(&obs.scan, &obs.detections.items).unwrap();
        errors.push(got.position().dist(w.pairs[pair].start.position()));
    }
    // Against the world frame, so the tour's own drift is in the error
    // (a few decimetres); a wrong place is metres off.
    errors.sort_by(f64::total_cmp);
    eprintln!("start errors (m): {errors:.2?}");
    let found = errors.iter().filter(|&&e| e < 1.5).count();
    assert!(found * 10 >= errors.len() * 8, "position errors {errors:?}");
}

#[test]
fn same_prior_gives_topomap_the_tour_and_toponav_its_topological_map() {
    let c = cfg(Arm::SamePrior);
    let (w, mask) = world(&c);
    let start = w.pairs[0].start;
    // TopoNav (Algorithm 1 over the learned agent's slots) starts from the
    // tour's map: more than its start and goal nodes before it moves.
    let mut agent = make_agent("toponav-heuristic", &c, &toponav_eval::Models::new()).unwrap();
    assert!(agent.accepts_prior_map() && !agent.accepts_experience());
    let mut given = false;
    prepare_agent(
        agent.as_mut(),
        &w,
        &mask,
        &c,
        SEED,
        start,
        &mut given,
        &toponav_eval::Models::new(),
    )
    .unwrap();
    let mut env = Env::with_free_mask(w.clone(), c.sim.clone(), mask.clone()).unwrap();
    c.perception
        .plug(&mut env, "toponav-heuristic", &toponav_eval::Models::new())
        .unwrap();
    let obs = env.reset(0, 1).unwrap().clone();
    agent.reset(&start_of(&obs, &c));
    agent.act(&obs);
    assert!(
        agent.summary().nodes.len() > 10,
        "{}",
        agent.summary().nodes.len()
    );
    // In the reference arm the same agent starts empty.
    let r = cfg(Arm::Reference);
    let mut fresh = make_agent("toponav-heuristic", &r, &toponav_eval::Models::new()).unwrap();
    let mut given = false;
    prepare_agent(
        fresh.as_mut(),
        &w,
        &mask,
        &r,
        SEED,
        start,
        &mut given,
        &toponav_eval::Models::new(),
    )
    .unwrap();
    assert!(!given);
    // topomap takes the tour itself and knows the grid before it moves.
    let mut topo = make_agent("topomap", &c, &toponav_eval::Models::new()).unwrap();
    assert!(topo.accepts_experience() && !topo.needs_experience());
    let mut given = false;
    prepare_agent(
        topo.as_mut(),
        &w,
        &mask,
        &c,
        SEED,
        start,
        &mut given,
        &toponav_eval::Models::new(),
    )
    .unwrap();
    assert!(given);
    topo.reset(&start_of(&obs, &c));
    let known = |a: &dyn Agent| {
        a.summary()
            .counters
            .iter()
            .find(|(k, _)| k == "known_cells")
            .map_or(0.0, |x| x.1)
    };
    topo.act(&obs);
    let mut plain = make_agent("topomap", &r, &toponav_eval::Models::new()).unwrap();
    plain.reset(&start_of(&obs, &c));
    plain.act(&obs);
    assert!(known(topo.as_ref()) > 2.0 * known(plain.as_ref()));
}
