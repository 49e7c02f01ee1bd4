//! Uniform hash grid over node positions, so that gating, nearest-neighbour
//! and radius queries cost in proportion to the nodes nearby, not to the
//! size of the map.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};
use toponav_core::Vec2;

/// A small multiplicative hasher for integer keys (cell coordinates, ids).
/// Keys are not attacker-controlled, so a non-cryptographic hash is fine.
#[derive(Default, Clone, Copy)]
pub(crate) struct FastHasher(u64);

impl Hasher for FastHasher {
    #[inline]
    fn finish(&self) -> u64 {
        // Final avalanche (splitmix64's mixer) so that high bits vary too.
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    #[inline]
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }
    #[inline]
    fn write_u32(&mut self, i: u32) {
        self.write_u64(u64::from(i));
    }
    #[inline]
    fn write_i32(&mut self, i: i32) {
        self.write_u64(u64::from(i as u32));
    }
    #[inline]
    fn write_u64(&mut self, i: u64) {
        self.0 = (self.0.rotate_left(26) ^ i).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    }
}

/// `HashMap` with [`FastHasher`].
pub(crate) type FastMap<K, V> = HashMap<K, V, BuildHasherDefault<FastHasher>>;

/// Integer coordinates of a grid cell.
pub(crate) type CellKey = (i32, i32);

/// Cell of `p` in a grid of cells `1 / inv` wide (saturating at the `i32`
/// range, so absurd but finite coordinates share border cells).
#[inline]
pub(crate) fn cell_of(p: Vec2, inv: f64) -> CellKey {
    ((p.x * inv).floor() as i32, (p.y * inv).floor() as i32)
}

/// Inclusive cell range covering the disc of `radius` around `c`.
#[inline]
pub(crate) fn cell_range(c: Vec2, radius: f64, inv: f64) -> (i64, i64, i64, i64) {
    let lo = cell_of(Vec2::new(c.x - radius, c.y - radius), inv);
    let hi = cell_of(Vec2::new(c.x + radius, c.y + radius), inv);
    (
        i64::from(lo.0),
        i64::from(hi.0),
        i64::from(lo.1),
        i64::from(hi.1),
    )
}

/// Hash grid of dense node slots keyed by cell.
#[derive(Debug, Clone)]
pub(crate) struct SpatialHash {
    cell_m: f64,
    inv: f64,
    cells: FastMap<CellKey, Vec<u32>>,
}

impl SpatialHash {
    /// An empty grid with cells `cell_m` metres wide.
    pub(crate) fn new(cell_m: f64) -> Self {
        Self {
            cell_m,
            inv: 1.0 / cell_m,
            cells: FastMap::default(),
        }
    }

    /// Room for `cells` more occupied cells without rehashing.
    pub(crate) fn reserve(&mut self, cells: usize) {
        self.cells.reserve(cells);
    }

    /// Adds `slot` at position `p`.
    pub(crate) fn insert(&mut self, slot: u32, p: Vec2) {
        self.cells
            .entry(cell_of(p, self.inv))
            .or_default()
            .push(slot);
    }

    /// Removes `slot`, which was inserted at `p`.
    pub(crate) fn remove(&mut self, slot: u32, p: Vec2) {
        let key = cell_of(p, self.inv);
        if let Some(v) = self.cells.get_mut(&key) {
            if let Some(i) = v.iter().position(|&s| s == slot) {
                v.swap_remove(i);
            }
            if v.is_empty() {
                self.cells.remove(&key);
            }
        }
    }

    /// Moves `slot` from `old` to `new` position.
    pub(crate) fn relocate(&mut self, slot: u32, old: Vec2, new: Vec2) {
        if cell_of(old, self.inv) != cell_of(new, self.inv) {
            self.remove(slot, old);
            self.insert(slot, new);
        }
    }

    /// Renames `old_slot` (stored at `p`) to `new_slot`.
    pub(crate) fn rename(&mut self, old_slot: u32, new_slot: u32, p: Vec2) {
        if let Some(v) = self.cells.get_mut(&cell_of(p, self.inv)) {
            for s in v.iter_mut().filter(|s| **s == old_slot) {
                *s = new_slot;
            }
        }
    }

    /// Calls `f(slot, squared distance)` for every slot within `radius`
    /// metres (inclusive) of `c`.
    pub(crate) fn for_each_within(
        &self,
        c: Vec2,
        radius: f64,
        pos: &[Vec2],
        mut f: impl FnMut(u32, f64),
    ) {
        let r2 = radius * radius;
        let mut visit = |slots: &Vec<u32>| {
            for &s in slots {
                let d2 = (pos[s as usize] - c).norm_sq();
                if d2 <= r2 {
                    f(s, d2);
                }
            }
        };
        let (x0, x1, y0, y1) = cell_range(c, radius, self.inv);
        let span = (x1 - x0 + 1).saturating_mul(y1 - y0 + 1);
        if span > self.cells.len() as i64 {
            self.cells.values().for_each(visit);
            return;
        }
        for x in x0..=x1 {
            for y in y0..=y1 {
                if let Some(v) = self.cells.get(&(x as i32, y as i32)) {
                    visit(v);
                }
            }
        }
    }

