//! Frontier bookkeeping for the frontier exploration reward `r_fe =
//! lambda_fe * N_fn / N_tn` (Section "Reward Structure").
//!
//! The paper does not define a frontier node; we make it concrete. The map
//! keeps a coarse explored grid (cells `explored_cell_m` wide, stored
//! sparsely) that the agent grows with [`TopoMap::mark_explored`] from its
//! pose and sensing radius. A node is a *frontier* while fewer than
//! `frontier_explored_fraction` of the cells within `frontier_radius_m` of
//! it (cells whose centre lies in that disc, plus the node's own cell) are
//! explored, i.e. while it sits next to unexplored space. Explored space
//! only grows and a reached frontier never becomes one again, so each node
//! is reported reached at most once: the count of those reports is `N_fn`.

use crate::error::{check_position, TopoMapError};
use crate::explored::MAX_DISC_CELLS;
use crate::map::TopoMap;
use toponav_core::Vec2;

impl TopoMap {
    /// Whether a node at `p` would be a frontier now.
    pub(crate) fn is_frontier_at(&self, p: Vec2) -> bool {
        self.explored
            .explored_fraction(p, self.config.frontier_radius_m)
            < self.config.frontier_explored_fraction
    }

    /// Marks the disc of `radius_m` metres around `center` (map frame)
    /// explored: the agent calls it with its position and sensing radius.
    /// Returns the ids (ascending) of the frontier nodes that stopped being
    /// frontiers, "frontier nodes reached" (`N_fn` of `r_fe`).
    ///
    /// Only nodes near the disc are re-evaluated (through the spatial hash),
    /// so the cost follows the disc's size and the nodes around it.
    pub fn mark_explored(&mut self, center: Vec2, radius_m: f64) -> Result<Vec<u32>, TopoMapError> {
        check_position("center", center)?;
        if !(radius_m.is_finite() && radius_m >= 0.0) {
            return Err(TopoMapError::arg(
                "radius_m",
                format!("must be finite and >= 0, got {radius_m}"),
            ));
        }
        if self.explored.disc_span(center, radius_m) > MAX_DISC_CELLS {
            return Err(TopoMapError::arg(
                "radius_m",
                format!(
                    "{radius_m} m covers more than {MAX_DISC_CELLS} cells of {} m",
                    self.config.explored_cell_m
                ),
            ));
        }
        self.explored.mark_disc(center, radius_m);
        // A node is affected when one of its disc cells was touched: that
        // cell's centre is within `frontier_radius_m` (+ half a diagonal for
        // its own cell) of the node and within `radius_m` (+ half a
        // diagonal) of `center`.
        let reach = radius_m
            + self.config.frontier_radius_m
            + self.config.explored_cell_m * std::f64::consts::SQRT_2;
        let mut candidates = Vec::new();
        self.grid.for_each_within(center, reach, &self.pos, |s, _| {
            if self.nodes[s as usize].frontier {
                candidates.push(s);
            }
        });
        let mut reached = Vec::new();
        for s in candidates {
            if !self.is_frontier_at(self.pos[s as usize]) {
                let n = &mut self.nodes[s as usize];
                n.frontier = false;
                self.frontier_nodes -= 1;
                reached.push(n.id);
            }
        }
        reached.sort_unstable();
        Ok(reached)
    }

    /// How many nodes are frontier nodes (kept up to date, O(1)).
    pub fn frontier_count(&self) -> usize {
        debug_assert_eq!(
            self.frontier_nodes,
            self.nodes.iter().filter(|n| n.frontier).count()
        );
        self.frontier_nodes
    }

    /// Ids of the frontier nodes, ascending.
    pub fn frontiers(&self) -> Vec<u32> {
        let mut v: Vec<u32> = self
            .nodes
            .iter()
            .filter(|n| n.frontier)
            .map(|n| n.id)
            .collect();
        v.sort_unstable();
        v
    }

    /// Whether the explored-grid cell containing `p` (map frame) is explored.
    pub fn is_explored(&self, p: Vec2) -> bool {
        p.is_finite() && self.explored.is_explored(p)
    }

