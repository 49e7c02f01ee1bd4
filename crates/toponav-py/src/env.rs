//! The Python class over one episode thread, `NativeEnv`, and what it
//! shares with `NativeVecEnv` (`vec_env.rs`). They speak in plain
//! arrays and dicts; the Gymnasium classes in `python/toponav/` give them
//! spaces, seeding and the wrappers' conventions.

use crate::pool::Pool;
use crate::spec::{detector_name, parse_level, EnvSpec, Source};
use crate::worker::{Command, Reply};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::Arc;
use toponav_core::{Pose2, Vec2};
use toponav_eval::perception::DetectorChoice;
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
pub(crate) fn spec_from(
    level: &str,
    scenario: Option<&str>,
    map_yaml: Option<PathBuf>,
    start: Option<(f64, f64, f64)>,
    goal: Option<(f64, f64)>,
    method: &str,
    config: Option<PathBuf>,
    size: Option<f64>,
    detector: Option<&str>,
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
        .and_then(|s| s.with_detector(detector))
        .map(EnvSpec::shared)
        .map_err(PyValueError::new_err)
}

/// Sizes of the spec, for the Python side's spaces.
pub(crate) fn describe<'py>(py: Python<'py>, spec: &EnvSpec) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let (dim, parts) = spec.dims();
    d.set_item("state_dim", dim)?;
    d.set_item("parts", parts)?;
    d.set_item("n_actions", spec.n_actions())?;
    d.set_item("max_candidates", spec.config.hdqn.max_candidates)?;
    d.set_item("primitives", spec.config.hdqn.primitives.clone())?;
    d.set_item("pairs_per_world", spec.config.sim.scenario.pairs_per_world)?;
    d.set_item("method", spec.method.clone())?;
    d.set_item("dt", spec.config.sim.robot.limits.dt)?;
    d.set_item("decision_period_s", spec.config.hdqn.decision_period_s)?;
    d.set_item("detector", detector_name(spec.detector))?;
    // The oracle reads the simulator's ground truth: no robot has one.
    d.set_item("deployable", spec.detector != DetectorChoice::Oracle)?;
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
    let spec = spec_from(
        level,
        Some("open"),
        None,
        None,
        None,
        method,
        config,
        size,
        None,
    )?;
    describe(py, &spec)
}

pub(crate) fn pool(spec: &Arc<EnvSpec>, n: usize) -> PyResult<Pool> {
    Pool::start(spec, n).map_err(PyValueError::new_err)
}

/// Runs `cmds` and waits for their replies, without the GIL.
fn exchange(
    py: Python<'_>,
    pool: &Pool,
    cmds: Vec<(usize, Command)>,
) -> PyResult<Vec<(usize, Reply)>> {
    py.detach(|| pool.exchange(cmds))
        .map_err(PyRuntimeError::new_err)
}

/// One TopoNav environment (see the Python package's `toponav.envs`).
#[pyclass(module = "toponav._native")]
pub struct NativeEnv {
    spec: Arc<EnvSpec>,
    pool: Pool,
}

#[pymethods]
impl NativeEnv {
    #[new]
    #[pyo3(signature = (level, scenario=None, map_yaml=None, start=None, goal=None, method="toponav", config=None, size=None, render_px=None, detector=None))]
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
        detector: Option<&str>,
    ) -> PyResult<Self> {
        let mut spec = spec_from(
            level, scenario, map_yaml, start, goal, method, config, size, detector,
        )?;
        if let Some(px) = render_px {
            if !(16..=4096).contains(&px) {
                return Err(PyValueError::new_err(format!(
                    "render_px: {px} is outside 16..=4096 pixels"
                )));
            }
            Arc::make_mut(&mut spec).render_px = Some(px);
        }
        let pool = pool(&spec, 1)?;
        Ok(NativeEnv { spec, pool })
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
        let mut r = exchange(py, &self.pool, vec![(0, cmd)])?;
        to_py(py, r.remove(0).1)
    }

    /// Seconds the environment threads have spent working on commands
    /// (simulator, agent, detector), summed over threads: the Rust side of
    /// the steps so far, for profiling.
    fn work_seconds(&self) -> f64 {
        self.pool.busy_s()
    }

    /// Answers the pending decision with `action`.
    fn step<'py>(&self, py: Python<'py>, action: usize) -> PyResult<PyReply<'py>> {
        let mut r = exchange(py, &self.pool, vec![(0, Command::Act(action))])?;
        to_py(py, r.remove(0).1)
    }
}
