//! Max pooling (with the argmax kept for the backward pass).

use super::map::FeatureMap;

/// Square max pooling with stride and padding (padding never wins).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MaxPool2d {
    /// Window, pixels.
    pub k: usize,
    /// Stride, pixels.
    pub stride: usize,
    /// Padding, pixels.
    pub pad: usize,
}

impl MaxPool2d {
    /// Output rows and columns for an `h x w` input.
    pub fn out_hw(&self, h: usize, w: usize) -> (usize, usize) {
        (
            (h + 2 * self.pad).saturating_sub(self.k) / self.stride + 1,
            (w + 2 * self.pad).saturating_sub(self.k) / self.stride + 1,
        )
    }

    /// Forward pass; `argmax` receives, per output, the flat input index.
    pub fn forward(&self, x: &FeatureMap, argmax: &mut Vec<u32>) -> FeatureMap {
        let (oh, ow) = self.out_hw(x.h, x.w);
        let mut y = FeatureMap::zeros(x.c, oh, ow);
        argmax.clear();
        argmax.resize(x.c * oh * ow, 0);
        let p = self.pad as isize;
        for c in 0..x.c {
            let base = c * x.h * x.w;
            for oy in 0..oh {
                for ox in 0..ow {
                    let mut best = f32::NEG_INFINITY;
                    let mut at = base;
                    for ky in 0..self.k {
                        let iy = (oy * self.stride + ky) as isize - p;
                        if iy < 0 || iy >= x.h as isize {
                            continue;
                        }
                        for kx in 0..self.k {
                            let ix = (ox * self.stride + kx) as isize - p;
                            if ix < 0 || ix >= x.w as isize {
                                continue;
                            }
                            let i = base + iy as usize * x.w + ix as usize;
                            if x.data[i] > best {
                                best = x.data[i];
                                at = i;
                            }
                        }
                    }
                    let o = (c * oh + oy) * ow + ox;
                    y.data[o] = if best.is_finite() { best } else { 0.0 };
                    argmax[o] = at as u32;
                }
            }
        }
        y
    }

    /// Backward pass: routes each output gradient to its argmax.
    pub fn backward(
        in_shape: (usize, usize, usize),
        argmax: &[u32],
        dy: &FeatureMap,
    ) -> FeatureMap {
        let mut dx = FeatureMap::zeros(in_shape.0, in_shape.1, in_shape.2);
        for (g, &i) in dy.data.iter().zip(argmax) {
            dx.data[i as usize] += g;
        }
        dx
    }
}
