//! How the aircraft description follows the gross mass: every mass of the file (the body's
//! and each element's) scales by k = m/m_file, so that the file's mass distribution (its CG)
//! is kept while the total is the gross mass the loop evaluates; the airframe's size
//! follows the square-cube law of geometrically similar aircraft (lengths ∝ m^(1/3) at
//! constant density: areas ∝ m^(2/3), inertias ∝ m·L² ∝ m^(5/3); Galileo's square-cube law
//! as applied to flying things by H. Tennekes, *The Simple Science of Flight*, MIT Press,
//! 2nd ed. 2009, ch. 1, where wing loading grows as W^(1/3)): the flat-plate drag areas
//! (`drag.cds_m2`: fuselage, booms, frame) and the control surfaces' reference areas by
//! k^(2/3), the span and chord of every wing element (wings, tails, fins; aspect ratio
//! kept) and of every control surface by k^(1/3), the inertia of the body and of every
//! element about its own CG by k^(5/3). Element positions are kept (the rotor arrangement,
//! the tail arms), so a part of the inertia about the aircraft's CG, m·r², scales by k only.
//! The lifting rotors take the design's radius (fixed, or from the gross
//! mass at a disk loading), with the chord (performance model) at constant solidity, the
//! thrust and torque coefficients (coefficient model: kt ∝ R⁴, kq ∝ R⁵ at constant CT, CP),
//! and the spin inertia ∝ R⁵ (geometrically similar blades at constant solidity: blade mass
//! ∝ R·c·t ∝ R³, times R²; it sets the rotor's speed response and gyroscopic moments).
//! Their speed limit keeps the file's thrust margin T_max/W: with T ∝ R⁴Ω² at constant CT,
//! Ω_max ∝ √(m/m_file)·(R_file/R)². (The loop sizes the motors by torque and power, not by
//! speed; a speed limit held fixed would make every gross mass above the file's thrust
//! margin untrimmable, a starting guess included.) The edits are `--set` overrides of the file
//! (`vtol_dynamics::description::Override`), so the aircraft is built and checked exactly
//! as the file would be.

use toml::{Table, Value};
use vtol_dynamics::description::Override;

use super::design::Scaling;
use super::PresizeError;

/// What the sizing rewrites in one aircraft file.
#[derive(Clone, Debug)]
pub struct ScalingPlan {
    /// Total mass of the file, kg.
    pub file_mass_kg: f64,
    masses: Vec<(String, f64)>,
    /// Sizes that follow the square-cube law: (path, file value, exponent of m/m_file).
    sizes: Vec<(String, f64, f64)>,
    /// Lifting rotors' radius in the file, m.
    pub file_radius_m: f64,
    lifting_element: String,
    /// Lifting rotors (instances of the lifting element).
    pub lifting_count: usize,
    scaled_with_radius: Vec<(String, f64, f64)>,
    speed_limits: Vec<(String, f64)>,
    /// Radius of the cruise element's rotor, m (0 without one).
    pub cruise_radius_m: f64,
}

