//! `NativeVecEnv`: `n` TopoNav environments on `n` threads, for the
//! synchronous vector env (`toponav.TopoNavVectorEnv`) and the
//! asynchronous pool in the style of EnvPool (`toponav.TopoNavEnvPool`).
//!
//! Replies are written into numpy arrays allocated once ([`Batch`]); the
//! GIL is released while the threads run, so Python code of other threads
//! (a learner) runs meanwhile, and nothing per environment crosses the
//! boundary but the rows.

use crate::batch::Batch;
use crate::env::{describe, pool, spec_from};
use crate::pool::Pool;
use crate::spec::EnvSpec;
use crate::worker::{Command, Reply};
use numpy::{PyReadonlyArray1, PyUntypedArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::Arc;

/// `n` TopoNav environments stepped in parallel, one thread each.
#[pyclass(module = "toponav._native")]
pub struct NativeVecEnv {
    spec: Arc<EnvSpec>,
    pool: Pool,
    batch: Batch,
}

impl NativeVecEnv {
    /// Checks and sends `(id, action)` pairs.
    fn send_acts(&self, ids: &[i64], actions: &[i64]) -> PyResult<()> {
        if ids.len() != actions.len() {
            return Err(PyValueError::new_err(format!(
                "{} env ids for {} actions",
                ids.len(),
                actions.len()
            )));
        }
        let n_actions = self.spec.n_actions() as i64;
        for (&i, &a) in ids.iter().zip(actions) {
            if !(0..n_actions).contains(&a) {
                return Err(PyValueError::new_err(format!(
                    "action {a} of env {i} outside Discrete({n_actions})"
                )));
            }
        }
        for (&i, &a) in ids.iter().zip(actions) {
            let id = usize::try_from(i)
                .map_err(|_| PyValueError::new_err(format!("env id {i} is negative")))?;
            self.pool
                .send(id, Command::Act(a as usize))
                .map_err(PyValueError::new_err)?;
        }
        Ok(())
    }

    fn send_resets_vec(&self, resets: Vec<(usize, u64, usize, u64)>) -> PyResult<()> {
        for (i, world_seed, pair, seed) in resets {
            let cmd = Command::Reset {
                world_seed,
                pair,
                seed,
            };
            self.pool.send(i, cmd).map_err(PyValueError::new_err)?;
        }
        Ok(())
    }

    /// Waits for `count` replies without the GIL, then writes them.
    fn recv_rows(
        &self,
        py: Python<'_>,
        count: usize,
        offset: usize,
        by_id: bool,
    ) -> PyResult<usize> {
        if offset + count > self.batch.rows() {
            return Err(PyValueError::new_err(format!(
                "recv of {count} rows from row {offset}: the buffers hold {}",
                self.batch.rows()
            )));
        }
        let got: Vec<(usize, Reply)> = py
            .detach(|| {
                (0..count)
                    .map(|_| self.pool.recv())
                    .collect::<Result<_, _>>()
            })
            .map_err(PyRuntimeError::new_err)?;
        let rows: Vec<(usize, usize, &Reply)> = got
            .iter()
            .enumerate()
            .map(|(j, (id, r))| (if by_id { *id } else { offset + j }, *id, r))
            .collect();
        self.batch.write(py, &rows)?;
        Ok(count)
    }
}

fn slice<'a>(a: &'a PyReadonlyArray1<'_, i64>, what: &str) -> PyResult<&'a [i64]> {
    a.as_slice()
        .map_err(|_| PyValueError::new_err(format!("{what}: expected a contiguous int64 array")))
}

#[pymethods]
impl NativeVecEnv {
    #[new]
    #[pyo3(signature = (n, level, scenario=None, map_yaml=None, start=None, goal=None, method="toponav", config=None, size=None, detector=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        n: usize,
        level: &str,
        scenario: Option<&str>,
        map_yaml: Option<PathBuf>,
        start: Option<(f64, f64, f64)>,
        goal: Option<(f64, f64)>,
        method: &str,
        config: Option<PathBuf>,
        size: Option<f64>,
        detector: Option<&str>,
    ) -> PyResult<Self> {
        if n == 0 {
            return Err(PyValueError::new_err("num_envs must be at least 1"));
        }
        let spec = spec_from(
            level, scenario, map_yaml, start, goal, method, config, size, detector,
        )?;
        let pool = pool(&spec, n)?;
        let (dim, _) = spec.dims();
        let max_c = spec.config.hdqn.max_candidates;
        let batch = Batch::new(py, n, dim, spec.n_actions(), max_c);
        Ok(NativeVecEnv { spec, pool, batch })
    }

    /// Sizes and settings, as `NativeEnv.describe`.
    fn describe<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        describe(py, &self.spec)
    }

    /// The reply arrays by name (`num_envs` rows each; see `batch.rs`):
    /// the same objects for the env's lifetime, rewritten by `step` and
    /// `recv`.
    fn arrays<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.batch.arrays(py)
    }

    /// Synchronous step: resets `(id, world_seed, pair, seed)`, actions
    /// `actions[k]` for env `ids[k]`; waits for every reply and writes
    /// env i's into row i.
    fn step(
        &self,
        py: Python<'_>,
        resets: Vec<(usize, u64, usize, u64)>,
        ids: PyReadonlyArray1<'_, i64>,
        actions: PyReadonlyArray1<'_, i64>,
    ) -> PyResult<()> {
        if self.pool.in_flight() > 0 {
            return Err(PyRuntimeError::new_err(
                "a synchronous step while asynchronous sends are in flight: recv() them first",
            ));
        }
        let count = resets.len() + ids.len();
        self.send_resets_vec(resets)?;
        self.send_acts(slice(&ids, "ids")?, slice(&actions, "actions")?)?;
        self.recv_rows(py, count, 0, true).map(|_| ())
    }

    /// Sends actions without waiting: `actions[k]` to env `ids[k]`.
    fn send_actions(
        &self,
        ids: PyReadonlyArray1<'_, i64>,
        actions: PyReadonlyArray1<'_, i64>,
    ) -> PyResult<()> {
        self.send_acts(slice(&ids, "ids")?, slice(&actions, "actions")?)
    }

    /// Sends resets `(id, world_seed, pair, seed)` without waiting.
    fn send_resets(&self, resets: Vec<(usize, u64, usize, u64)>) -> PyResult<()> {
        self.send_resets_vec(resets)
    }

    /// Waits for `count` replies, whichever environments finish first,
    /// and writes them into rows `offset..offset + count` (`by_id`: into
    /// row = env id instead); column `env_id` says whose each row is.
    #[pyo3(signature = (count, offset=0, by_id=false))]
    fn recv(&self, py: Python<'_>, count: usize, offset: usize, by_id: bool) -> PyResult<usize> {
        self.recv_rows(py, count, offset, by_id)
    }

    /// Seconds the environment threads have spent working on commands
    /// (simulator, agent, detector), summed over threads: the Rust side of
    /// the steps so far, for profiling.
    fn work_seconds(&self) -> f64 {
        self.pool.busy_s()
    }

    /// Number of environments whose reply has not been received.
    fn in_flight(&self) -> usize {
        self.pool.in_flight()
    }

    /// The number of environments.
    fn __len__(&self) -> usize {
        self.pool.len()
    }
}
