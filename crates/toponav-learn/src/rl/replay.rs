//! Experience replay (Mnih et al. 2015): a fixed-capacity ring of
//! transitions, overwritten oldest first, sampled uniformly with
//! replacement from a caller-supplied RNG. Stored column-wise (one flat
//! vector per field) so a sample is a few row copies and a checkpoint is a
//! few tensors. Serialisable with serde, and convertible to / from weight
//! file tensors for bit-exact checkpoints.

use crate::error::LearnError;
use crate::nn::weights::WeightsFile;
use rand::Rng;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Named F32 tensors for a weight file: name, shape, values.
pub type NamedTensors = Vec<(String, Vec<usize>, Vec<f32>)>;

/// One transition `(s, a, r, s', k, done)`; for a meta-controller (SMDP)
/// transition `r` is the extrinsic reward accumulated over an option of
/// `k` primitive steps and the bootstrap is discounted by `gamma^k`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Transition {
    /// State features `s`.
    pub state: Vec<f32>,
    /// Action (or subgoal) index taken in `s`.
    pub action: usize,
    /// Reward received (summed over the option for SMDP transitions).
    pub reward: f32,
    /// Next state features `s'`.
    pub next_state: Vec<f32>,
    /// Discount exponent `k`: primitive steps between `s` and `s'` (1 for
    /// an ordinary transition).
    pub steps: u32,
    /// Whether `s'` is terminal (no bootstrap).
    pub done: bool,
    /// Actions valid in `s'` (`true` = valid), one per action; `None` =
    /// all valid. Only these compete in the target's max.
    pub next_mask: Option<Vec<bool>>,
}

impl Transition {
    /// An ordinary one-step transition with every next action valid.
    pub fn new(
        state: Vec<f32>,
        action: usize,
        reward: f32,
        next_state: Vec<f32>,
        done: bool,
    ) -> Self {
        Self {
            state,
            action,
            reward,
            next_state,
            steps: 1,
            done,
            next_mask: None,
        }
    }

    /// The same transition with discount exponent `k`.
    pub fn with_steps(mut self, k: u32) -> Self {
        self.steps = k;
        self
    }

    /// The same transition with a next-state action mask.
    pub fn with_next_mask(mut self, mask: Vec<bool>) -> Self {
        self.next_mask = Some(mask);
        self
    }
}

/// A batch of transitions, column-wise (row `i` of every field is one
/// transition).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Batch {
    /// Transitions.
    pub rows: usize,
    /// Features per state.
    pub state_dim: usize,
    /// Actions per state (Q-network outputs).
    pub n_actions: usize,
    /// `rows x state_dim`.
    pub states: Vec<f32>,
    /// `rows` action indices.
    pub actions: Vec<usize>,
    /// `rows` rewards.
    pub rewards: Vec<f32>,
    /// `rows x state_dim`.
    pub next_states: Vec<f32>,
    /// `rows` discount exponents.
    pub steps: Vec<u32>,
    /// `rows` terminal flags.
    pub dones: Vec<bool>,
    /// `rows x n_actions` validity of the next state's actions.
    pub next_masks: Vec<bool>,
}

impl Batch {
    /// Packs transitions (all with `state_dim` features, actions below
    /// `n_actions`).
    pub fn from_transitions(ts: &[Transition], state_dim: usize, n_actions: usize) -> Self {
        let mut b = Batch {
            state_dim,
            n_actions,
            ..Default::default()
        };
        for t in ts {
            check(t, state_dim, n_actions);
            b.rows += 1;
            b.states.extend_from_slice(&t.state);
            b.actions.push(t.action);
            b.rewards.push(t.reward);
            b.next_states.extend_from_slice(&t.next_state);
            b.steps.push(t.steps);
            b.dones.push(t.done);
            match &t.next_mask {
                Some(m) => b.next_masks.extend_from_slice(m),
                None => b.next_masks.extend(std::iter::repeat_n(true, n_actions)),
            }
        }
        b
    }
}

fn check(t: &Transition, state_dim: usize, n_actions: usize) {
    assert_eq!(t.state.len(), state_dim, "transition: state length");
    assert_eq!(
        t.next_state.len(),
        state_dim,
        "transition: next state length"
    );
    assert!(
        t.action < n_actions,
        "transition: action {} of {n_actions}",
        t.action
    );
    assert!(t.reward.is_finite(), "transition: reward {}", t.reward);
    if let Some(m) = &t.next_mask {
        assert_eq!(m.len(), n_actions, "transition: mask length");
    }
}

/// The ring buffer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReplayBuffer {
    /// Most transitions kept.
    pub capacity: usize,
    /// Features per state.
    pub state_dim: usize,
    /// Actions per state.
    pub n_actions: usize,
    /// Slot the next push writes once the buffer is full.
    pub next: usize,
    states: Vec<f32>,
    actions: Vec<u32>,
    rewards: Vec<f32>,
    next_states: Vec<f32>,
    steps: Vec<u32>,
    dones: Vec<bool>,
    masks: Vec<bool>,
}

