//! The discrete Bayesian filter over places that PlaceNav uses for
//! temporally consistent localisation on its map.
//!
//! Prediction: belief stays at a place with probability `stay`; the rest
//! spreads evenly over the places within `hops` edges (the robot moves
//! along the map, it does not jump). Correction: each place's belief is
//! multiplied by the likelihood `exp(-d / temperature)` of the current
//! descriptor's appearance distance `d` to the place's, and (our addition,
//! see the module docs) by a Gaussian odometry term.

use crate::experience::{PlaceDescriptor, PlaceGraph};
use toponav_core::Vec2;

/// Smallest belief a place keeps after normalisation (none: places the
/// motion model cannot reach stay at zero; an all-zero belief restarts
/// uniform).
const FLOOR: f64 = 0.0;

/// Belief over the places of one graph.
#[derive(Debug, Clone, PartialEq)]
pub struct PlaceFilter {
    /// Places within `hops` edges of each place (itself excluded).
    reach: Vec<Vec<usize>>,
    belief: Vec<f64>,
    stay: f64,
    temperature: f64,
}

impl PlaceFilter {
    /// A filter on `graph` (its edges at this moment define the motion
    /// model).
    pub fn new(graph: &PlaceGraph, hops: usize, stay: f64, temperature: f64) -> Self {
        let n = graph.len();
        let mut reach = Vec::with_capacity(n);
        let mut seen = vec![usize::MAX; n];
        for s in 0..n {
            let mut frontier = vec![s];
            let mut out = Vec::new();
            seen[s] = s;
            for _ in 0..hops {
                let mut next = Vec::new();
                for &u in &frontier {
                    for &(v, _) in graph.neighbours(u) {
                        if seen[v] != s {
                            seen[v] = s;
                            out.push(v);
                            next.push(v);
                        }
                    }
                }
                frontier = next;
            }
            out.sort_unstable();
            reach.push(out);
        }
        Self {
            reach,
            belief: vec![1.0 / n.max(1) as f64; n],
            stay,
            temperature,
        }
    }

    /// Starts from a Gaussian belief of `sigma_m` metres around `p` (map
    /// frame), the given initial pose.
    pub fn init_at(&mut self, graph: &PlaceGraph, p: Vec2, sigma_m: f64) {
        for (b, node) in self.belief.iter_mut().zip(graph.nodes()) {
            let d = node.pose.position().dist(p) / sigma_m;
            *b = (-0.5 * d * d).exp();
        }
        self.normalise();
    }

    fn normalise(&mut self) {
        let s: f64 = self.belief.iter().sum();
        let n = self.belief.len().max(1) as f64;
        if !(s.is_finite() && s > 0.0) {
            self.belief.iter_mut().for_each(|b| *b = 1.0 / n);
            return;
        }
        self.belief
            .iter_mut()
            .for_each(|b| *b = (*b / s).max(FLOOR));
    }

    /// One predict-correct cycle with the current descriptor and, when
    /// `odometry` is given as `(position, sigma_m)`, a Gaussian odometry
    /// term around the position odometry predicts (map frame, metres).
    pub fn update(
        &mut self,
        graph: &PlaceGraph,
        desc: &PlaceDescriptor,
        odometry: Option<(Vec2, f64)>,
    ) {
        let mut next = vec![0.0; self.belief.len()];
        for (i, &b) in self.belief.iter().enumerate() {
            let r = &self.reach[i];
            if r.is_empty() {
                next[i] += b;
                continue;
            }
            next[i] += b * self.stay;
            let share = b * (1.0 - self.stay) / r.len() as f64;
            for &j in r {
                next[j] += share;
            }
        }
        for (b, node) in next.iter_mut().zip(graph.nodes()) {
            let mut log_l = -node.descriptor.distance(desc) / self.temperature;
            if let Some((p, sigma)) = odometry {
                let z = node.pose.position().dist(p) / sigma;
                log_l -= 0.5 * z * z;
            }
            *b *= log_l.exp();
        }
        self.belief = next;
        self.normalise();
    }

    /// The most probable place (lowest index on ties), if any.
    pub fn best(&self) -> Option<usize> {
        self.belief
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1).then(b.0.cmp(&a.0)))
            .map(|(i, _)| i)
    }

    /// The belief, one value per place, summing to about 1.
    pub fn belief(&self) -> &[f64] {
        &self.belief
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experience::PlaceNode;
    use toponav_core::Pose2;

    fn desc(v: f32) -> PlaceDescriptor {
        let mut ring = vec![0.0; crate::experience::RINGS + 1];
        ring[0] = v;
        ring[1] = 1.0 - v;
        PlaceDescriptor {
            ring,
            feature: Vec::new(),
        }
    }

    #[test]
    fn belief_follows_the_chain_and_ignores_far_lookalikes() {
        // A chain 0-1-2-3-4; place 4 looks like place 1.
        let mut g = PlaceGraph::new();
        for (i, v) in [0.0, 0.25, 0.5, 0.75, 0.25].into_iter().enumerate() {
            g.add_node(PlaceNode {
                pose: Pose2::new(i as f64, 0.0, 0.0),
                descriptor: desc(v),
                time_s: i as f64,
            });
            if i > 0 {
                g.set_edge(i - 1, i, 1.0);
            }
        }
        let mut f = PlaceFilter::new(&g, 1, 0.5, 0.05);
        f.init_at(&g, Vec2::new(0.0, 0.0), 1.0);
        assert_eq!(f.best(), Some(0));
        // Seeing place 1's appearance: the filter moves to 1, not to its
        // look-alike 4, which the motion model cannot reach in one step.
        f.update(&g, &desc(0.25), None);
        assert_eq!(f.best(), Some(1));
        f.update(&g, &desc(0.5), None);
        assert_eq!(f.best(), Some(2));
        assert!((f.belief().iter().sum::<f64>() - 1.0).abs() < 1e-6);
    }
}
