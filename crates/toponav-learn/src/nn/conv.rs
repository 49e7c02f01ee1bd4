//! 2D convolution by im2col and one GEMM per image (forward and backward).

use super::gemm::sgemm;
use super::map::FeatureMap;
use super::params::{Init, ParamRef, ParamStore};
use rand::Rng;

/// A square-kernel convolution with bias, zero padding.
#[derive(Debug, Clone, PartialEq)]
pub struct Conv2d {
    /// Input channels.
    pub cin: usize,
    /// Output channels.
    pub cout: usize,
    /// Kernel size, pixels (square).
    pub k: usize,
    /// Stride, pixels.
    pub stride: usize,
    /// Zero padding on every side, pixels.
    pub pad: usize,
    /// Weights `cout x (cin * k * k)`.
    pub weight: ParamRef,
    /// Bias `cout`.
    pub bias: ParamRef,
}

/// What the backward pass needs from the forward pass.
#[derive(Debug, Clone, Default)]
pub struct ConvCache {
    /// Input shape `(c, h, w)`.
    pub in_shape: (usize, usize, usize),
    /// The im2col matrix `(cin * k * k) x (oh * ow)`.
    pub cols: Vec<f32>,
    /// Input shape and geometry `(c, h, w, k, stride, pad)` whose padding
    /// zeros `cols` holds (im2col overwrites every other entry, so a cache
    /// reused for the same layout needs no zeroing).
    zeroed_for: Option<[usize; 6]>,
}

impl Conv2d {
    /// Adds the layer's tensors (`{name}.weight`, `{name}.bias`) to `store`,
    /// He-initialised for a following ReLU, scaled by `gain`.
    #[allow(clippy::too_many_arguments)]
    pub fn new<R: Rng + ?Sized>(
        store: &mut ParamStore,
        name: &str,
        cin: usize,
        cout: usize,
        k: usize,
        stride: usize,
        pad: usize,
        rng: &mut R,
    ) -> Self {
        let fan_in = cin * k * k;
        let weight = store.add(
            format!("{name}.weight"),
            &[cout, cin, k, k],
            Init::He { fan_in },
            rng,
        );
        let bias = store.add(format!("{name}.bias"), &[cout], Init::Zeros, rng);
        Self {
            cin,
            cout,
            k,
            stride,
            pad,
            weight,
            bias,
        }
    }

    /// Output rows and columns for an `h x w` input.
    pub fn out_hw(&self, h: usize, w: usize) -> (usize, usize) {
        (
            (h + 2 * self.pad).saturating_sub(self.k) / self.stride + 1,
            (w + 2 * self.pad).saturating_sub(self.k) / self.stride + 1,
        )
    }

    /// Output columns `ox` whose input column `ox * s + kx - p` lies in
    /// `0..w`.
    fn valid_range(out: usize, s: usize, kx: usize, p: usize, w: usize) -> (usize, usize) {
        // ox * s + kx >= p  and  ox * s + kx < w + p
        let lo = if kx >= p { 0 } else { (p - kx).div_ceil(s) };
        let hi = if w + p > kx {
            ((w + p - kx).div_ceil(s)).min(out)
        } else {
            0
        };
        (lo.min(hi), hi)
    }

    fn im2col(&self, x: &FeatureMap, oh: usize, ow: usize, cols: &mut [f32]) {
        let (k, s, p) = (self.k, self.stride, self.pad);
        let n = oh * ow;
        for c in 0..self.cin {
            let plane = &x.data[c * x.h * x.w..(c + 1) * x.h * x.w];
            for ky in 0..k {
                let (ylo, yhi) = Self::valid_range(oh, s, ky, p, x.h);
                for kx in 0..k {
                    let (xlo, xhi) = Self::valid_range(ow, s, kx, p, x.w);
                    let row = (c * k + ky) * k + kx;
                    let out = &mut cols[row * n..(row + 1) * n];
                    for oy in ylo..yhi {
                        let iy = oy * s + ky - p;
                        let src = &plane[iy * x.w..(iy + 1) * x.w];
                        let dst = &mut out[oy * ow + xlo..oy * ow + xhi];
                        let ix0 = xlo * s + kx - p;
                        if s == 1 {
                            dst.copy_from_slice(&src[ix0..ix0 + (xhi - xlo)]);
                        } else {
                            for (j, d) in dst.iter_mut().enumerate() {
                                *d = src[ix0 + j * s];
                            }
                        }
                    }
                }
            }
        }
    }

