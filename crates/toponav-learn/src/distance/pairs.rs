//! Training pairs for the temporal-distance network, from the places of
//! teach tours (in recording order, map-frame poses, times).
//!
//! As ViNG's distance network is trained on its prior trajectories:
//! - **positives**: two places of one tour at most `horizon_s` apart in
//!   time; target their time difference, both directions, with the
//!   relative pose known and from appearance alone;
//! - **negatives with poses**: places `negative_radius_m` to twice that
//!   apart in space, recorded more than `horizon_s` apart; target the
//!   horizon ("not reachable directly");
//! - **negatives from appearance**: places at least `negative_radius_m`
//!   apart recorded more than `horizon_s` apart; target the horizon;
//! - **revisits**: pairs closer than `negative_radius_m` but recorded more
//!   than `horizon_s` apart are the same area passed again, often facing
//!   another way (so the camera sees other landmarks). They are reachable,
//!   at a time the tour did not measure; when the first place's own LiDAR
//!   scan shows the way to the second free (the caller's `visible`), their
//!   target is the straight-line drive at the tour's mean speed (clipped
//!   to the horizon), with the pose and from appearance alone; revisits
//!   behind a wall are left out. Without them the network learns that
//!   a place seen from another heading is far away, and localisation on a
//!   route driven the other way jumps between places.
//!
//! Negatives are sampled to at most the number of positives of the same
//! kind, revisits to at most the number of positives, and each tour gives
//! at most `max_pairs_per_tour` pairs.

use rand::seq::SliceRandom;
use rand::Rng;
use toponav_nav::experience::{pair_feature_len, pair_features, PlaceNode};

/// How pairs are drawn from a tour.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairSampling {
    /// Targets are clipped to this, seconds.
    pub horizon_s: f64,
    /// Negatives are at least this far apart, metres.
    pub negative_radius_m: f64,
    /// Pairs kept per tour (at most).
    pub max_pairs_per_tour: usize,
}

/// Feature rows and targets.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PairSet {
    /// Inputs per row.
    pub inputs: usize,
    /// `len x inputs` features, row-major.
    pub x: Vec<f32>,
    /// Targets, fractions of the horizon in `[0, 1]`.
    pub y: Vec<f32>,
    /// Whether each row has its relative pose.
    pub pose_known: Vec<bool>,
}

/// One pair before its features are written: `(from, to, with pose, target
/// seconds)`.
type Pair = (usize, usize, bool, f64);

impl PairSet {
    /// An empty set for descriptors with `feature_len` features.
    pub fn new(feature_len: usize) -> Self {
        Self {
            inputs: pair_feature_len(feature_len),
            ..Self::default()
        }
    }

    /// Rows.
    pub fn len(&self) -> usize {
        self.y.len()
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.y.is_empty()
    }

    /// Adds the pairs of one tour's places; returns how many.
    pub fn add_tour<R: Rng + ?Sized>(
        &mut self,
        places: &[PlaceNode],
        s: &PairSampling,
        feature_len: usize,
        visible: &dyn Fn(usize, usize) -> bool,
        rng: &mut R,
    ) -> usize {
        let [pos, mut neg_pose, mut neg_app, mut revisit] = candidate_pairs(places, s, visible);
        neg_pose.shuffle(rng);
        neg_app.shuffle(rng);
        revisit.shuffle(rng);
        let n_pose = pos.iter().filter(|p| p.2).count();
        let n_app = pos.len() - n_pose;
        neg_pose.truncate(n_pose);
        neg_app.truncate(n_app);
        revisit.truncate(pos.len());
        let mut all = pos;
        all.extend(neg_pose);
        all.extend(neg_app);
        all.extend(revisit);
        if all.len() > s.max_pairs_per_tour {
            all.shuffle(rng);
            all.truncate(s.max_pairs_per_tour);
        }
        let start = self.x.len();
        self.x.resize(start + all.len() * self.inputs, 0.0);
        for (k, &(i, j, with_pose, t)) in all.iter().enumerate() {
            let (a, b) = (&places[i], &places[j]);
            let row = &mut self.x[start + k * self.inputs..start + (k + 1) * self.inputs];
            let poses = with_pose.then_some((&a.pose, &b.pose));
            pair_features(poses, &a.descriptor, &b.descriptor, feature_len, row);
            self.y.push((t / s.horizon_s).clamp(0.0, 1.0) as f32);
            self.pose_known.push(with_pose);
        }
        all.len()
    }
}

