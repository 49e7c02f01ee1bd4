//! `toponav train-detector`: trains the CNN + CBAM landmark detector on
//! images from `toponav dataset` (or fine-tunes it on COCO-labelled images
//! of your robot), picks the epoch with the best validation AP, and writes
//! `detector.safetensors` + `detector.json` (how it was made), `log.csv`,
//! `curve.png`, and `checkpoint.safetensors` after every epoch (atomic;
//! `--resume` continues from it).

use super::common::commit;
use crate::exit::bad;
use anyhow::{Context, Result};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::json;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;
use toponav_learn::detector::{
    assess, load_coco, load_detector, load_sim_dataset, resize_to, save_detector, CbamPlacement,
    DetectorConfig, DetectorModel, DetectorTrainer, EpochRecord, LabeledImage, MinBox, TrainConfig,
};

/// Arguments of `toponav train-detector`.
#[derive(Args, Debug)]
pub struct TrainDetectorArgs {
    /// Training images: a folder written by `toponav dataset` (training seeds).
    #[arg(long)]
    data: Option<PathBuf>,
    /// Validation images for picking the best epoch: a `toponav dataset
    /// --split validation` folder, or with --coco a second COCO file.
    #[arg(long)]
    val: Option<PathBuf>,
    /// Real labelled images (COCO JSON boxes, PNG or JPEG files) to fine-tune on;
    /// starts from --init (default: the shipped weights).
    #[arg(long)]
    images: Option<PathBuf>,
    /// COCO annotation file for --images (default: IMAGES/annotations.json).
    #[arg(long)]
    coco: Option<PathBuf>,
    /// Start from these weights instead of a fresh model.
    #[arg(long)]
    init: Option<PathBuf>,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    /// Continue from OUT/checkpoint.safetensors.
    #[arg(long)]
    resume: bool,
    /// Detector configuration (TOML, `DetectorConfig` fields).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Attention placement (default final): every-block (Woo et al.), final (once on the
    /// backbone's feature map) or none (the "w/o Attention" ablation).
    #[arg(long)]
    cbam: Option<String>,
    /// Epochs.
    #[arg(long)]
    epochs: Option<usize>,
    /// Images per gradient step.
    #[arg(long)]
    batch: Option<usize>,
    /// Adam learning rate (cosine decay to 5 %).
    #[arg(long)]
    lr: Option<f32>,
    /// Use only the first N training images.
    #[arg(long)]
    limit: Option<usize>,
    /// Seed for initialisation, shuffling and sampling.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
}

fn load_images(
    a: &TrainDetectorArgs,
    cfg: &DetectorConfig,
) -> Result<(Vec<LabeledImage>, Vec<LabeledImage>, String)> {
    let fit = |v: Vec<LabeledImage>| -> Vec<LabeledImage> {
        v.into_iter()
            .map(|i| {
                if i.width == cfg.input_width && i.height == cfg.input_height {
                    i
                } else {
                    resize_to(&i, cfg.input_width, cfg.input_height)
                }
            })
            .collect()
    };
    let mb = MinBox::default();
    if let Some(dir) = &a.images {
        let ann = a
            .coco
            .clone()
            .unwrap_or_else(|| dir.join("annotations.json"));
        let train = fit(load_coco(&ann, dir, mb)?);
        let val = match &a.val {
            Some(v) if v.is_file() => fit(load_coco(v, dir, mb)?),
            Some(v) => fit(load_sim_dataset(v, mb)?),
            None => Vec::new(),
        };
        return Ok((train, val, format!("coco:{}", ann.display())));
    }
    let Some(dir) = &a.data else {
        return Err(bad(
            "give --data DIR (from `toponav dataset`) or --images DIR (COCO)",
        ));
    };
    let train = fit(load_sim_dataset(dir, mb)?);
    let val = match &a.val {
        Some(v) => fit(load_sim_dataset(v, mb)?),
        None => Vec::new(),
    };
    Ok((train, val, dir.display().to_string()))
}

fn parse_cbam(s: &str) -> Result<CbamPlacement> {
    match s {
        "every-block" => Ok(CbamPlacement::EveryBlock),
        "final" => Ok(CbamPlacement::Final),
        "none" => Ok(CbamPlacement::None),
        _ => Err(bad(format!(
            "--cbam: expected every-block, final or none, got {s:?}"
        ))),
    }
}

