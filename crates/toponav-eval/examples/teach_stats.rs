//! Prints the teach traversal of a few worlds of each scenario: duration,
//! length, keyframes. `cargo run --release -p toponav-eval --example
//! teach_stats -- SEED WORLDS` (default: training seed 100, 3 worlds).

use std::sync::Arc;
use toponav_eval::methods::detector_for;
use toponav_eval::teach::teach_traversal;
use toponav_eval::TopoNavConfig;
use toponav_sim::coverage::FreeMask;
use toponav_sim::Scenario;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let seed: u64 = args.get(1).map_or(Ok(100), |s| s.parse())?;
    let worlds: u64 = args.get(2).map_or(Ok(3), |s| s.parse())?;
    let cfg = TopoNavConfig::default();
    for sc in [Scenario::Open, Scenario::Features, Scenario::Terrain] {
        for w in 0..worlds {
            let world = Arc::new(sc.generate(seed + w, &cfg.sim)?);
            let mask = Arc::new(FreeMask::new(&world, cfg.sim.coverage.resolution));
            let e = teach_traversal(
                &world,
                &mask,
                &cfg,
                seed + w,
                detector_for("placenav"),
                &toponav_eval::Models::new(),
            )?;
            let ecfg = &cfg.experience;
            let places = toponav_nav::experience::places_from(&e, ecfg.node_spacing_m);
            let head = toponav_nav::experience::fit_head(&places, ecfg, cfg.sim.robot.limits.v_max);
            let adj: Vec<f64> = places
                .windows(2)
                .map(|w| toponav_nav::experience::edge_time(&head, &w[0], &w[1]))
                .collect();
            let mean_adj = adj.iter().sum::<f64>() / adj.len().max(1) as f64;
            let real: Vec<f64> = places
                .windows(2)
                .map(|w| w[1].time_s - w[0].time_s)
                .collect();
            let mean_real = real.iter().sum::<f64>() / real.len().max(1) as f64;
            println!(
                "  {} places, head {} pairs rmse {:.2} s; consecutive places: predicted {:.2} s, driven {:.2} s",
                places.len(), head.pairs, head.rmse_s, mean_adj, mean_real
            );
            println!(
                "{:<9} seed {:>8}: {:>6.1} s, {:>6.1} m, {:>4} keyframes",
                sc.name(),
                seed + w,
                e.duration_s,
                e.length_m,
                e.keyframes.len()
            );
        }
    }
    Ok(())
}
