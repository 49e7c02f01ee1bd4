//! CBAM, the Convolutional Block Attention Module (Woo et al., ECCV 2018),
//! as the paper uses it to refine the backbone's features (Sec. III-B):
//!
//! 1. channel attention `M_c = sigmoid(MLP(AvgPool(F)) + MLP(MaxPool(F)))`
//!    (one MLP shared by both pooled vectors, hidden width `C / r`),
//!    `F' = M_c * F`;
//! 2. spatial attention `M_s = sigmoid(conv7x7([AvgPool_c(F'); MaxPool_c(F')]))`,
//!    `F'' = M_s * F'`.

use super::conv::{Conv2d, ConvCache};
use super::map::{relu, relu_backward, sigmoid, FeatureMap};
use super::params::ParamStore;
use super::Linear;
use rand::Rng;

/// The module's layers.
#[derive(Debug, Clone, PartialEq)]
pub struct Cbam {
    /// Channels.
    pub c: usize,
    /// Shared MLP, first layer `C -> C/r`.
    pub fc1: Linear,
    /// Shared MLP, second layer `C/r -> C`.
    pub fc2: Linear,
    /// Spatial attention convolution, 2 -> 1 channels, 7x7.
    pub spatial: Conv2d,
}

/// Forward values kept for the backward pass.
#[derive(Debug, Clone, Default)]
pub struct CbamCache {
    x: FeatureMap,
    /// Rows: [avg; max] pooled vectors (2 x C).
    pooled: Vec<f32>,
    max_at: Vec<u32>,
    hidden: Vec<f32>,
    /// Channel attention `M_c`.
    mc: Vec<f32>,
    x1: FeatureMap,
    cmax_at: Vec<u32>,
    conv: ConvCache,
    /// Spatial attention `M_s`.
    ms: Vec<f32>,
}

#[allow(clippy::needless_range_loop)] // index loops mirror the equations
impl Cbam {
    /// Adds `{name}.mlp1`, `{name}.mlp2`, `{name}.spatial` to `store`;
    /// `reduction` is Woo et al.'s `r` (16 in their paper); the hidden width
    /// is at least 4.
    pub fn new<R: Rng + ?Sized>(
        store: &mut ParamStore,
        name: &str,
        c: usize,
        reduction: usize,
        rng: &mut R,
    ) -> Self {
        let hidden = (c / reduction.max(1)).max(4);
        Self {
            c,
            fc1: Linear::new(store, &format!("{name}.mlp1"), c, hidden, true, rng),
            fc2: Linear::new(store, &format!("{name}.mlp2"), hidden, c, false, rng),
            spatial: Conv2d::new(store, &format!("{name}.spatial"), 2, 1, 7, 1, 3, rng),
        }
    }

    /// Forward pass.
    pub fn forward(&self, p: &[f32], x: &FeatureMap, cache: &mut CbamCache) -> FeatureMap {
        let (c, n) = (x.c, x.plane());
        // Channel attention.
        let mut pooled = vec![0.0; 2 * c];
        let mut max_at = vec![0u32; c];
        for ch in 0..c {
            let plane = &x.data[ch * n..(ch + 1) * n];
            pooled[ch] = plane.iter().sum::<f32>() / n as f32;
            let (mut best, mut at) = (f32::NEG_INFINITY, 0);
            for (i, &v) in plane.iter().enumerate() {
                if v > best {
                    best = v;
                    at = i;
                }
            }
            pooled[c + ch] = best;
            max_at[ch] = at as u32;
        }
        let mut hidden = self.fc1.forward(p, &pooled, 2);
        relu(&mut hidden);
        let out = self.fc2.forward(p, &hidden, 2);
        let mc: Vec<f32> = (0..c).map(|ch| sigmoid(out[ch] + out[c + ch])).collect();
        let mut x1 = x.clone();
        for ch in 0..c {
            x1.data[ch * n..(ch + 1) * n]
                .iter_mut()
                .for_each(|v| *v *= mc[ch]);
        }
        // Spatial attention.
        let mut desc = FeatureMap::zeros(2, x.h, x.w);
        let mut cmax_at = vec![0u32; n];
        for i in 0..n {
            let (mut s, mut best, mut at) = (0.0, f32::NEG_INFINITY, 0);
            for ch in 0..c {
                let v = x1.data[ch * n + i];
                s += v;
                if v > best {
                    best = v;
                    at = ch;
                }
            }
            desc.data[i] = s / c as f32;
            desc.data[n + i] = best;
            cmax_at[i] = at as u32;
        }
        let z = self.spatial.forward(p, &desc, &mut cache.conv);
        let ms: Vec<f32> = z.data.iter().map(|&v| sigmoid(v)).collect();
        let mut y = x1.clone();
        for ch in 0..c {
            for (v, m) in y.data[ch * n..(ch + 1) * n].iter_mut().zip(&ms) {
                *v *= m;
            }
        }
        cache.x = x.clone();
        cache.pooled = pooled;
        cache.max_at = max_at;
        cache.hidden = hidden;
        cache.mc = mc;
        cache.x1 = x1;
        cache.cmax_at = cmax_at;
        cache.ms = ms;
        y
    }

