//! REPORT.md's "BARN" section (`toponav eval --benchmark barn`): every
//! method under the challenge's protocol and metric ([`crate::barn`]), the
//! challenge's published DWA beside it, success and metric against world
//! difficulty, and what our `dwa` against the published one says about the
//! simulator.

use crate::barn::{per_world, published_dwa, run_of, summarize, BarnRun, BarnSummary};
use crate::error::EvalError;
use crate::metrics::EpisodeRecord;
use crate::viz::plot::{LineChart, Series};
use std::fmt::Write as _;
use std::path::Path;
use toponav_sim::config::SimConfig;
use toponav_sim::scenario::{barn_sim_config, BarnDataset, BARN_OT_SPEED};

/// Difficulty bins of the report (worlds sorted by difficulty, equal counts).
pub const DIFFICULTY_BINS: usize = 5;
/// The metric plot's file name, beside REPORT.md.
pub const DIFFICULTY_PNG: &str = "barn_difficulty.png";
/// The success plot's file name, beside REPORT.md.
pub const SUCCESS_PNG: &str = "barn_success.png";

/// The row of our `dwa` at the limits of the challenge's move_base DWA,
/// which the BARN evaluation adds when `dwa` runs.
pub const DWA_AT_MOVE_BASE_LIMITS: &str = "dwa-move-base-limits";
/// The challenge's move_base DWA `max_vel_x`, m/s (its
/// `base_local_planner_params.yaml`).
pub const MOVE_BASE_V_MAX: f64 = 0.5;
/// The challenge's move_base DWA `max_vel_theta`, rad/s.
pub const MOVE_BASE_W_MAX: f64 = 1.57;
/// Suffix of a fine-tuned row's name (`toponav-barn-ft`).
pub const FINE_TUNED_SUFFIX: &str = "-barn-ft";
/// The row of the challenge's published DWA run.
pub const PUBLISHED_ROW: &str = "move_base DWA (published)";

/// Whether a row goes into the plots (ten colours at most, so not every
/// method): the learned `toponav` and its fine-tuned row, Algorithm 1, the
/// map-based baselines, both DWA rows and the published run.
fn plotted(row: &str) -> bool {
    row.ends_with(FINE_TUNED_SUFFIX)
        || row == PUBLISHED_ROW
        || [
            "toponav",
            "toponav-heuristic",
            "topomap",
            "frontier",
            "dwa",
            DWA_AT_MOVE_BASE_LIMITS,
        ]
        .contains(&row)
}

/// What the section is built from.
pub struct BarnReportInput<'a> {
    /// Every episode of the BARN evaluation.
    pub records: &'a [EpisodeRecord],
    /// Methods in report order.
    pub methods: &'a [String],
    /// First world seed (world seed = seed + BARN index).
    pub seed: u64,
    /// Runs per world.
    pub runs: usize,
    /// Rows that are a learned method with fine-tuned weights: (row,
    /// method, weights folder).
    pub fine_tuned: &'a [(String, String, String)],
}

/// The summary rows: one per method, then the published DWA.
pub fn summaries(input: &BarnReportInput<'_>) -> Vec<(String, BarnSummary)> {
    let d = BarnDataset::embedded();
    let ot = |w: usize| d.optimal_time_s(w);
    let mut out: Vec<(String, BarnSummary)> = input
        .methods
        .iter()
        .map(|m| (m.clone(), summarize(&runs_of(input, m), &ot)))
        .collect();
    let published = published_on(&plan_worlds(input));
    if !published.is_empty() {
        out.push((PUBLISHED_ROW.into(), summarize(&published, &ot)));
    }
    out
}

/// The BARN worlds of the evaluation, ascending.
fn plan_worlds(input: &BarnReportInput<'_>) -> Vec<usize> {
    let mut worlds: Vec<usize> = input
        .records
        .iter()
        .map(|r| run_of(r, input.seed).world)
        .collect();
    worlds.sort_unstable();
    worlds.dedup();
    worlds
}

/// The published run on `worlds` only (all 50 for the default test set),
/// so that both sides average over the same worlds.
fn published_on(worlds: &[usize]) -> Vec<BarnRun> {
    published_dwa()
        .into_iter()
        .filter(|r| worlds.binary_search(&r.world).is_ok())
        .collect()
}

fn runs_of(input: &BarnReportInput<'_>, method: &str) -> Vec<BarnRun> {
    input
        .records
        .iter()
        .filter(|r| r.method == method)
        .map(|r| run_of(r, input.seed))
        .collect()
}

fn pct(x: f64) -> String {
    format!("{:.1} %", 100.0 * x)
}

