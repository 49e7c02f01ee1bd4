//! Trajectory generator: samples the dynamic window and rolls out each
//! constant command along its exact unicycle arc (Fox et al. 1997, section 3;
//! Nav2 DWB's `StandardTrajectoryGenerator` with `XYTheta` sampling).

use super::config::DwaConfig;
use super::trajectory::{arc_chord, Trajectory};
use toponav_core::{normalize_angle, Pose2, Twist, Vec2};

/// The velocities reachable within one control period, intersected with the
/// robot's limits (Fox et al.'s `V_d ∩ V_s`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynamicWindow {
    /// Lowest reachable linear velocity, m/s, robot frame.
    pub v_lo: f64,
    /// Highest reachable linear velocity, m/s, robot frame.
    pub v_hi: f64,
    /// Lowest reachable angular velocity, rad/s.
    pub w_lo: f64,
    /// Highest reachable angular velocity, rad/s.
    pub w_hi: f64,
}

impl DynamicWindow {
    /// `[v ± acc_v dt] ∩ [v_min, v_max]` × `[w ± acc_w dt] ∩ [-w_max, w_max]`.
    ///
    /// When the current velocity is outside the limits by more than one
    /// period's worth of acceleration the window collapses onto the nearest
    /// limit. A non-finite component of `current` is taken as zero.
    pub fn new(current: Twist, c: &DwaConfig) -> Self {
        let v = if current.v.is_finite() {
            current.v
        } else {
            0.0
        };
        let w = if current.w.is_finite() {
            current.w
        } else {
            0.0
        };
        let clamp_v = |x: f64| x.clamp(c.limits.v_min(), c.limits.v_max);
        let clamp_w = |x: f64| x.clamp(-c.limits.w_max, c.limits.w_max);
        Self {
            v_lo: clamp_v(v - c.limits.acc_v * c.limits.dt),
            v_hi: clamp_v(v + c.limits.acc_v * c.limits.dt),
            w_lo: clamp_w(w - c.limits.acc_w * c.limits.dt),
            w_hi: clamp_w(w + c.limits.acc_w * c.limits.dt),
        }
    }

    /// Whether `t` lies inside the window (with a 1e-9 tolerance).
    pub fn contains(&self, t: Twist) -> bool {
        const EPS: f64 = 1e-9;
        t.v >= self.v_lo - EPS
            && t.v <= self.v_hi + EPS
            && t.w >= self.w_lo - EPS
            && t.w <= self.w_hi + EPS
    }

    /// The command of the window closest to `t`, component-wise.
    pub fn clamp(&self, t: Twist) -> Twist {
        Twist::new(
            t.v.clamp(self.v_lo, self.v_hi),
            t.w.clamp(self.w_lo, self.w_hi),
        )
    }
}

/// Samples and rolls out the dynamic window; owns the trajectory buffers,
/// which are reused from one cycle to the next (no allocation after the
/// first cycle with a given configuration).
#[derive(Debug, Clone, Default)]
pub struct TrajectoryGenerator {
    window: Option<DynamicWindow>,
    v_samples: Vec<f64>,
    w_samples: Vec<f64>,
    twists: Vec<Twist>,
    poses: Vec<Pose2>,
    steps: usize,
    time_step: f64,
    bounds: (Vec2, Vec2),
}

/// `normalize_angle` without the `fmod` for the common case `|a| <= pi`.
#[inline]
fn wrap(a: f64) -> f64 {
    if a.abs() <= std::f64::consts::PI {
        a
    } else {
        normalize_angle(a)
    }
}

/// `n` evenly spaced values over `[lo, hi]` (one value, `fallback` clamped,
/// when the interval is empty or `n == 1`), plus an exact `0.0` when zero is
/// inside the interval. Sorted ascending, written into `out`.
fn sample_axis(lo: f64, hi: f64, n: usize, fallback: f64, out: &mut Vec<f64>) {
    out.clear();
    if n <= 1 || hi - lo < 1e-12 {
        out.push(fallback.clamp(lo, hi));
    } else {
        let step = (hi - lo) / (n - 1) as f64;
        out.extend((0..n).map(|i| if i + 1 == n { hi } else { lo + step * i as f64 }));
    }
    if lo <= 0.0 && hi >= 0.0 {
        match out.iter().position(|&x| x >= -1e-12) {
            Some(i) if out[i] <= 1e-12 => out[i] = 0.0,
            Some(i) => out.insert(i, 0.0),
            None => out.push(0.0),
        }
    }
}

impl TrajectoryGenerator {
    /// An empty generator; buffers grow on the first [`generate`](Self::generate).
    pub fn new() -> Self {
        Self::default()
    }

