//! A small reachability head: predicts the temporal distance (seconds of
//! driving) between two places from their poses and descriptors, trained on
//! the prior traversal itself (`ving`, `ltvn`).
//!
//! ViNG (Shah et al. 2021) and LTVN (Wiyatno et al. 2022) learn a
//! reachability / temporal-distance network on image pairs from prior
//! trajectories. Here the "network" is a ridge regression (closed form,
//! deterministic, a few microseconds per query) on eight pair features:
//! straight distance and its square, heading change, the appearance
//! distances of [`PlaceDescriptor`] and their products with the distance.
//! Its targets are the times between keyframes of the traversal: pairs at
//! most `horizon_s` apart in time are positives with their time as target;
//! pairs `negative_radius_m` to twice that apart in space and recorded
//! more than `horizon_s` apart in time are negatives with target
//! `horizon_s` (as ViNG's negatives from distant parts of the data, clipped
//! at the horizon); closer pairs far apart in time are the same area
//! passed again, which is reachable, and are left out.

use super::descriptor::PlaceDescriptor;
use toponav_core::{normalize_angle, Pose2};

/// Number of pair features.
const FEATURES: usize = 8;
/// Ridge penalty on the weights (features are O(1)).
const LAMBDA: f64 = 1e-3;

/// The trained head: `predict = clamp(w . x, 0, horizon_s)`.
#[derive(Debug, Clone, PartialEq)]
pub struct ReachabilityHead {
    w: [f64; FEATURES],
    horizon_s: f64,
    /// Pairs farther apart than this are beyond the training data and
    /// predicted unreachable, metres.
    max_range_m: f64,
    /// Training pairs used (positives + negatives).
    pub pairs: usize,
    /// Root-mean-square error on the training pairs, seconds.
    pub rmse_s: f64,
}

fn features(a: &Pose2, da: &PlaceDescriptor, b: &Pose2, db: &PlaceDescriptor) -> [f64; FEATURES] {
    let d = a.position().dist(b.position());
    let th = normalize_angle(a.theta - b.theta).abs() / std::f64::consts::PI;
    let rd = da.ring_distance(db);
    let fd = da.feature_distance(db);
    [1.0, d, d * d / 10.0, th, rd, fd, rd * d, fd * d]
}

/// Solves `A w = b` (symmetric positive definite, small) by Gaussian
/// elimination with partial pivoting.
fn solve(mut a: [[f64; FEATURES]; FEATURES], mut b: [f64; FEATURES]) -> [f64; FEATURES] {
    for c in 0..FEATURES {
        let p = (c..FEATURES)
            .max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))
            .unwrap_or(c);
        a.swap(c, p);
        b.swap(c, p);
        let piv = a[c][c];
        if piv.abs() < 1e-12 {
            continue;
        }
        for r in 0..FEATURES {
            if r != c {
                let f = a[r][c] / piv;
                let pivot_row = a[c];
                for (x, p) in a[r][c..].iter_mut().zip(&pivot_row[c..]) {
                    *x -= f * p;
                }
                b[r] -= f * b[c];
            }
        }
    }
    let mut w = [0.0; FEATURES];
    for i in 0..FEATURES {
        w[i] = if a[i][i].abs() < 1e-12 {
            0.0
        } else {
            b[i] / a[i][i]
        };
    }
    w
}

impl ReachabilityHead {
    /// An untrained head that predicts from distance alone at `speed_mps`
    /// (used when the traversal has too few keyframes to fit).
    pub fn distance_only(speed_mps: f64, horizon_s: f64) -> Self {
        let mut w = [0.0; FEATURES];
        w[1] = 1.0 / speed_mps.max(1e-3);
        Self {
            w,
            horizon_s,
            max_range_m: horizon_s * speed_mps.max(1e-3),
            pairs: 0,
            rmse_s: f64::NAN,
        }
    }

