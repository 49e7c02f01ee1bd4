//! User worlds described in TOML (`--world FILE.toml`).
//!
//! ```toml
//! name = "yard"
//! size = [20.0, 15.0]                  # arena, metres, from (0, 0)
//! [[circle]]                           # tree, rock or object
//! center = [5.0, 5.0]
//! radius = 0.3
//! class = "tree"                       # tree | rock | structure | object | wall
//! [[rectangle]]
//! center = [10.0, 8.0]
//! half_extents = [1.0, 2.0]
//! yaw = 0.3                            # radians
//! class = "structure"
//! [[polygon]]
//! vertices = [[1.0, 1.0], [2.0, 1.0], [1.5, 2.0]]
//! class = "rock"
//! [[wall]]
//! from = [0.0, 10.0]
//! to = [8.0, 10.0]
//! thickness = 0.2
//! [[hill]]
//! center = [15.0, 5.0]
//! height = 1.5
//! sigma = 2.0
//! [[pair]]                             # optional; sampled when absent
//! start = [2.0, 2.0, 0.0]              # x, y metres, heading radians
//! goal = [18.0, 13.0]
//! ```

use super::{assign_pairs, sample_pairs, WorldBuilder};
use crate::config::SimConfig;
use crate::error::SimError;
use crate::world::{Hill, ObjectClass, World};
use rand::SeedableRng;
use serde::Deserialize;
use std::path::Path;
use toponav_core::{Pose2, Vec2};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct WorldFile {
    #[serde(default)]
    name: Option<String>,
    #[serde(deserialize_with = "exact")]
    size: [f64; 2],
    #[serde(default)]
    circle: Vec<CircleSpec>,
    #[serde(default)]
    rectangle: Vec<RectSpec>,
    #[serde(default)]
    polygon: Vec<PolySpec>,
    #[serde(default)]
    wall: Vec<WallSpec>,
    #[serde(default)]
    hill: Vec<HillSpec>,
    #[serde(default)]
    pair: Vec<PairSpec>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CircleSpec {
    #[serde(deserialize_with = "exact")]
    center: [f64; 2],
    radius: f64,
    #[serde(default = "default_class")]
    class: ObjectClass,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RectSpec {
    #[serde(deserialize_with = "exact")]
    center: [f64; 2],
    #[serde(deserialize_with = "exact")]
    half_extents: [f64; 2],
    #[serde(default)]
    yaw: f64,
    #[serde(default = "default_structure")]
    class: ObjectClass,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PolySpec {
    #[serde(deserialize_with = "exact_points")]
    vertices: Vec<[f64; 2]>,
    #[serde(default = "default_structure")]
    class: ObjectClass,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct WallSpec {
    #[serde(deserialize_with = "exact")]
    from: [f64; 2],
    #[serde(deserialize_with = "exact")]
    to: [f64; 2],
    #[serde(default = "default_thickness")]
    thickness: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct HillSpec {
    #[serde(deserialize_with = "exact")]
    center: [f64; 2],
    height: f64,
    sigma: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PairSpec {
    #[serde(deserialize_with = "exact")]
    start: [f64; 3],
    #[serde(deserialize_with = "exact")]
    goal: [f64; 2],
}

use toponav_core::exact::exact_array as exact;

/// A list of `[x, y]` points, each of exactly two numbers.
fn exact_points<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<[f64; 2]>, D::Error> {
    toponav_core::exact::exact_rows(d, "point", "[x, y]")
}

/// Largest `|height|` of a hill, metres.
const MAX_HILL_HEIGHT_M: f64 = 100.0;
/// Smallest hill `sigma`, metres.
const MIN_HILL_SIGMA_M: f64 = 0.01;

fn default_class() -> ObjectClass {
    ObjectClass::Object
}
fn default_structure() -> ObjectClass {
    ObjectClass::Structure
}
fn default_thickness() -> f64 {
    0.2
}

fn v(a: [f64; 2]) -> Vec2 {
    Vec2::new(a[0], a[1])
}

/// Loads a world file; `seed` drives appearance sampling and, when the file
/// lists no pairs, start/goal sampling.
pub fn load_world_file(path: &Path, cfg: &SimConfig, seed: u64) -> Result<World, SimError> {
    let err = |message: String| SimError::WorldFile {
        path: path.to_path_buf(),
        message,
    };
    let text =
        toponav_core::fsutil::read_regular_string(path, toponav_core::fsutil::MAX_TEXT_BYTES)
            .map_err(|e| err(format!("cannot read: {e}")))?;
    let f: WorldFile = toponav_core::parse::from_toml(&text).map_err(err)?;
    let finite = |xs: &[f64], field: &str| -> Result<(), SimError> {
        if xs.iter().all(|x| x.is_finite()) {
            Ok(())
        } else {
            Err(err(format!("{field}: values must be finite numbers")))
        }
    };
    finite(&f.size, "size")?;
    if !(f.size[0] >= 2.0 && f.size[1] >= 2.0 && f.size[0] <= 2000.0 && f.size[1] <= 2000.0) {
        return Err(err(format!(
            "size: each side must be in [2, 2000] m, got {:?}",
            f.size
        )));
    }
    // Every shape lies in the arena; sizes are at most the arena's longer side.
    let side = f.size[0].max(f.size[1]);
    let inside = |p: &[f64; 2], field: &str| -> Result<(), SimError> {
        if (0.0..=f.size[0]).contains(&p[0]) && (0.0..=f.size[1]).contains(&p[1]) {
            Ok(())
        } else {
            Err(err(format!(
                "{field}: {p:?} lies outside the arena [0, {}] x [0, {}] m",
                f.size[0], f.size[1]
            )))
        }
    };
    let length = |x: f64, field: &str| -> Result<(), SimError> {
        if x.is_finite() && x > 0.0 && x <= side {
            Ok(())
        } else {
            Err(err(format!(
                "{field}: must be > 0 and at most the arena side {side} m, got {x}"
            )))
        }
    };
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut b = WorldBuilder::square(1.0);
    b.max = v(f.size);
    for (i, c) in f.circle.iter().enumerate() {
        finite(&c.center, &format!("circle[{i}].center"))?;
        inside(&c.center, &format!("circle[{i}].center"))?;
        if !(c.radius.is_finite() && c.radius > 0.0) {
            return Err(err(format!(
                "circle[{i}].radius: must be > 0, got {}",
                c.radius
            )));
        }
        length(c.radius, &format!("circle[{i}].radius"))?;
        b.circle_of(&mut rng, v(c.center), c.radius, c.class);
    }
    for (i, r) in f.rectangle.iter().enumerate() {
        finite(&r.center, &format!("rectangle[{i}].center"))?;
        if !(r.half_extents.iter().all(|h| h.is_finite() && *h > 0.0) && r.yaw.is_finite()) {
            return Err(err(format!(
                "rectangle[{i}]: half_extents must be > 0 and yaw finite"
            )));
        }
        inside(&r.center, &format!("rectangle[{i}].center"))?;
        for (k, h) in r.half_extents.iter().enumerate() {
            length(*h, &format!("rectangle[{i}].half_extents[{k}]"))?;
        }
        b.rect_of(
            &mut rng,
            v(r.center),
            r.half_extents[0],
            r.half_extents[1],
            r.yaw,
            r.class,
        );
    }
    for (i, p) in f.polygon.iter().enumerate() {
        let nv = p.vertices.len();
        if !(3..=super::MAX_POLYGON_VERTICES).contains(&nv) {
            return Err(err(format!(
                "polygon[{i}].vertices: need 3 to {} vertices, got {nv}",
                super::MAX_POLYGON_VERTICES
            )));
        }
        for (j, q) in p.vertices.iter().enumerate() {
            finite(q, &format!("polygon[{i}].vertices[{j}]"))?;
            inside(q, &format!("polygon[{i}].vertices[{j}]"))?;
        }
        let outline: Vec<Vec2> = p.vertices.iter().map(|&q| v(q)).collect();
        if let Some((e1, e2)) = super::first_crossing(&outline) {
            let next = (e1 + 1) % nv;
            if outline[e1] == outline[next] {
                return Err(err(format!(
                    "polygon[{i}].vertices: vertices {e1} and {next} are the same point (the \
                     outline closes by itself: do not repeat the first vertex at the end)"
                )));
            }
            return Err(err(format!(
                "polygon[{i}].vertices: edges {e1} and {e2} cross or touch (edge k runs \
                 from vertex k to the next); the outline must be simple"
            )));
        }
        let a = super::sample_appearance(&mut rng, p.class);
        b.polygon(p.vertices.iter().map(|&q| v(q)).collect(), a);
    }
    for (i, w) in f.wall.iter().enumerate() {
        finite(&w.from, &format!("wall[{i}].from"))?;
        finite(&w.to, &format!("wall[{i}].to"))?;
        if !(w.thickness.is_finite() && w.thickness > 0.0) || v(w.from).dist(v(w.to)) <= 0.0 {
            return Err(err(format!(
                "wall[{i}]: thickness must be > 0 and from != to"
            )));
        }
        inside(&w.from, &format!("wall[{i}].from"))?;
        inside(&w.to, &format!("wall[{i}].to"))?;
        length(w.thickness, &format!("wall[{i}].thickness"))?;
        b.wall(v(w.from), v(w.to), w.thickness);
    }
    for (i, h) in f.hill.iter().enumerate() {
        finite(&h.center, &format!("hill[{i}].center"))?;
        if !(h.height.is_finite() && h.sigma.is_finite() && h.sigma > 0.0) {
            return Err(err(format!(
                "hill[{i}]: height must be finite and sigma > 0"
            )));
        }
        inside(&h.center, &format!("hill[{i}].center"))?;
        if h.height.abs() > MAX_HILL_HEIGHT_M {
            return Err(err(format!(
                "hill[{i}].height: must be within +-{MAX_HILL_HEIGHT_M} m, got {:?}",
                h.height
            )));
        }
        if !(MIN_HILL_SIGMA_M..=2.0 * side).contains(&h.sigma) {
            return Err(err(format!(
                "hill[{i}].sigma: must be in [{MIN_HILL_SIGMA_M}, {}] m, got {}",
                2.0 * side,
                h.sigma
            )));
        }
        b.hill(Hill {
            center: v(h.center),
            height: h.height,
            sigma: h.sigma,
        });
    }
    let name = f.name.clone().unwrap_or_else(|| {
        path.file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default()
    });
    let mut world = b.build(name, 0.25, cfg.robot.max_slope);
    if f.pair.is_empty() {
        let mut prng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0xA5A5_A5A5);
        world.pairs = sample_pairs(&world, cfg, &mut prng, cfg.scenario.pairs_per_world)
            .map_err(|e| err(e.to_string()))?;
    } else {
        let mut pairs = Vec::new();
        for (i, p) in f.pair.iter().enumerate() {
            finite(&p.start, &format!("pair[{i}].start"))?;
            finite(&p.goal, &format!("pair[{i}].goal"))?;
            pairs.push((Pose2::new(p.start[0], p.start[1], p.start[2]), v(p.goal)));
        }
        world.pairs = assign_pairs(&world, cfg, &pairs).map_err(|e| err(e.to_string()))?;
    }
    Ok(world)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn load_text(name: &str, text: &str) -> Result<World, SimError> {
        let dir = std::env::temp_dir().join(format!("toponav-worldfile-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        load_world_file(&p, &SimConfig::default(), 1)
    }

    #[test]
    fn out_of_range_shapes_and_long_arrays_are_refused_naming_the_field() {
        for (name, text, field) in [
            ("size3.toml", "size = [20.0, 20.0, 5.0]\n", "expected an array of 2 numbers"),
            (
                "far.toml",
                "size = [20.0, 20.0]\n[[circle]]\ncenter = [1e15, 5.0]\nradius = 0.5\n",
                "circle[0].center",
            ),
            (
                "big.toml",
                "size = [20.0, 20.0]\n[[circle]]\ncenter = [5.0, 5.0]\nradius = 1e12\n",
                "circle[0].radius",
            ),
            (
                "hill.toml",
                "size = [20.0, 20.0]\n[[hill]]\ncenter = [5.0, 5.0]\nheight = 1e300\nsigma = 2.0\n",
                "hill[0].height",
            ),
            (
                "pt.toml",
                "size = [20.0, 20.0]\n[[polygon]]\nvertices = [[1.0, 1.0], [2.0, 1.0, 7.0], [1.5, 2.0]]\n",
                "point 1",
            ),
        ] {
            let e = load_text(name, text).unwrap_err().to_string();
            assert!(e.contains(name) && e.contains(field), "{name}: {e}");
        }
    }
}
