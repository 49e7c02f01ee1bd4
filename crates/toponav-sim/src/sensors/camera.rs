//! Egocentric RGB camera: one ray per image column into the world
//! (ray casting, as in Wolfenstein-style renderers), for the landmark
//! detector to learn from (issue 4; the paper detects landmarks in RGB
//! images, Sec. III-B).
//!
//! Per column: sky gradient above the horizon, ground below (shaded by
//! distance and terrain height), and the first object on the ray as a
//! vertical span projected with a pinhole model (object base on the ground
//! plane, camera at its mount height; terrain height only shades the ground). Objects are drawn with their landmark
//! appearance (colour, texture pattern and period, height), Lambert-like
//! shading, distance fog, a per-frame lighting gain and per-pixel noise;
//! trees get a crown. [`ColumnLabel`]s say what each column shows and
//! [`Camera::labels`] turns them into 2D boxes.

mod labels;

use crate::error::SimError;
use crate::world::{ObjectClass, ObjectIndex, World};
pub use labels::{BoxLabel, ColumnLabel, CrownSpan};
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};
/// The RGB8 frame type, defined in the core so detectors need not depend on
/// the simulator.
pub use toponav_core::Image;
use toponav_core::{CameraIntrinsics, Pose2, Vec2};

/// Camera settings. Not from the paper (which gives no camera model); sized
/// for a small CPU detector.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CameraConfig {
    /// Image width, pixels (one ray per column).
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Horizontal field of view, degrees (pinhole; square pixels).
    pub hfov_deg: f64,
    /// Height of the optical centre above the ground, metres.
    pub mount_height_m: f64,
    /// Farthest object drawn, metres; beyond it only ground and sky.
    pub max_range_m: f64,
    /// Fog distance, metres: colour blends to the fog colour by
    /// `1 - exp(-range / fog_distance_m)`.
    pub fog_distance_m: f64,
    /// Per-frame lighting gain drawn uniformly from `1 +- lighting_variation`.
    pub lighting_variation: f64,
    /// Per-pixel, per-channel Gaussian noise, standard deviation in 8-bit units.
    pub pixel_noise_sd: f64,
    /// Frame rate in the control loop, Hz.
    pub rate_hz: f64,
}

impl Default for CameraConfig {
    fn default() -> Self {
        Self {
            width: 128,
            height: 64,
            hfov_deg: 90.0,
            mount_height_m: 0.5,
            max_range_m: 10.0,
            fog_distance_m: 15.0,
            lighting_variation: 0.25,
            pixel_noise_sd: 4.0,
            rate_hz: 2.0,
        }
    }
}

impl CameraConfig {
    /// Checks the ranges; errors name the field (`camera.<field>`).
    pub fn validate(&self) -> Result<(), SimError> {
        let bad = |field: &str, message: &str| {
            Err(SimError::Config {
                field: format!("camera.{field}"),
                message: message.into(),
            })
        };
        if !(1..=4096).contains(&self.width) {
            return bad("width", "must be 1..=4096 pixels");
        }
        if !(1..=4096).contains(&self.height) {
            return bad("height", "must be 1..=4096 pixels");
        }
        if !(self.hfov_deg > 1.0 && self.hfov_deg < 179.0) {
            return bad("hfov_deg", "must be in (1, 179) degrees");
        }
        if !(self.mount_height_m > 0.0 && self.mount_height_m.is_finite()) {
            return bad("mount_height_m", "must be positive");
        }
        if !(self.max_range_m > 0.0 && self.max_range_m.is_finite()) {
            return bad("max_range_m", "must be positive");
        }
        if self.fog_distance_m.is_nan() || self.fog_distance_m <= 0.0 {
            return bad("fog_distance_m", "must be positive");
        }
        if !(0.0..1.0).contains(&self.lighting_variation) {
            return bad("lighting_variation", "must be in [0, 1)");
        }
        if !(self.pixel_noise_sd >= 0.0 && self.pixel_noise_sd.is_finite()) {
            return bad("pixel_noise_sd", "must be >= 0");
        }
        if !(self.rate_hz > 0.0 && self.rate_hz.is_finite()) {
            return bad("rate_hz", "must be positive");
        }
        Ok(())
    }
}

