//! The evaluation harness: every (scenario, method, episode) of a plan, in
//! parallel, with results independent of the number of threads.

use crate::config::TopoNavConfig;
use crate::error::EvalError;
use crate::journal::Journal;
use crate::methods::MethodRegistry;
use crate::metrics::EpisodeRecord;
use crate::models::Models;
pub use crate::plan::{EvalPlan, PlanRecord, ScenarioSource};
use crate::runner::{run_episode, EpisodeId};
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use toponav_sim::coverage::FreeMask;
use toponav_sim::world::World;
use toponav_sim::Env;

/// One unit of parallel work: one episode, or for a lifelong method all
/// the episodes of one world, in order, with one agent.
struct Task {
    world: Arc<World>,
    mask: Arc<FreeMask>,
    scenario: String,
    method: String,
    world_seed: u64,
    pairs: Vec<usize>,
    /// Index of each episode (0-based, plan order) within (scenario, method).
    episodes: Vec<usize>,
}

/// Optional parts of a run ([`run_plan_with`]); the default is what
/// [`run_plan`] does: built-in methods only, no journal.
#[derive(Debug, Clone, Copy, Default)]
pub struct RunOptions<'a> {
    /// Builds each method's agent: registered methods of your own, then the
    /// built-in ones (`None`: built-in only).
    pub methods: Option<&'a MethodRegistry>,
    /// Finished episodes to take instead of running them, and where each
    /// newly finished one is recorded (`None`: run everything, record
    /// nothing). A lifelong method's world (all its episodes, one agent, in
    /// order) is taken only if all of it is there, else it runs again whole,
    /// so its agent learns as in an uninterrupted run.
    pub journal: Option<&'a Journal>,
    /// Where trained weights, models and teach traversals are loaded or
    /// recorded once and shared (`None`: a [`Models`] of this run alone;
    /// pass the command's own so that the report lists its traversals).
    pub models: Option<&'a Models>,
}

