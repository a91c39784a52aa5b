//! JSON schema of the aircraft file, for editors (e.g. Taplo / Even Better TOML).
//!
//! Generated from the same types the parser uses, so it cannot drift from the format.
//! Element tables are flat (mount fields beside the type's own), which serde cannot
//! express with derive alone, so each element schema is composed here.

use schemars::JsonSchema;
use serde_json::{json, Map, Value};

use super::types::*;
use crate::aero::{AirframeDrag, Wing};

struct Builder {
    defs: Map<String, Value>,
}

impl Builder {
    /// The schema of `T`, with its definitions hoisted to the root.
    fn schema<T: JsonSchema>(&mut self) -> Value {
        let mut v = serde_json::to_value(schemars::schema_for!(T)).unwrap_or(Value::Null);
        if let Some(Value::Object(defs)) = v.as_object_mut().and_then(|o| o.remove("$defs")) {
            self.defs.extend(defs);
        }
        if let Some(o) = v.as_object_mut() {
            o.remove("$schema");
        }
        v
    }

    fn properties<T: JsonSchema>(&mut self) -> (Map<String, Value>, Vec<Value>) {
        let v = self.schema::<T>();
        let props = v.get("properties").and_then(Value::as_object).cloned().unwrap_or_default();
        let required = v.get("required").and_then(Value::as_array).cloned().unwrap_or_default();
        (props, required)
    }

    /// A flat element table: `type`, the mount fields and the fields of `T`.
    fn element<T: JsonSchema>(&mut self, type_name: &str) -> Value {
        let (mut props, mut required) = self.properties::<T>();
        let (mount, _) = self.properties::<Mount>();
        props.extend(mount);
        props.insert("type".into(), json!({ "const": type_name }));
        required.push(json!("type"));
        json!({ "type": "object", "properties": props, "required": required, "additionalProperties": false })
    }

    fn bare_element(&mut self, type_name: &str) -> Value {
        self.element::<Empty>(type_name)
    }
}

#[derive(JsonSchema)]
#[allow(dead_code)]
struct Empty {}

/// A rotor of a group: what differs between the group's rotors.
#[derive(JsonSchema)]
#[allow(dead_code)]
struct GroupInstance {
    name: String,
    position_m: [f64; 3],
    #[serde(default)]
    orientation_deg: Option<[f64; 3]>,
    #[serde(default)]
    spin: Option<crate::rotor::Spin>,
    #[serde(default)]
    speed_effector: Option<String>,
    #[serde(default)]
    pitch_effector: Option<String>,
    #[serde(default)]
    thrust_effector: Option<String>,
    #[serde(default)]
    mass_kg: Option<f64>,
}

/// [`json_schema`] as pretty JSON with a final newline (the form committed as
/// aircraft/schema.json and printed by `vtol schema`).
pub fn json_schema_text() -> String {
    let mut s = serde_json::to_string_pretty(&json_schema()).unwrap_or_default();
    s.push('\n');
    s
}

/// The schema of the aircraft file format, as JSON (draft 2020-12).
pub fn json_schema() -> Value {
    let mut b = Builder { defs: Map::new() };
    let mut elements = vec![
        b.element::<FuselageDesc>("fuselage"),
        b.element::<FuselageDesc>("boom"),
        b.element::<Wing>("wing"),
        b.element::<ControlSurfaceDesc>("control_surface"),
        b.element::<RotorDesc>("rotor"),
        b.bare_element("hinge"),
        b.bare_element("motor"),
    ];
    let rotor = b.schema::<crate::rotor::Rotor>();
    let instance = b.schema::<GroupInstance>();
    let (mount, _) = b.properties::<Mount>();
    let mut group_props = mount;
    group_props.insert("type".into(), json!({ "const": "rotor_group" }));
    group_props.insert("cant_deg".into(), json!({ "type": "number", "description": "Roll tilt of every rotor of the group, degrees, positive outboard (anhedral), mirrored by side." }));
    group_props.insert("rotor".into(), rotor);
    group_props.insert("instances".into(), json!({ "type": "array", "minItems": 1, "items": instance }));
    elements.push(json!({
        "type": "object", "properties": group_props,
        "required": ["type", "rotor", "instances"], "additionalProperties": false
    }));
    let _ = b.schema::<AirframeDrag>();
    let info = b.schema::<Info>();
    let mass = b.schema::<MassDesc>();
    let effector = b.schema::<EffectorDesc>();
    let envelope = b.schema::<Envelope>();
    let gear = b.schema::<GearDesc>();
    json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": "VTOL aircraft description",
        "description": "Aircraft file of vtol-dynamics: a tree of elements, effectors in their defined order, mass properties and pilot-control mixers.",
        "type": "object",
        "properties": {
            "aircraft": info,
            "mass": mass,
            "effectors": { "type": "array", "items": effector },
            "elements": { "type": "object", "additionalProperties": { "oneOf": elements } },
            "mixers": {
                "type": "object",
                "description": "mode -> pilot control -> effector -> gain (effector unit per unit of pilot control)",
                "additionalProperties": { "type": "object", "additionalProperties": { "type": "object", "additionalProperties": { "type": "number" } } }
            },
            "envelope": envelope,
            "gear": { "type": "array", "items": gear }
        },
        "required": ["aircraft", "mass", "envelope"],
        "additionalProperties": false,
        "$defs": b.defs
    })
}
