//! ROS 2 CDR (OMG XCDR1, little endian, encapsulation `CDR_LE` = `00 01 00 00`).
//!
//! This is the exact byte layout ROS 2 (rmw_fastrtps / rmw_cyclonedds) puts on the wire and in
//! MCAP files with `message_encoding = "cdr"`, so `mcap-ros2-support`, `rosbags` and Foxglove
//! decode our payloads with the `.msg` text from [`crate::schema`] alone. Rules used here
//! (OMG DDS-XTypes 1.3, 7.4.1 "XCDR1"): every primitive is aligned to its own size (at most 8)
//! counted from the first byte *after* the 4-byte encapsulation header; fixed-size arrays carry
//! no length prefix; nested messages are inlined. `f64` is written as its IEEE-754 bits, so the
//! round trip is bit-exact (NaN payloads and `-0.0` included).

/// The 4-byte encapsulation header: representation identifier `CDR_LE` (0x0001) and options 0.
pub const ENCAPSULATION_CDR_LE: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// Why a CDR payload could not be decoded into a message.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum DecodeError {
    /// The payload is shorter than the 4-byte encapsulation header.
    #[error("payload of {len} bytes is shorter than the 4-byte CDR encapsulation header")]
    NoEncapsulation {
        /// Payload length in bytes.
        len: usize,
    },
    /// The encapsulation is not little-endian plain CDR (`00 01`).
    #[error("unsupported CDR encapsulation {found:02x?} (expected CDR_LE 00 01)")]
    BadEncapsulation {
        /// The two representation-identifier bytes found.
        found: [u8; 2],
    },
    /// The payload ended before the message was complete (wrong size or wrong type).
    #[error("payload truncated: needed {needed} bytes at offset {offset}, payload has {len}")]
    Truncated {
        /// Bytes the next field needs.
        needed: usize,
        /// Offset (after the encapsulation header) of that field.
        offset: usize,
        /// Payload length after the encapsulation header.
        len: usize,
    },
    /// Bytes were left over after the last field (wrong size or wrong type).
    #[error("{extra} trailing bytes after the message (wrong size or wrong type)")]
    TrailingBytes {
        /// Number of bytes left over (beyond CDR end padding).
        extra: usize,
    },
    /// The header's format version is not [`crate::FORMAT_VERSION`]; the rest was not decoded.
    #[error("format version {found}, this build speaks {expected}")]
    WrongVersion {
        /// Version found in the payload.
        found: u32,
        /// Version this build understands.
        expected: u32,
    },
    /// The header's type id is not the one of the type being decoded.
    #[error("type id {found} in the header, expected {expected}")]
    WrongType {
        /// Type id found in the payload.
        found: u32,
        /// Type id of the type being decoded.
        expected: u32,
    },
}

impl DecodeError {
    /// The reason a node counts this decode failure under in `Health`.
    pub fn reject_reason(&self) -> crate::reject::RejectReason {
        match self {
            DecodeError::WrongVersion { .. } => crate::reject::RejectReason::WrongVersion,
            DecodeError::WrongType { .. } => crate::reject::RejectReason::WrongType,
            _ => crate::reject::RejectReason::Malformed,
        }
    }
}

/// Appends CDR-encoded primitives to a byte buffer, tracking alignment.
#[derive(Debug)]
pub struct CdrWriter<'a> {
    buf: &'a mut Vec<u8>,
    origin: usize,
}

impl<'a> CdrWriter<'a> {
    /// Starts a CDR payload at the end of `buf`: writes the encapsulation header.
    pub fn new(buf: &'a mut Vec<u8>) -> Self {
        buf.extend_from_slice(&ENCAPSULATION_CDR_LE);
        let origin = buf.len();
        CdrWriter { buf, origin }
    }

    fn align(&mut self, n: usize) {
        let pos = self.buf.len() - self.origin;
        let pad = (n - pos % n) % n;
        self.buf.resize(self.buf.len() + pad, 0);
    }

    /// Writes one aligned little-endian primitive given as bytes.
    pub fn write_bytes<const N: usize>(&mut self, bytes: [u8; N]) {
        self.align(N);
        self.buf.extend_from_slice(&bytes);
    }
}

/// Reads CDR-encoded primitives from a payload, tracking alignment.
#[derive(Debug)]
pub struct CdrReader<'a> {
    body: &'a [u8],
    pos: usize,
}

impl<'a> CdrReader<'a> {
    /// Checks the encapsulation header and positions the reader on the first field.
    pub fn new(payload: &'a [u8]) -> Result<Self, DecodeError> {
        if payload.len() < 4 {
            return Err(DecodeError::NoEncapsulation { len: payload.len() });
        }
        if payload[0..2] != ENCAPSULATION_CDR_LE[0..2] {
            return Err(DecodeError::BadEncapsulation { found: [payload[0], payload[1]] });
        }
        Ok(CdrReader { body: &payload[4..], pos: 0 })
    }

    /// Reads one aligned little-endian primitive as bytes.
    pub fn read_bytes<const N: usize>(&mut self) -> Result<[u8; N], DecodeError> {
        let start = self.pos.div_ceil(N) * N;
        let end = start + N;
        if end > self.body.len() {
            return Err(DecodeError::Truncated { needed: N, offset: start, len: self.body.len() });
        }
        self.pos = end;
        let mut out = [0u8; N];
        out.copy_from_slice(&self.body[start..end]);
        Ok(out)
    }

    /// Fails unless the payload is consumed, allowing up to 7 bytes of end padding.
    pub fn finish(self) -> Result<(), DecodeError> {
        let extra = self.body.len() - self.pos;
        // Some writers pad the payload to a multiple of 4 (or 8); accept zero padding only.
        if extra >= 8 || self.body[self.pos..].iter().any(|&b| b != 0) {
            return Err(DecodeError::TrailingBytes { extra });
        }
        Ok(())
    }
}