    /// The accepted slot nearest to `c` and its squared distance: rings of
    /// cells are searched outwards until no closer slot can exist, falling
    /// back to a scan of all occupied cells once the rings would cover more
    /// cells than are occupied.
    pub(crate) fn nearest(
        &self,
        c: Vec2,
        pos: &[Vec2],
        accept: impl Fn(u32) -> bool,
    ) -> Option<(u32, f64)> {
        let consider = |best: &mut Option<(u32, f64)>, slots: &Vec<u32>| {
            for &s in slots {
                if !accept(s) {
                    continue;
                }
                let d2 = (pos[s as usize] - c).norm_sq();
                if best.is_none_or(|(bs, bd)| d2 < bd || (d2 == bd && s < bs)) {
                    *best = Some((s, d2));
                }
            }
        };
        let mut best: Option<(u32, f64)> = None;
        if self.cells.is_empty() {
            return None;
        }
        let (cx, cy) = cell_of(c, self.inv);
        let (cx, cy) = (i64::from(cx), i64::from(cy));
        let occupied = self.cells.len() as i64;
        let mut r: i64 = 0;
        loop {
            if (2 * r + 1) * (2 * r + 1) > occupied.saturating_mul(2) {
                let mut all = None;
                self.cells.values().for_each(|v| consider(&mut all, v));
                return all;
            }
            for x in cx - r..=cx + r {
                let step = if x == cx - r || x == cx + r {
                    1
                } else {
                    2 * r.max(1)
                };
                let mut y = cy - r;
                while y <= cy + r {
                    if let (Ok(kx), Ok(ky)) = (i32::try_from(x), i32::try_from(y)) {
                        if let Some(v) = self.cells.get(&(kx, ky)) {
                            consider(&mut best, v);
                        }
                    }
                    y += step;
                }
            }
            // Every slot in ring r + 1 or beyond is at least r cells away.
            if let Some((_, d2)) = best {
                let reach = r as f64 * self.cell_m;
                if d2 <= reach * reach {
                    return best;
                }
            }
            r += 1;
        }
    }

    /// Number of occupied cells.
    #[cfg(test)]
    pub(crate) fn occupied_cells(&self) -> usize {
        self.cells.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lcg(state: &mut u64) -> f64 {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*state >> 11) as f64 / (1u64 << 53) as f64
    }

    #[test]
    fn nearest_and_within_match_brute_force() {
        let mut s = 7u64;
        let pos: Vec<Vec2> = (0..500)
            .map(|_| Vec2::new(lcg(&mut s) * 100.0 - 50.0, lcg(&mut s) * 100.0 - 50.0))
            .collect();
        let mut g = SpatialHash::new(3.0);
        for (i, &p) in pos.iter().enumerate() {
            g.insert(i as u32, p);
        }
        for _ in 0..200 {
            let q = Vec2::new(lcg(&mut s) * 300.0 - 150.0, lcg(&mut s) * 300.0 - 150.0);
            let (bs, bd) = g.nearest(q, &pos, |_| true).unwrap();
            let brute = pos
                .iter()
                .map(|p| (*p - q).norm_sq())
                .fold(f64::INFINITY, f64::min);
            assert_eq!(bd, brute);
            assert_eq!((pos[bs as usize] - q).norm_sq(), brute);
            let r = lcg(&mut s) * 10.0;
            let mut got = Vec::new();
            g.for_each_within(q, r, &pos, |s, _| got.push(s));
            got.sort_unstable();
            let want: Vec<u32> = (0..pos.len() as u32)
                .filter(|&i| (pos[i as usize] - q).norm_sq() <= r * r)
                .collect();
            assert_eq!(got, want);
        }
        assert!(g.nearest(Vec2::default(), &pos, |_| false).is_none());
    }

    #[test]
    fn remove_relocate_rename_keep_cells_consistent() {
        let mut pos = vec![Vec2::new(0.5, 0.5), Vec2::new(10.0, 10.0)];
        let mut g = SpatialHash::new(3.0);
        g.insert(0, pos[0]);
        g.insert(1, pos[1]);
        g.relocate(0, pos[0], Vec2::new(20.0, 0.0));
        pos[0] = Vec2::new(20.0, 0.0);
        assert_eq!(
            g.nearest(Vec2::new(19.0, 0.0), &pos, |_| true).unwrap().0,
            0
        );
        g.remove(1, pos[1]);
        assert_eq!(g.occupied_cells(), 1);
        g.rename(0, 1, pos[0]);
        pos.swap(0, 1);
        assert_eq!(g.nearest(Vec2::new(0.0, 0.0), &pos, |_| true).unwrap().0, 1);
    }
}