    /// Fits the head on the places of one traversal (`(pose, descriptor,
    /// time_s)` in recording order).
    pub fn fit(
        places: &[(Pose2, PlaceDescriptor, f64)],
        horizon_s: f64,
        negative_radius_m: f64,
        speed_mps: f64,
    ) -> Self {
        let mut samples: Vec<([f64; FEATURES], f64)> = Vec::new();
        for (i, (pa, da, ta)) in places.iter().enumerate() {
            for (pb, db, tb) in places.iter().skip(i + 1) {
                let dt = tb - ta;
                let d = pa.position().dist(pb.position());
                // Negatives: far in time and at least `negative_radius_m`
                // apart in space. Closer pairs recorded far apart in time
                // are mostly the same area passed again on the tour, which
                // is reachable whatever the time between the two passes:
                // labelling them "far" taught the head that neighbouring
                // places are 7 s apart (they were driven in 1.3 s).
                let near = d >= negative_radius_m && d <= 2.0 * negative_radius_m;
                if dt <= horizon_s {
                    samples.push((features(pa, da, pb, db), dt.max(0.0)));
                } else if near {
                    samples.push((features(pa, da, pb, db), horizon_s));
                }
            }
        }
        if samples.len() < 4 * FEATURES {
            return Self::distance_only(speed_mps, horizon_s);
        }
        let mut ata = [[0.0; FEATURES]; FEATURES];
        let mut atb = [0.0; FEATURES];
        for (x, y) in &samples {
            for r in 0..FEATURES {
                atb[r] += x[r] * y;
                for c in 0..FEATURES {
                    ata[r][c] += x[r] * x[c];
                }
            }
        }
        let n = samples.len() as f64;
        for (r, row) in ata.iter_mut().enumerate() {
            row[r] += LAMBDA * n;
        }
        let w = solve(ata, atb);
        let mut head = Self {
            w,
            horizon_s,
            max_range_m: 2.0 * negative_radius_m,
            pairs: samples.len(),
            rmse_s: 0.0,
        };
        let se: f64 = samples.iter().map(|(x, y)| (head.raw(x) - y).powi(2)).sum();
        head.rmse_s = (se / n).sqrt();
        head
    }

    fn raw(&self, x: &[f64; FEATURES]) -> f64 {
        self.w.iter().zip(x).map(|(w, x)| w * x).sum::<f64>()
    }

    /// Predicted driving time from place `a` to place `b`, seconds, in
    /// `[0, horizon_s]` (the horizon means "not reachable directly").
    pub fn predict(&self, a: &Pose2, da: &PlaceDescriptor, b: &Pose2, db: &PlaceDescriptor) -> f64 {
        // The quadratic fit is only trusted where there was data.
        if a.position().dist(b.position()) > self.max_range_m {
            return self.horizon_s;
        }
        let v = self.raw(&features(a, da, b, db));
        if v.is_finite() {
            v.clamp(0.0, self.horizon_s)
        } else {
            self.horizon_s
        }
    }

    /// The horizon, seconds.
    pub fn horizon_s(&self) -> f64 {
        self.horizon_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn learns_time_from_a_straight_traversal() {
        // A robot driving along x at 0.5 m/s, a keyframe every second.
        let places: Vec<_> = (0..60)
            .map(|i| {
                (
                    Pose2::new(0.5 * i as f64, 0.0, 0.0),
                    PlaceDescriptor::default(),
                    i as f64,
                )
            })
            .collect();
        let head = ReachabilityHead::fit(&places, 10.0, 5.0, 0.5);
        assert!(head.pairs > 100);
        let d = PlaceDescriptor::default();
        let t2 = head.predict(
            &Pose2::new(0.0, 0.0, 0.0),
            &d,
            &Pose2::new(2.0, 0.0, 0.0),
            &d,
        );
        let t4 = head.predict(
            &Pose2::new(0.0, 0.0, 0.0),
            &d,
            &Pose2::new(4.0, 0.0, 0.0),
            &d,
        );
        assert!((t2 - 4.0).abs() < 1.0, "{t2}");
        assert!(t4 > t2 + 2.0, "{t4} {t2}");
        let far = head.predict(
            &Pose2::new(0.0, 0.0, 0.0),
            &d,
            &Pose2::new(40.0, 0.0, 0.0),
            &d,
        );
        assert_eq!(far, 10.0);
    }

    #[test]
    fn too_little_data_falls_back_to_distance() {
        let d = PlaceDescriptor::default();
        let head = ReachabilityHead::fit(&[(Pose2::default(), d.clone(), 0.0)], 10.0, 5.0, 0.5);
        assert_eq!(head.pairs, 0);
        let t = head.predict(&Pose2::default(), &d, &Pose2::new(1.0, 0.0, 0.0), &d);
        assert!((t - 2.0).abs() < 1e-9);
    }
}
