//! Re-identification: whether ROI features tell one landmark from another,
//! which is what the topological map's IsNewNode test relies on.

use std::collections::BTreeMap;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Triplet accuracy of ROI features, with Euclidean and cosine distances.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReidSummary {
    /// Triplets evaluated, count (0 when no anchor has both a positive and
    /// a negative; every other field is then 0).
    pub triplets: usize,
    /// Features that could serve as anchors, count.
    pub anchors: usize,
    /// Features left out because their length differs from the first
    /// feature's or they hold a non-finite value, count.
    pub skipped: usize,
    /// Fraction of triplets with `d(anchor, positive) < d(anchor,
    /// negative)`, Euclidean distance, in [0, 1] (0.5 is chance).
    pub accuracy: f32,
    /// Mean Euclidean anchor-positive distance, feature units.
    pub mean_positive_distance: f32,
    /// Mean Euclidean anchor-negative distance, feature units.
    pub mean_negative_distance: f32,
    /// Same as `accuracy` with the cosine distance `1 - cos(a, b)`, in
    /// [0, 1].
    pub cosine_accuracy: f32,
    /// Mean cosine anchor-positive distance, in [0, 2].
    pub mean_positive_cosine: f32,
    /// Mean cosine anchor-negative distance, in [0, 2].
    pub mean_negative_cosine: f32,
}

