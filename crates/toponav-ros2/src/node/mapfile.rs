//! Saving and loading the topological map (`topomap.json`, the format of
//! `toponav run`), so a robot can resume a mission with what it learned.
//! Saves are atomic (temporary file, fsync, rename): a crash leaves the old
//! map or the new one, never half a file.

use crate::error::bad;
use anyhow::{Context, Result};
use std::path::Path;

/// Reads a map file; errors (exit status 2) name the file.
pub fn load(path: &Path) -> Result<String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| bad(format!("{}: cannot read the map: {e}", path.display())))?;
    let v: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| bad(format!("{}: not a topomap.json: {e}", path.display())))?;
    if v.get("nodes").and_then(|n| n.as_array()).is_none() {
        return Err(bad(format!(
            "{}: field `nodes`: expected the array of a topomap.json",
            path.display()
        )));
    }
    Ok(text)
}

/// Writes `json` to `path` atomically.
pub fn save(path: &Path, json: &str) -> Result<()> {
    toponav_core::fsutil::write_atomic(path, json.as_bytes())
        .with_context(|| format!("{}: cannot save the map", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::code_for;

    #[test]
    fn saves_atomically_and_loads_back() {
        let dir = std::env::temp_dir().join(format!("toponav-ros2-map-{}", std::process::id()));
        let p = dir.join("sub/topomap.json");
        save(&p, r#"{"schema": 1, "nodes": [], "edges": []}"#).expect("saves");
        assert!(load(&p).expect("loads").contains("schema"));
        let bad_file = dir.join("bad.json");
        std::fs::write(&bad_file, "{\"schema\": 1}").expect("writes");
        let e = load(&bad_file).expect_err("no nodes");
        assert_eq!(code_for(&e), 2);
        assert!(e.to_string().contains("bad.json"));
        let e = load(&dir.join("missing.json")).expect_err("missing");
        assert_eq!(code_for(&e), 2);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