    /// The paper's uncertainty `U(s)` for `r_ue`: the fraction of a 5x5
    /// grid of sample points (spacing `radius / 2.5`) within `radius` metres
    /// of `p` (map frame) that is not explored yet, in [0, 1].
    pub fn unexplored_fraction(&self, p: Vec2, radius: f64) -> f64 {
        let (mut unexplored, mut samples) = (0u32, 0u32);
        for i in -2..=2 {
            for j in -2..=2 {
                let q = p + Vec2::new(i as f64, j as f64) * (radius / 2.5);
                if q.dist(p) <= radius {
                    samples += 1;
                    unexplored += (!self.is_explored(q)) as u32;
                }
            }
        }
        unexplored as f64 / samples.max(1) as f64
    }

    /// Number of explored cells.
    pub fn explored_cell_count(&self) -> usize {
        self.explored.len()
    }

    /// Explored area, square metres (cells times cell area), for `r_ep`'s
    /// `Delta A`.
    pub fn explored_area_m2(&self) -> f64 {
        self.explored.area_m2()
    }
}

#[cfg(test)]
mod tests {
    use crate::{NodeKind, TopoMap, TopoMapConfig};
    use toponav_core::Vec2;

    #[test]
    fn node_in_explored_space_is_born_non_frontier() {
        let mut m = TopoMap::new(TopoMapConfig {
            feature_len: 2,
            ..Default::default()
        })
        .unwrap();
        assert!(m
            .mark_explored(Vec2::new(0.0, 0.0), 5.0)
            .unwrap()
            .is_empty());
        let id = m
            .add_node(NodeKind::Subgoal, Vec2::new(0.5, 0.5), vec![], 0.0, None)
            .unwrap();
        assert!(!m.node(id).unwrap().frontier);
        let far = m
            .add_node(NodeKind::Subgoal, Vec2::new(50.0, 0.0), vec![], 0.0, None)
            .unwrap();
        assert_eq!(m.frontiers(), vec![far]);
        assert!(m.is_explored(Vec2::new(1.0, 1.0)));
        assert!(!m.is_explored(Vec2::new(50.0, 0.0)));
        assert!(m.explored_area_m2() > 70.0);
    }

    #[test]
    fn frontier_count_follows_adds_marks_removals_and_loads() {
        let mut m = TopoMap::new(TopoMapConfig {
            feature_len: 2,
            ..Default::default()
        })
        .unwrap();
        let counted = |m: &TopoMap| m.frontiers().len();
        let mut ids = Vec::new();
        for i in 0..40 {
            let p = Vec2::new(3.0 * (i % 8) as f64, 3.0 * (i / 8) as f64);
            ids.push(m.add_node(NodeKind::Subgoal, p, vec![], 0.0, None).unwrap());
        }
        assert_eq!(m.frontier_count(), 40);
        m.mark_explored(Vec2::new(0.0, 0.0), 6.0).unwrap();
        assert_eq!(m.frontier_count(), counted(&m));
        assert!(m.frontier_count() < 40);
        // Removing a frontier node and a non-frontier node.
        let frontier = *m.frontiers().last().unwrap();
        let inner = ids[0];
        assert!(!m.node(inner).unwrap().frontier);
        m.remove_node(frontier).unwrap();
        m.remove_node(inner).unwrap();
        assert_eq!(m.frontier_count(), counted(&m));
        let back = TopoMap::from_json(&m.to_json(), "test").unwrap();
        assert_eq!(back.frontier_count(), m.frontier_count());
        assert_eq!(m.clone().frontier_count(), m.frontier_count());
    }

    #[test]
    fn absurd_radius_is_refused() {
        let mut m = TopoMap::default();
        assert!(m.mark_explored(Vec2::default(), 1e7).is_err());
        assert!(m.mark_explored(Vec2::default(), f64::NAN).is_err());
        assert!(m.mark_explored(Vec2::new(f64::INFINITY, 0.0), 1.0).is_err());
    }
}
