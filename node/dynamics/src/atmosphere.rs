//! International Standard Atmosphere (ISO 2533:1975) with a temperature offset.
//!
//! Pressure follows the standard profile at the given geopotential altitude (the
//! offset shifts temperature, as in the usual "ISA + ΔT" flight-test convention);
//! density then follows from the ideal-gas law at the offset temperature.
//! Valid from −1 km to 20 km (troposphere and the lower, isothermal stratosphere).

use serde::{Deserialize, Serialize};

/// Standard gravity (m/s²), ISO 2533.
pub const G0: f64 = 9.806_65;
/// Specific gas constant of dry air (J/(kg·K)).
pub const R_AIR: f64 = 287.052_87;
/// Ratio of specific heats of air.
pub const GAMMA_AIR: f64 = 1.4;
const T0: f64 = 288.15;
const P0: f64 = 101_325.0;
/// Tropospheric lapse rate (K/m).
const LAPSE: f64 = 0.0065;
const H_TROPOPAUSE: f64 = 11_000.0;
/// Sutherland's law constants (ISO 2533).
const SUTHERLAND_BETA: f64 = 1.458e-6;
const SUTHERLAND_S: f64 = 110.4;

/// Air properties at one point.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct AirState {
    /// kg/m³
    pub density: f64,
    /// Pa
    pub pressure: f64,
    /// K
    pub temperature: f64,
    /// m/s
    pub speed_of_sound: f64,
    /// Pa·s
    pub dynamic_viscosity: f64,
}

impl AirState {
    /// Sea-level standard day.
    pub fn sea_level() -> Self {
        Atmosphere::default().at(0.0)
    }
}

/// ISA with a temperature offset ΔT (K).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Atmosphere {
    /// Offset added to the standard temperature at every altitude (K).
    #[serde(default)]
    pub temperature_offset_k: f64,
}

impl Atmosphere {
    /// An ISA atmosphere with the temperature offset from standard, K.
    pub fn new(temperature_offset_k: f64) -> Self {
        Self { temperature_offset_k }
    }

    /// Air properties at geopotential altitude `altitude_m` (m above mean sea level).
    /// Altitudes outside [−1 km, 20 km] are clamped to that range, the model's validity.
    ///
    /// The standard pressure comes from a cubic Hermite table (50 m nodes, exact slopes
    /// dp/dh = −p·g/(R·T) from hydrostatics) rather than `powf`: f(x, u) calls this every
    /// evaluation, and the table agrees with the closed form to about 1e-11 relative
    /// (interpolation error ≈ (Δh/H)⁴/384 with scale height H ≥ 6.3 km; tested to 1e-10).
    #[inline(always)]
    pub fn at(&self, altitude_m: f64) -> AirState {
        let h = altitude_m.clamp(H_MIN, H_MAX);
        let pressure = pressure_table().interpolate(h);
        self.air(standard_temperature(h), pressure)
    }

    /// Air properties from the closed-form ISO 2533 profile (reference for the table).
    pub fn at_exact(&self, altitude_m: f64) -> AirState {
        let h = altitude_m.clamp(H_MIN, H_MAX);
        self.air(standard_temperature(h), standard_pressure(h))
    }

    #[inline(always)]
    fn air(&self, t_std: f64, pressure: f64) -> AirState {
        let temperature = t_std + self.temperature_offset_k;
        // One square root for the speed of sound and Sutherland's law (√(γR) folds).
        let sqrt_t = temperature.sqrt();
        AirState {
            density: pressure / (R_AIR * temperature),
            pressure,
            temperature,
            speed_of_sound: (GAMMA_AIR * R_AIR).sqrt() * sqrt_t,
            dynamic_viscosity: SUTHERLAND_BETA * temperature * sqrt_t / (temperature + SUTHERLAND_S),
        }
    }
}

const H_MIN: f64 = -1_000.0;
const H_MAX: f64 = 20_000.0;
/// Node spacing of the pressure table; 11 km (the tropopause kink) falls on a node.
const H_STEP: f64 = 50.0;
/// 1/H_STEP: the look-up multiplies (f calls it every evaluation).
const INV_H_STEP: f64 = 1.0 / H_STEP;