/// Runs the plan on `jobs` threads, calling `progress(done, total)` after each
/// episode. Records come back sorted by (scenario, method, world, pair), so
/// the output does not depend on `jobs`.
pub fn run_plan(
    plan: &EvalPlan,
    cfg: &TopoNavConfig,
    jobs: usize,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Vec<EpisodeRecord>, EvalError> {
    run_plan_with(plan, cfg, jobs, progress, RunOptions::default())
}

/// [`run_plan`] with the caller's `models` (weights, detector models and
/// teach traversals loaded or recorded once, shared with the caller's
/// other runs and its report).
pub fn run_plan_sharing(
    plan: &EvalPlan,
    cfg: &TopoNavConfig,
    jobs: usize,
    progress: &(dyn Fn(usize, usize) + Sync),
    models: &Models,
) -> Result<Vec<EpisodeRecord>, EvalError> {
    let opts = RunOptions {
        models: Some(models),
        ..RunOptions::default()
    };
    run_plan_with(plan, cfg, jobs, progress, opts)
}

/// [`run_plan`] with methods of your own and/or a journal ([`RunOptions`]).
/// Episodes taken from the journal count as done from the first
/// `progress` call on; the records are the same as an uninterrupted run's.
pub fn run_plan_with(
    plan: &EvalPlan,
    cfg: &TopoNavConfig,
    jobs: usize,
    progress: &(dyn Fn(usize, usize) + Sync),
    opts: RunOptions<'_>,
) -> Result<Vec<EpisodeRecord>, EvalError> {
    let builtin = MethodRegistry::new();
    let registry = opts.methods.unwrap_or(&builtin);
    let own_models = Models::new();
    let models = opts.models.unwrap_or(&own_models);
    let make_agent = |m: &str, cfg: &TopoNavConfig| registry.make(m, cfg, models);
    cfg.validate()?;
    // Fail fast on unknown methods; note which need a teach traversal and
    // which learn across the episodes of a world.
    let mut taught: Vec<(String, crate::perception::DetectorChoice)> = Vec::new();
    let mut lifelong = Vec::new();
    for m in &plan.methods {
        let a = make_agent(m, cfg)?;
        let d = registry.detector(a.name());
        if cfg.teach.arm.tour_use(a.as_ref()) != crate::arm::TourUse::None {
            taught.push((m.clone(), d));
        }
        if a.lifelong() {
            lifelong.push(m.clone());
        }
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.max(1))
        .build()
        .map_err(|e| EvalError::Threads {
            jobs,
            message: e.to_string(),
        })?;
    pool.install(|| {
        let ppw = cfg.sim.scenario.pairs_per_world.max(1);
        // Generate every world once (in parallel), then the tasks.
        let mut world_specs = Vec::new();
        for s in &plan.scenarios {
            match s {
                ScenarioSource::Builtin(sc) => {
                    let n_worlds = plan.episodes.div_ceil(ppw);
                    for w in 0..n_worlds {
                        world_specs.push((s.label(), Some(*sc), plan.seed + w as u64, None));
                    }
                }
                ScenarioSource::Fixed { label, world, seed } => {
                    world_specs.push((label.clone(), None, *seed, Some(world.clone())));
                }
                ScenarioSource::Set { label, worlds } => {
                    for (seed, w) in worlds {
                        world_specs.push((label.clone(), None, *seed, Some(w.clone())));
                    }
                }
            }
        }
        // Each world's coverage grid is rasterised once and shared by its episodes.
        let worlds: Vec<(String, u64, Arc<World>, Arc<FreeMask>)> = world_specs
            .into_par_iter()
            .map(|(label, sc, seed, fixed)| -> Result<_, EvalError> {
                let w = match (sc, fixed) {
                    (_, Some(w)) => w,
                    (Some(sc), None) => Arc::new(sc.generate(seed, &cfg.sim)?),
                    (None, None) => unreachable!("a spec is builtin or fixed"),
                };
                let mask = Arc::new(FreeMask::new(&w, cfg.sim.coverage.resolution));
                Ok((label, seed, w, mask))
            })
            .collect::<Result<_, _>>()?;
        let mut tasks: Vec<Task> = Vec::new();
        for s in &plan.scenarios {
            let label = s.label();
            let ws: Vec<&(String, u64, Arc<World>, Arc<FreeMask>)> =
                worlds.iter().filter(|w| w.0 == label).collect();
            for m in &plan.methods {
                let in_order = lifelong.contains(m);
                for k in 0..plan.episodes {
                    let (world_idx, pair) = match s {
                        ScenarioSource::Builtin(_) => (k / ppw, k % ppw),
                        ScenarioSource::Fixed { world, .. } => (0, k % world.pairs.len().max(1)),
                        ScenarioSource::Set { .. } => {
                            let n = s.set_pairs().unwrap_or(1);
                            (k / n, k % n)
                        }
                    };
                    let w = ws[world_idx];
                    if in_order {
                        if let Some(t) = tasks.last_mut().filter(|t| {
                            t.method == *m && t.scenario == label && t.world_seed == w.1
                        }) {
                            t.pairs.push(pair);
                            t.episodes.push(k);
                            continue;
                        }
                    }
                    tasks.push(Task {
                        world: w.2.clone(),
                        mask: w.3.clone(),
                        scenario: label.clone(),
                        method: m.clone(),
                        world_seed: w.1,
                        pairs: vec![pair],
                        episodes: vec![k],
                    });
                }
            }
        }
        // Longest tasks (a lifelong method's world) first, one task per
        // rayon job: a world of ten episodes started last would leave the
        // other threads idle at the end. Records are sorted below, so the
        // order changes nothing in the results.
        tasks.sort_by_key(|t| std::cmp::Reverse(t.pairs.len()));
        let total: usize = tasks.iter().map(|t| t.pairs.len()).sum();
        let taken = match opts.journal {
            Some(j) => tasks
                .iter()
                .map(|t| finished_task(j, t))
                .collect::<Result<Vec<_>, _>>()?,
            None => tasks.iter().map(|_| None).collect(),
        };
        record_tours(&tasks, &taken, &taught, cfg, models)?;
        let skipped: usize = taken.iter().flatten().map(Vec::len).sum();
        let done = AtomicUsize::new(skipped);
        progress(skipped, total);
        let mut records = tasks
            .into_par_iter()
            .zip(taken)
            .with_max_len(1)
            .map(|(t, taken)| -> Result<Vec<EpisodeRecord>, EvalError> {
                if let Some(recs) = taken {
                    return Ok(recs);
                }
                let mut env =
                    Env::with_free_mask(t.world.clone(), cfg.sim.clone(), t.mask.clone())?;
                let mut agent = make_agent(&t.method, cfg)?;
                cfg.perception
                    .plug_choice(&mut env, registry.detector(&t.method), models)?;
                let mut given = false;
                let mut out = Vec::with_capacity(t.pairs.len());
                for (&pair, &k) in t.pairs.iter().zip(&t.episodes) {
                    let start = t.world.pairs.get(pair).map(|p| p.start).unwrap_or_default();
                    crate::teach::prepare_agent_with(
                        agent.as_mut(),
                        &t.world,
                        &t.mask,
                        cfg,
                        t.world_seed,
                        start,
                        &mut given,
                        registry.detector(&t.method),
                        models,
                    )?;
                    let id = EpisodeId::new(t.scenario.clone(), t.world_seed, pair);
                    let rec = run_episode(&mut env, agent.as_mut(), &id)?;
                    if let Some(j) = opts.journal {
                        j.record(k, &rec)?;
                    }
                    out.push(rec);
                    progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
                }
                Ok(out)
            })
            .collect::<Result<Vec<_>, _>>()?
            .into_iter()
            .flatten()
            .collect::<Vec<_>>();
        let s_order = plan.labels();
        let pos = |v: &[String], x: &str| v.iter().position(|y| y == x).unwrap_or(usize::MAX);
        records.sort_by(|a, b| {
            (
                pos(&s_order, &a.scenario),
                pos(&plan.methods, &a.method),
                a.world_seed,
                a.pair,
            )
                .cmp(&(
                    pos(&s_order, &b.scenario),
                    pos(&plan.methods, &b.method),
                    b.world_seed,
                    b.pair,
                ))
        });
        Ok(records)
    })
}

/// One teach traversal per world and detector, recorded in parallel
/// before any episode, for the tasks still to run (`taken[i]` is `None`)
/// of the methods in `taught` (a resumed run does not record the tours of
/// the worlds it has finished).
fn record_tours(
    tasks: &[Task],
    taken: &[Option<Vec<EpisodeRecord>>],
    taught: &[(String, crate::perception::DetectorChoice)],
    cfg: &TopoNavConfig,
    models: &Models,
) -> Result<(), EvalError> {
    let mut tours: Vec<(&Task, crate::perception::DetectorChoice)> = Vec::new();
    for (t, got) in tasks.iter().zip(taken) {
        let Some(&(_, d)) = taught.iter().find(|(m, _)| *m == t.method) else {
            continue;
        };
        let seen = tours
            .iter()
            .any(|(o, od)| *od == d && o.world_seed == t.world_seed && o.scenario == t.scenario);
        if got.is_none() && !seen {
            tours.push((t, d));
        }
    }
    tours
        .par_iter()
        .map(|(t, d)| {
            crate::teach::experience_for(&t.world, &t.mask, cfg, t.world_seed, *d, models)
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(())
}

/// A task's records from the journal if all its episodes are there (and are
/// the episodes the plan expects), else `None`: the task runs.
fn finished_task(j: &Journal, t: &Task) -> Result<Option<Vec<EpisodeRecord>>, EvalError> {
    let mut out = Vec::with_capacity(t.pairs.len());
    for (&pair, &k) in t.pairs.iter().zip(&t.episodes) {
        let Some(r) = j.finished(&t.scenario, &t.method, k) else {
            return Ok(None);
        };
        if r.world_seed != t.world_seed || r.pair != pair {
            return Err(EvalError::Input {
                path: j.path().to_path_buf(),
                message: format!(
                    "episode {k} of `{}` on `{}` is world {} pair {} there, but world {} \
                     pair {} in this plan",
                    t.method, t.scenario, r.world_seed, r.pair, t.world_seed, pair
                ),
            });
        }
        out.push(r);
    }
    Ok(Some(out))
}
