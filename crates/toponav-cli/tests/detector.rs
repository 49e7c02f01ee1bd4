//! End-to-end tests of the detector commands: dataset -> train-detector
//! (checkpoints, resume, log, curve, sidecar) -> eval-detector, bad weight
//! files, and the learned detector in the control loop (`run --method toponav`).

mod common;
use common::*;
use std::path::Path;
use std::process::Output;

fn ok(o: &Output) {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn train_resume_evaluate_and_drive_with_a_tiny_detector() {
    let d = tmp("pipeline");
    let (data, val, out) = (d.join("data"), d.join("val"), d.join("train"));
    let s = |p: &Path| p.to_str().unwrap().to_string();
    ok(&run(&["dataset", "--n", "24", "--out", &s(&data)]));
    ok(&run(&[
        "dataset",
        "--n",
        "10",
        "--split",
        "validation",
        "--out",
        &s(&val),
    ]));
    let train = |epochs: &str, resume: bool| {
        let mut a = vec![
            "train-detector",
            "--data",
            &s(&data),
            "--val",
            &s(&val),
            "--out",
            &s(&out),
            "--epochs",
            epochs,
            "--batch",
            "8",
        ]
        .into_iter()
        .map(String::from)
        .collect::<Vec<_>>();
        if resume {
            a.push("--resume".into());
        }
        let refs: Vec<&str> = a.iter().map(|x| x.as_str()).collect();
        run(&refs)
    };
    ok(&train("1", false));
    for f in [
        "detector.safetensors",
        "detector.json",
        "log.csv",
        "curve.png",
        "checkpoint.safetensors",
    ] {
        assert!(out.join(f).is_file(), "missing {f}");
    }
    // Resume continues at epoch 2 from the checkpoint.
    ok(&train("2", true));
    let log = std::fs::read_to_string(out.join("log.csv")).unwrap();
    assert_eq!(log.lines().count(), 3, "{log}");
    assert!(log.lines().nth(2).unwrap().starts_with("2,"), "{log}");
    let side: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("detector.json")).unwrap()).unwrap();
    assert!(side["command"].as_str().unwrap().contains("train-detector"));
    assert!(side["validation"]["ap50"].is_number());

    let ev = d.join("eval");
    let w = format!("tiny={}", s(&out.join("detector.safetensors")));
    ok(&run(&[
        "eval-detector",
        "--weights",
        &w,
        "--data",
        &s(&val),
        "--out",
        &s(&ev),
    ]));
    let e: serde_json::Value =
        serde_json::from_slice(&std::fs::read(ev.join("detector_eval.json")).unwrap()).unwrap();
    let det = &e["detectors"][0];
    for k in ["precision", "recall", "ap"] {
        let v = det["detection"][k].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&v), "{k} = {v}");
    }
    assert!(ev.join("pr.png").is_file());

    // The learned detector drives `run --method toponav`.
    let cfg = d.join("cfg.toml");
    std::fs::write(
        &cfg,
        format!(
            "[perception]\nweights = {:?}\n",
            s(&out.join("detector.safetensors"))
        ),
    )
    .unwrap();
    let r = d.join("run");
    ok(&run(&[
        "run",
        "--scenario",
        "features",
        "--method",
        "toponav",
        "--config",
        &s(&cfg),
        "--out",
        &s(&r),
    ]));
    let ep: serde_json::Value =
        serde_json::from_slice(&std::fs::read(r.join("episode.json")).unwrap()).unwrap();
    assert_eq!(ep["method"], "toponav");

    // Fine-tuning on COCO-labelled images, starting from the trained weights.
    let labels: serde_json::Value =
        serde_json::from_slice(&std::fs::read(data.join("labels.json")).unwrap()).unwrap();
    let mut images = Vec::new();
    let mut anns = Vec::new();
    for (i, im) in labels["images"].as_array().unwrap().iter().enumerate() {
        images.push(
            serde_json::json!({"id": i, "file_name": im["file"], "width": 128, "height": 64}),
        );
        for b in im["boxes"].as_array().unwrap() {
            let bb: Vec<f64> = b["bbox"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap())
                .collect();
            anns.push(
                serde_json::json!({"id": anns.len(), "image_id": i, "category_id": 1,
                "bbox": [bb[0], bb[1], bb[2] - bb[0], bb[3] - bb[1]]}),
            );
        }
    }
    let coco = serde_json::json!({"images": images, "annotations": anns,
        "categories": [{"id": 1, "name": "landmark"}]});
    std::fs::write(data.join("coco.json"), serde_json::to_vec(&coco).unwrap()).unwrap();
    let ft = d.join("finetune");
    ok(&run(&[
        "train-detector",
        "--images",
        &s(&data),
        "--coco",
        &s(&data.join("coco.json")),
        "--init",
        &s(&out.join("detector.safetensors")),
        "--epochs",
        "1",
        "--out",
        &s(&ft),
    ]));
    assert!(ft.join("detector.safetensors").is_file());
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn broken_weight_files_exit_2_naming_the_file() {
    let d = tmp("bad");
    std::fs::create_dir_all(&d).unwrap();
    let cases: Vec<(&str, Vec<u8>)> = vec![
        ("empty.safetensors", Vec::new()),
        ("garbage.safetensors", b"not a weights file at all".to_vec()),
        // A valid header length pointing past the end of the file.
        ("truncated.safetensors", {
            let mut v = 1000u64.to_le_bytes().to_vec();
            v.extend_from_slice(b"{\"a\":");
            v
        }),
        // A well-formed safetensors file that is not a detector.
        ("other.safetensors", {
            let hdr = br#"{"w":{"dtype":"F32","shape":[1],"data_offsets":[0,4]}}"#;
            let mut v = (hdr.len() as u64).to_le_bytes().to_vec();
            v.extend_from_slice(hdr);
            v.extend_from_slice(&1.0f32.to_le_bytes());
            v
        }),
    ];
    let data = d.join("data");
    ok(&run(&[
        "dataset",
        "--n",
        "2",
        "--out",
        data.to_str().unwrap(),
    ]));
    for (name, bytes) in cases {
        let p = d.join(name);
        std::fs::write(&p, bytes).unwrap();
        let o = run(&[
            "eval-detector",
            "--weights",
            p.to_str().unwrap(),
            "--data",
            data.to_str().unwrap(),
            "--out",
            d.join("o").to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(
            err.contains(name),
            "{name}: message does not name the file: {err}"
        );
    }
    std::fs::remove_dir_all(&d).unwrap();
}
