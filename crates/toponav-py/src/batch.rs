//! The numpy arrays a vector env's replies are written into: allocated
//! once, one row per reply, handed to Python once ([`Batch::arrays`]) and
//! rewritten in place by every step, so a step allocates no observation
//! or info arrays. The Python side slices and clips them into its
//! observation buffers (`python/toponav/vector.py`).
//!
//! Columns (row `j` is the `j`-th reply of the last step or `recv`):
//! `state` (rows x state_dim, f32), `action_mask` (rows x n_actions),
//! `reward`, `extrinsic_reward`, `terminated`, `truncated`, `env_id`, and
//! the info fields of the single env (`toponav.envs`) with the same names
//! and units: `subgoal` (robot frame x, y, metres), `pose` (odom frame x,
//! y metres, theta radians), `candidates` (rows x max_candidates x 3:
//! robot-frame x, y metres, category index; empty slots (0, 0, -1)),
//! `category` (index into goal, landmark, frontier, generated; -1 none),
//! `time_s`, `path_length_m`, `shortest_path_m`, `final_goal_distance_m`,
//! `subgoal_reached`, `success`, `option_decisions`, `collisions`,
//! `sim_steps`.

use crate::worker::Reply;
use numpy::ndarray::IxDyn;
use numpy::{Element, PyArrayDyn, PyArrayMethods};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

type Fill<T> = fn(&Reply, &mut [T]);

/// f64 columns: name, width, how a reply fills its row.
const F64: &[(&str, usize, Fill<f64>)] = &[
    ("reward", 1, |r, o| o[0] = r.reward),
    ("extrinsic_reward", 1, |r, o| o[0] = r.extrinsic),
    ("subgoal", 2, |r, o| o.copy_from_slice(&r.subgoal_robot)),
    ("pose", 3, |r, o| o.copy_from_slice(&r.pose)),
    ("time_s", 1, |r, o| o[0] = r.time_s),
    ("path_length_m", 1, |r, o| o[0] = r.stats.path_length_m),
    ("shortest_path_m", 1, |r, o| o[0] = r.stats.shortest_path_m),
    ("final_goal_distance_m", 1, |r, o| {
        o[0] = r.stats.final_goal_distance_m
    }),
];

/// bool columns (width 1).
const BOOL: &[(&str, Fill<bool>)] = &[
    ("terminated", |r, o| o[0] = r.terminated),
    ("truncated", |r, o| o[0] = r.truncated),
    ("subgoal_reached", |r, o| o[0] = r.subgoal_reached),
    ("success", |r, o| o[0] = r.stats.success),
];

/// i64 columns (width 1); `env_id` is written from the reply's index.
const I64: &[(&str, Fill<i64>)] = &[
    ("category", |r, o| o[0] = category_index(r.category)),
    ("option_decisions", |r, o| o[0] = i64::from(r.decisions)),
    ("collisions", |r, o| o[0] = i64::from(r.stats.collisions)),
    ("sim_steps", |r, o| o[0] = r.stats.steps as i64),
];

/// The category names' order (the index the `category` column holds).
pub const CATEGORIES: [&str; 4] = ["goal", "landmark", "frontier", "generated"];

fn category_index(c: &str) -> i64 {
    CATEGORIES
        .iter()
        .position(|k| *k == c)
        .map_or(-1, |i| i as i64)
}

/// One column: its array and the width of a row.
struct Col<T> {
    name: &'static str,
    width: usize,
    array: Py<PyArrayDyn<T>>,
}

impl<T: Element + Copy + Default> Col<T> {
    fn new(py: Python<'_>, name: &'static str, shape: &[usize]) -> Col<T> {
        let width = shape[1..].iter().product();
        let array = PyArrayDyn::<T>::zeros(py, IxDyn(shape), false).unbind();
        Col { name, width, array }
    }

    /// Writes row `j` of each `(j, reply)` with `fill`.
    fn write(
        &self,
        py: Python<'_>,
        rows: &[(usize, usize, &Reply)],
        fill: impl Fn(usize, &Reply, &mut [T]),
    ) -> PyResult<()> {
        let a = self.array.bind(py);
        let mut rw = a
            .try_readwrite()
            .map_err(|e| PyRuntimeError::new_err(format!("buffer `{}`: {e}", self.name)))?;
        let s = rw
            .as_slice_mut()
            .map_err(|e| PyRuntimeError::new_err(format!("buffer `{}`: {e}", self.name)))?;
        for &(j, id, r) in rows {
            fill(id, r, &mut s[j * self.width..(j + 1) * self.width]);
        }
        Ok(())
    }
}

