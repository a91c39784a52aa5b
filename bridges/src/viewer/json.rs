//! Bus messages as plot-ready JSON: one JSON object per message, with the field names, the
//! nesting and the SI units of the contract's `.msg` definition (the MCAP `ros2msg` schema
//! the recorder writes), so that a Foxglove message path such as
//! `"vtol/default/aircraft/state".euler[1]` means the same on a live channel and in a
//! recording.
//!
//! The conversion reads the message's own CDR encoding ([`Message::encode_cdr`]) field by
//! field, in the order and with the types of its `.msg` text
//! ([`MessageKind::mcap_schema_text`]): there is no second, hand-written field list that
//! could drift from the contract. The JSON schema of each channel is made from the same text.

use serde_json::{json, Map, Value};
use vtol_messages::cdr::CdrReader;
use vtol_messages::schema::MCAP_DEPENDENCY_SEPARATOR;
use vtol_messages::{DecodeError, Message, MessageKind};

/// A primitive of the contract's `.msg` files.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Primitive {
    F64,
    U8,
    U32,
    U64,
    I32,
    I64,
}

impl Primitive {
    fn parse(name: &str) -> Option<Primitive> {
        Some(match name {
            "float64" => Primitive::F64,
            "uint8" => Primitive::U8,
            "uint32" => Primitive::U32,
            "uint64" => Primitive::U64,
            "int32" => Primitive::I32,
            "int64" => Primitive::I64,
            _ => return None,
        })
    }

    fn read(self, r: &mut CdrReader<'_>) -> Result<Value, DecodeError> {
        Ok(match self {
            Primitive::F64 => json!(f64::from_le_bytes(r.read_bytes()?)),
            Primitive::U8 => json!(u8::from_le_bytes(r.read_bytes()?)),
            Primitive::U32 => json!(u32::from_le_bytes(r.read_bytes()?)),
            Primitive::U64 => json!(u64::from_le_bytes(r.read_bytes()?)),
            Primitive::I32 => json!(i32::from_le_bytes(r.read_bytes()?)),
            Primitive::I64 => json!(i64::from_le_bytes(r.read_bytes()?)),
        })
    }

    fn schema(self) -> Value {
        match self {
            Primitive::F64 => json!({ "type": "number" }),
            _ => json!({ "type": "integer" }),
        }
    }
}

/// The type of one field: a primitive or a nested message, alone or as a fixed array.
#[derive(Clone, Debug, PartialEq)]
enum FieldType {
    Primitive(Primitive),
    /// Index into [`MsgLayout::types`].
    Nested(usize),
}

#[derive(Clone, Debug, PartialEq)]
struct FieldLayout {
    name: String,
    ty: FieldType,
    /// `Some(n)` for `T[n]`.
    array: Option<usize>,
}

/// The field layout of one message kind, from its `.msg` text: the message's own fields
/// (`types[0]`) and those of the types it nests (the header).
#[derive(Clone, Debug, PartialEq)]
pub struct MsgLayout {
    kind: MessageKind,
    /// (full ROS name, fields) of the message and of each nested type.
    types: Vec<(String, Vec<FieldLayout>)>,
}

/// Why a `.msg` text could not be read (a contract change this module does not know).
#[derive(Debug, thiserror::Error)]
#[error("the .msg schema of {kind:?}, line `{line}`: {why}")]
pub struct LayoutError {
    kind: MessageKind,
    line: String,
    why: &'static str,
}

impl MsgLayout {
    /// The layout of `kind`, from its MCAP `ros2msg` schema text.
    pub fn of(kind: MessageKind) -> Result<MsgLayout, LayoutError> {
        let text = kind.mcap_schema_text();
        let mut blocks: Vec<(String, Vec<(String, String)>)> = vec![(String::new(), Vec::new())];
        for line in text.lines().map(str::trim) {
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            if line == MCAP_DEPENDENCY_SEPARATOR {
                blocks.push((String::new(), Vec::new()));
                continue;
            }
            let last = blocks.last_mut().expect("one block at least");
            if let Some(name) = line.strip_prefix("MSG: ") {
                last.0 = name.to_string();
                continue;
            }
            // A constant (`uint32 KIND_AIRCRAFT_STATE=6`, ROS 2 interface definition) takes no
            // room in the message.
            if line.contains('=') {
                continue;
            }
            let mut words = line.split_whitespace();
            let (Some(ty), Some(name), None) = (words.next(), words.next(), words.next()) else {
                return Err(LayoutError { kind, line: line.into(), why: "not `type name`" });
            };
            last.1.push((ty.to_string(), name.to_string()));
        }
        let names: Vec<String> = blocks.iter().map(|(n, _)| n.clone()).collect();
        let mut types = Vec::new();
        for (name, fields) in blocks {
            let mut out = Vec::new();
            for (ty, field) in fields {
                let (base, array) = match ty.split_once('[') {
                    Some((b, n)) => {
                        let n = n.trim_end_matches(']').parse::<usize>().map_err(|_| LayoutError {
                            kind,
                            line: format!("{ty} {field}"),
                            why: "only fixed-size arrays are known",
                        })?;
                        (b, Some(n))
                    }
                    None => (ty.as_str(), None),
                };
                let ty = match Primitive::parse(base) {
                    Some(p) => FieldType::Primitive(p),
                    None => {
                        // `vtol_msgs/MessageHeader` names the block `MSG: vtol_msgs/MessageHeader`.
                        let i = names.iter().skip(1).position(|n| n == base).map(|i| i + 1).ok_or_else(|| LayoutError {
                            kind,
                            line: format!("{ty} {field}"),
                            why: "unknown type",
                        })?;
                        FieldType::Nested(i)
                    }
                };
                out.push(FieldLayout { name: field, ty, array });
            }
            types.push((name, out));
        }
        Ok(MsgLayout { kind, types })
    }

