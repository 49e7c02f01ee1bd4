//! End-to-end test of `toponav eval --resume DIR`: the journal's fingerprint
//! is the `config` of `results.json`; a resume with other settings is
//! refused with status 2 naming the journal and the field; a journal cut
//! short resumes (with a warning) to the same `results.json`.

mod common;
use common::*;

#[test]
fn resume_refuses_other_settings_and_completes_a_cut_journal() {
    let d = tmp("run");
    let dir = d.to_str().unwrap();
    let o = run(&[
        "eval",
        "--scenarios",
        "open",
        "--methods",
        "dwa,frontier",
        "--episodes",
        "3",
        "--seed",
        "41", // a training seed: this test pins behaviour, it reports nothing
        "--jobs",
        "2",
        "--out",
        dir,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let results = std::fs::read(d.join("results.json")).unwrap();
    let journal = d.join("episodes.jsonl");
    let text = std::fs::read_to_string(&journal).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 1 + 2 * 3);
    let header: serde_json::Value = serde_json::from_str(lines[0]).unwrap();
    let res: serde_json::Value = serde_json::from_slice(&results).unwrap();
    assert_eq!(header["fingerprint"], res["config"]);

    // Other settings than the journal's: refused, naming file and field.
    for (flags, field) in [
        (vec!["--episodes", "4"], "plan.episodes"),
        (vec!["--methods", "dwa"], "plan.methods"),
        (vec!["--size", "25"], "toponav.sim.scenario.size"),
    ] {
        let o = run(&[&["eval", "--resume", dir][..], &flags].concat());
        let msg = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{flags:?}: {msg}");
        assert!(msg.contains(journal.to_str().unwrap()), "{msg}");
        assert!(msg.contains(field), "{field} not named: {msg}");
        let errors = msg.lines().filter(|l| l.starts_with("error:")).count();
        assert_eq!(errors, 1, "one clear line: {msg}");
    }
    assert_eq!(
        std::fs::read_to_string(&journal).unwrap(),
        text,
        "untouched"
    );

    // A run killed after two episodes, in the middle of writing a third.
    let cut = format!(
        "{}\n{}\n{}\n{}",
        lines[0],
        lines[1],
        lines[4],
        &lines[2][..lines[2].len() / 3]
    );
    std::fs::write(&journal, cut).unwrap();
    let o = run(&["eval", "--resume", dir]);
    let msg = stderr(&o);
    assert!(o.status.success(), "{msg}");
    assert!(msg.contains("cut short"), "{msg}");
    assert!(msg.contains("2 finished episodes"), "{msg}");
    assert_eq!(
        std::fs::read(d.join("results.json")).unwrap(),
        results,
        "results.json of the resumed run is byte-identical"
    );

    // A folder without a journal, and a corrupt one.
    let e = tmp("empty");
    std::fs::create_dir_all(&e).unwrap();
    let o = run(&["eval", "--resume", e.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("episodes.jsonl"), "{}", stderr(&o));
    std::fs::write(e.join("episodes.jsonl"), "not json\n").unwrap();
    let o = run(&["eval", "--resume", e.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("line 1"), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&d);
    let _ = std::fs::remove_dir_all(&e);
}
