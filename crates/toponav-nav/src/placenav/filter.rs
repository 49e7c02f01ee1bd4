//! The discrete Bayesian filter over places that PlaceNav uses for
//! temporally consistent localisation along its route.
//!
//! As in PlaceNav, the belief lives on the places of the route being
//! followed, in order (here: the place the robot left last, then the
//! places still to visit), and the motion model is a forward window: from
//! route position `k` the belief moves to `k - 1 ..= k + 2` only
//! ([`WINDOW_BACK`], [`WINDOW_AHEAD`]). Within the window, the odometry
//! says how far along the route the robot moved: position `j` gets weight
//! `exp(-0.5 * ((s_j - s_k - advance) / motion_sigma_m)^2)`, `s` the arc
//! length along the route's places and `advance` the odometry displacement
//! along the route (projected on the direction from the most probable
//! place to the next) since the most probable place last changed (places are about
//! a metre apart and an update comes every few decimetres, so the
//! displacement of one update alone would never move the belief; once the
//! most probable place moves, the arc length it moved is taken off).
//! Odometry thus enters as relative motion, not as an absolute position
//! likelihood applied again at every update. Correction: each place's
//! belief is multiplied by the likelihood `exp(-d / temperature)` of the
//! current descriptor's appearance distance `d` to the place's.

use crate::experience::{PlaceDescriptor, PlaceGraph};
use toponav_core::Vec2;

/// Route positions the belief may move back per update (PlaceNav's
/// window, -1).
pub const WINDOW_BACK: usize = 1;
/// Route positions the belief may move ahead per update (PlaceNav's
/// window, +2).
pub const WINDOW_AHEAD: usize = 2;

/// Belief over the places of the route being followed.
#[derive(Debug, Clone, PartialEq)]
pub struct PlaceFilter {
    /// Places the belief lives on, in route order.
    route: Vec<usize>,
    /// Arc length of each route position from the first, metres (map
    /// frame distances between consecutive places' poses).
    arc: Vec<f64>,
    belief: Vec<f64>,
    /// Odometry distance since the most probable place last changed,
    /// metres.
    pending_m: f64,
    temperature: f64,
    motion_sigma_m: f64,
}

impl PlaceFilter {
    /// A filter with appearance `temperature` and motion-model standard
    /// deviation `motion_sigma_m` (metres); it holds no route yet.
    pub fn new(temperature: f64, motion_sigma_m: f64) -> Self {
        Self {
            route: Vec::new(),
            arc: Vec::new(),
            belief: Vec::new(),
            pending_m: 0.0,
            temperature,
            motion_sigma_m,
        }
    }

