//! What the agent knows and chooses, as Rerun entities under its odom
//! frame's entity `frame` (`world/odom` in `toponav run`, `odom` in the
//! ROS 2 node): its topological map (from `topomap.json`), each meta
//! decision's candidate slots, the sub-controller's primitives under the
//! shield's mask (under the robot's entity), and a baseline's occupancy
//! grid. Positions are in the agent's odom frame, metres.

use crate::geom::p3;
use crate::rerun::{self, Color, RecordingStream};
use crate::Result;
use toponav_core::{GridView, MetaDecision, SubDecision, Vec2};

/// Colour of a map node: frontier nodes orange whatever their kind.
fn node_color(kind: &str, frontier: bool) -> Color {
    if frontier {
        return Color::from_rgb(255, 140, 0);
    }
    match kind {
        "landmark" => Color::from_rgb(30, 200, 60),
        "subgoal" => Color::from_rgb(80, 130, 255),
        "start" => Color::from_rgb(255, 255, 255),
        "goal" => Color::from_rgb(230, 30, 30),
        _ => Color::from_rgb(150, 150, 150),
    }
}

/// A map node as logged: id, position (odom frame, metres), kind.
pub type MapNode = (u64, Vec2, String);

/// Logs `<frame>/map/{nodes,edges}` and `<frame>/subgoal` from a
/// `topomap.json` text (nodes labelled `#id kind v=visits`; edges with
/// failures and no success red, blocked edges dark); the nodes.
pub fn log_map(
    rec: &RecordingStream,
    frame: &str,
    topomap_json: &str,
    subgoal: Option<Vec2>,
) -> Result<Vec<MapNode>> {
    let v: serde_json::Value = serde_json::from_str(topomap_json)?;
    let empty = Vec::new();
    let nodes = v["nodes"].as_array().unwrap_or(&empty);
    let mut pos = std::collections::BTreeMap::new();
    let (mut pts, mut colors, mut labels) = (Vec::new(), Vec::new(), Vec::new());
    let mut out = Vec::new();
    for n in nodes {
        let (Some(id), Some(x), Some(y)) = (n["id"].as_u64(), n["x"].as_f64(), n["y"].as_f64())
        else {
            continue;
        };
        let kind = n["kind"].as_str().unwrap_or("?");
        let frontier = n["frontier"].as_bool().unwrap_or(false);
        let p = Vec2::new(x, y);
        pos.insert(id, p);
        out.push((id, p, kind.to_string()));
        pts.push(p3(p, 0.15));
        colors.push(node_color(kind, frontier));
        let f = if frontier { " frontier" } else { "" };
        labels.push(format!(
            "#{id} {kind}{f} v={}",
            n["visits"].as_u64().unwrap_or(0)
        ));
    }
    rec.log(
        format!("{frame}/map/nodes"),
        &rerun::Points3D::new(pts)
            .with_colors(colors)
            .with_radii([0.18])
            .with_labels(labels)
            .with_show_labels(false),
    )?;
    let (mut strips, mut ecolors) = (Vec::new(), Vec::new());
    for e in v["edges"].as_array().unwrap_or(&empty) {
        let (Some(a), Some(b)) = (e["a"].as_u64(), e["b"].as_u64()) else {
            continue;
        };
        let (Some(pa), Some(pb)) = (pos.get(&a), pos.get(&b)) else {
            continue;
        };
        strips.push(vec![p3(*pa, 0.12), p3(*pb, 0.12)]);
        let failed = e["failures"].as_u64().unwrap_or(0) > 0 && e["successes"].as_u64() == Some(0);
        let blocked = e["traversable"].as_bool() == Some(false);
        ecolors.push(if blocked {
            Color::from_rgb(90, 20, 20)
        } else if failed {
            Color::from_rgb(255, 50, 50)
        } else {
            Color::from_rgb(230, 230, 80)
        });
    }
    rec.log(
        format!("{frame}/map/edges"),
        &rerun::LineStrips3D::new(strips)
            .with_colors(ecolors)
            .with_radii([0.03]),
    )?;
    log_subgoal(rec, frame, subgoal)?;
    Ok(out)
}

/// Logs `<frame>/subgoal` (the current subgoal), if any.
fn log_subgoal(rec: &RecordingStream, frame: &str, subgoal: Option<Vec2>) -> Result<()> {
    if let Some(s) = subgoal {
        rec.log(
            format!("{frame}/subgoal"),
            &rerun::Points3D::new([p3(s, 0.2)])
                .with_radii([0.25])
                .with_colors([Color::from_rgb(80, 130, 255)])
                .with_labels(["subgoal"]),
        )?;
    }
    Ok(())
}

