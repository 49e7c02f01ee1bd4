//! The map_server YAML document, read with a YAML parser (`serde_norway`,
//! libyaml's grammar) into flat entries: each top-level key with its value
//! and line. Any YAML is parsed as YAML (comments, quotes, flow and block
//! sequences, a flow mapping for the whole document); what map_server's
//! keys cannot hold (a nested mapping, a list of lists) reaches the key's
//! type check as a value of the wrong type.

use std::path::Path;

use serde_norway::Value as Yaml;

use crate::error::MapError;

/// A value as written in the file.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Value {
    /// Nothing after the colon (YAML null).
    Empty,
    /// A scalar (string, number or boolean), as text.
    Scalar(String),
    /// A sequence of scalars, as text.
    List(Vec<String>),
    /// Something no map_server key holds (a mapping, nested sequences),
    /// in YAML's flow form.
    Nested(String),
}

impl Value {
    /// The value as the user wrote it, for error messages.
    pub(crate) fn describe(&self) -> String {
        match self {
            Value::Empty => String::new(),
            Value::Scalar(s) | Value::Nested(s) => s.clone(),
            Value::List(items) => format!("[{}]", items.join(", ")),
        }
    }
}

/// One top-level `key: value` entry with its 1-based line number.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Entry {
    pub key: String,
    pub value: Value,
    pub line: usize,
}

/// The top-level entries of `text`, in file order. A YAML error (syntax, a
/// duplicate key) names its line; a document that is not a mapping is a
/// syntax error at line 1; an empty document has no entries.
pub(crate) fn parse_entries(text: &str, path: &Path) -> Result<Vec<Entry>, MapError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let syntax = |line: usize, reason: String| MapError::Syntax {
        path: path.to_path_buf(),
        line,
        reason,
    };
    let doc: Yaml = serde_norway::from_str(text).map_err(|e| {
        let line = e.location().map_or(1, |l| l.line());
        let message = e.to_string();
        // libyaml's message carries its own position: ours is in front.
        let reason = match message.find(" at line ") {
            Some(i) => message[..i].to_string(),
            None => message,
        };
        match reason
            .strip_prefix("duplicate entry with key \"")
            .and_then(|r| r.strip_suffix('"'))
        {
            Some(key) => MapError::DuplicateKey {
                path: path.to_path_buf(),
                line,
                key: key.to_string(),
            },
            None => syntax(line, reason),
        }
    })?;
    let map = match doc {
        Yaml::Null => return Ok(Vec::new()),
        Yaml::Mapping(m) => m,
        other => {
            return Err(syntax(
                1,
                format!(
                    "expected `key: value` lines, found the document `{}`",
                    flow(&other)
                ),
            ))
        }
    };
    let mut entries = Vec::with_capacity(map.len());
    for (k, v) in map {
        let key = match k {
            Yaml::String(s) => s,
            other => {
                return Err(syntax(
                    1,
                    format!("a key must be a name, found `{}`", flow(&other)),
                ))
            }
        };
        let line = key_line(text, &key);
        entries.push(Entry {
            value: value_of(&v),
            key,
            line,
        });
    }
    Ok(entries)
}

fn value_of(v: &Yaml) -> Value {
    match v {
        Yaml::Null => Value::Empty,
        Yaml::Sequence(items) => match items.iter().map(scalar).collect() {
            Some(list) => Value::List(list),
            None => Value::Nested(flow(v)),
        },
        _ => scalar(v).map_or_else(|| Value::Nested(flow(v)), Value::Scalar),
    }
}

/// A scalar's text: strings as they are, numbers in a form
/// [`parse_f64`] reads back exactly (`.nan`, `.inf` for the specials).
fn scalar(v: &Yaml) -> Option<String> {
    match v {
        Yaml::String(s) => Some(s.clone()),
        Yaml::Bool(b) => Some(b.to_string()),
        Yaml::Number(n) => Some(match n.as_f64() {
            Some(x) if x.is_nan() => ".nan".into(),
            Some(x) if x.is_infinite() => if x > 0.0 { ".inf" } else { "-.inf" }.into(),
            _ => n.to_string(),
        }),
        _ => None,
    }
}

