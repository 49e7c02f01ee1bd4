//! `toponav`: run, evaluate and benchmark TopoNav and its baselines.
//!
//! Exit status: 0 ok, 2 bad input (the message names the file and field),
//! 1 internal error.

mod cmd;
mod exit;
mod record;

use clap::{Parser, Subcommand};

/// TopoNav: topological navigation with hierarchical RL in sparse-reward
/// environments (Hossain et al.), reimplemented in Rust with its baselines,
/// a seeded simulator of the paper's three scenarios, and an honest
/// evaluation harness.
#[derive(Parser)]
#[command(name = "toponav", version, about, long_about = None, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run one episode and write episode.json, topomap.json, episode.png.
    Run(cmd::run::RunArgs),
    /// Evaluate methods on scenarios; write results.json, episodes.csv, REPORT.md.
    Eval(cmd::eval::EvalArgs),
    /// Inspect ROS map_server maps.
    Map {
        #[command(subcommand)]
        command: cmd::map::MapCommand,
    },
    /// Measure whole-program speed figures; write bench.json.
    Bench(cmd::bench::BenchArgs),
    /// Render camera images with landmark boxes; write images/, labels.json, dataset.json.
    Dataset(cmd::dataset::DatasetArgs),
    /// Train a learned method (the h-DQN) on training seeds; write weights/, train_log.csv, curve.png, checkpoint/.
    Train(cmd::train::TrainArgs),
    /// Train the CNN + CBAM landmark detector (or fine-tune it on COCO-labelled images).
    TrainDetector(cmd::train_detector::TrainDetectorArgs),
    /// Train the temporal-distance network of `ving` and `ltvn` on teach tours of training worlds.
    TrainDistance(cmd::train_distance::TrainDistanceArgs),
    /// Train the place-recognition network of `placenav` on camera frames of teach tours of training worlds.
    TrainPlace(cmd::train_place::TrainPlaceArgs),
    /// Score trained detectors on labelled images: AP@0.5, re-identification; write detector_eval.json, pr.png.
    EvalDetector(cmd::eval_detector::EvalDetectorArgs),
    /// Check output folders against the output contract (ARCHITECTURE.md, Contracts): keys, types, ranges, names.
    Check(cmd::check::CheckArgs),
}

/// Restores the default action of SIGPIPE, which Rust's runtime ignores:
/// `toponav run ... | head -1` then ends quietly when `head` closes the
/// pipe, as Unix tools do, instead of panicking in `println!`.
fn default_sigpipe() {
    #[cfg(unix)]
    // SAFETY: `signal` with a valid signal number and `SIG_DFL`, before
    // any thread is started.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

fn main() {
    default_sigpipe();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run(a) => cmd::run::run(a),
        Command::Eval(a) => cmd::eval::run(a),
        Command::Map { command } => cmd::map::run(command),
        Command::Bench(a) => cmd::bench::run(a),
        Command::Dataset(a) => cmd::dataset::run(a),
        Command::Train(a) => cmd::train::run(a),
        Command::TrainDetector(a) => cmd::train_detector::run(a),
        Command::TrainDistance(a) => cmd::train_distance::run(a),
        Command::TrainPlace(a) => cmd::train_place::run(a),
        Command::EvalDetector(a) => cmd::eval_detector::run(a),
        Command::Check(a) => cmd::check::run(a),
    };
    if let Err(e) = result {
        let code = exit::code_for(&e);
        eprintln!("error: {}", exit::message(&e));
        std::process::exit(code);
    }
}
