//! Experiments the report runs beside the main evaluation, each on the
//! main plan's episodes: extra training seeds and injected faults.

pub mod faults;
pub mod seeds;
