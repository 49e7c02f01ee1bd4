//! A method registered in a `MethodRegistry` runs through the harness on the
//! same episodes as the built-in ones and gets its rows in the results and
//! the report.

use toponav_core::{Agent, EpisodeStart, Observation, Twist};
use toponav_eval::report::render_report;
use toponav_eval::{
    aggregate_all, run_plan_with, EvalPlan, MethodRegistry, RunOptions, ScenarioSource,
    TopoNavConfig,
};
use toponav_sim::Scenario;

/// Turns toward the goal and drives at it, blind to obstacles.
struct Straight {
    name: &'static str,
    goal: toponav_core::Vec2,
}

impl Agent for Straight {
    fn name(&self) -> &str {
        self.name
    }
    fn reset(&mut self, start: &EpisodeStart) {
        self.goal = start.goal;
    }
    fn act(&mut self, obs: &Observation) -> Twist {
        let g = obs.odom.pose.inverse_transform(self.goal);
        let heading = g.y.atan2(g.x);
        Twist::new(0.8 * heading.cos().max(0.0), 2.0 * heading)
    }
}

fn straight(name: &'static str) -> Box<dyn Agent> {
    Box::new(Straight {
        name,
        goal: Default::default(),
    })
}

#[test]
fn a_registered_method_runs_beside_a_built_in_one() {
    let cfg = TopoNavConfig::default();
    let mut methods = MethodRegistry::new();
    methods
        .register("straight", |_| Ok(straight("straight")))
        .unwrap();
    assert!(methods.is_custom("straight") && !methods.is_custom("dwa"));
    let plan = EvalPlan {
        scenarios: vec![ScenarioSource::Builtin(Scenario::Open)],
        methods: vec!["straight".into(), "dwa".into()],
        episodes: 2,
        seed: 23, // a training seed
    };
    let opts = RunOptions {
        methods: Some(&methods),
        ..RunOptions::default()
    };
    let records = run_plan_with(&plan, &cfg, 2, &|_, _| {}, opts).unwrap();
    assert_eq!(records.len(), 4);
    let mine: Vec<_> = records.iter().filter(|r| r.method == "straight").collect();
    let dwa: Vec<_> = records.iter().filter(|r| r.method == "dwa").collect();
    assert_eq!(mine.len(), 2);
    for (m, d) in mine.iter().zip(&dwa) {
        // Paired: the same episodes as the built-in method.
        assert_eq!(
            (m.world_seed, m.pair, m.episode_seed),
            (d.world_seed, d.pair, d.episode_seed)
        );
        assert!(m.path_length_m > 1.0, "it drove: {m:?}");
    }
    let labels = vec!["open".to_string()];
    let rows = aggregate_all(&records, &labels, &plan.methods);
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[0].method, "straight");
    let md = render_report(&rows, &labels, &plan.methods, 2, &[]);
    assert!(md.contains("| straight |"), "{md}");

    // Without the registry the name is unknown.
    let e = toponav_eval::run_plan(&plan, &cfg, 1, &|_, _| {}).unwrap_err();
    assert!(e.to_string().contains("unknown method `straight`"), "{e}");
}

#[test]
fn bad_registrations_are_refused() {
    let cfg = TopoNavConfig::default();
    let mut methods = MethodRegistry::new();
    for name in ["dwa", "", "a,b", "two words"] {
        assert!(
            methods.register(name, |_| Ok(straight("x"))).is_err(),
            "`{name}` accepted"
        );
    }
    methods.register("mine", |_| Ok(straight("other"))).unwrap();
    assert!(methods.register("mine", |_| Ok(straight("mine"))).is_err());
    let e = methods
        .make("mine", &cfg, &toponav_eval::Models::new())
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("calls itself `other`"), "{e}");
    assert_eq!(
        methods
            .make("dwa", &cfg, &toponav_eval::Models::new())
            .unwrap()
            .name(),
        "dwa"
    );
}