    /// Samples the dynamic window around `current` on a
    /// `vx_samples × w_samples` grid (plus the exact `v = 0` and `w = 0`
    /// lines where the window contains them) and rolls out every sample.
    ///
    /// Sample order is `v` ascending, then `w` ascending; it is the planner's
    /// tie-break order.
    pub fn generate(&mut self, current: Twist, config: &DwaConfig) {
        let win = DynamicWindow::new(current, config);
        self.window = Some(win);
        sample_axis(
            win.v_lo,
            win.v_hi,
            config.vx_samples,
            current.v,
            &mut self.v_samples,
        );
        sample_axis(
            win.w_lo,
            win.w_hi,
            config.w_samples,
            current.w,
            &mut self.w_samples,
        );
        self.steps = ((config.sim_time / config.sim_granularity) - 1e-9)
            .ceil()
            .max(1.0) as usize;
        self.time_step = config.sim_time / self.steps as f64;

        let n = self.v_samples.len() * self.w_samples.len();
        self.twists.clear();
        for &v in &self.v_samples {
            for &w in &self.w_samples {
                self.twists.push(Twist::new(v, w));
            }
        }
        self.poses.clear();
        self.poses.reserve(n * self.steps);
        for i in 0..n {
            let t = self.twists[i];
            Self::roll_out(t, self.steps, self.time_step, &mut self.poses);
        }
        let (mut lo, mut hi) = ([0.0f64; 2], [0.0f64; 2]);
        for p in &self.poses {
            lo = [lo[0].min(p.x), lo[1].min(p.y)];
            hi = [hi[0].max(p.x), hi[1].max(p.y)];
        }
        self.bounds = (Vec2::new(lo[0], lo[1]), Vec2::new(hi[0], hi[1]));
    }

    /// Axis-aligned box `(min, max)` holding the origin and every pose of
    /// the last cycle, metres, robot frame.
    pub fn pose_bounds(&self) -> (Vec2, Vec2) {
        self.bounds
    }

    /// Appends `steps` poses of the exact arc of `t`, by composing the
    /// per-step chord (exact) with a rotation recurrence for the heading.
    fn roll_out(t: Twist, steps: usize, dt: f64, out: &mut Vec<Pose2>) {
        let (dx, dy) = arc_chord(t.v, t.w, dt);
        let (s1, c1) = (t.w * dt).sin_cos();
        let (mut x, mut y) = (0.0, 0.0);
        let (mut c, mut s) = (1.0, 0.0);
        for k in 1..=steps {
            x += c * dx - s * dy;
            y += s * dx + c * dy;
            let (cn, sn) = (c * c1 - s * s1, s * c1 + c * s1);
            c = cn;
            s = sn;
            out.push(Pose2::new(x, y, wrap(t.w * dt * k as f64)));
        }
    }

    /// The window of the last [`generate`](Self::generate), if any.
    pub fn window(&self) -> Option<DynamicWindow> {
        self.window
    }

    /// Number of trajectories of the last cycle.
    pub fn len(&self) -> usize {
        self.twists.len()
    }

    /// Whether no trajectory has been generated.
    pub fn is_empty(&self) -> bool {
        self.twists.is_empty()
    }

    /// Poses per trajectory.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Time between consecutive poses, seconds.
    pub fn time_step(&self) -> f64 {
        self.time_step
    }

    /// Trajectory `i` of the last cycle. Panics if `i >= len()`.
    pub fn trajectory(&self, i: usize) -> Trajectory<'_> {
        let p = &self.poses[i * self.steps..(i + 1) * self.steps];
        Trajectory::new(self.twists[i], p, self.time_step)
    }

    /// All trajectories of the last cycle, in sample order.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = Trajectory<'_>> + '_ {
        (0..self.len()).map(move |i| self.trajectory(i))
    }
}

#[cfg(test)]
mod tests {
    use super::super::trajectory::arc_pose;
    use super::*;

