//! Resuming an interrupted evaluation from its journal gives the records of
//! an uninterrupted run; a lifelong method's world is taken from the journal
//! only when all of it is there.

use std::path::PathBuf;
use std::sync::Mutex;
use toponav_eval::journal::{fingerprint, Journal};
use toponav_eval::{
    run_plan, run_plan_with, EpisodeRecord, EvalPlan, RunOptions, ScenarioSource, TopoNavConfig,
};
use toponav_sim::Scenario;

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("toponav-resume-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Two worlds of two pairs each: `ltvn` runs two lifelong tasks.
fn plan_and_config() -> (EvalPlan, TopoNavConfig) {
    let mut cfg = TopoNavConfig::default();
    cfg.sim.scenario.pairs_per_world = 2;
    let plan = EvalPlan {
        scenarios: vec![ScenarioSource::Builtin(Scenario::Open)],
        methods: vec!["dwa".into(), "ltvn".into()],
        episodes: 4,
        seed: 17, // a training seed: this test pins behaviour, it reports nothing
    };
    (plan, cfg)
}

#[test]
fn a_resumed_run_gives_the_uninterrupted_records() {
    let (plan, cfg) = plan_and_config();
    let fp = fingerprint(&plan, &cfg).unwrap();
    let d = scratch("full");
    let path = d.join("episodes.jsonl");
    let full = {
        let j = Journal::create(&path, fp.clone(), serde_json::json!({"test": 1})).unwrap();
        let opts = RunOptions {
            journal: Some(&j),
            ..RunOptions::default()
        };
        run_plan_with(&plan, &cfg, 2, &|_, _| {}, opts).unwrap()
    };
    assert_eq!(full.len(), 8);
    assert_eq!(full, run_plan(&plan, &cfg, 2, &|_, _| {}).unwrap());
    let text = std::fs::read_to_string(&path).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 1 + 8, "a header and one line per episode");

    // What a run killed part-way leaves: dwa episodes 0 and 2, all of
    // ltvn's first world (episodes 0, 1), the first episode of its second
    // world (2), and a last line cut short.
    let entry = |method: &str, k: usize| -> (String, EpisodeRecord) {
        let line = lines[1..]
            .iter()
            .find(|l| {
                let v: serde_json::Value = serde_json::from_str(l).unwrap();
                v["episode"] == k && v["record"]["method"] == method
            })
            .unwrap();
        let v: serde_json::Value = serde_json::from_str(line).unwrap();
        (
            line.to_string(),
            serde_json::from_value(v["record"].clone()).unwrap(),
        )
    };
    // A tampered record (with a checksum to match: the test is the forger)
    // shows that the episode was taken from the journal (the tampered value
    // survives). ltvn's second world is there only in part (episode 2, not
    // 3), so it runs again whole and appends episode 2 again: the same
    // record, as a rerun must give (two that differ would be refused).
    let tamper = |method: &str, k: usize| {
        let (_, mut r) = entry(method, k);
        r.time_s += 1000.0;
        (toponav_eval::journal::entry_line(k, &r).unwrap(), r)
    };
    let (ltvn0, ltvn0_rec) = tamper("ltvn", 0);
    let (ltvn2, _) = entry("ltvn", 2);
    let (dwa1_line, _) = entry("dwa", 1);
    let partial = [
        lines[0].to_string(),
        entry("dwa", 0).0,
        ltvn0,
        entry("dwa", 2).0,
        entry("ltvn", 1).0,
        ltvn2,
        dwa1_line[..dwa1_line.len() / 2].to_string(),
    ]
    .join("\n");
    let d2 = scratch("partial");
    let path2 = d2.join("episodes.jsonl");
    std::fs::write(&path2, partial).unwrap();

    let j = Journal::resume(&path2, &fp).unwrap();
    assert_eq!(j.warnings().len(), 1, "{:?}", j.warnings());
    assert!(j.warnings()[0].contains("line 7"), "{:?}", j.warnings());
    assert_eq!(j.len(), 5);
    let first = Mutex::new(None);
    let opts = RunOptions {
        journal: Some(&j),
        ..RunOptions::default()
    };
    let resumed = run_plan_with(
        &plan,
        &cfg,
        2,
        &|done, total| {
            first.lock().unwrap().get_or_insert((done, total));
        },
        opts,
    )
    .unwrap();
    assert_eq!(
        first.into_inner().unwrap(),
        Some((4, 8)),
        "dwa 0, 2 and ltvn's first world taken; ltvn's second world runs whole"
    );
    let mut expected = full.clone();
    let i = expected
        .iter()
        .position(|r| r.method == "ltvn" && r.pair == 0 && r.world_seed == 17)
        .unwrap();
    expected[i] = ltvn0_rec;
    assert_eq!(resumed, expected);

    // The journal now holds every episode; the truncated line is gone and
    // ltvn's rerun episode 2 was appended again (the same record).
    let j = Journal::resume(&path2, &fp).unwrap();
    assert!(j.warnings().is_empty(), "{:?}", j.warnings());
    assert_eq!(j.len(), 8);
    let ltvn_world2 = full
        .iter()
        .find(|r| r.method == "ltvn" && r.world_seed == 18 && r.pair == 0)
        .unwrap();
    assert_eq!(j.finished("open", "ltvn", 2).as_ref(), Some(ltvn_world2));
    let again = run_plan_with(
        &plan,
        &cfg,
        1,
        &|_, _| {},
        RunOptions {
            journal: Some(&j),
            ..RunOptions::default()
        },
    )
    .unwrap();
    assert_eq!(again, expected, "nothing left to run");
    let _ = std::fs::remove_dir_all(&d);
    let _ = std::fs::remove_dir_all(&d2);
}

#[test]
fn a_journal_of_another_plan_or_a_corrupt_one_is_refused() {
    let (plan, cfg) = plan_and_config();
    let fp = fingerprint(&plan, &cfg).unwrap();
    let d = scratch("refused");
    let path = d.join("episodes.jsonl");
    drop(Journal::create(&path, fp.clone(), serde_json::Value::Null).unwrap());
    let mut other = plan.clone();
    other.episodes = 6;
    let e = Journal::resume(&path, &fingerprint(&other, &cfg).unwrap()).unwrap_err();
    let msg = e.to_string();
    assert!(e.is_bad_input());
    assert!(msg.contains("episodes.jsonl"), "{msg}");
    assert!(
        msg.contains("plan.episodes: 4 in the journal, 6 in this command"),
        "{msg}"
    );
    let mut cfg2 = cfg.clone();
    cfg2.sim.robot.limits.v_max = 0.5;
    let msg = Journal::resume(&path, &fingerprint(&plan, &cfg2).unwrap())
        .unwrap_err()
        .to_string();
    assert!(msg.contains("toponav.sim.robot.v_max"), "{msg}");
    // A corrupt line before the last one is an error, not a warning.
    let mut text = std::fs::read_to_string(&path).unwrap();
    text.push_str("{\"episode\": 0, \"rec\nnot json either\n");
    std::fs::write(&path, &text).unwrap();
    let msg = Journal::resume(&path, &fp).unwrap_err().to_string();
    assert!(msg.contains("line 2: corrupt"), "{msg}");
    std::fs::write(&path, "").unwrap();
    let msg = Journal::resume(&path, &fp).unwrap_err().to_string();
    assert!(msg.contains("line 1"), "{msg}");
    let msg = Journal::resume(&d.join("none.jsonl"), &fp)
        .unwrap_err()
        .to_string();
    assert!(msg.contains("none.jsonl"), "{msg}");
    let _ = std::fs::remove_dir_all(&d);
}
