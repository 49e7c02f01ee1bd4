//! The topological-map loader (`topomap.json`, `--prior-map`) on arbitrary
//! text. Any input must give a map or a `TopoMapError`, never a panic; a
//! loaded map must save and load back to the same map.
#![no_main]

use libfuzzer_sys::fuzz_target;
use toponav_map::TopoMap;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(map) = TopoMap::from_json(text, "fuzz.json") else {
        return;
    };
    let json = map.to_json();
    let back = TopoMap::from_json(&json, "round trip").expect("a saved map loads");
    assert_eq!(back.to_json(), json);
});
