//! FMU states: an in-memory copy of an instance (phase, timing, model with its whole
//! history) and its serialized form.
//!
//! Serialized layout, little-endian: magic `DBTDFMU2` (8 bytes), wrapper format version
//! (u32), FMU kind tag (u8, from the seam's table: 1 = DBTD, 2 = BitRock, 3 = DrillString),
//! GUID length (u16) and GUID (UTF-8), payload length (u64), payload (postcard: phase,
//! timing, and the model's own bytes from [`FmuModel::save`], which carry the core's
//! versioned and checksummed snapshot), CRC-32 of everything before it (u32). A state of
//! another FMU, another description (GUID), another version, or altered bytes is refused;
//! the model's bytes are checked by its restore.

use super::description::guid;
use super::instance::{Phase, Timing};
use super::seam::{FMU_KINDS, FmuKind, FmuModel};
use serde::{Deserialize, Serialize};

/// First bytes of a serialized FMU state.
pub const STATE_MAGIC: &[u8; 8] = b"DBTDFMU2";
/// Version of the wrapper's serialized layout (2: BitRock's contact record in the core's
/// snapshot; 3: the payload holds the model's own bytes).
pub const STATE_VERSION: u32 = 3;
/// Marks a live [`FmuState`].
pub const STATE_COOKIE: u64 = 0x6462_7464_7374_6174;

/// An FMU state handed to the importer as `fmi2FMUstate`.
pub struct FmuState {
    /// [`STATE_COOKIE`] while alive.
    pub cookie: u64,
    /// Phase at the time of the copy.
    pub phase: Phase,
    /// Timing.
    pub timing: Timing,
    /// The model (its kind is the state's kind).
    pub sim: Box<dyn FmuModel>,
    /// Serialized form, made on first request.
    pub bytes: Option<Vec<u8>>,
}

#[derive(Serialize, Deserialize)]
struct Payload {
    phase: u8,
    timing: Timing,
    model: Vec<u8>,
}

impl FmuState {
    /// A copy of an instance's phase, timing and model.
    pub fn new(phase: Phase, timing: Timing, sim: Box<dyn FmuModel>) -> FmuState {
        FmuState {
            cookie: STATE_COOKIE,
            phase,
            timing,
            sim,
            bytes: None,
        }
    }

    /// Which FMU the state belongs to.
    pub fn kind(&self) -> FmuKind {
        self.sim.kind()
    }

    /// The serialized form (cached).
    pub fn serialized(&mut self) -> &[u8] {
        if self.bytes.is_none() {
            self.bytes = Some(self.encode());
        }
        self.bytes.as_deref().expect("just filled")
    }

    fn encode(&self) -> Vec<u8> {
        let kind = self.kind();
        let payload = Payload {
            phase: self.phase as u8,
            timing: self.timing,
            model: self.sim.save(),
        };
        let payload = postcard::to_stdvec(&payload).expect("FMU state always serializes");
        let g = guid(kind).as_bytes();
        let mut out = Vec::with_capacity(payload.len() + g.len() + 32);
        out.extend_from_slice(STATE_MAGIC);
        out.extend_from_slice(&STATE_VERSION.to_le_bytes());
        out.push(kind.tag());
        out.extend_from_slice(&(g.len() as u16).to_le_bytes());
        out.extend_from_slice(g);
        out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        out.extend_from_slice(&payload);
        let crc = crc32fast::hash(&out);
        out.extend_from_slice(&crc.to_le_bytes());
        out
    }

    /// Decodes bytes made by [`FmuState::serialized`] for an instance of `kind`.
    pub fn decode(kind: FmuKind, bytes: &[u8]) -> Result<FmuState, String> {
        let at = std::cell::Cell::new(0usize);
        let take = |n: usize| -> Result<&[u8], String> {
            let start = at.get();
            let s = start
                .checked_add(n)
                .and_then(|end| bytes.get(start..end))
                .ok_or_else(|| format!("state of {} bytes is truncated", bytes.len()))?;
            at.set(start + n);
            Ok(s)
        };
        if take(8)? != STATE_MAGIC {
            return Err("bytes are not a dbtd FMU state (bad magic)".into());
        }
        let version = u32::from_le_bytes(take(4)?.try_into().expect("4 bytes"));
        if version != STATE_VERSION {
            return Err(format!(
                "FMU state version {version} is not the supported version {STATE_VERSION}"
            ));
        }
        let tag = take(1)?[0];
        if tag != kind.tag() {
            let other = FMU_KINDS
                .into_iter()
                .find(|k| k.tag() == tag)
                .map_or("unknown", |k| k.model_identifier());
            return Err(format!(
                "state belongs to a {other} FMU, not to {}",
                kind.model_identifier()
            ));
        }
        let glen = u16::from_le_bytes(take(2)?.try_into().expect("2 bytes")) as usize;
        let g = take(glen)?;
        if g != guid(kind).as_bytes() {
            return Err(format!(
                "state was made by an FMU with GUID {}, not {}",
                String::from_utf8_lossy(g),
                guid(kind)
            ));
        }
        let len = u64::from_le_bytes(take(8)?.try_into().expect("8 bytes"));
        let len =
            usize::try_from(len).map_err(|_| "state length does not fit in memory".to_string())?;
        let payload = take(len)?;
        let end = at.get();
        let crc = u32::from_le_bytes(take(4)?.try_into().expect("4 bytes"));
        if at.get() != bytes.len() {
            return Err(format!(
                "state has {} bytes after its end",
                bytes.len() - at.get()
            ));
        }
        if crc32fast::hash(&bytes[..end]) != crc {
            return Err("state checksum does not match: corrupted bytes".into());
        }
        let p: Payload = crate::model::persist::decode_payload(payload)
            .map_err(|e| format!("FMU state: {e}"))?;
        let phase = Phase::from_u8(p.phase)
            .ok_or_else(|| format!("state holds an unknown phase {}", p.phase))?;
        let sim = (kind.constructor().restore)(&p.model)?;
        let consistent = match phase {
            Phase::Instantiated | Phase::InitializationMode => !sim.initialized(),
            Phase::StepComplete | Phase::StepFailed | Phase::Terminated => sim.initialized(),
            Phase::Error | Phase::Fatal => true,
        };
        if !consistent {
            return Err(format!(
                "state's phase ({}) does not match its model",
                phase.name()
            ));
        }
        Ok(FmuState {
            cookie: STATE_COOKIE,
            phase,
            timing: p.timing,
            sim,
            bytes: Some(bytes.to_vec()),
        })
    }
}
