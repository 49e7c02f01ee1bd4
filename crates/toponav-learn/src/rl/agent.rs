//! [`DqnLearner`]: one level of the h-DQN (meta-controller or
//! sub-controller) — Q-network, target network, Adam, replay buffer,
//! epsilon-greedy acting and the training cadence — with checkpoints that
//! resume exactly; [`OptionRun`] accumulates a meta-controller (SMDP)
//! transition over an option.
//!
//! Checkpoint layout (safetensors, via [`crate::nn::weights`]): the online
//! tensors `q.fc{i}.weight` / `.bias`, the target copies `target.q.fc{i}...`,
//! Adam's moments `optim.m` / `optim.v`, optionally the replay buffer
//! `replay.*`; the metadata holds `format = toponav-dqn`, the config as
//! JSON, the dimensions and the counters.

use super::config::DqnConfig;
use super::qnet::{QNet, UpdateStats};
use super::replay::{Batch, ReplayBuffer, Transition};
use super::schedule::{epsilon_greedy, greedy};
use crate::error::LearnError;
use crate::nn::weights::{self, WeightsFile};
use rand::{Rng, SeedableRng};
use std::collections::BTreeMap;
use std::path::Path;

/// The metadata `format` value of DQN files.
pub const FORMAT: &str = "toponav-dqn";

/// One DQN learner.
#[derive(Debug, Clone)]
pub struct DqnLearner {
    /// Settings (validated).
    pub cfg: DqnConfig,
    /// Features per state.
    pub state_dim: usize,
    /// Actions (Q-network outputs; for the meta-controller: the maximum
    /// number of subgoal candidates).
    pub n_actions: usize,
    /// Networks and optimiser.
    pub net: QNet,
    /// Experience.
    pub replay: ReplayBuffer,
    /// Transitions observed (drives the epsilon schedule).
    pub env_steps: u64,
    /// `env_steps` at the last update made by [`DqnLearner::train_step`].
    pub last_train_at: u64,
    batch: Batch,
}

impl DqnLearner {
    /// A fresh learner with its network initialised from `rng`; the config
    /// is validated (errors name `dqn.<field>`).
    pub fn new<R: Rng + ?Sized>(
        cfg: DqnConfig,
        state_dim: usize,
        n_actions: usize,
        rng: &mut R,
    ) -> Result<Self, LearnError> {
        cfg.validate("dqn")?;
        for (f, v) in [("state_dim", state_dim), ("n_actions", n_actions)] {
            if !(1..=1 << 20).contains(&v) {
                return Err(LearnError::Config {
                    field: format!("dqn.{f}"),
                    message: format!("{v}: must be 1..=1048576"),
                });
            }
        }
        let net = QNet::new(&cfg.layer_sizes(state_dim, n_actions), cfg.lr, rng);
        Ok(Self {
            replay: ReplayBuffer::new(cfg.replay_capacity, state_dim, n_actions),
            cfg,
            state_dim,
            n_actions,
            net,
            env_steps: 0,
            last_train_at: 0,
            batch: Batch::default(),
        })
    }

    /// The schedule's epsilon now.
    pub fn epsilon(&self) -> f32 {
        self.cfg.epsilon.value(self.env_steps)
    }

    /// Online Q-values of one state (`n_actions` values).
    pub fn q_values(&self, state: &[f32]) -> Vec<f32> {
        self.net.q_values(state, 1)
    }

    /// The valid action of highest Q; `None` when `mask` allows none.
    pub fn greedy(&self, state: &[f32], mask: Option<&[bool]>) -> Option<usize> {
        greedy(&self.q_values(state), mask)
    }

    /// Epsilon-greedy with the schedule's epsilon; `None` when `mask`
    /// allows no action.
    pub fn act<R: Rng + ?Sized>(
        &self,
        state: &[f32],
        mask: Option<&[bool]>,
        rng: &mut R,
    ) -> Option<usize> {
        self.act_with_epsilon(state, mask, self.epsilon(), rng)
    }

    /// Epsilon-greedy with a given epsilon (e.g. the sub-controller's
    /// per-goal [`crate::rl::GoalEpsilon`]).
    pub fn act_with_epsilon<R: Rng + ?Sized>(
        &self,
        state: &[f32],
        mask: Option<&[bool]>,
        eps: f32,
        rng: &mut R,
    ) -> Option<usize> {
        epsilon_greedy(&self.q_values(state), mask, eps, rng)
    }

    /// Stores a transition and counts it as one observed step.
    pub fn observe(&mut self, t: &Transition) {
        self.replay.push(t);
        self.env_steps += 1;
    }

