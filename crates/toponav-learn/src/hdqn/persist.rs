//! Checkpoints of [`HdqnAgent`]: a folder holding
//! - `meta.safetensors`, `sub.safetensors`: each level's
//!   [`crate::rl::DqnLearner`] file (online and target networks, Adam
//!   moments, counters, the level's config as metadata, optionally its
//!   replay buffer);
//! - `state.json`: format `toponav-hdqn` version 1, the agent's
//!   [`HdqnConfig`], the state dimensions, both RNG states (ChaCha8 seed,
//!   stream, word position), the sub-controller's per-category epsilon
//!   tracker and the counters.
//!
//! Loading refuses ([`LearnError::BadFile`] naming the field or tensor) a
//! checkpoint whose dimensions or model-defining settings (primitives,
//! scan summary, feature projection, candidate slots, variant flags,
//! hidden layers) differ from the agent's; training settings (learning
//! rates, schedules) stay the agent's own. A checkpoint holds learning
//! state only: an episode in progress is not saved (save between episodes).

use super::agent::HdqnAgent;
use super::config::HdqnConfig;
use super::stats::Counters;
use crate::error::LearnError;
use crate::rl::GoalEpsilon;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The `format` of `state.json`.
pub const STATE_FORMAT: &str = "toponav-hdqn";
/// The meta-controller's file in a checkpoint folder.
pub const META_FILE: &str = "meta.safetensors";
/// The sub-controller's file in a checkpoint folder.
pub const SUB_FILE: &str = "sub.safetensors";
/// The agent state file in a checkpoint folder.
pub const STATE_FILE: &str = "state.json";
/// The `HdqnConfig` keys (dotted paths) that shape the networks or their
/// inputs: weights saved under other values are another model, so loading
/// checks these first and names the one that differs.
const MODEL_SHAPE_KEYS: [&str; 10] = [
    "primitives",
    "scan_sectors",
    "meta_scan_sectors",
    "scan_clip_m",
    "feature_dims",
    "projection_seed",
    "hierarchy",
    "use_map",
    "meta.hidden",
    "sub.hidden",
];

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RngState {
    /// The 32-byte key, hex.
    seed: String,
    stream: u64,
    /// Word position (u128, decimal).
    word_pos: String,
}

impl RngState {
    fn of(r: &ChaCha8Rng) -> Self {
        Self {
            seed: r.get_seed().iter().map(|b| format!("{b:02x}")).collect(),
            stream: r.get_stream(),
            word_pos: r.get_word_pos().to_string(),
        }
    }