    #[test]
    fn samples_stay_inside_window_and_limits() {
        let c = DwaConfig::default();
        let mut g = TrajectoryGenerator::new();
        for &(v, w) in &[
            (0.0, 0.0),
            (0.5, 1.0),
            (1.0, 2.0),
            (0.95, -1.9),
            (3.0, -9.0),
        ] {
            g.generate(Twist::new(v, w), &c);
            let win = g.window().unwrap();
            assert!(win.v_lo >= c.limits.v_min() && win.v_hi <= c.limits.v_max);
            assert!(win.w_lo >= -c.limits.w_max && win.w_hi <= c.limits.w_max);
            for t in g.iter() {
                assert!(win.contains(t.twist), "{:?} outside {:?}", t.twist, win);
                assert!(t.twist.v >= c.limits.v_min() && t.twist.v <= c.limits.v_max);
                assert!(t.twist.w.abs() <= c.limits.w_max);
                // Reachable within one control period from a feasible current.
                let cur = win.clamp(Twist::new(v, w));
                assert!((t.twist.v - cur.v).abs() <= c.limits.acc_v * c.limits.dt + 1e-9);
                assert!((t.twist.w - cur.w).abs() <= c.limits.acc_w * c.limits.dt + 1e-9);
            }
        }
        // At rest: v in [0, 0.1], w in [-0.3, 0.3].
        g.generate(Twist::ZERO, &c);
        let win = g.window().unwrap();
        assert_eq!((win.v_lo, win.v_hi), (0.0, 0.1));
        assert!((win.w_lo + 0.3).abs() < 1e-12 && (win.w_hi - 0.3).abs() < 1e-12);
    }

    #[test]
    fn grid_contains_exact_stop_and_straight_samples() {
        let c = DwaConfig::default();
        let mut g = TrajectoryGenerator::new();
        g.generate(Twist::new(0.05, 0.1), &c);
        // v window [0, 0.15] has 0 at an end; w window [-0.2, 0.4] gets 0 inserted.
        assert_eq!(g.len(), 20 * 21);
        assert!(g.iter().any(|t| t.twist == Twist::ZERO));
        assert!(g.iter().any(|t| t.twist.w == 0.0 && t.twist.v > 0.1));
        // Sample order: v ascending then w ascending.
        let twists: Vec<Twist> = g.iter().map(|t| t.twist).collect();
        for pair in twists.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            assert!(a.v < b.v || (a.v == b.v && a.w < b.w));
        }
        // Moving fast: v = 0 unreachable, so no stop sample.
        g.generate(Twist::new(1.0, 0.0), &c);
        assert!(g.iter().all(|t| t.twist.v >= 0.9 - 1e-12));
        assert!(g.iter().all(|t| t.twist != Twist::ZERO));
        // The symmetric w window [-0.3, 0.3] has no grid point at 0: inserted.
        assert_eq!(g.len(), 20 * 21);
        // A window that does not contain w = 0 gets no extra sample.
        g.generate(Twist::new(1.0, 1.0), &c);
        assert_eq!(g.len(), 20 * 20);
    }

    #[test]
    fn rollouts_follow_exact_arcs() {
        let c = DwaConfig::default();
        let mut g = TrajectoryGenerator::new();
        g.generate(Twist::new(0.5, 1.0), &c);
        assert_eq!(g.steps(), 15);
        assert!((g.time_step() - 0.1).abs() < 1e-12);
        for t in g.iter() {
            assert_eq!(t.poses.len(), 15);
            for (k, p) in t.poses.iter().enumerate() {
                let exact = arc_pose(t.twist.v, t.twist.w, (k + 1) as f64 * t.time_step);
                assert!(p.position().dist(exact.position()) < 1e-12);
                assert!(normalize_angle(p.theta - exact.theta).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn buffers_are_reused_between_cycles() {
        let c = DwaConfig::default();
        let mut g = TrajectoryGenerator::new();
        g.generate(Twist::new(0.05, 0.1), &c);
        let (cap_t, cap_p) = (g.twists.capacity(), g.poses.capacity());
        let ptr = g.poses.as_ptr();
        for i in 0..50 {
            g.generate(Twist::new(0.02 * i as f64, 0.0), &c);
        }
        assert_eq!((g.twists.capacity(), g.poses.capacity()), (cap_t, cap_p));
        assert_eq!(g.poses.as_ptr(), ptr);
    }

    #[test]
    fn degenerate_config_gives_one_sample() {
        let c = DwaConfig {
            vx_samples: 1,
            w_samples: 1,
            ..DwaConfig::default()
        };
        let mut g = TrajectoryGenerator::new();
        g.generate(Twist::new(0.5, 0.5), &c);
        assert_eq!(g.len(), 1);
        assert_eq!(g.trajectory(0).twist, Twist::new(0.5, 0.5));
        // Non-divisible horizon: step shrinks so the last pose is at sim_time.
        let c = DwaConfig {
            sim_time: 1.0,
            sim_granularity: 0.3,
            ..DwaConfig::default()
        };
        g.generate(Twist::ZERO, &c);
        assert_eq!(g.steps(), 4);
        assert!((g.trajectory(0).duration() - 1.0).abs() < 1e-12);
    }
}
