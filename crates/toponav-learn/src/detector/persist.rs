//! Detector weight files and training checkpoints (safetensors; the
//! configuration travels in the header's metadata as JSON, so a weight
//! file alone rebuilds its model).

use super::config::DetectorConfig;
use super::model::DetectorModel;
use crate::error::LearnError;
use crate::nn::weights::{self, WeightsFile};
use crate::nn::Adam;
use std::collections::BTreeMap;
use std::path::Path;

/// The metadata `format` value of detector files.
pub const FORMAT: &str = "toponav-detector";

/// Writes the model (and, for checkpoints, the optimiser state and the
/// training progress in `extra_meta`).
pub fn save_detector(
    path: &Path,
    model: &DetectorModel,
    adam: Option<&Adam>,
    extra_meta: &BTreeMap<String, String>,
) -> Result<(), LearnError> {
    let mut meta = extra_meta.clone();
    meta.insert("format".into(), FORMAT.into());
    meta.insert("version".into(), "1".into());
    meta.insert(
        "config".into(),
        serde_json::to_string(&model.cfg).map_err(|e| LearnError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?,
    );
    let mut extra = Vec::new();
    if let Some(a) = adam {
        meta.insert("adam.t".into(), a.t.to_string());
        meta.insert(
            "adam.config".into(),
            serde_json::to_string(&a.cfg).unwrap_or_default(),
        );
        extra.push(("optim.m".to_string(), vec![a.m.len()], a.m.as_slice()));
        extra.push(("optim.v".to_string(), vec![a.v.len()], a.v.as_slice()));
    }
    weights::save(path, &model.store, &extra, &meta)
}

/// A lower bound on the parameter count of the model `cfg` describes
/// (its convolution kernels and the ROI head's projection), computed
/// without building it.
fn min_params(cfg: &DetectorConfig) -> usize {
    use super::config::Arch;
    if cfg.arch != Arch::Small {
        return 0; // a fixed architecture of bounded size
    }
    let mut n = 27usize.saturating_mul(cfg.widths.first().copied().unwrap_or(0));
    let mut cin = cfg.widths.first().copied().unwrap_or(0);
    for &w in &cfg.widths {
        n = n.saturating_add(9usize.saturating_mul(cin.saturating_mul(w) + w.saturating_mul(w)));
        cin = w;
    }
    let bins = cfg.roi_bins[0].saturating_mul(cfg.roi_bins[1]);
    n.saturating_add(cfg.feature_len.saturating_mul(cin.saturating_mul(bins)))
}

/// A loaded detector file.
#[derive(Debug, Clone)]
pub struct LoadedDetector {
    /// The model with its weights.
    pub model: DetectorModel,
    /// Optimiser state, when the file is a checkpoint.
    pub adam: Option<Adam>,
    /// All metadata strings.
    pub metadata: BTreeMap<String, String>,
}

/// Reads a detector weight file or checkpoint.
pub fn load_detector(path: &Path) -> Result<LoadedDetector, LearnError> {
    let file = weights::load(path)?;
    from_file(file)
}

/// Builds the detector stored in an already parsed weight file.
pub fn from_file(file: WeightsFile) -> Result<LoadedDetector, LearnError> {
    let bad = |field: &str, message: String| LearnError::BadFile {
        path: file.path.clone(),
        field: field.into(),
        message,
    };
    match file.metadata.get("format") {
        Some(f) if f == FORMAT => {}
        Some(f) => {
            return Err(bad(
                "__metadata__.format",
                format!("{f:?}, expected {FORMAT:?}"),
            ))
        }
        None => {
            return Err(bad(
                "__metadata__.format",
                "missing: not a detector file".into(),
            ))
        }
    }
    let cfg_text = file
        .metadata
        .get("config")
        .ok_or_else(|| bad("__metadata__.config", "missing".into()))?;
    let cfg: DetectorConfig =
        toponav_core::parse::from_json(cfg_text).map_err(|e| bad("__metadata__.config", e))?;
    cfg.validate()
        .map_err(|e| bad("__metadata__.config", e.to_string()))?;
    // Refuse a config whose model cannot fit the file's tensors before
    // building (allocating) it: the widths may describe gigabytes.
    let need = min_params(&cfg);
    let have: usize = file
        .tensors
        .iter()
        .filter(|(n, _)| !n.starts_with("optim."))
        .map(|(_, (_, v))| v.len())
        .sum();
    if need > have {
        return Err(bad(
            "__metadata__.config",
            format!("describes a model of at least {need} parameters, but the file holds {have}"),
        ));
    }
    let mut model = DetectorModel::new(&cfg)?;
    file.fill(&mut model.store, &["optim."])?;
    let adam = match (file.tensors.get("optim.m"), file.metadata.get("adam.t")) {
        (Some(_), Some(t)) => {
            let n = model.store.len();
            let t: u64 = t
                .parse()
                .map_err(|_| bad("__metadata__.adam.t", format!("{t:?} is not a step count")))?;
            // Absent in older checkpoints: the defaults; present but
            // malformed: refused (not a silent default).
            let acfg = match file.metadata.get("adam.config") {
                Some(s) => serde_json::from_str(s)
                    .map_err(|e| bad("__metadata__.adam.config", e.to_string()))?,
                None => Default::default(),
            };
            Some(Adam {
                cfg: acfg,
                t,
                m: file.extra("optim.m", n)?.to_vec(),
                v: file.extra("optim.v", n)?.to_vec(),
            })
        }
        _ => None,
    };
    Ok(LoadedDetector {
        model,
        adam,
        metadata: file.metadata,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_checkpoint_round_trips_weights_and_optimiser_state() {
        let dir = std::env::temp_dir().join(format!("toponav-det-{}", std::process::id()));
        let p = dir.join("ck.safetensors");
        let mut m = DetectorModel::new(&DetectorConfig::default()).unwrap();
        m.store.data[7] = 0.25;
        let mut a = Adam::new(Default::default(), m.store.len());
        a.t = 12;
        a.m[3] = 0.5;
        save_detector(&p, &m, Some(&a), &BTreeMap::new()).unwrap();
        let l = load_detector(&p).unwrap();
        assert_eq!(l.model.store.data, m.store.data);
        assert_eq!(l.adam.as_ref().map(|a| (a.t, a.m[3])), Some((12, 0.5)));
        // A truncated file is refused with a message naming it.
        let bytes = std::fs::read(&p).unwrap();
        std::fs::write(&p, &bytes[..bytes.len() / 2]).unwrap();
        let e = load_detector(&p).unwrap_err().to_string();
        assert!(e.contains("ck.safetensors"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn the_lower_bound_fits_the_default_model_and_refuses_absurd_widths() {
        let cfg = DetectorConfig::default();
        let m = DetectorModel::new(&cfg).unwrap();
        assert!(min_params(&cfg) <= m.store.len());
        let huge = DetectorConfig {
            widths: vec![2048; 6],
            ..DetectorConfig::default()
        };
        assert!(min_params(&huge) > 100 * m.store.len());
    }
}