fn write_log(path: &Path, h: &[EpochRecord]) -> Result<()> {
    let mut s = String::from("epoch,steps,lr,train_cls,train_reg,val_ap,val_precision,val_recall,seconds,train_embed,val_reid\n");
    for r in h {
        s.push_str(&format!(
            "{},{},{:.3e},{:.5},{:.5},{:.4},{:.4},{:.4},{:.1},{:.5},{:.4}\n",
            r.epoch,
            r.steps,
            r.lr,
            r.train_cls,
            r.train_reg,
            r.val_ap,
            r.val_precision,
            r.val_recall,
            r.seconds,
            r.train_embed,
            r.val_reid
        ));
    }
    toponav_eval::io::write_atomic(path, s.as_bytes())?;
    Ok(())
}

fn write_curve(path: &Path, h: &[EpochRecord]) -> Result<()> {
    use toponav_eval::viz::plot::{LineChart, Series};
    let s = |name: &str, f: &dyn Fn(&EpochRecord) -> f64| Series {
        name: name.into(),
        points: h.iter().map(|r| (r.epoch as f64, f(r))).collect(),
    };
    LineChart {
        title: "detector training".into(),
        x_label: "epoch".into(),
        y_label: "loss / AP@0.5".into(),
        series: vec![
            s("train cls loss", &|r| r.train_cls),
            s("train box loss", &|r| r.train_reg),
            s("val AP@0.5", &|r| r.val_ap as f64),
            s("val recall", &|r| r.val_recall as f64),
            s("train embedding loss", &|r| r.train_embed),
            s("val re-id accuracy", &|r| r.val_reid as f64),
        ],
        log_x: false,
        width: 800,
        height: 480,
    }
    .to_png(path)?;
    Ok(())
}

fn read_log(path: &Path) -> Result<Vec<EpochRecord>> {
    let text = toponav_core::fsutil::read_regular_string(path, 1 << 30)
        .with_context(|| format!("{}", path.display()))?;
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let num = |k: usize| -> Result<f64> {
            f.get(k)
                .and_then(|v| v.parse::<f64>().ok())
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    bad(format!(
                        "{}: line {}: field {k} is not a number",
                        path.display(),
                        i + 1
                    ))
                })
        };
        out.push(EpochRecord {
            epoch: num(0)? as usize,
            steps: num(1)? as u64,
            lr: num(2)? as f32,
            train_cls: num(3)?,
            train_reg: num(4)?,
            val_ap: num(5)? as f32,
            val_precision: num(6)? as f32,
            val_recall: num(7)? as f32,
            seconds: num(8)?,
            train_embed: num(9).unwrap_or(0.0),
            val_reid: num(10).unwrap_or(0.0) as f32,
        });
    }
    Ok(out)
}

