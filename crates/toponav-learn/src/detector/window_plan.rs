//! Inference over every sliding window without repeated work.
//!
//! Many windows share their pooling bins (windows clipped at the image
//! edge, or narrower than a feature cell, land on the same cells), and
//! many bins share one rectangle of feature cells. With the default
//! layout, 640 windows have only 184 distinct sets of bins and their 2,560
//! bins only 400 distinct rectangles. The plan max-pools each distinct
//! rectangle once and runs the fully connected layers once per distinct
//! set of bins; every window then reads the outputs of its set.
//!
//! The outputs equal [`RoiHead::forward`] over every window bit for bit:
//! each rectangle's cells are visited in the same order with the same
//! comparison, and the GEMM computes each row from that row alone (tested
//! below).

use super::head::{Bin, HeadOut, RoiHead};
use crate::nn::FeatureMap;
use std::collections::HashMap;

/// The distinct rectangles and bin sets of a fixed list of windows.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct WindowPlan {
    /// Distinct rectangles of feature cells, in order of first use.
    rects: Vec<Bin>,
    /// Per distinct set, its bins as indices into `rects` (`bins_per_set`
    /// entries each, in the head's bin order).
    set_rects: Vec<u32>,
    /// Bins per window.
    bins_per_set: usize,
    /// Per window, the index of its distinct set.
    set_of: Vec<u32>,
}

impl WindowPlan {
    /// The plan of windows given by their bins (every window has the same
    /// number of bins).
    pub fn new(bins: &[Vec<Bin>]) -> Self {
        let bins_per_set = bins.first().map_or(0, Vec::len);
        let mut rect_index: HashMap<Bin, u32> = HashMap::new();
        let mut set_index: HashMap<&[Bin], u32> = HashMap::new();
        let mut plan = Self {
            bins_per_set,
            ..Self::default()
        };
        for window in bins {
            assert_eq!(window.len(), bins_per_set, "WindowPlan: uneven bins");
            let next = set_index.len() as u32;
            let set = *set_index.entry(window.as_slice()).or_insert(next);
            if set == next {
                for b in window {
                    let next_rect = plan.rects.len() as u32;
                    let r = *rect_index.entry(*b).or_insert(next_rect);
                    if r == next_rect {
                        plan.rects.push(*b);
                    }
                    plan.set_rects.push(r);
                }
            }
            plan.set_of.push(set);
        }
        plan
    }

    /// Windows the plan covers.
    pub fn windows(&self) -> usize {
        self.set_of.len()
    }

    /// Distinct sets of bins (rows the fully connected layers run on).
    pub fn distinct_sets(&self) -> usize {
        self.set_rects.len() / self.bins_per_set.max(1)
    }

    /// Distinct rectangles of feature cells (max-pooled once each).
    pub fn distinct_rects(&self) -> usize {
        self.rects.len()
    }

    /// The distinct set whose outputs window `w` reads (a row of
    /// [`WindowPlan::forward`]'s result).
    pub fn set_of(&self, w: usize) -> usize {
        self.set_of[w] as usize
    }

    /// Runs the head once per distinct set: the result has
    /// [`WindowPlan::distinct_sets`] rows and no argmax (inference only).
    pub fn forward(&self, head: &RoiHead, p: &[f32], f: &FeatureMap) -> HeadOut {
        let channels = head.channels;
        let plane = f.plane();
        let mut maxima = vec![0.0f32; self.rects.len() * channels];
        for (r, b) in self.rects.iter().enumerate() {
            for c in 0..channels {
                let base = c * plane;
                let mut best = f32::NEG_INFINITY;
                for y in b.y0 as usize..b.y1 as usize {
                    let row = &f.data[base + y * f.w..base + (y + 1) * f.w];
                    for &v in &row[b.x0 as usize..b.x1 as usize] {
                        if v > best {
                            best = v;
                        }
                    }
                }
                maxima[r * channels + c] = best;
            }
        }
        let nb = self.bins_per_set;
        let d = channels * nb;
        let rows = self.distinct_sets();
        let mut pooled = vec![0.0f32; rows * d];
        for (s, rects) in self.set_rects.chunks_exact(nb.max(1)).enumerate() {
            let out = &mut pooled[s * d..(s + 1) * d];
            for (bi, &r) in rects.iter().enumerate() {
                let m = &maxima[r as usize * channels..(r as usize + 1) * channels];
                for (c, &v) in m.iter().enumerate() {
                    out[c * nb + bi] = v;
                }
            }
        }
        let (f_roi, logits, reg) = head.layers(p, &pooled, rows);
        HeadOut {
            rows,
            pooled,
            argmax: Vec::new(),
            f_roi,
            logits,
            reg,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::detector::{CbamPlacement, DetectorConfig, DetectorModel};
    use crate::nn::FeatureMap;

    fn image(seed: u32) -> Vec<u8> {
        (0..128 * 64 * 3)
            .map(|i: u32| (i.wrapping_mul(37).wrapping_add(seed * 101) % 251) as u8)
            .collect()
    }

    #[test]
    fn default_layout_shares_most_of_its_work() {
        let m = DetectorModel::new(&DetectorConfig::default()).unwrap();
        let plan = WindowPlan::new(&m.bins);
        assert_eq!(plan.windows(), m.windows.len());
        assert!(plan.distinct_sets() * 2 < plan.windows(), "{plan:?}");
        // 4 bins per window: far fewer rectangles than bins.
        assert!(plan.distinct_rects() < plan.windows(), "{plan:?}");
    }

    #[test]
    fn equals_the_per_window_forward_bit_for_bit() {
        for cbam in [CbamPlacement::Final, CbamPlacement::None] {
            let cfg = DetectorConfig {
                cbam,
                ..Default::default()
            };
            let m = DetectorModel::new(&cfg).unwrap();
            let plan = WindowPlan::new(&m.bins);
            for seed in 0..3 {
                let x: FeatureMap = m.input(&image(seed)).unwrap();
                let f = m
                    .backbone
                    .forward(&m.store.data, &x, &mut Default::default());
                let all: Vec<&[Bin]> = m.bins.iter().map(|b| b.as_slice()).collect();
                let want = m.head.forward(&m.store.data, &f, &all);
                let got = plan.forward(&m.head, &m.store.data, &f);
                let fl = cfg.feature_len;
                for w in 0..plan.windows() {
                    let s = plan.set_of(w);
                    assert_eq!(want.logits[w].to_bits(), got.logits[s].to_bits());
                    for k in 0..4 {
                        assert_eq!(want.reg[w * 4 + k].to_bits(), got.reg[s * 4 + k].to_bits());
                    }
                    let (a, b) = (&want.f_roi[w * fl..][..fl], &got.f_roi[s * fl..][..fl]);
                    assert!(a.iter().zip(b).all(|(u, v)| u.to_bits() == v.to_bits()));
                }
            }
        }
    }

    #[test]
    fn a_reused_cache_detects_what_a_fresh_one_does() {
        let cfg = DetectorConfig {
            score_threshold: 0.0,
            ..Default::default()
        };
        let m = DetectorModel::new(&cfg).unwrap();
        let mut cache = Default::default();
        for seed in [4, 5, 4] {
            let x = m.input(&image(seed)).unwrap();
            let fresh = m.detect(&x);
            assert!(!fresh.is_empty());
            assert_eq!(m.detect_in(&x, &mut cache), fresh, "seed {seed}");
        }
    }
}
