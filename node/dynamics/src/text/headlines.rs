//! The first line of each analysis command's text output: the aircraft, its content hash and
//! what was computed (the tables below it are [`super::reports`]).

use crate::analysis::attainable::AttainableSet;
use crate::analysis::failures::FailureAnalysis;
use crate::model::Aircraft;
use crate::trim::TrimResult;

/// `<name> (hash <first 16 hex digits>)`: how every report names the aircraft.
pub fn aircraft_tag(ac: &Aircraft) -> String {
    format!("{} (hash {})", ac.name, &ac.hash.hex()[..16])
}

/// `vtol trim`: the condition of a sweep in words, after the aircraft. With a climb rate the
/// first column is the horizontal airspeed (velocity components); angles in degrees as given.
pub fn trim_condition(
    altitude_m: f64,
    climb_rate_m_s: Option<f64>,
    climb_angle_deg: Option<f64>,
    sideslip_deg: f64,
    turn_rate_deg_s: f64,
    controls: &str,
) -> String {
    let mut parts = vec![format!("altitude {altitude_m} m")];
    if let Some(r) = climb_rate_m_s {
        parts.push(format!("climb rate {r} m/s, first column the horizontal airspeed"));
    }
    if let Some(g) = climb_angle_deg {
        parts.push(format!("climb angle {g} deg"));
    }
    if sideslip_deg != 0.0 {
        parts.push(format!("sideslip {sideslip_deg} deg"));
    }
    if turn_rate_deg_s != 0.0 {
        parts.push(format!("turn rate {turn_rate_deg_s} deg/s"));
    }
    parts.push(format!("controls {controls}"));
    parts.join(", ")
}

/// `vtol linearize`: the trim point the model is taken at.
pub fn trimmed_headline(ac: &Aircraft, speed_m_s: f64, t: &TrimResult) -> String {
    format!(
        "{}, trimmed at {speed_m_s} m/s: pitch {:.3} deg, roll {:.3} deg, alpha {:.3} deg, power {:.4} kW, residual {:.1e}",
        aircraft_tag(ac),
        t.pitch_rad.to_degrees(),
        t.roll_rad.to_degrees(),
        t.alpha_rad.to_degrees(),
        t.total_power_w / 1000.0,
        t.residual_norm
    )
}

/// `vtol failures`: the cases computed and the all-engines-operative rotor loads.
pub fn failures_headline(ac: &Aircraft, speed_m_s: f64, engines_out: usize, a: &FailureAnalysis, secs: f64) -> String {
    let n = &a.nominal;
    format!(
        "{}, {speed_m_s} m/s, {engines_out} engine(s) out: {} cases in {secs:.2} s; AEO T0 {:.1} N, Q0 {:.2} N·m, P0 {:.2} kW per rotor",
        aircraft_tag(ac),
        a.cases.len(),
        n.max_thrust_n,
        n.max_torque_nm,
        n.max_power_w / 1e3
    )
}

/// `vtol attainable`: the effectors mapped and the vertices computed.
pub fn attainable_headline(ac: &Aircraft, speed_m_s: f64, a: &AttainableSet, secs: f64) -> String {
    let names = a.names.join(", ");
    format!("{}, {speed_m_s} m/s: {} effectors ({names}), {} vertices in {secs:.3} s", aircraft_tag(ac), a.names.len(), a.vertices.len())
}
