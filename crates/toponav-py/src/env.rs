//! The Python classes over episode threads: `NativeEnv` (one environment)
//! and `NativeVecEnv` (several, stepped in parallel). They speak in plain
//! arrays and dicts; the Gymnasium classes in `python/toponav/` give them
//! spaces, seeding and the wrappers' conventions.

use crate::spec::{parse_level, EnvSpec, Source};
use crate::worker::{Command, Reply, Worker};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::Arc;
use toponav_core::{Pose2, Vec2};
use toponav_sim::Scenario;

/// One reply as Python values: `(state, mask, reward, extrinsic,
/// terminated, truncated, info)`.
pub type PyReply<'py> = (
    Bound<'py, PyArray1<f32>>,
    Bound<'py, PyArray1<bool>>,
    f64,
    f64,
    bool,
    bool,
    Bound<'py, PyDict>,
);

/// Converts a reply (errors become `RuntimeError`).
pub fn to_py<'py>(py: Python<'py>, r: Reply) -> PyResult<PyReply<'py>> {
    if let Some(e) = r.error {
        return Err(PyRuntimeError::new_err(e));
    }
    let info = PyDict::new(py);
    info.set_item("subgoal_reached", r.subgoal_reached)?;
    info.set_item("subgoal", r.subgoal_robot.to_vec())?;
    info.set_item("category", r.category)?;
    info.set_item("option_decisions", r.decisions)?;
    info.set_item(
        "candidates",
        r.candidates.iter().map(|c| c.to_vec()).collect::<Vec<_>>(),
    )?;
    info.set_item("pose", r.pose.to_vec())?;
    info.set_item("time_s", r.time_s)?;
    let s = r.stats;
    info.set_item("success", s.success)?;
    info.set_item("collisions", s.collisions)?;
    info.set_item("path_length_m", s.path_length_m)?;
    info.set_item("shortest_path_m", s.shortest_path_m)?;
    info.set_item("final_goal_distance_m", s.final_goal_distance_m)?;
    info.set_item("sim_steps", s.steps)?;
    if let Some((w, h, rgb)) = r.frame {
        let a = PyArray1::from_vec(py, rgb).reshape([h as usize, w as usize, 3])?;
        info.set_item("frame", a)?;
    }
    Ok((
        PyArray1::from_vec(py, r.state),
        PyArray1::from_vec(py, r.mask),
        r.reward,
        r.extrinsic,
        r.terminated,
        r.truncated,
        info,
    ))
}

/// Builds the spec from the constructor's arguments.
#[allow(clippy::too_many_arguments)]
fn spec_from(
    level: &str,
    scenario: Option<&str>,
    map_yaml: Option<PathBuf>,
    start: Option<(f64, f64, f64)>,
    goal: Option<(f64, f64)>,
    method: &str,
    config: Option<PathBuf>,
    size: Option<f64>,
) -> PyResult<Arc<EnvSpec>> {
    let level = parse_level(level).map_err(PyValueError::new_err)?;
    let source = match (scenario, map_yaml) {
        (Some(_), Some(_)) => {
            return Err(PyValueError::new_err(
                "give either scenario or map_yaml, not both",
            ))
        }
        (Some(s), None) => Source::Scenario(Scenario::parse(s).ok_or_else(|| {
            PyValueError::new_err(format!(
                "scenario `{s}`: expected open, features or terrain"
            ))
        })?),
        (None, Some(yaml)) => {
            let pairs =
                match (start, goal) {
                    (Some((x, y, th)), Some((gx, gy))) => {
                        vec![(Pose2::new(x, y, th), Vec2::new(gx, gy))]
                    }
                    (None, None) => vec![],
                    _ => return Err(PyValueError::new_err(
                        "start and goal go together (map frame: start (x, y, theta), goal (x, y))",
                    )),
                };
            Source::Map { yaml, pairs }
        }
        (None, None) => {
            return Err(PyValueError::new_err(
                "give a scenario (open, features, terrain) or a map_yaml",
            ))
        }
    };
    EnvSpec::new(level, method, config.as_deref(), size, source)
        .map(EnvSpec::shared)
        .map_err(PyValueError::new_err)
}

/// Sizes of the spec, for the Python side's spaces.
fn describe<'py>(py: Python<'py>, spec: &EnvSpec) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let (dim, parts) = spec.dims();
    d.set_item("state_dim", dim)?;
    d.set_item("parts", parts)?;
    d.set_item("n_actions", spec.n_actions())?;
    d.set_item("max_candidates", spec.config.hdqn.max_candidates)?;
    d.set_item("primitives", spec.config.hdqn.primitives.clone())?;
    d.set_item("pairs_per_world", spec.config.sim.scenario.pairs_per_world)?;
    d.set_item("method", spec.method.clone())?;
    d.set_item("dt", spec.config.sim.robot.dt)?;
    d.set_item("decision_period_s", spec.config.hdqn.decision_period_s)?;
    Ok(d)
}

/// Sizes and settings of a level without starting an environment (what
/// `toponav.evaluate` needs to shape the policy's observations).
#[pyfunction]
#[pyo3(signature = (level, method="toponav", config=None, size=None))]
pub fn describe_level<'py>(
    py: Python<'py>,
    level: &str,
    method: &str,
    config: Option<PathBuf>,
    size: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let spec = spec_from(level, Some("open"), None, None, None, method, config, size)?;
    describe(py, &spec)
}

fn workers(spec: &Arc<EnvSpec>, n: usize) -> PyResult<Vec<Worker>> {
    let agent = spec.agent().map_err(PyValueError::new_err)?;
    Ok((0..n)
        .map(|_| Worker::start(spec.clone(), agent.clone()))
        .collect())
}

