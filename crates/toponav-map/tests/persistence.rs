//! `topomap.json` round trip and every malformed case refused with an error
//! naming the file and the field.

use toponav_core::Vec2;
use toponav_map::{bench_graph, NodeKind, SplitMix64, TopoMap, TopoMapConfig, TopoMapError};

fn tmp_dir(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("toponav-map-persist-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A small map using every feature: kinds, classes, visits, merged
/// observations, failures, blocked edge, explored cells, removed ids.
fn sample() -> TopoMap {
    let mut m = TopoMap::new(TopoMapConfig {
        feature_len: 3,
        feature_threshold: 0.25,
        ..Default::default()
    })
    .unwrap();
    let s = m
        .add_node(NodeKind::Start, Vec2::new(0.0, 0.0), vec![], 0.0, None)
        .unwrap();
    let a = m
        .observe_landmark(
            Vec2::new(1.0 / 3.0, 2.0),
            &[0.1, 0.2, 0.3],
            0.5,
            Some("tree <\"&'>"),
        )
        .unwrap()
        .id();
    m.observe_landmark(Vec2::new(0.7, 2.1), &[0.11, 0.19, 0.3], 1.25, None)
        .unwrap();
    let gone = m
        .add_node(NodeKind::Subgoal, Vec2::new(5.0, 5.0), vec![], 2.0, None)
        .unwrap();
    let g = m
        .add_node(NodeKind::Goal, Vec2::new(1e-300, -7.5e6), vec![], 2.5, None)
        .unwrap();
    m.record_traversal(s, a, true, 2.345678901234567).unwrap();
    m.record_traversal(s, a, false, 0.1).unwrap();
    m.connect(a, g, 7.5e6).unwrap();
    m.connect(a, gone, 3.0).unwrap();
    for _ in 0..3 {
        m.record_traversal(s, g, false, 1.0).unwrap();
    }
    m.record_visit(a).unwrap();
    m.remove_node(gone).unwrap();
    m.mark_explored(Vec2::new(0.0, 0.0), 2.5).unwrap();
    m
}

#[test]
fn save_load_round_trip_is_exact() {
    let d = tmp_dir("roundtrip");
    let m = sample();
    let p = d.join("topomap.json");
    m.save(&p).unwrap();
    let back = TopoMap::load(&p).unwrap();
    assert_eq!(back, m);
    assert_eq!(back.to_json(), m.to_json(), "byte-identical re-save");
    assert_eq!(back.next_id(), m.next_id(), "removed ids stay retired");
    assert_eq!(back.frontiers(), m.frontiers());
    assert_eq!(back.explored_cell_count(), m.explored_cell_count());
    let v: serde_json::Value = serde_json::from_str(&m.to_json()).unwrap();
    for k in ["schema", "feature_len", "config", "nodes", "edges"] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn round_trip_preserves_arbitrary_float_bits() {
    let mut rng = SplitMix64::new(99);
    let mut m = bench_graph(300, 5);
    // Positions and features with random mantissas and exponents.
    for i in 0..50u32 {
        let x = f64::from_bits(rng.next_u64() >> 2) % 1e9;
        let y = (rng.next_f64() - 0.5) * 10f64.powi((rng.below(40) as i32) - 20);
        let f: Vec<f32> = (0..64)
            .map(|_| f32::from_bits((rng.next_u64() as u32) >> 2))
            .collect();
        let f: Vec<f32> = f
            .into_iter()
            .map(|v| if v.is_finite() { v } else { 0.5 })
            .collect();
        let id = m
            .add_node(
                NodeKind::Landmark,
                Vec2::new(x, y),
                f,
                f64::from(i) / 7.0,
                None,
            )
            .unwrap();
        m.connect(id, rng.below(300) as u32, rng.next_f64() * 1e3)
            .unwrap();
    }
    let back = TopoMap::from_json(&m.to_json(), "<memory>").unwrap();
    assert_eq!(back, m);
}

/// Parses `json` and returns the error text.
fn err(json: &str) -> String {
    match TopoMap::from_json(json, "bad.json") {
        Ok(_) => panic!("accepted: {json}"),
        Err(e) => e.to_string(),
    }
}

/// The sample map as JSON with `edit` applied to the value.
fn edited(edit: impl FnOnce(&mut serde_json::Value)) -> String {
    let mut v: serde_json::Value = serde_json::from_str(&sample().to_json()).unwrap();
    edit(&mut v);
    v.to_string()
}

fn assert_names(e: &str, parts: &[&str]) {
    assert!(e.contains("bad.json"), "no file in: {e}");
    for p in parts {
        assert!(e.contains(p), "no `{p}` in: {e}");
    }
}

#[test]
fn malformed_documents_are_refused() {
    assert_names(&err("{"), &["EOF"]);
    assert_names(&err("[]"), &["JSON object"]);
    assert_names(&err(""), &["JSON object"]);
    assert_names(
        &err(r#"{"nodes": [], "edges": []}"#),
        &["schema", "missing"],
    );
    assert_names(
        &err(&edited(|v| v["schema"] = 2.into())),
        &["schema", "unsupported version 2"],
    );
    assert_names(&err(&edited(|v| v["schema"] = "1".into())), &["schema"]);
    assert_names(
        &err(&edited(|v| v["colour"] = 1.into())),
        &["unknown field `colour`"],
    );
    assert_names(
        &err(&edited(|v| v["nodes"][0]["colour"] = 1.into())),
        &["unknown field `colour`"],
    );
    assert_names(
        &err(&edited(|v| v["edges"][0]["colour"] = 1.into())),
        &["unknown field `colour`"],
    );
    assert_names(
        &err(&edited(|v| v["config"]["colour"] = 1.into())),
        &["unknown field `colour`"],
    );
    assert_names(
        &err(&edited(|v| {
            v.as_object_mut()
                .unwrap()
                .remove("edges")
                .map(|_| ())
                .unwrap()
        })),
        &["missing field `edges`"],
    );
    assert_names(
        &err(&edited(|v| v["nodes"][1]["kind"] = "tree".into())),
        &["unknown variant `tree`"],
    );
}

/// An edit of the sample's JSON value.
type Edit = Box<dyn FnOnce(&mut serde_json::Value)>;

#[test]
fn invalid_values_name_the_field() {
    let cases: Vec<(Edit, &[&str])> = vec![
        (
            Box::new(|v| v["feature_len"] = 1_000_000_000.into()),
            &["feature_len"],
        ),
        (
            Box::new(|v| v["config"]["feature_len"] = 4.into()),
            &["config.feature_len"],
        ),
        (
            Box::new(|v| v["config"]["frontier_explored_fraction"] = 2.into()),
            &["config.frontier_explored_fraction"],
        ),
        (
            Box::new(|v| v["nodes"][1]["feature"] = serde_json::json!([0.1, 0.2])),
            &["nodes[1].feature", "length 2"],
        ),
        (
            Box::new(|v| v["nodes"][1]["feature"][0] = serde_json::json!(1e39)),
            &["number out of range"],
        ),
        (
            Box::new(|v| v["nodes"][1]["id"] = 0.into()),
            &["nodes[1].id", "duplicate id 0"],
        ),
        (
            Box::new(|v| v["nodes"][1]["id"] = u32::MAX.into()),
            &["nodes[1].id", "reserved"],
        ),
        (
            Box::new(|v| v["nodes"][0]["observations"] = 0.into()),
            &["nodes[0].observations"],
        ),
        (
            Box::new(|v| v["nodes"][0]["first_seen_s"] = 9.into()),
            &["nodes[0].last_seen_s"],
        ),
        (Box::new(|v| v["next_id"] = 1.into()), &["next_id"]),
        (
            Box::new(|v| v["edges"][0]["b"] = 77.into()),
            &["edges[0].b", "no node with id 77"],
        ),
        (
            Box::new(|v| v["edges"][0]["a"] = 78.into()),
            &["edges[0].a", "no node with id 78"],
        ),
        (
            Box::new(|v| {
                let e = v["edges"][0].clone();
                v["edges"].as_array_mut().unwrap().push(e)
            }),
            &["edges[3].a", "duplicate edge"],
        ),
        (
            Box::new(|v| v["edges"][0]["b"] = v["edges"][0]["a"].clone()),
            &["edges[0].b", "greater than a"],
        ),
        (
            Box::new(|v| v["edges"][0]["length_m"] = (-1.0).into()),
            &["edges[0].length_m"],
        ),
        (
            Box::new(|v| v["edges"][0]["cost"] = 0.5.into()),
            &["edges[0].cost", "cost rule"],
        ),
        (
            Box::new(|v| v["edges"][0]["attempts"] = 0.into()),
            &["edges[0].attempts"],
        ),
        (
            Box::new(|v| {
                let c = v["explored"][0].clone();
                v["explored"].as_array_mut().unwrap().push(c)
            }),
            &["explored[", "duplicate cell"],
        ),
    ];
    for (edit, parts) in cases {
        let e = err(&edited(edit));
        assert_names(&e, parts);
    }
    // Numbers JSON cannot hold as f64 and nulls (how NaN would be written).
    let text = sample().to_json().replacen("\"x\":0.0", "\"x\":1e400", 1);
    assert_names(&err(&text), &["number out of range"]);
    let text = sample().to_json().replacen("\"x\":0.0", "\"x\":null", 1);
    assert_names(&err(&text), &["invalid type: null"]);
}

#[test]
fn load_errors_name_the_file() {
    let d = tmp_dir("files");
    let missing = d.join("missing.json");
    match TopoMap::load(&missing) {
        Err(TopoMapError::Io { path, .. }) => assert_eq!(path, missing),
        other => panic!("{other:?}"),
    }
    let p = d.join("broken.json");
    std::fs::write(&p, "{\"schema\": 1, \"feature_len\": 64, \"nodes\": [}").unwrap();
    let e = TopoMap::load(&p).unwrap_err().to_string();
    assert!(e.contains("broken.json") && e.contains("line 1"), "{e}");
    // A minimal hand-written file: config and next_id default.
    std::fs::write(&p, r#"{"schema": 1, "feature_len": 2, "nodes": [{"id": 4, "kind": "goal", "x": 1.0, "y": 2.0, "feature": [0, 0], "visits": 0, "observations": 1, "first_seen_s": 0, "last_seen_s": 0, "frontier": true, "landmark_class": null}], "edges": []}"#).unwrap();
    let m = TopoMap::load(&p).unwrap();
    assert_eq!((m.len(), m.next_id(), m.config().feature_len), (1, 5, 2));
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn type_errors_name_the_field_path() {
    let json = edited(|v| v["nodes"][1]["x"] = serde_json::json!("east"));
    assert_names(&err(&json), &["field `nodes[1].x`", "invalid type"]);
    let json = edited(|v| v["nodes"][0]["id"] = serde_json::json!(-1));
    assert_names(&err(&json), &["field `nodes[0].id`", "expected u32"]);
}
