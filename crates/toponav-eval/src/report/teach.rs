//! The REPORT.md section on prior experience: the budget of the teach
//! traversal that `placenav`, `ving` and `ltvn` get, with the figures of
//! the traversals actually recorded in this run.

use crate::config::TopoNavConfig;
use crate::methods::make_agent;
use crate::models::Models;
use crate::teach::TaughtWorld;
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// The scenario part of a world name (`"open seed 5"` -> `"open"`).
fn scenario_of(world: &str) -> &str {
    world.split(" seed ").next().unwrap_or(world)
}

/// Per method of `methods` (in order; methods that cannot be built are
/// left out): its name, whether it needs prior experience and whether it
/// is lifelong (one agent per method tells both).
pub fn experience_flags(
    methods: &[String],
    cfg: &TopoNavConfig,
    models: &Models,
) -> Vec<(String, bool, bool)> {
    methods
        .iter()
        .filter_map(|m| {
            let a = make_agent(m, cfg, models).ok()?;
            Some((m.clone(), a.needs_experience(), a.lifelong()))
        })
        .collect()
}

/// The section, or an empty string when no method of `methods` uses prior
/// experience. `taught` lists the traversals recorded with `models`
/// ([`crate::teach::taught_worlds`]).
pub fn teach_section(
    methods: &[String],
    cfg: &TopoNavConfig,
    taught: &[TaughtWorld],
    models: &Models,
) -> String {
    let flags = experience_flags(methods, cfg, models);
    let users: Vec<&str> = flags.iter().filter(|f| f.1).map(|f| f.0.as_str()).collect();
    if users.is_empty() {
        return String::new();
    }
    let lifelong: Vec<&str> = flags.iter().filter(|f| f.2).map(|f| f.0.as_str()).collect();
    let t = &cfg.teach;
    let mut s = String::from("\n## Prior experience\n\n");
    let ground_truth = t.arm.tour_uses_ground_truth();
    let _ = writeln!(
        s,
        "{} {} a prior traversal of the environment, as their papers do. Each is \
         given the same one per world before its timed episodes: a tour of waypoints \
         {} (with a seed of its own, not the evaluation pairs; batches of {} visited \
         nearest first), driven by the `frontier` agent for {:.0} s of simulated time, \
         a keyframe (pose, scan, the CNN+CBAM detector's detections with `f_ROI`) every \
         {} m or {} rad of turning. {}",
        users
            .iter()
            .map(|m| format!("`{m}`"))
            .collect::<Vec<_>>()
            .join(", "),
        if users.len() == 1 { "needs" } else { "need" },
        if ground_truth {
            "sampled in the world's free space by the start/goal sampler"
        } else {
            "drawn uniformly from the world's reachable free space"
        },
        t.waypoints,
        t.duration_s,
        t.keyframe_spacing_m,
        t.keyframe_turn_rad,
        if !ground_truth {
            "Information arm `no-ground-truth`: the keyframes carry the teach robot's \
             dead-reckoned pose from the tour's start (no leg is re-registered), and no \
             episode is given its initial pose: the methods localise globally on the tour."
        } else {
            "Odometry is registered at the start of each leg, and each episode's initial \
             pose on that map is given, as an operator sets it on a robot."
        }
    );
    if !lifelong.is_empty() {
        let _ = writeln!(
            s,
            "\n{} run the episodes of each world in order with one agent and keep what \
             they learned (lifelong navigation); every other method starts each episode \
             afresh.",
            lifelong
                .iter()
                .map(|m| format!("`{m}`"))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    if t.arm.offers_prior() {
        let _ = writeln!(
            s,
            "\nInformation arm `same-prior`: `topomap` also gets the tour (its scans as \
             a prior SLAM map) and TopoNav its topological map; `frontier` and `dwa` see \
             each world for the first time.\n"
        );
    } else {
        let _ = writeln!(
            s,
            "\nNo other method gets prior experience: TopoNav, `topomap`, `frontier` and \
             `dwa` see each world for the first time, so this budget favours the methods \
             above.\n"
        );
    }
    let mut by: BTreeMap<&str, Vec<&TaughtWorld>> = BTreeMap::new();
    for w in taught {
        by.entry(scenario_of(&w.world)).or_default().push(w);
    }
    if by.is_empty() {
        return s;
    }
    s.push_str(
        "The tours this process recorded (a resumed run records only those of the \
         worlds it had not finished):\n\n\
         | worlds of | traversals | time (mean) | driven, mean (min-max) | keyframes (mean) |\n",
    );
    s.push_str("|---|---|---|---|---|\n");
    for (sc, ws) in by {
        let n = ws.len() as f64;
        let mean = |f: &dyn Fn(&TaughtWorld) -> f64| ws.iter().map(|w| f(w)).sum::<f64>() / n;
        let lo = ws.iter().map(|w| w.length_m).fold(f64::INFINITY, f64::min);
        let hi = ws
            .iter()
            .map(|w| w.length_m)
            .fold(f64::NEG_INFINITY, f64::max);
        let _ = writeln!(
            s,
            "| {sc} | {} | {:.0} s | {:.0} m ({:.0}-{:.0}) | {:.0} |",
            ws.len(),
            mean(&|w| w.duration_s),
            mean(&|w| w.length_m),
            lo,
            hi,
            mean(&|w| w.keyframes as f64)
        );
    }
    s.push('\n');
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_section_names_the_budget_and_its_users() {
        let cfg = TopoNavConfig::default();
        let none = teach_section(&["dwa".into()], &cfg, &[], &crate::Models::new());
        assert!(none.is_empty());
        let w = |name: &str, len: f64| TaughtWorld {
            world: name.into(),
            seed: 1,
            duration_s: 300.0,
            length_m: len,
            keyframes: 500,
        };
        let s = teach_section(
            &["ltvn".into(), "dwa".into()],
            &cfg,
            &[w("open seed 1", 240.0), w("open seed 2", 260.0)],
            &crate::Models::new(),
        );
        assert!(s.contains("`ltvn` needs a prior traversal"), "{s}");
        assert!(s.contains("lifelong"));
        assert!(
            s.contains("| open | 2 | 300 s | 250 m (240-260) | 500 |"),
            "{s}"
        );
    }
}
