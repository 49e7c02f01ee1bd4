//! The REPORT.md section "Early and late episodes of a world": success and
//! SPL of the experience baselines against the start/goal pair index.
//!
//! A lifelong method (`ltvn`) runs the pairs of a world in order with one
//! agent and keeps what it learned, so its late pairs should go better
//! than its early ones. Pairs differ in difficulty, though, so the raw
//! late-minus-early difference mixes learning with the pairs' layout. The
//! section therefore also gives, for each lifelong method, the difference
//! of its late-minus-early difference and that of a method that starts
//! every episode afresh from the same teach traversal (`ving` for `ltvn`:
//! LTVN builds on ViNG's graph) — what the lifelong part adds. Every
//! interval is a bootstrap over worlds (the unit that is independent),
//! each world contributing the mean of its late pairs minus the mean of
//! its early ones.

use crate::config::TopoNavConfig;
use crate::metrics::EpisodeRecord;
use crate::models::Models;
use crate::report::claims::{spl, success};
use crate::report::teach::experience_flags;
use crate::stats::{bootstrap_mean_ci95, stable_hash};
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// Bootstrap draws of the intervals.
const RESAMPLES: usize = 4_000;

/// The method that starts every episode afresh whose pairs are compared
/// with a lifelong method's (LTVN builds on ViNG's graph).
const AFRESH_CONTROL: &str = "ving";

/// Per world, `(mean of f over the late pairs) - (mean over the early
/// pairs)` of `method` in `sc`; early pairs are the first half of the pair
/// indices present (pairs `0..half`), late the rest. Worlds with no early
/// or no late episode are left out.
fn late_minus_early(
    records: &[EpisodeRecord],
    sc: &str,
    method: &str,
    f: fn(&EpisodeRecord) -> f64,
) -> BTreeMap<u64, f64> {
    let mine: Vec<&EpisodeRecord> = records
        .iter()
        .filter(|r| r.scenario == sc && r.method == method)
        .collect();
    let Some(max_pair) = mine.iter().map(|r| r.pair).max() else {
        return BTreeMap::new();
    };
    let half = (max_pair + 1).div_ceil(2);
    let mut by: BTreeMap<u64, [(f64, usize); 2]> = BTreeMap::new();
    for r in mine {
        let slot = &mut by.entry(r.world_seed).or_default()[(r.pair >= half) as usize];
        slot.0 += f(r);
        slot.1 += 1;
    }
    by.into_iter()
        .filter(|(_, [e, l])| e.1 > 0 && l.1 > 0)
        .map(|(w, [e, l])| (w, l.0 / l.1 as f64 - e.0 / e.1 as f64))
        .collect()
}

/// Mean and world-bootstrap interval of per-world values, formatted
/// (`pct`: in points).
fn summary(values: &[f64], pct: bool, key: &str) -> String {
    if values.is_empty() {
        return "—".into();
    }
    let m = values.iter().sum::<f64>() / values.len() as f64;
    let ci = bootstrap_mean_ci95(values, RESAMPLES, stable_hash(key)).unwrap_or([m, m]);
    let (k, d) = if pct { (100.0, 0) } else { (1.0, 2) };
    // Rounded first, so that a sum of tiny float errors prints +0, not -0.
    let r = |v: f64| {
        let f = 10f64.powi(d as i32);
        let x = (v * k * f).round() / f;
        if x == 0.0 {
            0.0
        } else {
            x
        }
    };
    format!("{:+.d$} [{:+.d$}, {:+.d$}]", r(m), r(ci[0]), r(ci[1]))
}

/// Mean of `f` per pair index over the worlds of `method` in `sc`.
fn per_pair(
    records: &[EpisodeRecord],
    sc: &str,
    method: &str,
    f: fn(&EpisodeRecord) -> f64,
) -> Vec<Option<f64>> {
    let mut acc: BTreeMap<usize, (f64, usize)> = BTreeMap::new();
    for r in records
        .iter()
        .filter(|r| r.scenario == sc && r.method == method)
    {
        let a = acc.entry(r.pair).or_default();
        a.0 += f(r);
        a.1 += 1;
    }
    let n = acc.keys().max().map_or(0, |m| m + 1);
    (0..n)
        .map(|p| acc.get(&p).map(|a| a.0 / a.1 as f64))
        .collect()
}