/// Runs the command.
pub fn run(a: TrainDetectorArgs) -> Result<()> {
    set_threads(a.threads)?;
    let ck_path = a.out.join("checkpoint.safetensors");
    let fine_tune = a.images.is_some();
    let mut tcfg = default_train_config(a.seed, fine_tune);
    let (mut trainer, mut best_ap) = if a.resume {
        resumed_trainer(&a, &ck_path, &mut tcfg)?
    } else {
        (fresh_trainer(&a, fine_tune, &mut tcfg)?, f32::NEG_INFINITY)
    };
    let (mut train, val, source) = load_images(&a, &trainer.model.cfg)?;
    if let Some(n) = a.limit {
        train.truncate(n);
    }
    if train.is_empty() {
        return Err(bad("no training images"));
    }
    let val_set: &[LabeledImage] = if val.is_empty() {
        eprintln!("note: no --val; best epoch picked on the first 300 training images");
        &train[..train.len().min(300)]
    } else {
        &val
    };
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let cfg = &trainer.model.cfg;
    eprintln!(
        "detector {:?} cbam {:?}: {} parameters, {} windows; {} training images, {} validation",
        cfg.arch,
        cfg.cbam,
        trainer.model.store.len(),
        trainer.model.windows.len(),
        train.len(),
        val_set.len()
    );
    let steps_per_epoch = train.len().div_ceil(tcfg.batch_size);
    let bar = steps_bar((tcfg.epochs * steps_per_epoch) as u64);
    bar.set_position((trainer.epoch * steps_per_epoch) as u64);
    let started = Instant::now();
    while trainer.epoch < tcfg.epochs {
        let (rec, asm) = train_one_epoch(&mut trainer, &train, val_set, &bar);
        trainer.history.push(rec.clone());
        let improved = rec.val_ap > best_ap;
        if improved {
            best_ap = rec.val_ap;
        }
        let mut meta = BTreeMap::new();
        meta.insert("epoch".to_string(), trainer.epoch.to_string());
        meta.insert("best_val_ap".to_string(), best_ap.to_string());
        meta.insert("train_config".to_string(), serde_json::to_string(&tcfg)?);
        write_log(&a.out.join("log.csv"), &trainer.history)?;
        write_curve(&a.out.join("curve.png"), &trainer.history)?;
        if improved {
            save_detector(
                &a.out.join("detector.safetensors"),
                &trainer.model,
                None,
                &meta,
            )?;
            let made = Made {
                source: &source,
                images: (train.len(), val_set.len()),
                tcfg: &tcfg,
                started,
            };
            let sidecar = sidecar_json(&made, &trainer, &rec, &asm);
            toponav_eval::io::write_json(&a.out.join("detector.json"), &sidecar)?;
        }
        save_detector(&ck_path, &trainer.model, Some(&trainer.adam), &meta)?;
    }
    bar.finish_and_clear();
    eprintln!(
        "best validation AP@0.5 {best_ap:.3}; wrote {}/detector.safetensors (+ detector.json, log.csv, curve.png) in {:.0} s",
        a.out.display(),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}

/// `--threads N`: the rayon pool's size.
fn set_threads(threads: Option<usize>) -> Result<()> {
    if let Some(n) = threads {
        if n == 0 {
            return Err(bad("--threads: must be at least 1"));
        }
        let _ = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global();
    }
    Ok(())
}

/// The training settings before the command line's: the defaults, or 5
/// epochs at learning rate 1e-4 when fine-tuning on your own images.
fn default_train_config(seed: u64, fine_tune: bool) -> TrainConfig {
    let mut tcfg = TrainConfig {
        seed,
        ..Default::default()
    };
    if fine_tune {
        tcfg.epochs = 5;
        tcfg.adam.lr = 1e-4;
    }
    tcfg
}

/// How the detector of a run is made, for its `detector.json`.
struct Made<'a> {
    /// Where the images came from.
    source: &'a str,
    /// Training and validation images.
    images: (usize, usize),
    /// The training settings.
    tcfg: &'a TrainConfig,
    /// When training started.
    started: Instant,
}

/// `detector.json`: how the best epoch's detector was made and scored.
fn sidecar_json(
    made: &Made,
    trainer: &DetectorTrainer,
    rec: &EpochRecord,
    asm: &toponav_learn::detector::Assessment,
) -> serde_json::Value {
    let (s, cfg, tcfg) = (&asm.detection, &trainer.model.cfg, made.tcfg);
    json!({
        "what": "TopoNav landmark detector (ResNet + CBAM, sliding-window ROI head), toponav-learn",
        "command": std::env::args().collect::<Vec<_>>().join(" "),
        "commit": commit(),
        "training_data": made.source,
        "training_images": made.images.0,
        "validation_images": made.images.1,
        "epoch": rec.epoch,
        "epochs_planned": tcfg.epochs,
        "validation": {"ap50": s.ap, "precision": s.precision, "recall": s.recall, "score_threshold": cfg.score_threshold,
            "reid_accuracy": asm.reid.accuracy, "feature_threshold": asm.feature_threshold},
        "train_config": tcfg,
        "detector_config": cfg,
        "parameters": trainer.model.store.len(),
        "wall_time_s_so_far": made.started.elapsed().as_secs_f64(),
        "threads": rayon::current_num_threads(),
    })
}