    /// Whether the buffer holds enough transitions to train
    /// (`max(learning_starts, batch_size)`).
    pub fn warm(&self) -> bool {
        self.replay.len() >= self.cfg.learning_starts.max(self.cfg.batch_size)
    }

    /// Whether [`DqnLearner::train_step`] would update now: warm, and
    /// `train_every` transitions observed since its last update.
    pub fn train_due(&self) -> bool {
        self.warm() && self.env_steps - self.last_train_at >= self.cfg.train_every as u64
    }

    /// One update when due (call after each [`DqnLearner::observe`]).
    pub fn train_step<R: Rng + ?Sized>(&mut self, rng: &mut R) -> Option<UpdateStats> {
        if !self.train_due() {
            return None;
        }
        self.last_train_at = self.env_steps;
        self.update(rng)
    }

    /// One update now if the buffer is warm, whatever the cadence: a batch
    /// of `batch_size` sampled with `rng`.
    pub fn update<R: Rng + ?Sized>(&mut self, rng: &mut R) -> Option<UpdateStats> {
        if !self.warm() {
            return None;
        }
        self.replay
            .sample(self.cfg.batch_size, rng, &mut self.batch);
        let settings = self.cfg.update_settings();
        Some(self.net.update(&self.batch, &settings))
    }

    /// Gradient updates made.
    pub fn updates(&self) -> u64 {
        self.net.updates
    }

    /// Writes a checkpoint: networks, Adam, counters and (with
    /// `with_replay`) the replay buffer, enough to resume exactly given
    /// the caller's RNG state.
    pub fn save(&self, path: &Path, with_replay: bool) -> Result<(), LearnError> {
        let io = |m: String| LearnError::Io {
            path: path.display().to_string(),
            message: m,
        };
        let mut meta = BTreeMap::new();
        meta.insert("format".into(), FORMAT.into());
        meta.insert("version".into(), "1".into());
        meta.insert(
            "config".into(),
            serde_json::to_string(&self.cfg).map_err(|e| io(e.to_string()))?,
        );
        for (k, v) in [
            ("state_dim", self.state_dim as u64),
            ("n_actions", self.n_actions as u64),
            ("updates", self.net.updates),
            ("env_steps", self.env_steps),
            ("last_train_at", self.last_train_at),
            ("adam.t", self.net.adam.t),
        ] {
            meta.insert(k.into(), v.to_string());
        }
        let mut extra: Vec<(String, Vec<usize>, &[f32])> = Vec::new();
        for e in &self.net.online.entries {
            extra.push((
                format!("target.{}", e.name),
                e.shape.clone(),
                e.at.of(&self.net.target),
            ));
        }
        let n = self.net.online.len();
        extra.push(("optim.m".into(), vec![n], &self.net.adam.m));
        extra.push(("optim.v".into(), vec![n], &self.net.adam.v));
        let replay = if with_replay {
            let (m, t) = self.replay.to_parts("replay");
            meta.extend(m);
            t
        } else {
            Vec::new()
        };
        extra.extend(
            replay
                .iter()
                .map(|(n, s, d)| (n.clone(), s.clone(), d.as_slice())),
        );
        weights::save(path, &self.net.online, &extra, &meta)
    }

    /// Restores a checkpoint into this learner, whose architecture the file
    /// must match (else [`LearnError::BadFile`] naming the tensor). The
    /// learner keeps its config; on error it is left unchanged. Without a
    /// saved replay buffer the buffer is emptied.
    pub fn load_into(&mut self, path: &Path) -> Result<(), LearnError> {
        let file = weights::load(path)?;
        self.restore(&file)
    }

    /// Rebuilds a learner from a checkpoint, config included.
    pub fn load(path: &Path) -> Result<Self, LearnError> {
        let file = weights::load(path)?;
        let bad = |f: &str, m: String| bad_file(&file, f, m);
        let text = file
            .metadata
            .get("config")
            .ok_or_else(|| bad("__metadata__.config", "missing".into()))?;
        let cfg: DqnConfig =
            toponav_core::parse::from_json(text).map_err(|e| bad("__metadata__.config", e))?;
        let dim = |k: &str| meta_u64(&file, k).map(|v| v as usize);
        let mut l = Self::new(
            cfg,
            dim("state_dim")?,
            dim("n_actions")?,
            &mut rand_chacha::ChaCha8Rng::seed_from_u64(0),
        )
        .map_err(|e| bad("__metadata__.config", e.to_string()))?;
        l.restore(&file)?;
        Ok(l)
    }

