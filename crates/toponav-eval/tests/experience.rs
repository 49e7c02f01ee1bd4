//! The experience-based baselines (`placenav`, `ving`, `ltvn`) in the
//! harness: the teach traversal, that each method navigates with it, that
//! `ltvn` learns across the episodes of a world, and that results do not
//! depend on the number of threads. Training seeds only.

use std::sync::Arc;
use toponav_core::Agent;
use toponav_eval::evaluate::{run_plan, EvalPlan, ScenarioSource};
use toponav_eval::methods::detector_for;
use toponav_eval::methods::make_agent;
use toponav_eval::runner::{episode_seed, run_episode, EpisodeId};
use toponav_eval::teach::{prepare_agent, teach_traversal};
use toponav_eval::EpisodeRecord;
use toponav_eval::TopoNavConfig;
use toponav_sim::coverage::FreeMask;
use toponav_sim::world::World;
use toponav_sim::{Env, Scenario};

const SEED: u64 = 4242; // a training seed

fn cfg() -> TopoNavConfig {
    let mut c = TopoNavConfig::default();
    c.teach.duration_s = 150.0; // a shorter budget keeps the test fast
    c
}

/// A world of `scenario` with its free mask, and an env for `method` on it.
fn setup(
    scenario: Scenario,
    method: &str,
    cfg: &TopoNavConfig,
) -> (Arc<World>, Arc<FreeMask>, Env) {
    let world = Arc::new(scenario.generate(SEED, &cfg.sim).unwrap());
    let mask = Arc::new(FreeMask::new(&world, cfg.sim.coverage.resolution));
    let mut env = Env::with_free_mask(world.clone(), cfg.sim.clone(), mask.clone()).unwrap();
    cfg.perception
        .plug(&mut env, method, &toponav_eval::Models::new())
        .unwrap();
    (world, mask, env)
}

/// Runs pair `pair` of the env's world with `agent`, prepared as the
/// harness does (teach traversal once, the initial pose every episode).
fn episode(
    env: &mut Env,
    agent: &mut dyn Agent,
    mask: &Arc<FreeMask>,
    cfg: &TopoNavConfig,
    pair: usize,
    given: &mut bool,
) -> EpisodeRecord {
    let world = env.world().clone();
    prepare_agent(
        agent,
        &world,
        mask,
        cfg,
        SEED,
        world.pairs[pair].start,
        given,
        &toponav_eval::Models::new(),
    )
    .unwrap();
    let id = EpisodeId {
        scenario: world.name.clone(),
        world_seed: SEED,
        pair,
        episode_seed: episode_seed(SEED, pair),
    };
    run_episode(env, agent, &id).unwrap()
}

#[test]
fn the_teach_traversal_spends_its_budget_and_is_deterministic() {
    let cfg = cfg();
    let world = Arc::new(Scenario::Open.generate(SEED, &cfg.sim).unwrap());
    let mask = Arc::new(FreeMask::new(&world, cfg.sim.coverage.resolution));
    let a = teach_traversal(
        &world,
        &mask,
        &cfg,
        SEED,
        detector_for("placenav"),
        &toponav_eval::Models::new(),
    )
    .unwrap();
    let b = teach_traversal(
        &world,
        &mask,
        &cfg,
        SEED,
        detector_for("placenav"),
        &toponav_eval::Models::new(),
    )
    .unwrap();
    assert_eq!(a, b);
    assert!(
        a.duration_s >= cfg.teach.duration_s - 1.0 && a.duration_s <= cfg.teach.duration_s + 0.2,
        "{}",
        a.duration_s
    );
    assert!(a.length_m > 50.0, "drove {} m", a.length_m);
    // Keyframes every 0.5 m (or turn): at least one per metre driven.
    assert!(
        a.keyframes.len() as f64 >= a.length_m,
        "{}",
        a.keyframes.len()
    );
    // Keyframes carry the CNN detector's features somewhere on the tour.
    assert!(a.keyframes.iter().any(|k| !k.detections.is_empty()));
    // Map-frame poses lie in the arena.
    for k in &a.keyframes {
        let p = k.pose.position();
        assert!(
            p.x >= world.min.x - 1.0 && p.x <= world.max.x + 1.0,
            "{p:?}"
        );
    }
    // Keyframes keep the camera frame at half resolution.
    let cam = &cfg.perception.camera;
    let (w, h) = (cam.width / 2, cam.height / 2);
    assert!(a
        .keyframes
        .iter()
        .all(|k| k.image.as_ref().is_some_and(
            |im| (im.width, im.height) == (w, h) && im.data.len() == (w * h * 3) as usize
        )));
    // Another seed is another tour.
    let c = teach_traversal(
        &world,
        &mask,
        &cfg,
        SEED + 1,
        detector_for("placenav"),
        &toponav_eval::Models::new(),
    )
    .unwrap();
    assert_ne!(a.keyframes.len(), 0);
    assert_ne!(a, c);
}

