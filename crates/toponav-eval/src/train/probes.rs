//! Probe targets: the sub-controller alone, scored at every validation
//! round of `toponav train`, so that its quality shows apart from the
//! meta-controller's (issue 16: in the hierarchical runs the
//! sub-controller's option success fell from 0.8-0.9 to 0.1-0.2 while
//! validation dipped, and only the training counters showed it).
//!
//! A probe is one short task in a validation world: the start of one of
//! the world's start/goal pairs and a target `distance_m` away in a
//! direction drawn from the probe's seed, inside the arena, free for the
//! robot and in line of sight on the simulator's planner grid (the kind
//! of subgoal the meta-controller is offered). The learner drives it in
//! probe mode (`Learner::set_probe`: greedy, the sub-controller straight
//! to the target, no meta-controller); the episode's time limit is the
//! option timeout for that distance (`hdqn.option_timeout_base_s +
//! option_timeout_per_m_s * d`, at most `option_timeout_s`), so a success
//! is an option that would have succeeded. The set is fixed: the same
//! worlds, starts and targets at every round of every run. Probe worlds
//! come from the selection half of the validation seeds (1 400 000 on),
//! apart from the validation rounds' worlds; no detector is plugged in
//! (the sub-controller does not see detections).

use super::{Learner, TrainPlan};
use crate::config::TopoNavConfig;
use crate::error::EvalError;
use crate::runner::{episode_seed, run_episode, EpisodeId};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;
use toponav_core::{SeedRange, Vec2};
use toponav_sim::planner::GridPlanner;
use toponav_sim::world::{StartGoal, World};
use toponav_sim::Env;

/// Offset of the probe worlds into the validation seeds (inside the
/// selection half, 1 000 000-1 499 999, above every validation round's
/// world).
pub const PROBE_SEED_OFFSET: u64 = 400_000;

/// Probe distances, metres, cycled over a scenario's probes: the range of
/// the subgoals the meta-controller is offered (scan openings at the
/// sensing radius, landmarks, generated subgoals).
pub const PROBE_DISTANCES_M: [f64; 3] = [2.0, 4.0, 6.0];

/// Directions tried per probe before its world's next pair is used.
const DIRECTION_TRIES: usize = 32;

/// One probe: its world (whose only start/goal pair is the probe's task)
/// and its distance.
#[derive(Debug, Clone)]
pub struct Probe {
    /// World seed (validation range).
    pub world_seed: u64,
    /// Straight-line distance from start to target, metres.
    pub distance_m: f64,
    /// The world, its pairs replaced by the probe's task (the pair's start,
    /// the target as its goal).
    pub world: Arc<World>,
}

/// One validation round's probe scores for one scenario and distance.
#[derive(Debug, Clone, PartialEq)]
pub struct ProbeScore {
    /// Scenario (or `barn`).
    pub scenario: String,
    /// Probe distance, metres.
    pub distance_m: f64,
    /// Probes driven.
    pub probes: usize,
    /// Probes whose target was reached within the option timeout.
    pub reached: usize,
    /// Mean time of the reached probes, seconds (NaN if none).
    pub mean_time_s: f64,
}

/// The probes of one round.
#[derive(Debug, Clone, PartialEq)]
pub struct ProbeRound {
    /// Steps trained when the round ran.
    pub env_steps: u64,
    /// Per scenario and distance, in plan order.
    pub scores: Vec<ProbeScore>,
}

impl ProbeRound {
    /// Header of `probes.csv`.
    pub const CSV_HEADER: &'static str =
        "env_steps,scenario,distance_m,probes,reached,success_rate,mean_time_s";

    /// Reached over driven, all scenarios and distances.
    pub fn success_rate(&self) -> f64 {
        let n: usize = self.scores.iter().map(|s| s.probes).sum();
        let k: usize = self.scores.iter().map(|s| s.reached).sum();
        k as f64 / n.max(1) as f64
    }

    /// The round's rows of `probes.csv` (one per scenario and distance).
    pub fn csv_rows(&self) -> String {
        let mut out = String::new();
        for s in &self.scores {
            out.push_str(&format!(
                "{},{},{:.1},{},{},{:.4},{:.2}\n",
                self.env_steps,
                s.scenario,
                s.distance_m,
                s.probes,
                s.reached,
                s.reached as f64 / s.probes.max(1) as f64,
                s.mean_time_s
            ));
        }
        out
    }
}

/// The option timeout for a target `d` metres away (see the module
/// documentation), seconds.
pub fn probe_timeout_s(cfg: &TopoNavConfig, d: f64) -> f64 {
    let h = &cfg.hdqn;
    (h.option_timeout_base_s + h.option_timeout_per_m_s * d).min(h.option_timeout_s)
}