    /// The message kind.
    pub fn kind(&self) -> MessageKind {
        self.kind
    }

    fn read_type(&self, t: usize, r: &mut CdrReader<'_>) -> Result<Value, DecodeError> {
        let mut obj = Map::new();
        for f in &self.types[t].1 {
            let one = |r: &mut CdrReader<'_>| match f.ty {
                FieldType::Primitive(p) => p.read(r),
                FieldType::Nested(i) => self.read_type(i, r),
            };
            let v = match f.array {
                Some(n) => Value::Array((0..n).map(|_| one(r)).collect::<Result<_, _>>()?),
                None => one(r)?,
            };
            obj.insert(f.name.clone(), v);
        }
        Ok(Value::Object(obj))
    }

    /// `msg` as a JSON object with the `.msg` field names.
    pub fn to_json<M: Message>(&self, msg: &M) -> Result<Value, DecodeError> {
        let data = msg.encode_cdr();
        let mut r = CdrReader::new(&data)?;
        let v = self.read_type(0, &mut r)?;
        r.finish()?;
        Ok(v)
    }

    fn type_schema(&self, t: usize) -> Value {
        let mut props = Map::new();
        for f in &self.types[t].1 {
            let one = match f.ty {
                FieldType::Primitive(p) => p.schema(),
                FieldType::Nested(i) => self.type_schema(i),
            };
            let v = match f.array {
                Some(n) => json!({ "type": "array", "items": one, "minItems": n, "maxItems": n }),
                None => one,
            };
            props.insert(f.name.clone(), v);
        }
        let required: Vec<&str> = self.types[t].1.iter().map(|f| f.name.as_str()).collect();
        json!({ "type": "object", "properties": props, "required": required })
    }

    /// The JSON schema of the channel (title: the ROS type `vtol_msgs/msg/<Type>`, as the
    /// recorder's schema name).
    pub fn json_schema(&self) -> Value {
        let mut s = self.type_schema(0);
        s["title"] = json!(format!("{}/msg/{}", vtol_messages::schema::ROS_PACKAGE, self.kind.ros_name()));
        s["description"] = json!(self
            .kind
            .msg_text()
            .lines()
            .take_while(|l| l.starts_with('#'))
            .map(|l| l.trim_start_matches('#').trim())
            .collect::<Vec<_>>()
            .join(" "));
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use vtol_messages::{AircraftState, Health, Loads, PilotInput};

    #[test]
    fn every_kind_has_a_layout_and_its_json_has_every_field() {
        for &kind in MessageKind::ALL {
            let l = MsgLayout::of(kind).unwrap();
            let schema = l.json_schema();
            assert_eq!(schema["type"], "object");
            assert!(schema["properties"]["header"]["properties"]["step"].is_object(), "{kind:?}");
        }
    }

    #[test]
    fn a_state_reads_back_with_its_values_and_names() {
        let mut s = AircraftState::default();
        s.header.step = 1234;
        s.header.time = 1.234;
        s.euler = [0.1, -0.2, 3.0];
        s.airspeed = 12.5;
        let v = MsgLayout::of(MessageKind::AircraftState).unwrap().to_json(&s).unwrap();
        assert_eq!(v["header"]["step"], 1234);
        assert_eq!(v["header"]["time"], 1.234);
        assert_eq!(v["euler"][1], -0.2);
        assert_eq!(v["airspeed"], 12.5);
        assert_eq!(v["position_ned"].as_array().unwrap().len(), 3);
    }

    #[test]
    fn arrays_and_integers_of_health_loads_and_pilot() {
        let mut h = Health::default();
        h.state = 2;
        h.input_kind[3] = 6;
        h.rejected[15] = 7;
        let v = MsgLayout::of(MessageKind::Health).unwrap().to_json(&h).unwrap();
        assert_eq!(v["state"], 2);
        assert_eq!(v["input_kind"][3], 6);
        assert_eq!(v["rejected"][15], 7);
        let mut l = Loads::default();
        l.rotor_thrust[31] = 500.0;
        l.total_power = 1e5;
        let v = MsgLayout::of(MessageKind::Loads).unwrap().to_json(&l).unwrap();
        assert_eq!(v["rotor_thrust"][31], 500.0);
        assert_eq!(v["element_force_x"].as_array().unwrap().len(), 64);
        assert_eq!(v["total_power"], 1e5);
        let mut p = PilotInput::default();
        p.aux[7] = -1.0;
        p.throttle = 0.5;
        let v = MsgLayout::of(MessageKind::PilotInput).unwrap().to_json(&p).unwrap();
        assert_eq!(v["aux"][7], -1.0);
        assert_eq!(v["throttle"], 0.5);
    }
}
