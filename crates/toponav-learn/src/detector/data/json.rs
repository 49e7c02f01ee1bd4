//! Checked access to JSON values, with errors that name the file and the
//! field path (`images[3].boxes[0].bbox`).

use std::path::Path;

use serde_json::Value;

use crate::error::LearnError;

/// A `BadFile` error for `field` of `file`.
pub(crate) fn bad(file: &str, field: impl Into<String>, message: impl Into<String>) -> LearnError {
    LearnError::BadFile {
        path: file.to_string(),
        field: field.into(),
        message: message.into(),
    }
}

/// Reads and parses a JSON file.
pub(crate) fn read_json(path: &Path) -> Result<Value, LearnError> {
    let file = path.display().to_string();
    // Label files (COCO annotations) can be large: the cap is 1 GiB.
    let bytes = toponav_core::fsutil::read_regular(path, 1 << 30).map_err(|e| LearnError::Io {
        path: file.clone(),
        message: e.to_string(),
    })?;
    serde_json::from_slice(&bytes).map_err(|e| bad(&file, "(json)", e.to_string()))
}

/// Field `key` of the object at `parent` (a path, `""` for the root).
pub(crate) fn get<'v>(
    obj: &'v Value,
    key: &str,
    file: &str,
    parent: &str,
) -> Result<&'v Value, LearnError> {
    let field = if parent.is_empty() {
        key.to_string()
    } else {
        format!("{parent}.{key}")
    };
    match obj {
        Value::Object(m) => m.get(key).ok_or_else(|| bad(file, field, "missing")),
        _ => Err(bad(
            file,
            if parent.is_empty() { "(root)" } else { parent },
            "expected an object",
        )),
    }
}

/// A finite number.
pub(crate) fn num(v: &Value, file: &str, field: &str) -> Result<f64, LearnError> {
    match v.as_f64() {
        Some(x) if x.is_finite() => Ok(x),
        _ => Err(bad(
            file,
            field,
            format!("expected a finite number, found {v}"),
        )),
    }
}

/// A non-negative integer no larger than `max`.
pub(crate) fn uint(v: &Value, file: &str, field: &str, max: u64) -> Result<u64, LearnError> {
    match v.as_u64() {
        Some(x) if x <= max => Ok(x),
        _ => Err(bad(
            file,
            field,
            format!("expected an integer in 0..={max}, found {v}"),
        )),
    }
}

/// A string.
pub(crate) fn string<'v>(v: &'v Value, file: &str, field: &str) -> Result<&'v str, LearnError> {
    v.as_str()
        .ok_or_else(|| bad(file, field, format!("expected a string, found {v}")))
}

/// An array.
pub(crate) fn arr<'v>(v: &'v Value, file: &str, field: &str) -> Result<&'v [Value], LearnError> {
    v.as_array()
        .map(|a| a.as_slice())
        .ok_or_else(|| bad(file, field, "expected an array"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn accessors_check_types_and_name_fields() {
        let v = json!({"a": {"n": 1.5, "i": -3, "s": "x", "l": [1]}});
        let a = get(&v, "a", "f.json", "").expect("a");
        assert_eq!(
            num(get(a, "n", "f.json", "a").expect("n"), "f.json", "a.n").ok(),
            Some(1.5)
        );
        let e = uint(get(a, "i", "f.json", "a").expect("i"), "f.json", "a.i", 10).unwrap_err();
        assert_eq!(
            e.to_string(),
            "f.json: a.i: expected an integer in 0..=10, found -3"
        );
        assert!(string(get(a, "s", "f.json", "a").expect("s"), "f.json", "a.s").is_ok());
        assert!(arr(get(a, "s", "f.json", "a").expect("s"), "f.json", "a.s").is_err());
        let e = get(a, "zz", "f.json", "a").unwrap_err();
        assert_eq!(e.to_string(), "f.json: a.zz: missing");
        assert!(get(&json!([1]), "k", "f.json", "").is_err());
    }
}