/// The camera, bound to one world's [`ObjectIndex`].
#[derive(Debug, Clone)]
pub struct Camera {
    cfg: CameraConfig,
    index: ObjectIndex,
    /// Pinhole intrinsics (`fx` is the focal length, pixels).
    intrinsics: CameraIntrinsics,
    /// Per column: bearing in the robot frame, radians.
    bearings: Vec<f64>,
}

/// Direction the light comes from (world frame), for Lambert shading.
const LIGHT: Vec2 = Vec2::new(0.6, 0.8);
/// Fog colour, also the sky colour at the horizon.
const FOG: [f32; 3] = [0.78, 0.81, 0.86];
const ZENITH: [f32; 3] = [0.32, 0.52, 0.85];
const GROUND: [f32; 3] = [0.36, 0.42, 0.24];
const BARK: [f32; 3] = [0.38, 0.26, 0.15];

fn mix(a: [f32; 3], b: [f32; 3], t: f32) -> [f32; 3] {
    [
        a[0] + (b[0] - a[0]) * t,
        a[1] + (b[1] - a[1]) * t,
        a[2] + (b[2] - a[2]) * t,
    ]
}

fn scale(a: [f32; 3], k: f32) -> [f32; 3] {
    [a[0] * k, a[1] * k, a[2] * k]
}

/// Texture brightness at surface coordinates (`s` along, `h` up), both in
/// periods: 0 plain, 1 horizontal stripes, 2 checks, 3 dots, 4 vertical
/// stripes; other ids are plain.
fn texture(id: u8, s: f64, h: f64) -> f32 {
    let fs = s - s.floor();
    let fh = h - h.floor();
    let dark = match id {
        1 => fh < 0.5,
        2 => ((s * 2.0).floor() as i64 + (h * 2.0).floor() as i64).rem_euclid(2) == 0,
        3 => (fs - 0.5).powi(2) + (fh - 0.5).powi(2) < 0.0625,
        4 => fs < 0.5,
        _ => false,
    };
    if dark {
        0.62
    } else {
        1.0
    }
}

impl Camera {
    /// A camera for `world` (builds its object index).
    pub fn new(cfg: &CameraConfig, world: &World) -> Result<Self, SimError> {
        cfg.validate()?;
        let intrinsics =
            CameraIntrinsics::from_hfov(cfg.width, cfg.height, cfg.hfov_deg.to_radians());
        let bearings = (0..cfg.width)
            .map(|c| intrinsics.column_bearing(c as f64 + 0.5))
            .collect();
        Ok(Self {
            cfg: cfg.clone(),
            index: ObjectIndex::new(world),
            intrinsics,
            bearings,
        })
    }

    /// The pinhole intrinsics (`cx = width / 2`): their
    /// [`CameraIntrinsics::column_bearing`] at `c + 0.5` equals
    /// [`Camera::column_bearing`]`(c)` exactly.
    pub fn intrinsics(&self) -> CameraIntrinsics {
        self.intrinsics
    }

    /// The configuration.
    pub fn config(&self) -> &CameraConfig {
        &self.cfg
    }

    /// Bearing of image column `c` (pixel centre), radians, robot frame
    /// (counter-clockwise, 0 = straight ahead).
    ///
    /// # Panics
    /// If `c >= width`.
    pub fn column_bearing(&self, c: u32) -> f64 {
        self.bearings[c as usize]
    }