    fn restore(&self) -> Result<ChaCha8Rng, String> {
        let s = self.seed.as_bytes();
        if s.len() != 64 {
            return Err("seed must be 64 hex digits".into());
        }
        let mut key = [0u8; 32];
        for (i, k) in key.iter_mut().enumerate() {
            let h = std::str::from_utf8(&s[2 * i..2 * i + 2]).map_err(|e| e.to_string())?;
            *k = u8::from_str_radix(h, 16).map_err(|e| e.to_string())?;
        }
        let pos: u128 = self
            .word_pos
            .parse()
            .map_err(|e| format!("word_pos: {e}"))?;
        let mut r = ChaCha8Rng::from_seed(key);
        r.set_stream(self.stream);
        r.set_word_pos(pos);
        Ok(r)
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct StateFile {
    format: String,
    version: u32,
    name: String,
    seed: u64,
    config: HdqnConfig,
    feature_len: usize,
    meta_state_dim: usize,
    sub_state_dim: usize,
    n_primitives: usize,
    max_candidates: usize,
    with_replay: bool,
    learn_rng: RngState,
    explore_rng: RngState,
    goal_epsilon: GoalEpsilon,
    counters: Counters,
}

impl HdqnAgent {
    /// Writes a checkpoint folder `path` (created if needed; see the
    /// module documentation), with the replay buffers when `with_replay`.
    /// Each file is written atomically, not the set: to replace a folder a
    /// reader may be loading, save into a fresh folder and swap it in
    /// (`toponav train` does, `toponav_eval::io::write_dir_atomic`).
    ///
    /// When an episode is still open (the agent is only told at the next
    /// `reset`), what is saved is the state after closing it as `reset`
    /// would ([`HdqnAgent::end_episode`] with the outcome predicted), on a
    /// copy: this agent keeps its open episode and closes it identically
    /// later, so training resumed from the file continues exactly.
    pub fn save(&self, path: &Path, with_replay: bool) -> Result<(), LearnError> {
        if self.ep.started
            && !self.ep.finished
            && (self.ep.pending.is_some() || self.ep.option.is_some())
        {
            let mut closed = self.clone();
            closed.end_episode(None, None);
            return closed.save_now(path, with_replay);
        }
        self.save_now(path, with_replay)
    }

    fn save_now(&self, path: &Path, with_replay: bool) -> Result<(), LearnError> {
        let io = |p: &Path, m: String| LearnError::Io {
            path: p.display().to_string(),
            message: m,
        };
        std::fs::create_dir_all(path).map_err(|e| io(path, e.to_string()))?;
        self.meta.save(&path.join(META_FILE), with_replay)?;
        self.sub.save(&path.join(SUB_FILE), with_replay)?;
        let state = StateFile {
            format: STATE_FORMAT.into(),
            version: 1,
            name: self.name.clone(),
            seed: self.seed,
            config: self.cfg.clone(),
            feature_len: self.nav.map.feature_len,
            meta_state_dim: self.meta.state_dim(),
            sub_state_dim: self.sub.state_dim,
            n_primitives: self.cfg.primitives.len(),
            max_candidates: self.cfg.max_candidates,
            with_replay,
            learn_rng: RngState::of(&self.learn_rng),
            explore_rng: RngState::of(&self.explore_rng),
            goal_epsilon: self.goal_eps.clone(),
            counters: self.counters.clone(),
        };
        let sp = path.join(STATE_FILE);
        let text = serde_json::to_string_pretty(&state).map_err(|e| io(&sp, e.to_string()))?;
        toponav_core::fsutil::write_atomic(&sp, text.as_bytes()).map_err(|e| io(&sp, e.to_string()))
    }

    /// Restores a checkpoint folder written by [`HdqnAgent::save`]: both
    /// levels (networks, targets, Adam, replay if saved, else emptied),
    /// RNG states, epsilon tracker and counters. On error the agent is
    /// unchanged. The current episode, if any, ends without storing its
    /// pending transitions (call `reset` next). The seed is the file's.
    pub fn load(&mut self, path: &Path) -> Result<(), LearnError> {
        let state = self.read_state(path)?;
        let sp = path.join(STATE_FILE).display().to_string();
        let bad = |f: &str, m: String| LearnError::BadFile {
            path: sp.clone(),
            field: f.into(),
            message: m,
        };
        let learn_rng = state.learn_rng.restore().map_err(|m| bad("learn_rng", m))?;
        let explore_rng = state
            .explore_rng
            .restore()
            .map_err(|m| bad("explore_rng", m))?;
        let mut meta = self.meta.clone();
        meta.load_into(&path.join(META_FILE))?;
        let mut sub = self.sub.clone();
        sub.load_into(&path.join(SUB_FILE))?;
        self.meta = meta;
        self.sub = sub;
        self.learn_rng = learn_rng;
        self.explore_rng = explore_rng;
        self.goal_eps = state.goal_epsilon;
        self.counters = state.counters;
        self.seed = state.seed;
        self.ep.pending = None;
        self.ep.option = None;
        self.ep.finished = self.ep.started;
        Ok(())
    }

    /// Loads only the online and target networks of both levels (for
    /// evaluation), checking `state.json` like [`HdqnAgent::load`] when the
    /// folder has one. Optimiser, replay, RNGs and counters stay as they are.
    pub fn load_weights_only(&mut self, path: &Path) -> Result<(), LearnError> {
        if path.join(STATE_FILE).exists() {
            self.read_state(path)?;
        }
        let mut meta = self.meta.clone();
        meta.load_into(&path.join(META_FILE))?;
        let mut sub = self.sub.clone();
        sub.load_into(&path.join(SUB_FILE))?;
        self.meta.learner.net.online = meta.learner.net.online;
        self.meta.learner.net.target = meta.learner.net.target;
        self.sub.net.online = sub.net.online;
        self.sub.net.target = sub.net.target;
        Ok(())
    }

    /// Reads and checks `state.json` against this agent.
    fn read_state(&self, path: &Path) -> Result<StateFile, LearnError> {
        let p = path.join(STATE_FILE);
        let sp = p.display().to_string();
        let max = toponav_core::fsutil::MAX_TEXT_BYTES;
        let text =
            toponav_core::fsutil::read_regular_string(&p, max).map_err(|e| LearnError::Io {
                path: sp.clone(),
                message: e.to_string(),
            })?;
        let bad = |f: &str, m: String| LearnError::BadFile {
            path: sp.clone(),
            field: f.into(),
            message: m,
        };
        let v: serde_json::Value =
            toponav_core::parse::from_json(&text).map_err(|e| bad("state.json", e))?;
        match v.get("format").and_then(|f| f.as_str()) {
            Some(STATE_FORMAT) => {}
            other => {
                return Err(bad(
                    "format",
                    format!("{other:?}, expected {STATE_FORMAT:?}"),
                ))
            }
        }
        // From the text, not the value, so that the error has a position.
        let s: StateFile =
            toponav_core::parse::from_json(&text).map_err(|e| bad("state.json", e))?;
        if s.version != 1 {
            return Err(bad("version", format!("{}, expected 1", s.version)));
        }
        // The settings that shape the model first: a config that changes
        // one says which, with both values, before the dimensions it changes.
        let a = serde_json::to_value(&s.config).map_err(|e| bad("config", e.to_string()))?;
        let b = serde_json::to_value(&self.cfg).map_err(|e| bad("config", e.to_string()))?;
        let differs = MODEL_SHAPE_KEYS.iter().find_map(|k| {
            let ptr = format!("/{}", k.replace('.', "/"));
            let (x, y) = (a.pointer(&ptr), b.pointer(&ptr));
            (x != y).then(|| (k, x.cloned(), y.cloned()))
        });
        if let Some((f, file, agent)) = differs {
            let show = |v: Option<serde_json::Value>| v.map_or("nothing".into(), |v| v.to_string());
            return Err(bad(
                &format!("config.{f}"),
                format!(
                    "{} in these weights, {} in this agent (from the configuration's \
                     [hdqn] {f}): the weights were trained for another model; use their \
                     value or train weights for yours",
                    show(file),
                    show(agent)
                ),
            ));
        }
        let dims = [
            ("feature_len", s.feature_len, self.nav.map.feature_len),
            ("meta_state_dim", s.meta_state_dim, self.meta.state_dim()),
            ("sub_state_dim", s.sub_state_dim, self.sub.state_dim),
            ("n_primitives", s.n_primitives, self.cfg.primitives.len()),
            ("max_candidates", s.max_candidates, self.cfg.max_candidates),
        ];
        for (f, file, model) in dims {
            if file != model {
                return Err(bad(f, format!("{file} in the file, {model} in this agent")));
            }
        }
        Ok(s)
    }
}
