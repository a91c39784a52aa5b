//! Every topic name, under `vtol/<session>/...`, in one place. A topic is typed by its
//! message, so a publisher and a subscriber of one topic cannot disagree on the type.
//! The same string is the zenoh key expression and the iceoryx2 service name.

use std::marker::PhantomData;

use crate::header::fnv1a64;
use crate::message::Message;
use crate::types::*;

/// Root of every topic.
pub const ROOT: &str = "vtol";

/// Why a session or topic name is refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum NameError {
    /// Empty, longer than 64 bytes, or with a character outside `[A-Za-z0-9_-]`.
    #[error("invalid {what} name {name:?}: use 1 to 64 characters of [A-Za-z0-9_-]")]
    Invalid {
        /// "session", "process" or "topic suffix".
        what: &'static str,
        /// The refused name.
        name: String,
    },
}

fn check_name(what: &'static str, name: &str, allow_slash: bool) -> Result<(), NameError> {
    let ok_char = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == '-' || (allow_slash && c == '/');
    let ok = !name.is_empty()
        && name.len() <= 64
        && name.chars().all(ok_char)
        && !name.starts_with('/')
        && !name.ends_with('/')
        && !name.contains("//");
    if ok {
        Ok(())
    } else {
        Err(NameError::Invalid { what, name: name.to_string() })
    }
}

/// A session: its name (the `<session>` of every topic) and its id (FNV-1a 64 of the name,
/// the header's `session_id`).
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Session {
    name: String,
    id: u64,
}

impl Session {
    /// A session named `name` (1 to 64 characters of `[A-Za-z0-9_-]`).
    pub fn new(name: &str) -> Result<Self, NameError> {
        check_name("session", name, false)?;
        Ok(Session { name: name.to_string(), id: fnv1a64(name) })
    }
    /// The name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The id written into headers.
    pub fn id(&self) -> u64 {
        self.id
    }
}

/// Publisher id of a process name (FNV-1a 64), the header's `publisher_id`.
pub fn publisher_id(process: &str) -> u64 {
    fnv1a64(process)
}

/// A topic carrying messages of type `M`.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Topic<M> {
    name: String,
    _message: PhantomData<fn() -> M>,
}

impl<M: Message> Topic<M> {
    /// `vtol/<session>/<suffix>`; `suffix` is 1 to 64 characters of `[A-Za-z0-9_-/]`.
    /// Prefer the named constructors below; this one is for tests, benchmarks and extensions.
    pub fn custom(session: &Session, suffix: &str) -> Result<Self, NameError> {
        check_name("topic suffix", suffix, true)?;
        Ok(Self::new_unchecked(session, suffix))
    }

    fn new_unchecked(session: &Session, suffix: &str) -> Self {
        Topic { name: format!("{ROOT}/{}/{suffix}", session.name()), _message: PhantomData }
    }

    /// The full name, `vtol/<session>/...` (zenoh key expression, iceoryx2 service name).
    pub fn name(&self) -> &str {
        &self.name
    }
}

macro_rules! topics {
    ($( $(#[doc = $doc:literal])* $fn_name:ident, $suffix_const:ident = $suffix:literal : $ty:ty; )*) => {
        $(
            #[doc = concat!("Suffix of [`", stringify!($fn_name), "`].")]
            pub const $suffix_const: &str = $suffix;
            $(#[doc = $doc])*
            #[doc = concat!("\n\n`vtol/<session>/", $suffix, "`, carrying [`", stringify!($ty), "`].")]
            pub fn $fn_name(session: &Session) -> Topic<$ty> {
                Topic::new_unchecked(session, $suffix)
            }
        )*
        /// Every standard topic suffix with its message kind (for recorders and tools).
        pub const ALL: &[(&str, crate::kind::MessageKind)] = &[
            $( ($suffix, <$ty as Message>::KIND), )*
        ];
    };
}

topics! {
    /// Pilot inputs (pilot bridge → FCS).
    pilot_input, PILOT_INPUT = "pilot/input": PilotInput;
    /// Wrench demand (FCS → allocation).
    control_demand, CONTROL_DEMAND = "control/demand": ControlDemand;
    /// Demanded effector values (allocation → actuators).
    effector_demand, EFFECTOR_DEMAND = "effector/demand": EffectorDemand;
    /// Achieved effector values (actuators → node).
    effector_command, EFFECTOR_COMMAND = "effector/command": EffectorCommand;
    /// Effector health (actuators or node → allocation, recorder).
    effector_status, EFFECTOR_STATUS = "effector/status": EffectorStatus;
    /// Aircraft state (node → everyone).
    aircraft_state, AIRCRAFT_STATE = "aircraft/state": AircraftState;
    /// Trim point the node started from or reset to (node → everyone).
    trim_point, TRIM_POINT = "aircraft/trim": TrimPoint;
    /// Loads (node → recorder).
    loads, LOADS = "aircraft/loads": Loads;
    /// Health of every process (all publishers on one topic, told apart by `publisher_id`).
    health, HEALTH = "health": Health;
    /// Session control commands (anyone → node, actuators).
    sim_control, SIM_CONTROL = "control/sim": SimControl;
    /// Acknowledgements of session control commands (node, actuators → anyone).
    sim_control_ack, SIM_CONTROL_ACK = "control/ack": SimControl;
}
