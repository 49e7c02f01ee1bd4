//! Worlds by seed, built once and shared: generating a world and
//! rasterising its coverage grid costs more than an episode's first
//! steps, and a vector env's copies and consecutive resets often ask for
//! the same world.

use crate::spec::{EnvSpec, Source};
use std::collections::VecDeque;
use std::sync::{Arc, Mutex};
use toponav_sim::coverage::FreeMask;
use toponav_sim::scenario::load_map_world;
use toponav_sim::world::World;

/// Worlds kept per process (least recently used dropped first).
const CAPACITY: usize = 64;

type Entry = (String, u64, Arc<World>, Arc<FreeMask>);
static CACHE: Mutex<VecDeque<Entry>> = Mutex::new(VecDeque::new());

/// A key naming the source and the settings worlds are built with.
fn key(spec: &EnvSpec) -> String {
    let src = match &spec.source {
        Source::Scenario(s) => s.name().to_string(),
        Source::Map { yaml, pairs } => format!("map:{}:{pairs:?}", yaml.display()),
    };
    format!(
        "{src}|{}",
        serde_json::to_string(&spec.config.sim).unwrap_or_default()
    )
}

/// The world of `seed` for `spec`, with its coverage grid.
pub fn world(spec: &EnvSpec, seed: u64) -> Result<(Arc<World>, Arc<FreeMask>), String> {
    let k = key(spec);
    {
        let mut c = CACHE.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(i) = c.iter().position(|e| e.0 == k && e.1 == seed) {
            let e = c.remove(i).expect("index found");
            let out = (e.2.clone(), e.3.clone());
            c.push_back(e);
            return Ok(out);
        }
    }
    let sim = &spec.config.sim;
    let w = match &spec.source {
        Source::Scenario(s) => s.generate(seed, sim).map_err(|e| e.to_string())?,
        Source::Map { yaml, pairs } => load_map_world(yaml, sim, seed, pairs)
            .map_err(|e| format!("{}: {e}", yaml.display()))?,
    };
    if w.pairs.is_empty() {
        return Err(format!(
            "world `{}` (seed {seed}) has no start/goal pairs",
            w.name
        ));
    }
    let w = Arc::new(w);
    let m = Arc::new(FreeMask::new(&w, sim.coverage.resolution));
    let mut c = CACHE.lock().unwrap_or_else(|e| e.into_inner());
    c.push_back((k, seed, w.clone(), m.clone()));
    while c.len() > CAPACITY {
        c.pop_front();
    }
    Ok((w, m))
}