/// A summary's cells after the name: `| success | collision | timeout |
/// metric [CI] | time of successes |`.
fn cells(r: &BarnSummary, with_ci: bool) -> String {
    let ci = r
        .metric_ci95
        .filter(|_| with_ci)
        .map_or(String::new(), |c| format!(" [{:.3}, {:.3}]", c[0], c[1]));
    format!(
        "| {} | {} | {} | {:.3}{ci} | {} |",
        pct(r.success),
        pct(r.collision),
        pct(r.timeout),
        r.metric,
        success_time(r)
    )
}

fn success_time(r: &BarnSummary) -> String {
    r.success_time_s.map_or("—".into(), |t| format!("{t:.1} s"))
}

/// The section, and its plot written into `dir`.
pub fn barn_section(input: &BarnReportInput<'_>, dir: &Path) -> Result<String, EvalError> {
    let rows = summaries(input);
    let worlds = plan_worlds(input);
    // The protocol's values, from the function that sets them.
    let p = barn_sim_config(&SimConfig::default());
    let mut s = String::from("## BARN\n\n");
    let _ = writeln!(
        s,
        "The BARN dataset (Perille et al., SSRR 2020) under the ICRA BARN Navigation \
         Challenge's protocol: {} worlds x {} runs per method (runs differ in sensor noise \
         and the agents' randomness; world seed = {} + BARN index). The robot starts at \
         (-2, 3) facing +y, the goal is 10 m ahead in the odometry frame, success is \
         ending within {} m of it, a collision ends the run, the limit is {} s. The robot \
         is a disk of the Jackal's half width ({} m) at the Jackal's {} m/s and {} rad/s, \
         with the challenge's {}-degree, {}-beam LiDAR (`barn_sim_config`). Metric = \
         success x OT / clip(time, 2 OT, 8 OT), OT = the world's reference path at {} m/s \
         (at most 0.5); every figure is the mean over worlds of the per-world mean. The \
         learned methods' own rows run **zero-shot**: the shipped weights, trained on our \
         20 m scenarios at {} m/s, untouched.\n",
        worlds.len(),
        input.runs,
        input.seed,
        p.episode.goal_radius,
        p.episode.min_time_limit_s,
        p.robot.limits.radius,
        p.robot.limits.v_max,
        p.robot.limits.w_max,
        p.lidar.fov_deg,
        p.lidar.beams,
        BARN_OT_SPEED,
        SimConfig::default().robot.limits.v_max,
    );
    for (row, method, dir) in input.fine_tuned {
        let _ = writeln!(
            s,
            "`{row}` is `{method}` **fine-tuned on BARN** (weights `{dir}`, from `toponav train \
             --benchmark barn`: training and validation worlds outside the test set; see its \
             `weights.json`).\n"
        );
    }
    s.push_str(
        "| method | success | collision | timeout | metric [95 % CI, worlds resampled] | \
         time of successes |\n|---|---|---|---|---|---|\n",
    );
    for (m, r) in &rows {
        let name = if m == PUBLISHED_ROW {
            format!("*{m}*")
        } else {
            format!("`{m}`")
        };
        let _ = writeln!(s, "| {name} {}", cells(r, true));
    }
    if let Some((_, p)) = rows.iter().find(|r| r.0 == PUBLISHED_ROW) {
        let _ = write!(
            s,
            "\nThe published row is the challenge's own run of ROS `move_base` with the DWA \
             local planner (`assets/barn/dwa_out.txt`, 50 test worlds x 10 runs; here the {} \
             of them in this plan), **run in Gazebo** with its physics, the Jackal's full \
             body and a different controller stack (costmaps with a 0.1 m footprint padding \
             and 0.3 m inflation, at most {MOVE_BASE_V_MAX} m/s and {MOVE_BASE_W_MAX} \
             rad/s), scored by our scorer. The challenge's README quotes success 0.88, \
             collision 0.048, timeout 0.072, metric 0.1693 for DWA, from another run.\n\n",
            p.worlds
        );
    } else {
        s.push_str("\nNone of these worlds is in the challenge's published DWA run.\n\n");
    }
    s.push_str(&difficulty_part(input, &worlds, dir)?);
    s.push_str(&fidelity_part(&rows));
    s.push_str(
        "\n**Published learning-based results.** The challenge repository names LfH, APPLR \
         and an end-to-end policy as learning-based stacks (its branches), but their \
         READMEs repeat the DWA template figures rather than results, and the score \
         tables of the challenge reports (Xiao et al., IEEE RA-M 2022, arXiv 2208.10473; \
         2023, arXiv 2308.03205; 2024, arXiv 2407.01862) could not be read from this \
         machine, so none is cited here. Scores before 2024 also used clip(time, 4 OT, \
         8 OT) (at most 0.25) and are not comparable with this metric.\n\n",
    );
    if input.fine_tuned.is_empty() {
        s.push_str(
            "**No fine-tuned row.** The learned methods ran zero-shot only; fine-tune with \
             `toponav train --benchmark barn --init assets/hdqn/METHOD` and add the row with \
             `--fine-tuned METHOD=OUT/weights`.\n\n",
        );
    }
    Ok(s)
}

