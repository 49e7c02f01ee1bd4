//! Injecting the faults of [`FaultConfig`] into one episode's readings.
//! A [`FaultState`] lives for one episode, with its own random stream
//! (seeded from the episode seed), so the other sensors' noise is the same
//! with and without faults: runs with a fault are paired with runs
//! without it.

use super::config::FaultConfig;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal, Poisson};
use toponav_core::{Detection, Detections, LaserScan, Twist};

/// XOR-ed into the episode seed for the fault stream.
const FAULT_SEED_XOR: u64 = 0xFA17_5EED_0B5E_55ED;

/// The faults of one episode.
#[derive(Debug, Clone)]
pub struct FaultState {
    cfg: FaultConfig,
    rng: ChaCha8Rng,
    /// Centre of the blacked-out sector, radians, laser frame.
    blackout_centre: f64,
    /// LiDAR freeze window `[start, end)`, seconds.
    lidar_freeze: (f64, f64),
    /// Odometry freeze window `[start, end)`, seconds.
    odom_freeze: (f64, f64),
}

fn window(rng: &mut ChaCha8Rng, duration: f64) -> (f64, f64) {
    let start = rng.random_range(2.0..12.0);
    if duration > 0.0 {
        (start, start + duration)
    } else {
        (f64::INFINITY, f64::INFINITY)
    }
}

