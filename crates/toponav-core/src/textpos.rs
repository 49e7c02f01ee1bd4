//! Naming the field at a position of a TOML or JSON text, for one-line
//! error messages ("`sim.lidar.beams` (line 2, column 9): invalid type").
//!
//! Parsers report where they stopped (a byte span for TOML, a line and
//! column for JSON) but not the dotted path of the key there; these
//! helpers recover it from the text. They are heuristics over text that
//! may be malformed: they never fail, and give `None` when no key is found.

/// 1-based line and column (in characters) of byte `offset` in `text`.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = floor_boundary(text, offset.min(text.len()));
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// Byte offset of 1-based `line`, `column` (characters), clamped to `text`.
pub fn offset_of(text: &str, line: usize, column: usize) -> usize {
    let mut off = 0;
    for (i, l) in text.split_inclusive('\n').enumerate() {
        if i + 1 == line {
            let col = l
                .char_indices()
                .nth(column.saturating_sub(1))
                .map_or(l.len(), |(b, _)| b);
            return off + col;
        }
        off += l.len();
    }
    text.len()
}

fn floor_boundary(text: &str, mut i: usize) -> usize {
    while i > 0 && !text.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// The table header a TOML line opens (`[a.b]` or `[[a.b]]`), if it is one.
fn toml_header(line: &str) -> Option<String> {
    let t = line.trim();
    let inner = t.strip_prefix('[')?;
    let inner = inner.strip_prefix('[').unwrap_or(inner);
    let inner = inner.split(']').next().unwrap_or(inner);
    Some(clean_key(inner))
}

/// `a . "b"` -> `a.b`.
fn clean_key(k: &str) -> String {
    k.split('.')
        .map(|p| p.trim().trim_matches('"').trim_matches('\''))
        .collect::<Vec<_>>()
        .join(".")
}

/// The key a TOML `key = value` line assigns, if it has one.
fn toml_key(line: &str) -> Option<String> {
    let t = line.trim_start();
    if t.starts_with('#') || t.starts_with('[') {
        return None;
    }
    let (k, _) = t.split_once('=')?;
    let k = k.trim();
    let plain = |c: char| c.is_ascii_alphanumeric() || "_-.\"' ".contains(c);
    (!k.is_empty() && k.chars().all(plain)).then(|| clean_key(k))
}

/// The dotted path of the TOML key at byte `offset`: the table header
/// above it joined with the key assigned on its line (or on the nearest
/// line above, for a value spread over several lines). On a header line,
/// the header itself. With `missing` (a "missing field `x`" error, whose
/// position is the table), the table's path joined with `missing`.
pub fn toml_path_at(text: &str, offset: usize, missing: Option<&str>) -> Option<String> {
    let (line, _) = line_col(text, offset);
    let lines: Vec<&str> = text.lines().collect();
    let at = line.min(lines.len().max(1)) - 1;
    let header_at = |i: usize| lines.get(i).and_then(|l| toml_header(l));
    let table = (0..=at).rev().find_map(header_at);
    let join = |a: Option<String>, b: &str| match a {
        Some(a) if !a.is_empty() => format!("{a}.{b}"),
        _ => b.to_string(),
    };
    if let Some(m) = missing {
        return Some(join(table, m));
    }
    if let Some(h) = header_at(at) {
        return Some(h);
    }
    let key = (0..=at)
        .rev()
        .take_while(|&i| i == at || header_at(i).is_none())
        .find_map(|i| lines.get(i).and_then(|l| toml_key(l)))?;
    Some(join(table, &key))
}

/// One-line form of a TOML error: "field `PATH` (line L, column C): MESSAGE",
/// or "line L, column C: MESSAGE" when no key is found. `span` is the
/// parser's byte span, `message` its message without the source excerpt.
pub fn toml_error_line(text: &str, span: Option<std::ops::Range<usize>>, message: &str) -> String {
    let message = message.trim().replace('\n', "; ");
    let Some(span) = span else {
        return message;
    };
    let (line, col) = line_col(text, span.start);
    let missing = message
        .strip_prefix("missing field `")
        .and_then(|r| r.split('`').next());
    match toml_path_at(text, span.start, missing) {
        Some(p) => format!("field `{p}` (line {line}, column {col}): {message}"),
        None => format!("line {line}, column {col}: {message}"),
    }
}

/// The path (`nodes[3].x`) of the JSON value being read at byte `offset`:
/// the keys and array indices of the containers open there. A small
/// scanner over possibly malformed text: strings, escapes, brackets,
/// commas and colons only.
pub fn json_path_at(text: &str, offset: usize) -> Option<String> {
    enum Frame {
        Obj(Option<String>),
        Arr(usize),
    }
    let bytes = text.as_bytes();
    let end = offset.min(bytes.len());
    let mut stack: Vec<Frame> = Vec::new();
    let mut i = 0;
    let mut last_string: Option<String> = None;
    while i < end {
        match bytes[i] {
            b'"' => {
                let start = i + 1;
                i += 1;
                while i < bytes.len() && bytes[i] != b'"' {
                    if bytes[i] == b'\\' {
                        i += 1;
                    }
                    i += 1;
                }
                let s = text.get(start..i.min(bytes.len())).unwrap_or("");
                last_string = Some(s.to_string());
            }
            b'{' => stack.push(Frame::Obj(None)),
            b'[' => stack.push(Frame::Arr(0)),
            b'}' | b']' => {
                stack.pop();
            }
            b':' => {
                if let Some(Frame::Obj(k)) = stack.last_mut() {
                    *k = last_string.take();
                }
            }
            b',' => match stack.last_mut() {
                Some(Frame::Arr(n)) => *n += 1,
                Some(Frame::Obj(k)) => *k = None,
                None => {}
            },
            _ => {}
        }
        i += 1;
    }
    let mut out = String::new();
    for f in &stack {
        match f {
            Frame::Obj(Some(k)) => {
                if !out.is_empty() {
                    out.push('.');
                }
                out.push_str(k);
            }
            Frame::Obj(None) => {}
            Frame::Arr(n) => out.push_str(&format!("[{n}]")),
        }
    }
    (!out.is_empty()).then_some(out)
}

/// One-line form of a JSON error at 1-based `line`, `column`: the message
/// with the field path in front ("field `nodes[0].x`: invalid type ...").
pub fn json_error_line(text: &str, line: usize, column: usize, message: &str) -> String {
    let message = message.trim().replace('\n', "; ");
    if line == 0 {
        return message;
    }
    match json_path_at(text, offset_of(text, line, column)) {
        Some(p) => format!("field `{p}`: {message}"),
        None => message,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn toml_paths_name_table_and_key() {
        let t = "[sim.robot]\nradius = 0.3\n\n[sim.lidar]\nbeams = \"many\"\n";
        let off = t.find("\"many\"").unwrap();
        assert_eq!(line_col(t, off), (5, 9));
        assert_eq!(
            toml_path_at(t, off, None).as_deref(),
            Some("sim.lidar.beams")
        );
        assert_eq!(toml_path_at(t, 0, None).as_deref(), Some("sim.robot"));
        assert_eq!(
            toml_path_at(t, t.find("beams").unwrap(), Some("end")).as_deref(),
            Some("sim.lidar.end")
        );
        assert_eq!(
            toml_error_line(t, Some(off..off + 6), "invalid type: string \"many\", expected usize\n"),
            "field `sim.lidar.beams` (line 5, column 9): invalid type: string \"many\", expected usize"
        );
        let top = "name = \"x\"\nsize = [1, 2,\n  3]\n";
        assert_eq!(
            toml_path_at(top, top.find('3').unwrap(), None).as_deref(),
            Some("size")
        );
        assert_eq!(toml_path_at(top, 0, Some("size")).as_deref(), Some("size"));
    }

    #[test]
    fn json_paths_follow_keys_and_indices() {
        let t = r#"{"schema": 1, "nodes": [{"id": 0}, {"id": 1, "x": "a"}]}"#;
        let off = t.find("\"a\"").unwrap();
        assert_eq!(json_path_at(t, off).as_deref(), Some("nodes[1].x"));
        assert_eq!(json_path_at(t, 0), None);
        assert_eq!(offset_of("ab\ncd", 2, 2), 4);
        assert_eq!(
            json_error_line(t, 1, off + 1, "invalid type"),
            "field `nodes[1].x`: invalid type"
        );
        // Malformed text never panics.
        for s in ["", "{", "[\"\\", "{\"a\":[1,2", "\u{e9}\"x"] {
            for o in 0..=s.len() + 1 {
                let _ = json_path_at(s, o);
                let _ = toml_path_at(s, o, None);
                let _ = line_col(s, o);
            }
        }
    }
}
