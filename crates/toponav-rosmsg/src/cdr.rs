//! CDR encoding of the messages: the little-endian body RustDDS puts on
//! the wire (XCDR1), and the same body behind the 4-byte encapsulation
//! header rosbag2 stores.

use serde::{de::DeserializeOwned, Serialize};

/// Why a message could not be encoded or decoded.
pub type CdrError = cdr_encoding::Error;

/// The encapsulation header of little-endian plain CDR (`CDR_LE`):
/// representation identifier 0x0001, options 0.
pub const CDR_LE_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// Little-endian CDR body (no encapsulation header).
pub fn to_body<T: Serialize>(v: &T) -> Result<Vec<u8>, CdrError> {
    cdr_encoding::to_vec::<T, byteorder::LittleEndian>(v)
}

/// A serialised message as rosbag2 stores it: [`CDR_LE_HEADER`], then the
/// body.
pub fn to_message<T: Serialize>(v: &T) -> Result<Vec<u8>, CdrError> {
    let mut out = CDR_LE_HEADER.to_vec();
    out.extend(to_body(v)?);
    Ok(out)
}

/// Decodes a little-endian CDR body.
pub fn from_body<T: DeserializeOwned>(b: &[u8]) -> Result<T, CdrError> {
    cdr_encoding::from_bytes::<T, byteorder::LittleEndian>(b).map(|(v, _)| v)
}

#[cfg(test)]
pub(crate) fn encode<T: Serialize>(v: &T) -> Vec<u8> {
    to_body(v).expect("encodes")
}

#[cfg(test)]
pub(crate) fn decode<T: DeserializeOwned>(b: &[u8]) -> T {
    from_body(b).expect("decodes")
}

#[cfg(test)]
mod tests {
    use crate::std_msgs::Header;

    #[test]
    fn a_message_is_the_header_then_the_body() {
        let h = Header::new(1.5, "odom");
        let m = super::to_message(&h).expect("encodes");
        assert_eq!(&m[..4], &super::CDR_LE_HEADER);
        assert_eq!(&m[4..], &super::encode(&h)[..]);
        assert_eq!(super::decode::<Header>(&m[4..]), h);
    }
}