/// Success and metric per difficulty bin, and the plot.
fn difficulty_part(
    input: &BarnReportInput<'_>,
    worlds: &[usize],
    dir: &Path,
) -> Result<String, EvalError> {
    let d = BarnDataset::embedded();
    // Easiest (most room around the path) first.
    let mut by_room: Vec<(usize, f64)> = worlds
        .iter()
        .map(|&w| (w, d.closest_obstacle_m(w)))
        .collect();
    by_room.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    let bins = DIFFICULTY_BINS.min(by_room.len()).max(1);
    let bin_of = |rank: usize| rank * bins / by_room.len().max(1);
    let mut s = format!(
        "### Against difficulty\n\nDifficulty: Perille et al.'s \"distance to closest \
         obstacle\", the mean over the reference path's cells of the distance to the \
         nearest cylinder's surface (less room is harder; `BarnDataset::closest_obstacle_m`). \
         The {} worlds, sorted by it, in {bins} bins of equal size, easiest first. Cells: \
         success % / metric.\n\n| method |",
        by_room.len()
    );
    let mut ranges = Vec::new();
    for b in 0..bins {
        let members: Vec<f64> = by_room
            .iter()
            .enumerate()
            .filter(|(k, _)| bin_of(*k) == b)
            .map(|(_, x)| x.1)
            .collect();
        let hi = members.first().copied().unwrap_or(f64::NAN);
        let lo = members.last().copied().unwrap_or(f64::NAN);
        ranges.push(format!("{lo:.2}-{hi:.2} m"));
    }
    for (b, r) in ranges.iter().enumerate() {
        let _ = write!(s, " {} ({r}) |", b + 1);
    }
    s.push_str("\n|---|");
    s.push_str(&"---|".repeat(bins));
    s.push('\n');
    let ot = |w: usize| d.optimal_time_s(w);
    let rank: std::collections::HashMap<usize, usize> =
        by_room.iter().enumerate().map(|(k, x)| (x.0, k)).collect();
    let x_label = "difficulty bin (1 = most room around the reference path)";
    let mut success_chart = LineChart::new(
        "BARN: success against difficulty",
        x_label,
        "success rate (mean over worlds)",
    );
    let mut metric_chart = LineChart::new(
        "BARN: metric against difficulty",
        x_label,
        "metric (mean over worlds)",
    );
    let mut lines: Vec<(String, Vec<BarnRun>)> = input
        .methods
        .iter()
        .map(|m| (format!("`{m}`"), runs_of(input, m)))
        .collect();
    let published = published_on(worlds);
    if !published.is_empty() {
        lines.push((format!("*{PUBLISHED_ROW}*"), published));
    }
    for (name, runs) in &lines {
        let pw = per_world(runs, &ot);
        let _ = write!(s, "| {name} |");
        let (mut pts, mut spts) = (Vec::new(), Vec::new());
        for b in 0..bins {
            let v: Vec<[f64; 4]> = pw
                .iter()
                .filter(|(w, _)| rank.get(w).is_some_and(|&k| bin_of(k) == b))
                .map(|(_, v)| *v)
                .collect();
            let succ = crate::stats::mean(&v.iter().map(|x| x[0]).collect::<Vec<_>>());
            let metric = crate::stats::mean(&v.iter().map(|x| x[3]).collect::<Vec<_>>());
            let _ = write!(s, " {:.0} / {metric:.3} |", 100.0 * succ);
            if metric.is_finite() {
                pts.push(((b + 1) as f64, metric));
                spts.push(((b + 1) as f64, succ));
            }
        }
        s.push('\n');
        let plain = name.trim_matches(|c| c == '`' || c == '*');
        if plotted(plain) {
            metric_chart.series.push(Series::new(plain, pts));
            success_chart.series.push(Series::new(plain, spts));
        }
    }
    success_chart.to_png(&dir.join(SUCCESS_PNG))?;
    metric_chart.to_png(&dir.join(DIFFICULTY_PNG))?;
    let _ = writeln!(
        s,
        "\n![BARN success against difficulty]({SUCCESS_PNG})\n\n\
         ![BARN metric against difficulty]({DIFFICULTY_PNG})\n\n\
         (The plots show the learned `toponav` rows, `toponav-heuristic`, `topomap`, \
         `frontier`, both `dwa` rows and the published DWA; the table has every method.)\n"
    );
    Ok(s)
}

