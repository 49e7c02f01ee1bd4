//! Area resampling of RGB8 images: every output pixel is the mean of the
//! source area it covers (partial pixels weighted by their covered
//! fraction), so a camera frame shrinks to the net's input without
//! aliasing, and a small image grows by replicating pixels.

/// One output index's source pixels and weights (exact fractions of the
/// output cell, summing to 1).
struct Taps {
    /// `offsets[o]..offsets[o + 1]` index `taps` for output `o`.
    offsets: Vec<usize>,
    /// `(source index, weight)`.
    taps: Vec<(usize, f32)>,
}

impl Taps {
    /// Output cell `o` covers source `[o * src / dst, (o + 1) * src / dst)`;
    /// in units of `1 / dst` pixel that is `[o * src, (o + 1) * src)` and
    /// source pixel `i` is `[i * dst, (i + 1) * dst)`, all integers.
    fn new(src: usize, dst: usize) -> Self {
        let mut offsets = Vec::with_capacity(dst + 1);
        let mut taps = Vec::new();
        offsets.push(0);
        for o in 0..dst {
            let (lo, hi) = (o * src, (o + 1) * src);
            for i in lo / dst..hi.div_ceil(dst).min(src) {
                let overlap = hi.min((i + 1) * dst) - lo.max(i * dst);
                if overlap > 0 {
                    taps.push((i, (overlap as f64 / src as f64) as f32));
                }
            }
            offsets.push(taps.len());
        }
        Self { offsets, taps }
    }

    fn of(&self, o: usize) -> &[(usize, f32)] {
        &self.taps[self.offsets[o]..self.offsets[o + 1]]
    }
}

/// Resamples an RGB8 row-major image of `width` x `height` pixels to `w` x
/// `h` pixels by area averaging (used to store training images at the
/// net's input size, and by [`super::PlaceNet::encode_rgb`]). Returns an
/// empty `Vec` when either size is empty or `rgb` is not
/// `width * height * 3` bytes long; a copy when the sizes are equal.
pub fn downsample_rgb(width: usize, height: usize, rgb: &[u8], w: usize, h: usize) -> Vec<u8> {
    let ok = width > 0 && height > 0 && w > 0 && h > 0;
    if !ok || width.checked_mul(height).and_then(|p| p.checked_mul(3)) != Some(rgb.len()) {
        return Vec::new();
    }
    if (width, height) == (w, h) {
        return rgb.to_vec();
    }
    let (cols, rows) = (Taps::new(width, w), Taps::new(height, h));
    // Horizontal pass: `height` rows of `w` pixels, f32.
    let mut tmp = vec![0f32; height * w * 3];
    for y in 0..height {
        let src = &rgb[y * width * 3..(y + 1) * width * 3];
        let dst = &mut tmp[y * w * 3..(y + 1) * w * 3];
        for (ox, px) in dst.chunks_exact_mut(3).enumerate() {
            for &(i, wt) in cols.of(ox) {
                for ch in 0..3 {
                    px[ch] += wt * src[i * 3 + ch] as f32;
                }
            }
        }
    }
    // Vertical pass, rounded back to bytes.
    let mut out = vec![0u8; h * w * 3];
    let mut acc = vec![0f32; w * 3];
    for oy in 0..h {
        acc.fill(0.0);
        for &(i, wt) in rows.of(oy) {
            for (a, v) in acc.iter_mut().zip(&tmp[i * w * 3..(i + 1) * w * 3]) {
                *a += wt * v;
            }
        }
        for (o, a) in out[oy * w * 3..(oy + 1) * w * 3].iter_mut().zip(&acc) {
            *o = (a + 0.5).clamp(0.0, 255.0) as u8;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn area_resampling_averages_blocks_and_replicates_pixels() {
        // 4 x 2 -> 2 x 1: each output is the mean of a 2 x 2 block.
        let rgb: Vec<u8> = (0..8u8).flat_map(|i| [i * 10, 100, 255 - i]).collect();
        let out = downsample_rgb(4, 2, &rgb, 2, 1);
        let mean = |a: u8, b: u8, c: u8, d: u8| {
            ((a as f32 + b as f32 + c as f32 + d as f32) / 4.0 + 0.5) as u8
        };
        assert_eq!(out[0], mean(0, 10, 40, 50));
        assert_eq!(out[1], 100);
        assert_eq!(out[5], mean(253, 252, 249, 248));
        // 1 x 1 -> 3 x 2: a constant image.
        assert_eq!(downsample_rgb(1, 1, &[7, 8, 9], 3, 2), [7, 8, 9].repeat(6));
        // 3 -> 2 columns: weights 2/3, 1/3 and 1/3, 2/3.
        let out = downsample_rgb(3, 1, &[0, 0, 0, 90, 90, 90, 180, 180, 180], 2, 1);
        assert_eq!(out, vec![30, 30, 30, 150, 150, 150]);
        assert!(downsample_rgb(2, 2, &[0; 11], 1, 1).is_empty());
        assert!(downsample_rgb(0, 2, &[], 1, 1).is_empty());
        assert!(downsample_rgb(1, 1, &[0; 3], 0, 1).is_empty());
    }
}
