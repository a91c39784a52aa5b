//! What every transport hands to the bus's subscriber.

/// What a transport received: the message, its tag if one came with it, and its CDR
/// encoding when the transport had it (zenoh), so that it is not encoded again to verify.
pub(crate) struct Received<M> {
    pub(crate) msg: M,
    pub(crate) tag: Option<crate::auth::Tag>,
    pub(crate) cdr: Option<Vec<u8>>,
}
