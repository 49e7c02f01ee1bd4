//! Pieces shared by the subcommands: config loading, world selection,
//! output folders, run metadata.

use crate::exit::bad;
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use toponav_core::{Pose2, SeedRange, Vec2};
use toponav_eval::{ScenarioSource, TopoNavConfig};
use toponav_sim::scenario::{load_map_world, load_world_file};
use toponav_sim::Scenario;

/// `eval`'s default first world seed: the first evaluation seed.
pub const EVAL_DEFAULT_SEED: u64 = 2_000_000;

/// `run`'s default world seed: the first validation seed (one episode is
/// for looking and debugging, which evaluation worlds are not for).
pub const RUN_DEFAULT_SEED: u64 = 1_000_000;

/// Loads `--config` (or defaults) and applies `--size`.
pub fn load_config(path: Option<&Path>, size: Option<f64>) -> Result<TopoNavConfig> {
    let mut cfg = match path {
        Some(p) => TopoNavConfig::load(p)?,
        None => TopoNavConfig::default(),
    };
    if let Some(s) = size {
        if !(s.is_finite() && (5.0..=1000.0).contains(&s)) {
            return Err(bad(format!(
                "--size: must be between 5 and 1000 metres, got {s}"
            )));
        }
        cfg.sim.scenario.size = s;
    }
    cfg.validate()?;
    Ok(cfg)
}

/// Parses `X,Y` or `X,Y,THETA` (metres, radians).
pub fn parse_point(flag: &str, s: &str) -> Result<Pose2> {
    let v: Vec<f64> = s
        .split(',')
        .map(|t| t.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| {
            bad(format!(
                "{flag}: expected X,Y or X,Y,THETA in metres/radians, got `{s}`"
            ))
        })?;
    if !(v.len() == 2 || v.len() == 3) || v.iter().any(|x| !x.is_finite()) {
        return Err(bad(format!(
            "{flag}: expected 2 or 3 finite numbers, got `{s}`"
        )));
    }
    Ok(Pose2::new(v[0], v[1], v.get(2).copied().unwrap_or(0.0)))
}

/// Resolves `--map`/`--world`/`--scenario` into scenario sources.
pub fn sources(
    scenarios: &[String],
    map: Option<&Path>,
    world: Option<&Path>,
    start: Option<&str>,
    goal: Option<&str>,
    cfg: &TopoNavConfig,
    seed: u64,
) -> Result<Vec<ScenarioSource>> {
    if map.is_some() && world.is_some() {
        return Err(bad("--map and --world cannot be combined"));
    }
    if start.is_some() != goal.is_some() {
        return Err(bad("--start and --goal go together"));
    }
    if (start.is_some()) && map.is_none() {
        return Err(bad(
            "--start/--goal need --map (a world file lists its own pairs)",
        ));
    }
    if let Some(m) = map {
        let pairs = match (start, goal) {
            (Some(s), Some(g)) => vec![(
                parse_point("--start", s)?,
                parse_point("--goal", g)?.position(),
            )],
            _ => vec![],
        };
        // The library ignores keys map_server does not read (as map_server
        // does); the binary refuses them, so a misspelt key is not a silent default.
        toponav_rosmap::MapYaml::load(m)?.deny_unknown_keys(m)?;
        let w = load_map_world(m, &cfg.sim, seed, &pairs)
            .with_context(|| format!("loading map {}", m.display()))?;
        return Ok(vec![ScenarioSource::Fixed {
            label: format!("map:{}", w.name),
            world: Arc::new(w),
            seed,
        }]);
    }
    if let Some(f) = world {
        let w = load_world_file(f, &cfg.sim, seed)?;
        return Ok(vec![ScenarioSource::Fixed {
            label: format!("world:{}", w.name),
            world: Arc::new(w),
            seed,
        }]);
    }
    scenarios
        .iter()
        .map(|s| {
            Scenario::parse(s.trim())
                .map(ScenarioSource::Builtin)
                .ok_or_else(|| {
                    bad(format!(
                        "--scenario: unknown scenario `{s}`; expected open, features or terrain"
                    ))
                })
        })
        .collect()
}

