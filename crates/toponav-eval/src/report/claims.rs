//! The REPORT.md section "Claims": each claim of the paper, the command that
//! tests it, where our setup deviates from the paper's, and the verdict of
//! this run, generated from the episodes (no number typed in).
//!
//! Differences between TopoNav and another method are paired by episode
//! (scenario, world seed, start/goal pair) and their 95 % intervals come
//! from a bootstrap that resamples *worlds*, not episodes: the episodes of
//! one world share its layout and are not independent, so an interval over
//! episodes would be too narrow. A difference counts as "behind" only when
//! its whole interval lies below zero ("not significantly behind"
//! otherwise).

use crate::metrics::EpisodeRecord;
use crate::stats::stable_hash;
use rand::{Rng, SeedableRng};
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// Bootstrap draws of the world-clustered intervals.
const RESAMPLES: usize = 4_000;

/// A paired difference `a - b` of one metric with its world-clustered
/// 95 % interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Diff {
    /// Mean over the paired episodes.
    pub mean: f64,
    /// 2.5 % and 97.5 % quantiles of the world bootstrap.
    pub ci: [f64; 2],
}

/// Per world seed, the paired per-episode differences `f(a) - f(b)` in `sc`.
fn paired(
    records: &[EpisodeRecord],
    sc: &str,
    a: &str,
    b: &str,
    f: fn(&EpisodeRecord) -> f64,
) -> BTreeMap<u64, Vec<f64>> {
    let key = |m: &str| -> BTreeMap<(u64, usize), f64> {
        records
            .iter()
            .filter(|r| r.scenario == sc && r.method == m)
            .map(|r| ((r.world_seed, r.pair), f(r)))
            .collect()
    };
    let (ka, kb) = (key(a), key(b));
    let mut out: BTreeMap<u64, Vec<f64>> = BTreeMap::new();
    for (k, va) in &ka {
        if let Some(vb) = kb.get(k) {
            out.entry(k.0).or_default().push(va - vb);
        }
    }
    out
}

/// The paired difference `a - b` of `f` in `sc`, with a bootstrap over
/// worlds; `None` when no episode pairs up.
pub fn world_diff(
    records: &[EpisodeRecord],
    sc: &str,
    a: &str,
    b: &str,
    f: fn(&EpisodeRecord) -> f64,
) -> Option<Diff> {
    let worlds: Vec<Vec<f64>> = paired(records, sc, a, b, f).into_values().collect();
    let n: usize = worlds.iter().map(Vec::len).sum();
    if n == 0 {
        return None;
    }
    let mean = worlds.iter().flatten().sum::<f64>() / n as f64;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(stable_hash(&format!("{sc}/{a}/{b}")));
    let mut draws: Vec<f64> = (0..RESAMPLES)
        .map(|_| {
            let (mut s, mut k) = (0.0, 0usize);
            for _ in 0..worlds.len() {
                let w = &worlds[rng.random_range(0..worlds.len())];
                s += w.iter().sum::<f64>();
                k += w.len();
            }
            s / k.max(1) as f64
        })
        .collect();
    draws.sort_by(f64::total_cmp);
    let q = |p: f64| draws[((p * (RESAMPLES - 1) as f64).round() as usize).min(RESAMPLES - 1)];
    Some(Diff {
        mean,
        ci: [q(0.025), q(0.975)],
    })
}

/// 1 for a success, else 0 (a metric for [`world_diff`]).
pub(crate) fn success(r: &EpisodeRecord) -> f64 {
    r.success as u8 as f64
}

/// The episode's SPL (a metric for [`world_diff`]).
pub(crate) fn spl(r: &EpisodeRecord) -> f64 {
    r.spl()
}

fn fmt(d: &Diff, pct: bool) -> String {
    let k = if pct { 100.0 } else { 1.0 };
    let dg = if pct { 0 } else { 2 };
    format!(
        "{:+.dg$} [{:+.dg$}, {:+.dg$}]",
        d.mean * k,
        d.ci[0] * k,
        d.ci[1] * k
    )
}

