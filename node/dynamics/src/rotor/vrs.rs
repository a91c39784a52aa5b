//! Johnson's vortex-ring-state model (paper 5.4: "a better simulation of the VRS"):
//! W. Johnson, "Model for Vortex Ring State Influence on Rotorcraft Flight Dynamics",
//! NASA/TP-2005-213477 (2005), pp. 14 and 23–24. The report itself was not available to us;
//! the constants and the construction below are those cited from it (with page numbers) by
//! the public implementation `iff-gsc/LADAC` (`inducedVelocityVortexRingState.m`, read to
//! check them, no code copied) and listed in `data/README.md`.
//!
//! Normalised by v_h, climb-positive z = V_z/v_h, edgewise x = |V_x|/v_h. On top of the
//! baseline (momentum theory with the C¹ bridge of [`super::inflow`]) the total flow through
//! the disc is changed in descent by an increment Δ(z + v):
//! * points D (z_D = −0.20, Δ = 0, Δ' = 0), N (z_N = −0.45, (z + v) = 0.85), X (z_X = −1.50,
//!   (z + v) = 1.25) and E (z_E = −2.00, Δ = 0); at N and X the total flow has zero slope,
//!   Δ' = −(1 + v_base'), so the flow *rises* from N to X as the descent gets faster: the
//!   heave-unstable branch;
//! * with edgewise speed the region shrinks: z_N(x) = ½(z_N + z_X) + ½(z_N − z_X)(1 − r²)^0.2,
//!   z_X(x) = ½(z_N + z_X) − ½(z_N − z_X)(1 − r²)^1.5, z_E(x) = z_E + z_X(x) − z_X, r = x/x_M,
//!   x_M = 0.95, and the increments at N and X are scaled by (1 − r⁶)^0.5 (the form the report
//!   is cited with; LADAC's code uses (1 − r)^0.5 instead). The increments are taken against
//!   the baseline at the moved points z_N(x), z_X(x); Eyas reads Table 3 with the axial ones
//!   (0.05 and 0.75 times the factor) and LADAC mixes the two: up to 0.25 v_h more at N and X
//!   than Eyas's at x = 0.5…0.9, the same in axial flow;
//! * cubic Hermite pieces D–N and N–X (value and slope at both ends), and X–E with value and
//!   slope at X and Δ = Δ' = 0 at E. The TP's Table 3 (step 3.2.3) has a cubic without
//!   constant term and no slope condition at E instead (so LADAC, and two independent
//!   transcriptions: Eyas `vortex_ring_reference.hpp`, a HELI-04 reference kernel); ours is
//!   C¹ there. With the baseline's own departure (see [`super::inflow`]) our axial curve is
//!   the TP's for z ≥ z_X but lies below it for z_B < z < z_X, by up to 0.66 v_h at
//!   z = −1.87 (λ 1.45 against 2.11; 1.78 against 2.39 at −1.8, 0.91 against 1.24 at −2.0;
//!   a published polynomial fit of the TP's Figure 37 curve follows the TP's to 0.05).
//!   `tests/vrs_castles_gray.rs` compares both with Castles & Gray;
//! * v = κ (v_base + f Δ): κ scales the induced losses, f the strength of the VRS increment
//!   (κ = f = 1 for the TP's Figure 37 curves).
//!
//! λ is C¹ in z. In x it is not continuous at x = x_M: the increment's size goes to zero
//! there but its zero-slope conditions at N and X stay, so it jumps by up to 0.10 v_h
//! (−0.10 at z = −0.7, +0.04 at z = −1.3), as the TP's law does (up to 0.14, Eyas D-049).

use serde::{Deserialize, Serialize};

use super::inflow;
use crate::problems::Problems;

/// Parameters of Johnson's VRS model (defaults: the published values).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct JohnsonVrs {
    /// Induced-loss factor κ.
    pub kappa: f64,
    /// Strength f of the VRS increment (0: baseline only).
    pub f: f64,
    /// z_D: start of the VRS region (climb-positive, over v_h).
    pub vz_d: f64,
    /// z_N and the total flow (z + v) there.
    pub vz_n: f64,
    /// Total flow (z + v) at z_N.
    pub total_n: f64,
    /// z_X and the total flow (z + v) there.
    pub vz_x: f64,
    /// Total flow (z + v) at z_X.
    pub total_x: f64,
    /// z_E: end of the VRS region.
    pub vz_e: f64,
    /// Edgewise speed x_M beyond which there is no VRS increment.
    pub vx_m: f64,
}

impl Default for JohnsonVrs {
    fn default() -> Self {
        Self { kappa: 1.0, f: 1.0, vz_d: -0.20, vz_n: -0.45, total_n: 0.85, vz_x: -1.50, total_x: 1.25, vz_e: -2.00, vx_m: 0.95 }
    }
}

/// Cubic Hermite on [a, b] with values and slopes at both ends.
#[inline]
pub(super) fn hermite(z: f64, a: f64, fa: f64, sa: f64, b: f64, fb: f64, sb: f64) -> f64 {
    let h = b - a;
    let t = (z - a) / h;
    let (t2, t3) = (t * t, t * t * t);
    (2.0 * t3 - 3.0 * t2 + 1.0) * fa + (t3 - 2.0 * t2 + t) * h * sa + (3.0 * t2 - 2.0 * t3) * fb + (t3 - t2) * h * sb
}

/// Baseline λ (momentum theory with the C¹ bridge of [`super::inflow`]) at edgewise x and
/// climb-positive z.
#[inline]
pub(super) fn base(x: f64, z: f64) -> f64 {
    inflow::normalized_induced_velocity(x, -z)
}

/// dλ/dz of [`base`], by a central difference.
#[inline]
pub(super) fn base_slope(x: f64, z: f64) -> f64 {
    let h = 1e-6;
    (base(x, z + h) - base(x, z - h)) / (2.0 * h)
}

