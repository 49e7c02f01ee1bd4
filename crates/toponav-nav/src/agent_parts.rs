//! Small pieces of the agents that several methods share word for word: the
//! goal radius of an episode and the clock of an observation (`dwa`,
//! `frontier`, `topomap`), the turn in place towards a waypoint behind the
//! robot (`frontier`, `topomap`, `toponav`), and a summary made of counters
//! (`frontier`, `topomap`).

use toponav_core::{AgentSummary, Observation, Twist, Vec2};

/// The map-based baselines turn in place only below this speed, m/s (a
/// faster robot is left to the DWA, which brakes without hitting anything).
pub(crate) const ROTATE_MAX_V: f64 = 0.2;

/// Turns in place use this fraction of the DWA's `w_max`.
const TURN_FRACTION: f64 = 0.6;

/// A turn in place towards a target at `bearing` (robot frame, radians):
/// yaw rate `2 bearing`, limited to `TURN_FRACTION` of `w_max` (rad/s).
///
/// A disk robot can always turn in place, and the DWA's short rollouts
/// rarely choose a half turn by themselves (as Nav2's
/// RotationShimController).
pub fn turn_in_place(bearing: f64, w_max: f64) -> Twist {
    let w_turn = w_max * TURN_FRACTION;
    Twist::new(0.0, (2.0 * bearing).clamp(-w_turn, w_turn))
}

/// The goal radius to use for an episode whose start gives `r`, metres:
/// `r` when finite (at least 0), else 0.
pub(crate) fn goal_radius(r: f64) -> f64 {
    if r.is_finite() {
        r.max(0.0)
    } else {
        0.0
    }
}

/// Time of `obs`, seconds: its own when finite, else `steps` control
/// periods of `dt` seconds.
pub(crate) fn observation_time(obs: &Observation, steps: u64, dt: f64) -> f64 {
    if obs.time.is_finite() {
        obs.time
    } else {
        steps as f64 * dt
    }
}

/// A summary of the `subgoals` chosen (odom frame, metres) and the named
/// `counters`, in order; nothing else.
pub(crate) fn counters_summary(subgoals: &[Vec2], counters: &[(&str, f64)]) -> AgentSummary {
    AgentSummary {
        subgoals: subgoals.to_vec(),
        counters: counters.iter().map(|(k, v)| (k.to_string(), *v)).collect(),
        ..AgentSummary::default()
    }
}