/// Sends `cmds` (index, command) and waits for each reply, without the GIL.
fn exchange(
    py: Python<'_>,
    ws: &[Worker],
    cmds: Vec<(usize, Command)>,
) -> PyResult<Vec<(usize, Reply)>> {
    py.detach(|| {
        let mut sent = Vec::with_capacity(cmds.len());
        for (i, c) in cmds {
            let w = ws
                .get(i)
                .ok_or_else(|| format!("env index {i} out of range"))?;
            w.send(c)?;
            sent.push(i);
        }
        sent.into_iter()
            .map(|i| ws[i].recv().map(|r| (i, r)))
            .collect::<Result<Vec<_>, String>>()
    })
    .map_err(PyRuntimeError::new_err)
}

/// One TopoNav environment (see the Python package's `toponav.envs`).
#[pyclass(module = "toponav._native")]
pub struct NativeEnv {
    spec: Arc<EnvSpec>,
    ws: Vec<Worker>,
}

#[pymethods]
impl NativeEnv {
    #[new]
    #[pyo3(signature = (level, scenario=None, map_yaml=None, start=None, goal=None, method="toponav", config=None, size=None, render_px=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        level: &str,
        scenario: Option<&str>,
        map_yaml: Option<PathBuf>,
        start: Option<(f64, f64, f64)>,
        goal: Option<(f64, f64)>,
        method: &str,
        config: Option<PathBuf>,
        size: Option<f64>,
        render_px: Option<u32>,
    ) -> PyResult<Self> {
        let mut spec = spec_from(level, scenario, map_yaml, start, goal, method, config, size)?;
        if let Some(px) = render_px {
            if !(16..=4096).contains(&px) {
                return Err(PyValueError::new_err(format!(
                    "render_px: {px} is outside 16..=4096 pixels"
                )));
            }
            Arc::make_mut(&mut spec).render_px = Some(px);
        }
        let ws = workers(&spec, 1)?;
        Ok(NativeEnv { spec, ws })
    }

    /// Sizes and settings: `state_dim`, `parts`, `n_actions`, ...
    fn describe<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        describe(py, &self.spec)
    }

    /// Starts pair `pair` of the world of `world_seed` with `seed`.
    fn reset<'py>(
        &self,
        py: Python<'py>,
        world_seed: u64,
        pair: usize,
        seed: u64,
    ) -> PyResult<PyReply<'py>> {
        let cmd = Command::Reset {
            world_seed,
            pair,
            seed,
        };
        let mut r = exchange(py, &self.ws, vec![(0, cmd)])?;
        to_py(py, r.remove(0).1)
    }

    /// Answers the pending decision with `action`.
    fn step<'py>(&self, py: Python<'py>, action: usize) -> PyResult<PyReply<'py>> {
        let mut r = exchange(py, &self.ws, vec![(0, Command::Act(action))])?;
        to_py(py, r.remove(0).1)
    }
}

/// `n` TopoNav environments stepped in parallel, one thread each.
#[pyclass(module = "toponav._native")]
pub struct NativeVecEnv {
    spec: Arc<EnvSpec>,
    ws: Vec<Worker>,
}

#[pymethods]
impl NativeVecEnv {
    #[new]
    #[pyo3(signature = (n, level, scenario=None, map_yaml=None, start=None, goal=None, method="toponav", config=None, size=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        n: usize,
        level: &str,
        scenario: Option<&str>,
        map_yaml: Option<PathBuf>,
        start: Option<(f64, f64, f64)>,
        goal: Option<(f64, f64)>,
        method: &str,
        config: Option<PathBuf>,
        size: Option<f64>,
    ) -> PyResult<Self> {
        if n == 0 {
            return Err(PyValueError::new_err("num_envs must be at least 1"));
        }
        let spec = spec_from(level, scenario, map_yaml, start, goal, method, config, size)?;
        let ws = workers(&spec, n)?;
        Ok(NativeVecEnv { spec, ws })
    }

    /// Sizes and settings, as `NativeEnv.describe`.
    fn describe<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        describe(py, &self.spec)
    }

    /// Runs one command per listed env in parallel: `resets` are
    /// `(index, world_seed, pair, seed)`, `actions` are `(index, action)`.
    /// Returns `(index, reply)` pairs, resets first, in the order given.
    fn exchange<'py>(
        &self,
        py: Python<'py>,
        resets: Vec<(usize, u64, usize, u64)>,
        actions: Vec<(usize, usize)>,
    ) -> PyResult<Vec<(usize, PyReply<'py>)>> {
        let mut cmds: Vec<(usize, Command)> = resets
            .into_iter()
            .map(|(i, world_seed, pair, seed)| {
                (
                    i,
                    Command::Reset {
                        world_seed,
                        pair,
                        seed,
                    },
                )
            })
            .collect();
        cmds.extend(actions.into_iter().map(|(i, a)| (i, Command::Act(a))));
        let mut seen = vec![false; self.ws.len()];
        for (i, _) in &cmds {
            match seen.get_mut(*i) {
                Some(s) if !*s => *s = true,
                Some(_) => return Err(PyValueError::new_err(format!("env {i} listed twice"))),
                None => return Err(PyValueError::new_err(format!("env index {i} out of range"))),
            }
        }
        exchange(py, &self.ws, cmds)?
            .into_iter()
            .map(|(i, r)| Ok((i, to_py(py, r)?)))
            .collect()
    }
}
