//! DQN checkpoints: a save / load round trip gives identical Q-values,
//! target network, Adam state, counters and replay buffer, and training
//! resumed from it matches uninterrupted training bit for bit; a file of
//! another architecture (or not a DQN file) is refused naming the tensor.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::PathBuf;
use toponav_learn::rl::{DqnConfig, DqnLearner, LinearSchedule, ReplayBuffer, Transition};
use toponav_learn::LearnError;

const DIM: usize = 8;
const ACTIONS: usize = 4;

fn cfg(hidden: Vec<usize>) -> DqnConfig {
    DqnConfig {
        hidden,
        lr: 1e-3,
        batch_size: 16,
        replay_capacity: 300,
        learning_starts: 32,
        train_every: 2,
        target_update_period: 7,
        double_dqn: true,
        epsilon: LinearSchedule::new(1.0, 0.1, 500),
        ..Default::default()
    }
}

fn dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("toponav-rl-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn state(rng: &mut ChaCha8Rng) -> Vec<f32> {
    (0..DIM).map(|_| rng.random_range(-1.0..1.0)).collect()
}

/// `n` steps of acting on random states, observing and training.
fn run(l: &mut DqnLearner, n: usize, rng: &mut ChaCha8Rng) {
    for _ in 0..n {
        let s = state(rng);
        let mask: Vec<bool> = (0..ACTIONS).map(|_| rng.random_bool(0.8)).collect();
        let a = l.act(&s, None, rng).unwrap();
        let t = Transition::new(
            s,
            a,
            rng.random_range(-1.0..1.0),
            state(rng),
            rng.random_bool(0.1),
        )
        .with_steps(rng.random_range(1..4))
        .with_next_mask(mask);
        l.observe(&t);
        l.train_step(rng);
    }
}

fn probes() -> Vec<Vec<f32>> {
    let mut rng = ChaCha8Rng::seed_from_u64(77);
    (0..5).map(|_| state(&mut rng)).collect()
}

#[test]
fn checkpoint_round_trip_and_exact_resume() {
    let d = dir("rt");
    let p = d.join("meta.safetensors");
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut a = DqnLearner::new(cfg(vec![32, 16]), DIM, ACTIONS, &mut rng).unwrap();
    run(&mut a, 500, &mut rng);
    assert!(
        a.updates() > 100 && a.replay.len() == 300,
        "{} {}",
        a.updates(),
        a.replay.len()
    );
    a.save(&p, true).unwrap();

    // Rebuilt from the file alone, and loaded into a fresh learner.
    let b = DqnLearner::load(&p).unwrap();
    let mut c = DqnLearner::new(
        cfg(vec![32, 16]),
        DIM,
        ACTIONS,
        &mut ChaCha8Rng::seed_from_u64(9),
    )
    .unwrap();
    c.load_into(&p).unwrap();
    for l in [&b, &c] {
        for s in probes() {
            assert_eq!(l.q_values(&s), a.q_values(&s));
        }
        assert_eq!(l.net.target, a.net.target);
        assert_eq!(
            (l.net.adam.t, &l.net.adam.m, &l.net.adam.v),
            (a.net.adam.t, &a.net.adam.m, &a.net.adam.v)
        );
        assert_eq!(
            (l.env_steps, l.last_train_at, l.updates()),
            (a.env_steps, a.last_train_at, a.updates())
        );
        assert_eq!(l.replay, a.replay);
        assert_eq!(l.cfg, a.cfg);
    }

    // Resuming from the checkpoint continues exactly as if uninterrupted.
    let mut rng_b = rng.clone();
    let mut b = b;
    run(&mut a, 200, &mut rng);
    run(&mut b, 200, &mut rng_b);
    assert_eq!(a.net.online.data, b.net.online.data);
    assert_eq!(a.net.target, b.net.target);

    // Without the replay buffer: same networks, empty buffer.
    let q = d.join("weights.safetensors");
    a.save(&q, false).unwrap();
    let w = DqnLearner::load(&q).unwrap();
    assert!(w.replay.is_empty());
    assert_eq!(w.q_values(&probes()[0]), a.q_values(&probes()[0]));
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn another_architecture_is_refused_naming_the_tensor() {
    let d = dir("arch");
    let p = d.join("sub.safetensors");
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let a = DqnLearner::new(cfg(vec![32]), DIM, ACTIONS, &mut rng).unwrap();
    a.save(&p, false).unwrap();

    let mut wider = DqnLearner::new(cfg(vec![64]), DIM, ACTIONS, &mut rng).unwrap();
    let before = wider.net.online.data.clone();
    let e = wider.load_into(&p).unwrap_err();
    assert!(
        matches!(&e, LearnError::BadFile { field, .. } if field == "q.fc0.weight"),
        "{e}"
    );
    assert!(e.to_string().contains("[32, 8]"), "{e}");
    assert_eq!(
        wider.net.online.data, before,
        "a failed load must leave the learner unchanged"
    );

    let mut more_actions = DqnLearner::new(cfg(vec![32]), DIM, ACTIONS + 1, &mut rng).unwrap();
    let e = more_actions.load_into(&p).unwrap_err();
    assert!(
        matches!(&e, LearnError::BadFile { field, .. } if field == "q.fc1.weight"),
        "{e}"
    );

    let mut deeper = DqnLearner::new(cfg(vec![32, 32]), DIM, ACTIONS, &mut rng).unwrap();
    let e = deeper.load_into(&p).unwrap_err();
    assert!(
        matches!(&e, LearnError::BadFile { field, .. } if field.starts_with("q.fc1")),
        "{e}"
    );

    // A truncated file and a non-DQN safetensors file.
    let bytes = std::fs::read(&p).unwrap();
    std::fs::write(&p, &bytes[..bytes.len() / 2]).unwrap();
    assert!(matches!(
        DqnLearner::load(&p),
        Err(LearnError::BadFile { .. })
    ));
    let mut store = toponav_learn::nn::ParamStore::new();
    store.add("x", &[2], toponav_learn::nn::Init::Zeros, &mut rng);
    toponav_learn::nn::weights::save(&p, &store, &[], &Default::default()).unwrap();
    let e = a.clone().load_into(&p).unwrap_err();
    assert!(
        matches!(&e, LearnError::BadFile { field, .. } if field == "__metadata__.format"),
        "{e}"
    );
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn replay_buffer_serde_is_exact() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut rb = ReplayBuffer::new(50, DIM, ACTIONS);
    for _ in 0..80 {
        let t = Transition::new(
            state(&mut rng),
            rng.random_range(0..ACTIONS),
            rng.random(),
            state(&mut rng),
            false,
        )
        .with_steps(3);
        rb.push(&t);
    }
    let back: ReplayBuffer = serde_json::from_str(&serde_json::to_string(&rb).unwrap()).unwrap();
    assert_eq!(back, rb);
    assert_eq!(back.next, 30);
}