/// Copies `src` into `dst`, zero-filling what `src` does not cover.
fn copy_row<T: Copy + Default>(src: &[T], dst: &mut [T]) {
    let k = src.len().min(dst.len());
    dst[..k].copy_from_slice(&src[..k]);
    dst[k..].fill(T::default());
}

/// The arrays of a vector env (see the module documentation).
pub struct Batch {
    rows: usize,
    state: Col<f32>,
    mask: Col<bool>,
    candidates: Col<f64>,
    env_id: Col<i64>,
    f64s: Vec<(Col<f64>, Fill<f64>)>,
    bools: Vec<(Col<bool>, Fill<bool>)>,
    i64s: Vec<(Col<i64>, Fill<i64>)>,
}

impl Batch {
    /// Arrays of `rows` rows for states of `state_dim` values,
    /// `n_actions` actions and `max_candidates` slots.
    pub fn new(
        py: Python<'_>,
        rows: usize,
        state_dim: usize,
        n_actions: usize,
        max_candidates: usize,
    ) -> Batch {
        let shape = |w: usize| if w == 1 { vec![rows] } else { vec![rows, w] };
        Batch {
            rows,
            state: Col::new(py, "state", &[rows, state_dim]),
            mask: Col::new(py, "action_mask", &[rows, n_actions]),
            candidates: Col::new(py, "candidates", &[rows, max_candidates, 3]),
            env_id: Col::new(py, "env_id", &[rows]),
            f64s: F64
                .iter()
                .map(|&(n, w, f)| (Col::new(py, n, &shape(w)), f))
                .collect(),
            bools: BOOL
                .iter()
                .map(|&(n, f)| (Col::new(py, n, &[rows]), f))
                .collect(),
            i64s: I64
                .iter()
                .map(|&(n, f)| (Col::new(py, n, &[rows]), f))
                .collect(),
        }
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Every array by name (the same objects every call).
    pub fn arrays<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item(self.state.name, self.state.array.bind(py))?;
        d.set_item(self.mask.name, self.mask.array.bind(py))?;
        d.set_item(self.candidates.name, self.candidates.array.bind(py))?;
        d.set_item(self.env_id.name, self.env_id.array.bind(py))?;
        for (c, _) in &self.f64s {
            d.set_item(c.name, c.array.bind(py))?;
        }
        for (c, _) in &self.bools {
            d.set_item(c.name, c.array.bind(py))?;
        }
        for (c, _) in &self.i64s {
            d.set_item(c.name, c.array.bind(py))?;
        }
        Ok(d)
    }

    /// Writes `(row, env id, reply)` triples. A reply carrying an error
    /// raises it (nothing written).
    pub fn write(&self, py: Python<'_>, rows: &[(usize, usize, &Reply)]) -> PyResult<()> {
        if let Some((_, id, r)) = rows.iter().find(|(_, _, r)| r.error.is_some()) {
            let e = r.error.as_deref().unwrap_or_default();
            return Err(PyRuntimeError::new_err(format!("env {id}: {e}")));
        }
        if let Some((j, _, _)) = rows.iter().find(|(j, _, _)| *j >= self.rows) {
            return Err(PyRuntimeError::new_err(format!(
                "row {j} outside the {} rows of the buffers",
                self.rows
            )));
        }
        self.state
            .write(py, rows, |_, r, o| copy_row(&r.state, o))?;
        self.mask.write(py, rows, |_, r, o| copy_row(&r.mask, o))?;
        self.env_id.write(py, rows, |id, _, o| o[0] = id as i64)?;
        self.candidates.write(py, rows, |_, r, o| {
            for (k, slot) in o.chunks_mut(3).enumerate() {
                slot.copy_from_slice(r.candidates.get(k).unwrap_or(&[0.0, 0.0, -1.0]));
            }
        })?;
        for (c, f) in &self.f64s {
            c.write(py, rows, |_, r, o| f(r, o))?;
        }
        for (c, f) in &self.bools {
            c.write(py, rows, |_, r, o| f(r, o))?;
        }
        for (c, f) in &self.i64s {
            c.write(py, rows, |_, r, o| f(r, o))?;
        }
        Ok(())
    }
}
