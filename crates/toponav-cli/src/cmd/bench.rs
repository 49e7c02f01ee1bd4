//! `toponav bench`: whole-program speed figures on one core (bench.json).
//!
//! A simulator step is kinematics, collision checking and a noisy LiDAR scan
//! (coverage is measured separately). Figures are medians over repeats.

use super::common::{commit, machine};
use anyhow::Result;
use clap::Args;
use rand::SeedableRng;
use serde_json::json;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;
use toponav_core::{Pose2, Twist, Vec2};
use toponav_eval::io::write_json;
use toponav_sim::coverage::{Coverage, FreeMask};
use toponav_sim::scenario::{free_start, random_circles};
use toponav_sim::world::{StartGoal, World};
use toponav_sim::{Env, SimConfig};

/// Arguments of `toponav bench`.
#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Output folder for bench.json.
    #[arg(long, default_value = "runs/bench")]
    out: PathBuf,
    /// Fewer repetitions (a smoke test, noisier figures).
    #[arg(long)]
    quick: bool,
    /// Only these groups, comma-separated: sim, lidar, coverage, map, learn,
    /// decision, detector (default: all). bench.json then holds only their
    /// figures.
    #[arg(long, value_delimiter = ',')]
    only: Vec<String>,
}

/// The groups of figures `--only` selects from.
const GROUPS: [&str; 7] = [
    "sim", "lidar", "coverage", "map", "learn", "decision", "detector",
];

