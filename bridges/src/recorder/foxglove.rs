//! The Foxglove pose channels: the aircraft's pose in Foxglove's well-known schemas
//! `foxglove.FrameTransform` and `foxglove.PoseInFrame`, JSON-encoded (MCAP schema encoding
//! `jsonschema`, message encoding `json`), so that Foxglove's 3-D panel shows the aircraft
//! without protobuf descriptors.
//!
//! Foxglove's 3-D world is z-up; ours is NED earth axes and FRD body axes (DESIGN.md). The
//! recorder converts, for the frames `world_enu` (east, north, up; origin = the NED origin)
//! and `body_flu` (forward, left, up; origin = the aircraft reference point):
//! - position: `p_enu = (E, N, -D) = (p_ned.y, p_ned.x, -p_ned.z)`;
//! - attitude: `q_enu_flu = q_enu_ned * q_ned_frd * q_frd_flu`, where `q_ned_frd` is the
//!   state's quaternion (body FRD to NED), `q_enu_ned` the 180° rotation about the axis
//!   `(1, 1, 0)/√2` (it swaps x and y and flips z: the NED→ENU axis permutation) and
//!   `q_frd_flu` the 180° rotation about x (it flips y and z).
//!
//! Field layout: Foxglove's schemas (github.com/foxglove/schemas, `jsonschema/`):
//! FrameTransform = {timestamp {sec, nsec}, parent_frame_id, child_frame_id, translation
//! {x, y, z}, rotation {x, y, z, w}}; PoseInFrame = {timestamp, frame_id, pose {position,
//! orientation}}.

use glam::{DQuat, DVec3};
use serde_json::{json, Value};
use vtol_messages::AircraftState;

/// Foxglove's name of the transform schema.
pub const FRAME_TRANSFORM_SCHEMA: &str = "foxglove.FrameTransform";
/// Foxglove's name of the pose schema.
pub const POSE_IN_FRAME_SCHEMA: &str = "foxglove.PoseInFrame";
/// The z-up earth frame: east, north, up.
pub const WORLD_FRAME: &str = "world_enu";
/// The z-up body frame: forward, left, up.
pub const BODY_FRAME: &str = "body_flu";

/// Position NED → ENU.
pub fn ned_to_enu(p_ned: [f64; 3]) -> DVec3 {
    DVec3::new(p_ned[1], p_ned[0], -p_ned[2])
}

/// Attitude body FRD → NED (scalar first, as `AircraftState::quaternion`) to body FLU → ENU.
pub fn attitude_enu_flu(q_ned_frd_wxyz: [f64; 4]) -> DQuat {
    let [w, x, y, z] = q_ned_frd_wxyz;
    let q_ned_frd = DQuat::from_xyzw(x, y, z, w);
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let q_enu_ned = DQuat::from_xyzw(h, h, 0.0, 0.0);
    let q_frd_flu = DQuat::from_xyzw(1.0, 0.0, 0.0, 0.0);
    (q_enu_ned * q_ned_frd * q_frd_flu).normalize()
}

