//! A Python policy through the evaluation harness: the policy takes one
//! level of a learned method (`toponav` by default) and runs on the same
//! episodes, seeds, sensors, robot limits and time limits as every other
//! method of `toponav eval`; its row goes into the same `results.json`
//! and `REPORT.md`, next to the built-in methods asked for.
//!
//! The harness runs episodes on `jobs` threads; each call into the policy
//! takes the GIL, so Python code runs one decision at a time whatever
//! `jobs` is (the simulator and the other level still run in parallel).

use crate::spec::{parse_level, EnvSpec, Source};
use numpy::PyArray1;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use toponav_eval::evaluate::{run_plan_with, EvalPlan, RunOptions, ScenarioSource};
use toponav_eval::methods::detector_for;
use toponav_eval::user_run::write_run_files;
use toponav_eval::MethodRegistry;
use toponav_learn::hdqn::{ExternalPolicy, Level, MetaQuery, SubQuery};
use toponav_sim::Scenario;

/// The first error the policy raised, kept to re-raise after the run.
type Failure = Arc<Mutex<Option<PyErr>>>;

/// [`ExternalPolicy`] calling `policy(state, mask, info) -> int`.
struct PyPolicy {
    level: Level,
    policy: Arc<Py<PyAny>>,
    failure: Failure,
}

impl PyPolicy {
    fn call(
        &self,
        state: &[f32],
        mask: &[bool],
        fill: impl FnOnce(&Bound<'_, PyDict>) -> PyResult<()>,
    ) -> usize {
        if self.failure.lock().map(|f| f.is_some()).unwrap_or(true) {
            return 0;
        }
        Python::attach(|py| {
            let run = || -> PyResult<usize> {
                let info = PyDict::new(py);
                fill(&info)?;
                let out = self.policy.call1(
                    py,
                    (
                        PyArray1::from_slice(py, state),
                        PyArray1::from_slice(py, mask),
                        info,
                    ),
                )?;
                out.extract::<usize>(py)
            };
            run().unwrap_or_else(|e| {
                if let Ok(mut f) = self.failure.lock() {
                    f.get_or_insert(e);
                }
                0
            })
        })
    }
}

impl ExternalPolicy for PyPolicy {
    fn level(&self) -> Level {
        self.level
    }

    fn sub(&mut self, q: &SubQuery<'_>) -> usize {
        self.call(q.state, q.mask, |d| {
            d.set_item("subgoal", vec![q.subgoal_robot.x, q.subgoal_robot.y])?;
            d.set_item("category", q.category.as_str())?;
            d.set_item("subgoal_reached", q.subgoal_reached)?;
            d.set_item("pose", vec![q.pose.x, q.pose.y, q.pose.theta])?;
            d.set_item("time_s", q.time_s)
        })
    }

    fn meta(&mut self, q: &MetaQuery<'_>) -> usize {
        let cands: Vec<Vec<f64>> = q.candidates_robot().iter().map(|c| c.to_vec()).collect();
        self.call(q.state, q.mask, |d| {
            d.set_item("candidates", cands)?;
            d.set_item("option_decisions", q.decisions)?;
            d.set_item("subgoal_reached", q.option_succeeded)?;
            d.set_item("pose", vec![q.pose.x, q.pose.y, q.pose.theta])?;
            d.set_item("time_s", q.time_s)
        })
    }
}

/// Evaluates `policy` as method `name` (level `level` of `base`'s trained
/// agent) beside the built-in `methods`, writes the run files into `out`
/// and returns `results.json`'s rows as JSON text.
#[pyfunction]
#[pyo3(signature = (policy, name, level, base="toponav", methods=vec![], scenarios=vec!["open".to_string()], episodes=10, seed=2_000_000, jobs=1, out=None, config=None, size=None))]
#[allow(clippy::too_many_arguments)]
pub fn evaluate(
    py: Python<'_>,
    policy: Py<PyAny>,
    name: &str,
    level: &str,
    base: &str,
    methods: Vec<String>,
    scenarios: Vec<String>,
    episodes: usize,
    seed: u64,
    jobs: usize,
    out: Option<PathBuf>,
    config: Option<PathBuf>,
    size: Option<f64>,
) -> PyResult<String> {
    let lvl = parse_level(level).map_err(PyValueError::new_err)?;
    let parsed = scenarios
        .iter()
        .map(|s| {
            Scenario::parse(s).ok_or_else(|| {
                PyValueError::new_err(format!(
                    "scenario `{s}`: expected open, features or terrain"
                ))
            })
        })
        .collect::<PyResult<Vec<Scenario>>>()?;
    let first = *parsed.first().ok_or_else(|| {
        PyValueError::new_err("scenarios: give at least one of open, features, terrain")
    })?;
    let spec = EnvSpec::new(lvl, base, config.as_deref(), size, Source::Scenario(first))
        .map_err(PyValueError::new_err)?;
    let sources: Vec<ScenarioSource> = parsed.into_iter().map(ScenarioSource::Builtin).collect();
    if episodes == 0 {
        return Err(PyValueError::new_err("episodes must be at least 1"));
    }
    let failure: Failure = Arc::new(Mutex::new(None));
    let template = spec.agent().map_err(PyValueError::new_err)?;
    let shared = Arc::new(policy);
    let mut registry = MethodRegistry::new();
    {
        let (failure, shared, own) = (failure.clone(), shared.clone(), name.to_string());
        registry
            .register_with_detector(name, detector_for(base), move |_cfg| {
                let mut a = template.clone();
                a.rename(&own);
                a.set_external(Some(Arc::new(Mutex::new(PyPolicy {
                    level: lvl,
                    policy: shared.clone(),
                    failure: failure.clone(),
                }))));
                Ok(Box::new(a))
            })
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
    }
    let mut all = vec![name.to_string()];
    all.extend(methods.into_iter().filter(|m| m != name));
    let plan = EvalPlan {
        scenarios: sources,
        methods: all,
        episodes,
        seed,
    };
    let cfg = spec.config.clone();
    let out = out.unwrap_or_else(|| PathBuf::from(format!("runs/eval-python-{name}-{seed}")));
    let result = py.detach(|| -> Result<String, String> {
        // One set of models and teach traversals for the run and its
        // report (whose "Prior experience" section lists the traversals).
        let models = toponav_eval::Models::new();
        let opts = RunOptions {
            methods: Some(&registry),
            models: Some(&models),
            ..RunOptions::default()
        };
        let records =
            run_plan_with(&plan, &cfg, jobs.max(1), &|_, _| {}, opts).map_err(|e| e.to_string())?;
        let rows = write_run_files(&out, &plan, &cfg, &records, &plan.methods[0], &models)
            .map_err(|e| e.to_string())?;
        serde_json::to_string(&rows).map_err(|e| e.to_string())
    });
    if let Some(e) = failure.lock().ok().and_then(|mut f| f.take()) {
        return Err(e);
    }
    result.map_err(PyRuntimeError::new_err)
}
