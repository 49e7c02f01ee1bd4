//! A navigation method of your own, evaluated by the same harness as the
//! built-in ones: the same worlds, start/goal pairs, sensor noise, robot
//! limits, time limits and metrics, and the same `results.json`,
//! `episodes.csv` and `REPORT.md`, with `dwa` beside it for comparison.
//!
//! ```sh
//! cargo run --release -p toponav-eval --example custom_method -- [OUT_DIR] [EPISODES] [SEED]
//! ```
//!
//! (default: `runs/custom-method`, 6 episodes of `open`, evaluation seed
//! 2000000). Three steps: implement [`toponav_core::Agent`] (it sees only
//! observations: LiDAR, odometry, elevation, detections), register it in a
//! [`MethodRegistry`] under the name its `Agent::name` returns, and pass the
//! registry to [`run_plan_with`].

use std::path::PathBuf;
use toponav_core::{Agent, EpisodeStart, Observation, Twist, Vec2};
use toponav_eval::evaluate::{run_plan_with, EvalPlan, RunOptions, ScenarioSource};
use toponav_eval::user_run::write_run_files;
use toponav_eval::{MethodRegistry, TopoNavConfig};
use toponav_sim::Scenario;

/// A potential-field controller: the goal pulls with unit strength, every
/// LiDAR return closer than `influence_m` pushes away (harder the closer it
/// is), and the robot turns toward the resulting force, slowing down when
/// the force points sideways or something is close ahead.
struct PotentialField {
    v_max: f64,
    w_max: f64,
    radius: f64,
    influence_m: f64,
    repulsion: f64,
    goal: Vec2,
    goal_radius: f64,
}

impl PotentialField {
    fn new(cfg: &TopoNavConfig) -> Self {
        let r = &cfg.sim.robot;
        PotentialField {
            v_max: r.limits.v_max,
            w_max: r.limits.w_max,
            radius: r.limits.radius,
            influence_m: 1.2,
            repulsion: 0.5,
            goal: Vec2::new(0.0, 0.0),
            goal_radius: 0.5,
        }
    }
}

impl Agent for PotentialField {
    fn name(&self) -> &str {
        "potential-field"
    }

    fn reset(&mut self, start: &EpisodeStart) {
        self.goal = start.goal;
        self.goal_radius = start.goal_radius;
    }

    fn act(&mut self, obs: &Observation) -> Twist {
        // The goal in the robot frame (x forward, y left).
        let to_goal = obs.odom.pose.inverse_transform(self.goal);
        let dist = to_goal.norm();
        if dist < 0.5 * self.goal_radius {
            return Twist::new(0.0, 0.0);
        }
        let mut force = to_goal * (1.0 / dist);
        let scan = &obs.scan;
        let beam_weight = scan.angle_increment.abs() / std::f64::consts::PI;
        let mut ahead = f64::INFINITY;
        for (i, &r) in scan.ranges.iter().enumerate() {
            // REP-117: -inf is an object closer than range_min.
            let r = match r {
                r if scan.is_return(r) => f64::from(r),
                r if r == f32::NEG_INFINITY => f64::from(scan.range_min),
                _ => continue,
            };
            let angle = scan.beam_angle(i);
            if angle.cos() > 0.8 {
                ahead = ahead.min(r);
            }
            if r < self.influence_m {
                let gap = (r - self.radius).max(0.05);
                let push = self.repulsion * (1.0 / gap - 1.0 / (self.influence_m - self.radius));
                force = force - Vec2::from_angle(angle) * (push * beam_weight);
            }
        }
        let heading = force.y.atan2(force.x);
        let w = (2.0 * heading).clamp(-self.w_max, self.w_max);
        let clear = ((ahead - self.radius - 0.1) / 0.8).clamp(0.15, 1.0);
        let v = self.v_max * heading.cos().max(0.0) * clear * dist.min(1.0);
        Twist::new(v, w)
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let out = PathBuf::from(args.get(1).map_or("runs/custom-method", |s| s.as_str()));
    let episodes: usize = args.get(2).map_or(Ok(6), |s| s.parse())?;
    let seed: u64 = args.get(3).map_or(Ok(2_000_000), |s| s.parse())?;

    let cfg = TopoNavConfig::default();
    let mut methods = MethodRegistry::new();
    methods.register("potential-field", |cfg| {
        Ok(Box::new(PotentialField::new(cfg)))
    })?;
    let plan = EvalPlan {
        scenarios: vec![ScenarioSource::Builtin(Scenario::Open)],
        methods: vec!["potential-field".into(), "dwa".into()],
        episodes,
        seed,
    };
    // Weights, models and teach traversals, shared by the run and its report.
    let models = toponav_eval::Models::new();
    let opts = RunOptions {
        methods: Some(&methods),
        models: Some(&models),
        ..RunOptions::default()
    };
    let records = run_plan_with(&plan, &cfg, 2, &|_, _| {}, opts)?;

    // The same files as `toponav eval` (tables, significance against
    // the first method), without its pictures.
    let rows = write_run_files(&out, &plan, &cfg, &records, "potential-field", &models)?;

    println!("| method | scenario | episodes | success % | SPL | time s | collisions/ep |");
    println!("|---|---|---|---|---|---|---|");
    for r in &rows {
        println!(
            "| {} | {} | {} | {:.0} | {:.3} | {} | {:.2} |",
            r.method,
            r.scenario,
            r.episodes,
            r.success_rate * 100.0,
            r.spl,
            r.nav_time_s.map_or("—".into(), |t| format!("{t:.1}")),
            r.collisions_per_episode
        );
    }
    println!("wrote {}", out.join("REPORT.md").display());
    Ok(())
}
