//! An agent under another name ([`Renamed`]): the same method with other
//! weights as its own row of a report, for example `toponav` fine-tuned on
//! BARN beside the shipped `toponav` (`toponav eval --benchmark barn
//! --fine-tuned toponav=DIR`).

use crate::error::EvalError;
use crate::methods::detector_for;
use crate::methods::MethodRegistry;
pub use crate::methods::Renamed;
use crate::TopoNavConfig;
use toponav_core::Agent;

/// Registers `name` in `registry`: built-in `method`, with `method`'s
/// detector, built from the run's configuration as changed by `edit`.
pub fn register_variant<F>(
    registry: &mut MethodRegistry,
    name: &str,
    method: &str,
    edit: F,
) -> Result<(), EvalError>
where
    F: Fn(&mut TopoNavConfig) + Send + Sync + 'static,
{
    let (m, n) = (method.to_string(), name.to_string());
    // The weights and models of this registration, loaded once for all
    // the agents it builds.
    let models = crate::models::Models::new();
    registry.register_with_detector(name, detector_for(method), move |cfg: &TopoNavConfig| {
        let mut c = cfg.clone();
        edit(&mut c);
        Ok(Box::new(Renamed {
            name: n.clone(),
            inner: crate::methods::make_agent(&m, &c, &models)?,
        }) as Box<dyn Agent>)
    })
}

/// Registers `name` in `registry`: built-in learned `method` with the
/// weights in `weights` instead of its own.
pub fn register_with_weights(
    registry: &mut MethodRegistry,
    name: &str,
    method: &str,
    weights: &str,
) -> Result<(), EvalError> {
    if !crate::learned::is_learned(method) {
        return Err(EvalError::Argument {
            message: format!("`{method}` is not a learned method, so it has no weights to replace"),
        });
    }
    let (m, w) = (method.to_string(), weights.to_string());
    register_variant(registry, name, method, move |c| {
        c.learned.weights.insert(m.clone(), w.clone());
    })
}

/// Registers `name` in `registry`: built-in `method` told that the robot's
/// limits are `v_max` (m/s) and `w_max` (rad/s), so it never commands more;
/// the robot itself keeps its own. For `dwa` at another stack's limits
/// (the BARN Challenge's move_base DWA).
pub fn register_with_limits(
    registry: &mut MethodRegistry,
    name: &str,
    method: &str,
    v_max: f64,
    w_max: f64,
) -> Result<(), EvalError> {
    register_variant(registry, name, method, move |c| {
        c.sim.robot.limits.v_max = c.sim.robot.limits.v_max.min(v_max);
        c.sim.robot.limits.w_max = c.sim.robot.limits.w_max.min(w_max);
    })
}
