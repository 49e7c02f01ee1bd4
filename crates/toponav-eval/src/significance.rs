//! Paired significance tests of TopoNav against every other method, paired by
//! (scenario, world seed, start/goal pair): McNemar's exact test for success,
//! a paired bootstrap for time and length, Holm's correction over the report.

use crate::metrics::EpisodeRecord;
use crate::stats::{mean, stable_hash};
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write;

/// Two-sided exact McNemar p-value for `b` and `c` discordant pairs: the
/// binomial test of `b` out of `b + c` against p = 0.5,
/// `min(1, 2 * P(X <= min(b, c)))` with `X ~ Bin(b + c, 0.5)`; 1 when there
/// are no discordant pairs.
///
/// The tail is summed from its largest term downwards with ratios of
/// consecutive terms, and that term is computed in log space, so `b + c`
/// in the tens of thousands neither overflows nor underflows early.
pub fn mcnemar_exact(b: usize, c: usize) -> f64 {
    let n = b + c;
    if n == 0 {
        return 1.0;
    }
    let k = b.min(c);
    // ln P(X = k) = ln C(n, k) - n ln 2, with ln C(n, k) as a sum of logs.
    let ln_choose: f64 = (0..k)
        .map(|i| ((n - i) as f64).ln() - ((i + 1) as f64).ln())
        .sum();
    let ln_pk = ln_choose - n as f64 * std::f64::consts::LN_2;
    // P(X <= k) / P(X = k) as a sum of ratios P(X = i - 1) / P(X = i) = i / (n - i + 1),
    // all below 1 since k <= n / 2 (they underflow to 0 harmlessly).
    let (mut ratio, mut tail) = (1.0_f64, 1.0_f64);
    for i in (1..=k).rev() {
        ratio *= i as f64 / (n - i + 1) as f64;
        tail += ratio;
    }
    (2.0 * (ln_pk + tail.ln()).exp()).min(1.0)
}

/// Two-sided paired bootstrap p-value for a mean difference of zero.
///
/// The differences are centred on their observed mean `d̄` (so the null holds),
/// resampled with replacement `resamples` times, and p = `(count + 1) /
/// (resamples + 1)`, `count` being the resampled means with `|mean| >= |d̄|`.
/// Seeded: same differences and seed, same p. `None` for fewer than two.
pub fn paired_bootstrap_p(diffs: &[f64], resamples: usize, seed: u64) -> Option<f64> {
    if diffs.len() < 2 {
        return None;
    }
    let n = diffs.len();
    let observed = mean(diffs);
    let centred: Vec<f64> = diffs.iter().map(|d| d - observed).collect();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let count = (0..resamples)
        .filter(|_| {
            let s: f64 = (0..n).map(|_| centred[rng.random_range(0..n)]).sum();
            (s / n as f64).abs() >= observed.abs()
        })
        .count();
    Some((count + 1) as f64 / (resamples + 1) as f64)
}

/// Holm-Bonferroni adjusted p-values, in the input order: the i-th smallest
/// of `m` p-values is multiplied by `m - i + 1`, made non-decreasing along
/// the sorted order and capped at 1. Inputs are p-values in [0, 1].
pub fn holm(p: &[f64]) -> Vec<f64> {
    let m = p.len();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&i, &j| p[i].total_cmp(&p[j]));
    let mut adjusted = vec![0.0; m];
    let mut running = 0.0_f64;
    for (rank, &i) in order.iter().enumerate() {
        running = running.max(((m - rank) as f64 * p[i]).min(1.0));
        adjusted[i] = running;
    }
    adjusted
}

