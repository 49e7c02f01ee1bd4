//! Weight files: safetensors (a JSON header naming each tensor's dtype and
//! shape, then the raw little-endian data), written atomically. Every
//! tensor is checked on load: F32 only, shape equal to the model's, finite
//! values; a missing or unknown tensor is an error naming it.

use super::params::ParamStore;
use crate::error::LearnError;
use safetensors::tensor::{Dtype, TensorView};
use safetensors::SafeTensors;
use std::collections::{BTreeMap, HashMap};
use std::path::Path;

/// A loaded weight file.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct WeightsFile {
    /// Where it was read from (for messages).
    pub path: String,
    /// The header's `__metadata__` strings.
    pub metadata: BTreeMap<String, String>,
    /// Tensors by name: shape and values.
    pub tensors: BTreeMap<String, (Vec<usize>, Vec<f32>)>,
}

fn f32_bytes(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// Writes `store`'s tensors plus `extra` ones (optimiser state, ...) and
/// `metadata` to `path`, atomically.
pub fn save(
    path: &Path,
    store: &ParamStore,
    extra: &[(String, Vec<usize>, &[f32])],
    metadata: &BTreeMap<String, String>,
) -> Result<(), LearnError> {
    let mut bytes: Vec<(String, Vec<usize>, Vec<u8>)> = store
        .entries
        .iter()
        .map(|e| {
            (
                e.name.clone(),
                e.shape.clone(),
                f32_bytes(e.at.of(&store.data)),
            )
        })
        .collect();
    for (name, shape, data) in extra {
        bytes.push((name.clone(), shape.clone(), f32_bytes(data)));
    }
    let io = |message: String| LearnError::Io {
        path: path.display().to_string(),
        message,
    };
    let views = bytes
        .iter()
        .map(|(n, s, b)| {
            TensorView::new(Dtype::F32, s.clone(), b)
                .map(|v| (n.clone(), v))
                .map_err(|e| io(format!("tensor {n}: {e}")))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let meta: HashMap<String, String> = metadata.clone().into_iter().collect();
    let out = safetensors::serialize(views, &Some(meta)).map_err(|e| io(e.to_string()))?;
    let out = canonical_header(out).map_err(io)?;
    toponav_core::fsutil::write_atomic(path, &out).map_err(|e| io(e.to_string()))
}

/// Rewrites a serialised safetensors buffer's JSON header with its keys
/// sorted: `safetensors::serialize` takes the metadata as a `HashMap`, whose
/// order changes from run to run, and the same weights must give the same
/// bytes (identical checkpoints, byte-identical resumed training). Data
/// offsets are relative to the end of the header, so the data is untouched.
fn canonical_header(out: Vec<u8>) -> Result<Vec<u8>, String> {
    fn sorted(v: serde_json::Value) -> serde_json::Value {
        match v {
            serde_json::Value::Object(m) => {
                let mut kv: Vec<(String, serde_json::Value)> = m.into_iter().collect();
                kv.sort_by(|a, b| a.0.cmp(&b.0));
                serde_json::Value::Object(kv.into_iter().map(|(k, v)| (k, sorted(v))).collect())
            }
            serde_json::Value::Array(a) => {
                serde_json::Value::Array(a.into_iter().map(sorted).collect())
            }
            other => other,
        }
    }
    let len = out
        .get(..8)
        .map(|b| u64::from_le_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]) as usize)
        .ok_or("serialised safetensors shorter than its header length")?;
    let header = out
        .get(8..8 + len)
        .ok_or("serialised safetensors shorter than its header")?;
    let v: serde_json::Value = serde_json::from_slice(header).map_err(|e| e.to_string())?;
    let mut h = serde_json::to_vec(&sorted(v)).map_err(|e| e.to_string())?;
    // The format pads the header with spaces so the data starts 8-aligned.
    while h.len() % 8 != 0 {
        h.push(b' ');
    }
    let mut res = Vec::with_capacity(8 + h.len() + out.len() - 8 - len);
    res.extend_from_slice(&(h.len() as u64).to_le_bytes());
    res.extend_from_slice(&h);
    res.extend_from_slice(&out[8 + len..]);
    Ok(res)
}

/// Byte cap of a weight file: 2 GiB. Shipped weights are about 1 MB; a
/// training checkpoint with a full sub-controller replay buffer (a million
/// transitions) is a few hundred MB.
pub const MAX_WEIGHTS_BYTES: u64 = 2 << 30;

/// Largest magnitude a network parameter may have, [`parse`] refuses
/// more: the shipped detector and h-DQN weights stay within 1.6, and a
/// finite but absurd weight (say 1e30) only drives the robot into a
/// timeout.
pub const MAX_PARAM_ABS: f32 = 1e3;

/// Whether tensor `name` holds network parameters (not optimiser moments
/// `optim.*` or a replay buffer `replay.*`, whose values mean other things).
fn is_parameter(name: &str) -> bool {
    !(name.starts_with("optim.") || name.starts_with("replay."))
}

/// Reads and checks a weight file (any safetensors file of F32 tensors): a
/// regular file of at most [`MAX_WEIGHTS_BYTES`].
pub fn load(path: &Path) -> Result<WeightsFile, LearnError> {
    let p = path.display().to_string();
    let bytes = toponav_core::fsutil::read_regular(path, MAX_WEIGHTS_BYTES).map_err(|e| {
        LearnError::Io {
            path: p.clone(),
            message: e.to_string(),
        }
    })?;
    parse(&p, &bytes)
}

/// The safetensors layout, checked before the crate parses it so that a
/// truncated file or one with bytes appended says so (the crate reports
/// both as an incomplete header): an 8-byte little-endian header length,
/// the JSON header, then exactly the bytes its tensors' `data_offsets`
/// cover.
fn layout(bytes: &[u8]) -> Result<(), String> {
    let Some(len) = bytes.get(..8) else {
        return Err(format!(
            "{} bytes: shorter than the 8-byte header length that starts a safetensors file",
            bytes.len()
        ));
    };
    let n = u64::from_le_bytes(len.try_into().expect("8 bytes"));
    let rest = (bytes.len() - 8) as u64;
    if n > rest {
        return Err(format!(
            "the header length says {n} bytes, but only {rest} follow it (truncated, or not a \
             safetensors file)"
        ));
    }
    let header: serde_json::Value = serde_json::from_slice(&bytes[8..8 + n as usize])
        .map_err(|e| format!("the {n}-byte header is not JSON ({e})"))?;
    let Some(map) = header.as_object() else {
        return Err("the header is not a JSON object".into());
    };
    let end = map
        .iter()
        .filter(|(k, _)| *k != "__metadata__")
        .filter_map(|(_, v)| v.get("data_offsets")?.get(1)?.as_u64())
        .max()
        .unwrap_or(0);
    let data = rest - n;
    if data > end {
        return Err(format!(
            "{} bytes after the last tensor's data (the tensors cover {end} bytes, the file \
             holds {data}): bytes appended to the file, or a different file",
            data - end
        ));
    }
    if data < end {
        return Err(format!(
            "the tensors cover {end} bytes of data but the file holds only {data}: truncated"
        ));
    }
    Ok(())
}

/// [`load`] from bytes already read; `path` names them in errors.
pub fn parse(path: &str, bytes: &[u8]) -> Result<WeightsFile, LearnError> {
    let bad = |field: &str, message: String| LearnError::BadFile {
        path: path.into(),
        field: field.into(),
        message,
    };
    layout(bytes).map_err(|m| bad("layout", m))?;
    let st = SafeTensors::deserialize(bytes)
        .map_err(|e| bad("header", format!("not a safetensors file ({e:?})")))?;
    let (_, meta) = SafeTensors::read_metadata(bytes)
        .map_err(|e| bad("header", format!("not a safetensors file ({e:?})")))?;
    let metadata = meta
        .metadata()
        .clone()
        .unwrap_or_default()
        .into_iter()
        .collect();
    let mut tensors = BTreeMap::new();
    for (name, view) in st.tensors() {
        if view.dtype() != Dtype::F32 {
            return Err(bad(
                &name,
                format!("dtype {:?}, expected F32", view.dtype()),
            ));
        }
        let vals: Vec<f32> = view
            .data()
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect();
        if let Some(i) = vals.iter().position(|v| !v.is_finite()) {
            return Err(bad(&name, format!("element {i} is {}", vals[i])));
        }
        if is_parameter(&name) {
            if let Some(i) = vals.iter().position(|v| v.abs() > MAX_PARAM_ABS) {
                return Err(bad(
                    &name,
                    format!(
                        "element {i} is {}, beyond the +-{MAX_PARAM_ABS} that any trained \
                         weight stays within (the shipped ones stay within +-2)",
                        vals[i]
                    ),
                ));
            }
        }
        tensors.insert(name, (view.shape().to_vec(), vals));
    }
    Ok(WeightsFile {
        path: path.into(),
        metadata,
        tensors,
    })
}

/// Writes `store` with `format` and `config` (as JSON) in its metadata,
/// beside `meta` (which may not override those two keys), atomically: the
/// layout of a small model that carries its own configuration.
pub fn save_model<C: serde::Serialize>(
    path: &Path,
    store: &ParamStore,
    format: &str,
    config: &C,
    meta: &BTreeMap<String, String>,
) -> Result<(), LearnError> {
    let mut meta = meta.clone();
    meta.insert("format".into(), format.into());
    let cfg = serde_json::to_string(config).map_err(|e| LearnError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    meta.insert("config".into(), cfg);
    save(path, store, &[], &meta)
}

impl WeightsFile {
    /// The configuration of a file written by [`save_model`] with
    /// `format`, checked by `validate`; refuses another format (`what`
    /// names the kind of model in the message) or a missing or bad
    /// configuration, naming the metadata key.
    pub fn model_config<C: serde::de::DeserializeOwned>(
        &self,
        format: &str,
        what: &str,
        validate: impl FnOnce(&C) -> Result<(), LearnError>,
    ) -> Result<C, LearnError> {
        let bad = |field: &str, message: String| LearnError::BadFile {
            path: self.path.clone(),
            field: field.into(),
            message,
        };
        match self.metadata.get("format") {
            Some(f) if f == format => {}
            other => {
                return Err(bad(
                    "__metadata__.format",
                    format!("{other:?}, expected {format:?} (not a {what})"),
                ))
            }
        }
        let text = self
            .metadata
            .get("config")
            .ok_or_else(|| bad("__metadata__.config", "missing".into()))?;
        let cfg: C =
            toponav_core::parse::from_json(text).map_err(|e| bad("__metadata__.config", e))?;
        validate(&cfg).map_err(|e| bad("__metadata__.config", e.to_string()))?;
        Ok(cfg)
    }

    /// Copies the file's tensors into `store`: every tensor of the store
    /// must be present with the same shape; tensors of the file not in the
    /// store are errors unless their name starts with one of `allowed_extra`.
    pub fn fill(&self, store: &mut ParamStore, allowed_extra: &[&str]) -> Result<(), LearnError> {
        let bad = |field: &str, message: String| LearnError::BadFile {
            path: self.path.clone(),
            field: field.into(),
            message,
        };
        for e in &store.entries {
            let Some((shape, vals)) = self.tensors.get(&e.name) else {
                return Err(bad(
                    &e.name,
                    "missing tensor (the file is for another model)".into(),
                ));
            };
            if *shape != e.shape {
                return Err(bad(
                    &e.name,
                    format!("shape {shape:?} does not fit the model's {:?}", e.shape),
                ));
            }
            e.at.of_mut(&mut store.data).copy_from_slice(vals);
        }
        for name in self.tensors.keys() {
            if store.entry(name).is_none() && !allowed_extra.iter().any(|p| name.starts_with(p)) {
                return Err(bad(
                    name,
                    "unknown tensor (the file is for another model)".into(),
                ));
            }
        }
        Ok(())
    }

    /// An extra tensor's values, checked for length.
    pub fn extra(&self, name: &str, len: usize) -> Result<&[f32], LearnError> {
        match self.tensors.get(name) {
            Some((_, v)) if v.len() == len => Ok(v),
            Some((_, v)) => Err(LearnError::BadFile {
                path: self.path.clone(),
                field: name.into(),
                message: format!("{} values, expected {len}", v.len()),
            }),
            None => Err(LearnError::BadFile {
                path: self.path.clone(),
                field: name.into(),
                message: "missing tensor".into(),
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nn::Init;
    use rand::SeedableRng;

    #[test]
    fn the_same_weights_give_the_same_bytes() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let mut store = ParamStore::new();
        store.add("b", &[3], Init::Uniform { fan_in: 3 }, &mut rng);
        store.add("a", &[2, 2], Init::Uniform { fan_in: 2 }, &mut rng);
        let meta: BTreeMap<String, String> = (0..32)
            .map(|i| (format!("key{i:02}"), i.to_string()))
            .collect();
        let d = std::env::temp_dir().join(format!("toponav-weights-{}", std::process::id()));
        let (p, q) = (d.join("p.safetensors"), d.join("q.safetensors"));
        let extra = [("optim.m".to_string(), vec![2], &[1.0f32, 2.0][..])];
        save(&p, &store, &extra, &meta).unwrap();
        save(&q, &store, &extra, &meta).unwrap();
        let (bp, bq) = (std::fs::read(&p).unwrap(), std::fs::read(&q).unwrap());
        assert_eq!(bp, bq, "a HashMap's order leaked into the header");
        let n = u64::from_le_bytes(bp[..8].try_into().unwrap()) as usize;
        assert_eq!((8 + n) % 8, 0, "data must start 8-aligned");
        let header = std::str::from_utf8(&bp[8..8 + n]).unwrap();
        let pos = |k: &str| header.find(&format!("\"{k}\"")).unwrap();
        assert!(pos("key00") < pos("key01") && pos("key30") < pos("key31"));
        let back = load(&p).unwrap();
        assert_eq!(back.metadata, meta);
        assert_eq!(back.tensors["optim.m"].1, vec![1.0, 2.0]);
        assert_eq!(
            back.tensors["a"].1,
            store.entry("a").unwrap().at.of(&store.data)
        );
        std::fs::remove_dir_all(&d).unwrap();
    }
}
