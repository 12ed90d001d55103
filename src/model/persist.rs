//! Versioned, portable snapshots of a model's whole state (history included).
//!
//! Layout, little-endian: magic `DBTDSNAP` (8 bytes), format version (u32), kind tag
//! (u32: 1 = whole model, 2 = bit-rock interaction alone), payload length (u64), payload
//! (postcard encoding of the serde value), CRC-32 of everything before it (u32). Floats are
//! stored bit-exactly, so a restored model steps on bitwise as the original would.

use serde::{Serialize, de::DeserializeOwned};
use std::fmt;

/// First bytes of every snapshot.
pub const MAGIC: &[u8; 8] = b"DBTDSNAP";
/// Version of the snapshot format; bumped whenever the serialized state changes.
pub const FORMAT_VERSION: u32 = 2;
const HEADER: usize = 8 + 4 + 4 + 8;

/// What a snapshot holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u32)]
pub enum SnapshotKind {
    /// A whole [`crate::model::Model`].
    Model = 1,
    /// A [`crate::model::BitRock`] alone.
    BitRock = 2,
}

/// Why a snapshot was refused.
#[derive(Clone, Debug, PartialEq)]
pub enum SnapshotError {
    /// Fewer bytes than the header and checksum need, or than the header announces.
    Truncated { len: usize, needed: usize },
    /// Not a dbtd snapshot.
    BadMagic,
    /// Written by another format version.
    Version { found: u32, expected: u32 },
    /// Holds another kind of state.
    Kind { found: u32, expected: u32 },
    /// The checksum does not match: the bytes were altered.
    Checksum,
    /// The payload does not decode, or decodes to invalid parameters.
    Invalid(String),
}

impl fmt::Display for SnapshotError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SnapshotError::Truncated { len, needed } => {
                write!(
                    f,
                    "state of {len} bytes is truncated ({needed} bytes needed)"
                )
            }
            SnapshotError::BadMagic => write!(f, "bytes are not a dbtd state (bad magic)"),
            SnapshotError::Version { found, expected } => {
                write!(
                    f,
                    "state format version {found} is not the supported version {expected}"
                )
            }
            SnapshotError::Kind { found, expected } => {
                write!(f, "state holds kind {found}, expected kind {expected}")
            }
            SnapshotError::Checksum => write!(f, "state checksum does not match: corrupted bytes"),
            SnapshotError::Invalid(m) => write!(f, "state does not decode: {m}"),
        }
    }
}

impl std::error::Error for SnapshotError {}

/// Encodes `value` as a snapshot of `kind`.
pub fn encode<T: Serialize>(kind: SnapshotKind, value: &T) -> Vec<u8> {
    let payload = postcard::to_stdvec(value).expect("model state always serializes");
    let mut out = Vec::with_capacity(HEADER + payload.len() + 4);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&(kind as u32).to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&payload);
    let crc = crc32fast::hash(&out);
    out.extend_from_slice(&crc.to_le_bytes());
    out
}

/// Decodes a snapshot of `kind`, checking magic, version, kind, length and checksum.
pub fn decode<T: DeserializeOwned>(kind: SnapshotKind, bytes: &[u8]) -> Result<T, SnapshotError> {
    if bytes.len() < HEADER + 4 {
        return Err(SnapshotError::Truncated {
            len: bytes.len(),
            needed: HEADER + 4,
        });
    }
    if &bytes[..8] != MAGIC {
        return Err(SnapshotError::BadMagic);
    }
    let u32_at = |i: usize| u32::from_le_bytes(bytes[i..i + 4].try_into().expect("4 bytes"));
    let version = u32_at(8);
    if version != FORMAT_VERSION {
        return Err(SnapshotError::Version {
            found: version,
            expected: FORMAT_VERSION,
        });
    }
    let found = u32_at(12);
    if found != kind as u32 {
        return Err(SnapshotError::Kind {
            found,
            expected: kind as u32,
        });
    }
    let len = u64::from_le_bytes(bytes[16..24].try_into().expect("8 bytes"));
    let needed = (HEADER as u64).saturating_add(len).saturating_add(4);
    if (bytes.len() as u64) != needed {
        return Err(SnapshotError::Truncated {
            len: bytes.len(),
            needed: needed.min(usize::MAX as u64) as usize,
        });
    }
    let end = HEADER + len as usize;
    if crc32fast::hash(&bytes[..end]) != u32_at(end) {
        return Err(SnapshotError::Checksum);
    }
    postcard::from_bytes(&bytes[HEADER..end]).map_err(|e| SnapshotError::Invalid(e.to_string()))
}

/// Reads the declared total length of a snapshot from its header (for importers that
/// receive a buffer larger than the state), or `None` if the header is incomplete.
pub fn declared_len(bytes: &[u8]) -> Option<usize> {
    if bytes.len() < HEADER || &bytes[..8] != MAGIC {
        return None;
    }
    let len = u64::from_le_bytes(bytes[16..24].try_into().ok()?);
    usize::try_from(len).ok()?.checked_add(HEADER + 4)
}

impl crate::model::Model {
    /// The whole state as a versioned snapshot.
    pub fn save_state(&self) -> Vec<u8> {
        encode(SnapshotKind::Model, self)
    }

    /// A model from a snapshot made by [`crate::model::Model::save_state`].
    pub fn load_state(bytes: &[u8]) -> Result<Self, SnapshotError> {
        let mut m: Self = decode(SnapshotKind::Model, bytes)?;
        m.params()
            .validate()
            .map_err(|e| SnapshotError::Invalid(e.to_string()))?;
        m.rebuild();
        Ok(m)
    }
}

impl crate::model::BitRock {
    /// The whole interaction state as a versioned snapshot.
    pub fn save_state(&self) -> Vec<u8> {
        encode(SnapshotKind::BitRock, self)
    }

    /// An interaction from a snapshot made by [`crate::model::BitRock::save_state`].
    pub fn load_state(bytes: &[u8]) -> Result<Self, SnapshotError> {
        let mut b: Self = decode(SnapshotKind::BitRock, bytes)?;
        b.params()
            .validate()
            .map_err(|e| SnapshotError::Invalid(e.to_string()))?;
        b.rebuild();
        Ok(b)
    }
}
