//! Kulkarni et al. (2016)'s stochastic decision process: states s1..s6 in
//! a row, start in s2, actions left / right; "right" succeeds with
//! probability 0.5 (else the agent moves left), "left" always moves left;
//! s1 is terminal and pays 1.00 if s6 was visited on the way, else 0.01.
//! "Right" in s6 stays there with probability 0.5. Episodes are cut after
//! 60 primitive steps (no reward). The best policy (right until s6, then
//! left) earns about 0.2 per episode; a flat learner on the state alone
//! cannot tell "s6 visited" apart: it settles for 0.01 (go left at once)
//! or, sometimes, "always right", whose way back from s6 is a random walk
//! the cap often cuts. The h-DQN's meta-controller picks a goal state (the
//! current one masked out) and learns on SMDP transitions (extrinsic
//! reward summed over the option, discount gamma^k; updated every
//! primitive step as in Kulkarni et al.); the sub-controller `Q(s, a; g)`
//! (state and goal one-hot) learns from intrinsic reward 1 for reaching
//! the goal, with the per-goal epsilon of [`GoalEpsilon`]. Both agents get
//! the same budget of primitive steps and network size; returns are
//! measured while training (Kulkarni et al.'s Fig. 3 metric) and greedily
//! afterwards over 2 000 episodes.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use toponav_learn::rl::{
    DqnConfig, DqnLearner, GoalEpsilon, LinearSchedule, OptionRun, Transition,
};

const S: usize = 6;
/// Primitive steps per episode (then cut, not terminal).
const EPISODE_CAP: usize = 60;
/// Primitive steps per option.
const OPTION_CAP: usize = 20;

fn one_hot(s: usize) -> Vec<f32> {
    let mut v = vec![0.0; S];
    v[s] = 1.0;
    v
}

fn goal_state(s: usize, g: usize) -> Vec<f32> {
    let mut v = one_hot(s);
    v.extend(one_hot(g));
    v
}

/// The process; states 0..6 stand for s1..s6.
struct Sdp {
    s: usize,
    visited: bool,
}

impl Sdp {
    fn new() -> Self {
        Self {
            s: 1,
            visited: false,
        }
    }
    /// Moves (0 = left, 1 = right); returns (extrinsic reward, terminal).
    fn step(&mut self, a: usize, rng: &mut ChaCha8Rng) -> (f32, bool) {
        self.s = if a == 1 && rng.random_bool(0.5) {
            (self.s + 1).min(S - 1)
        } else {
            self.s - 1
        };
        self.visited |= self.s == S - 1;
        match self.s {
            0 if self.visited => (1.0, true),
            0 => (0.01, true),
            _ => (0.0, false),
        }
    }
}

fn cfg(eps_steps: u64, double_dqn: bool) -> DqnConfig {
    DqnConfig {
        hidden: vec![32],
        lr: 1e-3,
        batch_size: 32,
        gamma: 0.99,
        replay_capacity: 20_000,
        learning_starts: 200,
        train_every: 1,
        target_update_period: 200,
        epsilon: LinearSchedule::new(1.0, 0.1, eps_steps),
        double_dqn,
        ..Default::default()
    }
}

fn not_here(s: usize) -> Vec<bool> {
    (0..S).map(|g| g != s).collect()
}

struct Hdqn {
    meta: DqnLearner,
    sub: DqnLearner,
    goal_eps: GoalEpsilon,
}

/// One h-DQN episode; `train` explores and learns, else greedy.
fn hdqn_episode(h: &mut Hdqn, train: bool, rng: &mut ChaCha8Rng, env_rng: &mut ChaCha8Rng) -> f32 {
    let mut env = Sdp::new();
    let (mut ret, mut t) = (0.0, 0);
    while t < EPISODE_CAP {
        let mask = not_here(env.s);
        let g = if train {
            h.meta.act(&one_hot(env.s), Some(&mask), rng)
        } else {
            h.meta.greedy(&one_hot(env.s), Some(&mask))
        }
        .unwrap();
        let mut opt = OptionRun::start(one_hot(env.s), g, 1.0);
        let mut done = false;
        for _ in 0..OPTION_CAP {
            let x = goal_state(env.s, g);
            let eps = if train { h.goal_eps.epsilon(g) } else { 0.0 };
            let a = h.sub.act_with_epsilon(&x, None, eps, rng).unwrap();
            let (r, term) = env.step(a, env_rng);
            t += 1;
            ret += r;
            opt.add(r);
            done = term;
            let reached = env.s == g;
            if train {
                let x2 = goal_state(env.s, g);
                let tr = Transition::new(x, a, reached as u8 as f32, x2, reached || term);
                h.sub.observe(&tr);
                h.sub.train_step(rng);
                // Kulkarni et al. update the meta-controller every step too.
                h.meta.update(rng);
            }
            if reached || term || t >= EPISODE_CAP {
                if train {
                    h.goal_eps.record(g, reached);
                }
                break;
            }
        }
        if train {
            h.meta
                .observe(&opt.finish(one_hot(env.s), done, Some(not_here(env.s))));
        }
        if done {
            break;
        }
    }
    ret
}