impl JohnsonVrs {
    /// Records the out-of-range parameters under `key` in `p`.
    pub fn validate(&self, key: &str, p: &mut Problems) {
        for (k, v) in [
            ("kappa", self.kappa),
            ("f", self.f),
            ("vz_d", self.vz_d),
            ("vz_n", self.vz_n),
            ("total_n", self.total_n),
            ("vz_x", self.vz_x),
            ("total_x", self.total_x),
            ("vz_e", self.vz_e),
            ("vx_m", self.vx_m),
        ] {
            p.finite(&format!("{key}.{k}"), v);
        }
        if !(self.vz_d < 0.0 && self.vz_n < self.vz_d && self.vz_x < self.vz_n && self.vz_e < self.vz_x) {
            p.push(key, format!("needs 0 > vz_d > vz_n > vz_x > vz_e, got {}, {}, {}, {}", self.vz_d, self.vz_n, self.vz_x, self.vz_e));
        }
        p.positive(&format!("{key}.kappa"), self.kappa);
        p.positive(&format!("{key}.vx_m"), self.vx_m);
    }

    /// The VRS increment Δ(z + v) (before f and κ).
    pub fn increment(&self, x: f64, z: f64) -> f64 {
        let x = x.abs();
        if !(z < self.vz_d && x < self.vx_m) {
            return 0.0;
        }
        let r = x / self.vx_m;
        let r2 = r * r;
        let mid = 0.5 * (self.vz_n + self.vz_x);
        let half = 0.5 * (self.vz_n - self.vz_x);
        let zn = mid + half * (1.0 - r2).powf(0.2);
        let zx = mid - half * (1.0 - r2).powf(1.5);
        let ze = self.vz_e + (zx - self.vz_x);
        if z <= ze {
            return 0.0;
        }
        let amp = (1.0 - r2 * r2 * r2).max(0.0).sqrt();
        let at = |zp: f64, total: f64| ((total - (zp + base(x, zp))) * amp, -(1.0 + base_slope(x, zp)));
        let zd = self.vz_d;
        if z >= zn {
            let (dn, sn) = at(zn, self.total_n);
            hermite(z, zn, dn, sn, zd, 0.0, 0.0)
        } else if z >= zx {
            let (dn, sn) = at(zn, self.total_n);
            let (dx, sx) = at(zx, self.total_x);
            hermite(z, zx, dx, sx, zn, dn, sn)
        } else {
            let (dx, sx) = at(zx, self.total_x);
            hermite(z, ze, 0.0, 0.0, zx, dx, sx)
        }
    }

    /// λ = v/v_h at edgewise x ≥ 0 and climb-positive z (both over v_h).
    pub fn normalized(&self, x: f64, z: f64) -> f64 {
        self.kappa * (base(x, z) + self.f * self.increment(x, z))
    }

    /// Induced velocity (m/s, along rotor +z) for a signed thrust, with `vz` positive
    /// downwards in rotor axes (descent), as [`inflow::induced_velocity_for_thrust`].
    pub fn induced_velocity_for_thrust(&self, thrust_n: f64, rho: f64, area: f64, vx: f64, vz: f64) -> f64 {
        scaled_by_hover(|x, z| self.normalized(x, z), thrust_n, rho, area, vx, vz)
    }
}

/// A normalised law λ(x, z) (edgewise x ≥ 0, climb-positive z, both over v_h) in m/s for a
/// signed thrust, `vz` positive downwards in rotor axes. Negative thrust mirrors the axis.
pub(super) fn scaled_by_hover(normalized: impl Fn(f64, f64) -> f64, thrust_n: f64, rho: f64, area: f64, vx: f64, vz: f64) -> f64 {
    let vh = inflow::hover_induced_velocity(thrust_n, rho, area);
    if !(vh > 0.0) {
        return if vh == 0.0 { 0.0 } else { f64::NAN };
    }
    let vz = if thrust_n < 0.0 { -vz } else { vz };
    let v = vh * normalized(vx.abs() / vh, -vz / vh);
    if thrust_n < 0.0 {
        -v
    } else {
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn published_points_are_reproduced_in_axial_descent() {
        let m = JohnsonVrs::default();
        // (z + v) at N and X equal the published totals; zero slope of the total there.
        for (z, total) in [(m.vz_n, m.total_n), (m.vz_x, m.total_x)] {
            assert!((z + m.normalized(0.0, z) - total).abs() < 1e-9, "{z}");
            let h = 1e-5;
            let s = ((z + h + m.normalized(0.0, z + h)) - (z - h + m.normalized(0.0, z - h))) / (2.0 * h);
            assert!(s.abs() < 1e-4, "slope {s} at {z}");
        }
        // Hover, climb and fast descent are the baseline.
        for z in [0.5, 0.0, -0.1, -2.5, -4.0] {
            assert_eq!(m.normalized(0.0, z), inflow::normalized_induced_velocity(0.0, -z));
        }
        // Between N and X the total flow rises with descent rate: the unstable branch.
        let t = |z: f64| z + m.normalized(0.0, z);
        assert!(t(-1.0) > t(-0.6) && t(-1.4) > t(-1.0));
    }

    #[test]
    fn continuous_in_descent_rate_and_edgewise_speed() {
        let m = JohnsonVrs::default();
        for k in 0..=20 {
            let x = 0.05 * k as f64;
            let mut last = m.normalized(x, 0.0);
            for i in 1..=30_000 {
                let z = -3.0 * i as f64 / 30_000.0;
                let v = m.normalized(x, z);
                assert!((v - last).abs() < 2e-3, "x={x} z={z}: {last} → {v}");
                last = v;
            }
        }
    }
}