fn standard_temperature(h: f64) -> f64 {
    T0 - LAPSE * h.min(H_TROPOPAUSE)
}

/// ISO 2533 standard pressure (Pa) at geopotential altitude h.
fn standard_pressure(h: f64) -> f64 {
    let exponent = G0 / (R_AIR * LAPSE);
    if h <= H_TROPOPAUSE {
        P0 * (standard_temperature(h) / T0).powf(exponent)
    } else {
        let t11 = standard_temperature(H_TROPOPAUSE);
        let p11 = P0 * (t11 / T0).powf(exponent);
        p11 * (-G0 * (h - H_TROPOPAUSE) / (R_AIR * t11)).exp()
    }
}

struct PressureTable {
    p: Vec<f64>,
    dp: Vec<f64>,
}

impl PressureTable {
    fn build() -> Self {
        let n = ((H_MAX - H_MIN) / H_STEP).round() as usize + 1;
        let p: Vec<f64> = (0..n).map(|i| standard_pressure(H_MIN + i as f64 * H_STEP)).collect();
        let dp = p.iter().enumerate().map(|(i, p)| -p * G0 / (R_AIR * standard_temperature(H_MIN + i as f64 * H_STEP))).collect();
        Self { p, dp }
    }

    #[inline(always)]
    fn interpolate(&self, h: f64) -> f64 {
        let s = (h - H_MIN) * INV_H_STEP;
        let i = (s as usize).min(self.p.len() - 2);
        let t = s - i as f64;
        // Cubic Hermite basis on [0, 1].
        let (t2, t3) = (t * t, t * t * t);
        let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
        let h10 = t3 - 2.0 * t2 + t;
        let h01 = -2.0 * t3 + 3.0 * t2;
        let h11 = t3 - t2;
        h00 * self.p[i] + h10 * H_STEP * self.dp[i] + h01 * self.p[i + 1] + h11 * H_STEP * self.dp[i + 1]
    }
}

fn pressure_table() -> &'static PressureTable {
    static TABLE: std::sync::OnceLock<PressureTable> = std::sync::OnceLock::new();
    TABLE.get_or_init(PressureTable::build)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sea_level_matches_iso_2533() {
        let a = Atmosphere::default().at(0.0);
        // ISO 2533 table values, given there to 5 significant digits.
        assert!((a.density - 1.2250).abs() < 1e-4, "{}", a.density);
        assert!((a.speed_of_sound - 340.294).abs() < 1e-3);
        assert!((a.dynamic_viscosity - 1.7894e-5).abs() < 1e-8);
    }

    #[test]
    fn tropopause_and_stratosphere_match_tables() {
        // ISO 2533: 11 km: 0.36392 kg/m³, 216.65 K; 20 km: 0.088035 kg/m³.
        let atm = Atmosphere::default();
        assert!((atm.at(11_000.0).density - 0.36392).abs() < 5e-5);
        assert!((atm.at(11_000.0).temperature - 216.65).abs() < 1e-9);
        assert!((atm.at(20_000.0).density - 0.088035).abs() < 5e-5);
    }

    #[test]
    fn pressure_table_matches_closed_form() {
        let atm = Atmosphere::new(7.0);
        let mut worst: f64 = 0.0;
        let mut h = -1_000.0;
        while h <= 20_000.0 {
            let (a, b) = (atm.at(h), atm.at_exact(h));
            worst = worst.max((a.pressure / b.pressure - 1.0).abs()).max((a.density / b.density - 1.0).abs());
            h += 7.3; // not commensurate with the 50 m nodes
        }
        assert!(worst < 1e-10, "worst relative error {worst:e}");
        assert_eq!(atm.at(-5_000.0), atm.at(-1_000.0), "clamped below the validity range");
    }

    #[test]
    fn hot_day_keeps_pressure_and_lowers_density() {
        let std = Atmosphere::default().at(1000.0);
        let hot = Atmosphere::new(20.0).at(1000.0);
        assert_eq!(std.pressure, hot.pressure);
        assert!((hot.density / std.density - std.temperature / hot.temperature).abs() < 1e-12);
    }
}
