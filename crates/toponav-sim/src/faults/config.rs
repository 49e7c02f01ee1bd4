//! Which sensor faults the simulator injects (`[sim.faults]`, or
//! `--faults KIND=VALUE,...` on the command line). All off by default; with
//! every fault off the simulator's readings are exactly those without this
//! module (faults draw from their own random stream).

use crate::error::SimError;
use serde::{Deserialize, Serialize};

/// The faults, each off at 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct FaultConfig {
    /// `lidar-dropout`: fraction of beams that read NaN (invalid), [0, 1].
    pub lidar_dropout: f64,
    /// `lidar-spurious`: fraction of beams replaced by a spurious `-inf`
    /// (too close) or `+inf` (no return), half each (REP-117), [0, 1].
    pub lidar_spurious: f64,
    /// `lidar-bias`: added to every valid range, metres (negative: the
    /// LiDAR reads short).
    pub lidar_bias_m: f64,
    /// `lidar-noise`: extra Gaussian range noise, standard deviation, metres.
    pub lidar_noise_m: f64,
    /// `lidar-blackout`: width of a sector whose beams read NaN (a blocked
    /// window, mud on the sensor), degrees, [0, 360]; its direction is drawn
    /// once per episode.
    pub lidar_blackout_deg: f64,
    /// `odom-drift`: odometry's scale error (reads `1 + drift` times the
    /// distance driven) and yaw drift (`drift` rad per metre driven).
    pub odom_drift: f64,
    /// `odom-slip`: probability per control step that the wheels slip: the
    /// odometry counts twice the motion the robot made, [0, 1].
    pub odom_slip: f64,
    /// `detector-fp`: false detections per detector frame (mean of a
    /// Poisson count), at random bearings in the field of view and ranges
    /// in 1-8 m, with random unit features.
    pub detector_fp: f64,
    /// `detector-fn`: fraction of true detections missed, [0, 1].
    pub detector_fn: f64,
    /// `lidar-freeze`: once per episode the LiDAR freezes for this many
    /// seconds (it repeats its last scan with the old stamp and sequence
    /// number), starting at a time drawn in 2-12 s; 0 = never.
    pub lidar_freeze_s: f64,
    /// `odom-freeze`: the same for the odometry (the estimate keeps
    /// integrating inside; its messages stop advancing).
    pub odom_freeze_s: f64,
    /// `lidar-stop`: the LiDAR stops publishing for good at this time,
    /// seconds (its last message stays the latest); 0 = never.
    pub lidar_stop_s: f64,
    /// `odom-stop`: the same for the odometry.
    pub odom_stop_s: f64,
}

/// The command-line names, in the order of [`FaultConfig`]'s fields.
pub const FAULT_KINDS: [&str; 13] = [
    "lidar-dropout",
    "lidar-spurious",
    "lidar-bias",
    "lidar-noise",
    "lidar-blackout",
    "odom-drift",
    "odom-slip",
    "detector-fp",
    "detector-fn",
    "lidar-freeze",
    "odom-freeze",
    "lidar-stop",
    "odom-stop",
];

impl FaultConfig {
    fn field_mut(&mut self, kind: &str) -> Option<&mut f64> {
        Some(match kind {
            "lidar-dropout" => &mut self.lidar_dropout,
            "lidar-spurious" => &mut self.lidar_spurious,
            "lidar-bias" => &mut self.lidar_bias_m,
            "lidar-noise" => &mut self.lidar_noise_m,
            "lidar-blackout" => &mut self.lidar_blackout_deg,
            "odom-drift" => &mut self.odom_drift,
            "odom-slip" => &mut self.odom_slip,
            "detector-fp" => &mut self.detector_fp,
            "detector-fn" => &mut self.detector_fn,
            "lidar-freeze" => &mut self.lidar_freeze_s,
            "odom-freeze" => &mut self.odom_freeze_s,
            "lidar-stop" => &mut self.lidar_stop_s,
            "odom-stop" => &mut self.odom_stop_s,
            _ => return None,
        })
    }

    /// The value of fault `kind` (a [`FAULT_KINDS`] name).
    pub fn get(&self, kind: &str) -> Option<f64> {
        let mut c = self.clone();
        c.field_mut(kind).map(|v| *v)
    }

