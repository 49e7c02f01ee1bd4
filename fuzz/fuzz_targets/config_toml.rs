//! The configuration parser: `TopoNavConfig` from TOML text, then its
//! validation, as `--config FILE.toml` does. Any input must give a config
//! or an error, never a panic; a valid config must survive a round trip.
#![no_main]

use libfuzzer_sys::fuzz_target;
use toponav_eval::TopoNavConfig;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(cfg) = toml::from_str::<TopoNavConfig>(text) else {
        return;
    };
    if cfg.validate().is_err() {
        return;
    }
    // What the runs derive from a valid config must not panic either.
    let _ = cfg.toponav_for_sim();
    let _ = cfg.dwa_for_robot();
    // The resolved config is written into every run folder and read back.
    let written = toml::to_string(&cfg).expect("a valid config serialises");
    let back: TopoNavConfig = toml::from_str(&written).expect("the written config parses");
    back.validate().expect("the written config validates");
});