/// The tour's mean speed (path length over duration), metres per second.
fn mean_speed(places: &[PlaceNode]) -> f64 {
    let len: f64 = places
        .windows(2)
        .map(|w| w[0].pose.position().dist(w[1].pose.position()))
        .sum();
    let dur = match (places.first(), places.last()) {
        (Some(a), Some(b)) => b.time_s - a.time_s,
        _ => 0.0,
    };
    if dur.is_finite() && dur > 0.0 && len > 0.0 {
        len / dur
    } else {
        0.0
    }
}

/// Positives, pose negatives, appearance negatives and revisits of one
/// tour.
fn candidate_pairs(
    places: &[PlaceNode],
    s: &PairSampling,
    visible: &dyn Fn(usize, usize) -> bool,
) -> [Vec<Pair>; 4] {
    let mut out: [Vec<Pair>; 4] = Default::default();
    let [pos, neg_pose, neg_app, revisit] = &mut out;
    let r = s.negative_radius_m;
    let speed = mean_speed(places);
    for (i, a) in places.iter().enumerate() {
        for (j, b) in places.iter().enumerate().skip(i + 1) {
            let dt = b.time_s - a.time_s;
            if !dt.is_finite() {
                continue;
            }
            let d = a.pose.position().dist(b.pose.position());
            if dt <= s.horizon_s {
                let t = dt.max(0.0);
                pos.extend([(i, j, true, t), (j, i, true, t), (i, j, false, t)]);
            } else if d >= r {
                if d <= 2.0 * r {
                    neg_pose.extend([(i, j, true, s.horizon_s), (j, i, true, s.horizon_s)]);
                }
                neg_app.push((i, j, false, s.horizon_s));
            } else if speed > 0.0 && visible(i, j) {
                let t = (d / speed).min(s.horizon_s);
                revisit.extend([(i, j, true, t), (j, i, true, t), (i, j, false, t)]);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use toponav_core::Pose2;
    use toponav_nav::experience::PlaceDescriptor;

    #[test]
    fn pairs_follow_the_documented_rules() {
        // A straight drive out and back: 0..20 m at 1 m/s, then back.
        let places: Vec<PlaceNode> = (0..41)
            .map(|k| PlaceNode {
                pose: Pose2::new(if k <= 20 { k } else { 40 - k } as f64, 0.0, 0.0),
                descriptor: PlaceDescriptor::default(),
                time_s: k as f64,
            })
            .collect();
        let s = PairSampling {
            horizon_s: 5.5,
            negative_radius_m: 3.0,
            max_pairs_per_tour: 100_000,
        };
        let all = |_: usize, _: usize| true;
        let [pos, neg_pose, neg_app, revisit] = candidate_pairs(&places, &s, &all);
        assert!(pos.iter().all(|p| p.3 <= 5.5));
        assert!(neg_pose.iter().all(|p| p.3 == 5.5 && p.2));
        // The place passed again (0 m at t = 0 and t = 40) is no negative
        // but a revisit, at the straight-line time (here 0 s).
        assert!(!neg_app.iter().any(|&(i, j, ..)| i == 0 && j == 40));
        assert!(revisit.contains(&(0, 40, true, 0.0)));
        assert!(revisit.iter().all(|p| p.3 < 3.0));
        // Behind a wall (not visible): no revisits.
        let none = |_: usize, _: usize| false;
        assert!(candidate_pairs(&places, &s, &none)[3].is_empty());
        let mut set = PairSet::new(0);
        let n = set.add_tour(&places, &s, 0, &all, &mut ChaCha8Rng::seed_from_u64(1));
        assert_eq!(set.len(), n);
        assert_eq!(set.x.len(), n * set.inputs);
        let negs = set.y.iter().filter(|&&y| y == 1.0).count();
        assert!(negs > 0 && negs <= n / 2, "{negs} of {n}");
        assert!(set.y.iter().all(|y| (0.0..=1.0).contains(y)));
        // The cap holds.
        let capped = PairSampling {
            max_pairs_per_tour: 10,
            ..s
        };
        let mut small = PairSet::new(0);
        assert_eq!(
            small.add_tour(&places, &capped, 0, &all, &mut ChaCha8Rng::seed_from_u64(1)),
            10
        );
    }
}