    /// Renders the view from `pose` (world frame) into `out` (resized to the
    /// configured size; `out.header` is left to the caller) and returns what
    /// each column shows. `world` must be the one the camera was built for.
    pub fn render<R: Rng + ?Sized>(
        &self,
        world: &World,
        pose: Pose2,
        rng: &mut R,
        out: &mut Image,
    ) -> Vec<ColumnLabel> {
        assert!(self.index.fits(world), "Camera used with another world");
        let (w, h) = (self.cfg.width as usize, self.cfg.height as usize);
        out.width = self.cfg.width;
        out.height = self.cfg.height;
        out.data.resize(w * h * 3, 0);
        let f = self.intrinsics.fx;
        let cy = h as f64 / 2.0;
        let m = self.cfg.mount_height_m;
        let o = pose.position();
        let h0 = world.height(o);
        let fog_d = self.cfg.fog_distance_m;
        let fog = |c: [f32; 3], r: f64| mix(c, FOG, (1.0 - (-r / fog_d).exp()) as f32);
        let v = self.cfg.lighting_variation;
        let gain = if v > 0.0 {
            rng.random_range(1.0 - v..=1.0 + v) as f32
        } else {
            1.0
        };
        let light = LIGHT * (1.0 / LIGHT.norm());
        let mut color = vec![[0f32; 3]; w * h];
        let mut depth = vec![f64::INFINITY; w * h];
        let mut labels = Vec::with_capacity(w);
        for (c, &b) in self.bearings.iter().enumerate() {
            let d = Vec2::from_angle(pose.theta + b);
            let cosb = b.cos();
            // Sky and ground.
            for r in 0..h {
                let vy = r as f64 + 0.5;
                let k = r * w + c;
                if vy < cy {
                    let t = ((cy - vy) / cy) as f32;
                    color[k] = mix(FOG, ZENITH, t.sqrt());
                } else {
                    let z = f * m / (vy - cy).max(1e-9);
                    let dist = z / cosb;
                    let p = o + d * dist.min(1e4);
                    let th = ((world.height(p) - h0) / 2.0).clamp(-1.0, 1.0) as f32;
                    let g = scale(GROUND, 0.9 + 0.2 * th);
                    color[k] = fog(g, dist);
                    depth[k] = dist;
                }
            }
            // The object on the ray.
            let mut lab = ColumnLabel {
                object: None,
                landmark: None,
                range: f64::INFINITY,
                top_row: 0,
                bottom_row: 0,
                crown: None,
            };
            if let Some(hit) = self.index.raycast(world, o, d, self.cfg.max_range_m) {
                let z = (hit.t * cosb).max(1e-3);
                // Flat-ground projection, as the ground is drawn: the
                // object's base is on the ground plane (terrain only shades).
                let base = 0.0;
                let app = hit.landmark.and_then(|i| world.landmarks.get(i as usize));
                let (height, mut col, tex, period) = match app {
                    Some(l) => {
                        let a = &l.appearance;
                        let col = if a.class == ObjectClass::Tree {
                            mix(BARK, a.color, 0.3)
                        } else {
                            a.color
                        };
                        (a.height as f64, col, a.texture, a.texture_scale as f64)
                    }
                    None => (1.5, [0.55, 0.55, 0.55], 0, 1.0),
                };
                let lambert = hit.normal.dot(light).max(0.0) as f32;
                col = scale(col, 0.5 + 0.5 * lambert);
                let top = cy - f * (base + height - m) / z;
                let bot = cy - f * (base - m) / z;
                let r0 = (top - 0.5).ceil().max(0.0);
                let r1 = (bot - 0.5).ceil().min(h as f64) - 1.0;
                if r1 >= r0 {
                    for r in r0 as usize..=r1 as usize {
                        let zh = m + (cy - (r as f64 + 0.5)) * z / f - base;
                        let tx = texture(tex, hit.along / period.max(1e-3), zh / period.max(1e-3));
                        let k = r * w + c;
                        color[k] = fog(scale(col, tx), hit.t);
                        depth[k] = hit.t;
                    }
                    lab = ColumnLabel {
                        object: Some(hit.object),
                        landmark: hit.landmark,
                        range: hit.t,
                        top_row: r0 as u32,
                        bottom_row: r1 as u32,
                        crown: None,
                    };
                }
            }
            labels.push(lab);
        }
        self.draw_crowns(world, pose, &mut color, &mut depth, &mut labels);
        let sd = self.cfg.pixel_noise_sd;
        for (px, c) in out.data.chunks_exact_mut(3).zip(&color) {
            for ch in 0..3 {
                let mut val = c[ch] as f64 * gain as f64 * 255.0;
                if sd > 0.0 {
                    let n: f64 = StandardNormal.sample(rng);
                    val += n * sd;
                }
                px[ch] = val.round().clamp(0.0, 255.0) as u8;
            }
        }
        labels
    }