/// `ours` against `other` in every scenario: success (points) and SPL
/// differences; and whether it is ahead in success or SPL everywhere,
/// and never significantly behind in either.
fn versus(
    records: &[EpisodeRecord],
    scenarios: &[String],
    ours: &str,
    other: &str,
) -> Option<(String, bool, bool)> {
    let mut cells = Vec::new();
    let (mut ahead_all, mut never_behind) = (true, true);
    for sc in scenarios {
        let s = world_diff(records, sc, ours, other, success)?;
        let p = world_diff(records, sc, ours, other, spl)?;
        ahead_all &= s.mean > 0.0 || p.mean > 0.0;
        never_behind &= s.ci[1] >= 0.0 && p.ci[1] >= 0.0;
        cells.push(format!(
            "{sc}: {} pts, SPL {}",
            fmt(&s, true),
            fmt(&p, false)
        ));
    }
    Some((cells.join("; "), ahead_all, never_behind))
}

/// The "Claims" section (empty without `toponav` episodes).
pub fn claims_section(records: &[EpisodeRecord], scenarios: &[String]) -> String {
    if !records.iter().any(|r| r.method == "toponav") {
        return String::new();
    }
    let mut s = String::from("## Claims\n\n");
    s.push_str(
        "Each claim of the paper, tested on this run. Differences are `toponav` (in the rows of the opt-in grid variant, `toponav-grid`) minus the \
         other method, paired by episode; brackets are 95 % intervals from a bootstrap over \
         worlds (episodes of one world are not independent). Command: `toponav eval` (the \
         default plan; evaluation seeds). Setup deviations common to all rows: our seeded \
         2D/2.5D simulator instead of the paper's Unity worlds and Jackal robot, 20 m arenas, \
         our own implementations of every baseline (module headers say what is simplified).\n\n",
    );
    s.push_str("| claim | deviation | result | verdict |\n|---|---|---|---|\n");
    let mut line = |claim: &str, dev: &str, other: &str, rule: &str| {
        claim_row(
            &mut s,
            records,
            scenarios,
            ["toponav", other],
            claim,
            dev,
            rule,
        );
    };
    line(
        "Learning helps: the learned meta-controller beats Algorithm 1 on identical candidates",
        "`toponav-heuristic` is Algorithm 1 and the DWA over exactly the learned agent's slots and detector",
        "toponav-heuristic",
        "ahead",
    );
    line(
        "The topological map helps (Table II, w/o Topo Map)",
        "ablations in all three scenarios (the paper: Scenario 1)",
        "toponav-no-map",
        "ahead",
    );
    line(
        "The hierarchy helps (Table II, w/o Hierarchy)",
        "the flat ablation optimises the identical task reward",
        "toponav-no-hierarchy",
        "ahead",
    );
    line(
        "Attention helps (Table II, w/o Attention)",
        "the detector trained without CBAM",
        "toponav-no-attention",
        "ahead",
    );
    line(
        "Shaped hierarchical learning beats sparse-reward DQN",
        "`dqn`: flat, extrinsic reward only",
        "dqn",
        "ahead",
    );
    for b in ["placenav", "topomap", "ving", "ltvn", "frontier"] {
        line(
            &format!("TopoNav beats `{b}` (Table I)"),
            "baseline built here from its paper's mechanism",
            b,
            "not_behind",
        );
    }
    grid_rows(&mut s, records, scenarios);
    // It works: success in every scenario.
    let mut cells = Vec::new();
    let mut all = true;
    for sc in scenarios {
        let v: Vec<f64> = records
            .iter()
            .filter(|r| &r.scenario == sc && r.method == "toponav")
            .map(success)
            .collect();
        if v.is_empty() {
            continue;
        }
        let rate = v.iter().sum::<f64>() / v.len() as f64;
        all &= rate >= 0.95;
        cells.push(format!("{sc} {:.0} %", rate * 100.0));
    }
    let _ = writeln!(
        s,
        "| TopoNav succeeds in unknown environments (paper: 98 / 94 / 92 %) | our scenarios, not the paper's worlds | {} | {} |\n",
        cells.join(", "),
        if all { "holds (at least 95 % everywhere)" } else { "does not hold: below 95 % somewhere" }
    );
    s
}