    /// Where the robot starts: the place of `graph` most probable under a
    /// Gaussian of `sigma_m` metres around `p` (map frame, the given initial
    /// pose) times the appearance likelihood of `desc` (lowest index on
    /// ties); `None` for an empty graph.
    pub fn initial_place(
        &self,
        graph: &PlaceGraph,
        p: Vec2,
        sigma_m: f64,
        desc: &PlaceDescriptor,
    ) -> Option<usize> {
        graph
            .nodes()
            .iter()
            .map(|node| {
                let z = node.pose.position().dist(p) / sigma_m;
                -0.5 * z * z - node.descriptor.distance(desc) / self.temperature
            })
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0)))
            .map(|(i, _)| i)
    }

    /// Follows `route` (places of `graph`, in order) from now on. Belief on
    /// places that stay on the route is kept; when none does, the robot is
    /// taken to be at the route's first place.
    pub fn set_route(&mut self, graph: &PlaceGraph, route: &[usize]) {
        if route == self.route.as_slice() {
            return;
        }
        let old: Vec<(usize, f64)> = self
            .route
            .iter()
            .copied()
            .zip(self.belief.iter().copied())
            .collect();
        let best = self.best();
        self.route = route.to_vec();
        self.arc.clear();
        let mut s = 0.0;
        for (k, &n) in route.iter().enumerate() {
            if k > 0 {
                let a = graph.nodes()[route[k - 1]].pose.position();
                s += a.dist(graph.nodes()[n].pose.position());
            }
            self.arc.push(s);
        }
        self.belief = route
            .iter()
            .map(|n| old.iter().filter(|o| o.0 == *n).map(|o| o.1).sum())
            .collect();
        if !self.normalise() {
            self.belief.iter_mut().for_each(|b| *b = 0.0);
            if let Some(b) = self.belief.first_mut() {
                *b = 1.0;
            }
        }
        if self.best() != best {
            self.pending_m = 0.0;
        }
    }

    /// Scales the belief to sum to 1; false (belief unchanged) when its sum
    /// is zero or not finite.
    fn normalise(&mut self) -> bool {
        let s: f64 = self.belief.iter().sum();
        if !(s.is_finite() && s > 0.0) {
            return false;
        }
        self.belief.iter_mut().for_each(|b| *b /= s);
        true
    }

    /// One predict-correct cycle: the robot moved by `moved` (map frame,
    /// metres) by odometry since the last update and now sees `desc`. Only
    /// the part of `moved` along the route counts as advance: along the
    /// direction from the most probable place to the one after it
    /// (driving around an obstacle beside the route is no progress on
    /// it).
    pub fn update(&mut self, graph: &PlaceGraph, desc: &PlaceDescriptor, moved: Vec2) {
        let n = self.route.len();
        if n == 0 {
            return;
        }
        let from = self.best_position();
        if let Some(k) = from.filter(|&k| k + 1 < n) {
            let a = graph.nodes()[self.route[k]].pose.position();
            let b = graph.nodes()[self.route[k + 1]].pose.position();
            let dir = b - a;
            let len = dir.norm();
            let along = moved.dot(dir) / len;
            if len > 0.0 && along.is_finite() {
                self.pending_m += along;
            }
        }
        self.predict_and_correct(graph, desc);
        let to = self.best_position();
        if let (Some(a), Some(b)) = (from, to) {
            if a != b {
                // Negative when the belief moved ahead of the odometry:
                // the next move then waits for the odometry to catch up.
                self.pending_m -= self.arc[b] - self.arc[a];
            }
        }
    }

    fn predict_and_correct(&mut self, graph: &PlaceGraph, desc: &PlaceDescriptor) {
        let n = self.route.len();
        let advance = self.pending_m;
        let sigma = self.motion_sigma_m;
        let mut next = vec![0.0; n];
        for (k, &b) in self.belief.iter().enumerate() {
            if b == 0.0 {
                continue;
            }
            let lo = k.saturating_sub(WINDOW_BACK);
            let hi = (k + WINDOW_AHEAD).min(n - 1);
            // Log-weights relative to the window's best, so that an
            // advance far beyond the window still moves the belief to the
            // window's end instead of underflowing to nothing.
            let lw: Vec<f64> = (lo..=hi)
                .map(|j| {
                    let z = (self.arc[j] - self.arc[k] - advance) / sigma;
                    -0.5 * z * z
                })
                .collect();
            let top = lw.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let w: Vec<f64> = lw.iter().map(|l| (l - top).exp()).collect();
            let total: f64 = w.iter().sum();
            for (j, wj) in (lo..=hi).zip(&w) {
                next[j] += b * wj / total;
            }
        }
        let before = next.clone();
        for (b, &place) in next.iter_mut().zip(&self.route) {
            *b *= (-graph.nodes()[place].descriptor.distance(desc) / self.temperature).exp();
        }
        self.belief = next;
        if !self.normalise() {
            // Appearance ruled out every place the motion allows: keep the
            // prediction.
            self.belief = before;
            self.normalise();
        }
    }

    /// The most probable route position (the earliest on ties), if any.
    fn best_position(&self) -> Option<usize> {
        self.belief
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1).then(b.0.cmp(&a.0)))
            .map(|(k, _)| k)
    }

    /// The most probable place on the route (the earliest on ties), if
    /// any.
    pub fn best(&self) -> Option<usize> {
        self.best_position().map(|k| self.route[k])
    }

    /// The belief, one value per route position, summing to about 1.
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
            code: Vec::new(),
        }
    }

    /// A chain of places 1 m apart; `looks[i]` is place i's appearance.
    fn chain(looks: &[f32]) -> PlaceGraph {
        let mut g = PlaceGraph::new();
        for (i, &v) in looks.iter().enumerate() {
            g.add_node(PlaceNode {
                pose: Pose2::new(i as f64, 0.0, 0.0),
                descriptor: desc(v),
                time_s: i as f64,
            });
            if i > 0 {
                g.set_edge(i - 1, i, 1.0);
            }
        }
        g
    }

    #[test]
    fn belief_moves_forward_with_odometry_and_ignores_far_lookalikes() {
        // Place 5 looks like place 1; all others are distinct.
        let g = chain(&[0.0, 0.2, 0.4, 0.6, 0.8, 0.2]);
        let mut f = PlaceFilter::new(0.1, 0.5);
        assert_eq!(
            f.initial_place(&g, Vec2::new(0.1, 0.0), 1.0, &desc(0.0)),
            Some(0)
        );
        f.set_route(&g, &[0, 1, 2, 3, 4, 5]);
        assert_eq!(f.best(), Some(0));
        // One metre driven, place 1's look: at 1, not at its look-alike 5,
        // which is outside the window.
        f.update(&g, &desc(0.2), Vec2::new(1.0, 0.0));
        assert_eq!(f.best(), Some(1));
        assert_eq!(f.belief()[5], 0.0);
        // Ambiguous views (as close to place 2 as to place 3): odometry
        // carries the belief ahead.
        f.update(&g, &desc(0.5), Vec2::new(1.0, 0.0));
        f.update(&g, &desc(0.5), Vec2::new(1.0, 0.0));
        assert_eq!(f.best(), Some(3));
        // Standing still, or driving across the route, the belief stays.
        f.update(&g, &desc(0.5), Vec2::new(0.0, 0.0));
        assert_eq!(f.best(), Some(3));
        f.update(&g, &desc(0.5), Vec2::new(0.0, 3.0));
        assert_eq!(f.best(), Some(3));
        assert!((f.belief().iter().sum::<f64>() - 1.0).abs() < 1e-9);
    }

    #[test]
    fn small_odometry_steps_add_up_to_the_next_place() {
        // Identical looks: only odometry tells the places apart.
        let g = chain(&[0.5; 6]);
        let mut f = PlaceFilter::new(0.1, 0.25);
        f.set_route(&g, &[0, 1, 2, 3, 4, 5]);
        let mut at = Vec::new();
        for _ in 0..12 {
            f.update(&g, &desc(0.5), Vec2::new(0.25, 0.0));
            at.push(f.best().unwrap());
        }
        // 3 m in steps of 0.25 m: one place per metre, never more than one
        // place ahead of the odometry.
        assert_eq!(at[11], 3, "{at:?}");
        for (i, &p) in at.iter().enumerate() {
            let driven = 0.25 * (i + 1) as f64;
            assert!((p as f64 - driven).abs() <= 1.0, "{at:?}");
        }
    }

    #[test]
    fn the_window_reaches_two_places_ahead_and_one_back_only() {
        let g = chain(&[0.0, 0.2, 0.4, 0.6, 0.8, 1.0]);
        let mut f = PlaceFilter::new(0.1, 0.5);
        f.set_route(&g, &[0, 1, 2, 3, 4, 5]);
        // A huge odometry jump cannot move the belief past position 2.
        f.update(&g, &desc(1.0), Vec2::new(50.0, 0.0));
        assert_eq!(f.best(), Some(2));
        assert!(f.belief()[3..].iter().all(|&b| b == 0.0));
    }

    #[test]
    fn a_new_route_keeps_the_belief_on_shared_places() {
        let g = chain(&[0.0, 0.2, 0.4, 0.6, 0.8, 1.0]);
        let mut f = PlaceFilter::new(0.1, 0.5);
        f.set_route(&g, &[0, 1, 2, 3]);
        f.update(&g, &desc(0.2), Vec2::new(1.0, 0.0));
        f.set_route(&g, &[1, 2, 3, 4]);
        assert_eq!(f.best(), Some(1));
        // No shared place: the robot is at the new route's first place.
        f.set_route(&g, &[5, 4]);
        assert_eq!(f.best(), Some(5));
        assert_eq!(f.belief(), &[1.0, 0.0]);
    }
}
