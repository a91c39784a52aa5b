//! The registry of message kinds: [`MessageKind`], the header's `type_id`. It depends on no
//! message type, so that the header and the messages can name it (their `.msg` constants,
//! `#[codes(MessageKind)]`); [`crate::message`] adds what needs the types, from the same
//! list ([`with_kinds`]).

/// Calls macro `$m` with the list of kinds, `Type = code, aircraft: bool;` (the code is the
/// header's `type_id`; `aircraft`: the message must carry the session's aircraft hash): the
/// one list the enum here and the per-type impls of [`crate::message`] are made from.
macro_rules! with_kinds {
    ($m:ident) => {
        $m! {
            EffectorCommand = 1, aircraft: true;
            EffectorStatus = 2, aircraft: true;
            PilotInput = 3, aircraft: false;
            ControlDemand = 4, aircraft: false;
            EffectorDemand = 5, aircraft: true;
            AircraftState = 6, aircraft: true;
            TrimPoint = 7, aircraft: true;
            Loads = 8, aircraft: true;
            Health = 9, aircraft: false;
            SimControl = 10, aircraft: false;
        }
    };
}
pub(crate) use with_kinds;

macro_rules! kind_enum {
    ($( $ty:ident = $code:literal, aircraft: $air:literal; )*) => {
        /// The message types of the contract; the code is the header's `type_id`.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        #[repr(u32)]
        pub enum MessageKind { $( #[doc = concat!("[`", stringify!($ty), "`](crate::types::", stringify!($ty), ")")] $ty = $code, )* }

        impl MessageKind {
            /// Every kind, in code order.
            pub const ALL: &'static [MessageKind] = &[$(MessageKind::$ty),*];
            /// The kind with this type id.
            pub fn from_code(code: u32) -> Option<Self> {
                match code { $( $code => Some(MessageKind::$ty), )* _ => None }
            }
            /// Short ROS 2 name (`AircraftState`).
            pub fn ros_name(self) -> &'static str {
                match self { $( MessageKind::$ty => stringify!($ty), )* }
            }
            /// True if the message must carry the session's aircraft hash (not 0).
            pub fn requires_aircraft_hash(self) -> bool {
                match self { $( MessageKind::$ty => $air, )* }
            }
        }

        /// `KIND_AIRCRAFT_STATE=6`: the header's `type_id` and `Health.input_kind` codes in
        /// the `.msg` files.
        impl crate::schema::MsgConstants for MessageKind {
            const PREFIX: &'static str = "KIND_";
            fn codes() -> Vec<(&'static str, u64)> {
                vec![$( (stringify!($ty), $code as u64), )*]
            }
        }
    };
}

with_kinds!(kind_enum);
