//! One training step of the detector on one image, split in two so that a
//! loss across images (the landmark embedding loss of the trainer) can sit
//! between the forward and the backward pass:
//! [`DetectorModel::forward_train`] samples windows and keeps the caches,
//! [`DetectorModel::backward_train`] adds the detection losses (binary
//! cross-entropy of `P_ROI`, smooth-L1 box regression) and an optional
//! gradient on `f_ROI`, and back-propagates into `grads`.

use super::backbone::BackboneCache;
use super::head::{Bin, HeadOut};
use super::model::{DetectorModel, LossParts};
use super::sample::GtBox;
use super::windows::{sample, Sampled, Sampling};
use crate::nn::{sigmoid, FeatureMap};
use rand::Rng;

/// Smooth-L1 transition point (Detectron's 1/9).
const BETA: f32 = 1.0 / 9.0;

/// What the backward pass needs from the forward pass of one image.
#[derive(Debug, Clone, Default)]
pub struct TrainForward {
    cache: BackboneCache,
    fshape: (usize, usize, usize),
    /// Head outputs for the sampled windows.
    pub out: HeadOut,
    /// The sampled windows (rows of `out`).
    pub picked: Vec<Sampled>,
}

impl DetectorModel {
    /// Samples windows of one image and runs the forward pass on them.
    pub fn forward_train<R: Rng + ?Sized>(
        &self,
        p: &[f32],
        x: &FeatureMap,
        gt: &[GtBox],
        sampling: &Sampling,
        rng: &mut R,
    ) -> TrainForward {
        let picked = sample(&self.windows, gt, sampling, rng);
        if picked.is_empty() {
            return TrainForward::default();
        }
        let mut cache = BackboneCache::default();
        let f = self.backbone.forward(p, x, &mut cache);
        let wins: Vec<&[Bin]> = picked
            .iter()
            .map(|s| self.bins[s.window].as_slice())
            .collect();
        let out = self.head.forward(p, &f, &wins);
        TrainForward {
            cache,
            fshape: (f.c, f.h, f.w),
            out,
            picked,
        }
    }

    /// Detection losses of a forward pass; back-propagates them (and
    /// `df_roi`, a gradient on the `f_ROI` rows, if given) into `grads`.
    pub fn backward_train(
        &self,
        p: &[f32],
        fw: &TrainForward,
        df_roi: Option<&[f32]>,
        grads: &mut [f32],
    ) -> LossParts {
        let picked = &fw.picked;
        if picked.is_empty() {
            return LossParts::default();
        }
        let out = &fw.out;
        let n = picked.len() as f32;
        let npos = picked.iter().filter(|s| s.target.is_some()).count();
        let mut dlog = vec![0.0; picked.len()];
        let mut dreg = vec![0.0; picked.len() * 4];
        let (mut lc, mut lr) = (0.0f64, 0.0f64);
        for (r, s) in picked.iter().enumerate() {
            let z = out.logits[r];
            let y = if s.target.is_some() { 1.0 } else { 0.0 };
            lc += (z.max(0.0) - z * y + (1.0 + (-z.abs()).exp()).ln()) as f64;
            dlog[r] = (sigmoid(z) - y) / n;
            if let Some(t) = s.target {
                for k in 0..4 {
                    let d = out.reg[r * 4 + k] - t[k];
                    let (l, g) = if d.abs() < BETA {
                        (0.5 * d * d / BETA, d / BETA)
                    } else {
                        (d.abs() - 0.5 * BETA, d.signum())
                    };
                    lr += l as f64;
                    dreg[r * 4 + k] = g / npos as f32;
                }
            }
        }
        let df = self
            .head
            .backward(p, grads, out, &dlog, &dreg, df_roi, fw.fshape);
        self.backbone.backward(p, grads, &fw.cache, &df);
        LossParts {
            cls: lc / n as f64,
            reg: if npos > 0 { lr / npos as f64 } else { 0.0 },
            positives: npos,
            sampled: picked.len(),
            embed: 0.0,
        }
    }

    /// Loss of one image and its gradient (added into `grads`), with
    /// windows sampled from `rng` (detection losses only).
    pub fn loss_grad<R: Rng + ?Sized>(
        &self,
        p: &[f32],
        x: &FeatureMap,
        gt: &[GtBox],
        sampling: &Sampling,
        rng: &mut R,
        grads: &mut [f32],
    ) -> LossParts {
        let fw = self.forward_train(p, x, gt, sampling, rng);
        self.backward_train(p, &fw, None, grads)
    }
}
