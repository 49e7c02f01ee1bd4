//! An external policy (what the Python binding and `toponav.evaluate`
//! plug in) replaces exactly one level of the h-DQN agent: a policy that
//! answers with the agent's own greedy choice reproduces the agent's
//! episode bit for bit, and a policy that answers otherwise drives the
//! robot its own way.

use std::sync::{Arc, Mutex};
use toponav_eval::learned::trained_agent;
use toponav_eval::runner::{episode_seed, run_episode, EpisodeId};
use toponav_eval::{EpisodeRecord, MethodRegistry, TopoNavConfig};
use toponav_learn::hdqn::{ExternalPolicy, HdqnAgent, Level, MetaQuery, SubQuery};
use toponav_sim::{Env, Scenario};

const WORLD_SEED: u64 = 17;

/// Answers with the agent's own networks (greedy), counting calls and
/// the rewards handed over.
struct Mirror {
    level: Level,
    net: HdqnAgent,
    calls: Arc<Mutex<(usize, f64)>>,
    fixed: Option<usize>,
}

impl ExternalPolicy for Mirror {
    fn level(&self) -> Level {
        self.level
    }
    fn sub(&mut self, q: &SubQuery<'_>) -> usize {
        assert_eq!(q.state.len(), self.net.sub_state_dim());
        assert_eq!(q.mask.len(), 7);
        assert!(q.reward.is_finite());
        let mut c = self.calls.lock().unwrap();
        c.0 += 1;
        c.1 += q.reward;
        self.fixed.unwrap_or_else(|| {
            let s = self.net.sub_learner();
            s.greedy(q.state, Some(q.mask)).unwrap_or(0)
        })
    }
    fn meta(&mut self, q: &MetaQuery<'_>) -> usize {
        assert_eq!(q.state.len(), self.net.meta_state_dim());
        assert!(q.mask[0], "slot 0 (the goal) always holds a candidate");
        assert_eq!(q.mask.iter().filter(|&&m| m).count(), q.candidates.len());
        let mut c = self.calls.lock().unwrap();
        c.0 += 1;
        c.1 += q.reward;
        self.fixed.unwrap_or_else(|| {
            let m = self.net.meta_learner();
            m.greedy(q.state, Some(q.mask)).unwrap_or(0)
        })
    }
}

fn episode(cfg: &TopoNavConfig, agent: &mut HdqnAgent, pair: usize) -> EpisodeRecord {
    let world = Arc::new(Scenario::Open.generate(WORLD_SEED, &cfg.sim).unwrap());
    let mut env = Env::new(world, cfg.sim.clone()).unwrap();
    cfg.perception
        .plug(&mut env, "toponav", &toponav_eval::Models::new())
        .unwrap();
    let id = EpisodeId {
        scenario: "open".into(),
        world_seed: WORLD_SEED,
        pair,
        episode_seed: episode_seed(WORLD_SEED, pair),
    };
    run_episode(&mut env, agent, &id).unwrap()
}

fn with_policy(
    cfg: &TopoNavConfig,
    level: Level,
    fixed: Option<usize>,
    pair: usize,
) -> (EpisodeRecord, usize, f64) {
    let mut agent = trained_agent("toponav", cfg, &toponav_eval::Models::new()).unwrap();
    let calls = Arc::new(Mutex::new((0, 0.0)));
    agent.set_external(Some(Arc::new(Mutex::new(Mirror {
        level,
        net: agent.clone(),
        calls: calls.clone(),
        fixed,
    }))));
    assert_eq!(agent.external_level(), Some(level));
    let rec = episode(cfg, &mut agent, pair);
    let (n, r) = *calls.lock().unwrap();
    (rec, n, r)
}

#[test]
fn mirroring_either_level_reproduces_the_agent_exactly() {
    let cfg = TopoNavConfig::default();
    for pair in [0, 3] {
        let mut own = trained_agent("toponav", &cfg, &toponav_eval::Models::new()).unwrap();
        let reference = episode(&cfg, &mut own, pair);
        for level in [Level::Sub, Level::Meta] {
            let (rec, calls, reward) = with_policy(&cfg, level, None, pair);
            assert_eq!(rec, reference, "pair {pair}, {level:?}");
            assert!(calls > 0, "{level:?} never asked");
            // A policy asked once (the meta-controller picking the goal
            // and driving straight to it) has had no reward yet.
            assert!(reward.is_finite(), "{level:?}: {reward}");
            assert!(
                calls == 1 || reward != 0.0,
                "{level:?}: {calls} calls, reward {reward}"
            );
        }
    }
}

#[test]
fn the_external_policy_is_in_control() {
    let cfg = TopoNavConfig::default();
    // Always "turn left in place" (primitive 5): the robot goes nowhere.
    let (rec, calls, _) = with_policy(&cfg, Level::Sub, Some(5), 0);
    assert!(!rec.success);
    assert!(calls > 100, "{calls}");
    let reference = episode(
        &cfg,
        &mut trained_agent("toponav", &cfg, &toponav_eval::Models::new()).unwrap(),
        0,
    );
    assert!(
        rec.path_length_m < 0.25 * reference.path_length_m.max(1.0),
        "{} vs {}",
        rec.path_length_m,
        reference.path_length_m
    );
    // Always the goal (slot 0) at the meta level: still a valid episode.
    let (rec, calls, _) = with_policy(&cfg, Level::Meta, Some(0), 0);
    assert!(calls >= 1);
    assert!(rec.time_s > 0.0);
}

#[test]
fn a_registered_method_gets_the_detector_it_asks_for() {
    let mut reg = MethodRegistry::new();
    reg.register_with_detector(
        "mine",
        toponav_eval::perception::DetectorChoice::Cnn,
        |cfg| {
            let mut a = trained_agent("toponav", cfg, &toponav_eval::Models::new())?;
            a.rename("mine");
            Ok(Box::new(a))
        },
    )
    .unwrap();
    reg.register("plain", |cfg| {
        let mut a = trained_agent("toponav", cfg, &toponav_eval::Models::new())?;
        a.rename("plain");
        Ok(Box::new(a))
    })
    .unwrap();
    use toponav_eval::perception::DetectorChoice;
    assert_eq!(reg.detector("mine"), DetectorChoice::Cnn);
    assert_eq!(reg.detector("plain"), DetectorChoice::Oracle);
    assert_eq!(
        reg.detector("toponav-no-attention"),
        DetectorChoice::CnnNoAttention
    );
    let a = reg
        .make(
            "mine",
            &TopoNavConfig::default(),
            &toponav_eval::Models::new(),
        )
        .unwrap();
    assert_eq!(a.name(), "mine");
}