    /// Tree crowns: an ellipse of the tree's appearance colour centred at
    /// 0.75 of its height, 0.3 of the height tall (semi-axis) and at least
    /// three trunk radii wide, depth-tested against what is drawn.
    fn draw_crowns(
        &self,
        world: &World,
        pose: Pose2,
        color: &mut [[f32; 3]],
        depth: &mut [f64],
        labels: &mut [ColumnLabel],
    ) {
        let (w, h) = (self.cfg.width as usize, self.cfg.height as usize);
        let (f, cy, m) = (self.intrinsics.fx, h as f64 / 2.0, self.cfg.mount_height_m);
        let fog_d = self.cfg.fog_distance_m;
        let half_fov = (self.cfg.hfov_deg.to_radians() / 2.0).tan();
        for c in &world.circles {
            let Some(li) = c.landmark else { continue };
            let Some(l) = world.landmarks.get(li as usize) else {
                continue;
            };
            if l.appearance.class != ObjectClass::Tree {
                continue;
            }
            let th = l.appearance.height as f64;
            let rad = (3.0 * c.radius).max(0.25 * th);
            let p = pose.inverse_transform(c.center);
            let dist = p.norm();
            // Forward depth of the crown's centre; skip if behind or too far.
            if p.x < 0.3 || dist - rad > self.cfg.max_range_m {
                continue;
            }
            if (p.y.abs() - rad) / p.x > half_fov * 1.5 {
                continue;
            }
            let range = (dist - 0.5 * rad).max(0.1);
            let base = 0.0;
            let uc = w as f64 / 2.0 - f * p.y / p.x;
            let vc = cy - f * (base + 0.75 * th - m) / p.x;
            let rx = f * rad / p.x;
            let ry = f * 0.3 * th / p.x;
            let cx0 = (uc - rx).floor().max(0.0) as usize;
            let cx1 = ((uc + rx).ceil().max(0.0) as usize).min(w);
            let shade = mix(
                l.appearance.color,
                FOG,
                (1.0 - (-range / fog_d).exp()) as f32,
            );
            for (col, lab) in labels.iter_mut().enumerate().take(cx1).skip(cx0) {
                let dx = (col as f64 + 0.5 - uc) / rx;
                if dx.abs() >= 1.0 {
                    continue;
                }
                let half = ry * (1.0 - dx * dx).sqrt();
                let r0 = (vc - half - 0.5).ceil().max(0.0);
                let r1 = (vc + half - 0.5).ceil().min(h as f64) - 1.0;
                let mut span: Option<(u32, u32)> = None;
                if r1 >= r0 {
                    for r in r0 as usize..=r1 as usize {
                        let k = r * w + col;
                        if range < depth[k] {
                            // Lit from the upper side: brighter towards the top.
                            let up = ((vc - r as f64 - 0.5) / ry.max(1e-9)).clamp(-1.0, 1.0);
                            color[k] = scale(shade, 0.85 + 0.15 * up as f32);
                            depth[k] = range;
                            span = Some(match span {
                                Some((a, b)) => (a.min(r as u32), b.max(r as u32)),
                                None => (r as u32, r as u32),
                            });
                        }
                    }
                }
                if let Some((a, b)) = span {
                    lab.crown = Some(CrownSpan {
                        landmark: li,
                        top_row: a,
                        bottom_row: b,
                        range,
                    });
                }
            }
        }
    }
}