impl ReplayBuffer {
    /// An empty buffer (`capacity >= 1`).
    pub fn new(capacity: usize, state_dim: usize, n_actions: usize) -> Self {
        assert!(capacity >= 1, "ReplayBuffer: zero capacity");
        Self {
            capacity,
            state_dim,
            n_actions,
            next: 0,
            states: Vec::new(),
            actions: Vec::new(),
            rewards: Vec::new(),
            next_states: Vec::new(),
            steps: Vec::new(),
            dones: Vec::new(),
            masks: Vec::new(),
        }
    }

    /// Transitions held.
    pub fn len(&self) -> usize {
        self.actions.len()
    }

    /// Whether nothing is held.
    pub fn is_empty(&self) -> bool {
        self.actions.is_empty()
    }

    /// Stores `t`, overwriting the oldest transition when full. Panics on
    /// a transition of the wrong shape (a programming error).
    pub fn push(&mut self, t: &Transition) {
        check(t, self.state_dim, self.n_actions);
        let all = vec![true; self.n_actions];
        let mask = t.next_mask.as_deref().unwrap_or(&all);
        if self.len() < self.capacity {
            self.states.extend_from_slice(&t.state);
            self.actions.push(t.action as u32);
            self.rewards.push(t.reward);
            self.next_states.extend_from_slice(&t.next_state);
            self.steps.push(t.steps);
            self.dones.push(t.done);
            self.masks.extend_from_slice(mask);
            self.next = self.len() % self.capacity;
            return;
        }
        let i = self.next;
        let (d, a) = (self.state_dim, self.n_actions);
        self.states[i * d..(i + 1) * d].copy_from_slice(&t.state);
        self.actions[i] = t.action as u32;
        self.rewards[i] = t.reward;
        self.next_states[i * d..(i + 1) * d].copy_from_slice(&t.next_state);
        self.steps[i] = t.steps;
        self.dones[i] = t.done;
        self.masks[i * a..(i + 1) * a].copy_from_slice(mask);
        self.next = (i + 1) % self.capacity;
    }

    /// The transition in slot `i` (`i < len()`).
    pub fn get(&self, i: usize) -> Transition {
        let (d, a) = (self.state_dim, self.n_actions);
        let mask = &self.masks[i * a..(i + 1) * a];
        Transition {
            state: self.states[i * d..(i + 1) * d].to_vec(),
            action: self.actions[i] as usize,
            reward: self.rewards[i],
            next_state: self.next_states[i * d..(i + 1) * d].to_vec(),
            steps: self.steps[i],
            done: self.dones[i],
            next_mask: (!mask.iter().all(|&m| m)).then(|| mask.to_vec()),
        }
    }

    /// Fills `out` with `n` transitions drawn uniformly with replacement
    /// (one `random_range` per row, so the draw is fixed by the RNG state).
    /// Panics when the buffer is empty.
    pub fn sample<R: Rng + ?Sized>(&self, n: usize, rng: &mut R, out: &mut Batch) {
        assert!(!self.is_empty(), "ReplayBuffer::sample: empty buffer");
        let (d, a) = (self.state_dim, self.n_actions);
        out.rows = n;
        out.state_dim = d;
        out.n_actions = a;
        out.states.clear();
        out.actions.clear();
        out.rewards.clear();
        out.next_states.clear();
        out.steps.clear();
        out.dones.clear();
        out.next_masks.clear();
        for _ in 0..n {
            let i = rng.random_range(0..self.len());
            out.states
                .extend_from_slice(&self.states[i * d..(i + 1) * d]);
            out.actions.push(self.actions[i] as usize);
            out.rewards.push(self.rewards[i]);
            out.next_states
                .extend_from_slice(&self.next_states[i * d..(i + 1) * d]);
            out.steps.push(self.steps[i]);
            out.dones.push(self.dones[i]);
            out.next_masks
                .extend_from_slice(&self.masks[i * a..(i + 1) * a]);
        }
    }

    /// The buffer as weight-file parts: metadata strings and F32 tensors
    /// named `{prefix}.states` and so on (integers and flags as exact
    /// floats). Empty when the buffer is empty.
    pub fn to_parts(&self, prefix: &str) -> (BTreeMap<String, String>, NamedTensors) {
        let mut meta = BTreeMap::new();
        for (k, v) in [
            ("capacity", self.capacity),
            ("state_dim", self.state_dim),
            ("n_actions", self.n_actions),
            ("next", self.next),
            ("len", self.len()),
        ] {
            meta.insert(format!("{prefix}.{k}"), v.to_string());
        }
        let n = self.len();
        if n == 0 {
            return (meta, Vec::new());
        }
        let f = |b: &[bool]| b.iter().map(|&x| x as u8 as f32).collect::<Vec<f32>>();
        let tensors = vec![
            (
                format!("{prefix}.states"),
                vec![n, self.state_dim],
                self.states.clone(),
            ),
            (
                format!("{prefix}.actions"),
                vec![n],
                self.actions.iter().map(|&x| x as f32).collect(),
            ),
            (format!("{prefix}.rewards"), vec![n], self.rewards.clone()),
            (
                format!("{prefix}.next_states"),
                vec![n, self.state_dim],
                self.next_states.clone(),
            ),
            (
                format!("{prefix}.steps"),
                vec![n],
                self.steps.iter().map(|&x| x as f32).collect(),
            ),
            (format!("{prefix}.dones"), vec![n], f(&self.dones)),
            (
                format!("{prefix}.masks"),
                vec![n, self.n_actions],
                f(&self.masks),
            ),
        ];
        (meta, tensors)
    }

