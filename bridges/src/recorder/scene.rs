//! The 3-D scene of the live view: Foxglove's `foxglove.SceneUpdate`, JSON-encoded, built
//! from the aircraft's element tree (the paper's section 5: an aircraft is a tree of
//! elements attached by links, some articulated by effectors).
//!
//! - fuselage: a box; booms: cylinders along the body x axis under their rotors;
//! - wings: thin plates (chord × span) at their quarter-chord origin, in their own axes
//!   (a fin is a wing rolled -90°); control surfaces: plates behind their parent wing's
//!   trailing edge, turned about the hinge (the element's y axis) by the live deflection,
//!   trailing edge down positive as in the aircraft file;
//! - rotors: discs (cylinders of the rotor's diameter along the element's z axis, the
//!   thrust axis) coloured by thrust, blue (none) through green (the hover share
//!   `m g / n_rotors`) to red (twice that); tilt and every other articulation live, from the
//!   element poses of the achieved effector values (`EffectorCommand`);
//! - a trail of the flight path (a line strip in `world_enu`, at most `trail_points`
//!   points) and a ground grid at altitude 0 around the aircraft.
//!
//! The aircraft entity is in `body_flu` (the recorder's frame names,
//! [`super::foxglove`]): element poses are body FRD, converted to FLU by
//! `C = diag(1, -1, -1)` (`p_flu = C p_frd`, `R_flu = C R_frd C`).
//!
//! Field layout: Foxglove's schemas (github.com/foxglove/schemas, `jsonschema/`):
//! SceneUpdate = {deletions, entities}; SceneEntity = {timestamp, frame_id, id, lifetime,
//! frame_locked, metadata, arrows, cubes, spheres, cylinders, lines, triangles, texts,
//! models}; every array is present, empty when unused.

use std::collections::VecDeque;

use glam::{DMat3, DQuat, DVec3};
use serde_json::{json, Value};
use vtol_dynamics::description::ElementKind;
use vtol_dynamics::model::{Aircraft, ElementModel, Pose};

use crate::recorder::foxglove::{BODY_FRAME, WORLD_FRAME};

/// Foxglove's name of the scene schema.
pub const SCENE_UPDATE_SCHEMA: &str = "foxglove.SceneUpdate";

/// Standard gravity, m/s² (the hover share of a rotor's thrust).
const G: f64 = 9.80665;

/// Spacing and half-width of the ground grid, m.
const GRID_STEP_M: f64 = 10.0;
const GRID_HALF_LINES: i32 = 10;

#[derive(Clone, Copy, Debug)]
enum Shape {
    /// A box of `size` (element axes) centred at `center` (element axes).
    Box { size: DVec3, center: DVec3 },
    /// A boom: a cylinder along body x from `x0` to `x1` at the element's y, z.
    Boom { x0: f64, x1: f64, diameter: f64 },
    /// A flap behind the parent's trailing edge (`hinge_x` in element axes).
    Surface { hinge_x: f64, chord: f64, span: f64, effector: usize, gain: f64 },
    /// A rotor disc.
    Disc { radius: f64, rotor: usize },
}

#[derive(Clone, Debug)]
struct Part {
    element: usize,
    shape: Shape,
    color: [f64; 4],
}

/// The scene of one aircraft; [`Scene::update`] makes each frame's `SceneUpdate`.
#[derive(Clone, Debug)]
pub struct Scene {
    aircraft: Aircraft,
    parts: Vec<Part>,
    hover_share_n: f64,
    trail: VecDeque<DVec3>,
    trail_points: usize,
}

const GREY: [f64; 4] = [0.75, 0.75, 0.78, 1.0];
const DARK: [f64; 4] = [0.35, 0.35, 0.38, 1.0];
const WING: [f64; 4] = [0.85, 0.88, 0.95, 1.0];
const SURFACE: [f64; 4] = [1.0, 0.55, 0.1, 1.0];

fn flu(p: DVec3) -> DVec3 {
    DVec3::new(p.x, -p.y, -p.z)
}

