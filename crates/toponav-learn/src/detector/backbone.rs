//! The detector's backbone: a residual network whose feature map CBAM
//! refines (per block or once at the end, see [`CbamPlacement`]).

use super::config::{Arch, CbamPlacement, DetectorConfig};
use crate::nn::{
    relu, relu_backward, BlockCache, Cbam, CbamCache, Conv2d, ConvCache, FeatureMap, MaxPool2d,
    ParamStore, ResBlock,
};
use rand::Rng;

/// Stem, optional max-pool, residual blocks, optional final CBAM.
#[derive(Debug, Clone, PartialEq)]
pub struct Backbone {
    /// First convolution (3 -> stem width), strided.
    pub stem: Conv2d,
    /// Max-pool after the stem (ResNet-50 only).
    pub pool: Option<MaxPool2d>,
    /// Residual blocks in order.
    pub blocks: Vec<ResBlock>,
    /// CBAM on the final feature map ([`CbamPlacement::Final`]).
    pub final_cbam: Option<Cbam>,
    /// Total stride: input pixels per feature cell.
    pub stride: usize,
    /// Channels of the output feature map.
    pub channels: usize,
}

/// Forward values kept for the backward pass.
#[derive(Debug, Clone, Default)]
pub struct BackboneCache {
    stem: ConvCache,
    stem_out: FeatureMap,
    pool_at: Vec<u32>,
    blocks: Vec<BlockCache>,
    cbam: CbamCache,
}

impl Backbone {
    /// Builds the backbone's tensors into `store`.
    pub fn new<R: Rng + ?Sized>(cfg: &DetectorConfig, store: &mut ParamStore, rng: &mut R) -> Self {
        let per_block = (cfg.cbam == CbamPlacement::EveryBlock).then_some(cfg.cbam_reduction);
        let mut blocks = Vec::new();
        match cfg.arch {
            Arch::Small => {
                let w0 = cfg.widths[0];
                let stem = Conv2d::new(store, "backbone.stem", 3, w0, 3, 2, 1, rng);
                let mut cin = w0;
                for (i, &w) in cfg.widths.iter().enumerate() {
                    let stride = if i == 0 { 1 } else { 2 };
                    let name = format!("backbone.stage{i}.block0");
                    blocks.push(ResBlock::basic(
                        store, &name, cin, w, stride, per_block, rng,
                    ));
                    cin = w;
                }
                Self::finish(
                    cfg,
                    store,
                    stem,
                    None,
                    blocks,
                    1 << cfg.widths.len(),
                    cin,
                    rng,
                )
            }
            Arch::Resnet50 => {
                let stem = Conv2d::new(store, "backbone.stem", 3, 64, 7, 2, 3, rng);
                let pool = MaxPool2d {
                    k: 3,
                    stride: 2,
                    pad: 1,
                };
                let mut cin = 64;
                for (s, (&n, &mid)) in [3usize, 4, 6, 3]
                    .iter()
                    .zip(&[64usize, 128, 256, 512])
                    .enumerate()
                {
                    for b in 0..n {
                        let stride = if s > 0 && b == 0 { 2 } else { 1 };
                        let name = format!("backbone.stage{s}.block{b}");
                        blocks.push(ResBlock::bottleneck(
                            store, &name, cin, mid, stride, per_block, rng,
                        ));
                        cin = 4 * mid;
                    }
                }
                Self::finish(cfg, store, stem, Some(pool), blocks, 32, cin, rng)
            }
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn finish<R: Rng + ?Sized>(
        cfg: &DetectorConfig,
        store: &mut ParamStore,
        stem: Conv2d,
        pool: Option<MaxPool2d>,
        blocks: Vec<ResBlock>,
        stride: usize,
        channels: usize,
        rng: &mut R,
    ) -> Self {
        let final_cbam = (cfg.cbam == CbamPlacement::Final)
            .then(|| Cbam::new(store, "backbone.cbam", channels, cfg.cbam_reduction, rng));
        Self {
            stem,
            pool,
            blocks,
            final_cbam,
            stride,
            channels,
        }
    }

    /// Image (3 x H x W, values about [-0.5, 0.5]) to the refined feature map.
    pub fn forward(&self, p: &[f32], x: &FeatureMap, cache: &mut BackboneCache) -> FeatureMap {
        let mut h = self.stem.forward(p, x, &mut cache.stem);
        relu(&mut h.data);
        cache.stem_out = h.clone();
        if let Some(pool) = &self.pool {
            h = pool.forward(&h, &mut cache.pool_at);
        }
        cache
            .blocks
            .resize_with(self.blocks.len(), Default::default);
        for (b, c) in self.blocks.iter().zip(cache.blocks.iter_mut()) {
            h = b.forward(p, &h, c);
        }
        if let Some(cb) = &self.final_cbam {
            h = cb.forward(p, &h, &mut cache.cbam);
        }
        h
    }

    /// Backward pass from the gradient of the feature map (the input
    /// gradient is not needed and not computed past the stem).
    pub fn backward(&self, p: &[f32], g: &mut [f32], cache: &BackboneCache, dy: &FeatureMap) {
        let mut d = dy.clone();
        if let Some(cb) = &self.final_cbam {
            d = cb.backward(p, g, &cache.cbam, &d);
        }
        for (b, c) in self.blocks.iter().zip(&cache.blocks).rev() {
            d = b.backward(p, g, c, &d);
        }
        if self.pool.is_some() {
            let s = &cache.stem_out;
            d = MaxPool2d::backward((s.c, s.h, s.w), &cache.pool_at, &d);
        }
        relu_backward(&cache.stem_out.data, &mut d.data);
        let _ = self.stem.backward(p, g, &cache.stem, &d);
    }

    /// Feature-map rows and columns for an input of `h x w` pixels.
    pub fn out_hw(&self, h: usize, w: usize) -> (usize, usize) {
        let (mut h, mut w) = self.stem.out_hw(h, w);
        if let Some(pool) = &self.pool {
            (h, w) = pool.out_hw(h, w);
        }
        for b in &self.blocks {
            let c = &b.convs[0];
            (h, w) = c.out_hw(h, w);
            if b.convs.len() == 3 {
                (h, w) = b.convs[1].out_hw(h, w);
            }
        }
        (h, w)
    }
}
