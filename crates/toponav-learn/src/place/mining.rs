//! Triplet mining for the place descriptor: every sample's positives (same
//! world, near, similar heading, not a neighbouring frame of its own tour)
//! found once through a spatial hash grid, negatives drawn at random from
//! the same world far enough away.

use super::train::{PlaceSample, PlaceTrainConfig};
use rand::Rng;
use std::collections::{BTreeMap, HashMap};
use std::f64::consts::TAU;

/// Most positives kept per sample (evenly spaced over the sorted list), so
/// a robot standing still for minutes cannot blow up memory.
const MAX_POSITIVES: usize = 256;

/// Anchors tried per triplet before [`Miner::draw`] gives up.
const ANCHOR_TRIES: usize = 64;

/// Random negative candidates tried before a scan of the world.
const NEGATIVE_TRIES: usize = 32;

/// Absolute difference of two headings, radians in [0, pi].
pub(crate) fn heading_diff(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(TAU);
    d.min(TAU - d)
}

/// Squared distance between two samples' positions, m^2.
pub(crate) fn dist2(a: &PlaceSample, b: &PlaceSample) -> f64 {
    (a.x_m - b.x_m).powi(2) + (a.y_m - b.y_m).powi(2)
}

/// Positive lists and per-world sample lists of one training set.
#[derive(Debug, Clone)]
pub(crate) struct Miner {
    /// `pos[pos_off[i]..pos_off[i + 1]]` are sample `i`'s positives.
    pos_off: Vec<usize>,
    pos: Vec<u32>,
    /// Samples with at least one positive.
    pub anchors: Vec<u32>,
    /// Every world's samples, by world.
    by_world: BTreeMap<usize, Vec<u32>>,
    /// Squared negative radius, m^2.
    neg_r2: f64,
}

impl Miner {
    /// Finds every sample's positives (`samples.len()` must fit in `u32`).
    pub fn new(samples: &[PlaceSample], t: &PlaceTrainConfig) -> Self {
        let r = t.positive_radius_m;
        let cell = |s: &PlaceSample| ((s.x_m / r).floor() as i64, (s.y_m / r).floor() as i64);
        let mut by_world: BTreeMap<usize, Vec<u32>> = BTreeMap::new();
        let mut grid: HashMap<(usize, i64, i64), Vec<u32>> = HashMap::new();
        for (i, s) in samples.iter().enumerate() {
            by_world.entry(s.world).or_default().push(i as u32);
            let (cx, cy) = cell(s);
            grid.entry((s.world, cx, cy)).or_default().push(i as u32);
        }
        let mut pos_off = Vec::with_capacity(samples.len() + 1);
        let mut pos = Vec::new();
        let mut anchors = Vec::new();
        let mut found = Vec::new();
        pos_off.push(0);
        for (i, a) in samples.iter().enumerate() {
            found.clear();
            let (cx, cy) = cell(a);
            for gx in cx - 1..=cx + 1 {
                for gy in cy - 1..=cy + 1 {
                    let Some(list) = grid.get(&(a.world, gx, gy)) else {
                        continue;
                    };
                    found.extend(list.iter().copied().filter(|&j| {
                        let b = &samples[j as usize];
                        j as usize != i
                            && dist2(a, b) <= r * r
                            && heading_diff(a.heading_rad, b.heading_rad) <= t.positive_heading_rad
                            && (a.tour != b.tour
                                || (a.time_s - b.time_s).abs() >= t.positive_min_time_s)
                    }));
                }
            }
            found.sort_unstable();
            if found.len() > MAX_POSITIVES {
                let n = found.len();
                found = (0..MAX_POSITIVES)
                    .map(|k| found[k * n / MAX_POSITIVES])
                    .collect();
            }
            if !found.is_empty() {
                anchors.push(i as u32);
            }
            pos.extend_from_slice(&found);
            pos_off.push(pos.len());
        }
        Self {
            pos_off,
            pos,
            anchors,
            by_world,
            neg_r2: t.negative_radius_m * t.negative_radius_m,
        }
    }

    fn positives(&self, i: usize) -> &[u32] {
        &self.pos[self.pos_off[i]..self.pos_off[i + 1]]
    }

    /// A sample of `a`'s world at least the negative radius from it: random
    /// tries, then a scan of the world from a random start.
    fn negative<R: Rng + ?Sized>(
        &self,
        samples: &[PlaceSample],
        a: usize,
        rng: &mut R,
    ) -> Option<usize> {
        let world = self.by_world.get(&samples[a].world)?;
        let far = |j: u32| dist2(&samples[a], &samples[j as usize]) >= self.neg_r2;
        for _ in 0..NEGATIVE_TRIES {
            let j = world[rng.random_range(0..world.len())];
            if far(j) {
                return Some(j as usize);
            }
        }
        let start = rng.random_range(0..world.len());
        (0..world.len())
            .map(|k| world[(start + k) % world.len()])
            .find(|&j| far(j))
            .map(|j| j as usize)
    }

    /// One triplet `(anchor, positive, negative)` of sample indices: the
    /// anchor uniform over the samples that have a positive (redrawn, a
    /// bounded number of times, when its world has no negative for it),
    /// the positive uniform over its positives. `None` if no anchor works.
    pub fn draw<R: Rng + ?Sized>(
        &self,
        samples: &[PlaceSample],
        rng: &mut R,
    ) -> Option<(usize, usize, usize)> {
        if self.anchors.is_empty() {
            return None;
        }
        for _ in 0..ANCHOR_TRIES {
            let a = self.anchors[rng.random_range(0..self.anchors.len())] as usize;
            let ps = self.positives(a);
            let p = ps[rng.random_range(0..ps.len())] as usize;
            if let Some(n) = self.negative(samples, a, rng) {
                return Some((a, p, n));
            }
        }
        None
    }
}
