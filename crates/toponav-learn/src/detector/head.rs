//! The ROI head: max ROI pooling of each window on the refined feature map
//! into `bins` cells, a fully connected layer giving `f_ROI` (the node
//! feature), and from it the classifier logit (`P_ROI = sigmoid`) and the
//! box regression.

use crate::nn::{relu, relu_backward, FeatureMap, Linear, ParamStore};
use rand::Rng;

/// Feature cells of one pooling bin: rows `y0..y1`, columns `x0..x1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Bin {
    /// First row.
    pub y0: u16,
    /// One past the last row.
    pub y1: u16,
    /// First column.
    pub x0: u16,
    /// One past the last column.
    pub x1: u16,
}

/// The head's layers.
#[derive(Debug, Clone, PartialEq)]
pub struct RoiHead {
    /// Bins per window (rows x columns).
    pub bins: [usize; 2],
    /// Feature channels.
    pub channels: usize,
    /// Pooled ROI -> `f_ROI` (ReLU).
    pub fc: Linear,
    /// `f_ROI` -> classifier logit.
    pub cls: Linear,
    /// `f_ROI` -> box regression `(tx, ty, tw, th)`.
    pub reg: Linear,
}

/// Forward values for a set of windows.
#[derive(Debug, Clone, Default)]
pub struct HeadOut {
    /// Windows evaluated (rows of the outputs).
    pub rows: usize,
    /// Pooled inputs, `rows x (channels * bins)`.
    pub pooled: Vec<f32>,
    /// Flat feature-map index of each pooled maximum.
    pub argmax: Vec<u32>,
    /// `f_ROI`, `rows x feature_len`.
    pub f_roi: Vec<f32>,
    /// Classifier logits, `rows`.
    pub logits: Vec<f32>,
    /// Box regression, `rows x 4`.
    pub reg: Vec<f32>,
}

impl RoiHead {
    /// Adds `head.fc`, `head.cls`, `head.reg` to `store`.
    pub fn new<R: Rng + ?Sized>(
        store: &mut ParamStore,
        channels: usize,
        bins: [usize; 2],
        feature_len: usize,
        rng: &mut R,
    ) -> Self {
        let d = channels * bins[0] * bins[1];
        Self {
            bins,
            channels,
            fc: Linear::new(store, "head.fc", d, feature_len, true, rng),
            cls: Linear::new(store, "head.cls", feature_len, 1, false, rng),
            reg: Linear::new(store, "head.reg", feature_len, 4, false, rng),
        }
    }

    /// Pooling bins of a pixel window on a feature map of `fh x fw` cells
    /// with `stride` pixels per cell (every bin has at least one cell).
    pub fn bins_of(&self, win: &[f32; 4], stride: usize, fh: usize, fw: usize) -> Vec<Bin> {
        let s = stride as f32;
        let span = |a: f32, b: f32, n: usize| {
            let lo = ((a / s).floor().max(0.0) as usize).min(n - 1);
            let hi = ((b / s).ceil() as usize).clamp(lo + 1, n);
            (lo, hi)
        };
        let (cx0, cx1) = span(win[0], win[2], fw);
        let (cy0, cy1) = span(win[1], win[3], fh);
        let cut = |lo: usize, hi: usize, k: usize, i: usize| {
            let len = (hi - lo) as f32;
            let a = lo + (i as f32 * len / k as f32).floor() as usize;
            let b = lo + ((i + 1) as f32 * len / k as f32).ceil() as usize;
            (a.min(hi - 1), b.clamp(a.min(hi - 1) + 1, hi))
        };
        let mut out = Vec::with_capacity(self.bins[0] * self.bins[1]);
        for by in 0..self.bins[0] {
            let (y0, y1) = cut(cy0, cy1, self.bins[0], by);
            for bx in 0..self.bins[1] {
                let (x0, x1) = cut(cx0, cx1, self.bins[1], bx);
                out.push(Bin {
                    y0: y0 as u16,
                    y1: y1 as u16,
                    x0: x0 as u16,
                    x1: x1 as u16,
                });
            }
        }
        out
    }

    /// Runs the head on the windows whose bins are given.
    pub fn forward(&self, p: &[f32], f: &FeatureMap, windows: &[&[Bin]]) -> HeadOut {
        let nb = self.bins[0] * self.bins[1];
        let d = self.channels * nb;
        let rows = windows.len();
        let mut pooled = vec![0.0; rows * d];
        let mut argmax = vec![0u32; rows * d];
        let plane = f.plane();
        for (r, bins) in windows.iter().enumerate() {
            for c in 0..self.channels {
                let base = c * plane;
                for (bi, b) in bins.iter().enumerate() {
                    let (mut best, mut at) = (f32::NEG_INFINITY, base);
                    for y in b.y0 as usize..b.y1 as usize {
                        let row = base + y * f.w;
                        for x in b.x0 as usize..b.x1 as usize {
                            let v = f.data[row + x];
                            if v > best {
                                best = v;
                                at = row + x;
                            }
                        }
                    }
                    let k = r * d + c * nb + bi;
                    pooled[k] = best;
                    argmax[k] = at as u32;
                }
            }
        }
        let (f_roi, logits, reg) = self.layers(p, &pooled, rows);
        HeadOut {
            rows,
            pooled,
            argmax,
            f_roi,
            logits,
            reg,
        }
    }

    /// The fully connected layers on `rows` pooled inputs: `f_ROI`
    /// (after its ReLU), the classifier logits and the box regression.
    pub fn layers(&self, p: &[f32], pooled: &[f32], rows: usize) -> (Vec<f32>, Vec<f32>, Vec<f32>) {
        let mut f_roi = self.fc.forward(p, pooled, rows);
        relu(&mut f_roi);
        let logits = self.cls.forward(p, &f_roi, rows);
        let reg = self.reg.forward(p, &f_roi, rows);
        (f_roi, logits, reg)
    }

    /// Backward pass from the logit and regression gradients (plus an
    /// optional gradient on `f_ROI` itself, from the embedding loss); accumulates
    /// parameter gradients and returns the feature-map gradient.
    #[allow(clippy::too_many_arguments)]
    pub fn backward(
        &self,
        p: &[f32],
        g: &mut [f32],
        out: &HeadOut,
        dlogits: &[f32],
        dreg: &[f32],
        df_extra: Option<&[f32]>,
        fshape: (usize, usize, usize),
    ) -> FeatureMap {
        let rows = out.rows;
        let mut df = self
            .cls
            .backward(p, g, &out.f_roi, dlogits, rows, true)
            .unwrap_or_default();
        let df2 = self
            .reg
            .backward(p, g, &out.f_roi, dreg, rows, true)
            .unwrap_or_default();
        for (a, b) in df.iter_mut().zip(&df2) {
            *a += b;
        }
        if let Some(e) = df_extra {
            for (a, b) in df.iter_mut().zip(e) {
                *a += b;
            }
        }
        relu_backward(&out.f_roi, &mut df);
        let dpooled = self
            .fc
            .backward(p, g, &out.pooled, &df, rows, true)
            .unwrap_or_default();
        let mut dmap = FeatureMap::zeros(fshape.0, fshape.1, fshape.2);
        for (v, &i) in dpooled.iter().zip(&out.argmax) {
            dmap.data[i as usize] += v;
        }
        dmap
    }
}
