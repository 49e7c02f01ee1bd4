//! The agent's topological map as a `visualization_msgs/MarkerArray` for
//! RViz (odom frame): nodes as spheres coloured by kind (landmark green,
//! subgoal blue, start white, goal red), edges as lines,
//! the subgoal history as a line strip, the goal and the current subgoal as
//! larger spheres.

use crate::geometry_msgs::{Point, Pose, Vector3};
use crate::std_msgs::{ColorRGBA, Header};
use crate::visualization_msgs::{Marker, MarkerArray};
use toponav_core::{AgentSummary, Vec2};

/// Marker namespace.
pub const NS: &str = "toponav";

/// Colour of a node kind (`toponav_map::NodeKind` names).
fn kind_color(kind: &str) -> ColorRGBA {
    match kind {
        "landmark" => ColorRGBA::rgb(0.1, 0.8, 0.2),
        "subgoal" => ColorRGBA::rgb(0.3, 0.5, 1.0),
        "start" => ColorRGBA::rgb(1.0, 1.0, 1.0),
        "goal" => ColorRGBA::rgb(1.0, 0.1, 0.1),
        _ => ColorRGBA::rgb(0.6, 0.6, 0.6),
    }
}

fn marker(header: &Header, id: i32, kind: i32, scale: f64, color: ColorRGBA) -> Marker {
    Marker {
        header: header.clone(),
        ns: NS.into(),
        id,
        kind,
        action: Marker::ADD,
        pose: Pose::default(),
        scale: Vector3 {
            x: scale,
            y: scale,
            z: scale,
        },
        color,
        ..Default::default()
    }
}

fn pt(v: Vec2) -> Point {
    Point::xy(v.x, v.y)
}

/// The markers for `summary` and `goal` in `frame` at `stamp_s` seconds.
/// Ids are fixed (0 nodes, 1 edges, 2 subgoal history, 3 goal, 4 current
/// subgoal), so each array replaces the previous one in RViz.
pub fn graph_markers(
    summary: &AgentSummary,
    goal: Option<Vec2>,
    frame: &str,
    stamp_s: f64,
) -> MarkerArray {
    let header = Header::new(stamp_s, frame);
    let mut nodes = marker(
        &header,
        0,
        Marker::SPHERE_LIST,
        0.3,
        ColorRGBA::rgb(1.0, 1.0, 1.0),
    );
    for (p, kind) in &summary.nodes {
        nodes.points.push(pt(*p));
        nodes.colors.push(kind_color(kind));
    }
    let mut edges = marker(
        &header,
        1,
        Marker::LINE_LIST,
        0.05,
        ColorRGBA::rgb(0.9, 0.9, 0.3),
    );
    for (a, b) in &summary.edges {
        edges.points.push(pt(*a));
        edges.points.push(pt(*b));
    }
    let mut history = marker(
        &header,
        2,
        Marker::LINE_STRIP,
        0.03,
        ColorRGBA::rgb(0.3, 0.5, 1.0),
    );
    history.points = summary.subgoals.iter().map(|p| pt(*p)).collect();
    let mut markers = vec![nodes, edges, history];
    let dot = |id: i32, p: Option<Vec2>, color: ColorRGBA| {
        let mut m = marker(&header, id, Marker::SPHERE, 0.5, color);
        match p {
            Some(p) => m.pose.position = pt(p),
            None => m.action = Marker::DELETE,
        }
        m
    };
    markers.push(dot(3, goal, ColorRGBA::rgb(1.0, 0.1, 0.1)));
    markers.push(dot(
        4,
        summary.subgoals.last().copied(),
        ColorRGBA::rgb(0.2, 0.4, 1.0),
    ));
    MarkerArray { markers }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nodes_edges_and_goal_become_markers() {
        let s = AgentSummary {
            nodes: vec![
                (Vec2::new(1.0, 2.0), "landmark".into()),
                (Vec2::new(3.0, 4.0), "subgoal".into()),
            ],
            edges: vec![(Vec2::new(1.0, 2.0), Vec2::new(3.0, 4.0))],
            subgoals: vec![Vec2::new(2.0, 2.0)],
            ..Default::default()
        };
        let a = graph_markers(&s, Some(Vec2::new(9.0, 0.0)), "odom", 1.5);
        assert_eq!(a.markers.len(), 5);
        let m = &a.markers;
        assert_eq!(m[0].points.len(), 2);
        assert_eq!(m[0].colors.len(), 2, "one colour per node");
        assert_ne!(m[0].colors[0], m[0].colors[1]);
        assert_eq!(m[1].points.len(), 2, "one segment = two points");
        assert_eq!(m[3].pose.position.x, 9.0);
        assert_eq!(m[4].pose.position.x, 2.0);
        assert!(m.iter().all(|x| x.header.frame_id == "odom" && x.ns == NS));
        assert!(
            m.iter().all(|x| x.pose.orientation.w == 1.0),
            "valid quaternions"
        );
        let empty = graph_markers(&AgentSummary::default(), None, "odom", 0.0);
        assert_eq!(empty.markers[3].action, Marker::DELETE);
        assert_eq!(empty.markers[4].action, Marker::DELETE);
    }
}
