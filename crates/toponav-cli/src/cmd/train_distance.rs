//! `toponav train-distance`: trains the temporal-distance network of the
//! `ving` and `ltvn` baselines on teach tours of training worlds, picks the
//! epoch with the lowest error on tours of validation worlds, and writes
//! `temporal_distance.safetensors`, `temporal_distance.json` (how it was
//! made), `log.csv` and `curve.png` into `--out`.

use super::common::{commit, load_config, tours_then_epochs_bar};
use crate::exit::bad;
use anyhow::{Context, Result};
use clap::Args;
use serde_json::json;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Instant;
use toponav_eval::distance::{train_model, DistanceRun};
use toponav_eval::io::{write_atomic, write_json};
use toponav_eval::viz::plot::{LineChart, Series};

/// Arguments of `toponav train-distance`.
#[derive(Args, Debug)]
#[command(
    after_help = "Writes OUT/temporal_distance.safetensors (the network), \
temporal_distance.json (how it was made: command, commit, model, data, best epoch, \
held-out errors), log.csv and curve.png (held-out error per epoch). The defaults \
(75 teach tours of 300 s with the CNN detector, 360 000 pairs, 20 epochs) take \
about 5 minutes on 2 cores. To use the result, copy the four files into \
assets/distance/ or set [experience] distance_weights to OUT/temporal_distance.safetensors; \
`[experience] distance_model = \"ridge\"` goes back to the per-tour ridge head. \
Evaluation seeds (2000000 and up) are refused."
)]
pub struct TrainDistanceArgs {
    /// Output folder (the shipped model lives in assets/distance).
    #[arg(long)]
    out: PathBuf,
    /// First training world seed (training range, 0..1000000).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Training worlds per scenario (one teach tour each).
    #[arg(long, default_value_t = 20)]
    worlds: u64,
    /// First held-out world seed (validation range, 1000000..2000000).
    #[arg(long, default_value_t = 1_000_000)]
    val_seed: u64,
    /// Held-out worlds per scenario (they pick the epoch).
    #[arg(long, default_value_t = 5)]
    val_worlds: u64,
    /// Passes over the training pairs.
    #[arg(long, default_value_t = 20)]
    epochs: usize,
    /// Configuration (TOML; its [experience], [teach], [sim] and
    /// [perception] sections shape the tours and the targets).
    #[arg(long)]
    config: Option<PathBuf>,
}

fn curve(out: &std::path::Path, log: &[toponav_learn::distance::EpochLog]) -> Result<()> {
    let mut c = LineChart::new(
        "Temporal-distance network: held-out error",
        "epoch",
        "RMSE (s)",
    );
    let pts = |f: &dyn Fn(&toponav_learn::distance::EpochLog) -> f64| {
        log.iter().map(|e| (e.epoch as f64, f(e))).collect()
    };
    c.series = vec![
        Series::new("with relative pose", pts(&|e| e.val_rmse_pose_s)),
        Series::new("appearance only", pts(&|e| e.val_rmse_appearance_s)),
    ];
    c.to_png(&out.join("curve.png"))?;
    Ok(())
}

/// Runs the command.
pub fn run(a: TrainDistanceArgs) -> Result<()> {
    let cfg = load_config(a.config.as_deref(), None)?;
    let run = DistanceRun {
        seed: a.seed,
        worlds: a.worlds,
        val_seed: a.val_seed,
        val_worlds: a.val_worlds,
        train: toponav_learn::distance::DistanceTrainConfig {
            epochs: a.epochs,
            seed: a.seed,
            ..Default::default()
        },
        ..DistanceRun::default()
    };
    run.validate().map_err(|e| bad(e.to_string()))?;
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let tours = 3 * (a.worlds + a.val_worlds);
    let bar = tours_then_epochs_bar(tours + a.epochs as u64);
    let t0 = Instant::now();
    let tick = || bar.inc(1);
    let outcome = train_model(&cfg, &run, &tick, |e| {
        bar.set_message(format!(
            "epoch {}: held-out RMSE {:.2} s (pose) / {:.2} s (appearance)",
            e.epoch, e.val_rmse_pose_s, e.val_rmse_appearance_s
        ));
        bar.inc(1);
    })?;
    bar.finish_and_clear();
    let wall_s = t0.elapsed().as_secs_f64();
    let weights = a.out.join("temporal_distance.safetensors");
    let mut meta = BTreeMap::new();
    meta.insert("commit".into(), commit());
    outcome.net.save(&weights, &meta)?;
    let mut csv = String::from("epoch,train_mse,val_rmse_pose_s,val_rmse_appearance_s\n");
    for e in &outcome.log {
        csv += &format!(
            "{},{:.6},{:.4},{:.4}\n",
            e.epoch, e.train_mse, e.val_rmse_pose_s, e.val_rmse_appearance_s
        );
    }
    write_atomic(&a.out.join("log.csv"), csv.as_bytes())?;
    curve(&a.out, &outcome.log)?;
    let best = outcome.best_epoch;
    let args: Vec<String> = std::env::args().collect();
    write_json(
        &a.out.join("temporal_distance.json"),
        &json!({
            "command": args.join(" "),
            "commit": commit(),
            "model": outcome.net.cfg,
            "parameters": outcome.net.store.len(),
            "training": {
                "world_seeds": format!("{}..{} per scenario (training)", a.seed, a.seed + a.worlds),
                "held_out_world_seeds": format!(
                    "{}..{} per scenario (validation)", a.val_seed, a.val_seed + a.val_worlds
                ),
                "tours": outcome.tours.0,
                "held_out_tours": outcome.tours.1,
                "pairs": outcome.train_pairs,
                "held_out_pairs": outcome.val_pairs,
                "max_pairs_per_tour": run.max_pairs_per_tour,
                "optimiser": run.train,
                "best_epoch": best,
                "wall_s": wall_s,
            },
        }),
    )?;
    println!(
        "{}: {} tours, {} pairs; best epoch {best}: held-out RMSE {:.2} s with poses, {:.2} s from appearance ({:.0} s)",
        weights.display(),
        outcome.tours.0,
        outcome.train_pairs,
        outcome.net.cfg.rmse_pose_s,
        outcome.net.cfg.rmse_appearance_s,
        wall_s
    );
    Ok(())
}
