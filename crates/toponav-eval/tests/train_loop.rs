//! The training loop's bookkeeping: training seeds only, validation on
//! validation seeds, checkpoints that resume exactly (a run interrupted and
//! resumed ends where an uninterrupted run ends), best weights saved.

use std::path::Path;
use toponav_core::{Agent, AgentSummary, EpisodeStart, Observation, SeedRange, Twist};
use toponav_eval::config::TopoNavConfig;
use toponav_eval::train::{find_checkpoint, train, Learner, TrainEvent, TrainPlan, TrainState};
use toponav_learn::LearnError;
use toponav_nav::DwaAgent;
use toponav_sim::Scenario;

/// A DWA driver whose "weights" are a counter of training-mode actions and
/// a sum over the world seeds it trained on.
struct Counting {
    dwa: DwaAgent,
    training: bool,
    acts: u64,
    seeds: Vec<u64>,
}

impl Agent for Counting {
    fn name(&self) -> &str {
        "counting"
    }
    fn reset(&mut self, s: &EpisodeStart) {
        if self.training {
            self.seeds.push(s.seed);
        }
        self.dwa.reset(s)
    }
    fn act(&mut self, obs: &Observation) -> Twist {
        if self.training {
            self.acts += 1;
        }
        self.dwa.act(obs)
    }
    fn summary(&self) -> AgentSummary {
        AgentSummary::default()
    }
}

impl Learner for Counting {
    fn set_training(&mut self, on: bool) {
        self.training = on;
    }
    fn stats(&self) -> serde_json::Value {
        serde_json::json!({ "acts": self.acts })
    }
    fn save(&self, dir: &Path, _with_replay: bool) -> Result<(), LearnError> {
        let err = |e: &dyn std::fmt::Display| io_err(dir, e);
        std::fs::create_dir_all(dir).map_err(|e| err(&e))?;
        let text = serde_json::to_string(&(self.acts, &self.seeds)).map_err(|e| err(&e))?;
        std::fs::write(dir.join("weights.json"), text).map_err(|e| err(&e))
    }
    fn load(&mut self, dir: &Path) -> Result<(), LearnError> {
        let err = |e: &dyn std::fmt::Display| io_err(dir, e);
        let t = std::fs::read_to_string(dir.join("weights.json")).map_err(|e| err(&e))?;
        (self.acts, self.seeds) = serde_json::from_str(&t).map_err(|e| err(&e))?;
        Ok(())
    }
}

/// A failure of the counting learner's files, as the learner error.
fn io_err(dir: &Path, e: impl std::fmt::Display) -> LearnError {
    LearnError::Io {
        path: dir.display().to_string(),
        message: e.to_string(),
    }
}

fn agent(cfg: &TopoNavConfig) -> Counting {
    Counting {
        dwa: DwaAgent::new(cfg.dwa_for_robot()).unwrap(),
        training: false,
        acts: 0,
        seeds: Vec::new(),
    }
}

#[test]
fn resumed_training_ends_where_an_uninterrupted_run_ends() {
    let cfg = TopoNavConfig::default();
    let plan = |steps| TrainPlan {
        method: "counting".into(),
        scenarios: vec![Scenario::Open, Scenario::Terrain],
        seed: 0,
        steps,
        checkpoint_every: 300,
        validate_every: 600,
        validation_episodes: 1,
        probe_episodes: 0,
        train_pairs: 10,
        barn: None,
    };
    let dir = std::env::temp_dir().join(format!("toponav-train-loop-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let (a, b) = (dir.join("straight"), dir.join("resumed"));
    let mut straight = agent(&cfg);
    let mut validations = 0;
    let s1 = train(
        &mut straight,
        &cfg,
        &plan(1500),
        &a,
        TrainState::default(),
        &mut |e| {
            if let TrainEvent::Validated(_) = e {
                validations += 1;
            }
        },
    )
    .unwrap();
    assert!(validations >= 2 && a.join("best/weights.json").is_file());
    // Interrupted at 700 steps (a checkpoint), then resumed from disk.
    let mut first = agent(&cfg);
    train(
        &mut first,
        &cfg,
        &plan(700),
        &b,
        TrainState::default(),
        &mut |_| {},
    )
    .unwrap();
    let (ck, st) = find_checkpoint(&b).unwrap();
    let mut resumed = agent(&cfg);
    resumed.load(&ck).unwrap();
    let s2 = train(&mut resumed, &cfg, &plan(1500), &b, st, &mut |_| {}).unwrap();
    assert_eq!(
        (s1.env_steps, s1.episodes, s1.cursor),
        (s2.env_steps, s2.episodes, s2.cursor)
    );
    assert_eq!(straight.acts, resumed.acts);
    assert_eq!(straight.seeds, resumed.seeds);
    // Training saw training seeds only (episode seed = world seed * 1000 + pair).
    let t = SeedRange::Training;
    assert!(straight
        .seeds
        .iter()
        .all(|s| t.start() * 1000 <= *s && *s < t.end() * 1000));
    std::fs::remove_dir_all(&dir).unwrap();
}
