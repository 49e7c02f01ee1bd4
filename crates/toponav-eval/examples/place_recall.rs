//! Place recognition on held-out places: how often the experience
//! baselines' descriptor (and the no-ground-truth arm's global localiser)
//! recognise where the robot is.
//!
//! For each world, two teach tours with different seeds (different
//! waypoints): tour A is the map (its places every `node_spacing_m`), tour B
//! gives the queries (its keyframes every 2 m). A query counts when some
//! place of A lies within `RADIUS_M` of it; it is a hit at rank 1 when the
//! place whose descriptor is closest is within `RADIUS_M` (recall@1). Both
//! tours are registered to the true pose (the reference arm), so positions
//! are comparable. Validation seeds only by default.
//!
//! The learned place descriptor (`placenav`'s, `assets/place/`) is scored
//! alone ("code") and as `placenav` uses it, beside the ring key ("ring +
//! code").
//!
//! `cargo run --release -p toponav-eval --example place_recall -- [SEED] [WORLDS]`
//! (default: validation seed 1000000, 5 worlds per scenario).

use std::sync::Arc;
use toponav_core::Vec2;
use toponav_eval::methods::detector_for;
use toponav_eval::place::shared_place_model;
use toponav_eval::teach::teach_traversal;
use toponav_eval::TopoNavConfig;
use toponav_nav::experience::{places_with_keyframes, GlobalLocaliser, PlaceDescriptor};
use toponav_sim::coverage::FreeMask;
use toponav_sim::Scenario;

/// A match within this distance of the query is correct, metres.
const RADIUS_M: f64 = 2.0;
/// Spacing of the queries along tour B, metres.
const QUERY_SPACING_M: f64 = 2.0;

#[derive(Default)]
struct Tally {
    queries: usize,
    combined: usize,
    ring: usize,
    feature: usize,
    code: usize,
    ring_code: usize,
    localiser: usize,
}

impl Tally {
    fn add(&mut self, o: &Tally) {
        self.queries += o.queries;
        self.combined += o.combined;
        self.ring += o.ring;
        self.feature += o.feature;
        self.code += o.code;
        self.ring_code += o.ring_code;
        self.localiser += o.localiser;
    }

    fn line(&self, label: &str) -> String {
        let r = |k: usize| 100.0 * k as f64 / self.queries.max(1) as f64;
        format!(
            "{label:<9} {:>5} queries  recall@1: ring + features {:>5.1} %  ring only {:>5.1} %  \
             features only {:>5.1} %  learned code {:>5.1} %  ring + code {:>5.1} %  \
             global localiser (within {RADIUS_M} m) {:>5.1} %",
            self.queries,
            r(self.combined),
            r(self.ring),
            r(self.feature),
            r(self.code),
            r(self.ring_code),
            r(self.localiser)
        )
    }
}

fn nearest_by(
    db: &[(Vec2, PlaceDescriptor)],
    q: &PlaceDescriptor,
    dist: impl Fn(&PlaceDescriptor, &PlaceDescriptor) -> f64,
) -> Vec2 {
    db.iter()
        .min_by(|a, b| dist(q, &a.1).total_cmp(&dist(q, &b.1)))
        .map(|x| x.0)
        .unwrap_or_default()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let seed: u64 = args.get(1).map_or(Ok(1_000_000), |s| s.parse())?;
    let worlds: u64 = args.get(2).map_or(Ok(5), |s| s.parse())?;
    if seed >= 2_000_000 {
        return Err("use training or validation seeds (below 2000000)".into());
    }
    let cfg = TopoNavConfig::default();
    let det = detector_for("placenav");
    let net = shared_place_model(&cfg.experience.place_weights, &toponav_eval::Models::new())?;
    let code = |im: Option<&toponav_core::Image>| {
        im.map_or_else(Vec::new, |im| {
            net.encode_rgb(im.width as usize, im.height as usize, &im.data)
        })
    };
    let mut all = Tally::default();
    for sc in [Scenario::Open, Scenario::Features, Scenario::Terrain] {
        let mut t = Tally::default();
        for w in 0..worlds {
            let world = Arc::new(sc.generate(seed + w, &cfg.sim)?);
            let mask = Arc::new(FreeMask::new(&world, cfg.sim.coverage.resolution));
            let a = teach_traversal(
                &world,
                &mask,
                &cfg,
                seed + w,
                det,
                &toponav_eval::Models::new(),
            )?;
            let b = teach_traversal(
                &world,
                &mask,
                &cfg,
                (seed + w) ^ 0x5EED_0000,
                det,
                &toponav_eval::Models::new(),
            )?;
            let db: Vec<(Vec2, PlaceDescriptor)> =
                places_with_keyframes(&a, cfg.experience.node_spacing_m)
                    .into_iter()
                    .map(|(p, k)| {
                        let c = code(a.keyframes[k].image.as_ref());
                        (p.pose.position(), p.descriptor.with_code(c))
                    })
                    .collect();
            let loc = GlobalLocaliser::new(&a);
            let mut last: Option<Vec2> = None;
            for k in &b.keyframes {
                let q = k.pose.position();
                if last.is_some_and(|l| l.dist(q) < QUERY_SPACING_M) {
                    continue;
                }
                last = Some(q);
                if !db.iter().any(|(p, _)| p.dist(q) <= RADIUS_M) {
                    continue;
                }
                let d = PlaceDescriptor::new(&k.scan, &k.detections);
                let dc = d.clone().with_code(code(k.image.as_ref()));
                t.queries += 1;
                let hit = |p: Vec2| usize::from(p.dist(q) <= RADIUS_M);
                t.combined += hit(nearest_by(&db, &d, |x, y| x.distance(y)));
                t.ring += hit(nearest_by(&db, &d, |x, y| x.ring_distance(y)));
                t.feature += hit(nearest_by(&db, &d, |x, y| x.feature_distance(y)));
                let by_code =
                    |x: &PlaceDescriptor, y: &PlaceDescriptor| x.code_distance(y).unwrap_or(1.0);
                t.code += hit(nearest_by(&db, &dc, by_code));
                t.ring_code += hit(nearest_by(&db, &dc, |x, y| x.distance(y)));
                if let Some(p) = loc.locate(&k.scan, &k.detections) {
                    t.localiser += hit(p.position());
                }
            }
        }
        println!("{}", t.line(sc.name()));
        all.add(&t);
    }
    println!("{}", all.line("all"));
    Ok(())
}