/// The section for the experience methods `users` (name, lifelong), or
/// an empty string when there is none or no episode of theirs.
pub fn render(records: &[EpisodeRecord], scenarios: &[String], users: &[(String, bool)]) -> String {
    let has = |m: &str| records.iter().any(|r| r.method == m);
    let users: Vec<&(String, bool)> = users.iter().filter(|u| has(&u.0)).collect();
    if users.is_empty() {
        return String::new();
    }
    let mut s = String::from("\n## Early and late episodes of a world\n\n");
    s.push_str(
        "Late minus early pairs of each world (early: the first half of the pair indices, \
         late: the rest), success in points and SPL, mean over worlds [95 % bootstrap \
         interval over worlds]. Lifelong methods keep what they learned from one pair to \
         the next; the others start every episode afresh, so their difference measures \
         only how the pairs differ. *Lifelong gain* is a lifelong method's difference \
         minus that of its afresh counterpart on the same worlds.\n\n",
    );
    s.push_str("| method | scenario | success, late - early | SPL, late - early | lifelong gain (success / SPL) |\n");
    s.push_str("|---|---|---|---|---|\n");
    for (m, lifelong) in &users {
        for sc in scenarios {
            let ds = late_minus_early(records, sc, m, success);
            let dp = late_minus_early(records, sc, m, spl);
            if ds.is_empty() {
                continue;
            }
            let vals = |d: &BTreeMap<u64, f64>| d.values().copied().collect::<Vec<_>>();
            let gain = if *lifelong && has(AFRESH_CONTROL) {
                let c = AFRESH_CONTROL;
                let gap = |mine: &BTreeMap<u64, f64>, f| {
                    let theirs = late_minus_early(records, sc, c, f);
                    mine.iter()
                        .filter_map(|(w, v)| theirs.get(w).map(|t| v - t))
                        .collect::<Vec<f64>>()
                };
                format!(
                    "vs `{c}`: {} / {}",
                    summary(&gap(&ds, success), true, &format!("gain/s/{sc}/{m}")),
                    summary(&gap(&dp, spl), false, &format!("gain/p/{sc}/{m}"))
                )
            } else if *lifelong {
                "— (no afresh counterpart in this run)".into()
            } else {
                "— (starts afresh)".into()
            };
            let _ = writeln!(
                s,
                "| {m} | {sc} | {} | {} | {gain} |",
                summary(&vals(&ds), true, &format!("s/{sc}/{m}")),
                summary(&vals(&dp), false, &format!("p/{sc}/{m}")),
            );
        }
    }
    s.push_str("\nSPL by pair index (mean over the worlds of the scenario):\n\n");
    let pairs = users
        .iter()
        .flat_map(|u| {
            scenarios
                .iter()
                .map(|sc| per_pair(records, sc, &u.0, spl).len())
        })
        .max()
        .unwrap_or(0);
    let _ = writeln!(
        s,
        "| method | scenario |{}\n|---|---|{}",
        (0..pairs).map(|p| format!(" {p} |")).collect::<String>(),
        "---|".repeat(pairs)
    );
    for (m, _) in &users {
        for sc in scenarios {
            let v = per_pair(records, sc, m, spl);
            if v.is_empty() {
                continue;
            }
            let cells: String = (0..pairs)
                .map(|p| match v.get(p).copied().flatten() {
                    Some(x) => format!(" {x:.2} |"),
                    None => " — |".into(),
                })
                .collect();
            let _ = writeln!(s, "| {m} | {sc} |{cells}");
        }
    }
    s.push('\n');
    s
}

/// [`render`] for the methods of `methods` that need prior experience.
pub fn lifelong_section(
    records: &[EpisodeRecord],
    scenarios: &[String],
    methods: &[String],
    cfg: &TopoNavConfig,
    models: &Models,
) -> String {
    let users: Vec<(String, bool)> = experience_flags(methods, cfg, models)
        .into_iter()
        .filter(|f| f.1)
        .map(|(m, _, lifelong)| (m, lifelong))
        .collect();
    render(records, scenarios, &users)
}
