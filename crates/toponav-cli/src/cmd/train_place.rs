//! `toponav train-place`: trains the learned place descriptor of the
//! `placenav` baseline (PlaceNav's place-recognition network, here a small
//! CNN with a triplet loss) on camera frames of teach tours of training
//! worlds, picks the epoch with the best recall@1 on tours of validation
//! worlds, and writes `place_descriptor.safetensors`,
//! `place_descriptor.json` (how it was made), `log.csv` and `curve.png`
//! into `--out`.

use super::common::{commit, load_config, tours_then_epochs_bar};
use crate::exit::bad;
use anyhow::{Context, Result};
use clap::Args;
use serde_json::json;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Instant;
use toponav_eval::io::{write_atomic, write_json};
use toponav_eval::place::{train_place_model, PlaceRun};
use toponav_eval::viz::plot::{LineChart, Series};
use toponav_learn::place::PlaceEpochLog;

/// Arguments of `toponav train-place`.
#[derive(Args, Debug)]
#[command(after_help = "Writes OUT/place_descriptor.safetensors (the network), \
place_descriptor.json (how it was made: command, commit, model, data, best epoch, \
held-out recall@1), log.csv and curve.png (loss and held-out recall@1 per epoch). \
The defaults (2 teach tours of 300 s in each of 15 training worlds per scenario, \
2 in each of 4 validation worlds, 15 epochs of 20 000 triplets) take about 10 minutes \
on 2 cores. To use the result, copy the four files into assets/place/ or set \
[experience] place_weights to OUT/place_descriptor.safetensors; \
`[experience] place_descriptor = \"features\"` goes back to the LiDAR ring key and \
detector features. Evaluation seeds (2000000 and up) are refused.")]
pub struct TrainPlaceArgs {
    /// Output folder (the shipped model lives in assets/place).
    #[arg(long)]
    out: PathBuf,
    /// First training world seed (training range, 0..1000000).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Training worlds per scenario.
    #[arg(long, default_value_t = 15)]
    worlds: u64,
    /// Teach tours per training world (different waypoints), 2..=8.
    #[arg(long, default_value_t = 2)]
    tours_per_world: u64,
    /// First held-out world seed (validation range, 1000000..2000000).
    #[arg(long, default_value_t = 1_000_000)]
    val_seed: u64,
    /// Held-out worlds per scenario (two tours each; they pick the epoch).
    #[arg(long, default_value_t = 4)]
    val_worlds: u64,
    /// Passes (of --triplets triplets each).
    #[arg(long, default_value_t = 15)]
    epochs: usize,
    /// Triplets per epoch.
    #[arg(long, default_value_t = 20_000)]
    triplets: usize,
    /// Configuration (TOML; its [teach], [sim] and [perception] sections
    /// shape the tours).
    #[arg(long)]
    config: Option<PathBuf>,
}

fn curve(out: &std::path::Path, log: &[PlaceEpochLog]) -> Result<()> {
    let mut c = LineChart::new(
        "Place descriptor: held-out recall@1 and training loss",
        "epoch",
        "recall@1 / loss",
    );
    let pts =
        |f: &dyn Fn(&PlaceEpochLog) -> f64| log.iter().map(|e| (e.epoch as f64, f(e))).collect();
    c.series = vec![
        Series::new("held-out recall@1", pts(&|e| e.val_recall_at_1)),
        Series::new("training triplet loss", pts(&|e| e.train_loss)),
    ];
    c.to_png(&out.join("curve.png"))?;
    Ok(())
}

fn run_of(a: &TrainPlaceArgs) -> PlaceRun {
    let d = PlaceRun::default();
    PlaceRun {
        seed: a.seed,
        worlds: a.worlds,
        val_seed: a.val_seed,
        val_worlds: a.val_worlds,
        tours_per_world: a.tours_per_world,
        train: toponav_learn::place::PlaceTrainConfig {
            epochs: a.epochs,
            triplets_per_epoch: a.triplets,
            seed: a.seed,
            ..d.train.clone()
        },
        ..d
    }
}

/// Runs the command.
pub fn run(a: TrainPlaceArgs) -> Result<()> {
    let cfg = load_config(a.config.as_deref(), None)?;
    let run = run_of(&a);
    run.validate().map_err(|e| bad(e.to_string()))?;
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let tours = 3 * (a.worlds * a.tours_per_world + 2 * a.val_worlds);
    let bar = tours_then_epochs_bar(tours + a.epochs as u64);
    let t0 = Instant::now();
    let tick = || bar.inc(1);
    let outcome = train_place_model(&cfg, &run, &tick, |e| {
        bar.set_message(format!(
            "epoch {}: loss {:.4}, held-out recall@1 {:.3}",
            e.epoch, e.train_loss, e.val_recall_at_1
        ));
        bar.inc(1);
    })?;
    bar.finish_and_clear();
    let wall_s = t0.elapsed().as_secs_f64();
    let weights = a.out.join("place_descriptor.safetensors");
    let mut meta = BTreeMap::new();
    meta.insert("commit".into(), commit());
    outcome.net.save(&weights, &meta)?;
    let mut csv = String::from("epoch,train_loss,active_fraction,val_recall_at_1\n");
    for e in &outcome.log {
        csv += &format!(
            "{},{:.6},{:.4},{:.4}\n",
            e.epoch, e.train_loss, e.active_fraction, e.val_recall_at_1
        );
    }
    write_atomic(&a.out.join("log.csv"), csv.as_bytes())?;
    curve(&a.out, &outcome.log)?;
    let best = outcome.best_epoch;
    let recall = outcome
        .log
        .iter()
        .find(|e| e.epoch == best)
        .map_or(f64::NAN, |e| e.val_recall_at_1);
    let args: Vec<String> = std::env::args().collect();
    write_json(
        &a.out.join("place_descriptor.json"),
        &json!({
            "command": args.join(" "),
            "commit": commit(),
            "model": outcome.net.cfg,
            "training": {
                "world_seeds": format!("{}..{} per scenario (training)", a.seed, a.seed + a.worlds),
                "tours_per_world": a.tours_per_world,
                "held_out_world_seeds": format!(
                    "{}..{} per scenario (validation, 2 tours each)", a.val_seed, a.val_seed + a.val_worlds
                ),
                "tours": outcome.tours.0,
                "held_out_tours": outcome.tours.1,
                "frames": outcome.train_samples,
                "held_out_frames": outcome.val_samples,
                "optimiser": run.train,
                "best_epoch": best,
                "held_out_recall_at_1": recall,
                "wall_s": wall_s,
            },
        }),
    )?;
    println!(
        "{}: {} tours, {} frames; best epoch {best}: held-out recall@1 {:.3} ({:.0} s)",
        weights.display(),
        outcome.tours.0,
        outcome.train_samples,
        recall,
        wall_s
    );
    Ok(())
}