#[test]
fn placenav_codes_every_place_with_the_shipped_descriptor_and_near_places_look_alike() {
    use toponav_eval::place::shared_place_model;
    use toponav_nav::PlaceNavAgent;
    let cfg = cfg();
    let world = Arc::new(Scenario::Features.generate(SEED, &cfg.sim).unwrap());
    let mask = Arc::new(FreeMask::new(&world, cfg.sim.coverage.resolution));
    let exp = teach_traversal(
        &world,
        &mask,
        &cfg,
        SEED,
        detector_for("placenav"),
        &toponav_eval::Models::new(),
    )
    .unwrap();
    let net =
        shared_place_model(&cfg.experience.place_weights, &toponav_eval::Models::new()).unwrap();
    let g = PlaceNavAgent::build_graph(&exp, &cfg.experience, Some(net.as_ref()));
    let nodes = g.nodes();
    assert!(nodes.len() > 30);
    assert!(nodes.iter().all(|n| n.descriptor.code.len() == net.cfg.dim));
    let plain = PlaceNavAgent::build_graph(&exp, &cfg.experience, None);
    assert!(plain.nodes().iter().all(|n| n.descriptor.code.is_empty()));
    // In a world it was not trained on, places passed twice (within 1 m,
    // heading within 0.5 rad, 10 s or more apart) look more alike than
    // places 6 m or more apart.
    let (mut near, mut far) = (Vec::new(), Vec::new());
    for (i, a) in nodes.iter().enumerate() {
        for b in &nodes[i + 1..] {
            let d = a.pose.position().dist(b.pose.position());
            let turn = toponav_core::normalize_angle(a.pose.theta - b.pose.theta).abs();
            let c = a.descriptor.code_distance(&b.descriptor).unwrap();
            if d <= 1.0 && turn <= 0.5 && (b.time_s - a.time_s).abs() >= 10.0 {
                near.push(c);
            } else if d >= 6.0 {
                far.push(c);
            }
        }
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    assert!(!near.is_empty() && !far.is_empty());
    assert!(
        mean(&near) < 0.7 * mean(&far),
        "near {:.3} ({}) far {:.3} ({})",
        mean(&near),
        near.len(),
        mean(&far),
        far.len()
    );
}

#[test]
fn each_experience_method_reaches_most_goals_of_a_training_world() {
    let cfg = cfg();
    for m in ["placenav", "ving", "ltvn"] {
        let (_, mask, mut env) = setup(Scenario::Open, m, &cfg);
        let mut agent = make_agent(m, &cfg, &toponav_eval::Models::new()).unwrap();
        assert!(agent.needs_experience(), "{m}");
        assert_eq!(agent.lifelong(), m == "ltvn");
        let mut given = false;
        let mut ok = 0;
        for pair in 0..4 {
            if m != "ltvn" {
                agent = make_agent(m, &cfg, &toponav_eval::Models::new()).unwrap();
                given = false;
            }
            let r = episode(&mut env, agent.as_mut(), &mask, &cfg, pair, &mut given);
            ok += usize::from(r.success);
            let s = agent.summary();
            assert!(s.nodes.len() > 30, "{m}: {} places", s.nodes.len());
            assert!(!s.edges.is_empty(), "{m}");
            // (Later ltvn episodes may find the graph cut where edges failed
            // and drive straight at the goal.)
            if pair == 0 || m != "ltvn" {
                assert!(
                    !s.subgoals.is_empty(),
                    "{m} chose no subgoal in pair {pair}"
                );
            }
        }
        assert!(ok >= 3, "{m} reached {ok} of 4 goals");
    }
}

/// Counter `k` of an agent's summary.
fn counter(a: &dyn Agent, k: &str) -> f64 {
    a.summary()
        .counters
        .iter()
        .find(|c| c.0 == k)
        .map(|c| c.1)
        .unwrap_or_else(|| panic!("no counter {k}"))
}

#[test]
fn ltvn_keeps_learning_across_the_episodes_of_a_world() {
    let cfg = cfg();
    let (_, mask, mut env) = setup(Scenario::Features, "ltvn", &cfg);
    let mut agent = make_agent("ltvn", &cfg, &toponav_eval::Models::new()).unwrap();
    let mut given = false;
    let mut confirmed = Vec::new();
    for pair in 0..3 {
        episode(&mut env, agent.as_mut(), &mask, &cfg, pair, &mut given);
        assert_eq!(
            counter(agent.as_ref(), "lifelong_episodes"),
            (pair + 1) as f64
        );
        confirmed.push(counter(agent.as_ref(), "edges_confirmed"));
    }
    // Traversed edges accumulate over the episodes: the graph carries what
    // the robot drove.
    assert!(confirmed[0] > 0.0, "{confirmed:?}");
    assert!(confirmed[2] > confirmed[0], "{confirmed:?}");
}

#[test]
fn ltvn_adds_the_edges_it_drove_that_the_graph_lacked() {
    let cfg = cfg();
    let (_, mask, mut env) = setup(Scenario::Terrain, "ltvn", &cfg);
    let mut agent = make_agent("ltvn", &cfg, &toponav_eval::Models::new()).unwrap();
    let mut given = false;
    let mut added = Vec::new();
    for pair in 0..4 {
        episode(&mut env, agent.as_mut(), &mask, &cfg, pair, &mut given);
        added.push(counter(agent.as_ref(), "edges_added"));
    }
    // In the terrain world the robot leaves its route (detours around
    // slopes) and localises at places the graph had not joined to where it
    // came from: those traversals become edges.
    assert!(added[3] > 0.0, "{added:?}");
}

#[test]
fn lifelong_results_do_not_depend_on_the_number_of_threads() {
    let cfg = cfg();
    let plan = EvalPlan {
        scenarios: vec![ScenarioSource::Builtin(Scenario::Open)],
        methods: vec!["ltvn".into(), "ving".into()],
        episodes: 3,
        seed: SEED,
    };
    let a = run_plan(&plan, &cfg, 1, &|_, _| {}).unwrap();
    let b = run_plan(&plan, &cfg, 2, &|_, _| {}).unwrap();
    assert_eq!(a.len(), 6);
    assert_eq!(format!("{a:?}"), format!("{b:?}"));
}
