//! `topomap.json`: `{"schema": 1, "feature_len", "config", "next_id",
//! "nodes": [...], "edges": [...], "explored": [[i, j], ...]}`.
//!
//! Nodes are written in id order and edges in endpoint order, so equal maps
//! give byte-identical files; floats are written in shortest round-trip form
//! and parsed exactly, so save -> load reproduces the map bit for bit.
//! Loading validates everything and names the file and the field at fault.

use crate::config::{TopoMapConfig, MAX_FEATURE_LEN};
use crate::edge::Edge;
use crate::error::TopoMapError;
use crate::files::{read_bounded, write_atomic};
use crate::map::TopoMap;
use crate::node::{Node, NodeKind};
use serde::{Deserialize, Serialize};
use std::path::Path;
use toponav_core::Vec2;

/// Version of the file layout written by [`TopoMap::to_json`].
pub const SCHEMA_VERSION: u32 = 1;
/// Most nodes a map file may hold.
pub const MAX_NODES: usize = 5_000_000;
/// Most edges a map file may hold.
pub const MAX_EDGES: usize = 50_000_000;
/// Most explored cells a map file may hold.
pub const MAX_EXPLORED_CELLS: usize = 50_000_000;

/// Node as written: position split into `x`, `y` (metres, map frame).
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct NodeRecord<F> {
    id: u32,
    kind: NodeKind,
    x: f64,
    y: f64,
    feature: F,
    visits: u32,
    observations: u32,
    first_seen_s: f64,
    last_seen_s: f64,
    frontier: bool,
    landmark_class: Option<String>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct EdgeRecord {
    a: u32,
    b: u32,
    length_m: f64,
    cost: f64,
    attempts: u32,
    successes: u32,
    failures: u32,
    traversable: bool,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct MapFile<N> {
    schema: u32,
    feature_len: usize,
    #[serde(default)]
    config: Option<TopoMapConfig>,
    #[serde(default)]
    next_id: Option<u32>,
    nodes: Vec<N>,
    edges: Vec<EdgeRecord>,
    #[serde(default)]
    explored: Vec<[i32; 2]>,
}

/// Reads only `schema`, so a file of another version is refused by version
/// before its shape is judged.
#[derive(Deserialize)]
struct Probe {
    schema: Option<serde_json::Value>,
}

impl TopoMap {
    /// The map as `topomap.json` text (compact JSON).
    pub fn to_json(&self) -> String {
        let mut nodes: Vec<&Node> = self.nodes.iter().collect();
        nodes.sort_unstable_by_key(|n| n.id);
        let mut edges: Vec<&Edge> = self.edges.iter().collect();
        edges.sort_unstable_by_key(|e| (e.a, e.b));
        let file = MapFile {
            schema: SCHEMA_VERSION,
            feature_len: self.config.feature_len,
            config: Some(self.config.clone()),
            next_id: Some(self.next_id),
            nodes: nodes
                .into_iter()
                .map(|n| NodeRecord {
                    id: n.id,
                    kind: n.kind,
                    x: n.position.x,
                    y: n.position.y,
                    feature: n.feature.as_slice(),
                    visits: n.visits,
                    observations: n.observations,
                    first_seen_s: n.first_seen_s,
                    last_seen_s: n.last_seen_s,
                    frontier: n.frontier,
                    landmark_class: n.landmark_class.clone(),
                })
                .collect(),
            edges: edges
                .into_iter()
                .map(|e| EdgeRecord {
                    a: e.a,
                    b: e.b,
                    length_m: e.length_m,
                    cost: e.cost,
                    attempts: e.attempts,
                    successes: e.successes,
                    failures: e.failures,
                    traversable: e.traversable,
                })
                .collect(),
            explored: self
                .explored
                .sorted_cells()
                .into_iter()
                .map(|(i, j)| [i, j])
                .collect(),
        };
        // Serialising plain structs of numbers, strings and bools cannot fail.
        serde_json::to_string(&file).unwrap_or_else(|e| unreachable!("topomap serialisation: {e}"))
    }

    /// Writes [`to_json`](Self::to_json) to `path` atomically (temporary
    /// file in the same directory, fsync, rename, fsync of the directory).
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), TopoMapError> {
        write_atomic(path.as_ref(), self.to_json().as_bytes())
    }

    /// Reads and validates a map file written by [`save`](Self::save).
    pub fn load(path: impl AsRef<Path>) -> Result<TopoMap, TopoMapError> {
        let path = path.as_ref();
        let text = read_bounded(path)?;
        Self::from_json(&text, &path.display().to_string())
    }

    /// Parses and validates `topomap.json` text; `origin` names the source
    /// in error messages (a file name, or `<memory>`).
    pub fn from_json(text: &str, origin: &str) -> Result<TopoMap, TopoMapError> {
        let parse_err = |message: String| TopoMapError::Parse {
            file: origin.to_string(),
            message,
        };
        if !text.trim_start().starts_with('{') {
            return Err(TopoMapError::Parse {
                file: origin.to_string(),
                message: "expected a JSON object at the top level".into(),
            });
        }
        // The probe skips everything but `schema`, so a syntax error deep in
        // `nodes` would name only `nodes`: read the text as a value then,
        // which follows the path to the bad element.
        let probe: Probe = serde_json::from_str(text).map_err(|_| {
            let deep = toponav_core::parse::from_json::<serde_json::Value>(text);
            parse_err(deep.err().unwrap_or_else(|| "not a topomap".into()))
        })?;
        match probe.schema {
            None => return Err(TopoMapError::invalid(origin, "schema", "missing")),
            Some(v) if v.as_u64() != Some(u64::from(SCHEMA_VERSION)) => {
                return Err(TopoMapError::invalid(
                    origin,
                    "schema",
                    format!("unsupported version {v}, expected {SCHEMA_VERSION}"),
                ))
            }
            Some(_) => {}
        }
        let file: MapFile<NodeRecord<Vec<f32>>> =
            toponav_core::parse::from_json(text).map_err(parse_err)?;
        build(file, origin)
    }
}

/// Validates a parsed file and assembles the map.
fn build(file: MapFile<NodeRecord<Vec<f32>>>, origin: &str) -> Result<TopoMap, TopoMapError> {
    let bad = |field: String, msg: String| TopoMapError::invalid(origin, field, msg);
    let flen = file.feature_len;
    if flen == 0 || flen > MAX_FEATURE_LEN {
        return Err(bad(
            "feature_len".into(),
            format!("must be in 1..={MAX_FEATURE_LEN}, got {flen}"),
        ));
    }
    let config = file.config.unwrap_or(TopoMapConfig {
        feature_len: flen,
        ..TopoMapConfig::default()
    });
    if config.feature_len != flen {
        return Err(bad(
            "config.feature_len".into(),
            format!("{} differs from feature_len {flen}", config.feature_len),
        ));
    }
    config.validate().map_err(|e| match e {
        TopoMapError::InvalidConfig { field, message } => bad(format!("config.{field}"), message),
        other => other,
    })?;
    for (name, n, max) in [
        ("nodes", file.nodes.len(), MAX_NODES),
        ("edges", file.edges.len(), MAX_EDGES),
        ("explored", file.explored.len(), MAX_EXPLORED_CELLS),
    ] {
        if n > max {
            return Err(bad(
                name.into(),
                format!("{n} entries exceed the limit of {max}"),
            ));
        }
    }
    let mut map = TopoMap::with_config_unchecked(config);
    let mut max_id: Option<u32> = None;
    for (i, r) in file.nodes.into_iter().enumerate() {
        let f = |name: &str| format!("nodes[{i}].{name}");
        if r.id == u32::MAX {
            return Err(bad(f("id"), format!("{} is reserved", u32::MAX)));
        }
        if map.contains(r.id) {
            return Err(bad(f("id"), format!("duplicate id {}", r.id)));
        }
        let position = Vec2::new(r.x, r.y);
        for (name, v) in [
            ("x", r.x),
            ("y", r.y),
            ("first_seen_s", r.first_seen_s),
            ("last_seen_s", r.last_seen_s),
        ] {
            if !v.is_finite() {
                return Err(bad(f(name), format!("must be finite, got {v}")));
            }
        }
        if r.first_seen_s > r.last_seen_s {
            return Err(bad(
                f("last_seen_s"),
                format!(
                    "{} is before first_seen_s {}",
                    r.last_seen_s, r.first_seen_s
                ),
            ));
        }
        if r.feature.len() != flen {
            return Err(bad(
                f("feature"),
                format!("has length {}, feature_len is {flen}", r.feature.len()),
            ));
        }
        if let Some(k) = r.feature.iter().position(|v| !v.is_finite()) {
            return Err(bad(
                format!("nodes[{i}].feature[{k}]"),
                "must be finite".into(),
            ));
        }
        if r.observations == 0 {
            return Err(bad(f("observations"), "must be at least 1".into()));
        }
        max_id = max_id.max(Some(r.id));
        map.insert_node(Node {
            id: r.id,
            kind: r.kind,
            position,
            feature: r.feature,
            visits: r.visits,
            observations: r.observations,
            first_seen_s: r.first_seen_s,
            last_seen_s: r.last_seen_s,
            frontier: r.frontier,
            landmark_class: r.landmark_class,
        });
    }
    let min_next = max_id.map_or(0, |m| m + 1);
    map.next_id = match file.next_id {
        Some(n) if n < min_next => {
            return Err(bad(
                "next_id".into(),
                format!("{n} is not above the largest node id {}", min_next - 1),
            ))
        }
        Some(n) => n,
        None => min_next,
    };
    for (i, r) in file.edges.into_iter().enumerate() {
        let f = |name: &str| format!("edges[{i}].{name}");
        let sa = map
            .slot(r.a)
            .map_err(|_| bad(f("a"), format!("no node with id {}", r.a)))?;
        let sb = map
            .slot(r.b)
            .map_err(|_| bad(f("b"), format!("no node with id {}", r.b)))?;
        if r.a >= r.b {
            return Err(bad(
                f("b"),
                format!("must be greater than a ({} vs {})", r.b, r.a),
            ));
        }
        if map.edge(r.a, r.b).is_some() {
            return Err(bad(f("a"), format!("duplicate edge {}-{}", r.a, r.b)));
        }
        if !(r.length_m.is_finite() && r.length_m >= 0.0) {
            return Err(bad(
                f("length_m"),
                format!("must be finite and >= 0, got {}", r.length_m),
            ));
        }
        if u64::from(r.attempts) < u64::from(r.successes) + u64::from(r.failures) {
            return Err(bad(
                f("attempts"),
                format!("{} is fewer than successes + failures", r.attempts),
            ));
        }
        let straight = map.pos[sa as usize].dist(map.pos[sb as usize]);
        let expected = Edge::cost_rule(r.length_m, straight, r.failures, r.successes, &map.config);
        if !(r.cost.is_finite() && (r.cost - expected).abs() <= 1e-9 * expected.max(1.0)) {
            return Err(bad(
                f("cost"),
                format!(
                    "{} does not follow the cost rule (expected {expected})",
                    r.cost
                ),
            ));
        }
        let mut e = Edge::new(r.a, r.b, r.length_m, straight, &map.config);
        e.attempts = r.attempts;
        e.successes = r.successes;
        e.failures = r.failures;
        e.traversable = r.traversable;
        e.cost = r.cost;
        map.push_edge(e, sa, sb);
    }
    for (i, [x, y]) in file.explored.into_iter().enumerate() {
        if !map.explored.insert_cell((x, y)) {
            return Err(bad(
                format!("explored[{i}]"),
                format!("duplicate cell [{x}, {y}]"),
            ));
        }
    }
    Ok(map)
}
