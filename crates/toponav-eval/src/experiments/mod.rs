//! Experiments the report runs beside the main evaluation, each on the
//! main plan's episodes: extra training seeds, injected faults and the
//! other information arms.

pub mod arms;
pub mod faults;
pub mod seeds;
