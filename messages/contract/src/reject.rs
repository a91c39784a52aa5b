//! Why a received message is not used: one code per reason, counted in `Health.rejected`.

/// Why a received message is not used. The codes index [`Health::rejected`](crate::Health::rejected); they are part of
/// the contract (append only).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, thiserror::Error)]
#[repr(u32)]
pub enum RejectReason {
    /// Undecodable: wrong size, truncated, bad encapsulation.
    #[error("malformed payload (wrong size or encoding)")]
    Malformed = 0,
    /// Header format version differs from [`FORMAT_VERSION`](crate::FORMAT_VERSION).
    #[error("wrong format version")]
    WrongVersion = 1,
    /// Header type id differs from the topic's message type.
    #[error("wrong message type for this topic")]
    WrongType = 2,
    /// A NaN or infinite value.
    #[error("non-finite value")]
    NonFinite = 3,
    /// A count above the fixed capacity of its array.
    #[error("count above capacity")]
    CountAboveCapacity = 4,
    /// An enumeration code that does not exist.
    #[error("invalid enumeration code")]
    InvalidCode = 5,
    /// Session id of another session.
    #[error("foreign session id")]
    ForeignSession = 6,
    /// Aircraft hash of another aircraft.
    #[error("foreign aircraft hash")]
    ForeignAircraft = 7,
    /// Sequence number older than the last accepted one of this publisher epoch.
    #[error("old sequence number")]
    OldSequence = 8,
    /// Sequence number equal to the last accepted one of this publisher epoch.
    #[error("duplicate sequence number")]
    DuplicateSequence = 9,
    /// Publisher epoch older than the last accepted one of this publisher.
    #[error("stale publisher epoch")]
    StaleEpoch = 10,
    /// A value outside its limits (effector limits, stick range).
    #[error("value outside its limits")]
    OutOfLimits = 11,
    /// A value that is finite but meaningless (non-unit quaternion, zero step count).
    #[error("invalid value")]
    InvalidValue = 12,
    /// A message for a step the receiver does not expect (lockstep).
    #[error("unexpected step")]
    UnexpectedStep = 13,
    /// No tag, or a tag that does not verify under the publisher's key (docs/security.md).
    #[error("unauthenticated (missing or wrong tag)")]
    Unauthenticated = 14,
    /// A publisher the session does not allow on this topic (docs/security.md).
    #[error("unauthorized publisher for this topic")]
    Unauthorized = 15,
}

impl RejectReason {
    /// Number of reasons (≤ [`MAX_REJECT_REASONS`](crate::MAX_REJECT_REASONS)).
    pub const COUNT: usize = 16;
    /// Every reason, in code order.
    pub const ALL: [RejectReason; Self::COUNT] = [
        RejectReason::Malformed,
        RejectReason::WrongVersion,
        RejectReason::WrongType,
        RejectReason::NonFinite,
        RejectReason::CountAboveCapacity,
        RejectReason::InvalidCode,
        RejectReason::ForeignSession,
        RejectReason::ForeignAircraft,
        RejectReason::OldSequence,
        RejectReason::DuplicateSequence,
        RejectReason::StaleEpoch,
        RejectReason::OutOfLimits,
        RejectReason::InvalidValue,
        RejectReason::UnexpectedStep,
        RejectReason::Unauthenticated,
        RejectReason::Unauthorized,
    ];
    /// The reason with this code.
    pub fn from_code(code: u32) -> Option<Self> {
        Self::ALL.get(code as usize).copied()
    }
    /// Snake-case name for logs and tables.
    pub fn name(self) -> &'static str {
        match self {
            RejectReason::Malformed => "malformed",
            RejectReason::WrongVersion => "wrong_version",
            RejectReason::WrongType => "wrong_type",
            RejectReason::NonFinite => "non_finite",
            RejectReason::CountAboveCapacity => "count_above_capacity",
            RejectReason::InvalidCode => "invalid_code",
            RejectReason::ForeignSession => "foreign_session",
            RejectReason::ForeignAircraft => "foreign_aircraft",
            RejectReason::OldSequence => "old_sequence",
            RejectReason::DuplicateSequence => "duplicate_sequence",
            RejectReason::StaleEpoch => "stale_epoch",
            RejectReason::OutOfLimits => "out_of_limits",
            RejectReason::InvalidValue => "invalid_value",
            RejectReason::UnexpectedStep => "unexpected_step",
            RejectReason::Unauthenticated => "unauthenticated",
            RejectReason::Unauthorized => "unauthorized",
        }
    }
}
