//! The Python/Gymnasium binding of TopoNav (module `toponav._native`; the
//! Python package in `python/toponav/` builds the Gymnasium classes on it).
//!
//! Two levels, like the hierarchy: in the low-level environment Python
//! picks the motion primitive of every sub-controller decision while the
//! trained meta-controller picks subgoals; in the high-level environment
//! Python picks the subgoal slot whenever an option ends while the trained
//! sub-controller drives. Both are the h-DQN agent of `toponav-learn` with
//! one level handed over ([`toponav_learn::hdqn::external`]): the same
//! state vectors, masks, rewards, map, detector and simulator as `toponav
//! eval`, no second implementation. [`harness::evaluate`] runs a Python
//! policy through the evaluation harness.
//!
//! - [`worker`]: the episode thread of one environment; [`pool`]: the
//!   threads of an environment and their shared reply channel.
//! - [`spec`], [`worlds`]: what an environment is made of, worlds by seed.
//! - [`env`]: the `NativeEnv` class; [`vec_env`]: `NativeVecEnv` (sync
//!   steps and async send/recv) writing into [`batch`]'s numpy arrays;
//!   [`frame`]: the pictures of `render_mode="rgb_array"`.
//! - [`harness`]: `evaluate(policy, ...)`.

pub mod batch;
pub mod env;
pub mod frame;
pub mod harness;
pub mod pool;
pub mod spec;
pub mod vec_env;
pub mod worker;
pub mod worlds;

use pyo3::prelude::*;

/// The extension module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<env::NativeEnv>()?;
    m.add_class::<vec_env::NativeVecEnv>()?;
    m.add_function(wrap_pyfunction!(harness::evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(env::describe_level, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
