//! Versioned, portable snapshots of a model's whole state (history included).
//!
//! Layout, little-endian: magic `DBTDSNAP` (8 bytes), format version (u32), kind tag
//! (u32: 1 = whole model, 2 = bit-rock interaction alone, 3 = drill string), payload length (u64), payload
//! (postcard encoding of the serde value), CRC-32 of everything before it (u32). Floats are
//! stored bit-exactly, so a restored model steps on bitwise as the original would.
//!
//! Decoding is the one validated path for every face (C API handles, FMU states): the CRC
//! only catches accidents, so crafted bytes are checked as data. A payload longer than the
//! memory budget is refused before decoding; the decoder itself never reserves more than
//! the bytes it has read can fill (serde caps its size hints), and trailing bytes are
//! refused. The decoded value is then checked against the parameters it carries (which
//! must pass [`crate::model::Params::validate`], memory budget and stability rule
//! included): every size, index and float, the interaction's copy of the parameters equal
//! to the model's. Only then are the derived buffers (sized by those checked parameters)
//! rebuilt.
//!
//! Versions: 6 is the current layout: version 5 whose parameters end with `lateral_stick`
//! (marked with [`field_since`]: a version-5 or older state reads it as 0, the penalty
//! wall those versions had). In version 5 the parameters end with the blade angles
//! `blade_angles_deg` (the list of the angles given, empty for equally spaced blades).
//! Version 4 is version 5 without that list: it is read as equally spaced blades, the only
//! layout it could hold. In version 4 a bit-rock interaction carries its record
//! of lateral contacts; a whole model's layout is the same as in version 3 (which had the
//! record in the model, where the interaction's fields now end). Version 3 is version 4
//! for whole models; a version-3 (or older) bit-rock state lacks the record, does not
//! decode and is refused as a version mismatch. Version 2 (C API 1.2) is version 3 without
//! the parameters `axial_drive` and `omega_kick`: those fields are marked with
//! [`field_since`] and read as the behaviour of that version (imposed ROP, no start kick).
//! Version 1 was written by releases up to 1.1, whose layout is the same as version 2 once
//! the parameters carry `zeta_p` (1.1). A version-1 state without `zeta_p` (1.0) does not
//! decode as such and is refused as a version mismatch.

use super::budget::MEMORY_LIMIT;
use serde::{Deserialize, Deserializer, Serialize, de::DeserializeOwned};
use std::cell::Cell;
use std::fmt;

thread_local! {
    /// Format version of the snapshot being decoded on this thread (the current one
    /// outside [`decode`]).
    static DECODING: Cell<u32> = const { Cell::new(FORMAT_VERSION) };
}

/// Restores the decoding version when dropped (also on a panic).
struct Decoding(u32);

impl Decoding {
    fn set(version: u32) -> Decoding {
        Decoding(DECODING.with(|v| v.replace(version)))
    }
}

impl Drop for Decoding {
    fn drop(&mut self) {
        DECODING.with(|v| v.set(self.0));
    }
}

/// Whether the snapshot being decoded on this thread is older than `version` (false
/// outside a snapshot decode: parameter files and the current format read every field).
pub(crate) fn decoding_before(version: u32) -> bool {
    DECODING.with(|v| v.get()) < version
}

/// Deserializes a field the snapshot format gained in `version`: from an older snapshot
/// nothing is read and the field is `old`, the value that version behaved as. Any other
/// deserialization (a parameter file, the current format) reads the field as usual.
pub(crate) fn field_since<'de, D: Deserializer<'de>, T: Deserialize<'de>>(
    d: D,
    version: u32,
    old: T,
) -> Result<T, D::Error> {
    if DECODING.with(|v| v.get()) < version {
        Ok(old)
    } else {
        T::deserialize(d)
    }
}

/// Deserializes a field the snapshot format dropped in `version`: from an older snapshot it
/// is read, from the current one nothing is read and the field is `now` (it is never
/// written).
pub(crate) fn field_until<'de, D: Deserializer<'de>, T: Deserialize<'de>>(
    d: D,
    version: u32,
    now: T,
) -> Result<T, D::Error> {
    if DECODING.with(|v| v.get()) < version {
        T::deserialize(d)
    } else {
        Ok(now)
    }
}

