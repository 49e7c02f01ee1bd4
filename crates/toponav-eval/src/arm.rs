//! Information arms: what each method is told about an environment before
//! and during its episodes (`[teach] arm`, `toponav eval --arm NAME`).
//!
//! | arm | experience baselines (`placenav`, `ving`, `ltvn`) | `topomap` | TopoNav family |
//! |---|---|---|---|
//! | `reference` (default) | a 300 s teach tour, each leg re-registered to the true pose; the true initial pose every episode | no prior map | starts empty |
//! | `same-prior` | as `reference` | the tour's scans as its prior SLAM map, placed by the true initial pose | the tour's topological map ([`toponav_nav::toponav::prior_topomap`]), in the episode's frame |
//! | `no-ground-truth` | the tour dead-reckoned from its start (no re-registration), waypoints drawn uniformly from free space, independently of the evaluation pairs; no initial pose: global localisation on the tour ([`toponav_nav::experience::GlobalLocaliser`]) | no prior map | starts empty |
//!
//! `reference` is the default because it is closest to the protocols the
//! methods were published with: the experience baselines are methods for a
//! robot that has been through the environment before (a prior traversal
//! is part of their input), Topomap builds its map online, and TopoNav
//! starts in an unknown environment, as in the paper. The initial pose is
//! given there so that the comparison is about navigation, not about
//! initial localisation. The other two arms show what that protocol is
//! worth: `same-prior` gives everyone the tour, `no-ground-truth` takes
//! away what a robot would not know.

use serde::{Deserialize, Serialize};
use toponav_core::Agent;

/// What an agent is given of the teach tour in an arm ([`Arm::tour_use`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TourUse {
    /// Nothing.
    None,
    /// The tour itself (`Agent::set_experience`).
    Experience,
    /// The tour's topological map (`Agent::set_prior_map`).
    PriorMap,
}

/// One information arm (see the [module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Arm {
    /// The methods' own published protocols (the default).
    #[default]
    Reference,
    /// Everyone who keeps a map starts from the same teach tour.
    SamePrior,
    /// No ground truth for the experience baselines: a dead-reckoned tour
    /// and no initial pose.
    NoGroundTruth,
}

impl Arm {
    /// Every arm, in report order.
    pub const ALL: [Arm; 3] = [Arm::Reference, Arm::SamePrior, Arm::NoGroundTruth];

    /// The name used in configs, flags and reports.
    pub fn name(self) -> &'static str {
        match self {
            Arm::Reference => "reference",
            Arm::SamePrior => "same-prior",
            Arm::NoGroundTruth => "no-ground-truth",
        }
    }

    /// The arm called `name`, or a message listing the names.
    pub fn parse(name: &str) -> Result<Arm, String> {
        Arm::ALL
            .into_iter()
            .find(|a| a.name() == name.trim())
            .ok_or_else(|| {
                format!(
                    "unknown arm `{name}`; expected one of: {}",
                    Arm::ALL.map(Arm::name).join(", ")
                )
            })
    }

    /// Whether this is the default arm (left out of serialised configs,
    /// so that a default run's files do not change).
    pub fn is_reference(&self) -> bool {
        *self == Arm::Reference
    }

    /// Whether the teach tour uses ground truth (legs re-registered to the
    /// true pose, waypoints from the start/goal sampler).
    pub fn tour_uses_ground_truth(self) -> bool {
        self != Arm::NoGroundTruth
    }

    /// Whether methods that keep a map but need no tour are offered one.
    pub fn offers_prior(self) -> bool {
        self == Arm::SamePrior
    }

    /// Whether episodes tell the experience baselines their initial pose.
    pub fn gives_initial_pose(self) -> bool {
        self != Arm::NoGroundTruth
    }

    /// What `agent` is given of the teach tour in this arm: the tour when it
    /// needs one; in an arm that offers a prior, the tour when it can take
    /// one, else the tour's topological map when it can take that.
    pub fn tour_use(self, agent: &dyn Agent) -> TourUse {
        if agent.needs_experience() || (self.offers_prior() && agent.accepts_experience()) {
            TourUse::Experience
        } else if self.offers_prior() && agent.accepts_prior_map() {
            TourUse::PriorMap
        } else {
            TourUse::None
        }
    }

    /// Whether this arm tells `agent` something the `reference` arm does
    /// not: another use of the tour, or no initial pose for a method that
    /// uses one.
    pub fn changes(self, agent: &dyn Agent) -> bool {
        let uses = self.tour_use(agent);
        uses != Arm::Reference.tour_use(agent)
            || (uses == TourUse::Experience && !self.gives_initial_pose())
    }

    /// One line for a report: what the arm gives.
    pub fn describe(self) -> &'static str {
        match self {
            Arm::Reference => {
                "each method's published protocol: placenav, ving and ltvn get a teach tour \
                 re-registered to the true pose and the true initial pose; topomap and TopoNav \
                 start with no map"
            }
            Arm::SamePrior => {
                "everyone who keeps a map starts from the same teach tour: topomap from its \
                 scans, TopoNav from its topological map (the learned TopoNav was trained \
                 without one)"
            }
            Arm::NoGroundTruth => {
                "placenav, ving and ltvn get a dead-reckoned tour through independently drawn \
                 waypoints and no initial pose (global localisation on the tour)"
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_unknown_names_list_the_choices() {
        for a in Arm::ALL {
            assert_eq!(Arm::parse(a.name()), Ok(a));
            let json = serde_json::to_string(&a).unwrap();
            assert_eq!(json, format!("\"{}\"", a.name()));
        }
        let e = Arm::parse("oracle").unwrap_err();
        assert!(e.contains("reference, same-prior, no-ground-truth"), "{e}");
        assert!(Arm::default().is_reference());
    }
}