/// The paired comparison of the reference method with one baseline on one
/// scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Comparison {
    /// Scenario label (as in [`EpisodeRecord::scenario`]).
    pub scenario: String,
    /// Reference method contract name (normally `toponav`).
    pub reference: String,
    /// Baseline method contract name.
    pub baseline: String,
    /// Episodes run by both methods (same world seed and start/goal pair), count.
    pub paired_episodes: usize,
    /// Paired episodes both methods solved (the time and length sample), count.
    pub both_solved: usize,
    /// Discordant pairs where only the reference succeeded (McNemar's `b`), count.
    pub reference_only_successes: usize,
    /// Discordant pairs where only the baseline succeeded (McNemar's `c`), count.
    pub baseline_only_successes: usize,
    /// Exact McNemar p-value for success, probability in [0, 1], unadjusted.
    pub mcnemar_p: f64,
    /// Mean time difference, reference minus baseline, over `both_solved`, seconds.
    pub time_diff_s: Option<f64>,
    /// Paired bootstrap p-value of `time_diff_s`, probability, unadjusted
    /// (`None` with fewer than two both-solved episodes).
    pub time_p: Option<f64>,
    /// Mean length difference, reference minus baseline, over `both_solved`, metres.
    pub length_diff_m: Option<f64>,
    /// Paired bootstrap p-value of `length_diff_m`, probability, unadjusted
    /// (`None` with fewer than two both-solved episodes).
    pub length_p: Option<f64>,
    /// `mcnemar_p` Holm-adjusted over the whole comparison set, probability.
    pub mcnemar_p_holm: f64,
    /// `time_p` Holm-adjusted over the whole comparison set, probability.
    pub time_p_holm: Option<f64>,
    /// `length_p` Holm-adjusted over the whole comparison set, probability.
    pub length_p_holm: Option<f64>,
}

/// Names in order of first appearance, without repeats.
fn first_appearance<'a>(names: impl Iterator<Item = &'a str>) -> Vec<&'a str> {
    let mut out: Vec<&str> = Vec::new();
    for n in names {
        if !out.contains(&n) {
            out.push(n);
        }
    }
    out
}

/// One method's episodes of one scenario keyed by (world seed, pair); the
/// first record of a key wins.
fn by_episode<'a>(
    records: &'a [EpisodeRecord],
    scenario: &str,
    method: &str,
) -> BTreeMap<(u64, usize), &'a EpisodeRecord> {
    // Collected last to first, so the first record of a key is the one kept.
    records
        .iter()
        .rev()
        .filter(|r| r.scenario == scenario && r.method == method)
        .map(|r| ((r.world_seed, r.pair), r))
        .collect()
}

/// Compares `reference` with every other method in `records`, per scenario,
/// pairing episodes by (scenario, world seed, pair), then Holm-adjusts all
/// p-values of all comparisons together (success, time and length of every
/// scenario x baseline). Scenarios and baselines come in order of first
/// appearance; a baseline with no episode paired on a scenario gives no
/// comparison. `resamples`: bootstrap draws per test; each test's seed is
/// `seed` mixed with its names, so the order of `records` does not matter.
pub fn compare_all(
    records: &[EpisodeRecord],
    reference: &str,
    resamples: usize,
    seed: u64,
) -> Vec<Comparison> {
    let scenarios = first_appearance(records.iter().map(|r| r.scenario.as_str()));
    let methods = first_appearance(records.iter().map(|r| r.method.as_str()));
    let mut out = Vec::new();
    for &scenario in &scenarios {
        let refs = by_episode(records, scenario, reference);
        for &baseline in methods.iter().filter(|&&m| m != reference) {
            let base = by_episode(records, scenario, baseline);
            let pairs: Vec<(&EpisodeRecord, &EpisodeRecord)> = refs
                .iter()
                .filter_map(|(key, r)| base.get(key).map(|b| (*r, *b)))
                .collect();
            if pairs.is_empty() {
                continue;
            }
            let (mut b, mut c, mut dt, mut dl) = (0, 0, Vec::new(), Vec::new());
            for (r, o) in &pairs {
                match (r.success, o.success) {
                    (true, false) => b += 1,
                    (false, true) => c += 1,
                    (true, true) => {
                        dt.push(r.time_s - o.time_s);
                        dl.push(r.path_length_m - o.path_length_m);
                    }
                    (false, false) => {}
                }
            }
            let test_seed = |metric: &str| {
                seed ^ stable_hash(&format!("{scenario}/{reference}/{baseline}/{metric}"))
            };
            let mcnemar_p = mcnemar_exact(b, c);
            let time_p = paired_bootstrap_p(&dt, resamples, test_seed("time"));
            let length_p = paired_bootstrap_p(&dl, resamples, test_seed("length"));
            out.push(Comparison {
                scenario: scenario.into(),
                reference: reference.into(),
                baseline: baseline.into(),
                paired_episodes: pairs.len(),
                both_solved: dt.len(),
                reference_only_successes: b,
                baseline_only_successes: c,
                mcnemar_p,
                time_diff_s: (!dt.is_empty()).then(|| mean(&dt)),
                time_p,
                length_diff_m: (!dl.is_empty()).then(|| mean(&dl)),
                length_p,
                mcnemar_p_holm: mcnemar_p,
                time_p_holm: time_p,
                length_p_holm: length_p,
            });
        }
    }
    // Holm over the whole family, in a fixed order: per comparison, success, time, length.
    let family: Vec<f64> = out
        .iter()
        .flat_map(|c| [Some(c.mcnemar_p), c.time_p, c.length_p])
        .flatten()
        .collect();
    let mut adjusted = holm(&family).into_iter();
    for c in &mut out {
        c.mcnemar_p_holm = adjusted.next().unwrap_or(1.0);
        c.time_p_holm = c.time_p.and_then(|_| adjusted.next());
        c.length_p_holm = c.length_p.and_then(|_| adjusted.next());
    }
    out
}

