//! What the offline-trained models of the baselines share (`ving`/`ltvn`'s
//! temporal-distance network, [`crate::distance`]; `placenav`'s place
//! descriptor, [`crate::place`]): the check that their training and
//! held-out worlds stay in their seed ranges, the teach tour of one world
//! they learn from (loaded weights are kept by [`crate::Models`]).

use crate::error::EvalError;
use crate::models::Models;
use crate::perception::DetectorChoice;
use crate::teach::teach_traversal;
use crate::TopoNavConfig;
use std::sync::Arc;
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
    let bad = |message: String| Err(EvalError::Argument { message });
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
    models: &Models,
) -> Result<Experience, EvalError> {
    let world = Arc::new(scenario.generate(world_seed, &cfg.sim)?);
    let mask = Arc::new(FreeMask::new(&world, cfg.sim.coverage.resolution));
    teach_traversal(&world, &mask, cfg, tour_seed, DetectorChoice::Cnn, models)
}