    fn col2im(&self, dcols: &[f32], oh: usize, ow: usize, dx: &mut FeatureMap) {
        let (k, s, p) = (self.k, self.stride, self.pad);
        let n = oh * ow;
        let (h, w) = (dx.h, dx.w);
        for c in 0..self.cin {
            let plane = &mut dx.data[c * h * w..(c + 1) * h * w];
            for ky in 0..k {
                let (ylo, yhi) = Self::valid_range(oh, s, ky, p, h);
                for kx in 0..k {
                    let (xlo, xhi) = Self::valid_range(ow, s, kx, p, w);
                    let row = (c * k + ky) * k + kx;
                    let src = &dcols[row * n..(row + 1) * n];
                    for oy in ylo..yhi {
                        let iy = oy * s + ky - p;
                        let dst = &mut plane[iy * w..(iy + 1) * w];
                        let srow = &src[oy * ow + xlo..oy * ow + xhi];
                        let ix0 = xlo * s + kx - p;
                        if s == 1 {
                            for (d, v) in dst[ix0..ix0 + (xhi - xlo)].iter_mut().zip(srow) {
                                *d += v;
                            }
                        } else {
                            for (j, v) in srow.iter().enumerate() {
                                dst[ix0 + j * s] += v;
                            }
                        }
                    }
                }
            }
        }
    }

    /// Forward pass; fills `cache` for [`Conv2d::backward`].
    pub fn forward(&self, params: &[f32], x: &FeatureMap, cache: &mut ConvCache) -> FeatureMap {
        assert_eq!(x.c, self.cin, "Conv2d: wrong input channels");
        let (oh, ow) = self.out_hw(x.h, x.w);
        let layout = [x.c, x.h, x.w, self.k, self.stride, self.pad];
        let len = self.cin * self.k * self.k * oh * ow;
        if cache.zeroed_for != Some(layout) || cache.cols.len() != len {
            cache.cols.clear();
            cache.cols.resize(len, 0.0);
            cache.zeroed_for = Some(layout);
        }
        self.im2col(x, oh, ow, &mut cache.cols);
        cache.in_shape = (x.c, x.h, x.w);
        let n = oh * ow;
        let kk = self.cin * self.k * self.k;
        let mut y = FeatureMap::zeros(self.cout, oh, ow);
        let b = self.bias.of(params);
        for (o, row) in y.data.chunks_exact_mut(n).enumerate() {
            row.fill(b[o]);
        }
        sgemm(
            self.cout,
            kk,
            n,
            1.0,
            self.weight.of(params),
            false,
            &cache.cols,
            false,
            1.0,
            &mut y.data,
        );
        y
    }

    /// Backward pass: accumulates weight and bias gradients into `grads`
    /// and returns the gradient with respect to the input.
    pub fn backward(
        &self,
        params: &[f32],
        grads: &mut [f32],
        cache: &ConvCache,
        dy: &FeatureMap,
    ) -> FeatureMap {
        let (c, h, w) = cache.in_shape;
        let n = dy.h * dy.w;
        let kk = self.cin * self.k * self.k;
        // dW += dY * cols^T
        sgemm(
            self.cout,
            n,
            kk,
            1.0,
            &dy.data,
            false,
            &cache.cols,
            true,
            1.0,
            self.weight.of_mut(grads),
        );
        let db = self.bias.of_mut(grads);
        for (o, row) in dy.data.chunks_exact(n).enumerate() {
            db[o] += row.iter().sum::<f32>();
        }
        // dcols = W^T * dY
        let mut dcols = vec![0.0; kk * n];
        sgemm(
            kk,
            self.cout,
            n,
            1.0,
            self.weight.of(params),
            true,
            &dy.data,
            false,
            0.0,
            &mut dcols,
        );
        let mut dx = FeatureMap::zeros(c, h, w);
        self.col2im(&dcols, dy.h, dy.w, &mut dx);
        dx
    }

    /// Multiply-accumulates of one forward pass on an `h x w` input.
    pub fn macs(&self, h: usize, w: usize) -> usize {
        let (oh, ow) = self.out_hw(h, w);
        oh * ow * self.cout * self.cin * self.k * self.k
    }
}
