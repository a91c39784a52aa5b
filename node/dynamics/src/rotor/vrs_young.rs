//! Young's linear vortex-ring-state curve: C. Young, "A Note on the Velocity Induced by a
//! Helicopter Rotor in the Vortex Ring State", RAE Technical Report 78125 (1978), as quoted
//! in J.G. Leishman, *Principles of Helicopter Aerodynamics* (2nd ed., 2006, axial-flight
//! chapter). Neither text was available to us; the constants are checked instead by the three
//! conditions that fix them (unit test `published_curve_is_fixed_by_three_conditions`).
//!
//! Climb-positive z = V_c/v_h, axial flow, published form:
//! * λ = κ(1 − z) for −1.5 ≤ z ≤ 0: the net flow through the disc, z + λ, stays at its hover
//!   value (κ = 1) through the vortex-ring state;
//! * λ = κ(7 + 3z) for −2 ≤ z ≤ −1.5: a straight fall to the windmill-brake solution of
//!   momentum theory, λ = 1 at z = −2.
//!
//! Against Castles & Gray's Table I this is the better of the published curves we have
//! (`tests/vrs_castles_gray.rs`): their measured collective at constant thrust is flat up to
//! λ2 ≈ 1.5 and λ1 falls steeply beyond it, which is this curve's shape. It has no heave
//! instability (the net flow does not rise with descent rate); Johnson's model
//! ([`super::vrs`]) has one, which the paper's Figure 10 shows. The two serve different users.
//!
//! # Our parameterisation and departures (ours, not in the source)
//! * For fitting, the slope s of the first line (λ = κ(1 − s z)), the peak z_P and the end
//!   z_E are parameters; the second line ends on the windmill branch, λ = κ·λ_wind(z_E), so
//!   z_E ≤ −2. Published: κ = s = 1, z_P = −1.5, z_E = −2.
//! * The published curve has three corners (hover, peak, end), and the windmill branch it
//!   meets has a vertical tangent at z = −2. Trim and linearization need a C¹ law, so each
//!   corner is replaced over ±0.05 v_h by the cubic Hermite of the value and slope of its two
//!   sides: at hover the climb side is momentum theory (λ(0) = κ, slope −κ/2), and beyond
//!   z_E − 0.05 the curve is the engine's baseline ([`super::inflow`]: momentum theory with
//!   Johnson's C¹ bridge, 0.914 at z = −2 instead of the windmill solution's 1). A fillet
//!   departs from its corner by |s₁ − s₂|·h/4 (s₁, s₂ the slopes either side, h = 0.05):
//!   most at the peak, 0.05 v_h below 2.5 for the published constants.
//! * Young's curve is for axial flow. With edgewise speed x its increment over the baseline
//!   fades out, λ(x, z) = κ·base(x, z) + g(x)·(λ(0, z) − κ·base(0, z)), with
//!   g = (1 − (x/x_M)²)² (C¹, zero beyond x_M) and x_M = 0.95 v_h, the edgewise speed
//!   beyond which Johnson's model has no VRS. Not validated: there are no edgewise VRS data
//!   in `../shared/data`.

use serde::{Deserialize, Serialize};

use super::inflow;
use super::vrs::{base, base_slope, hermite};
use crate::problems::Problems;

/// Half-width (over v_h) of the C¹ fillets at the curve's corners.
const FILLET: f64 = 0.05;

/// Parameters of Young's VRS curve (defaults: the published values).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct YoungVrs {
    /// Induced-loss factor κ (scales the whole curve).
    pub kappa: f64,
    /// Slope s of the first line, λ = κ(1 − s z) (published: 1, constant net flow).
    pub slope: f64,
    /// z_P: climb-positive V/v_h of the peak (published: −1.5).
    pub vz_peak: f64,
    /// z_E: where the second line meets the windmill branch (≤ −2; published: −2).
    pub vz_end: f64,
    /// Edgewise speed x_M (over v_h) beyond which the curve is the baseline.
    pub vx_m: f64,
}

impl Default for YoungVrs {
    fn default() -> Self {
        Self { kappa: 1.0, slope: 1.0, vz_peak: -1.5, vz_end: -2.0, vx_m: 0.95 }
    }
}

