//! The planner's reusable search state ([`PlanScratch`], behind the map's
//! [`ScratchCell`]): flat arrays indexed by dense node slot, a generation
//! stamp that marks which entries belong to the current search, and the
//! open set's heap.

use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::sync::{Mutex, TryLockError};

/// Per-slot search state (16 bytes).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Cell {
    /// Best cost found so far, metres-equivalent.
    pub(crate) g: f64,
    /// Slot of the predecessor on the best path (`u32::MAX` at the source).
    pub(crate) parent: u32,
    /// `generation` while the slot is open in the current search,
    /// `generation + 1` once settled; anything else means unseen.
    pub(crate) stamp: u32,
}

/// Heap entry (16 bytes) ordered as a min-heap on `f`, then slot. Costs are
/// non-negative, so comparing IEEE bit patterns orders them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Item {
    pub(crate) f_bits: u64,
    pub(crate) slot: u32,
}

impl Ord for Item {
    fn cmp(&self, o: &Self) -> Ordering {
        o.f_bits.cmp(&self.f_bits).then(o.slot.cmp(&self.slot))
    }
}
impl PartialOrd for Item {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

/// Reusable search buffers.
#[derive(Debug, Default)]
pub(crate) struct PlanScratch {
    pub(crate) cells: Vec<Cell>,
    pub(crate) generation: u32,
    pub(crate) heap: BinaryHeap<Item>,
}

impl PlanScratch {
    /// Starts a search over `n` slots.
    pub(crate) fn begin(&mut self, n: usize) {
        if self.cells.len() < n {
            self.cells.resize(n, Cell::default());
        }
        if self.generation >= u32::MAX - 3 {
            self.cells.iter_mut().for_each(|c| c.stamp = 0);
            self.generation = 0;
        }
        self.generation += 2;
        self.heap.clear();
    }
}

/// The map's planning scratch behind a lock, so that planning takes `&self`
/// and the map stays `Sync`; a contended lock falls back to fresh buffers.
/// Cloning gives empty buffers.
#[derive(Debug, Default)]
pub(crate) struct ScratchCell(Mutex<PlanScratch>);

impl Clone for ScratchCell {
    fn clone(&self) -> Self {
        Self::default()
    }
}

impl ScratchCell {
    pub(crate) fn with<R>(&self, f: impl FnOnce(&mut PlanScratch) -> R) -> R {
        match self.0.try_lock() {
            Ok(mut g) => f(&mut g),
            Err(TryLockError::Poisoned(p)) => f(&mut p.into_inner()),
            Err(TryLockError::WouldBlock) => f(&mut PlanScratch::default()),
        }
    }
}
