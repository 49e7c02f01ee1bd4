//! What the offline-trained models of the baselines share (`ving`/`ltvn`'s
//! temporal-distance network, [`crate::distance`]; `placenav`'s place
//! descriptor, [`crate::place`]): the check that their training and
//! held-out worlds stay in their seed ranges, the teach tour of one world
//! they learn from, and the process-wide copy of loaded weights.

use crate::error::EvalError;
use crate::perception::{resolve, DetectorChoice};
use crate::teach::teach_traversal;
use crate::TopoNavConfig;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use toponav_core::{Experience, SeedRange};
use toponav_sim::coverage::FreeMask;
use toponav_sim::Scenario;

/// Checks that `worlds` training worlds from `seed` and `val_worlds`
/// held-out worlds from `val_seed` (per scenario, 1..=1000 each) stay in
/// the training and validation seed ranges; messages name the option.
pub fn check_world_seeds(
    (seed, worlds): (u64, u64),
    (val_seed, val_worlds): (u64, u64),
) -> Result<(), EvalError> {
    let bad = |m: String| Err(EvalError::Invalid(m));
    let in_range = |s: u64, n: u64, r: SeedRange| {
        SeedRange::of(s) == Some(r) && s.checked_add(n).is_some_and(|e| e <= r.end())
    };
    if !(1..=1000).contains(&worlds) || !(1..=1000).contains(&val_worlds) {
        return bad("--worlds and --val-worlds: must be in 1..=1000 per scenario".into());
    }
    if !in_range(seed, worlds, SeedRange::Training) {
        return bad(format!(
            "--seed: {seed} + {worlds} worlds must stay in the training seeds 0..{}",
            SeedRange::Training.end()
        ));
    }
    if !in_range(val_seed, val_worlds, SeedRange::Validation) {
        return bad(format!(
            "--val-seed: {val_seed} + {val_worlds} worlds must stay in the validation seeds {}..{}",
            SeedRange::Validation.start(),
            SeedRange::Validation.end()
        ));
    }
    Ok(())
}

/// The teach tour (CNN detector) of the `scenario` world of seed
/// `world_seed`, its waypoints drawn with `tour_seed`.
pub fn teach_tour(
    cfg: &TopoNavConfig,
    scenario: Scenario,
    world_seed: u64,
    tour_seed: u64,
) -> Result<Experience, EvalError> {
    let world = Arc::new(scenario.generate(world_seed, &cfg.sim)?);
    let mask = Arc::new(FreeMask::new(&world, cfg.sim.coverage.resolution));
    teach_traversal(&world, &mask, cfg, tour_seed, DetectorChoice::Cnn)
}

/// Loaded models by resolved path, one per process.
pub type ModelCache<T> = Mutex<BTreeMap<PathBuf, Arc<T>>>;

/// The model stored at `path` (a relative path is looked up in the working
/// folder, then in the repository), loaded with `load` once per process
/// and kept in `cache`; a load error becomes an input error whose message
/// is `explain(error)`.
pub fn shared_model<T, E>(
    cache: &ModelCache<T>,
    path: &str,
    load: impl FnOnce(&Path) -> Result<T, E>,
    explain: impl FnOnce(E) -> String,
) -> Result<Arc<T>, EvalError> {
    let p = resolve(path);
    let mut cache = cache.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(m) = cache.get(&p) {
        return Ok(m.clone());
    }
    let model = Arc::new(load(&p).map_err(|e| EvalError::Input {
        path: p.clone(),
        message: explain(e),
    })?);
    cache.insert(p, model.clone());
    Ok(model)
}