/// One flat-DQN episode on the same observation (the state alone).
fn flat_episode(
    l: &mut DqnLearner,
    train: bool,
    rng: &mut ChaCha8Rng,
    env_rng: &mut ChaCha8Rng,
) -> (f32, usize) {
    let mut env = Sdp::new();
    let mut ret = 0.0;
    for t in 1..=EPISODE_CAP {
        let x = one_hot(env.s);
        let a = if train {
            l.act(&x, None, rng)
        } else {
            l.greedy(&x, None)
        }
        .unwrap();
        let (r, term) = env.step(a, env_rng);
        ret += r;
        if train {
            l.observe(&Transition::new(x, a, r, one_hot(env.s), term));
            l.train_step(rng);
        }
        if term {
            return (ret, t);
        }
    }
    (ret, EPISODE_CAP)
}

/// Primitive steps of training, for either agent.
const BUDGET: u64 = 20_000;
const EVAL_EPISODES: usize = 2_000;

/// Trains for [`BUDGET`] steps; returns (mean return while training,
/// mean greedy return over [`EVAL_EPISODES`]).
fn run_hdqn(seed: u64, double_dqn: bool) -> (f32, f32) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut env_rng = ChaCha8Rng::seed_from_u64(seed ^ 0xE5);
    let mut h = Hdqn {
        meta: DqnLearner::new(cfg(BUDGET / 8, double_dqn), S, S, &mut rng).unwrap(),
        sub: DqnLearner::new(cfg(BUDGET / 2, double_dqn), 2 * S, 2, &mut rng).unwrap(),
        // Success rate over the last 50 attempts, ramp over 500 attempts.
        goal_eps: GoalEpsilon::new(S, 50, 0.1, 1.0, 500),
    };
    let (mut train_ret, mut eps) = (0.0, 0);
    while h.sub.env_steps < BUDGET {
        train_ret += hdqn_episode(&mut h, true, &mut rng, &mut env_rng);
        eps += 1;
    }
    let mut eval_rng = ChaCha8Rng::seed_from_u64(99);
    let eval: f32 = (0..EVAL_EPISODES)
        .map(|_| hdqn_episode(&mut h, false, &mut rng, &mut eval_rng))
        .sum();
    (train_ret / eps as f32, eval / EVAL_EPISODES as f32)
}

/// As [`run_hdqn`], for the flat DQN.
fn run_flat(seed: u64, double_dqn: bool) -> (f32, f32) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut env_rng = ChaCha8Rng::seed_from_u64(seed ^ 0xE5);
    let mut l = DqnLearner::new(cfg(BUDGET / 2, double_dqn), S, 2, &mut rng).unwrap();
    let (mut train_ret, mut eps) = (0.0, 0);
    while l.env_steps < BUDGET {
        train_ret += flat_episode(&mut l, true, &mut rng, &mut env_rng).0;
        eps += 1;
    }
    let mut eval_rng = ChaCha8Rng::seed_from_u64(99);
    let eval: f32 = (0..EVAL_EPISODES)
        .map(|_| flat_episode(&mut l, false, &mut rng, &mut eval_rng).0)
        .sum();
    (train_ret / eps as f32, eval / EVAL_EPISODES as f32)
}

#[test]
fn hdqn_beats_flat_dqn_on_the_stochastic_decision_process() {
    // Seeds 0..8 (Double DQN): h-DQN greedy 0.1996..0.2050, 0.10..0.13 while
    // training; flat greedy 0.010 (it learns to go left at once),
    // 0.016..0.031 while training.
    let (h_train, h_eval) = run_hdqn(3, true);
    let (f_train, f_eval) = run_flat(3, true);
    println!(
        "SDP, Double DQN, {BUDGET} primitive steps: h-DQN mean return {h_eval:.4} greedy ({h_train:.4} while training); flat DQN {f_eval:.4} greedy ({f_train:.4} while training)"
    );
    assert!(
        h_eval > 0.15,
        "h-DQN should learn to visit s6 first: {h_eval}"
    );
    assert!(h_eval > f_eval + 0.1, "h-DQN {h_eval} vs flat {f_eval}");
    assert!(
        h_train > f_train + 0.04,
        "h-DQN {h_train} vs flat {f_train} while training"
    );
    // Plain DQN targets: the flat learner sometimes finds "always right"
    // (0.166 greedy: s6 reached as often, but the way back to s1 is a random
    // walk that the 60-step cap often cuts), never "right, then left".
    let (h_train, h_eval) = run_hdqn(3, false);
    let (f_train, f_eval) = run_flat(3, false);
    println!(
        "SDP, plain DQN, {BUDGET} primitive steps: h-DQN mean return {h_eval:.4} greedy ({h_train:.4} while training); flat DQN {f_eval:.4} greedy ({f_train:.4} while training)"
    );
    assert!(
        h_eval > 0.15 && h_eval > f_eval + 0.02,
        "h-DQN {h_eval} vs flat {f_eval}"
    );
    assert!(
        h_train > f_train + 0.03,
        "h-DQN {h_train} vs flat {f_train} while training"
    );
}