struct Fig {
    name: String,
    value: f64,
    unit: &'static str,
    note: String,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Steps per second of the full simulator step in `world`.
fn steps_per_s(world: World, cfg: &SimConfig, steps: usize, repeats: usize) -> Result<f64> {
    let start = free_start(&world, cfg.robot.limits.radius, 0.3);
    let mut w = world;
    w.pairs = vec![StartGoal {
        start,
        goal: w.max - Vec2::new(1.0, 1.0),
        shortest_path_m: 1e6,
    }];
    let w = Arc::new(w);
    let mut rates = Vec::new();
    for rep in 0..repeats {
        let mut env = Env::new(w.clone(), cfg.clone())?;
        env.set_coverage_enabled(false);
        env.reset(0, rep as u64)?;
        let t0 = Instant::now();
        for k in 0..steps {
            // Wander: curves in both directions; contacts stop the robot, as in use.
            let wz = if (k / 50) % 2 == 0 { 0.6 } else { -0.6 };
            let out = env.step(Twist::new(0.8, wz));
            if out.terminated || out.truncated {
                env.reset(0, rep as u64)?;
            }
        }
        rates.push(steps as f64 / t0.elapsed().as_secs_f64());
    }
    Ok(median(rates))
}

fn rays_per_s(world: &World, cfg: &SimConfig, scans: usize, repeats: usize) -> f64 {
    median(toponav_sim::bench::rays_per_s(world, &cfg.lidar, scans, repeats).rates)
}

/// Runs the command.
pub fn run(a: BenchArgs) -> Result<()> {
    if let Some(g) = a.only.iter().find(|g| !GROUPS.contains(&g.as_str())) {
        return Err(crate::exit::bad(format!(
            "--only: unknown group `{g}`; groups: {}",
            GROUPS.join(", ")
        )));
    }
    let want = |g: &str| a.only.is_empty() || a.only.iter().any(|x| x == g);
    let cfg = SimConfig::default();
    let mut figs = Vec::new();
    if want("sim") {
        figs.extend(sim_figures(a.quick, &cfg)?);
    }
    if want("lidar") {
        figs.extend(lidar_figures(a.quick, &cfg));
    }
    if want("coverage") {
        figs.push(coverage_figure(a.quick, &cfg));
    }
    if want("map") {
        eprintln!("bench: topological map update and planning...");
        for n in [1_000usize, 100_000] {
            figs.extend(map_figures(a.quick, n));
        }
    }
    if want("learn") {
        eprintln!("bench: reference Q-network updates...");
        let ups = toponav_learn::rl::bench::reference_update_rate(if a.quick { 20 } else { 300 });
        figs.push(Fig {
            name: "learn.updates_per_s.reference_mlp".into(),
            value: ups,
            unit: "updates/s",
            note: "MLP 64-256-256-7, batch 128, Adam, Huber, target forward; one thread".into(),
        });
    }
    if want("decision") {
        eprintln!("bench: one TopoNav decision with a 1000- and a 100000-node prior map...");
        for (name, value, unit, note) in super::bench_decision::figures(a.quick)? {
            figs.push(Fig {
                name,
                value,
                unit,
                note,
            });
        }
    }
    if want("detector") {
        eprintln!("bench: landmark detector...");
        figs.extend(detector_figures(a.quick)?);
    }
    write_figures(&a, figs)
}

/// Steps and repeats of a simulator measurement.
fn sim_budget(quick: bool) -> (usize, usize) {
    if quick {
        (3_000, 3)
    } else {
        (30_000, 5)
    }
}

/// Simulator steps per second: the reference world and 200 m worlds with
/// 50 and 5000 obstacles.
fn sim_figures(quick: bool, cfg: &SimConfig) -> Result<Vec<Fig>> {
    let (steps, repeats) = sim_budget(quick);
    let mut figs = Vec::new();
    eprintln!("bench: simulator reference world (40 m, 200 obstacles, 360-beam 30 m LiDAR)...");
    let v = steps_per_s(random_circles(40.0, 200, 1), cfg, steps, repeats)?;
    figs.push(Fig {
        name: "sim.steps_per_s.reference".into(),
        value: v,
        unit: "steps/s",
        note: "40 m x 40 m, 200 circles, 360 beams, 30 m, one core".into(),
    });
    for n in [50usize, 5000] {
        eprintln!("bench: simulator 200 m world with {n} obstacles...");
        let v = steps_per_s(random_circles(200.0, n, 2), cfg, steps, repeats)?;
        figs.push(Fig {
            name: format!("sim.steps_per_s.obstacles_{n}"),
            value: v,
            unit: "steps/s",
            note: "200 m x 200 m, 360 beams, 30 m, one core".into(),
        });
    }
    Ok(figs)
}

/// LiDAR rays per second in 200 m worlds with 5000 and 20000 obstacles.
fn lidar_figures(quick: bool, cfg: &SimConfig) -> Vec<Fig> {
    let (_, repeats) = sim_budget(quick);
    let scans = if quick { 2_000 } else { 20_000 };
    eprintln!("bench: LiDAR rays in a 200 m world with 5000 obstacles...");
    [(5_000usize, 2u64), (20_000, 3)]
        .into_iter()
        .map(|(n, seed)| {
            let w = random_circles(200.0, n, seed);
            Fig {
                name: format!("lidar.rays_per_s.obstacles_{n}"),
                value: rays_per_s(&w, cfg, scans, repeats),
                unit: "rays/s",
                note: format!("200 m x 200 m, {n} circles, 30 m range, one core"),
            }
        })
        .collect()
}

/// One coverage update in the reference world, microseconds.
fn coverage_figure(quick: bool, cfg: &SimConfig) -> Fig {
    eprintln!("bench: coverage update...");
    let wref = random_circles(40.0, 200, 1);
    let mask = FreeMask::new(&wref, cfg.coverage.resolution);
    let start = free_start(&wref, 0.3, 0.3);
    let mut cov = Coverage::new(&mask, &cfg.coverage, start.position());
    let n = if quick { 200 } else { 2000 };
    let t0 = Instant::now();
    for i in 0..n {
        cov.observe(
            &wref,
            &mask,
            Pose2::new(start.x + (i % 7) as f64 * 0.1, start.y, 0.0),
        );
    }
    Fig {
        name: "coverage.update_us.reference".into(),
        value: t0.elapsed().as_secs_f64() / n as f64 * 1e6,
        unit: "us",
        note: "360 rays, 10 m range, 0.25 m grid".into(),
    }
}

/// Map update (IsNewNode) and A* planning times on an `n`-node map.
fn map_figures(quick: bool, n: usize) -> Vec<Fig> {
    let mut map = toponav_map::bench_graph(n, 7);
    let side = (n as f64).sqrt().ceil() * 2.0;
    let mut rng = toponav_map::SplitMix64::new(11);
    let reps = if quick { 2_000 } else { 20_000 };
    // One update = one detection through IsNewNode (merge or new node).
    let dets: Vec<(Vec2, Vec<f32>)> = (0..reps)
        .map(|_| {
            (
                Vec2::new(rng.next_f64() * side, rng.next_f64() * side),
                rng.feature(64),
            )
        })
        .collect();
    let t0 = Instant::now();
    for (k, (p, f)) in dets.iter().enumerate() {
        // New nodes are removed again, so the map keeps its size (the
        // removal is part of the measured time, a slight overestimate).
        if let Ok(toponav_map::Observation::New(id)) = map.observe_landmark(*p, f, k as f64, None) {
            let _ = map.remove_node(id);
        }
    }
    let update = Fig {
        name: format!("map.update_us.nodes_{n}"),
        value: t0.elapsed().as_secs_f64() / reps as f64 * 1e6,
        unit: "us",
        note: "observe_landmark (IsNewNode + merge/add) on a grid-like map".into(),
    };
    let plans = if quick { 20 } else { 200 };
    let mut times = Vec::new();
    for _ in 0..plans {
        let (s, g) = (rng.below(n as u64) as u32, rng.below(n as u64) as u32);
        let t0 = Instant::now();
        let _ = map.shortest_path(s, g);
        times.push(t0.elapsed().as_secs_f64() * 1e3);
    }
    let plan = Fig {
        name: format!("map.plan_ms.nodes_{n}"),
        value: median(times),
        unit: "ms",
        note: "A* between random nodes, median".into(),
    };
    vec![update, plan]
}

/// Prints the figures, adds the step-cost ratio and writes `bench.json`.
fn write_figures(a: &BenchArgs, mut figs: Vec<Fig>) -> Result<()> {
    let at = |name: &str| {
        figs.iter()
            .find(|f| f.name == name)
            .map_or(f64::NAN, |f| f.value)
    };
    let ratio = at("sim.steps_per_s.obstacles_50") / at("sim.steps_per_s.obstacles_5000");
    if ratio.is_finite() {
        figs.push(Fig {
            name: "sim.step_cost_ratio.obstacles_5000_vs_50".into(),
            value: ratio,
            unit: "x",
            note: "target <= 2 (spatial index)".into(),
        });
    }
    for f in &figs {
        println!("{:<45} {:>14.1} {:<8} {}", f.name, f.value, f.unit, f.note);
    }
    let out = json!({
        "schema": 1,
        "machine": machine(),
        "commit": commit(),
        "quick": a.quick,
        "only": a.only,
        "figures": figs.iter().map(|f| json!({"name": f.name, "value": f.value, "unit": f.unit, "note": f.note})).collect::<Vec<_>>(),
    });
    write_json(&a.out.join("bench.json"), &out)?;
    println!("wrote {}", a.out.join("bench.json").display());
    Ok(())
}

/// Detector speed on one core: one 128x64 image through the default model
/// (CBAM on the final feature map; without CBAM; CBAM in every block), a batch of 16 images
/// (per image), and one training step on one image (forward + backward).
fn detector_figures(quick: bool) -> Result<Vec<Fig>> {
    use toponav_learn::detector::{CbamPlacement, DetectorConfig, DetectorModel, GtBox, Sampling};
    let reps = if quick { 20 } else { 300 };
    let rgb: Vec<u8> = (0..128 * 64 * 3).map(|i| (i * 37 % 251) as u8).collect();
    let mut figs = Vec::new();
    for (cbam, suffix) in [
        (CbamPlacement::Final, ""),
        (CbamPlacement::None, "_no_attention"),
        (CbamPlacement::EveryBlock, "_cbam_every_block"),
    ] {
        let cfg = DetectorConfig {
            cbam,
            ..Default::default()
        };
        let m = DetectorModel::new(&cfg)?;
        let x = m.input(&rgb)?;
        // As the control loop runs it: one cache of buffers, reused.
        let mut cache = Default::default();
        let _ = m.detect_in(&x, &mut cache);
        let mut times = Vec::with_capacity(reps);
        for _ in 0..reps {
            let t0 = Instant::now();
            std::hint::black_box(m.detect_in(&x, &mut cache));
            times.push(t0.elapsed().as_secs_f64() * 1e3);
        }
        figs.push(Fig {
            name: format!("detector.forward_ms.single{suffix}"),
            value: median(times),
            unit: "ms",
            note: format!(
                "one 128x64 image, {} windows ({} distinct sets of bins), {:.1} M multiply-adds, median (target <= 5 ms)",
                m.windows.len(),
                m.plan().distinct_sets(),
                m.forward_macs() as f64 / 1e6
            ),
        });
        if suffix.is_empty() {
            let batch: Vec<_> = (0..16).map(|_| x.clone()).collect();
            let t0 = Instant::now();
            let n = reps.div_ceil(16).max(2);
            for _ in 0..n {
                for xi in &batch {
                    std::hint::black_box(m.detect_in(xi, &mut cache));
                }
            }
            figs.push(Fig {
                name: "detector.forward_ms.batch16_per_image".into(),
                value: t0.elapsed().as_secs_f64() * 1e3 / (n * 16) as f64,
                unit: "ms",
                note: "batch of 16 images, one core, per image".into(),
            });
            let gt = vec![GtBox {
                bbox: [40.0, 2.0, 52.0, 38.0],
                class: "tree".into(),
                instance_id: None,
                ignore: false,
            }];
            let mut g = m.store.zeros();
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
            let mut times = Vec::new();
            for _ in 0..reps.min(100) {
                let t0 = Instant::now();
                m.loss_grad(
                    &m.store.data,
                    &x,
                    &gt,
                    &Sampling::default(),
                    &mut rng,
                    &mut g,
                );
                times.push(t0.elapsed().as_secs_f64() * 1e3);
            }
            figs.push(Fig {
                name: "detector.train_step_ms.per_image".into(),
                value: median(times),
                unit: "ms",
                note: "forward + backward of one image, 64 sampled windows, one core".into(),
            });
        }
    }
    Ok(figs)
}