/// One row: `pair[0]` against `pair[1]` under `rule` ("ahead": ahead in
/// success or SPL everywhere; else: never significantly behind).
fn claim_row(
    s: &mut String,
    records: &[EpisodeRecord],
    scenarios: &[String],
    pair: [&str; 2],
    claim: &str,
    dev: &str,
    rule: &str,
) {
    let Some((cells, ahead, never_behind)) = versus(records, scenarios, pair[0], pair[1]) else {
        let _ = writeln!(
            s,
            "| {claim} | {dev} | `{}` not run | not tested |",
            pair[1]
        );
        return;
    };
    let verdict = match rule {
        "ahead" if ahead && never_behind => "holds",
        "ahead" if ahead => {
            "holds in part (ahead in success or SPL everywhere, but significantly behind somewhere)"
        }
        "ahead" => "does not hold everywhere",
        _ if never_behind => "holds (ahead or not significantly behind)",
        _ => "does not hold: significantly behind somewhere",
    };
    let _ = writeln!(s, "| {claim} | {dev} | {cells} | {verdict} |");
}

/// The rows of the occupancy-grid variant, when the run has it (it is
/// opt-in): `toponav-grid` against its Algorithm 1 twin, against the
/// paper-faithful `toponav`, and against the map-based baselines.
fn grid_rows(s: &mut String, records: &[EpisodeRecord], scenarios: &[String]) {
    if !records.iter().any(|r| r.method == "toponav-grid") {
        return;
    }
    let dev = "`toponav-grid` (not in the paper) also keeps a LiDAR occupancy grid: goal-directedness, the potential and one candidate through it";
    let rows = [
        (
            "toponav-grid-heuristic",
            "Learning helps on the grid variant's candidates",
            "ahead",
        ),
        (
            "toponav",
            "The occupancy grid helps (our deviation, not a paper claim)",
            "ahead",
        ),
        ("topomap", "`toponav-grid` beats `topomap`", "not_behind"),
        ("frontier", "`toponav-grid` beats `frontier`", "not_behind"),
    ];
    for (other, claim, rule) in rows {
        claim_row(
            s,
            records,
            scenarios,
            ["toponav-grid", other],
            claim,
            dev,
            rule,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rec(m: &str, w: u64, pair: usize, ok: bool) -> EpisodeRecord {
        crate::metrics::sample_record(m, w, pair, ok, 10.0)
    }

    #[test]
    fn world_clustered_interval_is_wider_than_zero_and_centred_on_the_mean() {
        let mut r = Vec::new();
        for w in 0..10 {
            for p in 0..5 {
                r.push(rec("toponav", w, p, true));
                // The other method fails every episode of even worlds.
                r.push(rec("dwa", w, p, w % 2 == 1));
            }
        }
        let d = world_diff(&r, "open", "toponav", "dwa", success).unwrap();
        assert!((d.mean - 0.5).abs() < 1e-12);
        assert!(
            d.ci[0] > 0.0 && d.ci[0] < 0.5 && d.ci[1] > 0.5 && d.ci[1] <= 1.0,
            "{d:?}"
        );
        assert!(world_diff(&r, "open", "toponav", "frontier", success).is_none());
        let s = claims_section(&r, &["open".to_string()]);
        assert!(
            s.contains("| TopoNav succeeds") && s.contains("open 100 %"),
            "{s}"
        );
        assert!(s.contains("`toponav-heuristic` not run"), "{s}");
        assert!(
            !s.contains("| Learning helps on the grid variant"),
            "no grid rows without it"
        );
        // The opt-in grid variant gets its own rows, against its twin.
        for w in 0..10 {
            for p in 0..5 {
                r.push(rec("toponav-grid", w, p, true));
                r.push(rec("toponav-grid-heuristic", w, p, p == 0));
            }
        }
        let s = claims_section(&r, &["open".to_string()]);
        let row = s
            .lines()
            .find(|l| l.starts_with("| Learning helps on the grid variant"))
            .unwrap();
        assert!(
            row.contains("open: +80 [") && row.ends_with("| holds |"),
            "{row}"
        );
        assert!(s.contains("`topomap` not run"), "{s}");
    }
}
