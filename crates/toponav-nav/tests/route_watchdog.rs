//! Regression tests of the route watchdog of the experience baselines
//! (`placenav`, `ving`, `ltvn`): their [`RouteFollower`] with the shared
//! `topomap::Watchdog`. A robot driving steadily along its route never
//! gives an edge up; a robot that cannot get closer to the next place
//! (held against a wall, or sliding along it) does, within the timeout.
//!
//! The robot's pose is imposed (as odometry), whatever the follower
//! commands; localisation is the nearest place, as a perfect localiser.

mod common;

use common::{obs, scan};
use toponav_core::{EpisodeStart, Pose2, Vec2};
use toponav_nav::experience::{
    ExperienceConfig, PlaceDescriptor, PlaceGraph, PlaceNode, RouteEvent, RouteFollower,
};
use toponav_nav::DwaConfig;

/// Control period, seconds.
const DT: f64 = 0.1;
/// Places of the straight graph, 1 m apart along x from the origin.
const PLACES: usize = 21;

/// Places every metre along the x axis (map frame), each joined to the
/// next with a 1 s edge; the goal is at the last one.
fn straight_graph() -> PlaceGraph {
    let mut g = PlaceGraph::new();
    for i in 0..PLACES {
        g.add_node(PlaceNode {
            pose: Pose2::new(i as f64, 0.0, 0.0),
            descriptor: PlaceDescriptor::default(),
            time_s: i as f64,
        });
    }
    for i in 1..PLACES {
        g.set_edge(i - 1, i, 1.0);
    }
    g
}

fn goal() -> Vec2 {
    Vec2::new((PLACES - 1) as f64, 0.0)
}

/// What happened on the route while the robot was at `pose_at(t)` for
/// `duration_s` seconds: `(time_s, event)` for every event. After a failed
/// edge the route is re-planned from the place left, as the agents do.
fn drive(pose_at: impl Fn(f64) -> Pose2, duration_s: f64) -> Vec<(f64, RouteEvent)> {
    let cfg = ExperienceConfig::default();
    let graph = straight_graph();
    let mut f = RouteFollower::new(&cfg, DwaConfig::default()).expect("default settings");
    f.set_initial_pose(Pose2::default());
    let start = EpisodeStart {
        goal: goal(),
        goal_radius: 0.5,
        dt: DT,
        seed: 1,
    };
    f.reset(&start).expect("valid period");
    let free = scan(|_| f32::INFINITY);
    let mut events = Vec::new();
    let steps = (duration_s / DT).round() as u64;
    for i in 0..steps {
        let t = i as f64 * DT;
        let o = obs(pose_at(t), goal(), free.clone(), t, i);
        let (now, due) = f.begin_step(&o).expect("finite observation");
        if due {
            let here = graph.nearest(f.map_pose(&o).position()).expect("places");
            f.localised(&graph, here, now);
        }
        let (_, event) = f.step(&graph, &o, now);
        if let Some(e) = event {
            if let RouteEvent::Failed { from: Some(a), .. } = e {
                f.plan(&graph, a, now);
            }
            events.push((now, e));
        }
    }
    events
}

fn failures(events: &[(f64, RouteEvent)]) -> Vec<f64> {
    events
        .iter()
        .filter(|(_, e)| matches!(e, RouteEvent::Failed { .. }))
        .map(|(t, _)| *t)
        .collect()
}

fn reached(events: &[(f64, RouteEvent)]) -> usize {
    events
        .iter()
        .filter(|(_, e)| matches!(e, RouteEvent::Reached { .. }))
        .count()
}

#[test]
fn driving_steadily_along_a_straight_graph_never_fails_an_edge() {
    let timeout = ExperienceConfig::default().progress_timeout_s;
    // From a crawl (0.1 m/s: a place every 10 s, longer than the timeout)
    // to full speed, until just before the last place.
    for v in [0.1, 0.3, 1.0] {
        let duration = (((PLACES - 2) as f64) / v).min(120.0);
        assert!(duration > 2.0 * timeout, "the drive outlasts the timeout");
        let events = drive(|t| Pose2::new(v * t, 0.0, 0.0), duration);
        assert_eq!(failures(&events), Vec::<f64>::new(), "{v} m/s");
        let expected = (v * duration) as usize;
        assert!(
            reached(&events) + 1 >= expected,
            "{v} m/s: {} places reached of {expected}",
            reached(&events)
        );
    }
}

#[test]
fn a_robot_pushed_against_a_wall_fails_its_edge_within_the_timeout() {
    let timeout = ExperienceConfig::default().progress_timeout_s;
    // A wall across the route just before the place at x = 4: the robot
    // drives up to it at 0.5 m/s, arriving at `stop_s`, then either stays
    // there pushing or slides along the wall (3 m back and forth at
    // 0.5 m/s: it leaves the watchdog's "not moving" box, so only the
    // missing progress towards the place can give the edge up).
    let wall_x = 3.3;
    let stop_s = wall_x / 0.5;
    let held = move |t: f64| Pose2::new((0.5 * t).min(wall_x), 0.0, 0.0);
    let sliding = move |t: f64| {
        let s = (t - stop_s).max(0.0) * 0.5;
        // A triangle wave over y in [-1.5, 1.5] m, starting at 0.
        let phase = (s + 1.5) % 6.0;
        let y = if phase < 3.0 {
            phase - 1.5
        } else {
            4.5 - phase
        };
        Pose2::new((0.5 * t).min(wall_x), y, 0.0)
    };
    for (name, pose_at) in [
        ("held", Box::new(held) as Box<dyn Fn(f64) -> Pose2>),
        ("sliding", Box::new(sliding)),
    ] {
        let events = drive(pose_at, stop_s + 3.0 * timeout);
        let fails = failures(&events);
        let first = *fails
            .first()
            .unwrap_or_else(|| panic!("{name}: never failed"));
        assert!(
            first <= stop_s + timeout + 0.5,
            "{name}: first failure at {first} s, stuck from {stop_s} s"
        );
        // It keeps failing while it stays stuck (the re-planned edge too).
        assert!(fails.len() >= 2, "{name}: {fails:?}");
        match events
            .iter()
            .find(|(_, e)| matches!(e, RouteEvent::Failed { .. }))
        {
            Some((_, RouteEvent::Failed { from, to })) => {
                assert_eq!((*from, *to), (Some(3), 4), "{name}")
            }
            _ => unreachable!(),
        }
    }
}
