//! The [`Message`] trait, and what the registry of message kinds ([`crate::kind`]) says of
//! each type.

use crate::cdr::{CdrReader, CdrWriter, DecodeError};
use crate::header::layout::{MessageHeader, FORMAT_VERSION};
pub use crate::kind::MessageKind;
use crate::reject::RejectReason;
use crate::schema::{Field, MsgDefinition};
use crate::types::*;

/// What [`MessageKind`] says of each type, and the [`Message`] impl of each.
macro_rules! kind_impls {
    ($( $ty:ident = $code:literal, aircraft: $air:literal; )*) => {
        impl MessageKind {
            /// The `.msg` text of this kind (without dependencies).
            pub fn msg_text(self) -> String {
                match self { $( MessageKind::$ty => <$ty as MsgDefinition>::msg_text(), )* }
            }
            /// The MCAP `ros2msg` schema text (with dependencies).
            pub fn mcap_schema_text(self) -> String {
                match self { $( MessageKind::$ty => <$ty as MsgDefinition>::mcap_schema_text(), )* }
            }
            /// Size in bytes of the `#[repr(C)]` type (the iceoryx2 payload).
            pub fn size_bytes(self) -> usize {
                match self { $( MessageKind::$ty => std::mem::size_of::<$ty>(), )* }
            }
        }

        $(
            impl Message for $ty {
                const KIND: MessageKind = MessageKind::$ty;
                fn header(&self) -> &MessageHeader { &self.header }
                fn header_mut(&mut self) -> &mut MessageHeader { &mut self.header }
                fn check_contents(&self) -> Result<(), RejectReason> {
                    CheckContents::check_contents(self)
                }
            }
        )*
    };
}

crate::kind::with_kinds!(kind_impls);

/// What a message type must be to travel in shared memory: iceoryx2's `ZeroCopySend` with
/// the `zero-copy` feature, nothing without (the contract alone needs no transport).
#[cfg(feature = "zero-copy")]
pub trait ZeroCopy: iceoryx2::prelude::ZeroCopySend {}
#[cfg(feature = "zero-copy")]
impl<T: iceoryx2::prelude::ZeroCopySend> ZeroCopy for T {}
/// What a message type must be to travel in shared memory: iceoryx2's `ZeroCopySend` with
/// the `zero-copy` feature, nothing without (the contract alone needs no transport).
#[cfg(not(feature = "zero-copy"))]
pub trait ZeroCopy {}
#[cfg(not(feature = "zero-copy"))]
impl<T> ZeroCopy for T {}

/// True where a padding-free `#[repr(C)]` message's bytes are its CDR body ([`Message::with_cdr`]).
const fn layout_is_cdr() -> bool {
    cfg!(target_endian = "little")
        && std::mem::align_of::<f64>() == 8
        && std::mem::align_of::<u64>() == 8
        && std::mem::align_of::<i64>() == 8
        && std::mem::align_of::<u32>() == 4
        && std::mem::align_of::<i32>() == 4
}

/// A bus message: a fixed-size `#[repr(C)]` value with a [`MessageHeader`] first, usable
/// zero-copy over iceoryx2 (feature `zero-copy`) and encodable as ROS 2 CDR.
pub trait Message: MsgDefinition + ZeroCopy + zerocopy::IntoBytes + zerocopy::Immutable + std::fmt::Debug + Default + Send + Sync {
    /// The kind (header `type_id`).
    const KIND: MessageKind;
    /// The header.
    fn header(&self) -> &MessageHeader;
    /// The header, mutable.
    fn header_mut(&mut self) -> &mut MessageHeader;
    /// Type-specific checks (counts, codes, ranges); part of [`Message::validate`].
    fn check_contents(&self) -> Result<(), RejectReason>;

    /// Everything a receiver can check without context: format version, type id, finiteness
    /// of every `f64`, counts within capacity, valid codes and ranges. Session, aircraft hash,
    /// sequence and effector limits need the receiver's context: see
    /// [`MessageHeader::check_origin`], [`crate::SequenceGate`], [`check_effector_limits`].
    fn validate(&self) -> Result<(), RejectReason> {
        let h = self.header();
        if h.format_version != FORMAT_VERSION {
            return Err(RejectReason::WrongVersion);
        }
        if h.type_id != Self::KIND as u32 {
            return Err(RejectReason::WrongType);
        }
        if !self.is_finite() {
            return Err(RejectReason::NonFinite);
        }
        self.check_contents()
    }

    /// Appends the CDR encoding (with encapsulation header) to `buf`.
    fn encode_cdr_into(&self, buf: &mut Vec<u8>) {
        let mut w = CdrWriter::new(buf);
        self.encode(&mut w);
    }

    /// Calls `f` with the CDR encoding (with encapsulation header) as slices to be read in
    /// order, without encoding where the `#[repr(C)]` value already is the CDR body: on a
    /// little-endian host where 8-byte primitives are 8-byte aligned, a struct without padding
    /// (which the `IntoBytes` derive proves) has every field at an offset that is a multiple
    /// of its size, as CDR aligns them (OMG DDS-XTypes 1.3, 7.4.3.2 "XCDR1"), so its bytes are
    /// the body. Message authentication hashes these slices on every publish and receive.
    fn with_cdr<R>(&self, f: impl FnOnce(&[&[u8]]) -> R) -> R {
        if layout_is_cdr() {
            f(&[&crate::cdr::ENCAPSULATION_CDR_LE, zerocopy::IntoBytes::as_bytes(self)])
        } else {
            f(&[&self.encode_cdr()])
        }
    }

    /// The CDR encoding (with encapsulation header).
    fn encode_cdr(&self) -> Vec<u8> {
        let mut buf = Vec::with_capacity(std::mem::size_of::<Self>() + 16);
        self.encode_cdr_into(&mut buf);
        buf
    }

    /// Decodes a CDR payload. The header is read first: a wrong format version or type id is
    /// reported as such (the rest is not decoded); then the whole payload must match exactly.
    fn decode_cdr(payload: &[u8]) -> Result<Self, DecodeError> {
        let mut r = CdrReader::new(payload)?;
        let header = MessageHeader::decode(&mut r)?;
        if header.format_version != FORMAT_VERSION {
            return Err(DecodeError::WrongVersion { found: header.format_version, expected: FORMAT_VERSION });
        }
        if header.type_id != Self::KIND as u32 {
            return Err(DecodeError::WrongType { found: header.type_id, expected: Self::KIND as u32 });
        }
        let mut r = CdrReader::new(payload)?;
        let msg = Self::decode(&mut r)?;
        r.finish()?;
        Ok(msg)
    }
}