/// First bytes of every snapshot.
pub const MAGIC: &[u8; 8] = b"DBTDSNAP";
/// Version of the snapshot format; bumped whenever the serialized state changes (2: the
/// parameters carry `zeta_p`; 3: they carry `axial_drive` and `omega_kick`; 4: the
/// bit-rock interaction carries its contact record; 5: the parameters carry
/// `blade_angles_deg`; 6: they carry `lateral_stick`).
pub const FORMAT_VERSION: u32 = 6;
/// The oldest version still read (version 1 with `zeta_p`, as written by 1.1).
pub const OLDEST_VERSION: u32 = 1;
const HEADER: usize = 8 + 4 + 4 + 8;

/// What a snapshot holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u32)]
pub enum SnapshotKind {
    /// A whole [`crate::model::Model`].
    Model = 1,
    /// A [`crate::model::BitRock`] alone.
    BitRock = 2,
    /// A [`crate::model::DrillString`].
    DrillString = 3,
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
                    "state format version {found} cannot be read (this library reads versions \
                     {OLDEST_VERSION} with zeta_p to {expected})"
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

/// Decodes a snapshot of `kind`, checking magic, version, kind, length and checksum, and
/// refusing a payload above the memory budget or with bytes after the value.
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
    if !(OLDEST_VERSION..=FORMAT_VERSION).contains(&version) {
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
    if len > MEMORY_LIMIT {
        return Err(SnapshotError::Invalid(format!(
            "payload of {len} bytes exceeds the memory budget of {MEMORY_LIMIT} bytes"
        )));
    }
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
    let _version = Decoding::set(version);
    match decode_payload(&bytes[HEADER..end]) {
        Err(_) if version < FORMAT_VERSION => Err(SnapshotError::Version {
            found: version,
            expected: FORMAT_VERSION,
        }),
        r => r,
    }
}

/// Decodes a whole payload: an error for bytes that are not one value, or that leave
/// bytes over.
pub(crate) fn decode_payload<T: DeserializeOwned>(payload: &[u8]) -> Result<T, SnapshotError> {
    let (value, rest) =
        postcard::take_from_bytes(payload).map_err(|e| SnapshotError::Invalid(e.to_string()))?;
    if !rest.is_empty() {
        return Err(SnapshotError::Invalid(format!(
            "{} bytes after the end of the state",
            rest.len()
        )));
    }
    Ok(value)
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

/// Runs a load; a state of an older version that does not decode to a valid value is
/// reported as a version mismatch (its layout is not the one read), not as invalid data.
fn old_version_as_such<T>(
    bytes: &[u8],
    load: impl FnOnce() -> Result<T, SnapshotError>,
) -> Result<T, SnapshotError> {
    match load() {
        Err(SnapshotError::Invalid(_))
            if bytes.len() >= 12
                && u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes"))
                    < FORMAT_VERSION =>
        {
            Err(SnapshotError::Version {
                found: u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes")),
                expected: FORMAT_VERSION,
            })
        }
        r => r,
    }
}

impl crate::model::Model {
    /// The whole state as a versioned snapshot.
    pub fn save_state(&self) -> Vec<u8> {
        encode(SnapshotKind::Model, self)
    }

    /// A model from a snapshot made by [`crate::model::Model::save_state`].
    pub fn load_state(bytes: &[u8]) -> Result<Self, SnapshotError> {
        old_version_as_such(bytes, || {
            let mut m: Self = decode(SnapshotKind::Model, bytes)?;
            m.adopt_legacy_record();
            m.params()
                .validate()
                .map_err(|e| SnapshotError::Invalid(e.to_string()))?;
            m.check().map_err(SnapshotError::Invalid)?;
            m.rebuild();
            Ok(m)
        })
    }
}

impl crate::model::BitRock {
    /// The whole interaction state as a versioned snapshot.
    pub fn save_state(&self) -> Vec<u8> {
        encode(SnapshotKind::BitRock, self)
    }

    /// An interaction from a snapshot made by [`crate::model::BitRock::save_state`].
    pub fn load_state(bytes: &[u8]) -> Result<Self, SnapshotError> {
        old_version_as_such(bytes, || {
            let mut b: Self = decode(SnapshotKind::BitRock, bytes)?;
            let p = *b.params();
            p.validate()
                .map_err(|e| SnapshotError::Invalid(e.to_string()))?;
            b.check(&p).map_err(SnapshotError::Invalid)?;
            b.rebuild();
            Ok(b)
        })
    }
}
