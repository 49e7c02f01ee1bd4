//! `toponav dataset`: camera images with landmark boxes, for the detector.
//!
//! Images come from random free poses in generated worlds: the `train` split
//! uses training seeds (`S ..`, within 0..999999), the `validation` split
//! validation seeds (`1000000 + S ..`, for model selection), the `heldout`
//! split evaluation seeds (`2000000 + S ..`, reported only). Writes `images/NNNNNN.png`,
//! `labels.json` and `dataset.json` (both schema 1).

use super::common::{commit, load_config};
use crate::exit::bad;
use anyhow::{Context, Result};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use toponav_core::{Pose2, SeedRange, Vec2};
use toponav_eval::io::{write_atomic, write_json};
use toponav_sim::sensors::{Camera, CameraConfig, Image};
use toponav_sim::world::World;
use toponav_sim::Scenario;

/// Arguments of `toponav dataset`.
#[derive(Args, Debug)]
pub struct DatasetArgs {
    /// Number of images.
    #[arg(long)]
    n: usize,
    /// First world seed, offset into the split's seed range.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    /// Comma-separated scenarios (open, features, terrain), cycled per world.
    #[arg(long, default_value = "open,features,terrain")]
    scenario: String,
    /// `train` (training seeds), `validation` (validation seeds) or
    /// `heldout` (evaluation seeds).
    #[arg(long, default_value = "train")]
    split: String,
    /// Images per generated world.
    #[arg(long, default_value_t = 10)]
    per_world: usize,
    /// Arena edge in metres.
    #[arg(long)]
    size: Option<f64>,
    /// Configuration file (TOML) for the simulator; unknown keys are rejected.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Camera configuration (TOML, `CameraConfig` fields); unknown keys are rejected.
    #[arg(long)]
    camera: Option<PathBuf>,
}

fn load_camera(path: Option<&Path>) -> Result<CameraConfig> {
    let cfg = match path {
        None => CameraConfig::default(),
        Some(p) => {
            let text =
                toponav_core::fsutil::read_regular_string(p, toponav_core::fsutil::MAX_TEXT_BYTES)
                    .map_err(|e| bad(format!("{}: {e}", p.display())))?;
            toponav_core::parse::from_toml(&text)
                .map_err(|e| bad(format!("{}: {e}", p.display())))?
        }
    };
    cfg.validate()?;
    Ok(cfg)
}

/// 8-bit RGB PNG bytes.
fn encode_png(img: &Image) -> Result<Vec<u8>> {
    let mut bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut bytes, img.width, img.height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc.write_header().context("png header")?;
        w.write_image_data(&img.data).context("png data")?;
    }
    Ok(bytes)
}

/// A random pose where the robot may stand, or `None` after many tries.
fn free_pose(world: &World, radius: f64, rng: &mut ChaCha8Rng) -> Option<Pose2> {
    let (lo, hi) = (world.min, world.max);
    for _ in 0..1000 {
        let p = Vec2::new(rng.random_range(lo.x..hi.x), rng.random_range(lo.y..hi.y));
        if world.is_free(p, radius) {
            let theta = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
            return Some(Pose2::new(p.x, p.y, theta));
        }
    }
    None
}

/// Runs the command.
pub fn run(a: DatasetArgs) -> Result<()> {
    if a.n == 0 {
        return Err(bad("--n: must be at least 1"));
    }
    if a.per_world == 0 {
        return Err(bad("--per-world: must be at least 1"));
    }
    let range = parse_split(&a.split)?;
    let scenarios = parse_scenarios(&a.scenario)?;
    let (first, last, worlds) = world_seeds(&a, range)?;
    let cfg = load_config(a.config.as_deref(), a.size)?;
    let cam_cfg = load_camera(a.camera.as_deref())?;
    let img_dir = a.out.join("images");
    std::fs::create_dir_all(&img_dir).with_context(|| format!("creating {}", img_dir.display()))?;

    let bar = ProgressBar::new(a.n as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} images  ETA {eta}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let mut out = Collected::default();
    let mut img = Image::default();
    for wi in 0..worlds {
        let seed = first + wi;
        let scenario = scenarios[(wi as usize) % scenarios.len()];
        let world = scenario
            .generate(seed, &cfg.sim)
            .with_context(|| format!("generating {} seed {seed}", scenario.name()))?;
        let camera = Camera::new(&cam_cfg, &world)?;
        // One stream per world, so a world's images do not depend on --n.
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0xCA3E_7A00_0000_0000);
        let start = wi as usize * a.per_world;
        for i in start..(start + a.per_world).min(a.n) {
            let shot = Shot {
                world: &world,
                camera: &camera,
                scenario,
                seed,
                index: i,
            };
            out.add(
                &a.out,
                &shot,
                cfg.sim.robot.limits.radius,
                &mut rng,
                &mut img,
            )?;
            bar.inc(1);
        }
    }
    bar.finish_and_clear();
    let boxes_total = out.boxes_total;
    write_files(
        &a,
        range,
        (first, last, worlds),
        &scenarios,
        &cfg,
        &cam_cfg,
        out,
    )?;
    eprintln!(
        "wrote {} images ({} boxes, {} worlds, {} seeds {first}..={last}) to {}",
        a.n,
        boxes_total,
        worlds,
        range.name(),
        a.out.display()
    );
    Ok(())
}

