//! The "Spread across training seeds" section: seed folders (a fixture
//! like the shipped layout) are found, its numbers are computed from the records, and the extra
//! seeds run on exactly the main evaluation's episodes.

use std::path::PathBuf;
use toponav_eval::experiments::seeds::{extra_seed_dirs, seed_methods, SeedRecords};
use toponav_eval::report::seeds::{render_section, seed_spread_section, summarize};
use toponav_eval::results::aggregate;
use toponav_eval::stats::wilson_ci95;
use toponav_eval::{
    aggregate_all, run_plan, EpisodeRecord, EvalPlan, ScenarioSource, TopoNavConfig,
};
use toponav_sim::Scenario;

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("toponav-seeds-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A weights folder like `assets/hdqn` with extra seeds 1 and 2 for
/// `toponav` and `toponav-no-hierarchy` (copies of the shipped seed-0
/// weights: the mechanism is under test, not the seeds' numbers; no extra
/// seeds ship today), as `[learned] dir` of the returned config.
fn with_seed_fixture(name: &str) -> TopoNavConfig {
    let root = scratch(name);
    let assets = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets/hdqn");
    let copy = |from: &std::path::Path, to: &std::path::Path| {
        std::fs::create_dir_all(to).unwrap();
        for f in [
            "meta.safetensors",
            "sub.safetensors",
            "state.json",
            "weights.json",
        ] {
            std::fs::copy(from.join(f), to.join(f)).unwrap();
        }
    };
    for m in ["toponav", "toponav-no-hierarchy"] {
        copy(&assets.join(m), &root.join(m));
        for n in [1, 2] {
            copy(&assets.join(m), &root.join(format!("seeds/{m}/seed{n}")));
        }
    }
    let mut cfg = TopoNavConfig::default();
    cfg.learned.dir = root.display().to_string();
    cfg
}

fn strings(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

#[test]
fn seed_folders_are_found() {
    let mut cfg = with_seed_fixture("found");
    for m in ["toponav", "toponav-no-hierarchy"] {
        let s = extra_seed_dirs(&cfg, m);
        assert_eq!(s.iter().map(|x| x.0).collect::<Vec<_>>(), [1, 2], "{m}");
        for (n, dir) in &s {
            assert!(
                dir.ends_with(format!("seeds/{m}/seed{n}")),
                "{}",
                dir.display()
            );
            for f in [
                "meta.safetensors",
                "sub.safetensors",
                "state.json",
                "weights.json",
            ] {
                assert!(dir.join(f).is_file(), "{}/{f}", dir.display());
            }
        }
    }
    assert!(extra_seed_dirs(&cfg, "dwa").is_empty());
    let plan = strings(&["dwa", "toponav-no-map", "toponav", "toponav-no-hierarchy"]);
    let found: Vec<String> = seed_methods(&plan, &cfg).into_iter().map(|x| x.0).collect();
    assert_eq!(found, ["toponav", "toponav-no-hierarchy"]);
    // Weights of one's own for seed 0: the shipped seeds are not its seeds.
    cfg.learned
        .weights
        .insert("toponav".into(), "elsewhere".into());
    let found: Vec<String> = seed_methods(&plan, &cfg).into_iter().map(|x| x.0).collect();
    assert_eq!(found, ["toponav-no-hierarchy"]);
    cfg.learned.seed_spread = false;
    assert!(seed_methods(&plan, &cfg).is_empty());
    // Only `seed<N>` folders with N >= 1 and weights in them count.
    let d = scratch("dirs");
    for (name, weights) in [
        ("seed3", true),
        ("seed0", true),
        ("seedx", true),
        ("seed5", false),
    ] {
        let p = d.join("seeds/toponav").join(name);
        std::fs::create_dir_all(&p).unwrap();
        if weights {
            std::fs::write(p.join("meta.safetensors"), b"").unwrap();
        }
    }
    let mut cfg = TopoNavConfig::default();
    cfg.learned.dir = d.display().to_string();
    let s = extra_seed_dirs(&cfg, "toponav");
    assert_eq!(s, [(3, d.join("seeds/toponav/seed3"))]);
}

fn record(method: &str, pair: usize, success: bool, path: f64) -> EpisodeRecord {
    EpisodeRecord {
        stale_stops: 0,
        scenario: "open".into(),
        method: method.into(),
        world_seed: 11,
        pair,
        episode_seed: 11_000 + pair as u64,
        success,
        time_s: 10.0,
        path_length_m: path,
        coverage: 0.5,
        collisions: 0,
        timed_out: !success,
        shortest_path_m: 10.0,
        start_goal_distance_m: 9.0,
        final_goal_distance_m: if success { 0.2 } else { 5.0 },
        time_limit_s: 60.0,
        map_nodes: Some(3),
    }
}

#[test]
fn section_numbers_come_from_the_records() {
    // Seed 0: 2 of 4 (SPL (1 + 0.5) / 4); seed 1: 4 of 4 (SPL 1); seed 2: 3 of 4.
    let wins = [
        [true, true, false, false],
        [true; 4],
        [true, true, true, false],
    ];
    let runs: Vec<SeedRecords> = wins
        .iter()
        .enumerate()
        .map(|(seed, w)| SeedRecords {
            method: "toponav".into(),
            seed: seed as u64,
            weights: PathBuf::from(format!("w{seed}")),
            records: (0..4)
                .map(|p| {
                    record(
                        "toponav",
                        p,
                        w[p],
                        if seed == 0 && p == 1 { 20.0 } else { 10.0 },
                    )
                })
                .collect(),
        })
        .collect();
    let spreads = summarize(&runs, &strings(&["open"]), &strings(&["toponav"]));
    assert_eq!(spreads.len(), 1);
    let x = &spreads[0];
    assert_eq!(
        x.seeds.iter().map(|c| c.seed).collect::<Vec<_>>(),
        [0, 1, 2]
    );
    assert_eq!(x.seeds.iter().map(|c| c.n).collect::<Vec<_>>(), [4, 4, 4]);
    assert!((x.success_rate.mean - 0.75).abs() < 1e-12);
    assert!((x.success_rate.sd - 0.25).abs() < 1e-12); // sample SD of 0.5, 1, 0.75
    assert_eq!((x.success_rate.min, x.success_rate.max), (0.5, 1.0));
    assert!((x.seeds[0].spl - 0.375).abs() < 1e-12);
    // Seed 0's intervals are those of its results.json row.
    let recs0: Vec<&EpisodeRecord> = runs[0].records.iter().collect();
    let row = aggregate("open", "toponav", &recs0);
    assert_eq!(x.seeds[0].success_rate_ci95, wilson_ci95(2, 4));
    assert_eq!(Some(x.seeds[0].spl_ci95), row.spl_ci95);
    let md = render_section(&spreads, 4, "assets/hdqn");
    assert!(md.starts_with("## Spread across training seeds\n"), "{md}");
    let w = wilson_ci95(2, 4);
    let ci = format!("[{:.1}, {:.1}]", w[0] * 100.0, w[1] * 100.0);
    let want =
        format!("| toponav | open | 4 | 50.0 | 100.0 | 75.0 | 75.0 ± 25.0 | 50.0–100.0 | {ci} |");
    assert!(md.contains(&want), "{want}\n{md}");
    let sd_spl = x.spl.sd;
    assert!(
        md.contains(&format!(
            "| toponav | open | 4 | 0.375 | 1.000 | 0.750 | 0.708 ± {sd_spl:.3} |"
        )),
        "{md}"
    );
    assert!(md.contains("Seed 1 | Seed 2 |"), "{md}");
    assert!(render_section(&[], 4, "assets/hdqn").is_empty());
}

#[test]
fn extra_seeds_run_on_the_main_episodes_and_stay_out_of_the_rows() {
    let cfg = with_seed_fixture("run");
    let plan = EvalPlan {
        scenarios: vec![ScenarioSource::Builtin(Scenario::Open)],
        methods: strings(&["toponav", "dwa"]),
        episodes: 2,
        seed: 11, // a training seed: this test pins behaviour, it reports nothing
    };
    let records = run_plan(&plan, &cfg, 2, &|_, _| {}).unwrap();
    let d = scratch("eval");
    let last = std::sync::Mutex::new((0, 0));
    let md = seed_spread_section(
        &plan,
        &cfg,
        2,
        &records,
        &d,
        &|done, total| {
            let mut l = last.lock().unwrap();
            *l = (l.0.max(done), total);
        },
        &toponav_eval::Models::new(),
    )
    .unwrap();
    assert_eq!(
        *last.lock().unwrap(),
        (4, 4),
        "2 seeds x 2 episodes counted"
    );
    assert!(md.contains("## Spread across training seeds"), "{md}");
    assert!(md.contains("| toponav | open | 2 |"), "{md}");
    assert!(!md.contains("| dwa |"), "{md}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("seeds.json")).unwrap()).unwrap();
    let spreads = json["spreads"].as_array().unwrap();
    assert_eq!(spreads.len(), 1);
    let seeds = spreads[0]["seeds"].as_array().unwrap();
    assert_eq!(seeds.len(), 3);
    let row = &aggregate_all(&records, &strings(&["open"]), &plan.methods)[0];
    assert_eq!(seeds[0]["success_rate"].as_f64(), Some(row.success_rate));
    assert_eq!(seeds[0]["spl"].as_f64(), Some(row.spl));
    for s in seeds {
        assert_eq!(s["n"], 2);
        let v = s["success_rate"].as_f64().unwrap();
        assert!(md.contains(&format!(" {:.1} |", v * 100.0)), "{md}");
    }
    assert!(seeds[1]["weights"]
        .as_str()
        .unwrap()
        .ends_with("seeds/toponav/seed1"));
    // Off: no section, and a stale seeds.json goes.
    let mut off = cfg.clone();
    off.learned.seed_spread = false;
    assert!(seed_spread_section(
        &plan,
        &off,
        2,
        &records,
        &d,
        &|_, _| {},
        &toponav_eval::Models::new()
    )
    .unwrap()
    .is_empty());
    assert!(!d.join("seeds.json").exists());
}