/// Probe `k` in `world` (seed `world_seed`): a target `distance_m` from
/// one of the world's starts, or `None` when no start has a free target in
/// line of sight at that distance.
pub fn probe_task(
    world: &World,
    planner: &GridPlanner,
    world_seed: u64,
    k: usize,
    distance_m: f64,
) -> Option<StartGoal> {
    let mut rng = ChaCha8Rng::seed_from_u64(world_seed ^ (k as u64).wrapping_mul(0x9E37_79B9));
    for pair in world.pairs.iter().cycle().skip(k).take(world.pairs.len()) {
        let s = pair.start.position();
        for _ in 0..DIRECTION_TRIES {
            let a = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
            let g = s + Vec2::new(a.cos(), a.sin()) * distance_m;
            if planner.is_free(g) && planner.line_of_sight(s, g) {
                return Some(StartGoal {
                    start: pair.start,
                    goal: g,
                    shortest_path_m: distance_m,
                });
            }
        }
    }
    None
}

/// The fixed probe set of scenario `si` of `plan`: `n` probes, two per
/// world, distances cycled ([`PROBE_DISTANCES_M`]).
pub fn probe_set(
    plan: &TrainPlan,
    cfg: &TopoNavConfig,
    si: usize,
    n: usize,
) -> Result<Vec<Probe>, EvalError> {
    let mut out = Vec::with_capacity(n);
    // A world without a free target at some distance is skipped; a few
    // spare worlds keep the set full.
    for w in 0..(n as u64 + 8) {
        if out.len() >= n {
            break;
        }
        let seed = SeedRange::Validation.start() + PROBE_SEED_OFFSET + si as u64 * 1000 + w;
        let world = match &plan.barn {
            Some(b) => {
                let index = b.validation[w as usize % b.validation.len().max(1)];
                toponav_sim::scenario::BarnDataset::embedded().world(index, &cfg.sim, 2)?
            }
            None => plan.scenarios[si].generate(seed, &cfg.sim)?,
        };
        let planner = GridPlanner::for_world(&world, &cfg.sim);
        for j in 0..2 {
            let k = out.len();
            if k >= n {
                break;
            }
            let d = PROBE_DISTANCES_M[k % PROBE_DISTANCES_M.len()];
            if let Some(task) = probe_task(&world, &planner, seed, j, d) {
                let mut probe_world = world.clone();
                probe_world.pairs = vec![task];
                out.push(Probe {
                    world_seed: seed,
                    distance_m: d,
                    world: Arc::new(probe_world),
                });
            }
        }
    }
    Ok(out)
}

/// The fixed probes of a run: per label of the plan (scenario, or
/// `barn`), its probes. Built once per run ([`ProbeSet::new`]) and driven
/// at every validation round.
#[derive(Debug, Clone)]
pub struct ProbeSet {
    /// `(label, probes)` in plan order.
    pub scenarios: Vec<(String, Vec<Probe>)>,
}

impl ProbeSet {
    /// `per_scenario` probes for each label of `plan` ([`probe_set`]).
    pub fn new(
        plan: &TrainPlan,
        cfg: &TopoNavConfig,
        per_scenario: usize,
    ) -> Result<Self, EvalError> {
        let scenarios = plan
            .labels()
            .into_iter()
            .enumerate()
            .map(|(si, label)| Ok((label, probe_set(plan, cfg, si, per_scenario)?)))
            .collect::<Result<_, EvalError>>()?;
        Ok(Self { scenarios })
    }

    /// Whether there is no probe at all.
    pub fn is_empty(&self) -> bool {
        self.scenarios.iter().all(|(_, p)| p.is_empty())
    }
}

/// Drives every probe of `set` with `agent` in probe mode. `None` when the
/// set is empty or the learner has no probe mode.
pub fn run_probes(
    agent: &mut dyn Learner,
    cfg: &TopoNavConfig,
    set: &ProbeSet,
    env_steps: u64,
) -> Result<Option<ProbeRound>, EvalError> {
    if set.is_empty() || !agent.set_probe(true) {
        return Ok(None);
    }
    let result = drive_probes(agent, cfg, set, env_steps);
    agent.set_probe(false);
    result.map(Some)
}

fn drive_probes(
    agent: &mut dyn Learner,
    cfg: &TopoNavConfig,
    set: &ProbeSet,
    env_steps: u64,
) -> Result<ProbeRound, EvalError> {
    let mut scores = Vec::new();
    for (label, probes) in &set.scenarios {
        for &d in &PROBE_DISTANCES_M {
            let (mut n, mut reached, mut time) = (0, 0, 0.0);
            for p in probes.iter().filter(|p| p.distance_m == d) {
                let mut sim = cfg.sim.clone();
                sim.episode.time_limit_factor = 1.0;
                sim.episode.min_time_limit_s = probe_timeout_s(cfg, d);
                let mut env = Env::new(p.world.clone(), sim)?;
                env.set_coverage_enabled(false);
                let id = EpisodeId {
                    scenario: label.clone(),
                    world_seed: p.world_seed,
                    pair: 0,
                    episode_seed: episode_seed(p.world_seed, 0) ^ 0x9_0BE,
                };
                let r = run_episode(&mut env, agent, &id)?;
                agent.end_episode(env.observation(), r.success);
                n += 1;
                if r.success {
                    reached += 1;
                    time += r.time_s;
                }
            }
            scores.push(ProbeScore {
                scenario: label.clone(),
                distance_m: d,
                probes: n,
                reached,
                mean_time_s: if reached > 0 {
                    time / reached as f64
                } else {
                    f64::NAN
                },
            });
        }
    }
    Ok(ProbeRound { env_steps, scores })
}