    /// Backward pass; accumulates parameter gradients, returns `dF`.
    pub fn backward(
        &self,
        p: &[f32],
        g: &mut [f32],
        cache: &CbamCache,
        dy: &FeatureMap,
    ) -> FeatureMap {
        let x = &cache.x;
        let (c, n) = (x.c, x.plane());
        // Through y = x1 * ms.
        let mut dx1 = dy.clone();
        let mut dms = vec![0.0; n];
        for ch in 0..c {
            let rows = ch * n..(ch + 1) * n;
            for (i, (d, &v)) in dx1.data[rows.clone()]
                .iter_mut()
                .zip(&cache.x1.data[rows])
                .enumerate()
            {
                dms[i] += *d * v;
                *d *= cache.ms[i];
            }
        }
        let dz = FeatureMap::from_vec(
            1,
            x.h,
            x.w,
            dms.iter()
                .zip(&cache.ms)
                .map(|(d, m)| d * m * (1.0 - m))
                .collect(),
        );
        let ddesc = self.spatial.backward(p, g, &cache.conv, &dz);
        for i in 0..n {
            let davg = ddesc.data[i] / c as f32;
            for ch in 0..c {
                dx1.data[ch * n + i] += davg;
            }
            dx1.data[cache.cmax_at[i] as usize * n + i] += ddesc.data[n + i];
        }
        // Through x1 = x * mc.
        let mut dx = dx1.clone();
        let mut dmc = vec![0.0; c];
        for ch in 0..c {
            let rows = ch * n..(ch + 1) * n;
            let mut s = 0.0;
            for (d, &v) in dx.data[rows.clone()].iter_mut().zip(&x.data[rows]) {
                s += *d * v;
                *d *= cache.mc[ch];
            }
            dmc[ch] = s;
        }
        let da: Vec<f32> = dmc
            .iter()
            .zip(&cache.mc)
            .map(|(d, m)| d * m * (1.0 - m))
            .collect();
        // Both MLP rows (avg, max) get the same output gradient.
        let mut dout = da.clone();
        dout.extend_from_slice(&da);
        let mut dhidden = self
            .fc2
            .backward(p, g, &cache.hidden, &dout, 2, true)
            .unwrap_or_default();
        relu_backward(&cache.hidden, &mut dhidden);
        let dpooled = self
            .fc1
            .backward(p, g, &cache.pooled, &dhidden, 2, true)
            .unwrap_or_default();
        for ch in 0..c {
            let davg = dpooled[ch] / n as f32;
            dx.data[ch * n..(ch + 1) * n]
                .iter_mut()
                .for_each(|v| *v += davg);
            dx.data[ch * n + cache.max_at[ch] as usize] += dpooled[c + ch];
        }
        dx
    }
}