impl YoungVrs {
    /// Records the out-of-range parameters under `key` in `p`.
    pub fn validate(&self, key: &str, p: &mut Problems) {
        let mut finite = true;
        for (k, v) in
            [("kappa", self.kappa), ("slope", self.slope), ("vz_peak", self.vz_peak), ("vz_end", self.vz_end), ("vx_m", self.vx_m)]
        {
            finite &= p.finite(&format!("{key}.{k}"), v);
        }
        p.positive(&format!("{key}.kappa"), self.kappa);
        p.positive(&format!("{key}.slope"), self.slope);
        p.positive(&format!("{key}.vx_m"), self.vx_m);
        if finite
            && !(self.vz_peak <= -4.0 * FILLET && self.vz_end <= -2.0 && self.vz_end >= -10.0 && self.vz_peak - self.vz_end >= 4.0 * FILLET)
        {
            p.push(
                key,
                format!("needs −0.2 ≥ vz_peak ≥ vz_end + 0.2 and −2 ≥ vz_end ≥ −10 (the windmill branch starts at −2), got vz_peak {}, vz_end {}", self.vz_peak, self.vz_end),
            );
        }
    }

    /// The published piecewise-linear curve in axial flow (no fillets), for z_E ≤ z ≤ 0.
    pub fn published_form(&self, z: f64) -> f64 {
        if z >= self.vz_peak {
            self.kappa * (1.0 - self.slope * z)
        } else {
            self.peak() + self.fall_slope() * (z - self.vz_peak)
        }
    }

    fn peak(&self) -> f64 {
        self.kappa * (1.0 - self.slope * self.vz_peak)
    }

    /// Slope dλ/dz of the second line (positive: λ falls as the descent gets faster).
    fn fall_slope(&self) -> f64 {
        let end = self.kappa * inflow::momentum_windmill(1.0, -self.vz_end);
        (self.peak() - end) / (self.vz_peak - self.vz_end)
    }

    /// λ in axial flow with the C¹ fillets.
    pub fn axial(&self, z: f64) -> f64 {
        let (k, h) = (self.kappa, FILLET);
        let (zp, ze) = (self.vz_peak, self.vz_end);
        if z >= 0.0 || z <= ze - h {
            return k * base(0.0, z);
        }
        let first = |z: f64| k * (1.0 - self.slope * z);
        let s1 = -k * self.slope;
        let s2 = self.fall_slope();
        let second = |z: f64| self.peak() + s2 * (z - zp);
        if z >= -h {
            hermite(z, -h, first(-h), s1, 0.0, k, -0.5 * k)
        } else if z >= zp + h {
            first(z)
        } else if z >= zp - h {
            hermite(z, zp - h, second(zp - h), s2, zp + h, first(zp + h), s1)
        } else if z >= ze + h {
            second(z)
        } else {
            hermite(z, ze - h, k * base(0.0, ze - h), k * base_slope(0.0, ze - h), ze + h, second(ze + h), s2)
        }
    }

    /// λ = v/v_h at edgewise x and climb-positive z (both over v_h).
    pub fn normalized(&self, x: f64, z: f64) -> f64 {
        let x = x.abs();
        let k = self.kappa;
        if z >= 0.0 || z <= self.vz_end - FILLET || x >= self.vx_m {
            return k * base(x, z);
        }
        if x == 0.0 {
            return self.axial(z); // g = 1: the baseline terms cancel
        }
        let r2 = (x / self.vx_m).powi(2);
        let g = (1.0 - r2) * (1.0 - r2);
        k * base(x, z) + g * (self.axial(z) - k * base(0.0, z))
    }

