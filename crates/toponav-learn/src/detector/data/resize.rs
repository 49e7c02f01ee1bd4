//! Resampling a labelled image to the detector's input size.

use crate::detector::sample::LabeledImage;

/// Resamples `img` to `width x height` pixels and scales its boxes.
///
/// The filter is bilinear (a triangle kernel, pixel centres aligned): when
/// enlarging it is plain bilinear interpolation; when shrinking the kernel
/// is widened by the shrink factor (as PIL's `BILINEAR` does), so every
/// source pixel contributes and a 640x480 COCO image shrunk to 128x64 does
/// not alias. Box coordinates are multiplied by `width / img.width` and
/// `height / img.height`; `ignore` flags are kept as they are.
///
/// A zero target side, or an image whose pixel buffer does not hold
/// `width * height * 3` bytes, gives a black image (boxes still scaled).
pub fn resize_to(img: &LabeledImage, width: u32, height: u32) -> LabeledImage {
    let (sw, sh) = (img.width as usize, img.height as usize);
    let (dw, dh) = (width as usize, height as usize);
    let mut rgb = vec![0u8; dw * dh * 3];
    let valid = sw > 0 && sh > 0 && img.rgb.len() == sw * sh * 3;
    if valid && dw > 0 && dh > 0 {
        let wx = weights(sw, dw);
        let wy = weights(sh, dh);
        // Horizontal pass: sh rows of dw pixels, f32.
        let mut tmp = vec![0f32; sh * dw * 3];
        for y in 0..sh {
            let src = &img.rgb[y * sw * 3..(y + 1) * sw * 3];
            for (x, (first, ws)) in wx.iter().enumerate() {
                let mut acc = [0f32; 3];
                for (k, &w) in ws.iter().enumerate() {
                    let p = &src[(first + k) * 3..(first + k) * 3 + 3];
                    for c in 0..3 {
                        acc[c] += w * p[c] as f32;
                    }
                }
                tmp[(y * dw + x) * 3..(y * dw + x) * 3 + 3].copy_from_slice(&acc);
            }
        }
        // Vertical pass.
        for (y, (first, ws)) in wy.iter().enumerate() {
            for x in 0..dw {
                let mut acc = [0f32; 3];
                for (k, &w) in ws.iter().enumerate() {
                    let i = ((first + k) * dw + x) * 3;
                    for c in 0..3 {
                        acc[c] += w * tmp[i + c];
                    }
                }
                for c in 0..3 {
                    rgb[(y * dw + x) * 3 + c] = acc[c].round().clamp(0.0, 255.0) as u8;
                }
            }
        }
    }
    let sx = if sw > 0 { dw as f32 / sw as f32 } else { 0.0 };
    let sy = if sh > 0 { dh as f32 / sh as f32 } else { 0.0 };
    let boxes = img
        .boxes
        .iter()
        .map(|b| {
            let mut b = b.clone();
            b.bbox = [
                b.bbox[0] * sx,
                b.bbox[1] * sy,
                b.bbox[2] * sx,
                b.bbox[3] * sy,
            ];
            b
        })
        .collect();
    LabeledImage {
        source: img.source.clone(),
        width,
        height,
        rgb,
        boxes,
        world_seed: img.world_seed,
    }
}

/// For each of `dst` output samples along an axis of `src` input samples:
/// the first contributing input index and the normalised weights.
fn weights(src: usize, dst: usize) -> Vec<(usize, Vec<f32>)> {
    let scale = src as f64 / dst as f64;
    let support = scale.max(1.0);
    (0..dst)
        .map(|i| {
            let centre = (i as f64 + 0.5) * scale;
            let lo = ((centre - support).floor().max(0.0) as usize).min(src - 1);
            let hi = ((centre + support).ceil() as usize).clamp(lo + 1, src);
            let mut ws: Vec<f64> = (lo..hi)
                .map(|j| (1.0 - ((j as f64 + 0.5 - centre) / support).abs()).max(0.0))
                .collect();
            let sum: f64 = ws.iter().sum();
            if sum > 0.0 {
                ws.iter_mut().for_each(|w| *w /= sum);
            } else {
                // Cannot happen for src >= 1 (the nearest pixel is within
                // half a pixel); nearest neighbour as a safe fallback.
                ws.iter_mut().for_each(|w| *w = 0.0);
                ws[0] = 1.0;
            }
            (lo, ws.into_iter().map(|w| w as f32).collect())
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::detector::sample::GtBox;

    fn image(w: u32, h: u32, f: impl Fn(u32, u32) -> [u8; 3]) -> LabeledImage {
        let mut rgb = Vec::new();
        for y in 0..h {
            for x in 0..w {
                rgb.extend_from_slice(&f(x, y));
            }
        }
        LabeledImage {
            source: "t".into(),
            width: w,
            height: h,
            rgb,
            boxes: vec![GtBox {
                bbox: [10.0, 4.0, 30.0, 20.0],
                class: "tree".into(),
                instance_id: Some(2),
                ignore: false,
            }],
            world_seed: Some(3),
        }
    }

    #[test]
    fn halving_halves_boxes_and_averages_pixels() {
        let img = image(64, 32, |x, y| [(x * 4) as u8, (y * 8) as u8, 100]);
        let r = resize_to(&img, 32, 16);
        assert_eq!((r.width, r.height, r.rgb.len()), (32, 16, 32 * 16 * 3));
        assert_eq!(r.boxes[0].bbox, [5.0, 2.0, 15.0, 10.0]);
        assert_eq!(r.boxes[0].instance_id, Some(2));
        assert_eq!(r.world_seed, Some(3));
        // Output pixel 5 covers source pixels 10 and 11 (values 40, 44):
        // a linear ramp averages to the value at the centre, 42.
        assert_eq!(r.rgb[5 * 3], 42);
        assert_eq!(r.rgb[(4 * 32) * 3 + 1], 68); // rows 8, 9: 64, 72
        assert!(r.rgb.chunks(3).all(|p| p[2] == 100));
    }

    #[test]
    fn enlarging_interpolates_and_identity_is_exact() {
        let img = image(2, 1, |x, _| if x == 0 { [0; 3] } else { [200; 3] });
        let r = resize_to(&img, 4, 1);
        // Centres at 0.25, 0.75, 1.25, 1.75 source pixels.
        let v: Vec<u8> = r.rgb.chunks(3).map(|p| p[0]).collect();
        assert_eq!(v, vec![0, 50, 150, 200]);
        let img = image(7, 5, |x, y| [(x * 30) as u8, (y * 40) as u8, (x * y) as u8]);
        assert_eq!(resize_to(&img, 7, 5).rgb, img.rgb);
        // A strong shrink of a constant image stays constant.
        let c = image(640, 480, |_, _| [17, 99, 230]);
        assert!(resize_to(&c, 128, 64)
            .rgb
            .chunks(3)
            .all(|p| p == [17, 99, 230]));
    }

    #[test]
    fn degenerate_inputs_do_not_panic() {
        let mut img = image(4, 4, |_, _| [9; 3]);
        assert!(resize_to(&img, 0, 3).rgb.is_empty());
        img.rgb.truncate(5);
        let r = resize_to(&img, 2, 2);
        assert_eq!(r.rgb, vec![0; 12]);
        assert_eq!(r.boxes[0].bbox, [5.0, 2.0, 15.0, 10.0]);
    }
}