/// What the success gap (points) and collision gap (fraction) say.
fn verdict(gap: f64, collision_gap: f64) -> &'static str {
    if gap.abs() <= 5.0 && collision_gap <= 0.0 {
        "So, at equal limits, success here is level with Gazebo's (within 5 points), \
         collisions are rarer and runs faster: read our BARN metrics as an upper bound on \
         what a method would score in the challenge's simulator, and its success rates as \
         comparable."
    } else if gap > 0.0 {
        "So our BARN figures are kinder than Gazebo's for the same planner: read them as an \
         upper bound for what a method would score in the challenge's simulator."
    } else {
        "So our BARN figures are harsher than Gazebo's for the same planner: read them as a \
         lower bound for what a method would score in the challenge's simulator."
    }
}

/// Our `dwa` (at the Jackal's limits and at move_base's) against the
/// published DWA, in words, with the numbers.
fn fidelity_part(rows: &[(String, BarnSummary)]) -> String {
    let find = |f: &dyn Fn(&str) -> bool| rows.iter().find(|r| f(&r.0)).map(|r| &r.1);
    let ours = find(&|m| m == "dwa");
    let capped = find(&|m| m == DWA_AT_MOVE_BASE_LIMITS);
    let theirs = find(&|m| m == PUBLISHED_ROW);
    let (Some(o), Some(t)) = (ours, theirs) else {
        return "### Simulator fidelity\n\nRun with `--methods dwa,...` to compare our `dwa` \
                with the published DWA.\n\n"
            .into();
    };
    let time = success_time;
    let line = |name: &str, s: &BarnSummary| format!("| {name} {}\n", cells(s, false));
    let p = barn_sim_config(&SimConfig::default());
    let mut out = String::from(
        "### Simulator fidelity: our `dwa` against the published DWA\n\n\
         | DWA | success | collision | timeout | metric | time of successes |\n\
         |---|---|---|---|---|---|\n",
    );
    out.push_str(&line(
        &format!(
            "ours, at the Jackal's {} m/s, {} rad/s (`dwa`)",
            p.robot.limits.v_max, p.robot.limits.w_max
        ),
        o,
    ));
    let cmp = capped.unwrap_or(o);
    if let Some(c) = capped {
        out.push_str(&line(
            &format!(
                "ours, at move_base's {MOVE_BASE_V_MAX} m/s, {MOVE_BASE_W_MAX} rad/s \
                 (`{DWA_AT_MOVE_BASE_LIMITS}`)"
            ),
            c,
        ));
    }
    out.push_str(&line("move_base + DWA in Gazebo (published)", t));
    let gap = 100.0 * (cmp.success - t.success);
    let _ = write!(
        out,
        "\nAt the same speed limits our DWA succeeds {:.1} points {} than the published \
         one, and collides in {} of runs against {}. The two share the idea (sampled \
         velocities scored by heading, clearance and speed) but not the system, so the gap \
         measures our simulator and our stack together:\n\
         - **body:** ours is a {} m disk that needs only the gap it fits; move_base \
         plans on a costmap with a padded rectangular footprint (0.42 x 0.33 m + 0.1 m) \
         and 0.3 m inflation, which can close or narrow BARN's 0.45 m gaps (a likely \
         cause of its collisions and detours; we have not run it to check);\n\
         - **physics:** ours is kinematic (commands are followed within the acceleration \
         limits, no wheel slip, contact stops the robot at once); in Gazebo the \
         skid-steer Jackal slips in turns and its corners brush cylinders in places our \
         disk clears;\n\
         - **planning:** move_base adds a global planner, recovery behaviours and \
         oscillation resets, which cost time (its successes take {}, ours at the same \
         limits {});\n\
         - **speed:** at the Jackal's own {} m/s our `dwa` finishes in {}, which the \
         metric rewards (it saturates at 2 OT, about 1 m/s along the reference path).\n\n\
         {}\n",
        gap.abs(),
        if gap >= 0.0 {
            "more often"
        } else {
            "less often"
        },
        pct(cmp.collision),
        pct(t.collision),
        p.robot.limits.radius,
        time(t),
        time(cmp),
        p.robot.limits.v_max,
        time(o),
        verdict(gap, cmp.collision - t.collision),
    );
    out
}