/// Notes, for `run`, a seed from the evaluation range (reported numbers
/// only; debugging belongs on validation seeds) or from no range.
pub fn note_run_seed(seed: u64) {
    match SeedRange::of(seed) {
        Some(SeedRange::Evaluation) => eprintln!("note: seed {seed} is an evaluation seed (reported numbers only); debug and tune on validation seeds (1000000..1999999) (run)"),
        Some(_) => {}
        None => eprintln!("note: seed {seed} lies outside the documented seed ranges (run)"),
    }
}

/// Warns when a seed lies outside the evaluation range for reported numbers.
pub fn warn_seed(seed: u64, what: &str) {
    match SeedRange::of(seed) {
        Some(SeedRange::Evaluation) => {}
        Some(r) => eprintln!("note: seed {seed} is a {} seed; reported numbers use evaluation seeds (2000000..2999999) ({what})", r.name()),
        None => eprintln!("note: seed {seed} lies outside the documented seed ranges ({what})"),
    }
}

/// `runs/<name>` unless `--out` was given.
pub fn out_dir(out: Option<PathBuf>, name: &str) -> PathBuf {
    out.unwrap_or_else(|| PathBuf::from("runs").join(name))
}

/// Creates the output folder `dir` and proves it writable (a probe file
/// written and removed) before any work starts: a folder that cannot be
/// written is bad input (exit 2, naming it), found before minutes of
/// simulation rather than after.
pub fn prepare_out_dir(dir: &Path) -> Result<()> {
    let fail = |e: std::io::Error| {
        bad(format!(
            "{}: cannot write the output folder here: {e}",
            dir.display()
        ))
    };
    std::fs::create_dir_all(dir).map_err(fail)?;
    let probe = dir.join(".toponav-write-probe");
    std::fs::write(&probe, b"").map_err(fail)?;
    std::fs::remove_file(&probe).map_err(fail)?;
    Ok(())
}

/// A short description of this machine.
pub fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let cores = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    format!(
        "{cpu}, {cores} cores, {} {}",
        std::env::consts::OS,
        std::env::consts::ARCH
    )
}

/// The git commit of the working directory, if any.
pub fn commit() -> String {
    // The working folder's repository, else the one this binary was built from.
    let at = |dir: Option<&str>| {
        let mut c = std::process::Command::new("git");
        if let Some(d) = dir {
            c.args(["-C", d]);
        }
        c.args(["rev-parse", "--short=12", "HEAD"])
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    at(None)
        .or_else(|| at(Some(env!("CARGO_MANIFEST_DIR"))))
        .unwrap_or_else(|| "unknown".into())
}

/// The goal in the world frame as a point.
pub fn pt(v: Vec2) -> [f64; 2] {
    [v.x, v.y]
}

/// Writes the resolved config as TOML.
pub fn write_config(dir: &Path, cfg: &TopoNavConfig) -> Result<()> {
    let text = toml::to_string_pretty(cfg).context("serialising the config")?;
    toponav_eval::io::write_atomic(&dir.join("config.toml"), text.as_bytes())?;
    Ok(())
}

/// `--benchmark NAME` checked: `barn` is the one there is.
pub fn check_benchmark(name: &str) -> Result<()> {
    if name == "barn" {
        Ok(())
    } else {
        Err(bad(format!(
            "--benchmark: unknown benchmark `{name}`; the one available is `barn`"
        )))
    }
}

/// A progress bar of `len` steps (tours, then epochs) for the commands
/// that train an offline model (`train-distance`, `train-place`), starting
/// with the message "teach tours".
pub fn tours_then_epochs_bar(len: u64) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(len);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} {msg}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar.set_message("teach tours");
    bar
}
