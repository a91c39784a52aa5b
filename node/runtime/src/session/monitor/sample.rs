//! One sample of the flight as the monitor sees it (state and the commands in force), and
//! what each axis's law commands of it: the response, its name and its settling band (the
//! paper's Figure 25 criteria). Shared by the tracking report and the per-axis statistics.

use serde::Serialize;
use vtol_control::fcs::wingborne::turn_rate;
use vtol_control::laws::{Axis, Law, LawSelection};

/// One aircraft state with the pilot's commands in force at its step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]

pub struct Sample {
    /// Simulation time, s.
    pub t: f64,
    /// Roll, pitch, yaw, rad.
    pub euler: [f64; 3],
    /// Body rates p, q, r, rad/s.
    pub rates: [f64; 3],
    /// Velocity NED, m/s.
    pub velocity_ned: [f64; 3],
    /// Position NED, m.
    pub position_ned: [f64; 3],
    /// Command of each axis (pitch, roll, yaw, vertical) in SI, from the stick and the laws;
    /// NaN before the first pilot input.
    pub command: [f64; 4],
    /// The trim roll and pitch the attitude laws hold with the stick centred at this
    /// state's airspeed, rad ([`vtol_control::schedule::AttitudeDatum`]): ACAH and ACVH
    /// command the attitude about it.
    pub datum: [f64; 2],
    /// The laws in force at this step when the pilot engaged others than the session's
    /// (`None`: the session's).
    pub laws: Option<LawSelection>,
    /// Airspeed, m/s.
    pub airspeed: f64,
    /// Trim pitch of the schedule at the airspeed, rad (`pac`; 0 without a schedule).
    pub trim_pitch: f64,
}

/// The response of `axis` flown under `law`, in SI, the quantity its command sets.
pub fn response(s: &Sample, axis: Axis, law: Law) -> f64 {
    let [phi, theta, psi] = s.euler;
    let [p, q, r] = s.rates;
    let [vn, ve, vd] = s.velocity_ned;
    match (axis, law) {
        // About the trim attitude, as the laws command it.
        (Axis::Pitch, Law::Acah | Law::Acvh) => theta - s.datum[1],
        (Axis::Roll, Law::Acah | Law::Acvh) => phi - s.datum[0],
        // Euler angle rates (ZYX kinematics).
        (Axis::Pitch, Law::Att) => q * phi.cos() - r * phi.sin(),
        (Axis::Roll, Law::Att) => p + (q * phi.sin() + r * phi.cos()) * theta.tan(),
        (Axis::Pitch, Law::Sas) => q,
        (Axis::Roll, Law::Sas) => p,
        (Axis::Yaw, Law::Sas) => r,
        (Axis::Pitch, Law::Trc) => vn * psi.cos() + ve * psi.sin(),
        (Axis::Roll, Law::Trc) => -vn * psi.sin() + ve * psi.cos(),
        (Axis::Yaw, Law::Rchh) => (q * phi.sin() + r * phi.cos()) / theta.cos(),
        (Axis::Vertical, Law::Vrc) => -vd,
        (Axis::Pitch, Law::Pac) => theta - s.trim_pitch,
        // The heading rate beyond the coordinated turn's at the bank flown: the pedal's.
        (Axis::Yaw, Law::Ct) => (q * phi.sin() + r * phi.cos()) / theta.cos() - turn_rate(phi, s.airspeed),
        _ => f64::NAN,
    }
}

/// What [`response`] is for `axis` flown under `law`: the quantity the law commands (a
/// plot's title, a statistic's name). TRC on pitch and roll commands the ground speeds
/// along and across the heading, not an attitude.
pub fn quantity(axis: Axis, law: Law) -> &'static str {
    match (axis, law) {
        (Axis::Pitch, Law::Acah | Law::Acvh) => "pitch attitude",
        (Axis::Roll, Law::Acah | Law::Acvh) => "roll attitude",
        (Axis::Pitch, Law::Att) => "pitch attitude rate",
        (Axis::Roll, Law::Att) => "roll attitude rate",
        (Axis::Pitch, Law::Sas) => "pitch rate q",
        (Axis::Roll, Law::Sas) => "roll rate p",
        (Axis::Yaw, Law::Sas) => "yaw rate r",
        (Axis::Pitch, Law::Trc) => "forward ground speed",
        (Axis::Roll, Law::Trc) => "lateral ground speed",
        (Axis::Yaw, Law::Rchh) => "heading rate",
        (Axis::Vertical, Law::Vrc) => "climb rate",
        (Axis::Pitch, Law::Pac) => "pitch attitude about trim",
        (Axis::Yaw, Law::Ct) => "heading rate beyond the turn's",
        _ => "not commanded",
    }
}

/// The band a response must settle in: attitude ±1°, rates ±2°/s, speeds
/// ±0.2 m/s, airspeed ±1 m/s; SI.
pub fn band(law: Law) -> f64 {
    match law {
        Law::Acah | Law::Acvh | Law::Pac => 1f64.to_radians(),
        Law::Att | Law::Sas | Law::Rchh | Law::Ct => 2f64.to_radians(),
        Law::Trc | Law::Vrc => 0.2,
        Law::Ash => 1.0,
    }
}