impl FaultState {
    /// The faults of the episode with `seed`.
    pub fn new(cfg: &FaultConfig, seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ FAULT_SEED_XOR);
        let blackout_centre = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
        let lidar_freeze = window(&mut rng, cfg.lidar_freeze_s);
        let odom_freeze = window(&mut rng, cfg.odom_freeze_s);
        FaultState {
            cfg: cfg.clone(),
            rng,
            blackout_centre,
            lidar_freeze,
            odom_freeze,
        }
    }

    /// Whether any fault is on.
    pub fn any(&self) -> bool {
        self.cfg.any()
    }

    /// Whether the LiDAR publishes nothing new at time `t` (frozen or
    /// stopped): its last scan stays the latest.
    pub fn lidar_silent(&self, t: f64) -> bool {
        let (a, b) = self.lidar_freeze;
        (t >= a && t < b) || (self.cfg.lidar_stop_s > 0.0 && t >= self.cfg.lidar_stop_s)
    }

    /// Whether the odometry publishes nothing new at time `t`.
    pub fn odom_silent(&self, t: f64) -> bool {
        let (a, b) = self.odom_freeze;
        (t >= a && t < b) || (self.cfg.odom_stop_s > 0.0 && t >= self.cfg.odom_stop_s)
    }

    /// Dropout, spurious infinities, bias, noise and the blackout sector,
    /// on a fresh scan.
    pub fn corrupt_scan(&mut self, scan: &mut LaserScan) {
        let c = &self.cfg;
        if c.lidar_dropout == 0.0
            && c.lidar_spurious == 0.0
            && c.lidar_bias_m == 0.0
            && c.lidar_noise_m == 0.0
            && c.lidar_blackout_deg == 0.0
        {
            return;
        }
        let noise = Normal::new(0.0, c.lidar_noise_m.max(0.0)).ok();
        let half_blackout = c.lidar_blackout_deg.to_radians() / 2.0;
        for i in 0..scan.ranges.len() {
            let angle = scan.beam_angle(i);
            let r = &mut scan.ranges[i];
            if r.is_finite() {
                let mut x = *r as f64 + c.lidar_bias_m;
                if let Some(n) = &noise {
                    if c.lidar_noise_m > 0.0 {
                        x += n.sample(&mut self.rng);
                    }
                }
                *r = if x < scan.range_min as f64 {
                    f32::NEG_INFINITY
                } else if x > scan.range_max as f64 {
                    f32::INFINITY
                } else {
                    x as f32
                };
            }
            if c.lidar_spurious > 0.0 && self.rng.random_bool(c.lidar_spurious) {
                *r = if self.rng.random_bool(0.5) {
                    f32::NEG_INFINITY
                } else {
                    f32::INFINITY
                };
            }
            if c.lidar_dropout > 0.0 && self.rng.random_bool(c.lidar_dropout) {
                *r = f32::NAN;
            }
            if half_blackout > 0.0 {
                let d = (angle - self.blackout_centre + std::f64::consts::PI)
                    .rem_euclid(std::f64::consts::TAU)
                    - std::f64::consts::PI;
                if d.abs() <= half_blackout {
                    *r = f32::NAN;
                }
            }
        }
    }

    /// The motion the odometry integrates for a step in which the robot
    /// moved by `actual`: drift, and twice the motion on a slip.
    pub fn odometry_input(&mut self, actual: Twist) -> Twist {
        let c = &self.cfg;
        let mut t = actual;
        if c.odom_drift != 0.0 {
            t = Twist::new(t.v * (1.0 + c.odom_drift), t.w + c.odom_drift * t.v.abs());
        }
        if c.odom_slip > 0.0 && self.rng.random_bool(c.odom_slip) {
            t = Twist::new(2.0 * t.v, 2.0 * t.w);
        }
        t
    }

    /// Missed and false detections on a fresh detector frame; `fov_deg` and
    /// `feature_len` describe the detector.
    pub fn corrupt_detections(&mut self, d: &mut Detections, fov_deg: f64, feature_len: usize) {
        let c = &self.cfg;
        if c.detector_fn > 0.0 {
            let p = c.detector_fn;
            let rng = &mut self.rng;
            d.items.retain(|_| !rng.random_bool(p));
        }
        if c.detector_fp > 0.0 {
            let n = Poisson::new(c.detector_fp)
                .map(|p| p.sample(&mut self.rng) as usize)
                .unwrap_or(0);
            let half = fov_deg.to_radians() / 2.0;
            let len = d.items.first().map_or(feature_len, |x| x.feature.len());
            for _ in 0..n {
                let mut f: Vec<f32> = (0..len).map(|_| self.rng.random_range(-1.0..1.0)).collect();
                let norm = f.iter().map(|x| x * x).sum::<f32>().sqrt().max(1e-6);
                f.iter_mut().for_each(|x| *x /= norm);
                d.items.push(Detection {
                    bearing: self.rng.random_range(-half..=half),
                    range: self.rng.random_range(1.0..8.0),
                    score: self.rng.random_range(0.6..1.0),
                    feature: f,
                });
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use toponav_core::Header;

    fn scan() -> LaserScan {
        LaserScan {
            header: Header::default(),
            angle_min: -std::f64::consts::PI,
            angle_increment: std::f64::consts::TAU / 360.0,
            range_min: 0.1,
            range_max: 30.0,
            ranges: vec![5.0; 360],
        }
    }

    #[test]
    fn dropout_spurious_blackout_and_bias_change_the_scan_as_asked() {
        let cfg = FaultConfig {
            lidar_dropout: 0.3,
            ..Default::default()
        };
        let mut s = scan();
        FaultState::new(&cfg, 1).corrupt_scan(&mut s);
        let nan = s.ranges.iter().filter(|r| r.is_nan()).count();
        assert!((80..140).contains(&nan), "{nan}");
        let cfg = FaultConfig {
            lidar_spurious: 0.5,
            ..Default::default()
        };
        let mut s = scan();
        FaultState::new(&cfg, 2).corrupt_scan(&mut s);
        let neg = s.ranges.iter().filter(|r| **r == f32::NEG_INFINITY).count();
        let pos = s.ranges.iter().filter(|r| **r == f32::INFINITY).count();
        assert!(neg > 50 && pos > 50, "{neg} {pos}");
        let cfg = FaultConfig {
            lidar_blackout_deg: 90.0,
            lidar_bias_m: -0.5,
            ..Default::default()
        };
        let mut s = scan();
        FaultState::new(&cfg, 3).corrupt_scan(&mut s);
        let nan = s.ranges.iter().filter(|r| r.is_nan()).count();
        assert!((89..=92).contains(&nan), "{nan}");
        assert!(s.ranges.iter().filter(|r| r.is_finite()).all(|r| *r == 4.5));
    }

    #[test]
    fn freezes_and_stops_follow_their_windows() {
        let cfg = FaultConfig {
            lidar_freeze_s: 3.0,
            odom_stop_s: 20.0,
            ..Default::default()
        };
        let f = FaultState::new(&cfg, 4);
        let (a, b) = f.lidar_freeze;
        assert!((2.0..12.0).contains(&a) && (b - a - 3.0).abs() < 1e-12);
        assert!(!f.lidar_silent(a - 0.1) && f.lidar_silent(a) && !f.lidar_silent(b));
        assert!(!f.odom_silent(19.9) && f.odom_silent(20.0) && f.odom_silent(1e5));
        assert!(!FaultState::new(&FaultConfig::default(), 4).lidar_silent(5.0));
    }

    #[test]
    fn detections_lose_and_gain_items_and_odometry_drifts() {
        let cfg = FaultConfig {
            detector_fn: 1.0,
            detector_fp: 3.0,
            odom_drift: 0.1,
            ..Default::default()
        };
        let mut f = FaultState::new(&cfg, 5);
        let mut d = Detections::default();
        d.items.push(Detection {
            bearing: 0.0,
            range: 2.0,
            score: 1.0,
            feature: vec![1.0; 8],
        });
        let mut total = 0;
        for _ in 0..20 {
            let mut x = d.clone();
            f.corrupt_detections(&mut x, 90.0, 8);
            assert!(x
                .items
                .iter()
                .all(|i| i.feature.len() == 8 && i.bearing.abs() <= 0.786));
            assert!(
                !x.items.iter().any(|i| i.range == 2.0),
                "the true one is missed"
            );
            total += x.items.len();
        }
        assert!((30..100).contains(&total), "{total}");
        let t = f.odometry_input(Twist::new(1.0, 0.0));
        assert!((t.v - 1.1).abs() < 1e-12 && (t.w - 0.1).abs() < 1e-12);
    }
}
