//! The learned methods' wiring: which h-DQN variant each method is, where
//! its weights come from, and the errors for missing or unfitting weights.

use std::path::PathBuf;
use toponav_eval::learned::{fresh_agent, hdqn_config_for, learned_methods, trained_agent};
use toponav_eval::methods::{available_methods, make_agent};
use toponav_eval::{EvalError, TopoNavConfig};

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("toponav-learned-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn each_learned_method_is_its_variant() {
    let cfg = TopoNavConfig::default();
    let flags = |m: &str| {
        let h = hdqn_config_for(m, &cfg).unwrap();
        (h.hierarchy, h.use_map, h.extrinsic_only)
    };
    assert_eq!(flags("toponav"), (true, true, false));
    assert_eq!(flags("toponav-no-attention"), (true, true, false));
    assert_eq!(flags("toponav-no-map"), (true, false, false));
    assert_eq!(flags("toponav-no-hierarchy"), (false, true, false));
    assert_eq!(flags("dqn"), (false, true, true));
    // The flat learners learn with their own discount (0.99 per decision),
    // not the meta-controller's (0.998).
    for m in ["toponav-no-hierarchy", "dqn"] {
        let h = hdqn_config_for(m, &cfg).unwrap();
        assert_eq!((h.sub.gamma, h.meta.gamma), (0.99, 0.998), "{m}");
    }
    // Only the grid variant and its Algorithm 1 twin keep the grid.
    for m in ["toponav-grid", "toponav-grid-heuristic"] {
        let h = hdqn_config_for(m, &cfg).unwrap();
        assert!(h.grid && h.hierarchy && h.use_map, "{m}");
    }
    for m in ["toponav", "toponav-heuristic", "toponav-no-map", "dqn"] {
        assert!(!hdqn_config_for(m, &cfg).unwrap().grid, "{m}");
    }
    assert!(hdqn_config_for("dwa", &cfg).is_err());
    for m in learned_methods() {
        assert!(available_methods().contains(&m), "{m}");
        hdqn_config_for(m, &cfg).unwrap().validate().unwrap();
    }
    for m in available_methods() {
        if toponav_eval::learned::is_learned(m) {
            // Every available learned method has its weights shipped.
            assert!(
                cfg.learned
                    .weights_dir(m)
                    .join("meta.safetensors")
                    .is_file(),
                "{m}"
            );
        }
    }
}

#[test]
fn missing_weights_name_the_folder_and_the_fix() {
    let mut cfg = TopoNavConfig::default();
    let d = scratch("missing");
    cfg.learned.dir = d.display().to_string();
    let Err(e) = trained_agent("toponav-no-map", &cfg, &toponav_eval::Models::new()) else {
        panic!("loaded missing weights")
    };
    match &e {
        EvalError::Input { path, message } => {
            assert_eq!(path, &d.join("toponav-no-map"));
            assert!(
                message.contains("toponav train --method toponav-no-map"),
                "{message}"
            );
        }
        other => panic!("{other}"),
    }
    let Err(e) = make_agent("toponav-no-map", &cfg, &toponav_eval::Models::new()) else {
        panic!("loaded missing weights")
    };
    assert!(e.to_string().contains("no trained weights"), "{e}");
    cfg.learned.weights.insert("frontier".into(), "x".into());
    assert!(cfg
        .validate()
        .unwrap_err()
        .to_string()
        .contains("learned.weights.frontier"));
}

#[test]
fn saved_weights_load_and_other_variants_are_refused() {
    let mut cfg = TopoNavConfig::default();
    let d = scratch("saved");
    let src = fresh_agent("toponav-no-map", &cfg, 7).unwrap();
    src.save(&d.join("toponav-no-map"), false).unwrap();
    cfg.learned.dir = d.display().to_string();
    let a = trained_agent("toponav-no-map", &cfg, &toponav_eval::Models::new()).unwrap();
    assert!(!a.training());
    let s = vec![0.25f32; a.meta_state_dim()];
    assert_eq!(
        a.meta_learner().q_values(&s),
        src.meta_learner().q_values(&s)
    );
    let s = vec![0.25f32; a.sub_state_dim()];
    assert_eq!(a.sub_learner().q_values(&s), src.sub_learner().q_values(&s));
    // The map-less weights do not fit `toponav` (a different variant).
    cfg.learned.weights.insert(
        "toponav".into(),
        d.join("toponav-no-map").display().to_string(),
    );
    let Err(e) = trained_agent("toponav", &cfg, &toponav_eval::Models::new()) else {
        panic!("loaded another variant's weights")
    };
    assert!(e.to_string().contains("config.use_map"), "{e}");
    assert!(e.to_string().contains("do not fit"), "{e}");
}