/// A value in one line of YAML flow style, for messages.
fn flow(v: &Yaml) -> String {
    match v {
        Yaml::Null => "null".into(),
        Yaml::Sequence(items) => {
            format!(
                "[{}]",
                items.iter().map(flow).collect::<Vec<_>>().join(", ")
            )
        }
        Yaml::Mapping(m) => format!(
            "{{{}}}",
            m.iter()
                .map(|(k, v)| format!("{}: {}", flow(k), flow(v)))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        Yaml::Tagged(t) => format!("{} {}", t.tag, flow(&t.value)),
        other => scalar(other).unwrap_or_default(),
    }
}

/// The 1-based line where top-level `key` is written (`key:` at column 0,
/// bare or quoted), for messages; 1 when it is not on a line of its own
/// (a flow mapping).
fn key_line(text: &str, key: &str) -> usize {
    let forms = [key.to_string(), format!("\"{key}\""), format!("'{key}'")];
    text.lines()
        .position(|l| {
            forms.iter().any(|f| {
                l.strip_prefix(f.as_str())
                    .is_some_and(|rest| rest.trim_start().starts_with(':'))
            })
        })
        .map_or(1, |i| i + 1)
}

/// Parses a YAML number (`0.05`, `-1e-3`, `10`, `.inf`, `-.inf`, `.nan`);
/// a string holding one (`'0.05'`) counts, as map_server reads it.
pub(crate) fn parse_f64(text: &str) -> Option<f64> {
    let t = text.trim();
    let (sign, body) = match t.strip_prefix('-') {
        Some(b) => (-1.0, b),
        None => (1.0, t.strip_prefix('+').unwrap_or(t)),
    };
    match body {
        ".inf" | ".Inf" | ".INF" => return Some(sign * f64::INFINITY),
        ".nan" | ".NaN" | ".NAN" => return Some(f64::NAN),
        _ => {}
    }
    // Rust's parser accepts exactly the decimal forms we want, plus `inf`/`nan`
    // spellings, which the finiteness checks downstream refuse anyway.
    t.parse::<f64>().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entries(text: &str) -> Result<Vec<Entry>, MapError> {
        parse_entries(text, Path::new("t.yaml"))
    }

    #[test]
    fn reads_the_map_saver_format() {
        let e = entries(
            "image: map.pgm\nresolution: 0.050000\norigin: [-10.000000, -10.000000, 0.000000]\n\
             negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n\n",
        )
        .unwrap();
        assert_eq!(e.len(), 6);
        assert_eq!(e[0].value, Value::Scalar("map.pgm".into()));
        let Value::List(origin) = &e[2].value else {
            panic!("{:?}", e[2].value)
        };
        let origin: Vec<f64> = origin.iter().map(|s| parse_f64(s).unwrap()).collect();
        assert_eq!(origin, [-10.0, -10.0, 0.0]);
        assert_eq!(parse_f64(&e[1].value.describe()), Some(0.05));
        assert_eq!(e[5].line, 6);
    }

    #[test]
    fn comments_quotes_block_sequences_and_flow_mappings() {
        let e = entries(
            "# header\nimage: \"my map#1.pgm\" # trailing\nname: 'it''s'\nurl: a#b\norigin:\n  - 1\n  - '2'\n  - .nan\n",
        )
        .unwrap();
        assert_eq!(e[0].value, Value::Scalar("my map#1.pgm".into()));
        assert_eq!(e[1].value, Value::Scalar("it's".into()));
        assert_eq!(e[2].value, Value::Scalar("a#b".into()));
        assert_eq!(
            e[3].value,
            Value::List(vec!["1".into(), "2".into(), ".nan".into()])
        );
        assert_eq!((e[0].line, e[3].line), (2, 5));
        let f = entries("{image: m.pgm, resolution: 0.1}").unwrap();
        assert_eq!((f[1].key.as_str(), f[1].line), ("resolution", 1));
        assert_eq!(
            entries("origin: {x: 1}\n").unwrap()[0].value,
            Value::Nested("{x: 1}".into())
        );
        assert!(entries("# nothing\n").unwrap().is_empty());
    }

    #[test]
    fn refuses_what_is_not_yaml_or_not_a_mapping() {
        for (text, line) in [
            ("image map.pgm\nresolution: 1\n", 2),
            ("origin: [1, 2\n", 2),
            ("image: \"map.pgm\n", 2),
            ("- 1\n", 1),
            ("42\n", 1),
        ] {
            match entries(text) {
                Err(MapError::Syntax { line: l, .. }) => assert_eq!(l, line, "{text:?}"),
                other => panic!("{text:?}: {other:?}"),
            }
        }
        assert!(matches!(
            entries("a: 1\na: 2\n"),
            Err(MapError::DuplicateKey { ref key, .. }) if key == "a"
        ));
    }

    #[test]
    fn yaml_numbers() {
        assert_eq!(parse_f64("0.05"), Some(0.05));
        assert_eq!(parse_f64("-1e-3"), Some(-0.001));
        assert_eq!(parse_f64("+10"), Some(10.0));
        assert_eq!(parse_f64("-.inf"), Some(f64::NEG_INFINITY));
        assert!(parse_f64(".nan").is_some_and(f64::is_nan));
        assert_eq!(parse_f64("fast"), None);
        assert_eq!(parse_f64(""), None);
    }
}
