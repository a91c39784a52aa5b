//! One field list, three views: the `#[repr(C)]` struct, its ROS 2 `.msg` text and its CDR
//! codec. [`bus_struct!`](crate::bus_struct) generates all three from a single declaration,
//! so the zero-copy layout (iceoryx2) and the self-describing encoding (zenoh, MCAP) cannot
//! drift apart: there is no hand-written per-field code anywhere.

use crate::cdr::{CdrReader, CdrWriter, DecodeError};

/// ROS 2 package name of every type in this crate (`vtol_msgs/msg/AircraftState`).
pub const ROS_PACKAGE: &str = "vtol_msgs";

/// Separator between a schema and its dependencies in MCAP `ros2msg` schemas (the same line
/// `ros2 bag` writes): 80 `=` then `MSG: pkg/Type`.
pub const MCAP_DEPENDENCY_SEPARATOR: &str = "================================================================================";

/// A value that can be a field of a bus message: fixed size, CDR-encodable, with a ROS 2 type.
pub trait Field: Copy + 'static {
    /// All-zero value (arrays longer than 32 have no `Default`).
    const ZERO: Self;
    /// ROS 2 `.msg` type of the field, e.g. `float64`, `float64[64]`, `vtol_msgs/MessageHeader`.
    fn ros_type() -> String;
    /// Appends the `(ros name, .msg text)` of every nested message type this one uses.
    fn nested(_out: &mut Vec<(String, String)>) {}
    /// Writes the value in CDR.
    fn encode(&self, w: &mut CdrWriter<'_>);
    /// Reads the value from CDR.
    fn decode(r: &mut CdrReader<'_>) -> Result<Self, DecodeError>;
    /// False if any floating-point value inside is NaN or infinite.
    fn is_finite(&self) -> bool {
        true
    }
    /// Bitwise equality (NaN payloads and signed zeros compared as bits).
    fn bits_eq(&self, other: &Self) -> bool;
}

macro_rules! primitive_field {
    ($t:ty, $ros:literal, $zero:expr, $finite:expr, $bits:expr) => {
        impl Field for $t {
            const ZERO: Self = $zero;
            fn ros_type() -> String {
                $ros.to_string()
            }
            fn encode(&self, w: &mut CdrWriter<'_>) {
                w.write_bytes(self.to_le_bytes());
            }
            fn decode(r: &mut CdrReader<'_>) -> Result<Self, DecodeError> {
                Ok(<$t>::from_le_bytes(r.read_bytes()?))
            }
            fn is_finite(&self) -> bool {
                let f: fn(&$t) -> bool = $finite;
                f(self)
            }
            fn bits_eq(&self, other: &Self) -> bool {
                let f: fn(&$t, &$t) -> bool = $bits;
                f(self, other)
            }
        }
    };
}

primitive_field!(f64, "float64", 0.0, |v| f64::is_finite(*v), |a, b| a.to_bits() == b.to_bits());
primitive_field!(u8, "uint8", 0, |_| true, |a, b| a == b);
primitive_field!(u32, "uint32", 0, |_| true, |a, b| a == b);
primitive_field!(u64, "uint64", 0, |_| true, |a, b| a == b);
primitive_field!(i32, "int32", 0, |_| true, |a, b| a == b);
primitive_field!(i64, "int64", 0, |_| true, |a, b| a == b);

impl<T: Field, const N: usize> Field for [T; N] {
    const ZERO: Self = [T::ZERO; N];
    fn ros_type() -> String {
        format!("{}[{}]", T::ros_type(), N)
    }
    fn nested(out: &mut Vec<(String, String)>) {
        T::nested(out)
    }
    fn encode(&self, w: &mut CdrWriter<'_>) {
        for v in self {
            v.encode(w);
        }
    }
    fn decode(r: &mut CdrReader<'_>) -> Result<Self, DecodeError> {
        let mut out = [T::ZERO; N];
        for v in out.iter_mut() {
            *v = T::decode(r)?;
        }
        Ok(out)
    }
    fn is_finite(&self) -> bool {
        self.iter().all(Field::is_finite)
    }
    fn bits_eq(&self, other: &Self) -> bool {
        self.iter().zip(other).all(|(a, b)| a.bits_eq(b))
    }
}

/// An enumeration that travels as a code in a message field: its ROS 2 `.msg` constants
/// (`uint32 SET_WIND=8`), so that a client in any language reads the codes from the `.msg`
/// file instead of copying them from the Rust source. Declared on a field by
/// `#[codes(Enum)]` in [`bus_struct!`](crate::bus_struct).
pub trait MsgConstants {
    /// Prefix of every constant's name (`KIND_`), empty when the variant names are clear
    /// alone; it keeps the names of two enumerations of one message apart.
    const PREFIX: &'static str;
    /// (variant name in `UpperCamelCase` or `snake_case`, code) of every variant, in code order.
    fn codes() -> Vec<(&'static str, u64)>;
    /// The constant lines for a field of ROS 2 type `field_type` (`uint32`, `uint8[64]`: the
    /// constants take the element type), one `TYPE PREFIX_NAME=CODE` line per variant.
    fn msg_constants(field_type: &str) -> String {
        let ty = field_type.split('[').next().unwrap_or(field_type);
        Self::codes().into_iter().map(|(name, code)| format!("{ty} {}{}={code}\n", Self::PREFIX, screaming_snake(name))).collect()
    }
}

/// `REJECT_OLD_SEQUENCE=8`: the indices of `Health.rejected` (and `SimControl.ack_result`
/// minus one) in the `.msg` files.
impl MsgConstants for crate::reject::RejectReason {
    const PREFIX: &'static str = "REJECT_";
    fn codes() -> Vec<(&'static str, u64)> {
        crate::reject::RejectReason::ALL.iter().map(|&r| (r.name(), r as u64)).collect()
    }
}

/// `SetWind` (or `set_wind`) -> `SET_WIND`, the ROS 2 style of a constant's name.
pub fn screaming_snake(camel: &str) -> String {
    let mut out = String::with_capacity(camel.len() + 4);
    for (i, c) in camel.chars().enumerate() {
        if c.is_ascii_uppercase() && i > 0 {
            out.push('_');
        }
        out.push(c.to_ascii_uppercase());
    }
    out
}

/// A struct made by [`bus_struct!`](crate::bus_struct): it has a `.msg` definition of its own.
pub trait MsgDefinition: Field {
    /// Short ROS 2 name, e.g. `AircraftState`.
    const ROS_NAME: &'static str;
    /// The `.msg` file text of this type alone (field docs as `#` comments).
    fn msg_text() -> String;
    /// Full ROS 2 name, `vtol_msgs/msg/AircraftState` (the MCAP schema name).
    fn ros_full_name() -> String {
        format!("{ROS_PACKAGE}/msg/{}", Self::ROS_NAME)
    }
    /// The MCAP `ros2msg` schema: this type's text, then every nested type after a separator
    /// line and `MSG: vtol_msgs/Name`, as `ros2 bag record` writes it.
    fn mcap_schema_text() -> String {
        let mut text = Self::msg_text();
        let mut deps = Vec::new();
        Self::nested(&mut deps);
        let own = <Self as Field>::ros_type();
        let mut seen = std::collections::BTreeSet::new();
        seen.insert(own);
        for (name, def) in deps {
            if seen.insert(name.clone()) {
                text.push_str(MCAP_DEPENDENCY_SEPARATOR);
                text.push('\n');
                text.push_str(&format!("MSG: {name}\n"));
                text.push_str(&def);
            }
        }
        text
    }
}

/// Declares a bus struct: the `#[repr(C)]` type (deriving iceoryx2's `ZeroCopySend` with the `zero-copy` feature), its
/// [`Field`] impl (CDR codec, finiteness, bitwise equality) and its [`MsgDefinition`]
/// (`.msg` text with the doc comments of the fields as comments). Only `///` doc attributes
/// are accepted on fields, so that they can be copied into the `.msg` text, and after them
/// `#[codes(Enum)]` on a field that carries the codes of a [`MsgConstants`] enumeration:
/// its constants follow the field in the `.msg` text (ROS 2 constant syntax, `TYPE NAME=VALUE`).
#[macro_export]
#[doc(hidden)]
macro_rules! bus_struct {
    (
        $(#[doc = $doc:literal])*
        pub struct $name:ident {
            $( $(#[doc = $fdoc:literal])* $(#[codes($codes:path)])? pub $field:ident : $ty:ty, )*
        }
    ) => {
        $(#[doc = $doc])*
        #[derive(Debug, Clone, Copy, PartialEq)]
        #[derive($crate::__private::zerocopy::IntoBytes, $crate::__private::zerocopy::Immutable)]
        #[cfg_attr(feature = "zero-copy", derive($crate::__private::ZeroCopySend))]
        #[repr(C)]
        pub struct $name {
            $( $(#[doc = $fdoc])* pub $field: $ty, )*
        }

        impl Default for $name {
            fn default() -> Self {
                <Self as $crate::schema::Field>::ZERO
            }
        }

        impl $crate::schema::Field for $name {
            const ZERO: Self = $name { $( $field: <$ty as $crate::schema::Field>::ZERO, )* };
            fn ros_type() -> String {
                format!("{}/{}", $crate::schema::ROS_PACKAGE, stringify!($name))
            }
            fn nested(out: &mut Vec<(String, String)>) {
                $( <$ty as $crate::schema::Field>::nested(out); )*
                out.push((
                    <Self as $crate::schema::Field>::ros_type(),
                    <Self as $crate::schema::MsgDefinition>::msg_text(),
                ));
            }
            fn encode(&self, w: &mut $crate::cdr::CdrWriter<'_>) {
                $( $crate::schema::Field::encode(&self.$field, w); )*
            }
            fn decode(r: &mut $crate::cdr::CdrReader<'_>) -> Result<Self, $crate::cdr::DecodeError> {
                Ok($name { $( $field: <$ty as $crate::schema::Field>::decode(r)?, )* })
            }
            fn is_finite(&self) -> bool {
                true $( && $crate::schema::Field::is_finite(&self.$field) )*
            }
            fn bits_eq(&self, other: &Self) -> bool {
                true $( && $crate::schema::Field::bits_eq(&self.$field, &other.$field) )*
            }
        }

        impl $crate::schema::MsgDefinition for $name {
            const ROS_NAME: &'static str = stringify!($name);
            fn msg_text() -> String {
                let mut text = String::new();
                $( text.push_str(&format!("#{}\n", $doc)); )*
                $(
                    text.push('\n');
                    $( text.push_str(&format!("#{}\n", $fdoc)); )*
                    text.push_str(&format!("{} {}\n",
                        <$ty as $crate::schema::Field>::ros_type(), stringify!($field)));
                    $( text.push_str(&<$codes as $crate::schema::MsgConstants>::msg_constants(
                        &<$ty as $crate::schema::Field>::ros_type())); )?
                )*
                text
            }
        }
    };
}

/// [`bus_struct!`](crate::bus_struct) by a path of this module, for the declarations of the
/// crate (the header, the messages).
pub(crate) use bus_struct;
