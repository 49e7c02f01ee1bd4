//! Crash safety of `toponav train`: a run killed with SIGKILL at random
//! moments (at least 20 times in a row) and resumed each time with
//! `--resume` ends with the very bytes of an uninterrupted run with the same
//! seed, and after every kill the checkpoint on disk loads and is one that
//! the uninterrupted run wrote (never files of two checkpoints mixed).
//!
//! The reference is trained twice, in this process through the library
//! (which records every checkpoint and best-weights folder it writes) and
//! by the binary: training with a fixed seed is reproducible.

mod common;
use common::*;
use rand::{Rng, SeedableRng};
use std::collections::{BTreeMap, BTreeSet};
use std::hash::{Hash, Hasher};
use std::path::Path;
use std::process::Stdio;
use std::time::{Duration, Instant};
use toponav_eval::config::TopoNavConfig;
use toponav_eval::io::find_dir;
use toponav_eval::learners::make_learner;
use toponav_eval::train::{find_checkpoint, train, TrainEvent, TrainPlan, TrainState};
use toponav_sim::Scenario;

const CONFIG: &str = "crates/toponav-cli/tests/data/train_tiny.toml";
const METHOD: &str = "toponav";
const SEED: u64 = 3;
const STEPS: u64 = 4000;
const KILLS: usize = 24;