    /// Rebuilds a buffer written by [`ReplayBuffer::to_parts`]; `None`
    /// when the file holds no buffer under `prefix`.
    pub fn from_parts(file: &WeightsFile, prefix: &str) -> Result<Option<Self>, LearnError> {
        let bad = |field: String, message: String| LearnError::BadFile {
            path: file.path.clone(),
            field,
            message,
        };
        let num = |k: &str| -> Result<Option<usize>, LearnError> {
            let key = format!("{prefix}.{k}");
            match file.metadata.get(&key) {
                None => Ok(None),
                Some(v) => v.parse().map(Some).map_err(|_| {
                    bad(
                        format!("__metadata__.{key}"),
                        format!("{v:?} is not a count"),
                    )
                }),
            }
        };
        let Some(capacity) = num("capacity")? else {
            return Ok(None);
        };
        let need = |k: &str| {
            num(k)?.ok_or_else(|| bad(format!("__metadata__.{prefix}.{k}"), "missing".into()))
        };
        let (d, a, next, n) = (
            need("state_dim")?,
            need("n_actions")?,
            need("next")?,
            need("len")?,
        );
        if capacity == 0 || n > capacity || next >= capacity {
            return Err(bad(
                format!("__metadata__.{prefix}"),
                format!("len {n} / next {next} / capacity {capacity} inconsistent"),
            ));
        }
        let mut rb = ReplayBuffer::new(capacity, d, a);
        rb.next = next;
        if n == 0 {
            return Ok(Some(rb));
        }
        let t = |k: &str, len: usize| file.extra(&format!("{prefix}.{k}"), len);
        let int = |k: &str, len: usize, max: f32| -> Result<Vec<u32>, LearnError> {
            let v = t(k, len)?;
            match v
                .iter()
                .position(|&x| x.fract() != 0.0 || !(0.0..=max).contains(&x))
            {
                Some(i) => Err(bad(
                    format!("{prefix}.{k}"),
                    format!("element {i} is {}", v[i]),
                )),
                None => Ok(v.iter().map(|&x| x as u32).collect()),
            }
        };
        rb.states = t("states", n * d)?.to_vec();
        rb.actions = int("actions", n, a.saturating_sub(1) as f32)?;
        rb.rewards = t("rewards", n)?.to_vec();
        rb.next_states = t("next_states", n * d)?.to_vec();
        rb.steps = int("steps", n, 16_777_216.0)?;
        rb.dones = int("dones", n, 1.0)?.into_iter().map(|x| x == 1).collect();
        rb.masks = int("masks", n * a, 1.0)?
            .into_iter()
            .map(|x| x == 1)
            .collect();
        Ok(Some(rb))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn t(i: usize) -> Transition {
        Transition::new(
            vec![i as f32, 0.5],
            i % 3,
            i as f32 * 0.1,
            vec![i as f32 + 1.0, 0.25],
            i.is_multiple_of(4),
        )
        .with_steps(i as u32 % 5 + 1)
    }

    #[test]
    fn ring_overwrites_oldest_and_samples_stored_rows() {
        let mut rb = ReplayBuffer::new(4, 2, 3);
        for i in 0..6 {
            rb.push(&t(i));
        }
        assert_eq!(rb.len(), 4);
        assert_eq!(rb.next, 2);
        // Slots 0 and 1 now hold transitions 4 and 5.
        assert_eq!(rb.get(0), t(4));
        assert_eq!(rb.get(1), t(5));
        assert_eq!(rb.get(2), t(2));
        let mut b = Batch::default();
        rb.sample(32, &mut ChaCha8Rng::seed_from_u64(3), &mut b);
        assert_eq!(b.states.len(), 64);
        assert!(b.states.chunks(2).all(|s| (2.0..=5.0).contains(&s[0])));
        let json = serde_json::to_string(&rb).unwrap();
        let back: ReplayBuffer = serde_json::from_str(&json).unwrap();
        assert_eq!(back, rb);
    }

    #[test]
    fn masks_survive_and_batches_pack() {
        let mut rb = ReplayBuffer::new(8, 2, 3);
        rb.push(&t(1).with_next_mask(vec![true, false, true]));
        assert_eq!(rb.get(0).next_mask, Some(vec![true, false, true]));
        let b = Batch::from_transitions(&[t(1), t(2)], 2, 3);
        assert_eq!(b.rows, 2);
        assert_eq!(b.next_masks, vec![true; 6]);
        assert_eq!(b.steps, vec![2, 3]);
    }
}
