//! Fully connected layer over a batch of rows: `Y = X W^T + b`.

use super::gemm::sgemm;
use super::params::{Init, ParamRef, ParamStore};
use rand::Rng;

/// A linear layer.
#[derive(Debug, Clone, PartialEq)]
pub struct Linear {
    /// Inputs per row.
    pub inputs: usize,
    /// Outputs per row.
    pub outputs: usize,
    /// Weights `outputs x inputs`.
    pub weight: ParamRef,
    /// Bias `outputs`.
    pub bias: ParamRef,
}

impl Linear {
    /// Adds `{name}.weight` (He init when `relu_after`, else PyTorch's
    /// uniform) and `{name}.bias` (zeros) to `store`.
    pub fn new<R: Rng + ?Sized>(
        store: &mut ParamStore,
        name: &str,
        inputs: usize,
        outputs: usize,
        relu_after: bool,
        rng: &mut R,
    ) -> Self {
        let init = if relu_after {
            Init::He { fan_in: inputs }
        } else {
            Init::Uniform { fan_in: inputs }
        };
        let weight = store.add(format!("{name}.weight"), &[outputs, inputs], init, rng);
        let bias = store.add(format!("{name}.bias"), &[outputs], Init::Zeros, rng);
        Self {
            inputs,
            outputs,
            weight,
            bias,
        }
    }

    /// `rows x outputs` from `rows x inputs`.
    pub fn forward(&self, params: &[f32], x: &[f32], rows: usize) -> Vec<f32> {
        let mut y = Vec::with_capacity(rows * self.outputs);
        let b = self.bias.of(params);
        for _ in 0..rows {
            y.extend_from_slice(b);
        }
        sgemm(
            rows,
            self.inputs,
            self.outputs,
            1.0,
            x,
            false,
            self.weight.of(params),
            true,
            1.0,
            &mut y,
        );
        y
    }

    /// Accumulates parameter gradients; returns `dX` (`rows x inputs`)
    /// when `need_dx`.
    pub fn backward(
        &self,
        params: &[f32],
        grads: &mut [f32],
        x: &[f32],
        dy: &[f32],
        rows: usize,
        need_dx: bool,
    ) -> Option<Vec<f32>> {
        // dW += dY^T X
        sgemm(
            self.outputs,
            rows,
            self.inputs,
            1.0,
            dy,
            true,
            x,
            false,
            1.0,
            self.weight.of_mut(grads),
        );
        let db = self.bias.of_mut(grads);
        for row in dy.chunks_exact(self.outputs) {
            for (g, v) in db.iter_mut().zip(row) {
                *g += v;
            }
        }
        need_dx.then(|| {
            let mut dx = vec![0.0; rows * self.inputs];
            sgemm(
                rows,
                self.outputs,
                self.inputs,
                1.0,
                dy,
                false,
                self.weight.of(params),
                false,
                0.0,
                &mut dx,
            );
            dx
        })
    }
}