fn args(out: &Path) -> Vec<String> {
    [
        "train",
        "--method",
        METHOD,
        "--config",
        CONFIG,
        "--seed",
        &SEED.to_string(),
        "--steps",
        &STEPS.to_string(),
        "--checkpoint-every",
        "1",
        "--validate-every",
        "1500",
        "--validation-episodes",
        "1",
        // The binary probes and the library run does not: probes leave no
        // trace, so both must end with the same bytes.
        "--probe-episodes",
        "2",
        "--scenarios",
        "open",
        "--out",
        out.to_str().expect("utf-8 temp path"),
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

/// A folder's visible files (name, hash of the bytes), in name order.
fn digest(dir: &Path) -> Vec<(String, u64)> {
    let mut v: Vec<(String, u64)> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap())
        .filter(|e| !e.file_name().to_string_lossy().starts_with('.'))
        .map(|e| {
            let mut h = std::collections::hash_map::DefaultHasher::new();
            std::fs::read(e.path()).unwrap().hash(&mut h);
            (e.file_name().to_string_lossy().into_owned(), h.finish())
        })
        .collect();
    v.sort();
    v
}

/// The files both runs must end with, byte for byte: the training loop's.
const LOOP_FILES: [&str; 6] = [
    "checkpoint/meta.safetensors",
    "checkpoint/sub.safetensors",
    "checkpoint/state.json",
    "checkpoint/train_state.json",
    "best/meta.safetensors",
    "best/sub.safetensors",
];

/// ... and the command's, when both are runs of the binary.
const CLI_FILES: [&str; 4] = [
    "weights/meta.safetensors",
    "weights/sub.safetensors",
    "weights/state.json",
    "validation.csv",
];

fn same_files(a: &Path, b: &Path, files: &[&str], what: &str) {
    for f in files {
        let (x, y) = (std::fs::read(a.join(f)), std::fs::read(b.join(f)));
        let (x, y) = (
            x.unwrap_or_else(|e| panic!("{}: {e}", a.join(f).display())),
            y.unwrap_or_else(|e| panic!("{}: {e}", b.join(f).display())),
        );
        assert!(x == y, "{what}: {f} differs");
    }
}

fn same_final_files(a: &Path, b: &Path, what: &str) {
    same_files(a, b, &LOOP_FILES, what);
    same_files(a, b, &CLI_FILES, what);
    // The log, but for the wall-clock column.
    let log = |d: &Path| -> Vec<String> {
        std::fs::read_to_string(d.join("train_log.csv"))
            .unwrap()
            .lines()
            .map(|l| {
                let f: Vec<&str> = l.splitn(12, ',').collect();
                format!(
                    "{} | {}",
                    f[..10.min(f.len())].join(","),
                    f.get(11).unwrap_or(&"")
                )
            })
            .collect()
    };
    let (la, lb) = (log(a), log(b));
    if la != lb {
        let i = la.iter().zip(&lb).take_while(|(x, y)| x == y).count();
        let row = |l: &[String]| l.get(i).map(|r| r.chars().take(120).collect::<String>());
        panic!(
            "{what}: train_log.csv differs: {} vs {} rows, first difference at row {i}: {:?} vs {:?}",
            la.len(),
            lb.len(),
            row(&la),
            row(&lb)
        );
    }
}

/// What the uninterrupted run wrote, recorded as it trains: every
/// checkpoint by its step count and every best-weights folder.
struct Reference {
    checkpoints: BTreeMap<u64, Vec<(String, u64)>>,
    bests: BTreeSet<Vec<(String, u64)>>,
}

fn library_run(cfg: &TopoNavConfig, out: &Path) -> Reference {
    let plan = TrainPlan {
        method: METHOD.into(),
        scenarios: vec![Scenario::Open],
        seed: SEED,
        steps: STEPS,
        checkpoint_every: 1,
        validate_every: 1500,
        validation_episodes: 1,
        probe_episodes: 0,
        train_pairs: 2,
        barn: None,
    };
    let mut agent = make_learner(METHOD, cfg, SEED).unwrap();
    let mut r = Reference {
        checkpoints: BTreeMap::new(),
        bests: BTreeSet::new(),
    };
    let mut on = |e: TrainEvent| match e {
        TrainEvent::Checkpoint(st) => {
            r.checkpoints
                .insert(st.env_steps, digest(&out.join("checkpoint")));
        }
        TrainEvent::Validated(_) => {
            r.bests.insert(digest(&out.join("best")));
        }
        _ => {}
    };
    train(
        agent.as_mut(),
        cfg,
        &plan,
        out,
        TrainState::default(),
        &mut on,
    )
    .unwrap();
    r
}

/// After a kill: the checkpoint on disk (if any yet) loads and is one the
/// uninterrupted run wrote; so is the best-weights folder. Returns the
/// checkpoint's step count.
fn check_on_disk(out: &Path, cfg: &TopoNavConfig, reference: &Reference) -> Option<u64> {
    find_dir(out, "checkpoint")?;
    let (dir, st) = find_checkpoint(out).expect("a checkpoint folder has its train_state.json");
    let mut agent = make_learner(METHOD, cfg, SEED).unwrap();
    agent
        .load(&dir)
        .unwrap_or_else(|e| panic!("{} does not load: {e}", dir.display()));
    let want = reference
        .checkpoints
        .get(&st.env_steps)
        .unwrap_or_else(|| panic!("no checkpoint at {} steps in the reference", st.env_steps));
    assert_eq!(
        &digest(&dir),
        want,
        "{} (at {} steps) is not the uninterrupted run's checkpoint",
        dir.display(),
        st.env_steps
    );
    if let Some(best) = find_dir(out, "best") {
        let mut a = make_learner(METHOD, cfg, SEED).unwrap();
        a.load(&best)
            .unwrap_or_else(|e| panic!("{} does not load: {e}", best.display()));
        assert!(
            reference.bests.contains(&digest(&best)),
            "{} holds weights the uninterrupted run never picked",
            best.display()
        );
    }
    Some(st.env_steps)
}

#[test]
fn training_killed_at_random_moments_resumes_to_the_same_weights() {
    let t_test = Instant::now();
    let cfg = TopoNavConfig::load(&root().join(CONFIG)).unwrap();
    cfg.validate().unwrap();

    // The reference, through the library, every checkpoint recorded.
    let lib = tmp("library");
    let reference = library_run(&cfg, &lib);
    assert!(
        reference.checkpoints.len() >= 20,
        "{}",
        reference.checkpoints.len()
    );

    // The same run by the binary, timed: reproducible across processes.
    let full = tmp("full");
    let t0 = Instant::now();
    let o = bin()
        .args(args(&full))
        .current_dir(root())
        .output()
        .unwrap();
    let t_full = t0.elapsed();
    assert!(o.status.success(), "{}", stderr(&o));
    same_files(&lib, &full, &LOOP_FILES, "binary vs library run, same seed");

    // A sitting's fixed cost: resuming a finished run does no training
    // (and changes none of its files).
    let snapshot = |d: &Path| -> Vec<Vec<u8>> {
        LOOP_FILES
            .iter()
            .chain(&CLI_FILES)
            .chain(&["train_log.csv"])
            .map(|f| std::fs::read(d.join(f)).unwrap())
            .collect()
    };
    let before = snapshot(&full);
    let t0 = Instant::now();
    let o = bin()
        .args(args(&full))
        .arg("--resume")
        .current_dir(root())
        .output()
        .unwrap();
    let t_start = t0.elapsed();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        snapshot(&full) == before,
        "resuming a finished run changed it"
    );
    let work = t_full
        .saturating_sub(t_start)
        .max(Duration::from_millis(200));

    // Kill after the fixed cost plus up to 1/20 of the training time, so
    // 24 sittings do about 60 % of the work (less what each kill loses)
    // and almost every kill lands mid-run.
    let run = tmp("killed");
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(20);
    let (mut kills, mut sittings, mut last) = (0usize, 0usize, None::<u64>);
    let mut seen = BTreeSet::new();
    let finished = loop {
        let mut cmd = bin();
        cmd.args(args(&run))
            .current_dir(root())
            .stdout(Stdio::null())
            .stderr(Stdio::null());
        if find_dir(&run, "checkpoint").is_some() {
            cmd.arg("--resume");
        }
        let mut child = cmd.spawn().unwrap();
        sittings += 1;
        let mut killed = false;
        if kills < KILLS {
            let delay = t_start + work.mul_f64(rng.random::<f64>() / 20.0);
            std::thread::sleep(delay);
            if child.try_wait().unwrap().is_none() {
                child.kill().unwrap(); // SIGKILL
                killed = true;
                kills += 1;
            }
        }
        let status = child.wait().unwrap();
        let at = check_on_disk(&run, &cfg, &reference);
        assert!(at >= last, "the checkpoint went back: {last:?} -> {at:?}");
        last = at;
        seen.extend(at);
        if status.success() {
            break kills;
        }
        assert!(killed, "sitting {sittings} failed: {status}");
        assert!(sittings < 200, "no end in sight");
    };
    assert!(
        finished >= 20,
        "only {finished} kills landed mid-run (the run ended first)"
    );
    assert!(
        seen.len() >= 5,
        "the kills saw only {} distinct checkpoints",
        seen.len()
    );
    same_final_files(&full, &run, "killed and resumed vs uninterrupted");
    let leftovers: Vec<String> = std::fs::read_dir(&run)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp") || n.ends_with(".new") || n.ends_with(".old"))
        .collect();
    assert!(leftovers.is_empty(), "left behind: {leftovers:?}");
    eprintln!(
        "{kills} kills in {sittings} sittings, {} distinct checkpoints seen; uninterrupted run {:.1} s \
         (fixed cost {:.2} s); test {:.1} s",
        seen.len(),
        t_full.as_secs_f64(),
        t_start.as_secs_f64(),
        t_test.elapsed().as_secs_f64()
    );
    for d in [lib, full, run] {
        std::fs::remove_dir_all(&d).unwrap();
    }
}