    fn restore(&mut self, file: &WeightsFile) -> Result<(), LearnError> {
        let bad = |f: &str, m: String| bad_file(file, f, m);
        match file.metadata.get("format") {
            Some(f) if f == FORMAT => {}
            other => {
                return Err(bad(
                    "__metadata__.format",
                    format!("{other:?}, expected {FORMAT:?}"),
                ))
            }
        }
        let mut net = self.net.clone();
        file.fill(&mut net.online, &["target.", "optim.", "replay."])?;
        for e in &net.online.entries {
            let name = format!("target.{}", e.name);
            match file.tensors.get(&name) {
                Some((shape, v)) if *shape == e.shape => {
                    e.at.of_mut(&mut net.target).copy_from_slice(v)
                }
                Some((shape, _)) => {
                    return Err(bad(
                        &name,
                        format!("shape {shape:?} does not fit the model's {:?}", e.shape),
                    ))
                }
                None => return Err(bad(&name, "missing tensor".into())),
            }
        }
        let n = net.online.len();
        net.adam.m = file.extra("optim.m", n)?.to_vec();
        net.adam.v = file.extra("optim.v", n)?.to_vec();
        net.adam.t = meta_u64(file, "adam.t")?;
        net.updates = meta_u64(file, "updates")?;
        let replay = match ReplayBuffer::from_parts(file, "replay")? {
            Some(r) if (r.state_dim, r.n_actions) != (self.state_dim, self.n_actions) => {
                return Err(bad(
                    "__metadata__.replay",
                    "dimensions do not fit the model".into(),
                ))
            }
            Some(r) if r.capacity != self.cfg.replay_capacity => {
                return Err(bad(
                    "__metadata__.replay.capacity",
                    format!(
                        "{}, the config says {}",
                        r.capacity, self.cfg.replay_capacity
                    ),
                ))
            }
            Some(r) => r,
            None => ReplayBuffer::new(self.cfg.replay_capacity, self.state_dim, self.n_actions),
        };
        self.env_steps = meta_u64(file, "env_steps")?;
        self.last_train_at = meta_u64(file, "last_train_at")?;
        self.net = net;
        self.replay = replay;
        Ok(())
    }
}

fn bad_file(file: &WeightsFile, field: &str, message: String) -> LearnError {
    LearnError::BadFile {
        path: file.path.clone(),
        field: field.into(),
        message,
    }
}

fn meta_u64(file: &WeightsFile, key: &str) -> Result<u64, LearnError> {
    let f = format!("__metadata__.{key}");
    let v = file
        .metadata
        .get(key)
        .ok_or_else(|| bad_file(file, &f, "missing".into()))?;
    v.parse()
        .map_err(|_| bad_file(file, &f, format!("{v:?} is not a count")))
}

/// A meta-controller option in progress: the state where the subgoal was
/// chosen, the subgoal, and the extrinsic reward and steps so far. The
/// reward is `sum_i gamma_within^i r_i`; `gamma_within = 1` gives h-DQN's
/// plain sum, `gamma_within = gamma` the exact SMDP return.
#[derive(Debug, Clone, PartialEq)]
pub struct OptionRun {
    /// State in which the subgoal was chosen.
    pub state: Vec<f32>,
    /// The chosen subgoal (meta-controller action).
    pub goal: usize,
    /// Accumulated extrinsic reward.
    pub reward: f32,
    /// Primitive steps taken.
    pub steps: u32,
    /// Discount inside the option.
    pub gamma_within: f32,
}

impl OptionRun {
    /// Starts an option.
    pub fn start(state: Vec<f32>, goal: usize, gamma_within: f32) -> Self {
        Self {
            state,
            goal,
            reward: 0.0,
            steps: 0,
            gamma_within,
        }
    }

    /// Adds the extrinsic reward of one primitive step.
    pub fn add(&mut self, r: f32) {
        let d = (self.gamma_within as f64).powi(self.steps.min(i32::MAX as u32) as i32);
        self.reward = (self.reward as f64 + d * r as f64) as f32;
        self.steps += 1;
    }

    /// The SMDP transition (discount exponent = steps taken, at least 1).
    pub fn finish(
        self,
        next_state: Vec<f32>,
        done: bool,
        next_mask: Option<Vec<bool>>,
    ) -> Transition {
        Transition {
            state: self.state,
            action: self.goal,
            reward: self.reward,
            next_state,
            steps: self.steps.max(1),
            done,
            next_mask,
        }
    }
}