fn flu_rotation(r: DMat3) -> DQuat {
    let c = DMat3::from_diagonal(DVec3::new(1.0, -1.0, -1.0));
    DQuat::from_mat3(&(c * r * c)).normalize()
}

fn pose_json(position: DVec3, q: DQuat) -> Value {
    json!({ "position": { "x": position.x, "y": position.y, "z": position.z },
            "orientation": { "x": q.x, "y": q.y, "z": q.z, "w": q.w } })
}

fn color_json(c: [f64; 4]) -> Value {
    json!({ "r": c[0], "g": c[1], "b": c[2], "a": c[3] })
}

fn vec_json(v: DVec3) -> Value {
    json!({ "x": v.x, "y": v.y, "z": v.z })
}

fn time_json(ns: u64) -> Value {
    json!({ "sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000 })
}

/// Blue (no thrust) to green (the hover share) to red (twice it and more).
pub fn thrust_color(fraction: f64) -> [f64; 4] {
    let f = if fraction.is_finite() { (fraction / 2.0).clamp(0.0, 1.0) } else { 0.0 };
    if f < 0.5 {
        let t = f * 2.0;
        [0.1, 0.3 + 0.6 * t, 1.0 - t, 0.7]
    } else {
        let t = (f - 0.5) * 2.0;
        [t, 0.9 - 0.7 * t, 0.0, 0.7]
    }
}

fn entity(id: &str, frame: &str, stamp_ns: u64) -> Value {
    json!({
        "timestamp": time_json(stamp_ns), "frame_id": frame, "id": id,
        "lifetime": { "sec": 0, "nsec": 0 }, "frame_locked": true, "metadata": [],
        "arrows": [], "cubes": [], "spheres": [], "cylinders": [], "lines": [],
        "triangles": [], "texts": [], "models": []
    })
}

impl Scene {
    /// The parts of `aircraft`, and a trail of at most `trail_points` points.
    pub fn new(aircraft: &Aircraft, trail_points: usize) -> Scene {
        let elems = &aircraft.elements;
        let desc = |name: &str| aircraft.description.elements.iter().find(|e| e.name == name).map(|e| &e.kind);
        let zero = vec![0.0; aircraft.n_effectors()];
        let at = |i: usize| aircraft.pose(i, &zero).position;
        let xs: Vec<f64> = (0..elems.len()).map(|i| at(i).x).collect();
        let (xmin, xmax) = xs.iter().fold((0.0f64, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
        let fuselage_len = (0.7 * (xmax - xmin)).max(1.0);
        let mut parts = Vec::new();
        for (i, e) in elems.iter().enumerate() {
            let kind = desc(&e.name);
            let shape = match (&e.model, kind) {
                (ElementModel::Rotor(r), _) => Shape::Disc { radius: r.rotor.radius_m(), rotor: r.rotor_index },
                (ElementModel::Wing(_), Some(ElementKind::Wing(w))) => {
                    let thick = (0.04 * w.chord_m).max(0.03);
                    Shape::Box { size: DVec3::new(w.chord_m, w.span_m, thick), center: DVec3::new(-0.25 * w.chord_m, 0.0, 0.0) }
                }
                (ElementModel::ControlSurface { surface, effector, gain }, _) => {
                    let parent = e.parent.and_then(|p| desc(&elems[p].name));
                    let (pc, ps) = match parent {
                        Some(ElementKind::Wing(w)) => (w.chord_m, w.span_m),
                        _ => (surface.chord_m, surface.reference_area_m2 / surface.chord_m.max(1e-3)),
                    };
                    let span = (surface.reference_area_m2 / surface.chord_m.max(1e-3)).min(ps);
                    Shape::Surface { hinge_x: -0.75 * pc, chord: 0.3 * pc, span, effector: *effector, gain: *gain }
                }
                (_, Some(ElementKind::Fuselage(_))) => {
                    let w = (fuselage_len / 7.0).max(0.3);
                    Shape::Box { size: DVec3::new(fuselage_len, w, w), center: DVec3::ZERO }
                }
                (_, Some(ElementKind::Boom(_))) => {
                    // Under the rotors beside it (same side, within a metre), else 2 m long.
                    let p = at(i);
                    let near: Vec<(f64, f64)> = elems
                        .iter()
                        .enumerate()
                        .filter_map(|(j, o)| match &o.model {
                            ElementModel::Rotor(r) if (at(j).y - p.y).abs() < 1.0 => Some((at(j).x, r.rotor.radius_m())),
                            _ => None,
                        })
                        .collect();
                    let x0 = near.iter().map(|(x, _)| *x).fold(p.x - 1.0, f64::min);
                    let x1 = near.iter().map(|(x, _)| *x).fold(p.x + 1.0, f64::max);
                    Shape::Boom { x0, x1, diameter: 0.2 }
                }
                (_, Some(ElementKind::Motor)) => Shape::Box { size: DVec3::splat(0.25), center: DVec3::ZERO },
                _ => continue,
            };
            let color = match shape {
                Shape::Box { .. } if matches!(e.model, ElementModel::Wing(_)) => WING,
                Shape::Box { .. } => GREY,
                Shape::Boom { .. } => DARK,
                Shape::Surface { .. } => SURFACE,
                Shape::Disc { .. } => thrust_color(0.0),
            };
            parts.push(Part { element: i, shape, color });
        }
        let rotors = aircraft.rotors.len().max(1) as f64;
        Scene {
            aircraft: aircraft.clone(),
            parts,
            hover_share_n: aircraft.mass_kg * G / rotors,
            trail: VecDeque::new(),
            trail_points: trail_points.max(2),
        }
    }

    /// How many parts the aircraft entity draws.
    pub fn part_count(&self) -> usize {
        self.parts.len()
    }

    /// The points of the trail now.
    pub fn trail_len(&self) -> usize {
        self.trail.len()
    }

    /// Adds the aircraft's position (ENU, m) to the trail (if it moved by a centimetre).
    pub fn extend_trail(&mut self, p_enu: DVec3) {
        if self.trail.back().is_none_or(|l| l.distance(p_enu) > 0.01) {
            if self.trail.len() == self.trail_points {
                self.trail.pop_front();
            }
            self.trail.push_back(p_enu);
        }
    }

    /// The `SceneUpdate` of one frame: the aircraft with the achieved effector values
    /// `effectors` (SI, aircraft order; missing ones 0) and the rotor thrusts `thrust_n`
    /// (rotor order), the trail, the grid under `p_enu`.
    pub fn update(&self, effectors: &[f64], thrust_n: &[f64], p_enu: DVec3, stamp_ns: u64) -> Value {
        let mut u = vec![0.0; self.aircraft.n_effectors()];
        for (d, s) in u.iter_mut().zip(effectors) {
            *d = *s;
        }
        let mut body = entity("aircraft", BODY_FRAME, stamp_ns);
        let (mut cubes, mut cylinders) = (Vec::new(), Vec::new());
        for part in &self.parts {
            let pose: Pose = self.aircraft.pose(part.element, &u);
            let rot = pose.rotation;
            match part.shape {
                Shape::Box { size, center } => cubes.push(json!({
                    "pose": pose_json(flu(pose.position + rot * center), flu_rotation(rot)),
                    "size": vec_json(size), "color": color_json(part.color) })),
                Shape::Boom { x0, x1, diameter } => {
                    let c = DVec3::new(0.5 * (x0 + x1), pose.position.y, pose.position.z);
                    // The cylinder's axis (its z) along body x.
                    let q = flu_rotation(DMat3::from_rotation_y(std::f64::consts::FRAC_PI_2));
                    cylinders.push(json!({
                        "pose": pose_json(flu(c), q), "size": vec_json(DVec3::new(diameter, diameter, x1 - x0)),
                        "bottom_scale": 1.0, "top_scale": 1.0, "color": color_json(part.color) }));
                }
                Shape::Surface { hinge_x, chord, span, effector, gain } => {
                    let delta = gain * u.get(effector).copied().unwrap_or(0.0);
                    // Trailing edge down (element +z) positive: a rotation about element +y.
                    let turn = DMat3::from_rotation_y(delta);
                    let center = DVec3::new(hinge_x, 0.0, 0.0) + turn * DVec3::new(-0.5 * chord, 0.0, 0.0);
                    let r = rot * turn;
                    cubes.push(json!({
                        "pose": pose_json(flu(pose.position + rot * center), flu_rotation(r)),
                        "size": vec_json(DVec3::new(chord, span, 0.03)), "color": color_json(part.color) }));
                }
                Shape::Disc { radius, rotor } => {
                    let t = thrust_n.get(rotor).copied().unwrap_or(0.0);
                    cylinders.push(json!({
                        "pose": pose_json(flu(pose.position), flu_rotation(rot)),
                        "size": vec_json(DVec3::new(2.0 * radius, 2.0 * radius, 0.04)),
                        "bottom_scale": 1.0, "top_scale": 1.0,
                        "color": color_json(thrust_color(t / self.hover_share_n)) }));
                }
            }
        }
        body["cubes"] = Value::Array(cubes);
        body["cylinders"] = Value::Array(cylinders);
        let mut trail = entity("trail", WORLD_FRAME, stamp_ns);
        trail["lines"] = json!([{
            "type": 0, "pose": pose_json(DVec3::ZERO, DQuat::IDENTITY), "thickness": 2.0, "scale_invariant": true,
            "points": self.trail.iter().map(|p| vec_json(*p)).collect::<Vec<_>>(),
            "color": color_json([1.0, 0.9, 0.2, 1.0]), "colors": [], "indices": [] }]);
        let mut grid = entity("ground", WORLD_FRAME, stamp_ns);
        let (cx, cy) = ((p_enu.x / GRID_STEP_M).round() * GRID_STEP_M, (p_enu.y / GRID_STEP_M).round() * GRID_STEP_M);
        let half = GRID_STEP_M * f64::from(GRID_HALF_LINES);
        let mut points = Vec::new();
        for k in -GRID_HALF_LINES..=GRID_HALF_LINES {
            let o = GRID_STEP_M * f64::from(k);
            points.extend([
                vec_json(DVec3::new(cx + o, cy - half, 0.0)),
                vec_json(DVec3::new(cx + o, cy + half, 0.0)),
                vec_json(DVec3::new(cx - half, cy + o, 0.0)),
                vec_json(DVec3::new(cx + half, cy + o, 0.0)),
            ]);
        }
        grid["lines"] = json!([{
            "type": 2, "pose": pose_json(DVec3::ZERO, DQuat::IDENTITY), "thickness": 1.0, "scale_invariant": true,
            "points": points, "color": color_json([0.5, 0.55, 0.5, 0.8]), "colors": [], "indices": [] }]);
        json!({ "deletions": [], "entities": [body, trail, grid] })
    }
}

fn number() -> Value {
    json!({ "type": "number" })
}

fn object(props: Value) -> Value {
    json!({ "type": "object", "properties": props })
}

fn array_of(items: Value) -> Value {
    json!({ "type": "array", "items": items })
}

/// The JSON schema of `foxglove.SceneUpdate` (Foxglove's field layout, the primitives this
/// viewer sends; the others as arrays).
pub fn scene_update_schema() -> String {
    let vec3 = object(json!({ "x": number(), "y": number(), "z": number() }));
    let quat = object(json!({ "x": number(), "y": number(), "z": number(), "w": number() }));
    let pose = object(json!({ "position": vec3, "orientation": quat }));
    let color = object(json!({ "r": number(), "g": number(), "b": number(), "a": number() }));
    let time =
        object(json!({ "sec": { "type": "integer", "minimum": 0 }, "nsec": { "type": "integer", "minimum": 0, "maximum": 999_999_999 } }));
    let cube = object(json!({ "pose": pose, "size": vec3, "color": color }));
    let cylinder = object(json!({ "pose": pose, "size": vec3, "bottom_scale": number(), "top_scale": number(), "color": color }));
    let line = object(json!({
        "type": { "type": "integer", "description": "0 LINE_STRIP, 1 LINE_LOOP, 2 LINE_LIST" },
        "pose": pose, "thickness": number(), "scale_invariant": { "type": "boolean" },
        "points": array_of(vec3.clone()), "color": color, "colors": array_of(color.clone()),
        "indices": array_of(json!({ "type": "integer" })) }));
    let any = json!({ "type": "object" });
    let entity = object(json!({
        "timestamp": time, "frame_id": { "type": "string" }, "id": { "type": "string" }, "lifetime": time,
        "frame_locked": { "type": "boolean" },
        "metadata": array_of(object(json!({ "key": { "type": "string" }, "value": { "type": "string" } }))),
        "arrows": array_of(any.clone()), "cubes": array_of(cube), "spheres": array_of(any.clone()),
        "cylinders": array_of(cylinder), "lines": array_of(line), "triangles": array_of(any.clone()),
        "texts": array_of(any.clone()), "models": array_of(any.clone()) }));
    let deletion = object(json!({ "timestamp": time, "type": { "type": "integer" }, "id": { "type": "string" } }));
    let mut s = object(json!({ "deletions": array_of(deletion), "entities": array_of(entity) }));
    s["title"] = json!(SCENE_UPDATE_SCHEMA);
    s["description"] = json!("An update to the entities displayed in a 3D scene");
    s.to_string()
}

#[cfg(test)]
mod tests {
    use super::*;
    use vtol_dynamics::model::ActuatorMode;

    fn lift_cruise() -> Aircraft {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../aircraft/lift_cruise.toml");
        crate::context::load_aircraft(std::path::Path::new(path), &[], ActuatorMode::External).unwrap().aircraft
    }

    #[test]
    fn the_lift_cruise_has_its_rotors_wings_surfaces_fuselage_and_booms() {
        let a = lift_cruise();
        let s = Scene::new(&a, 10);
        let v = s.update(&[], &[], DVec3::ZERO, 0);
        let body = &v["entities"][0];
        assert_eq!(body["frame_id"], BODY_FRAME);
        let cylinders = body["cylinders"].as_array().unwrap().len();
        // 13 rotor discs and 6 booms.
        assert_eq!(cylinders, 13 + 6, "{body}");
        let cubes = body["cubes"].as_array().unwrap().len();
        // Fuselage, two wing halves, horizontal tail, two fins; flaps, elevator, rudders.
        assert!(cubes >= 6 + 4, "{cubes}");
        assert_eq!(v["entities"][2]["lines"][0]["points"].as_array().unwrap().len(), 4 * (2 * GRID_HALF_LINES as usize + 1));
    }

    #[test]
    fn a_deflected_flap_moves_its_trailing_edge_down_and_thrust_colours_a_disc() {
        let a = lift_cruise();
        let s = Scene::new(&a, 10);
        let flap = a.effector_index("flap_left").unwrap();
        let z_of_flap = |u: &[f64]| {
            let v = s.update(u, &[], DVec3::ZERO, 0);
            // Cubes are drawn in part order, boxes and surfaces.
            let k = s
                .parts
                .iter()
                .filter(|p| matches!(p.shape, Shape::Box { .. } | Shape::Surface { .. }))
                .position(|p| matches!(p.shape, Shape::Surface { effector, .. } if effector == flap));
            v["entities"][0]["cubes"][k.unwrap()]["pose"]["position"]["z"].as_f64().unwrap()
        };
        let mut u = vec![0.0; a.n_effectors()];
        let level = z_of_flap(&u);
        u[flap] = 0.3;
        let down = z_of_flap(&u);
        assert!(down < level - 0.01, "trailing edge down: z (up) {down} < {level}");
        assert_eq!(thrust_color(0.0)[2], 1.0);
        assert!(thrust_color(4.0)[0] > 0.99);
    }

    #[test]
    fn the_trail_is_bounded() {
        let mut s = Scene::new(&lift_cruise(), 5);
        for k in 0..20 {
            s.extend_trail(DVec3::new(f64::from(k), 0.0, 50.0));
        }
        assert_eq!(s.trail_len(), 5);
        let schema: Value = serde_json::from_str(&scene_update_schema()).unwrap();
        assert_eq!(schema["title"], SCENE_UPDATE_SCHEMA);
    }
}
