//! The held-out metric of the place descriptor, recall@1: how often the
//! nearest database descriptor of a query frame shows the same place.

use super::mining::{dist2, heading_diff};
use super::net::PlaceNet;
use super::train::PlaceSample;
use rayon::prelude::*;
use std::collections::BTreeMap;

/// Fraction of queries whose nearest database descriptor (cosine) lies
/// within `radius_m` (metres) of the query, counting only queries with some
/// database sample of their world within `radius_m` AND heading within
/// `heading_rad` (radians). The caller splits the sets: database = samples
/// of the database tours, queries = the other tours' samples of the same
/// worlds; only database samples of a query's world are searched (ties go
/// to the first). A sample whose image has the wrong size is never
/// retrieved and, as a query, counts as a miss. Returns (recall, number of
/// queries counted); the recall is NaN when none counts.
pub fn recall_at_1(
    net: &PlaceNet,
    db: &[PlaceSample],
    queries: &[PlaceSample],
    radius_m: f64,
    heading_rad: f64,
) -> (f64, usize) {
    let db: Vec<&PlaceSample> = db.iter().collect();
    let q: Vec<&PlaceSample> = queries.iter().collect();
    recall_refs(net, &db, &q, radius_m, heading_rad)
}

pub(crate) fn recall_refs(
    net: &PlaceNet,
    db: &[&PlaceSample],
    queries: &[&PlaceSample],
    radius_m: f64,
    heading_rad: f64,
) -> (f64, usize) {
    let encode = |s: &[&PlaceSample]| -> Vec<Vec<f32>> {
        s.par_iter().map(|s| net.encode_small(&s.image)).collect()
    };
    let (dd, qd) = (encode(db), encode(queries));
    let mut by_world: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    for (i, s) in db.iter().enumerate() {
        by_world.entry(s.world).or_default().push(i);
    }
    let r2 = radius_m * radius_m;
    let hits: Vec<Option<bool>> = queries
        .par_iter()
        .zip(&qd)
        .map(|(q, d)| {
            let list = by_world.get(&q.world)?;
            let near = |i: usize| dist2(q, db[i]) <= r2;
            list.iter().find(|&&i| {
                near(i) && heading_diff(q.heading_rad, db[i].heading_rad) <= heading_rad
            })?;
            let mut best: Option<(f32, usize)> = None;
            for &i in list
                .iter()
                .filter(|&&i| dd[i].len() == d.len() && !d.is_empty())
            {
                let c: f32 = dd[i].iter().zip(d).map(|(a, b)| a * b).sum();
                if best.is_none_or(|(b, _)| c > b) {
                    best = Some((c, i));
                }
            }
            Some(best.is_some_and(|(_, i)| near(i)))
        })
        .collect();
    let counted = hits.iter().flatten().count();
    let found = hits.iter().flatten().filter(|&&h| h).count();
    let recall = if counted == 0 {
        f64::NAN
    } else {
        found as f64 / counted as f64
    };
    (recall, counted)
}

/// Splits a validation set per world: the tour with the smallest index is
/// the database, the world's other samples the queries.
pub(crate) fn split_val(val: &[PlaceSample]) -> (Vec<&PlaceSample>, Vec<&PlaceSample>) {
    let mut db_tour: BTreeMap<usize, usize> = BTreeMap::new();
    for s in val {
        let t = db_tour.entry(s.world).or_insert(s.tour);
        *t = (*t).min(s.tour);
    }
    val.iter().partition(|s| db_tour[&s.world] == s.tour)
}
