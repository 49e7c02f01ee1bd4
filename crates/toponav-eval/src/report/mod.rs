//! `REPORT.md`: our numbers laid out like the paper's Table I, with the
//! paper's figures beside them, marked as the paper's; the other
//! sections of REPORT.md are its submodules.

pub mod agreement;
pub mod arms;
pub mod barn;
pub mod claims;
pub mod faults;
pub mod full;
pub mod learning;
pub mod lifelong;
pub mod perception;
pub mod seeds;
pub mod teach;

use crate::results::ResultRow;
use serde_json::Value;
use std::fmt::Write;

/// The paper's Table I and II figures, shipped in the repository.
pub const PAPER_TABLES: &str = include_str!("../../../../assets/paper/tables.json");

fn paper_value(paper: &Value, metric: &str, method: &str, scenario: &str) -> Option<f64> {
    let idx = match scenario {
        "open" => 0,
        "features" => 1,
        "terrain" => 2,
        _ => return None,
    };
    paper
        .get("table1")?
        .get(metric)?
        .get(method)?
        .get(idx)?
        .as_f64()
}

fn fmt_opt(v: Option<f64>, scale: f64, digits: usize) -> String {
    v.map_or("—".into(), |x| format!("{:.*}", digits, x * scale))
}

fn fmt_ci(v: Option<[f64; 2]>, scale: f64, digits: usize) -> String {
    v.map_or(String::new(), |[a, b]| {
        format!(" [{:.*}, {:.*}]", digits, a * scale, digits, b * scale)
    })
}

/// The metrics of the tables: title, `ResultRow` field, display scale,
/// digits, and the key of the paper's figure (`""`: the paper has none).
pub(crate) const METRICS: [(&str, &str, f64, usize, &str); 7] = [
    (
        "Success rate (%)",
        "success_rate",
        100.0,
        0,
        "success_rate_pct",
    ),
    ("Navigation time (s)", "nav_time_s", 1.0, 1, "nav_time_s"),
    (
        "Trajectory length (m)",
        "trajectory_length_m",
        1.0,
        1,
        "trajectory_length_m",
    ),
    (
        "Exploration coverage (%)",
        "coverage",
        100.0,
        0,
        "coverage_pct",
    ),
    ("SPL", "spl", 1.0, 3, ""),
    (
        "Collisions per episode",
        "collisions_per_episode",
        1.0,
        2,
        "",
    ),
    (
        "Topological map size (nodes at the end)",
        "map_nodes",
        1.0,
        1,
        "",
    ),
];

/// The cell of metric `key` of `r`: the value and its 95 % interval.
pub(crate) fn cell(r: &ResultRow, key: &str, scale: f64, digits: usize) -> String {
    let (v, c) = match key {
        "success_rate" => (Some(r.success_rate), Some(r.success_rate_ci95)),
        "nav_time_s" => (r.nav_time_s, r.nav_time_s_ci95),
        "trajectory_length_m" => (r.trajectory_length_m, r.trajectory_length_m_ci95),
        "coverage" => (Some(r.coverage), r.coverage_ci95),
        "spl" => (Some(r.spl), r.spl_ci95),
        "map_nodes" => (r.map_nodes, None),
        _ => (
            Some(r.collisions_per_episode),
            r.collisions_per_episode_ci95,
        ),
    };
    format!("{}{}", fmt_opt(v, scale, digits), fmt_ci(c, scale, digits))
}

/// The header and separator rows of a table with a column per scenario,
/// and a *paper* column after each scenario for which `paper_col` holds.
pub(crate) fn table_head(scenarios: &[String], paper_col: impl Fn(&str) -> bool) -> String {
    let mut header = String::from("| Method |");
    let mut sep = String::from("|---|");
    for sc in scenarios {
        let _ = write!(header, " {sc} |");
        sep.push_str("---|");
        if paper_col(sc) {
            let _ = write!(header, " {sc} (*paper*) |");
            sep.push_str("---|");
        }
    }
    format!("{header}\n{sep}")
}

/// What each baseline is, with "inspired by" where a signature component
/// of its paper is simplified (the module headers in `toponav-nav` say
/// what is faithful and what is not).
const BASELINES: [(&str, &str); 10] = [
    ("dwa", "the Dynamic Window Approach (Fox et al. 1997), straight at the goal"),
    ("frontier", "frontier exploration after Yamauchi (1997), frontiers weighted toward the goal"),
    ("frontier-nearest", "Yamauchi's nearest-frontier rule (1997)"),
    ("topomap", "after Topomap (Bloechliger et al. 2018), on a 2D LiDAR grid instead of a visual-SLAM voxel map"),
    ("placenav", "inspired by PlaceNav (Suomela et al. 2024): its graph, forward-window filter and a place-recognition CNN trained offline on training worlds' camera frames (a small triplet-loss network, not CosPlace's ResNet), beside a LiDAR ring key"),
    ("placenav-features", "`placenav` recognising places by the LiDAR ring key and detector features instead of its learned descriptor (the component ablation)"),
    ("ving", "inspired by ViNG (Shah et al. 2021): its graph and a temporal-distance network trained offline on training worlds, on LiDAR rings, detector features and relative poses instead of image pairs"),
    ("ltvn", "inspired by LTVN (Wiyatno et al. 2022): its lifelong graph refinement, the same temporal-distance network as `ving`"),
    ("ving-ridge", "`ving` with a ridge head fitted on each world's own tour in place of the network (the component ablation)"),
    ("ltvn-ridge", "`ltvn` with the same ridge head (the component ablation)"),
];

