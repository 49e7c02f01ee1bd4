//! DQN on a chain MDP: 10 states in a row, actions left / right, start at
//! the left end, reward 1 only on reaching the right end (terminal), one-hot
//! state features, episodes cut after 40 steps. A fresh network's greedy
//! policy does not reach the goal; after a fixed budget of updates it walks
//! straight there. Also: the same seed gives bit-identical weights.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use toponav_learn::rl::{DqnConfig, DqnLearner, LinearSchedule, Transition};

const N: usize = 10;
const CAP: usize = 40;

fn one_hot(s: usize) -> Vec<f32> {
    let mut v = vec![0.0; N];
    v[s] = 1.0;
    v
}

/// (next state, reward, done) of action `a` (0 = left, 1 = right) in `s`.
fn step(s: usize, a: usize) -> (usize, f32, bool) {
    let n = if a == 1 { s + 1 } else { s.saturating_sub(1) };
    (n, (n == N - 1) as u8 as f32, n == N - 1)
}

/// Steps the greedy policy needs from the start (None: not within CAP).
fn greedy_steps(l: &DqnLearner) -> Option<usize> {
    let mut s = 0;
    for t in 1..=CAP {
        let (n, _, done) = step(s, l.greedy(&one_hot(s), None).unwrap());
        if done {
            return Some(t);
        }
        s = n;
    }
    None
}

fn config() -> DqnConfig {
    DqnConfig {
        hidden: vec![32],
        lr: 1e-3,
        batch_size: 32,
        gamma: 0.9,
        replay_capacity: 10_000,
        learning_starts: 200,
        train_every: 1,
        target_update_period: 100,
        epsilon: LinearSchedule::new(1.0, 0.1, 2_000),
        ..Default::default()
    }
}

/// Trains for `env_steps`; returns the learner and the update count at
/// which the greedy policy (checked every 100 updates) first reached the
/// goal in the optimal 9 steps.
fn train(seed: u64, env_steps: usize) -> (DqnLearner, Option<u64>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut l = DqnLearner::new(config(), N, 2, &mut rng).unwrap();
    let (mut s, mut t, mut first) = (0, 0, None);
    for _ in 0..env_steps {
        let a = l.act(&one_hot(s), None, &mut rng).unwrap();
        let (n, r, done) = step(s, a);
        l.observe(&Transition::new(one_hot(s), a, r, one_hot(n), done));
        if l.train_step(&mut rng).is_some()
            && first.is_none()
            && l.updates().is_multiple_of(100)
            && greedy_steps(&l) == Some(N - 1)
        {
            first = Some(l.updates());
        }
        t += 1;
        (s, t) = if done || t >= CAP { (0, 0) } else { (n, t) };
    }
    (l, first)
}

#[test]
fn dqn_solves_the_chain() {
    let fresh = DqnLearner::new(config(), N, 2, &mut ChaCha8Rng::seed_from_u64(7)).unwrap();
    assert_eq!(
        greedy_steps(&fresh),
        None,
        "an untrained net should not solve the chain"
    );
    let (l, first) = train(7, 3_000);
    let steps = greedy_steps(&l);
    println!(
        "chain MDP: {} updates; greedy policy optimal from update {:?}; final greedy steps {:?}; Q(start) = {:?}",
        l.updates(),
        first,
        steps,
        l.q_values(&one_hot(0))
    );
    assert_eq!(
        steps,
        Some(N - 1),
        "greedy policy should walk straight to the goal"
    );
    // V*(start) = gamma^8 = 0.43 (the reward comes on the 9th step).
    let q = l.q_values(&one_hot(0));
    assert!((q[1] - 0.9f32.powi(8)).abs() < 0.02, "{q:?}");
    assert!(q[1] > q[0]);
    // Seeds 0..30 all reached the optimal policy within 1 200 updates.
    assert!(first.is_some_and(|u| u <= 2_000), "{first:?}");
}

#[test]
fn training_is_deterministic_for_a_seed() {
    let (a, fa) = train(11, 800);
    let (b, fb) = train(11, 800);
    let (c, _) = train(12, 800);
    assert_eq!(fa, fb);
    assert_eq!(a.net.online.data, b.net.online.data);
    assert_eq!(a.net.target, b.net.target);
    assert_eq!(a.net.adam.v, b.net.adam.v);
    assert_ne!(a.net.online.data, c.net.online.data);
}
