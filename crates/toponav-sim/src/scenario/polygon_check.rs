//! Checks of a user polygon's outline before it becomes an obstacle: a
//! bounded vertex count ([`MAX_POLYGON_VERTICES`], so the check and the
//! ray casting stay proportionate) and a simple outline (no two edges
//! cross or touch, except neighbours at their shared vertex). A
//! self-intersecting outline has no well-defined inside: the ray caster
//! and the collision test would disagree about where the obstacle is.

use toponav_core::Vec2;

/// Most vertices a world file's polygon may have. Ours: 4 096 (the
/// all-pairs edge test is then 8 M segment tests at most).
pub const MAX_POLYGON_VERTICES: usize = 4096;

/// Twice the signed area of the triangle `a b c` (> 0: counter-clockwise).
fn orient(a: Vec2, b: Vec2, c: Vec2) -> f64 {
    (b - a).cross(c - a)
}

/// Whether `q` lies on the segment `a b` (given that the three are collinear).
fn on_segment(a: Vec2, b: Vec2, q: Vec2) -> bool {
    q.x >= a.x.min(b.x) && q.x <= a.x.max(b.x) && q.y >= a.y.min(b.y) && q.y <= a.y.max(b.y)
}

/// Whether the closed segments `p1 p2` and `q1 q2` share a point.
fn segments_meet(p1: Vec2, p2: Vec2, q1: Vec2, q2: Vec2) -> bool {
    let (d1, d2) = (orient(q1, q2, p1), orient(q1, q2, p2));
    let (d3, d4) = (orient(p1, p2, q1), orient(p1, p2, q2));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    (d1 == 0.0 && on_segment(q1, q2, p1))
        || (d2 == 0.0 && on_segment(q1, q2, p2))
        || (d3 == 0.0 && on_segment(p1, p2, q1))
        || (d4 == 0.0 && on_segment(p1, p2, q2))
}

/// The first pair of edges `(i, j)` (edge `i` runs from vertex `i` to
/// vertex `i + 1`, the last back to vertex 0) that cross or touch other
/// than at a shared vertex of neighbours; `None` for a simple outline.
/// Repeated consecutive vertices count as touching edges.
pub fn first_crossing(v: &[Vec2]) -> Option<(usize, usize)> {
    let n = v.len();
    let edge = |i: usize| (v[i], v[(i + 1) % n]);
    if let Some(i) = (0..n).find(|&i| v[i] == v[(i + 1) % n]) {
        return Some((i, (i + 1) % n));
    }
    for i in 0..n {
        let (a, b) = edge(i);
        for j in i + 1..n {
            let neighbours = j == i + 1 || (i == 0 && j == n - 1);
            let (c, d) = edge(j);
            if neighbours {
                // Neighbours share one vertex; they must not fold back
                // onto each other (collinear and overlapping).
                let (shared, other_a, other_b) = if j == i + 1 { (b, a, d) } else { (a, b, c) };
                if orient(other_a, shared, other_b) == 0.0
                    && (on_segment(shared, other_b, other_a)
                        || on_segment(shared, other_a, other_b))
                {
                    return Some((i, j));
                }
                continue;
            }
            if segments_meet(a, b, c, d) {
                return Some((i, j));
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pts(p: &[(f64, f64)]) -> Vec<Vec2> {
        p.iter().map(|&(x, y)| Vec2::new(x, y)).collect()
    }

    #[test]
    fn simple_outlines_pass_and_crossings_are_found() {
        assert_eq!(
            first_crossing(&pts(&[(0.0, 0.0), (1.0, 0.0), (0.5, 1.0)])),
            None
        );
        // A concave (but simple) arrow head.
        let arrow = pts(&[(0.0, 0.0), (2.0, 1.0), (0.0, 2.0), (0.7, 1.0)]);
        assert_eq!(first_crossing(&arrow), None);
        // A bow tie: edges 0 and 2 cross.
        let bow = pts(&[(0.0, 0.0), (1.0, 1.0), (1.0, 0.0), (0.0, 1.0)]);
        assert_eq!(first_crossing(&bow), Some((0, 2)));
        // A vertex on a non-neighbouring edge (touching).
        let touch = pts(&[(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (1.0, 0.0), (0.0, 2.0)]);
        assert!(first_crossing(&touch).is_some());
        // A repeated vertex and an outline that folds back on itself.
        assert!(first_crossing(&pts(&[(0.0, 0.0), (0.0, 0.0), (1.0, 0.0), (0.0, 1.0)])).is_some());
        assert!(first_crossing(&pts(&[(0.0, 0.0), (2.0, 0.0), (1.0, 0.0)])).is_some());
    }
}
