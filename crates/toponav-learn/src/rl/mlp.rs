//! A multilayer perceptron: ReLU hidden layers and a linear output layer,
//! batched over rows, with the parameters in a [`ParamStore`] (names
//! `{prefix}.fc{i}.weight` / `{prefix}.fc{i}.bias`). The Q-networks of both
//! h-DQN levels are such MLPs; the reference one is 64-256-256-7.

use crate::nn::{relu, relu_backward, Linear, ParamStore};
use rand::Rng;

/// The network: layer sizes and one [`Linear`] per pair of sizes.
#[derive(Debug, Clone, PartialEq)]
pub struct Mlp {
    /// Widths from input to output, e.g. `[64, 256, 256, 7]`.
    pub sizes: Vec<usize>,
    /// `sizes.len() - 1` layers; all but the last are followed by ReLU.
    pub layers: Vec<Linear>,
}

/// Activations kept by [`Mlp::forward_cached`] for the backward pass.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MlpCache {
    /// Rows of the batch.
    pub rows: usize,
    /// `acts[0]` is the input, `acts[i]` the output of layer `i - 1`
    /// (after its ReLU for hidden layers); the last one is the network's
    /// output (`rows x outputs`).
    pub acts: Vec<Vec<f32>>,
}

impl MlpCache {
    /// The network's output, `rows x outputs`, row-major.
    pub fn output(&self) -> &[f32] {
        self.acts.last().map(Vec::as_slice).unwrap_or(&[])
    }
}

impl Mlp {
    /// Adds the layers to `store`: `{prefix}.fc0` maps `sizes[0]` inputs to
    /// `sizes[1]`, and so on. Hidden layers get He initialisation, the
    /// output layer PyTorch's uniform one (see [`Linear::new`]).
    ///
    /// Panics when `sizes` has fewer than two entries or a zero width
    /// ([`crate::rl::DqnConfig::validate`] rules both out).
    pub fn new<R: Rng + ?Sized>(
        store: &mut ParamStore,
        prefix: &str,
        sizes: &[usize],
        rng: &mut R,
    ) -> Self {
        assert!(sizes.len() >= 2, "Mlp: needs an input and an output size");
        assert!(sizes.iter().all(|&s| s > 0), "Mlp: zero width");
        let last = sizes.len() - 2;
        let layers = sizes
            .windows(2)
            .enumerate()
            .map(|(i, w)| Linear::new(store, &format!("{prefix}.fc{i}"), w[0], w[1], i < last, rng))
            .collect();
        Self {
            sizes: sizes.to_vec(),
            layers,
        }
    }

    /// Inputs per row.
    pub fn inputs(&self) -> usize {
        self.sizes[0]
    }

    /// Outputs per row (Q-values: one per action).
    pub fn outputs(&self) -> usize {
        self.sizes[self.sizes.len() - 1]
    }

    /// Number of parameters (scalars).
    pub fn param_count(&self) -> usize {
        self.layers.iter().map(|l| l.weight.len + l.bias.len).sum()
    }

    /// Output (`rows x outputs`) of the network with parameters `params`
    /// (a full store vector: the online or the target copy) on `x`
    /// (`rows x inputs`), keeping nothing.
    pub fn forward(&self, params: &[f32], x: &[f32], rows: usize) -> Vec<f32> {
        assert_eq!(x.len(), rows * self.inputs(), "Mlp::forward: input length");
        let mut h = self.layers[0].forward(params, x, rows);
        for layer in &self.layers[1..] {
            relu(&mut h);
            h = layer.forward(params, &h, rows);
        }
        h
    }

    /// [`Mlp::forward`] keeping every activation for [`Mlp::backward`].
    pub fn forward_cached(&self, params: &[f32], x: &[f32], rows: usize) -> MlpCache {
        assert_eq!(x.len(), rows * self.inputs(), "Mlp::forward: input length");
        let mut acts = Vec::with_capacity(self.layers.len() + 1);
        acts.push(x.to_vec());
        let last = self.layers.len() - 1;
        for (i, layer) in self.layers.iter().enumerate() {
            let mut h = layer.forward(params, &acts[i], rows);
            if i < last {
                relu(&mut h);
            }
            acts.push(h);
        }
        MlpCache { rows, acts }
    }

    /// Accumulates into `grads` (same length as `params`) the gradient of a
    /// loss whose derivative with respect to the output is `dout`
    /// (`rows x outputs`). The input gradient is not computed.
    pub fn backward(&self, params: &[f32], grads: &mut [f32], cache: &MlpCache, dout: &[f32]) {
        let rows = cache.rows;
        assert_eq!(
            dout.len(),
            rows * self.outputs(),
            "Mlp::backward: dout length"
        );
        assert_eq!(
            cache.acts.len(),
            self.layers.len() + 1,
            "Mlp::backward: cache"
        );
        let mut dy = dout.to_vec();
        for i in (0..self.layers.len()).rev() {
            let need_dx = i > 0;
            let dx = self.layers[i].backward(params, grads, &cache.acts[i], &dy, rows, need_dx);
            if let Some(mut dx) = dx {
                // acts[i] is the ReLU output of layer i - 1.
                relu_backward(&cache.acts[i], &mut dx);
                dy = dx;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn names_shapes_and_counts() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut s = ParamStore::new();
        let m = Mlp::new(&mut s, "q", &[64, 256, 256, 7], &mut rng);
        assert_eq!(m.param_count(), s.len());
        assert_eq!(s.len(), 64 * 256 + 256 + 256 * 256 + 256 + 256 * 7 + 7);
        assert_eq!(s.entry("q.fc2.weight").unwrap().shape, vec![7, 256]);
        assert_eq!(s.entry("q.fc0.bias").unwrap().shape, vec![256]);
        let x: Vec<f32> = (0..3 * 64).map(|i| (i as f32 * 0.1).sin()).collect();
        let a = m.forward(&s.data, &x, 3);
        let c = m.forward_cached(&s.data, &x, 3);
        assert_eq!(a.as_slice(), c.output());
        assert_eq!(a.len(), 21);
    }

    #[test]
    fn gradient_matches_finite_differences() {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let mut s = ParamStore::new();
        let m = Mlp::new(&mut s, "q", &[5, 8, 6, 3], &mut rng);
        let rows = 4;
        let x: Vec<f32> = (0..rows * 5).map(|i| (i as f32 * 0.73).sin()).collect();
        let r: Vec<f32> = (0..rows * 3).map(|i| (i as f32 * 1.31).cos()).collect();
        let loss = |p: &[f32]| -> f64 {
            let y = m.forward(p, &x, rows);
            y.iter().zip(&r).map(|(a, b)| (a * b) as f64).sum()
        };
        let mut g = s.zeros();
        let cache = m.forward_cached(&s.data, &x, rows);
        m.backward(&s.data, &mut g, &cache, &r);
        let eps = 1e-3f32;
        for i in (0..s.len()).step_by(3) {
            let mut p = s.data.clone();
            p[i] += eps;
            let up = loss(&p);
            p[i] -= 2.0 * eps;
            let dn = loss(&p);
            let num = (up - dn) / (2.0 * eps as f64);
            let err = (num - g[i] as f64).abs() / (num.abs() + g[i].abs() as f64 + 1e-2);
            assert!(err < 0.02, "param {i}: numeric {num} analytic {}", g[i]);
        }
    }
}
