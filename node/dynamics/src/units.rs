//! Unit conversions at the edges: files and displays use degrees and rpm, the engine radians
//! and rad/s.

use std::f64::consts::PI;

/// rad/s per rpm.
pub const RPM_TO_RAD_S: f64 = 2.0 * PI / 60.0;

/// Converts rpm to rad/s.
pub fn rpm_to_rad_s(rpm: f64) -> f64 {
    rpm * RPM_TO_RAD_S
}

/// Converts rad/s to rpm.
pub fn rad_s_to_rpm(rad_s: f64) -> f64 {
    rad_s / RPM_TO_RAD_S
}

/// Converts radians to degrees.
pub fn deg(rad: f64) -> f64 {
    rad.to_degrees()
}

/// Converts degrees to radians.
pub fn rad(deg: f64) -> f64 {
    deg.to_radians()
}
