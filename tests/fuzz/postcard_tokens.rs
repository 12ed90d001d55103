//! A serde serializer that records a value as the tokens postcard writes for it, so that
//! the fuzz suite can mutate a saved state field by field (sizes, counts, floats) and
//! write the bytes back exactly as postcard would have written the mutated value.
//!
//! Postcard's encoding, which the tokens mirror: `bool`, `u8` and `i8` one byte;
//! unsigned integers LEB128 varints, signed ones zigzag varints; `f64` 8 little-endian
//! bytes; sequences, maps, strings and byte arrays a varint length then their items;
//! `Option` a tag byte; enum variants a varint index; structs and tuples their fields.

use serde::ser::{self, Serialize};
use std::fmt;

/// A core snapshot of `kind` (the `SnapshotKind` number) and format `version` around
/// `payload`, with its checksum: crafted states are built with it.
pub fn wrap(kind: u32, version: u32, payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    out.extend_from_slice(dbtd::model::persist::MAGIC);
    out.extend_from_slice(&version.to_le_bytes());
    out.extend_from_slice(&kind.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(payload);
    let crc = crc32fast::hash(&out);
    out.extend_from_slice(&crc.to_le_bytes());
    out
}

/// One primitive of the encoding.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Tok {
    /// A float, 8 bytes.
    F64(f64),
    /// A float, 4 bytes.
    F32(f32),
    /// An unsigned integer field (varint).
    Int(u64),
    /// A signed integer field (zigzag varint).
    SInt(i64),
    /// A length of a sequence, map or string (varint).
    Len(u64),
    /// An enum variant index (varint).
    Variant(u64),
    /// A raw byte (bool, u8, i8, Option tag, string byte).
    Byte(u8),
}

fn varint(mut v: u64, out: &mut Vec<u8>) {
    loop {
        let b = (v & 0x7f) as u8;
        v >>= 7;
        if v == 0 {
            out.push(b);
            return;
        }
        out.push(b | 0x80);
    }
}

/// The bytes postcard writes for `toks`.
pub fn emit(toks: &[Tok]) -> Vec<u8> {
    let mut out = Vec::new();
    for t in toks {
        match *t {
            Tok::F64(v) => out.extend_from_slice(&v.to_le_bytes()),
            Tok::F32(v) => out.extend_from_slice(&v.to_le_bytes()),
            Tok::Int(v) | Tok::Len(v) | Tok::Variant(v) => varint(v, &mut out),
            Tok::SInt(v) => varint(((v << 1) ^ (v >> 63)) as u64, &mut out),
            Tok::Byte(b) => out.push(b),
        }
    }
    out
}

/// The tokens of `value`.
pub fn tokens<T: Serialize>(value: &T) -> Vec<Tok> {
    let mut s = Recorder(Vec::new());
    value
        .serialize(&mut s)
        .expect("the recorder accepts every value");
    s.0
}

/// Records tokens.
pub struct Recorder(pub Vec<Tok>);

/// The recorder never fails; this error type only satisfies serde.
#[derive(Debug)]
pub struct Never;

impl fmt::Display for Never {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("never")
    }
}
impl std::error::Error for Never {}
impl ser::Error for Never {
    fn custom<T: fmt::Display>(_: T) -> Self {
        Never
    }
}

type R = Result<(), Never>;

impl ser::Serializer for &mut Recorder {
    type Ok = ();
    type Error = Never;
    type SerializeSeq = Self;
    type SerializeTuple = Self;
    type SerializeTupleStruct = Self;
    type SerializeTupleVariant = Self;
    type SerializeMap = Self;
    type SerializeStruct = Self;
    type SerializeStructVariant = Self;

