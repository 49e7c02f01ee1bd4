//! Residual blocks (He et al., 2016) with optional CBAM on the residual
//! branch, where Woo et al. put it (before the addition).
//!
//! Simplification: no batch normalisation. The branch is scaled by a
//! learned scalar initialised to zero (SkipInit, De and Smith, 2020), which
//! trains deep residual networks without normalisation and keeps inference
//! identical in training and deployment (batches of one image on a robot).

use super::cbam::{Cbam, CbamCache};
use super::conv::{Conv2d, ConvCache};
use super::map::{relu, relu_backward, FeatureMap};
use super::params::{Init, ParamRef, ParamStore};
use rand::Rng;

/// Basic (two 3x3 convolutions) or bottleneck (1x1, 3x3, 1x1 with 4x
/// expansion) residual block.
#[derive(Debug, Clone, PartialEq)]
pub struct ResBlock {
    /// Residual branch convolutions, ReLU between them.
    pub convs: Vec<Conv2d>,
    /// 1x1 projection of the shortcut when the shape changes.
    pub proj: Option<Conv2d>,
    /// Attention on the branch output.
    pub cbam: Option<Cbam>,
    /// SkipInit branch scale (one scalar).
    pub alpha: ParamRef,
}

/// Forward values kept for the backward pass.
#[derive(Debug, Clone, Default)]
pub struct BlockCache {
    x: FeatureMap,
    convs: Vec<ConvCache>,
    /// Output of every branch convolution after its ReLU (the last without).
    acts: Vec<FeatureMap>,
    cbam: CbamCache,
    /// Branch output before the alpha scale.
    branch: FeatureMap,
    proj: ConvCache,
    /// Block output (after the final ReLU).
    y: FeatureMap,
}

impl ResBlock {
    /// A basic block `cin -> cout` with the first convolution strided.
    #[allow(clippy::too_many_arguments)]
    pub fn basic<R: Rng + ?Sized>(
        store: &mut ParamStore,
        name: &str,
        cin: usize,
        cout: usize,
        stride: usize,
        cbam: Option<usize>,
        rng: &mut R,
    ) -> Self {
        let convs = vec![
            Conv2d::new(
                store,
                &format!("{name}.conv1"),
                cin,
                cout,
                3,
                stride,
                1,
                rng,
            ),
            Conv2d::new(store, &format!("{name}.conv2"), cout, cout, 3, 1, 1, rng),
        ];
        Self::finish(store, name, cin, cout, stride, convs, cbam, rng)
    }

    /// A bottleneck block `cin -> 4 * mid` (ResNet-50's block).
    #[allow(clippy::too_many_arguments)]
    pub fn bottleneck<R: Rng + ?Sized>(
        store: &mut ParamStore,
        name: &str,
        cin: usize,
        mid: usize,
        stride: usize,
        cbam: Option<usize>,
        rng: &mut R,
    ) -> Self {
        let cout = 4 * mid;
        let convs = vec![
            Conv2d::new(store, &format!("{name}.conv1"), cin, mid, 1, 1, 0, rng),
            Conv2d::new(store, &format!("{name}.conv2"), mid, mid, 3, stride, 1, rng),
            Conv2d::new(store, &format!("{name}.conv3"), mid, cout, 1, 1, 0, rng),
        ];
        Self::finish(store, name, cin, cout, stride, convs, cbam, rng)
    }

    #[allow(clippy::too_many_arguments)]
    fn finish<R: Rng + ?Sized>(
        store: &mut ParamStore,
        name: &str,
        cin: usize,
        cout: usize,
        stride: usize,
        convs: Vec<Conv2d>,
        cbam: Option<usize>,
        rng: &mut R,
    ) -> Self {
        let proj = (cin != cout || stride != 1)
            .then(|| Conv2d::new(store, &format!("{name}.proj"), cin, cout, 1, stride, 0, rng));
        let cbam = cbam.map(|r| Cbam::new(store, &format!("{name}.cbam"), cout, r, rng));
        let alpha = store.add(format!("{name}.alpha"), &[1], Init::Zeros, rng);
        Self {
            convs,
            proj,
            cbam,
            alpha,
        }
    }

    /// Output channels.
    pub fn cout(&self) -> usize {
        self.convs.last().map(|c| c.cout).unwrap_or(0)
    }

    /// Forward pass.
    pub fn forward(&self, p: &[f32], x: &FeatureMap, cache: &mut BlockCache) -> FeatureMap {
        cache.convs.resize_with(self.convs.len(), Default::default);
        cache.acts.clear();
        let mut h = x.clone();
        let last = self.convs.len() - 1;
        for (i, conv) in self.convs.iter().enumerate() {
            h = conv.forward(p, &h, &mut cache.convs[i]);
            if i < last {
                relu(&mut h.data);
            }
            cache.acts.push(h.clone());
        }
        if let Some(cb) = &self.cbam {
            h = cb.forward(p, &h, &mut cache.cbam);
        }
        let a = self.alpha.of(p)[0];
        let mut y = match &self.proj {
            Some(pr) => pr.forward(p, x, &mut cache.proj),
            None => x.clone(),
        };
        for (o, b) in y.data.iter_mut().zip(&h.data) {
            *o += a * b;
        }
        relu(&mut y.data);
        cache.x = x.clone();
        cache.branch = h;
        cache.y = y.clone();
        y
    }

    /// Backward pass; accumulates parameter gradients, returns `dx`.
    pub fn backward(
        &self,
        p: &[f32],
        g: &mut [f32],
        cache: &BlockCache,
        dy: &FeatureMap,
    ) -> FeatureMap {
        let mut d = dy.clone();
        relu_backward(&cache.y.data, &mut d.data);
        let a = self.alpha.of(p)[0];
        self.alpha.of_mut(g)[0] += d
            .data
            .iter()
            .zip(&cache.branch.data)
            .map(|(x, y)| x * y)
            .sum::<f32>();
        let mut dx = match &self.proj {
            Some(pr) => pr.backward(p, g, &cache.proj, &d),
            None => d.clone(),
        };
        let mut db = d;
        db.data.iter_mut().for_each(|v| *v *= a);
        if let Some(cb) = &self.cbam {
            db = cb.backward(p, g, &cache.cbam, &db);
        }
        let last = self.convs.len() - 1;
        for i in (0..self.convs.len()).rev() {
            if i < last {
                relu_backward(&cache.acts[i].data, &mut db.data);
            }
            db = self.convs[i].backward(p, g, &cache.convs[i], &db);
        }
        for (o, v) in dx.data.iter_mut().zip(&db.data) {
            *o += v;
        }
        dx
    }
}
