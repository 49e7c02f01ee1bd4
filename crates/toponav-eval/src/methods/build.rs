//! The builders of the method table ([`super::table::METHODS`]): one
//! function per kind of agent, called with the method's name and the
//! resolved configuration.

use crate::config::TopoNavConfig;
use crate::error::EvalError;
use crate::models::Models;
use toponav_core::Agent;
use toponav_nav::{
    DwaAgent, FrontierAgent, FrontierRule, LtvnAgent, PlaceNavAgent, TopoNavAgent, TopomapAgent,
    VingAgent,
};

fn invalid(name: &str) -> impl Fn(toponav_nav::NavError) -> EvalError + '_ {
    move |e| EvalError::Method {
        method: name.to_string(),
        message: e.to_string(),
    }
}

/// A learned h-DQN method with its shipped (or configured) weights; see
/// [`crate::learned`].
pub(super) fn trained(
    name: &str,
    cfg: &TopoNavConfig,
    models: &Models,
) -> Result<Box<dyn Agent>, EvalError> {
    Ok(Box::new(crate::learned::trained_agent(name, cfg, models)?))
}

/// An h-DQN agent without weights: the heuristic twins, whose
/// meta-policy is Algorithm 1 and driver the DWA (no network is used).
pub(super) fn fresh(
    name: &str,
    cfg: &TopoNavConfig,
    _models: &Models,
) -> Result<Box<dyn Agent>, EvalError> {
    Ok(Box::new(crate::learned::fresh_agent(name, cfg, 0)?))
}

/// Algorithm 2 read literally, with its own candidates.
pub(super) fn algorithm2(
    name: &str,
    cfg: &TopoNavConfig,
    _models: &Models,
) -> Result<Box<dyn Agent>, EvalError> {
    let a = TopoNavAgent::new(name, cfg.toponav_for_sim(), cfg.dwa_for_robot());
    Ok(Box::new(a.map_err(invalid(name))?))
}

/// The DWA alone, with its own critic weights (`[dwa_method]`).
pub(super) fn dwa(
    name: &str,
    cfg: &TopoNavConfig,
    _models: &Models,
) -> Result<Box<dyn Agent>, EvalError> {
    Ok(Box::new(
        DwaAgent::new(cfg.dwa_method_for_robot()).map_err(invalid(name))?,
    ))
}

/// Topomap (Blochliger et al.): a metric grid clustered into places.
pub(super) fn topomap(
    name: &str,
    cfg: &TopoNavConfig,
    _models: &Models,
) -> Result<Box<dyn Agent>, EvalError> {
    let a = TopomapAgent::new(cfg.topomap.clone(), cfg.dwa_for_robot());
    Ok(Box::new(a.map_err(invalid(name))?))
}

/// Frontier exploration: toward the goal (`frontier`) or Yamauchi's
/// nearest frontier (`frontier-nearest`).
pub(super) fn frontier(
    name: &str,
    cfg: &TopoNavConfig,
    _models: &Models,
) -> Result<Box<dyn Agent>, EvalError> {
    let (f, dwa) = (cfg.frontier.clone(), cfg.dwa_for_robot());
    let a = match name {
        "frontier-nearest" => FrontierAgent::with_rule(f, dwa, FrontierRule::Nearest),
        _ => FrontierAgent::new(f, dwa),
    };
    Ok(Box::new(a.map_err(invalid(name))?))
}

/// `ving` or `ltvn`: with the learned temporal-distance network
/// (`[experience] distance_model = "learned"`, the default), or with a
/// ridge head fitted on each world's tour (`distance_model = "ridge"`, and
/// always for `ving-ridge` / `ltvn-ridge`, the component ablation reported
/// under its own name).
pub(super) fn experience(
    name: &str,
    cfg: &TopoNavConfig,
    models: &Models,
) -> Result<Box<dyn Agent>, EvalError> {
    use toponav_nav::experience::{DistanceModel, TemporalDistance};
    let base = name.strip_suffix("-ridge");
    let model: Option<std::sync::Arc<dyn TemporalDistance>> =
        match (base, cfg.experience.distance_model) {
            (None, DistanceModel::Learned) => {
                Some(models.distance_net(&cfg.experience.distance_weights)?)
            }
            _ => None,
        };
    let (exp, dwa) = (cfg.experience.clone(), cfg.dwa_for_robot());
    let bad = |e: toponav_nav::NavError| EvalError::Method {
        method: name.to_string(),
        message: e.to_string(),
    };
    let agent: Box<dyn Agent> = if base.unwrap_or(name) == "ving" {
        Box::new(VingAgent::with_model(exp, dwa, model).map_err(bad)?)
    } else {
        Box::new(LtvnAgent::with_model(exp, dwa, model).map_err(bad)?)
    };
    Ok(match base {
        None => agent,
        Some(_) => Box::new(super::Renamed {
            name: name.to_string(),
            inner: agent,
        }),
    })
}

/// `placenav` with its learned place descriptor (`[experience]
/// place_descriptor = "learned"`, the default), or with the LiDAR ring key
/// and detector features alone (`place_descriptor = "features"`, and always
/// for `placenav-features`, the component ablation under its own name).
pub(super) fn placenav(
    name: &str,
    cfg: &TopoNavConfig,
    models: &Models,
) -> Result<Box<dyn Agent>, EvalError> {
    use toponav_nav::experience::{PlaceAppearance, PlaceEncoder};
    let learned = name == "placenav" && cfg.experience.place_descriptor == PlaceAppearance::Learned;
    let encoder: Option<std::sync::Arc<dyn PlaceEncoder>> = if learned {
        Some(models.place_net(&cfg.experience.place_weights)?)
    } else {
        None
    };
    let agent = PlaceNavAgent::with_encoder(cfg.experience.clone(), cfg.dwa_for_robot(), encoder)
        .map_err(|e| EvalError::Method {
        method: name.to_string(),
        message: e.to_string(),
    })?;
    Ok(if name == "placenav" {
        Box::new(agent)
    } else {
        Box::new(super::Renamed {
            name: name.to_string(),
            inner: Box::new(agent),
        })
    })
}
