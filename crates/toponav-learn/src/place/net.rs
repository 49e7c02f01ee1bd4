//! The place-descriptor network: strided 3x3 convolutions with ReLU, global
//! average pooling, a linear head and L2 normalisation, with a hand-written
//! backward pass for triplet training.

use super::resample::downsample_rgb;
use crate::error::LearnError;
use crate::nn::weights;
use crate::nn::{relu, relu_backward, Conv2d, ConvCache, FeatureMap, Linear, ParamStore};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// The metadata `format` value of place-descriptor weight files.
pub const PLACE_FORMAT: &str = "toponav-place-descriptor-1";

/// Serialises a non-finite `f64` (NaN: not measured) as JSON `null` and
/// reads `null` back as NaN, so an untrained model's file round-trips.
mod nan_as_null {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        if v.is_finite() {
            s.serialize_some(v)
        } else {
            s.serialize_none()
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
    }
}

/// What a weight file says about its model (its `__metadata__.config`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlaceNetConfig {
    /// Columns the camera frame is area-resampled to, pixels.
    pub input_width: usize,
    /// Rows the camera frame is area-resampled to, pixels.
    pub input_height: usize,
    /// Output channels of each convolution (3x3, stride 2, padding 1, ReLU).
    pub channels: Vec<usize>,
    /// Descriptor length.
    pub dim: usize,
    /// Held-out recall@1 measured when the model was trained (a fraction;
    /// NaN until trained, stored as `null`).
    #[serde(with = "nan_as_null")]
    pub val_recall_at_1: f64,
}

impl Default for PlaceNetConfig {
    fn default() -> Self {
        Self {
            input_width: 64,
            input_height: 32,
            channels: vec![16, 32, 64],
            dim: 32,
            val_recall_at_1: f64::NAN,
        }
    }
}

impl PlaceNetConfig {
    /// Checks ranges; errors name the field.
    pub fn validate(&self) -> Result<(), LearnError> {
        let bad = |f: &str, m: &str| LearnError::Config {
            field: format!("place.{f}"),
            message: m.into(),
        };
        if !(8..=512).contains(&self.input_width) {
            return Err(bad("input_width", "must be in 8..=512 pixels"));
        }
        if !(8..=512).contains(&self.input_height) {
            return Err(bad("input_height", "must be in 8..=512 pixels"));
        }
        let widths_ok = self.channels.iter().all(|c| (1..=256).contains(c));
        if !(1..=6).contains(&self.channels.len()) || !widths_ok {
            return Err(bad(
                "channels",
                "must hold 1..=6 layers of 1..=256 channels",
            ));
        }
        if !(1..=1024).contains(&self.dim) {
            return Err(bad("dim", "must be in 1..=1024"));
        }
        let r = self.val_recall_at_1;
        if !(r.is_nan() || (0.0..=1.0).contains(&r)) {
            return Err(bad(
                "val_recall_at_1",
                "must be NaN (untrained) or in [0, 1]",
            ));
        }
        Ok(())
    }

    /// Bytes of an image at the input size (RGB8).
    pub fn input_bytes(&self) -> usize {
        self.input_width * self.input_height * 3
    }
}

/// What the backward pass needs from one forward pass.
#[derive(Debug, Clone, Default)]
pub(crate) struct PlaceForward {
    caches: Vec<ConvCache>,
    /// Each convolution's output after its ReLU.
    acts: Vec<FeatureMap>,
    /// Global average of the last activation, one value per channel.
    pooled: Vec<f32>,
    /// L2 norm of the head's output (0 when it was zero).
    norm: f32,
    /// The unit-norm descriptor.
    pub desc: Vec<f32>,
}

/// The network and its parameters.
#[derive(Debug, Clone)]
pub struct PlaceNet {
    /// What the model is.
    pub cfg: PlaceNetConfig,
    /// The convolutions, input first (`place.conv{i}.*`).
    pub convs: Vec<Conv2d>,
    /// Pooled features to the descriptor (`place.head.*`).
    pub head: Linear,
    /// All parameters.
    pub store: ParamStore,
}

impl PlaceNet {
    /// A freshly initialised network (He-initialised convolutions, seeded).
    pub fn new(cfg: PlaceNetConfig, seed: u64) -> Result<Self, LearnError> {
        cfg.validate()?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut store = ParamStore::new();
        let mut cin = 3;
        let mut convs = Vec::with_capacity(cfg.channels.len());
        for (i, &cout) in cfg.channels.iter().enumerate() {
            let name = format!("place.conv{i}");
            convs.push(Conv2d::new(&mut store, &name, cin, cout, 3, 2, 1, &mut rng));
            cin = cout;
        }
        let head = Linear::new(&mut store, "place.head", cin, cfg.dim, false, &mut rng);
        Ok(Self {
            cfg,
            convs,
            head,
            store,
        })
    }