    fn serialize_bool(self, v: bool) -> R {
        self.0.push(Tok::Byte(v as u8));
        Ok(())
    }
    fn serialize_i8(self, v: i8) -> R {
        self.0.push(Tok::Byte(v as u8));
        Ok(())
    }
    fn serialize_i16(self, v: i16) -> R {
        self.0.push(Tok::SInt(v as i64));
        Ok(())
    }
    fn serialize_i32(self, v: i32) -> R {
        self.0.push(Tok::SInt(v as i64));
        Ok(())
    }
    fn serialize_i64(self, v: i64) -> R {
        self.0.push(Tok::SInt(v));
        Ok(())
    }
    fn serialize_u8(self, v: u8) -> R {
        self.0.push(Tok::Byte(v));
        Ok(())
    }
    fn serialize_u16(self, v: u16) -> R {
        self.0.push(Tok::Int(v as u64));
        Ok(())
    }
    fn serialize_u32(self, v: u32) -> R {
        self.0.push(Tok::Int(v as u64));
        Ok(())
    }
    fn serialize_u64(self, v: u64) -> R {
        self.0.push(Tok::Int(v));
        Ok(())
    }
    fn serialize_f32(self, v: f32) -> R {
        self.0.push(Tok::F32(v));
        Ok(())
    }
    fn serialize_f64(self, v: f64) -> R {
        self.0.push(Tok::F64(v));
        Ok(())
    }
    fn serialize_char(self, v: char) -> R {
        self.serialize_str(v.encode_utf8(&mut [0; 4]))
    }
    fn serialize_str(self, v: &str) -> R {
        self.serialize_bytes(v.as_bytes())
    }
    fn serialize_bytes(self, v: &[u8]) -> R {
        self.0.push(Tok::Len(v.len() as u64));
        self.0.extend(v.iter().map(|&b| Tok::Byte(b)));
        Ok(())
    }
    fn serialize_none(self) -> R {
        self.0.push(Tok::Byte(0));
        Ok(())
    }
    fn serialize_some<T: ?Sized + Serialize>(self, v: &T) -> R {
        self.0.push(Tok::Byte(1));
        v.serialize(self)
    }
    fn serialize_unit(self) -> R {
        Ok(())
    }
    fn serialize_unit_struct(self, _: &'static str) -> R {
        Ok(())
    }
    fn serialize_unit_variant(self, _: &'static str, i: u32, _: &'static str) -> R {
        self.0.push(Tok::Variant(i as u64));
        Ok(())
    }
    fn serialize_newtype_struct<T: ?Sized + Serialize>(self, _: &'static str, v: &T) -> R {
        v.serialize(self)
    }
    fn serialize_newtype_variant<T: ?Sized + Serialize>(
        self,
        _: &'static str,
        i: u32,
        _: &'static str,
        v: &T,
    ) -> R {
        self.0.push(Tok::Variant(i as u64));
        v.serialize(self)
    }
    fn serialize_seq(self, len: Option<usize>) -> Result<Self, Never> {
        self.0.push(Tok::Len(
            len.expect("postcard needs sequence lengths") as u64
        ));
        Ok(self)
    }
    fn serialize_tuple(self, _: usize) -> Result<Self, Never> {
        Ok(self)
    }
    fn serialize_tuple_struct(self, _: &'static str, _: usize) -> Result<Self, Never> {
        Ok(self)
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        i: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self, Never> {
        self.0.push(Tok::Variant(i as u64));
        Ok(self)
    }
    fn serialize_map(self, len: Option<usize>) -> Result<Self, Never> {
        self.0
            .push(Tok::Len(len.expect("postcard needs map lengths") as u64));
        Ok(self)
    }
    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Self, Never> {
        Ok(self)
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        i: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self, Never> {
        self.0.push(Tok::Variant(i as u64));
        Ok(self)
    }
}

macro_rules! compound {
    ($tr:ident, $method:ident $(, $key:ident)?) => {
        impl ser::$tr for &mut Recorder {
            type Ok = ();
            type Error = Never;
            fn $method<T: ?Sized + Serialize>(&mut self, $($key: &'static str,)? v: &T) -> R {
                $(let _ = $key;)?
                v.serialize(&mut **self)
            }
            fn end(self) -> R {
                Ok(())
            }
        }
    };
}
compound!(SerializeSeq, serialize_element);
compound!(SerializeTuple, serialize_element);
compound!(SerializeTupleStruct, serialize_field);
compound!(SerializeTupleVariant, serialize_field);
compound!(SerializeStruct, serialize_field, key);
compound!(SerializeStructVariant, serialize_field, key);

impl ser::SerializeMap for &mut Recorder {
    type Ok = ();
    type Error = Never;
    fn serialize_key<T: ?Sized + Serialize>(&mut self, k: &T) -> R {
        k.serialize(&mut **self)
    }
    fn serialize_value<T: ?Sized + Serialize>(&mut self, v: &T) -> R {
        v.serialize(&mut **self)
    }
    fn end(self) -> R {
        Ok(())
    }
}