    /// Parses `KIND=VALUE,...` (for example `lidar-dropout=0.3,odom-drift=0.02`)
    /// into the faults in the order given; the config is checked.
    pub fn parse_list(s: &str) -> Result<Vec<(String, f64)>, SimError> {
        let bad = |message: String| SimError::Config {
            field: "--faults".into(),
            message,
        };
        let mut out: Vec<(String, f64)> = Vec::new();
        for item in s.split(',').map(str::trim).filter(|x| !x.is_empty()) {
            let (k, v) = item
                .split_once('=')
                .ok_or_else(|| bad(format!("`{item}`: expected KIND=VALUE")))?;
            let (k, v) = (k.trim(), v.trim());
            if !FAULT_KINDS.contains(&k) {
                return Err(bad(format!(
                    "unknown fault `{k}`; faults: {}",
                    FAULT_KINDS.join(", ")
                )));
            }
            let x: f64 = v
                .parse()
                .map_err(|_| bad(format!("{k}: `{v}` is not a number")))?;
            if out.iter().any(|(o, _)| o == k) {
                return Err(bad(format!("{k} given twice")));
            }
            let mut one = FaultConfig::default();
            one.set(k, x)?;
            out.push((k.to_string(), x));
        }
        if out.is_empty() {
            return Err(bad("no fault given; expected KIND=VALUE,...".into()));
        }
        Ok(out)
    }

    /// Sets fault `kind` to `value` and checks it.
    pub fn set(&mut self, kind: &str, value: f64) -> Result<(), SimError> {
        let slot = self.field_mut(kind).ok_or_else(|| SimError::Config {
            field: "--faults".into(),
            message: format!("unknown fault `{kind}`; faults: {}", FAULT_KINDS.join(", ")),
        })?;
        *slot = value;
        self.validate()
    }

    /// The faults of `list` together.
    pub fn from_list(list: &[(String, f64)]) -> Result<FaultConfig, SimError> {
        let mut c = FaultConfig::default();
        for (k, v) in list {
            c.set(k, *v)?;
        }
        Ok(c)
    }

    /// Whether any fault is on.
    pub fn any(&self) -> bool {
        *self != FaultConfig::default()
    }

    /// Checks ranges; errors name the field.
    pub fn validate(&self) -> Result<(), SimError> {
        let check = |name: &str, v: f64, lo: f64, hi: f64| {
            if v.is_finite() && (lo..=hi).contains(&v) {
                Ok(())
            } else {
                Err(SimError::Config {
                    field: format!("sim.faults.{name}"),
                    message: format!("{v} is outside [{lo}, {hi}]"),
                })
            }
        };
        check("lidar_dropout", self.lidar_dropout, 0.0, 1.0)?;
        check("lidar_spurious", self.lidar_spurious, 0.0, 1.0)?;
        check("lidar_bias_m", self.lidar_bias_m, -10.0, 10.0)?;
        check("lidar_noise_m", self.lidar_noise_m, 0.0, 10.0)?;
        check("lidar_blackout_deg", self.lidar_blackout_deg, 0.0, 360.0)?;
        check("odom_drift", self.odom_drift, -1.0, 1.0)?;
        check("odom_slip", self.odom_slip, 0.0, 1.0)?;
        check("detector_fp", self.detector_fp, 0.0, 50.0)?;
        check("detector_fn", self.detector_fn, 0.0, 1.0)?;
        check("lidar_freeze_s", self.lidar_freeze_s, 0.0, 1e6)?;
        check("odom_freeze_s", self.odom_freeze_s, 0.0, 1e6)?;
        check("lidar_stop_s", self.lidar_stop_s, 0.0, 1e6)?;
        check("odom_stop_s", self.odom_stop_s, 0.0, 1e6)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_lists_and_refuses_bad_ones() {
        let l = FaultConfig::parse_list("lidar-dropout=0.3, odom-drift=0.02").unwrap();
        assert_eq!(
            l,
            vec![("lidar-dropout".into(), 0.3), ("odom-drift".into(), 0.02)]
        );
        let c = FaultConfig::from_list(&l).unwrap();
        assert_eq!(c.lidar_dropout, 0.3);
        assert_eq!(c.get("odom-drift"), Some(0.02));
        assert!(c.any() && !FaultConfig::default().any());
        for (bad, want) in [
            ("lidar-dropout=1.5", "outside"),
            ("lidar-dropout", "KIND=VALUE"),
            ("laser=1", "unknown fault"),
            ("odom-slip=x", "not a number"),
            ("odom-slip=nan", "outside"),
            ("odom-slip=0.1,odom-slip=0.2", "twice"),
            ("", "no fault"),
        ] {
            let e = FaultConfig::parse_list(bad).unwrap_err().to_string();
            assert!(e.contains(want), "{bad}: {e}");
        }
        for k in FAULT_KINDS {
            assert!(FaultConfig::default().get(k).is_some(), "{k}");
        }
    }
}