fn time_json(ns: u64) -> Value {
    json!({ "sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000 })
}

fn vector3_schema() -> Value {
    json!({ "type": "object", "properties": {
        "x": { "type": "number" }, "y": { "type": "number" }, "z": { "type": "number" } } })
}

fn quaternion_schema() -> Value {
    json!({ "type": "object", "properties": {
        "x": { "type": "number" }, "y": { "type": "number" }, "z": { "type": "number" }, "w": { "type": "number" } } })
}

fn time_schema() -> Value {
    json!({ "type": "object", "properties": {
        "sec": { "type": "integer", "minimum": 0 },
        "nsec": { "type": "integer", "minimum": 0, "maximum": 999_999_999 } } })
}

/// The JSON schema of `foxglove.FrameTransform` (Foxglove's field layout).
pub fn frame_transform_schema() -> String {
    json!({
        "title": FRAME_TRANSFORM_SCHEMA,
        "description": "A transform between two reference frames in 3D space",
        "type": "object",
        "properties": {
            "timestamp": time_schema(),
            "parent_frame_id": { "type": "string" },
            "child_frame_id": { "type": "string" },
            "translation": vector3_schema(),
            "rotation": quaternion_schema(),
        }
    })
    .to_string()
}

/// The JSON schema of `foxglove.PoseInFrame` (Foxglove's field layout).
pub fn pose_in_frame_schema() -> String {
    json!({
        "title": POSE_IN_FRAME_SCHEMA,
        "description": "A timestamped pose for an object or reference frame in 3D space",
        "type": "object",
        "properties": {
            "timestamp": time_schema(),
            "frame_id": { "type": "string" },
            "pose": { "type": "object", "properties": {
                "position": vector3_schema(), "orientation": quaternion_schema() } },
        }
    })
    .to_string()
}

/// `world_enu` → `body_flu` at `stamp_ns` (the message's log time, so that Foxglove's
/// transform look-up at playback time finds it).
pub fn frame_transform(state: &AircraftState, stamp_ns: u64) -> Vec<u8> {
    let p = ned_to_enu(state.position_ned);
    let q = attitude_enu_flu(state.quaternion);
    json!({
        "timestamp": time_json(stamp_ns),
        "parent_frame_id": WORLD_FRAME,
        "child_frame_id": BODY_FRAME,
        "translation": { "x": p.x, "y": p.y, "z": p.z },
        "rotation": { "x": q.x, "y": q.y, "z": q.z, "w": q.w },
    })
    .to_string()
    .into_bytes()
}

/// The aircraft pose in `world_enu` at `stamp_ns`.
pub fn pose_in_frame(state: &AircraftState, stamp_ns: u64) -> Vec<u8> {
    let p = ned_to_enu(state.position_ned);
    let q = attitude_enu_flu(state.quaternion);
    json!({
        "timestamp": time_json(stamp_ns),
        "frame_id": WORLD_FRAME,
        "pose": { "position": { "x": p.x, "y": p.y, "z": p.z },
                  "orientation": { "x": q.x, "y": q.y, "z": q.z, "w": q.w } },
    })
    .to_string()
    .into_bytes()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn q_from_euler_ned(roll: f64, pitch: f64, yaw: f64) -> [f64; 4] {
        // ZYX: q = qz(yaw) qy(pitch) qx(roll), body FRD -> NED.
        let q = DQuat::from_rotation_z(yaw) * DQuat::from_rotation_y(pitch) * DQuat::from_rotation_x(roll);
        [q.w, q.x, q.y, q.z]
    }

    fn close(a: DVec3, b: DVec3) -> bool {
        // Unit vectors through two rotations: rounding only.
        (a - b).length() < 1e-12
    }

    #[test]
    fn position_ned_to_enu() {
        assert_eq!(ned_to_enu([1.0, 2.0, -50.0]), DVec3::new(2.0, 1.0, 50.0));
    }

    #[test]
    fn level_north_forward_is_enu_north_and_up_is_up() {
        let q = attitude_enu_flu(q_from_euler_ned(0.0, 0.0, 0.0));
        assert!(close(q * DVec3::X, DVec3::Y), "forward -> north");
        assert!(close(q * DVec3::Y, -DVec3::X), "left -> west");
        assert!(close(q * DVec3::Z, DVec3::Z), "up -> up");
    }

    #[test]
    fn heading_east_pitch_up_roll_right() {
        let d = std::f64::consts::FRAC_PI_2;
        // Heading east: forward -> ENU east.
        let q = attitude_enu_flu(q_from_euler_ned(0.0, 0.0, d));
        assert!(close(q * DVec3::X, DVec3::X));
        // Nose up 90 deg while heading north: forward -> up.
        let q = attitude_enu_flu(q_from_euler_ned(0.0, d, 0.0));
        assert!(close(q * DVec3::X, DVec3::Z));
        // Right wing down 90 deg (roll +90 deg, heading north): body left (FLU +y) -> up.
        let q = attitude_enu_flu(q_from_euler_ned(d, 0.0, 0.0));
        assert!(close(q * DVec3::Y, DVec3::Z));
    }

    #[test]
    fn messages_are_json_with_foxglove_fields() {
        let mut s = AircraftState::default();
        s.quaternion = [1.0, 0.0, 0.0, 0.0];
        s.position_ned = [3.0, 4.0, -10.0];
        let v: Value = serde_json::from_slice(&frame_transform(&s, 1_500_000_000)).unwrap();
        assert_eq!(v["timestamp"]["sec"], 1);
        assert_eq!(v["timestamp"]["nsec"], 500_000_000);
        assert_eq!(v["translation"]["x"], 4.0);
        assert_eq!(v["translation"]["z"], 10.0);
        assert_eq!(v["child_frame_id"], BODY_FRAME);
        let p: Value = serde_json::from_slice(&pose_in_frame(&s, 0)).unwrap();
        assert_eq!(p["pose"]["position"]["y"], 3.0);
        let schema: Value = serde_json::from_str(&frame_transform_schema()).unwrap();
        assert_eq!(schema["title"], FRAME_TRANSFORM_SCHEMA);
    }
}