    /// Forward pass over parameters `params` (the store's layout) on an
    /// image at the input size; `None` if `rgb_small` has the wrong length.
    pub(crate) fn forward(&self, params: &[f32], rgb_small: &[u8]) -> Option<PlaceForward> {
        if rgb_small.len() != self.cfg.input_bytes() {
            return None;
        }
        let x0 = FeatureMap::from_rgb8(self.cfg.input_width, self.cfg.input_height, rgb_small);
        let mut fw = PlaceForward::default();
        for conv in &self.convs {
            let input = fw.acts.last().unwrap_or(&x0);
            let mut cache = ConvCache::default();
            let mut y = conv.forward(params, input, &mut cache);
            relu(&mut y.data);
            fw.caches.push(cache);
            fw.acts.push(y);
        }
        let x = fw.acts.last().unwrap_or(&x0);
        let plane = x.plane().max(1) as f32;
        fw.pooled = x
            .data
            .chunks_exact(x.plane().max(1))
            .map(|p| p.iter().sum::<f32>() / plane)
            .collect();
        let z = self.head.forward(params, &fw.pooled, 1);
        let norm = z.iter().map(|v| v * v).sum::<f32>().sqrt();
        if norm > 1e-20 && norm.is_finite() {
            fw.norm = norm;
            fw.desc = z.iter().map(|v| v / norm).collect();
        } else {
            // A zero (or overflowing) output: a fixed unit vector, no gradient.
            fw.desc = vec![0.0; z.len()];
            fw.desc[0] = 1.0;
        }
        Some(fw)
    }

    /// Backward pass: accumulates into `grads` the gradient of a loss whose
    /// gradient with respect to the descriptor is `ddesc`.
    pub(crate) fn backward(
        &self,
        params: &[f32],
        grads: &mut [f32],
        fw: &PlaceForward,
        ddesc: &[f32],
    ) {
        if fw.norm == 0.0 {
            return;
        }
        // d = z / |z|: dz = (g - d (d . g)) / |z|.
        let dg: f32 = fw.desc.iter().zip(ddesc).map(|(d, g)| d * g).sum();
        let dz: Vec<f32> = fw
            .desc
            .iter()
            .zip(ddesc)
            .map(|(d, g)| (g - d * dg) / fw.norm)
            .collect();
        let dpool = self
            .head
            .backward(params, grads, &fw.pooled, &dz, 1, true)
            .unwrap_or_default();
        let Some(last) = fw.acts.last() else { return };
        let plane = last.plane().max(1);
        let mut dy = FeatureMap::zeros(last.c, last.h, last.w);
        for (row, g) in dy.data.chunks_exact_mut(plane).zip(&dpool) {
            row.fill(g / plane as f32);
        }
        for (i, conv) in self.convs.iter().enumerate().rev() {
            relu_backward(&fw.acts[i].data, &mut dy.data);
            dy = conv.backward(params, grads, &fw.caches[i], &dy);
        }
    }

    /// Unit-norm descriptor of an RGB8 row-major image of `width` x
    /// `height` pixels (any size of at least 1x1): area-resampled to the
    /// input size ([`downsample_rgb`]), pixels scaled to [0, 1] and
    /// centred. Returns an empty `Vec` if the image is empty or `rgb` is
    /// not `width * height * 3` bytes long.
    pub fn encode_rgb(&self, width: usize, height: usize, rgb: &[u8]) -> Vec<f32> {
        let (w, h) = (self.cfg.input_width, self.cfg.input_height);
        let small = downsample_rgb(width, height, rgb, w, h);
        self.encode_small(&small)
    }

    /// Unit-norm descriptor (length `dim`) of an image already at the input
    /// size (`input_width * input_height * 3` bytes, RGB8 row-major); an
    /// empty `Vec` for any other length.
    pub fn encode_small(&self, rgb_small: &[u8]) -> Vec<f32> {
        self.forward(&self.store.data, rgb_small)
            .map(|fw| fw.desc)
            .unwrap_or_default()
    }

    /// Writes the weights with their configuration and `meta` (which may
    /// not override `format` or `config`), atomically.
    pub fn save(&self, path: &Path, meta: &BTreeMap<String, String>) -> Result<(), LearnError> {
        weights::save_model(path, &self.store, PLACE_FORMAT, &self.cfg, meta)
    }

    /// Loads a file written by [`PlaceNet::save`]; refuses another format,
    /// a bad configuration, a truncated file or tensors of another shape.
    pub fn load(path: &Path) -> Result<Self, LearnError> {
        let file = weights::load(path)?;
        let cfg: PlaceNetConfig = file.model_config(
            PLACE_FORMAT,
            "place-descriptor model",
            PlaceNetConfig::validate,
        )?;
        let mut net = Self::new(cfg, 0)?;
        file.fill(&mut net.store, &[])?;
        Ok(net)
    }
}
