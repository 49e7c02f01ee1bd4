//! Camera frames and the pinhole model that relates image columns to
//! robot-frame bearings, shared by the simulator's camera and any detector.

use crate::header::Header;
use serde::{Deserialize, Serialize};

/// An RGB8 image, row-major, row 0 at the top, column 0 at the left.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Image {
    /// Time stamp and sequence number (set by the producer of the frame).
    pub header: Header,
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// `width * height * 3` bytes, RGB, row-major.
    pub data: Vec<u8>,
}

impl Image {
    /// A black image of `width` x `height` pixels.
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            header: Header::default(),
            width,
            height,
            data: vec![0; width as usize * height as usize * 3],
        }
    }

    /// The pixel at column `x`, row `y`.
    ///
    /// # Panics
    /// If `(x, y)` is outside the image or `data` is shorter than
    /// `width * height * 3`; see [`Image::get_pixel`] for a checked variant.
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 3] {
        let i = (y as usize * self.width as usize + x as usize) * 3;
        [self.data[i], self.data[i + 1], self.data[i + 2]]
    }

    /// The pixel at column `x`, row `y`, or `None` outside the image.
    pub fn get_pixel(&self, x: u32, y: u32) -> Option<[u8; 3]> {
        if x >= self.width || y >= self.height {
            return None;
        }
        let i = (y as usize * self.width as usize + x as usize) * 3;
        let p = self.data.get(i..i + 3)?;
        Some([p[0], p[1], p[2]])
    }
}

/// Horizontal pinhole intrinsics of a camera looking along the robot's x
/// axis (square pixels, optical axis through the principal point).
///
/// Pixel coordinates are continuous: column `c` covers `[c, c + 1)` and its
/// centre is `c + 0.5`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CameraIntrinsics {
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Focal length, pixels.
    pub fx: f64,
    /// Principal point column, pixels (continuous coordinate; `width / 2`
    /// for the simulator's camera).
    pub cx: f64,
}

impl CameraIntrinsics {
    /// Intrinsics of a `width` x `height` image with horizontal field of view
    /// `hfov_rad` (radians) and the principal point at the image centre:
    /// `fx = (width / 2) / tan(hfov / 2)`, `cx = width / 2`.
    pub fn from_hfov(width: u32, height: u32, hfov_rad: f64) -> Self {
        let w = width as f64;
        Self {
            width,
            height,
            fx: (w / 2.0) / (hfov_rad / 2.0).tan(),
            cx: w / 2.0,
        }
    }

    /// Bearing of continuous column coordinate `col` (pixels), radians,
    /// robot frame, counter-clockwise positive, 0 = straight ahead:
    /// `atan((cx - col) / fx)`. The centre of pixel column `c` is `c + 0.5`.
    #[inline]
    pub fn column_bearing(&self, col: f64) -> f64 {
        ((self.cx - col) / self.fx).atan()
    }

    /// Continuous column coordinate (pixels) seen at `bearing` (radians,
    /// robot frame, counter-clockwise positive): `cx - fx * tan(bearing)`.
    /// Meaningful for `|bearing| < pi/2`; may lie outside `[0, width]`.
    #[inline]
    pub fn bearing_column(&self, bearing: f64) -> f64 {
        self.cx - self.fx * bearing.tan()
    }

    /// Horizontal field of view, radians.
    pub fn hfov(&self) -> f64 {
        2.0 * (self.cx / self.fx).atan()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pixels_are_row_major_rgb() {
        let mut img = Image::new(3, 2);
        assert_eq!(img.data.len(), 18);
        let i = (3 + 2) * 3;
        img.data[i..i + 3].copy_from_slice(&[1, 2, 3]);
        assert_eq!(img.pixel(2, 1), [1, 2, 3]);
        assert_eq!(img.get_pixel(2, 1), Some([1, 2, 3]));
        assert_eq!(img.get_pixel(3, 0), None);
        assert_eq!(img.get_pixel(0, 2), None);
        assert_eq!(Image::default().get_pixel(0, 0), None);
    }

    #[test]
    fn bearings_follow_the_pinhole_model() {
        let k = CameraIntrinsics::from_hfov(128, 64, 90f64.to_radians());
        assert!((k.fx - 64.0).abs() < 1e-9);
        assert_eq!(k.cx, 64.0);
        assert!((k.hfov() - 90f64.to_radians()).abs() < 1e-12);
        // Centre of the image: straight ahead; left edge: +hfov/2 (CCW).
        assert_eq!(k.column_bearing(64.0), 0.0);
        assert!((k.column_bearing(0.0) - std::f64::consts::FRAC_PI_4).abs() < 1e-12);
        assert!((k.column_bearing(128.0) + std::f64::consts::FRAC_PI_4).abs() < 1e-12);
        // Left half of the image looks left (positive bearing).
        assert!(k.column_bearing(10.5) > 0.0);
        for col in [0.5, 17.25, 63.5, 100.0, 127.5] {
            let b = k.column_bearing(col);
            assert!((k.bearing_column(b) - col).abs() < 1e-9);
        }
    }
}