/// Logs a map given only as an [`toponav_core::AgentSummary`]'s nodes
/// (`(position, kind)`) and edges (the experience baselines' place
/// graphs): `<frame>/map/{nodes,edges}` and the subgoal; the nodes
/// (numbered in order).
pub fn log_summary_map(
    rec: &RecordingStream,
    frame: &str,
    s: &toponav_core::AgentSummary,
) -> Result<Vec<MapNode>> {
    rec.log(
        format!("{frame}/map/nodes"),
        &rerun::Points3D::new(s.nodes.iter().map(|(p, _)| p3(*p, 0.15)))
            .with_colors(s.nodes.iter().map(|(_, k)| node_color(k, false)))
            .with_radii([0.18])
            .with_labels(
                s.nodes
                    .iter()
                    .enumerate()
                    .map(|(i, (_, k))| format!("#{i} {k}")),
            )
            .with_show_labels(false),
    )?;
    rec.log(
        format!("{frame}/map/edges"),
        &rerun::LineStrips3D::new(
            s.edges
                .iter()
                .map(|(a, b)| vec![p3(*a, 0.12), p3(*b, 0.12)]),
        )
        .with_colors([Color::from_rgb(230, 230, 80)])
        .with_radii([0.03]),
    )?;
    log_subgoal(rec, frame, s.subgoals.last().copied())?;
    Ok(s.nodes
        .iter()
        .enumerate()
        .map(|(i, (p, k))| (i as u64, *p, k.clone()))
        .collect())
}

/// Logs one meta decision: its slots (labelled with kind and Q-value, or
/// Algorithm 1's score for a rule), the chosen one, a text line and the
/// chosen slot's Q-value as a scalar.
pub fn log_meta(rec: &RecordingStream, frame: &str, m: &MetaDecision) -> Result<()> {
    let label = |c: &toponav_core::CandidateView| match c.q {
        Some(q) => format!("{} Q={q:.2}", c.category),
        None => format!("{} score={:.2}", c.category, c.score),
    };
    rec.log(
        format!("{frame}/decision/candidates"),
        &rerun::Points3D::new(m.candidates.iter().map(|c| p3(c.position, 0.3)))
            .with_radii([0.12])
            .with_colors(m.candidates.iter().enumerate().map(|(k, _)| {
                if k == m.chosen {
                    Color::from_rgb(255, 255, 255)
                } else {
                    Color::from_rgb(180, 120, 255)
                }
            }))
            .with_labels(m.candidates.iter().map(label)),
    )?;
    if let Some(c) = m.candidates.get(m.chosen) {
        rec.log(
            format!("{frame}/decision/chosen"),
            &rerun::Points3D::new([p3(c.position, 0.3)])
                .with_radii([0.3])
                .with_colors([Color::from_rgb(255, 255, 255)])
                .with_labels([format!("chosen: {}", label(c))]),
        )?;
        if let Some(q) = c.q {
            rec.log("decision/q_chosen", &rerun::Scalars::single(q))?;
        }
    }
    let outcome = match m.previous_outcome {
        Some(true) => "previous option reached its subgoal",
        Some(false) => "previous option failed (timeout or no progress)",
        None => "first decision",
    };
    let chosen = m.candidates.get(m.chosen).map(label).unwrap_or_default();
    rec.log(
        "log/decisions",
        &rerun::TextLog::new(format!(
            "decision {}: slot {} of {} ({chosen}); {outcome}",
            m.index,
            m.chosen,
            m.candidates.len()
        )),
    )?;
    Ok(())
}

/// Logs the sub-controller's primitives as arcs' chords from the robot
/// (1 s ahead): green allowed, red masked by the shield; the chosen one
/// white. `sub/action` gets the chosen index.
pub fn log_sub(
    rec: &RecordingStream,
    robot: &str,
    s: &SubDecision,
    primitives: &[[f64; 2]],
) -> Result<()> {
    if primitives.is_empty() {
        return Ok(());
    }
    let ends: Vec<[f32; 3]> = primitives
        .iter()
        .map(|&[v, w]| {
            let (dx, dy) = if w.abs() < 1e-9 {
                (v, 0.0)
            } else {
                (v / w * w.sin(), v / w * (1.0 - w.cos()))
            };
            [dx as f32, dy as f32, 0.0]
        })
        .collect();
    let colors = (0..primitives.len()).map(|k| {
        if k == s.action {
            Color::from_rgb(255, 255, 255)
        } else if s.allowed.get(k).copied().unwrap_or(true) {
            Color::from_rgb(40, 200, 40)
        } else {
            Color::from_rgb(220, 30, 30)
        }
    });
    rec.log(
        format!("{robot}/primitives"),
        &rerun::Arrows3D::from_vectors(ends)
            .with_origins(std::iter::repeat_n([0.0f32, 0.0, 0.05], primitives.len()))
            .with_colors(colors)
            .with_radii([0.01]),
    )?;
    rec.log("sub/action", &rerun::Scalars::single(s.action as f64))?;
    Ok(())
}

/// Logs a baseline's occupancy grid (`<frame>/grid`, ROS map colours).
pub fn log_grid(rec: &RecordingStream, frame: &str, g: &GridView) -> Result<()> {
    let data: Vec<u8> = g.cells.iter().map(|&c| c as u8).collect();
    rec.log(
        format!("{frame}/grid"),
        &crate::geom::gray_grid(data, [g.width, g.height], g.resolution_m, g.origin, -0.005)
            .with_colormap(rerun::components::Colormap::RvizMap)
            .with_opacity(0.5),
    )?;
    Ok(())
}
