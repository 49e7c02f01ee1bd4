//! Serde shapes CDR needs that serde's derive does not give directly:
//! fixed arrays longer than 32 (`float64[36]`) and `uint8[]` as one block.

use serde::de::{Error as _, SeqAccess, Visitor};
use serde::ser::SerializeTuple;
use serde::{Deserializer, Serializer};
use std::fmt;

/// A `float64[36]` covariance: row-major 6x6 over (x, y, z, roll, pitch,
/// yaw), units m^2, m*rad, rad^2. In CDR a fixed array has no length prefix.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Covariance(pub [f64; 36]);

impl Default for Covariance {
    fn default() -> Self {
        Self([0.0; 36])
    }
}

impl Covariance {
    /// A diagonal covariance with `diag` (six variances).
    pub fn diagonal(diag: [f64; 6]) -> Self {
        let mut c = [0.0; 36];
        for (i, d) in diag.iter().enumerate() {
            c[i * 7] = *d;
        }
        Self(c)
    }
}

impl serde::Serialize for Covariance {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut t = s.serialize_tuple(36)?;
        for v in &self.0 {
            t.serialize_element(v)?;
        }
        t.end()
    }
}

impl<'de> serde::Deserialize<'de> for Covariance {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Covariance;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("36 float64 values")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Covariance, A::Error> {
                let mut c = [0.0; 36];
                for (i, slot) in c.iter_mut().enumerate() {
                    *slot = seq
                        .next_element()?
                        .ok_or_else(|| A::Error::invalid_length(i, &self))?;
                }
                Ok(Covariance(c))
            }
        }
        d.deserialize_tuple(36, V)
    }
}

/// `uint8[]` as a length-prefixed block of bytes (same bytes as a sequence
/// of `uint8`, without a per-element call). Use with `#[serde(with = ...)]`.
pub mod bytes {
    use super::*;

    /// Serialises a byte vector as CDR `sequence<uint8>`.
    pub fn serialize<S: Serializer>(v: &[u8], s: S) -> Result<S::Ok, S::Error> {
        s.serialize_bytes(v)
    }

    /// Deserialises CDR `sequence<uint8>`.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<u8>, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Vec<u8>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a byte sequence")
            }
            fn visit_bytes<E: serde::de::Error>(self, v: &[u8]) -> Result<Vec<u8>, E> {
                Ok(v.to_vec())
            }
            fn visit_byte_buf<E: serde::de::Error>(self, v: Vec<u8>) -> Result<Vec<u8>, E> {
                Ok(v)
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Vec<u8>, A::Error> {
                let mut out = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(1 << 24));
                while let Some(b) = seq.next_element()? {
                    out.push(b);
                }
                Ok(out)
            }
        }
        d.deserialize_byte_buf(V)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cdr;
    use serde::{Deserialize, Serialize};

    #[derive(Debug, PartialEq, Serialize, Deserialize)]
    struct WithBytes {
        a: u8,
        #[serde(with = "bytes")]
        data: Vec<u8>,
    }

    #[test]
    fn covariance_is_36_doubles_without_length() {
        let c = Covariance::diagonal([1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        let b = cdr::encode(&c);
        assert_eq!(b.len(), 36 * 8);
        assert_eq!(cdr::decode::<Covariance>(&b), c);
        assert_eq!(c.0[35], 6.0);
    }

    #[test]
    fn bytes_are_a_length_prefixed_uint8_sequence() {
        let v = WithBytes {
            a: 7,
            data: vec![1, 2, 3],
        };
        let b = cdr::encode(&v);
        // uint8, 3 bytes padding to align the uint32 length, length, data.
        assert_eq!(b, [7, 0, 0, 0, 3, 0, 0, 0, 1, 2, 3]);
        assert_eq!(cdr::decode::<WithBytes>(&b), v);
        // The same bytes as a plain `Vec<u8>` sequence.
        #[derive(Serialize)]
        struct Plain {
            a: u8,
            data: Vec<u8>,
        }
        assert_eq!(
            cdr::encode(&Plain {
                a: 7,
                data: vec![1, 2, 3]
            }),
            b
        );
    }
}