    /// Induced velocity (m/s, along rotor +z) for a signed thrust, with `vz` positive
    /// downwards in rotor axes (descent), as [`inflow::induced_velocity_for_thrust`].
    pub fn induced_velocity_for_thrust(&self, thrust_n: f64, rho: f64, area: f64, vx: f64, vz: f64) -> f64 {
        super::vrs::scaled_by_hover(|x, z| self.normalized(x, z), thrust_n, rho, area, vx, vz)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn published_curve_is_fixed_by_three_conditions() {
        let m = YoungVrs::default();
        // Hover value, the two lines meeting at the peak, and the windmill solution at the end.
        assert_eq!(m.published_form(0.0), 1.0);
        assert!((m.published_form(-1.5) - 2.5).abs() < 1e-12);
        assert!((m.published_form(-1.5 - 1e-9) - 2.5).abs() < 1e-8);
        assert!((m.published_form(-2.0) - inflow::momentum_windmill(1.0, 2.0)).abs() < 1e-12);
        // ... which give Young's constants: λ = 1 − z and λ = 7 + 3z.
        for z in [-0.3, -1.0, -1.4] {
            assert!((m.published_form(z) - (1.0 - z)).abs() < 1e-12);
        }
        for z in [-1.6, -1.8, -1.95] {
            assert!((m.published_form(z) - (7.0 + 3.0 * z)).abs() < 1e-12, "{z}");
        }
    }

    #[test]
    fn engine_curve_is_the_published_one_away_from_the_fillets() {
        let m = YoungVrs::default();
        for i in 0..=200 {
            let z = -2.0 * i as f64 / 200.0;
            let d = m.axial(z) - m.published_form(z);
            let near_corner = [0.0, -1.5, -2.0].iter().any(|c: &f64| (z - c).abs() < FILLET + 1e-9);
            if near_corner {
                // |s₁ − s₂|·h/4 at most at the peak: |−1 − 3|·0.05/4; less at hover. The end
                // joins the baseline (0.914 at −2, not 1), so it departs by more there.
                assert!(d.abs() <= 0.05 + 1e-9 || (z + 2.0).abs() < FILLET + 1e-9, "z={z}: {d}");
            } else {
                assert!(d.abs() < 1e-12, "z={z}: {d}");
            }
        }
        // Climb, hover and fast descent are the baseline.
        for z in [0.5, 0.0, -2.06, -3.0] {
            assert_eq!(m.normalized(0.0, z), base(0.0, z));
        }
        // No VRS at or beyond x_M.
        assert_eq!(m.normalized(0.95, -1.5), base(0.95, -1.5));
    }

    #[test]
    fn c1_in_descent_rate_and_edgewise_speed() {
        let m = YoungVrs::default();
        let slope = |x: f64, z: f64| (m.normalized(x, z + 1e-6) - m.normalized(x, z - 1e-6)) / 2e-6;
        for k in 0..=24 {
            let x = 0.05 * k as f64;
            let mut last = (m.normalized(x, 0.1), slope(x, 0.1));
            for i in 1..=31_000 {
                let z = 0.1 - 3.1 * i as f64 / 31_000.0;
                let now = (m.normalized(x, z), slope(x, z));
                // Step 1e-4: the value moves by at most |slope|·1e-4 (≤ 3.2 here), the slope
                // by at most the curvature times 1e-4 (fillets: ≤ 4/0.1 = 40); a corner would
                // move the slope by at least 0.5 in one step.
                assert!((now.0 - last.0).abs() < 5e-4, "x={x} z={z}: {:?} → {:?}", last, now);
                assert!((now.1 - last.1).abs() < 1e-2, "slope x={x} z={z}: {:?} → {:?}", last, now);
                last = now;
            }
        }
        // In x, across x_M.
        for z in [-0.5, -1.0, -1.5, -1.9] {
            let (a, b) = (m.normalized(0.95 - 1e-7, z), m.normalized(0.95 + 1e-7, z));
            assert!((a - b).abs() < 1e-6, "z={z}: {a} {b}");
        }
    }

    #[test]
    fn increment_is_never_negative_and_fades_with_edgewise_speed() {
        let m = YoungVrs::default();
        for i in 0..=100 {
            let z = -2.1 * i as f64 / 100.0;
            let mut last = f64::INFINITY;
            for k in 0..=10 {
                let x = 0.095 * k as f64;
                let inc = m.normalized(x, z) - base(x, z);
                assert!(inc >= -1e-12 && inc <= last + 1e-12, "z={z} x={x}: {inc} after {last}");
                last = inc;
            }
        }
    }

    #[test]
    fn validation_names_the_field() {
        let check = |m: YoungVrs| {
            let mut p = Problems::default();
            m.validate("rotor.young_vrs", &mut p);
            p.list.iter().map(|q| format!("{}: {}", q.key, q.message)).collect::<Vec<_>>()
        };
        assert!(check(YoungVrs::default()).is_empty());
        let end = check(YoungVrs { vz_end: -1.8, ..YoungVrs::default() });
        assert!(end.len() == 1 && end[0].starts_with("rotor.young_vrs: ") && end[0].contains("vz_end -1.8"), "{end:?}");
        let nan = check(YoungVrs { slope: f64::NAN, ..YoungVrs::default() });
        assert!(nan.iter().any(|e| e.starts_with("rotor.young_vrs.slope")), "{nan:?}");
        assert!(!check(YoungVrs { kappa: 0.0, ..YoungVrs::default() }).is_empty());
        assert!(!check(YoungVrs { vz_peak: -1.9, ..YoungVrs::default() }).is_empty());
    }
}