/// `labels.json` (every image's boxes) and `dataset.json` (how the set
/// was made).
fn write_files(
    a: &DatasetArgs,
    range: SeedRange,
    (first, last, worlds): (u64, u64, u64),
    scenarios: &[Scenario],
    cfg: &toponav_eval::TopoNavConfig,
    cam_cfg: &CameraConfig,
    out: Collected,
) -> Result<()> {
    let boxes_total = out.boxes_total;
    let (entries, per_class) = (out.entries, out.per_class);
    let split = match range {
        SeedRange::Training => "train",
        SeedRange::Validation => "validation",
        SeedRange::Evaluation => "heldout",
    };
    write_json(
        &a.out.join("labels.json"),
        &json!({
            "schema": 1,
            "split": split,
            "width": cam_cfg.width,
            "height": cam_cfg.height,
            "bbox_format": "[x0, y0, x1, y1] pixels, x1/y1 exclusive, row 0 at the top",
            "range_units": "metres",
            "bearing_units": "radians, robot frame, counter-clockwise, 0 = ahead",
            "images": entries,
        }),
    )?;
    let command: Vec<String> = std::env::args().collect();
    write_json(
        &a.out.join("dataset.json"),
        &json!({
            "schema": 1,
            "command": command.join(" "),
            "commit": commit(),
            "split": split,
            "seed_range": range.name(),
            "world_seeds": [first, last],
            "scenarios": scenarios.iter().map(|s| s.name()).collect::<Vec<_>>(),
            "per_world": a.per_world,
            "config": { "camera": cam_cfg, "sim": cfg.sim },
            "counts": {
                "images": a.n,
                "worlds": worlds,
                "boxes": boxes_total,
                "boxes_per_class": per_class,
            },
        }),
    )?;
    Ok(())
}

/// `--split`: the seed range of train, validation or heldout.
fn parse_split(split: &str) -> Result<SeedRange> {
    Ok(match split {
        "train" => SeedRange::Training,
        "validation" => SeedRange::Validation,
        "heldout" => SeedRange::Evaluation,
        s => {
            return Err(bad(format!(
                "--split: expected train, validation or heldout, got {s:?}"
            )))
        }
    })
}

/// `--scenario a,b,...`.
fn parse_scenarios(list: &str) -> Result<Vec<Scenario>> {
    list.split(',')
        .map(|s| {
            Scenario::parse(s.trim()).ok_or_else(|| {
                bad(format!(
                    "--scenario: unknown scenario {s:?} (open, features, terrain)"
                ))
            })
        })
        .collect::<Result<Vec<_>>>()
}

/// The first and last world seed and the number of worlds, refused when
/// they leave the split's seed range.
fn world_seeds(a: &DatasetArgs, range: SeedRange) -> Result<(u64, u64, u64)> {
    let worlds = a.n.div_ceil(a.per_world) as u64;
    let first = range.start().saturating_add(a.seed);
    let last = first.saturating_add(worlds - 1);
    if last >= range.end() {
        return Err(bad(format!(
            "--seed: seeds {first}..={last} leave the {} range {}..{}",
            range.name(),
            range.start(),
            range.end() - 1
        )));
    }
    if range == SeedRange::Evaluation {
        eprintln!("note: heldout split uses evaluation seeds {first}..={last}; do not train on it");
    }
    Ok((first, last, worlds))
}

/// One image to take: where, in which world.
struct Shot<'a> {
    world: &'a World,
    camera: &'a Camera,
    scenario: Scenario,
    seed: u64,
    index: usize,
}

/// What the images so far hold.
#[derive(Default)]
struct Collected {
    entries: Vec<Value>,
    per_class: BTreeMap<&'static str, usize>,
    boxes_total: usize,
}

impl Collected {
    /// Renders the image of `shot` from a random free pose, writes it
    /// under `out` and records its boxes.
    fn add(
        &mut self,
        out: &Path,
        shot: &Shot,
        robot_radius: f64,
        rng: &mut ChaCha8Rng,
        img: &mut Image,
    ) -> Result<()> {
        let (world, camera, scenario, seed, i) = (
            shot.world,
            shot.camera,
            shot.scenario,
            shot.seed,
            shot.index,
        );
        let pose = free_pose(world, robot_radius, rng)
            .ok_or_else(|| anyhow::anyhow!("no free pose in {} seed {seed}", scenario.name()))?;
        img.header.seq = i as u64;
        let cols = camera.render(world, pose, rng, img);
        let boxes = camera.labels(world, &cols);
        let file = format!("images/{i:06}.png");
        write_atomic(&out.join(&file), &encode_png(img)?)?;
        self.boxes_total += boxes.len();
        for b in &boxes {
            *self.per_class.entry(b.class.name()).or_default() += 1;
        }
        self.entries.push(json!({
            "file": file,
            "world_seed": seed,
            "scenario": scenario.name(),
            "pose": pose,
            "boxes": boxes.iter().map(|b| json!({
                "bbox": b.bbox,
                "class": b.class.name(),
                "instance_id": b.instance_id,
                "landmark": b.landmark,
                "range": b.range,
                "bearing": b.bearing,
            })).collect::<Vec<_>>(),
        }));
        Ok(())
    }
}
