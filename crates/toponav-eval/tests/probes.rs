//! Probe targets (`toponav_eval::probes`): a fixed, valid set; a trained
//! sub-controller reaches far more of them than a fresh one; and probes
//! leave no trace in training (a run with probes ends with the bytes of a
//! run without).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use toponav_core::SeedRange;
use toponav_eval::learners::make_learner;
use toponav_eval::probes::{probe_set, run_probes, ProbeSet, PROBE_SEED_OFFSET};
use toponav_eval::train::{train, TrainPlan, TrainState};
use toponav_eval::TopoNavConfig;
use toponav_sim::planner::GridPlanner;
use toponav_sim::Scenario;

fn plan(scenarios: Vec<Scenario>, steps: u64, probes: usize) -> TrainPlan {
    TrainPlan {
        method: "toponav".into(),
        scenarios,
        seed: 0,
        steps,
        checkpoint_every: 100_000,
        validate_every: 800,
        validation_episodes: 1,
        probe_episodes: probes,
        train_pairs: 2,
        barn: None,
    }
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("toponav-probes-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Every file under `dir` (relative name, bytes).
fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let name = p.strip_prefix(dir).unwrap().display().to_string();
                out.insert(name, std::fs::read(&p).unwrap());
            }
        }
    }
    out
}

#[test]
fn the_probe_set_is_fixed_and_every_target_is_a_fair_subgoal() {
    let cfg = TopoNavConfig::default();
    let p = plan(Scenario::ALL.to_vec(), 1, 9);
    for si in 0..p.scenarios.len() {
        let a = probe_set(&p, &cfg, si, 9).unwrap();
        let b = probe_set(&p, &cfg, si, 9).unwrap();
        assert_eq!(a.len(), 9, "{:?}", p.scenarios[si]);
        for (x, y) in a.iter().zip(&b) {
            assert_eq!(x.world_seed, y.world_seed);
            assert_eq!(x.world.pairs, y.world.pairs);
            // Selection half of the validation seeds, apart from the rounds' worlds.
            let lo = SeedRange::Validation.start() + PROBE_SEED_OFFSET;
            assert!(lo <= x.world_seed && x.world_seed < SeedRange::Validation.start() + 500_000);
            let task = x.world.pairs[0];
            let (s, g) = (task.start.position(), task.goal);
            assert!((s.dist(g) - x.distance_m).abs() < 1e-9);
            let planner = GridPlanner::for_world(&x.world, &cfg.sim);
            assert!(planner.is_free(g) && planner.line_of_sight(s, g));
        }
    }
}

#[test]
fn a_trained_sub_controller_reaches_far_more_probes_than_a_fresh_one() {
    let cfg = TopoNavConfig::default();
    let p = plan(Scenario::ALL.to_vec(), 1, 6);
    let set = ProbeSet::new(&p, &cfg, 6).unwrap();
    let mut fresh = make_learner("toponav", &cfg, 0).unwrap();
    let f = run_probes(fresh.as_mut(), &cfg, &set, 0).unwrap().unwrap();
    let mut trained = make_learner("toponav", &cfg, 0).unwrap();
    trained
        .init_weights(
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../../assets/hdqn/toponav")
                .as_path(),
        )
        .unwrap();
    let t = run_probes(trained.as_mut(), &cfg, &set, 0)
        .unwrap()
        .unwrap();
    assert_eq!(t.scores.len(), 9);
    assert!(t.scores.iter().all(|s| s.probes == 2));
    assert!(
        t.success_rate() >= f.success_rate() + 0.5,
        "trained {} fresh {}",
        t.success_rate(),
        f.success_rate()
    );
    // The CSV has one row per scenario and distance.
    assert_eq!(t.csv_rows().lines().count(), 9);
}

#[test]
fn probes_leave_no_trace_in_training() {
    let cfg = TopoNavConfig::default();
    let (a, b) = (scratch("without"), scratch("with"));
    for (dir, probes) in [(&a, 0), (&b, 3)] {
        let mut agent = make_learner("toponav", &cfg, 5).unwrap();
        let mut probed = 0;
        train(
            agent.as_mut(),
            &cfg,
            &plan(vec![Scenario::Open], 2500, probes),
            dir,
            TrainState::default(),
            &mut |e| {
                if let toponav_eval::train::TrainEvent::Probed(_) = e {
                    probed += 1;
                }
            },
        )
        .unwrap();
        assert_eq!(probed > 0, probes > 0);
    }
    let (fa, fb) = (files(&a.join("checkpoint")), files(&b.join("checkpoint")));
    assert!(fa.len() > 3);
    assert_eq!(fa.keys().collect::<Vec<_>>(), fb.keys().collect::<Vec<_>>());
    for (k, v) in &fa {
        assert!(v == &fb[k], "{k} differs");
    }
    let _ = std::fs::remove_dir_all(&a);
    let _ = std::fs::remove_dir_all(&b);
}
