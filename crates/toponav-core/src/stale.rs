//! The rule that keeps a robot from acting on stale or frozen sensor data:
//! a reading is fresh only while its sequence number and stamp keep
//! advancing. Judged by header, never by content (a robot at rest
//! legitimately sees the same scan twice). While the LiDAR scan or the
//! odometry is stale the robot gets zero velocity; when fresh data returns
//! the agent acts again. The evaluation harness puts every method behind
//! one [`StaleGuard`]; the ROS 2 node applies the same rule by wall clock.

use crate::msgs::{Header, Observation};

/// One change of the guard's verdict, for the episode log.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorEvent {
    /// Observation time, seconds.
    pub time_s: f64,
    /// `"stale"` (the robot stops) or `"fresh"` (it acts again).
    pub event: &'static str,
    /// Which readings were stale (`"scan"`, `"odom"`, `"scan+odom"`), or
    /// which returned.
    pub sensors: &'static str,
}

/// Tracks the newest LiDAR and odometry headers of an episode.
#[derive(Debug, Clone)]
pub struct StaleGuard {
    max_age_s: f64,
    scan: Option<(Header, f64)>,
    odom: Option<(Header, f64)>,
    stale: Option<&'static str>,
    events: Vec<SensorEvent>,
    stale_steps: u64,
}

/// Whether `h` is a new message after `last` (sequence number and stamp
/// both advanced).
fn advanced(h: &Header, last: &Header) -> bool {
    h.seq != last.seq && h.stamp > last.stamp
}

impl StaleGuard {
    /// A guard that calls data stale after `max_age_s` seconds without a new
    /// message (or with a stamp that old).
    pub fn new(max_age_s: f64) -> Self {
        StaleGuard {
            max_age_s,
            scan: None,
            odom: None,
            stale: None,
            events: Vec::new(),
            stale_steps: 0,
        }
    }

    /// Age of the reading with header `h`, given the last new one seen.
    fn age(h: &Header, last: &mut Option<(Header, f64)>, now: f64) -> f64 {
        match last {
            Some((l, _)) if !advanced(h, l) => {}
            _ => *last = Some((*h, now)),
        }
        let (_, seen) = last.expect("just set");
        let by_stamp = if h.stamp.is_finite() {
            now - h.stamp
        } else {
            f64::INFINITY
        };
        by_stamp.max(now - seen)
    }

    /// Checks `obs`; returns whether the agent may act on it. A change of
    /// verdict is logged as a [`SensorEvent`].
    pub fn check(&mut self, obs: &Observation) -> bool {
        let now = obs.time;
        let scan_age = Self::age(&obs.scan.header, &mut self.scan, now);
        let odom_age = Self::age(&obs.odom.header, &mut self.odom, now);
        let limit = self.max_age_s + 1e-9;
        // Older than the limit, or an age that is not a number: stale.
        let stale = |age: f64| {
            age.partial_cmp(&limit)
                .is_none_or(|o| o == std::cmp::Ordering::Greater)
        };
        let which = match (stale(scan_age), stale(odom_age)) {
            (false, false) => None,
            (true, false) => Some("scan"),
            (false, true) => Some("odom"),
            (true, true) => Some("scan+odom"),
        };
        if which != self.stale {
            let event = match which {
                Some(s) => SensorEvent {
                    time_s: now,
                    event: "stale",
                    sensors: s,
                },
                None => SensorEvent {
                    time_s: now,
                    event: "fresh",
                    sensors: self.stale.unwrap_or(""),
                },
            };
            self.events.push(event);
            self.stale = which;
        }
        if which.is_some() {
            self.stale_steps += 1;
        }
        which.is_none()
    }

    /// The verdict changes so far.
    pub fn events(&self) -> &[SensorEvent] {
        &self.events
    }

    /// Times the robot was stopped for stale data.
    pub fn stops(&self) -> u32 {
        self.events.iter().filter(|e| e.event == "stale").count() as u32
    }

    /// Control steps spent stopped for stale data.
    pub fn stale_steps(&self) -> u64 {
        self.stale_steps
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn obs(t: f64, scan: (u64, f64), odom: (u64, f64)) -> Observation {
        let mut o = Observation {
            time: t,
            ..Default::default()
        };
        o.scan.header = Header {
            seq: scan.0,
            stamp: scan.1,
        };
        o.odom.header = Header {
            seq: odom.0,
            stamp: odom.1,
        };
        o
    }

    #[test]
    fn frozen_scan_stops_the_robot_and_fresh_data_resumes_it() {
        let mut g = StaleGuard::new(0.5);
        let mut fresh = Vec::new();
        for k in 0..30u64 {
            let t = k as f64 * 0.1;
            // The scan freezes from 1.0 s to 2.0 s (old stamp and seq).
            let s = if (10..20).contains(&k) {
                (9, 0.9)
            } else {
                (k, t)
            };
            fresh.push(g.check(&obs(t, s, (k, t))));
        }
        // Stale once its age exceeds 0.5 s: from 1.5 s (k = 15) to 1.9 s.
        let stale: Vec<usize> = (0..30).filter(|&k| !fresh[k]).collect();
        assert_eq!(stale, (15..20).collect::<Vec<_>>());
        assert_eq!(g.stops(), 1);
        assert_eq!(g.stale_steps(), 5);
        let e = g.events();
        assert_eq!((e[0].event, e[0].sensors), ("stale", "scan"));
        assert_eq!((e[1].event, e[1].sensors), ("fresh", "scan"));
    }

    #[test]
    fn identical_content_with_advancing_headers_is_fresh_and_bad_stamps_are_not() {
        let mut g = StaleGuard::new(0.5);
        for k in 0..20u64 {
            let t = k as f64 * 0.1;
            assert!(g.check(&obs(t, (k, t), (k, t))));
        }
        // A repeated sequence number with a fresh stamp is not new data.
        let mut g = StaleGuard::new(0.5);
        let v: Vec<bool> = (0..20u64)
            .map(|k| {
                g.check(&obs(
                    k as f64 * 0.1,
                    (3, k as f64 * 0.1),
                    (k, k as f64 * 0.1),
                ))
            })
            .collect();
        assert!(v[..5].iter().all(|&x| x) && !v[19]);
        let mut g = StaleGuard::new(0.5);
        assert!(!g.check(&obs(1.0, (1, f64::NAN), (1, 1.0))));
        assert_eq!(g.events()[0].sensors, "scan");
        // Odometry that stopped for good.
        let mut g = StaleGuard::new(0.5);
        let v: Vec<bool> = (0..20u64)
            .map(|k| {
                let t = k as f64 * 0.1;
                g.check(&obs(t, (k, t), (k.min(4), (k.min(4)) as f64 * 0.1)))
            })
            .collect();
        assert!(v[9] && !v[10] && !v[19]);
        assert_eq!(g.stops(), 1);
    }
}