fn num(v: Option<&Value>) -> Option<f64> {
    match v? {
        Value::Float(f) => Some(*f),
        Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

impl ScalingPlan {
    /// Reads what `scaling` names in the aircraft file's text.
    pub fn new(aircraft_text: &str, scaling: &Scaling) -> Result<ScalingPlan, PresizeError> {
        let bad = |what: String| PresizeError::Scaling { what };
        let doc: Table = toml::from_str(aircraft_text).map_err(|e| bad(format!("the aircraft file is not TOML: {e}")))?;
        let mut masses = Vec::new();
        let mut sizes = Vec::new();
        let mut total = 0.0;
        let body = doc.get("mass").and_then(Value::as_table).ok_or_else(|| bad("the aircraft file has no [mass]".into()))?;
        let m_body = num(body.get("mass_kg")).ok_or_else(|| bad("the aircraft file has no mass.mass_kg".into()))?;
        masses.push(("mass.mass_kg".to_string(), m_body));
        total += m_body;
        if let Some(i) = body.get("inertia_kg_m2").and_then(Value::as_table) {
            for (k, v) in i {
                if let Some(x) = num(Some(v)) {
                    sizes.push((format!("mass.inertia_kg_m2.{k}"), x, 5.0 / 3.0));
                }
            }
        }
        let elements = doc.get("elements").and_then(Value::as_table).ok_or_else(|| bad("the aircraft file has no elements".into()))?;
        for (name, e) in elements {
            let Some(t) = e.as_table() else { continue };
            let count = t.get("instances").and_then(Value::as_array).map_or(1, Vec::len);
            if let Some(m) = num(t.get("mass_kg")) {
                masses.push((format!("elements.{name}.mass_kg"), m));
                total += m * count as f64;
            }
            sizes.extend(square_cube(name, t));
        }
        for (what, name) in [("lifting_element", Some(&scaling.lifting_element)), ("cruise_element", scaling.cruise_element.as_ref())] {
            if let Some(n) = name {
                if !elements.contains_key(n) {
                    return Err(bad(format!("scaling.{what}: the aircraft file has no element `{n}`")));
                }
            }
        }
        let lift = elements[&scaling.lifting_element].as_table().ok_or_else(|| bad("the lifting element is not a table".into()))?;
        let rotor = lift
            .get("rotor")
            .and_then(Value::as_table)
            .ok_or_else(|| bad(format!("element `{}` has no rotor", scaling.lifting_element)))?;
        let file_radius_m = num(rotor.get("radius_m")).ok_or_else(|| bad("the lifting rotor has no radius_m".into()))?;
        let base = format!("elements.{}.rotor", scaling.lifting_element);
        let mut scaled_with_radius = Vec::new();
        if let Some(v) = num(rotor.get("spin_inertia_kg_m2")) {
            scaled_with_radius.push((format!("{base}.spin_inertia_kg_m2"), v, 5.0));
        }
        if let Some(model) = rotor.get("model").and_then(Value::as_table) {
            for (key, exponent) in [("chord_m", 1.0), ("kt_n_s2_per_rad2", 4.0), ("kq_n_m_s2_per_rad2", 5.0)] {
                if let Some(v) = num(model.get(key)) {
                    scaled_with_radius.push((format!("{base}.model.{key}"), v, exponent));
                }
            }
        }
        // The speed limits of the lifting rotors' effectors (module doc).
        let speed_effectors: Vec<String> = match lift.get("instances").and_then(Value::as_array) {
            Some(list) => list.iter().filter_map(|i| i.get("speed_effector")?.as_str().map(String::from)).collect(),
            None => lift.get("speed_effector").and_then(Value::as_str).map(String::from).into_iter().collect(),
        };
        let mut speed_limits = Vec::new();
        if let Some(list) = doc.get("effectors").and_then(Value::as_array) {
            for (i, e) in list.iter().enumerate() {
                let named = e.get("name").and_then(Value::as_str).is_some_and(|n| speed_effectors.iter().any(|s| s == n));
                if let (true, Some(max)) = (named, num(e.get("max"))) {
                    speed_limits.push((format!("effectors[{i}].max"), max));
                }
            }
        }
        let cruise_radius_m = scaling
            .cruise_element
            .as_ref()
            .and_then(|n| num(elements[n].as_table()?.get("rotor")?.as_table()?.get("radius_m")))
            .unwrap_or(0.0);
        Ok(ScalingPlan {
            cruise_radius_m,
            file_mass_kg: total,
            masses,
            sizes,
            file_radius_m,
            lifting_element: scaling.lifting_element.clone(),
            lifting_count: speed_effectors.len().max(1),
            scaled_with_radius,
            speed_limits,
        })
    }

    /// The radius of the lifting rotors at gross mass `m`, m.
    pub fn radius_m(&self, scaling: &Scaling, m: f64) -> f64 {
        match (scaling.rotor_radius_m, scaling.disk_loading_n_m2) {
            (Some(r), _) => r,
            (None, Some(dl)) => (m * vtol_dynamics::atmosphere::G0 / (self.lifting_count as f64 * std::f64::consts::PI * dl)).sqrt(),
            (None, None) => self.file_radius_m,
        }
    }

    /// The overrides that make the file an aircraft of gross mass `m` and lifting-rotor
    /// radius `radius_m`.
    pub fn overrides(&self, m: f64, radius_m: f64) -> Vec<Override> {
        let k = m / self.file_mass_kg;
        let mut out: Vec<Override> = self.masses.iter().map(|(path, v)| Override { path: path.clone(), value: v * k }).collect();
        out.extend(self.sizes.iter().map(|(path, v, e)| Override { path: path.clone(), value: v * k.powf(*e) }));
        let r = radius_m / self.file_radius_m;
        out.extend(self.speed_limits.iter().map(|(path, v)| Override { path: path.clone(), value: v * k.sqrt() / (r * r) }));
        if radius_m != self.file_radius_m {
            out.push(Override { path: format!("elements.{}.rotor.radius_m", self.lifting_element), value: radius_m });
            out.extend(self.scaled_with_radius.iter().map(|(path, v, e)| Override { path: path.clone(), value: v * r.powf(*e) }));
        }
        out
    }
}

/// The sizes of element `name` that follow the square-cube law (module doc), with their
/// exponents of m/m_file: its own inertia, its flat-plate drag area, a wing's span and
/// chord, a control surface's reference area and chord.
fn square_cube(name: &str, t: &Table) -> Vec<(String, f64, f64)> {
    let mut out = Vec::new();
    let mut push = |key: String, v: Option<&Value>, exponent: f64| {
        if let Some(x) = num(v) {
            out.push((format!("elements.{name}.{key}"), x, exponent));
        }
    };
    if let Some(i) = t.get("inertia_kg_m2").and_then(Value::as_table) {
        for (k, v) in i {
            push(format!("inertia_kg_m2.{k}"), Some(v), 5.0 / 3.0);
        }
    }
    if let Some(d) = t.get("drag").and_then(Value::as_table) {
        push("drag.cds_m2".into(), d.get("cds_m2"), 2.0 / 3.0);
    }
    if t.get("type").and_then(Value::as_str) == Some("wing") {
        push("span_m".into(), t.get("span_m"), 1.0 / 3.0);
        push("chord_m".into(), t.get("chord_m"), 1.0 / 3.0);
    }
    if let Some(sf) = t.get("surface").and_then(Value::as_table) {
        push("surface.reference_area_m2".into(), sf.get("reference_area_m2"), 2.0 / 3.0);
        push("surface.chord_m".into(), sf.get("chord_m"), 1.0 / 3.0);
    }
    out
}