fn euclidean(a: &[f32], b: &[f32]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (*x as f64 - *y as f64).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// `1 - cos(a, b)`; a zero vector counts as orthogonal to everything.
fn cosine(a: &[f32], b: &[f32]) -> f64 {
    let dot: f64 = a.iter().zip(b).map(|(x, y)| *x as f64 * *y as f64).sum();
    let na = a.iter().map(|x| (*x as f64).powi(2)).sum::<f64>().sqrt();
    let nb = b.iter().map(|x| (*x as f64).powi(2)).sum::<f64>().sqrt();
    if na > 0.0 && nb > 0.0 {
        1.0 - dot / (na * nb)
    } else {
        1.0
    }
}

/// Triplet accuracy of `(instance_id, world_seed, feature)` ROI features.
///
/// A triplet is an anchor, a positive (the same landmark: same instance and
/// world, from another entry, i.e. another image) and a negative (another
/// landmark *of the same world*: the map's IsNewNode compares a landmark
/// with the nodes of the current world's map, and same-world negatives,
/// seen under the same lighting and terrain, are the harder case). It is
/// right when the anchor is strictly closer to the positive.
///
/// `max_triplets` triplets are drawn with replacement from a ChaCha8
/// stream seeded by `rng_seed`: a uniform anchor among those that have a
/// positive and a negative, then a uniform positive and negative, so the
/// result depends only on the inputs and the seed. Features whose length
/// differs from the first feature's, or that hold NaN or infinity, are
/// skipped and counted.
pub fn reid_accuracy(
    features: &[(u32, u64, Vec<f32>)],
    rng_seed: u64,
    max_triplets: usize,
) -> ReidSummary {
    let dim = features.first().map_or(0, |f| f.2.len());
    let usable: Vec<usize> = (0..features.len())
        .filter(|&i| features[i].2.len() == dim && features[i].2.iter().all(|x| x.is_finite()))
        .collect();
    // world -> instance -> entry indices (BTreeMaps: a deterministic order).
    let mut worlds: BTreeMap<u64, BTreeMap<u32, Vec<usize>>> = BTreeMap::new();
    for &i in &usable {
        let (inst, world, _) = &features[i];
        worlds
            .entry(*world)
            .or_default()
            .entry(*inst)
            .or_default()
            .push(i);
    }
    // Groups with a positive and a negative: (the landmark's entries, its
    // world's entries of other landmarks); anchors: (entry, group index).
    let mut groups: Vec<(&[usize], Vec<usize>)> = Vec::new();
    let mut anchors: Vec<(usize, usize)> = Vec::new();
    for insts in worlds.values() {
        for (inst, group) in insts {
            if group.len() < 2 {
                continue;
            }
            let negatives: Vec<usize> = insts
                .iter()
                .filter(|(other, _)| *other != inst)
                .flat_map(|(_, g)| g.iter().copied())
                .collect();
            if negatives.is_empty() {
                continue;
            }
            anchors.extend(group.iter().map(|&a| (a, groups.len())));
            groups.push((group, negatives));
        }
    }
    let mut s = ReidSummary {
        triplets: 0,
        anchors: anchors.len(),
        skipped: features.len() - usable.len(),
        accuracy: 0.0,
        mean_positive_distance: 0.0,
        mean_negative_distance: 0.0,
        cosine_accuracy: 0.0,
        mean_positive_cosine: 0.0,
        mean_negative_cosine: 0.0,
    };
    if anchors.is_empty() || max_triplets == 0 {
        return s;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(rng_seed);
    let (mut right, mut right_cos) = (0usize, 0usize);
    let (mut pos, mut neg, mut pos_cos, mut neg_cos) = (0f64, 0f64, 0f64, 0f64);
    for _ in 0..max_triplets {
        let (a, gi) = anchors[rng.random_range(0..anchors.len())];
        let (group, negatives) = &groups[gi];
        // A uniform member of the group other than the anchor.
        let mut k = rng.random_range(0..group.len() - 1);
        if group[k] == a {
            k = group.len() - 1;
        }
        let p = group[k];
        let n = negatives[rng.random_range(0..negatives.len())];
        let (fa, fp, fn_) = (&features[a].2, &features[p].2, &features[n].2);
        let (dp, dn) = (euclidean(fa, fp), euclidean(fa, fn_));
        let (cp, cn) = (cosine(fa, fp), cosine(fa, fn_));
        right += usize::from(dp < dn);
        right_cos += usize::from(cp < cn);
        pos += dp;
        neg += dn;
        pos_cos += cp;
        neg_cos += cn;
    }
    let t = max_triplets as f64;
    s.triplets = max_triplets;
    s.accuracy = (right as f64 / t) as f32;
    s.cosine_accuracy = (right_cos as f64 / t) as f32;
    s.mean_positive_distance = (pos / t) as f32;
    s.mean_negative_distance = (neg / t) as f32;
    s.mean_positive_cosine = (pos_cos / t) as f32;
    s.mean_negative_cosine = (neg_cos / t) as f32;
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_distr::{Distribution, StandardNormal};

    /// `per` noisy views of `instances` landmarks in each of two worlds:
    /// centre (a random unit-scale vector times `spread`) plus unit noise.
    fn clusters(spread: f32, instances: u32, per: usize) -> Vec<(u32, u64, Vec<f32>)> {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut g = move || -> f32 { StandardNormal.sample(&mut rng) };
        let mut out = Vec::new();
        for world in [3u64, 4] {
            for inst in 0..instances {
                let centre: Vec<f32> = (0..16).map(|_| g() * spread).collect();
                for _ in 0..per {
                    out.push((inst, world, centre.iter().map(|c| c + g() * 0.1).collect()));
                }
            }
        }
        out
    }

    #[test]
    fn separated_clusters_are_always_right() {
        let f = clusters(10.0, 5, 4);
        let s = reid_accuracy(&f, 7, 2000);
        assert_eq!((s.triplets, s.anchors, s.skipped), (2000, 40, 0));
        assert_eq!(s.accuracy, 1.0);
        assert_eq!(s.cosine_accuracy, 1.0);
        assert!(s.mean_positive_distance < s.mean_negative_distance / 10.0);
        assert!(s.mean_positive_cosine < s.mean_negative_cosine);
        // Deterministic from the seed.
        assert_eq!(s, reid_accuracy(&f, 7, 2000));
    }

    #[test]
    fn random_features_are_at_chance() {
        // No cluster structure: every view is pure noise.
        let f = clusters(0.0, 6, 5);
        let s = reid_accuracy(&f, 11, 4000);
        assert!((s.accuracy - 0.5).abs() < 0.05, "{}", s.accuracy);
        assert!(
            (s.cosine_accuracy - 0.5).abs() < 0.05,
            "{}",
            s.cosine_accuracy
        );
    }

    #[test]
    fn unusable_inputs_give_zero_triplets() {
        // Singletons only: no positive.
        let f = vec![(1, 0, vec![0.0, 1.0]), (2, 0, vec![1.0, 0.0])];
        assert_eq!(reid_accuracy(&f, 0, 10).triplets, 0);
        // One instance per world: no same-world negative.
        let f = vec![
            (1, 0, vec![0.0; 2]),
            (1, 0, vec![1.0; 2]),
            (2, 1, vec![3.0; 2]),
        ];
        assert_eq!(reid_accuracy(&f, 0, 10).triplets, 0);
        // Wrong length and NaN are skipped.
        let f = vec![
            (1, 0, vec![0.0, 0.0]),
            (1, 0, vec![0.1, 0.0]),
            (2, 0, vec![5.0, 5.0]),
            (2, 0, vec![5.0]),
            (2, 0, vec![f32::NAN, 5.0]),
        ];
        let s = reid_accuracy(&f, 0, 50);
        assert_eq!((s.skipped, s.anchors, s.triplets), (2, 2, 50));
        assert_eq!(s.accuracy, 1.0);
        assert_eq!(reid_accuracy(&[], 0, 10).triplets, 0);
    }
}