/// The legend of the baselines in `methods` (empty when none is there).
fn methods_legend(methods: &[String]) -> String {
    let rows: Vec<String> = BASELINES
        .iter()
        .filter(|(m, _)| methods.iter().any(|x| x == m))
        .map(|(m, what)| format!("- `{m}`: {what}."))
        .collect();
    if rows.is_empty() {
        return String::new();
    }
    format!("Baselines:\n\n{}\n\n", rows.join("\n"))
}

/// Renders the report. `images` are relative paths of PNGs to embed.
pub fn render_report(
    rows: &[ResultRow],
    scenarios: &[String],
    methods: &[String],
    episodes: usize,
    images: &[(String, String)],
) -> String {
    render_report_with(rows, scenarios, methods, episodes, images, &[])
}

/// The paragraph above Table I on which worlds a run used: its first seed
/// and that seed's range, so that a run on validation or training seeds
/// never reads as one on the evaluation seeds.
pub fn seed_paragraph(seed: u64) -> String {
    use toponav_core::SeedRange;
    match SeedRange::of(seed) {
        Some(r) => format!(
            "Worlds from seed {seed} on: {} seeds ({}-{}){}.\n\n",
            r.name(),
            r.start(),
            r.end() - 1,
            if r == SeedRange::Evaluation {
                ""
            } else {
                "; numbers to report come from the evaluation seeds (2000000-2999999)"
            }
        ),
        None => format!("Worlds from seed {seed} on, outside the named seed ranges.\n\n"),
    }
}

/// [`render_report`] with `notes`, paragraphs placed right above Table I
/// (for example the information arm its numbers come from).
pub fn render_report_with(
    rows: &[ResultRow],
    scenarios: &[String],
    methods: &[String],
    episodes: usize,
    images: &[(String, String)],
    notes: &[String],
) -> String {
    let paper: Value = serde_json::from_str(PAPER_TABLES).unwrap_or(Value::Null);
    let mut s = String::new();
    let _ = writeln!(s, "# TopoNav evaluation report\n");
    let _ = writeln!(
        s,
        "{episodes} episodes per scenario and method (worlds x start/goal pairs). \
         Rates and coverage in percent, times in seconds, lengths in metres; times and lengths over \
         successful episodes, as in the paper. Brackets: 95 % intervals (Wilson for rates, bootstrap \
         for means). Every number below comes from this run (`results.json`, `episodes.csv`).\n"
    );
    let _ = writeln!(
        s,
        "Columns marked *paper* are the figures printed in the TopoNav paper (Table I), from its own \
         Unity and real-robot experiments: compare trends, not absolute seconds.\n"
    );
    if methods.iter().any(|m| m == "toponav") {
        let _ = writeln!(
            s,
            "`toponav` is the learned agent of the paper: the h-DQN meta-controller picks \
             subgoals from the topological map built from the CNN + CBAM detector's landmarks, \
             and the sub-controller drives to them with motion primitives through the DWA \
             safety shield. `toponav-heuristic` is the same agent with no learning: Algorithm 1 \
             as its meta-policy over exactly the learned agent's candidate slots (same map, \
             same CNN + CBAM detector) and the DWA as its controller.\n"
        );
    }
    s.push_str(&methods_legend(methods));
    for n in notes {
        s.push_str(n);
    }
    let _ = writeln!(s, "## Table I layout: methods across scenarios\n");
    for (title, key, scale, digits, paper_key) in METRICS {
        let _ = writeln!(s, "### {title}\n");
        let _ = writeln!(s, "{}", table_head(scenarios, |_| !paper_key.is_empty()));
        for m in methods {
            let mut line = format!("| {m} |");
            for sc in scenarios {
                let row = rows.iter().find(|r| &r.scenario == sc && &r.method == m);
                let text = row.map_or("not run".to_string(), |r| cell(r, key, scale, digits));
                let _ = write!(line, " {text} |");
                if !paper_key.is_empty() {
                    let p = paper_value(&paper, paper_key, m, sc);
                    let _ = write!(line, " {} |", p.map_or("—".into(), |v| format!("{v}")));
                }
            }
            let _ = writeln!(s, "{line}");
        }
        let _ = writeln!(s);
    }
    s.push_str(&crate::report::agreement::table2_section(
        rows, scenarios, &paper,
    ));
    s.push_str(&crate::report::agreement::agreement_section(
        rows, scenarios, &paper,
    ));
    if !images.is_empty() {
        let _ = writeln!(s, "## Example episodes\n");
        let _ = writeln!(
            s,
            "The first episode of every method in every scenario (world seed, pair 0): \
             trajectory, and for map-based methods the graph (dots nodes, lines edges, crosses \
             subgoals), like the paper's Fig. 2.\n"
        );
    }
    for (caption, path) in images {
        let _ = writeln!(s, "![{caption}]({path})\n");
    }
    s
}
