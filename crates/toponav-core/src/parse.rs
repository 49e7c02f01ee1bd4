//! Reading TOML and JSON text into typed values, with one-line errors that
//! name the exact key path of the bad value (`sim.lidar.beams`,
//! `nodes[3].x`): `serde_path_to_error` follows the path while the value
//! is deserialised, so nothing is guessed from the text.
//!
//! Messages: "field `PATH` (line L, column C): MESSAGE" for TOML, "field
//! `PATH`: MESSAGE" for JSON (serde_json's message carries the line and
//! column); without a path (a syntax error before any key) just the
//! position, the message and the text of that line. A "missing field `x`"
//! error names the table joined with `x`.

use serde::de::DeserializeOwned;

/// Deserialises TOML `text`; the error is the one-line message.
pub fn from_toml<T: DeserializeOwned>(text: &str) -> Result<T, String> {
    let de = toml::Deserializer::new(text);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = key_path(e.path());
        let inner = e.into_inner();
        let message = one_line(inner.message());
        let at = inner.span().map(|s| line_col(text, s.start));
        match (field(path, &message), at) {
            (Some(p), Some((l, c))) => format!("field `{p}` (line {l}, column {c}): {message}"),
            (Some(p), None) => format!("field `{p}`: {message}"),
            (None, Some((l, c))) => format!(
                "line {l}, column {c}: {message}, in `{}`",
                line_text(text, l)
            ),
            (None, None) => message,
        }
    })
}

/// Deserialises JSON `text` (trailing characters after the value are an
/// error, as in `serde_json::from_str`); the error is the one-line message.
pub fn from_json<T: DeserializeOwned>(text: &str) -> Result<T, String> {
    let mut de = serde_json::Deserializer::from_str(text);
    let value = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = key_path(e.path());
        let message = one_line(&e.into_inner().to_string());
        match field(path, &message) {
            Some(p) => format!("field `{p}`: {message}"),
            None => message,
        }
    })?;
    de.end().map_err(|e| one_line(&e.to_string()))?;
    Ok(value)
}

/// [`from_json`] over bytes, which must be UTF-8.
pub fn from_json_slice<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, String> {
    let text = std::str::from_utf8(bytes)
        .map_err(|e| format!("not UTF-8 text: invalid byte at offset {}", e.valid_up_to()))?;
    from_json(text)
}

/// The path as text, `None` when empty (the top level).
fn key_path(p: &serde_path_to_error::Path) -> Option<String> {
    (p.iter().next().is_some()).then(|| p.to_string())
}

/// The field to name: the path, joined with the key a "missing field"
/// message names (the path is then that of the table lacking it).
fn field(path: Option<String>, message: &str) -> Option<String> {
    let missing = message
        .strip_prefix("missing field `")
        .and_then(|r| r.split('`').next());
    match (path, missing) {
        (Some(p), Some(m)) => Some(format!("{p}.{m}")),
        (None, Some(m)) => Some(m.to_string()),
        (p, None) => p,
    }
}

/// Line `l` (1-based) of `text`, trimmed, at most 60 characters: where a
/// syntax error (found before any key could be read) stopped.
fn line_text(text: &str, l: usize) -> String {
    let line = text.lines().nth(l.saturating_sub(1)).unwrap_or("").trim();
    match line.char_indices().nth(60) {
        Some((i, _)) => format!("{}...", &line[..i]),
        None => line.to_string(),
    }
}

fn one_line(message: &str) -> String {
    message.trim().replace('\n', "; ")
}

/// 1-based line and column (in characters) of byte `offset` in `text`.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while offset > 0 && !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Lidar {
        beams: usize,
        #[serde(default)]
        range: f64,
    }

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Sim {
        lidar: Lidar,
    }

    #[derive(Debug, Deserialize)]
    #[allow(dead_code)]
    struct File {
        sim: Sim,
        #[serde(default)]
        nodes: Vec<Node>,
    }

    #[derive(Debug, Deserialize)]
    #[allow(dead_code)]
    struct Node {
        x: f64,
    }

    #[test]
    fn toml_errors_name_the_exact_key() {
        let t = "[sim.lidar]\nbeams = \"many\"\n";
        let e = from_toml::<File>(t).unwrap_err();
        assert!(
            e.starts_with("field `sim.lidar.beams` (line 2, column 9): invalid type: string"),
            "{e}"
        );
        let e = from_toml::<File>("[sim.lidar]\nbeems = 3\n").unwrap_err();
        assert!(e.starts_with("field `sim.lidar.beems`"), "{e}");
        assert!(e.contains("unknown field `beems`"), "{e}");
        let e = from_toml::<File>("[sim.lidar]\nrange = 3.0\n").unwrap_err();
        assert!(e.starts_with("field `sim.lidar.beams`"), "{e}");
        assert!(e.contains("missing field `beams`"), "{e}");
        let e = from_toml::<File>("[sim\n").unwrap_err();
        assert!(e.starts_with("line 1, column"), "{e}");
        assert!(e.ends_with(", in `[sim`"), "{e}");
        assert_eq!(
            from_toml::<File>("[sim.lidar]\nbeams = 360\n")
                .unwrap()
                .sim
                .lidar
                .beams,
            360
        );
    }

    #[test]
    fn json_errors_name_keys_and_indices() {
        let t = r#"{"sim": {"lidar": {"beams": 1}}, "nodes": [{"x": 0}, {"x": "a"}]}"#;
        let e = from_json::<File>(t).unwrap_err();
        assert!(e.starts_with("field `nodes[1].x`: invalid type"), "{e}");
        assert!(e.contains("line 1 column"), "{e}");
        let e = from_json::<File>(r#"{"sim": {"lidar": {"beams": 1}}} x"#).unwrap_err();
        assert!(e.contains("trailing characters"), "{e}");
        assert!(from_json_slice::<File>(b"\xff")
            .unwrap_err()
            .starts_with("not UTF-8"));
        assert_eq!(line_col("ab\ncd", 4), (2, 2));
        assert_eq!(line_col("\u{e9}x", 1), (1, 1));
    }
}
