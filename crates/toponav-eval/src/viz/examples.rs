//! REPORT.md's example pictures: the first episode of every (scenario,
//! method) of a plan run again and drawn to `DIR/episodes/`.

use crate::config::TopoNavConfig;
use crate::error::EvalError;
use crate::methods::make_agent;
use crate::models::Models;
use crate::plan::{EvalPlan, ScenarioSource};
use crate::runner::{episode_seed, run_episode, EpisodeId};
use crate::viz::picture::save_episode_png;
use std::path::Path;
use std::sync::Arc;
use toponav_sim::Env;

/// Side of an example picture, pixels (the longer one).
pub const EXAMPLE_PIXELS: u32 = 600;

/// Re-runs pair 0 of the first world of each scenario with every method
/// and writes `dir/episodes/<scenario>-<method>.png`; returns (caption,
/// path relative to `dir`) in plan order, for
/// [`crate::report::render_report_with`].
pub fn example_pictures(
    plan: &EvalPlan,
    cfg: &TopoNavConfig,
    dir: &Path,
    models: &Models,
) -> Result<Vec<(String, String)>, EvalError> {
    let mut out = Vec::new();
    let pics = dir.join("episodes");
    std::fs::create_dir_all(&pics).map_err(|source| EvalError::Io {
        path: pics.clone(),
        source,
    })?;
    for s in &plan.scenarios {
        let (label, world, seed) = match s {
            ScenarioSource::Builtin(sc) => (
                sc.name().to_string(),
                Arc::new(sc.generate(plan.seed, &cfg.sim)?),
                plan.seed,
            ),
            ScenarioSource::Fixed { label, world, seed } => (label.clone(), world.clone(), *seed),
            ScenarioSource::Set { label, worlds } => match worlds.first() {
                Some((seed, w)) => (label.clone(), w.clone(), *seed),
                None => continue,
            },
        };
        for m in &plan.methods {
            let mut env = Env::new(world.clone(), cfg.sim.clone())?;
            let mut agent = make_agent(m, cfg, models)?;
            cfg.perception.plug(&mut env, m, models)?;
            crate::teach::prepare_agent(
                agent.as_mut(),
                &world,
                &Arc::new(env.free_mask().clone()),
                cfg,
                seed,
                world.pairs.first().map(|p| p.start).unwrap_or_default(),
                &mut false,
                models,
            )?;
            let id = EpisodeId {
                scenario: label.clone(),
                world_seed: seed,
                pair: 0,
                episode_seed: episode_seed(seed, 0),
            };
            run_episode(&mut env, agent.as_mut(), &id)?;
            let name = format!("{}-{}.png", label.replace([':', '/', ' '], "_"), m);
            let path = pics.join(&name);
            save_episode_png(&env, &agent.summary(), &path, EXAMPLE_PIXELS, false)
                .map_err(|source| EvalError::Io { path, source })?;
            out.push((
                format!("{m} on {label}, world seed {seed}, pair 0"),
                format!("episodes/{name}"),
            ));
        }
    }
    Ok(out)
}