/// `--resume`: the trainer of the checkpoint at `ck_path` (its model,
/// Adam state, epoch and log; its training settings replace `tcfg`, but
/// for `--epochs`) and the best validation AP so far.
fn resumed_trainer(
    a: &TrainDetectorArgs,
    ck_path: &std::path::Path,
    tcfg: &mut TrainConfig,
) -> Result<(DetectorTrainer, f32)> {
    let l = load_detector(ck_path)?;
    let meta = |k: &str| l.metadata.get(k).cloned().unwrap_or_default();
    *tcfg = toponav_core::parse::from_json(&meta("train_config")).map_err(|e| {
        bad(format!(
            "{}: __metadata__.train_config: {e}",
            ck_path.display()
        ))
    })?;
    let epoch: usize = meta("epoch").parse().map_err(|_| {
        bad(format!(
            "{}: __metadata__.epoch: not a number",
            ck_path.display()
        ))
    })?;
    let best_ap = meta("best_val_ap").parse().unwrap_or(f32::NEG_INFINITY);
    if let Some(e) = a.epochs {
        tcfg.epochs = e;
    }
    let mut t = DetectorTrainer::new(l.model, tcfg.clone())?;
    if let Some(adam) = l.adam {
        t.adam = adam;
    }
    t.epoch = epoch;
    t.history = read_log(&a.out.join("log.csv"))?;
    t.history.truncate(epoch);
    eprintln!("resuming {} at epoch {epoch}", ck_path.display());
    Ok((t, best_ap))
}

/// A new trainer: the model of `--init` (or the shipped detector when
/// fine-tuning) or a fresh one from `--config`/`--cbam`, with the
/// command-line training settings written into `tcfg`.
fn fresh_trainer(
    a: &TrainDetectorArgs,
    fine_tune: bool,
    tcfg: &mut TrainConfig,
) -> Result<DetectorTrainer> {
    let init = a
        .init
        .clone()
        .or_else(|| fine_tune.then(|| PathBuf::from("assets/detector/detector.safetensors")));
    let model = match &init {
        Some(p) => load_detector(p)?.model,
        None => {
            let mut cfg = match &a.config {
                None => DetectorConfig::default(),
                Some(p) => {
                    let text = toponav_core::fsutil::read_regular_string(
                        p,
                        toponav_core::fsutil::MAX_TEXT_BYTES,
                    )
                    .map_err(|e| bad(format!("{}: {e}", p.display())))?;
                    toponav_core::parse::from_toml(&text)
                        .map_err(|e| bad(format!("{}: {e}", p.display())))?
                }
            };
            if let Some(c) = &a.cbam {
                cfg.cbam = parse_cbam(c)?;
            }
            cfg.seed = a.seed;
            DetectorModel::new(&cfg)?
        }
    };
    if let Some(e) = a.epochs {
        tcfg.epochs = e;
    }
    if let Some(b) = a.batch {
        tcfg.batch_size = b;
    }
    if let Some(lr) = a.lr {
        if !(lr.is_finite() && lr > 0.0) {
            return Err(bad("--lr: must be positive"));
        }
        tcfg.adam.lr = lr;
    }
    Ok(DetectorTrainer::new(model, tcfg.clone())?)
}

/// A progress bar over `steps` training steps.
fn steps_bar(steps: u64) -> ProgressBar {
    let bar = ProgressBar::new(steps);
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} steps  ETA {eta}  {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar
}

/// One epoch of training and its validation, logged on `bar`.
fn train_one_epoch(
    trainer: &mut DetectorTrainer,
    train: &[LabeledImage],
    val_set: &[LabeledImage],
    bar: &ProgressBar,
) -> (EpochRecord, toponav_learn::detector::Assessment) {
    let t0 = Instant::now();
    let base = bar.position();
    let loss = trainer.train_epoch(train, &mut |done, _| bar.set_position(base + done as u64));
    let asm = assess(&trainer.model, val_set, 0);
    let s = asm.detection.clone();
    let rec = EpochRecord {
        epoch: trainer.epoch,
        steps: trainer.adam.t,
        lr: trainer.adam.cfg.lr,
        train_cls: loss.cls,
        train_reg: loss.reg,
        val_ap: s.ap,
        val_precision: s.precision,
        val_recall: s.recall,
        seconds: t0.elapsed().as_secs_f64(),
        train_embed: loss.embed,
        val_reid: asm.reid.accuracy,
    };
    bar.set_message(format!("epoch {} val AP {:.3}", rec.epoch, rec.val_ap));
    bar.println(format!(
        "epoch {:>3}: cls {:.4} box {:.4} embed {:.4}  val AP@0.5 {:.3} P {:.3} R {:.3} re-id {:.3}  ({:.0} s)",
        rec.epoch, rec.train_cls, rec.train_reg, rec.train_embed, rec.val_ap, rec.val_precision, rec.val_recall,
        rec.val_reid, rec.seconds
    ));
    (rec, asm)
}
