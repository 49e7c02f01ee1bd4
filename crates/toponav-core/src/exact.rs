//! Fixed-length number arrays for serde: TOML's serde support lets an
//! array with extra elements through into a `[f64; N]` (`size = [20, 20, 5]`
//! would silently drop the 5), so config and world fields use these with
//! `#[serde(deserialize_with = ...)]`.

use serde::{de::Error, Deserialize, Deserializer};

/// An array of exactly `N` numbers.
pub fn exact_array<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<[f64; N], D::Error> {
    let v: Vec<f64> = Vec::deserialize(d)?;
    <[f64; N]>::try_from(v.as_slice())
        .map_err(|_| Error::custom(format!("expected an array of {N} numbers, got {}", v.len())))
}

/// A list of arrays of exactly `N` numbers each; a wrong one is named as
/// `{item} {index}: expected {shape} ({N} numbers)`.
pub fn exact_rows<'de, D: Deserializer<'de>, const N: usize>(
    d: D,
    item: &str,
    shape: &str,
) -> Result<Vec<[f64; N]>, D::Error> {
    let v: Vec<Vec<f64>> = Vec::deserialize(d)?;
    v.iter()
        .enumerate()
        .map(|(i, p)| {
            <[f64; N]>::try_from(p.as_slice()).map_err(|_| {
                Error::custom(format!(
                    "{item} {i}: expected {shape} ({N} numbers), got {}",
                    p.len()
                ))
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, serde::Deserialize)]
    struct T {
        #[serde(deserialize_with = "exact_array")]
        a: [f64; 2],
        #[serde(deserialize_with = "rows")]
        r: Vec<[f64; 2]>,
    }

    fn rows<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<[f64; 2]>, D::Error> {
        exact_rows(d, "point", "[x, y]")
    }

    #[test]
    fn extra_or_missing_elements_are_refused() {
        let ok: T = serde_json::from_str(r#"{"a": [1, 2], "r": [[1, 2], [3, 4]]}"#).unwrap();
        assert_eq!(ok.a, [1.0, 2.0]);
        assert_eq!(ok.r, vec![[1.0, 2.0], [3.0, 4.0]]);
        let e = serde_json::from_str::<T>(r#"{"a": [1, 2, 3], "r": []}"#).unwrap_err();
        assert!(
            e.to_string()
                .contains("expected an array of 2 numbers, got 3"),
            "{e}"
        );
        let e = serde_json::from_str::<T>(r#"{"a": [1, 2], "r": [[1, 2], [3]]}"#).unwrap_err();
        assert!(
            e.to_string()
                .contains("point 1: expected [x, y] (2 numbers), got 1"),
            "{e}"
        );
    }
}