fn fmt_p(p: Option<f64>) -> String {
    match p {
        None => "—".into(),
        Some(p) if p < 0.001 => "< 0.001".into(),
        Some(p) => format!("{p:.3}"),
    }
}

fn fmt_diff(d: Option<f64>, p: Option<f64>) -> String {
    d.map_or("—".into(), |d| format!("{d:+.1} [{}]", fmt_p(p)))
}

/// The Markdown section "## Is TopoNav different? Paired tests" (another
/// reference: "## Is `NAME` different?"): one table
/// of the comparisons and two sentences on the tests; an empty string when
/// there are no comparisons.
pub fn significance_section(comparisons: &[Comparison]) -> String {
    let Some(first) = comparisons.first() else {
        return String::new();
    };
    let reference = &first.reference;
    let tests: usize = comparisons
        .iter()
        .map(|c| 1 + c.time_p.is_some() as usize + c.length_p.is_some() as usize)
        .sum();
    let mut s = String::new();
    let who = if reference == "toponav" {
        "TopoNav".to_string()
    } else {
        format!("`{reference}`")
    };
    let _ = writeln!(s, "## Is {who} different? Paired tests\n");
    let _ = writeln!(
        s,
        "Episodes are paired by scenario, world seed and start/goal pair: success is compared \
         with McNemar's exact test on the discordant pairs (b: only `{reference}` succeeded, \
         c: only the baseline did), time and length with a paired bootstrap of the per-episode \
         differences (`{reference}` minus the baseline, negative is faster or shorter) over the \
         episodes both solved. Every p-value in the table is Holm-adjusted over all {tests} tests \
         in it (success, time and length of every scenario and baseline), so each can be read \
         against 0.05 on its own.\n"
    );
    let _ = writeln!(
        s,
        "| Scenario | Baseline | Paired episodes (both solved) | b / c | McNemar p (Holm) \
         | Time diff (s) [p Holm] | Length diff (m) [p Holm] |\n|---|---|---|---|---|---|---|"
    );
    for c in comparisons {
        let (sc, base, n, both) = (&c.scenario, &c.baseline, c.paired_episodes, c.both_solved);
        let (b, d) = (c.reference_only_successes, c.baseline_only_successes);
        let mcnemar = fmt_p(Some(c.mcnemar_p_holm));
        let time = fmt_diff(c.time_diff_s, c.time_p_holm);
        let length = fmt_diff(c.length_diff_m, c.length_p_holm);
        let _ = writeln!(
            s,
            "| {sc} | {base} | {n} ({both}) | {b} / {d} | {mcnemar} | {time} | {length} |"
        );
    }
    // The verdicts in words: significant success differences at 0.05.
    let list = |better: bool| {
        comparisons
            .iter()
            .filter(|c| {
                c.mcnemar_p_holm < 0.05
                    && (c.reference_only_successes > c.baseline_only_successes) == better
            })
            .map(|c| format!("{} on {}", c.baseline, c.scenario))
            .collect::<Vec<_>>()
    };
    let (wins, losses) = (list(true), list(false));
    let words = |v: &[String]| {
        if v.is_empty() {
            "none".to_string()
        } else {
            v.join(", ")
        }
    };
    let _ = writeln!(
        s,
        "\nSuccess significantly higher than (Holm p < 0.05): {}. Significantly lower than: {}.",
        words(&wins),
        words(&losses)
    );
    s.push('\n');
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mcnemar_matches_exact_binomial_values() {
        assert_eq!(mcnemar_exact(0, 0), 1.0);
        assert!((mcnemar_exact(0, 6) - 0.03125).abs() < 1e-12);
        assert_eq!(mcnemar_exact(3, 3), 1.0);
        // n = 12: 2 * (1 + 12 + 66) / 4096 = 79 / 2048.
        let p = mcnemar_exact(10, 2);
        assert!((p - 79.0 / 2048.0).abs() < 1e-12, "{p}");
        assert!((p - 0.0386).abs() < 5e-5);
        assert_eq!(mcnemar_exact(2, 10), p, "symmetric in b and c");
        // Stable for 10,000 discordant pairs; normal approximation 2 * Phi(-1.99) ~ 0.0466.
        assert_eq!(mcnemar_exact(5000, 5000), 1.0);
        let p = mcnemar_exact(4900, 5100);
        assert!(p.is_finite() && (p - 0.0466).abs() < 2e-3, "{p}");
        assert!(mcnemar_exact(0, 10_000) < 1e-300);
        let small = mcnemar_exact(4000, 6000);
        assert!(small > 0.0 && small < 1e-80, "{small}");
    }

    #[test]
    fn holm_matches_hand_worked_example() {
        let (a, want) = (holm(&[0.01, 0.04, 0.03]), [0.03, 0.06, 0.06]);
        assert!((0..3).all(|i| (a[i] - want[i]).abs() < 1e-12), "{a:?}");
        assert_eq!(holm(&[0.5, 0.9]), vec![1.0, 1.0], "capped at 1");
        assert!(holm(&[]).is_empty());
    }

    #[test]
    fn bootstrap_separates_shifted_from_centred_diffs() {
        let shifted = [0.8, 0.9, 1.0, 1.1, 1.2].repeat(6);
        let p = paired_bootstrap_p(&shifted, 2000, 7).unwrap();
        assert!(p < 0.01, "{p}");
        let centred = [1.0, -1.0, 2.0, -2.0, 0.5, -0.5].repeat(5);
        let q = paired_bootstrap_p(&centred, 2000, 7).unwrap();
        assert!(q > 0.5, "{q}");
        assert_eq!(paired_bootstrap_p(&[1.0], 2000, 7), None);
        assert_eq!(paired_bootstrap_p(&[0.0, 0.0, 0.0], 100, 7), Some(1.0));
        let d: Vec<f64> = (0..20).map(|i| (i as f64 * 0.37).sin() + 0.2).collect();
        let a = paired_bootstrap_p(&d, 1000, 42);
        assert_eq!(a, paired_bootstrap_p(&d, 1000, 42), "seeded");
    }

    fn rec(s: &str, m: &str, w: u64, p: usize, ok: bool, t: f64) -> EpisodeRecord {
        EpisodeRecord {
            stale_stops: 0,
            scenario: s.into(),
            method: m.into(),
            world_seed: w,
            pair: p,
            episode_seed: w * 1000 + p as u64,
            success: ok,
            time_s: t,
            path_length_m: t * 0.5,
            coverage: 0.3,
            collisions: 0,
            timed_out: !ok,
            shortest_path_m: 8.0,
            start_goal_distance_m: 7.0,
            final_goal_distance_m: if ok { 0.3 } else { 4.0 },
            time_limit_s: 60.0,
            map_nodes: None,
        }
    }

    fn synthetic() -> Vec<EpisodeRecord> {
        let mut v = Vec::new();
        for (world, pair) in [(1, 0), (1, 1), (2, 0), (2, 1)] {
            let i = (world * 2 + pair as u64) as f64;
            // dwa first, so pairing cannot rely on record order.
            v.push(rec("open", "dwa", world, pair, pair == 0, 30.0 + i));
            v.push(rec("open", "toponav", world, pair, true, 20.0 + i));
            v.push(rec("open", "frontier", world, pair, world == 1, 25.0 + i));
        }
        v.push(rec("open", "dwa", 9, 0, true, 10.0)); // no toponav partner
        v.push(rec("terrain", "toponav", 1, 0, false, 60.0));
        v.push(rec("terrain", "dwa", 1, 0, true, 40.0));
        v.push(rec("features", "dwa", 1, 0, true, 40.0)); // no toponav at all
        v
    }

    #[test]
    fn compare_all_pairs_by_world_and_pair_and_renders_a_table() {
        let cs = compare_all(&synthetic(), "toponav", 500, 3);
        let key = |c: &Comparison| format!("{}/{}", c.scenario, c.baseline);
        let keys: Vec<String> = cs.iter().map(key).collect();
        assert_eq!(keys, ["open/dwa", "open/frontier", "terrain/dwa"]);
        let bc = |c: &Comparison| (c.reference_only_successes, c.baseline_only_successes);
        let (d, t) = (&cs[0], &cs[2]);
        assert_eq!((d.paired_episodes, d.both_solved, bc(d)), (4, 2, (2, 0)));
        assert!((d.time_diff_s.unwrap() + 10.0).abs() < 1e-12);
        assert!((d.length_diff_m.unwrap() + 5.0).abs() < 1e-12);
        assert!((d.mcnemar_p - 0.5).abs() < 1e-12);
        assert_eq!(bc(t), (0, 1));
        assert_eq!((t.time_diff_s, t.time_p, t.time_p_holm), (None, None, None));
        // One Holm family: 3 McNemar + time and length of the two open comparisons.
        let raw = |c: &Comparison| [Some(c.mcnemar_p), c.time_p, c.length_p];
        let adj = |c: &Comparison| [Some(c.mcnemar_p_holm), c.time_p_holm, c.length_p_holm];
        let family: Vec<f64> = cs.iter().flat_map(raw).flatten().collect();
        assert_eq!(family.len(), 7);
        let adjusted: Vec<f64> = cs.iter().flat_map(adj).flatten().collect();
        assert_eq!(holm(&family), adjusted);
        let again = compare_all(&synthetic(), "toponav", 500, 3);
        assert_eq!(cs, again, "deterministic");
        let reversed: Vec<_> = synthetic().into_iter().rev().collect();
        let cs2 = compare_all(&reversed, "toponav", 500, 3);
        assert_eq!(cs2[0].scenario, "terrain", "order of first appearance");
        for c in &cs {
            assert!(cs2.contains(c), "independent of record order");
        }
        assert_eq!(significance_section(&[]), "");
        let s = significance_section(&cs);
        assert!(s.starts_with("## Is TopoNav different? Paired tests\n"));
        assert!(s.contains("all 7 tests"), "{s}");
        assert!(s.contains("| open | dwa | 4 (2) | 2 / 0 |"), "{s}");
        assert!(s.contains("| terrain | dwa | 1 (0) | 0 / 1 |"), "{s}");
    }
}
