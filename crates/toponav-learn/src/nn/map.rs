//! A feature map of one image: channels x rows x columns, row-major (CHW).

/// Channels x height x width activations.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FeatureMap {
    /// Channels.
    pub c: usize,
    /// Rows.
    pub h: usize,
    /// Columns.
    pub w: usize,
    /// `c * h * w` values, index `(ch * h + row) * w + col`.
    pub data: Vec<f32>,
}

impl FeatureMap {
    /// A zero map.
    pub fn zeros(c: usize, h: usize, w: usize) -> Self {
        Self {
            c,
            h,
            w,
            data: vec![0.0; c * h * w],
        }
    }

    /// A map over existing data (length must be `c * h * w`).
    pub fn from_vec(c: usize, h: usize, w: usize, data: Vec<f32>) -> Self {
        assert_eq!(data.len(), c * h * w, "FeatureMap::from_vec: wrong length");
        Self { c, h, w, data }
    }

    /// Rows times columns.
    pub fn plane(&self) -> usize {
        self.h * self.w
    }

    /// Same shape as `other`.
    pub fn same_shape(&self, other: &FeatureMap) -> bool {
        self.c == other.c && self.h == other.h && self.w == other.w
    }

    /// An RGB8 image as a map in [0, 1] minus 0.5 (3 x height x width).
    pub fn from_rgb8(width: usize, height: usize, rgb: &[u8]) -> Self {
        let plane = width * height;
        let mut data = vec![0.0; 3 * plane];
        for (i, px) in rgb.chunks_exact(3).take(plane).enumerate() {
            for ch in 0..3 {
                data[ch * plane + i] = px[ch] as f32 / 255.0 - 0.5;
            }
        }
        Self::from_vec(3, height, width, data)
    }
}

/// In-place ReLU.
pub fn relu(x: &mut [f32]) {
    // A select with an unconditional store (not a conditional store), so
    // the loop vectorises; NaN and -0.0 pass through as before.
    for v in x {
        *v = if *v < 0.0 { 0.0 } else { *v };
    }
}

/// Backward of ReLU given its output: zeroes `dy` where the output was 0.
pub fn relu_backward(y: &[f32], dy: &mut [f32]) {
    for (g, &o) in dy.iter_mut().zip(y) {
        *g = if o <= 0.0 { 0.0 } else { *g };
    }
}

/// The logistic function.
pub fn sigmoid(x: f32) -> f32 {
    1.0 / (1.0 + (-x).exp())
}
