//! The header's layout ([`MessageHeader`], 64 bytes), the contract's version it carries and
//! how its ids and epochs are made.

#[cfg(feature = "zero-copy")]
use crate::__private::ZeroCopySend;
use crate::schema::bus_struct;

/// Version of the message contract, in every header. Bump on any layout or meaning change.
pub const FORMAT_VERSION: u32 = 1;

bus_struct! {
    /// Common header of every bus message (64 bytes). Identifies the session, the publishing
    /// process and its run (epoch), orders its messages (sequence) and ties them to the
    /// simulation step and the aircraft they belong to.
    pub struct MessageHeader {
        /// Version of the message contract, `vtol_messages::FORMAT_VERSION`; others are rejected.
        pub format_version: u32,
        /// Type id of the message (`vtol_messages::MessageKind`), guards against a wrong topic.
        #[codes(crate::kind::MessageKind)]
        pub type_id: u32,
        /// Session id: FNV-1a 64 hash of the session name (`vtol/<session>/...`).
        pub session_id: u64,
        /// Publisher id: FNV-1a 64 hash of the publishing process name (e.g. "node", "fcs").
        pub publisher_id: u64,
        /// Publisher epoch: new each time the publishing process starts (ns since the Unix
        /// epoch at start-up), so a restarted publisher is accepted from sequence 0 again.
        pub publisher_epoch: u64,
        /// Sequence number of this message within (publisher, epoch, topic), from 0.
        pub sequence: u64,
        /// Simulation step this message belongs to.
        pub step: u64,
        /// Simulation time of that step, s.
        pub time: f64,
        /// Aircraft hash (`AircraftHash::short()` of the aircraft file); 0 = not aircraft-specific.
        pub aircraft_hash: u64,
    }
}

/// 64-bit FNV-1a hash: session and publisher ids from their names (stable across builds,
/// languages and machines; a Python client computes it in three lines).
pub const fn fnv1a64(text: &str) -> u64 {
    let bytes = text.as_bytes();
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    let mut i = 0;
    while i < bytes.len() {
        hash ^= bytes[i] as u64;
        hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
        i += 1;
    }
    hash
}

/// A fresh publisher epoch: nanoseconds since the Unix epoch now (monotone across restarts
/// unless the wall clock steps back), never 0.
pub fn new_epoch() -> u64 {
    let ns = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_nanos() as u64).unwrap_or(1);
    ns.max(1)
}
