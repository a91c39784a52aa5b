//! Linear flap model (flap, aileron, elevator, rudder), paper section 5.2.
//!
//! Incremental coefficients at deflection δ (rad, **positive = trailing edge down**, i.e.
//! towards +z of the element axes): ΔCL = dCL/dδ·δ, ΔCD = dCD/dδ·|δ| (even in δ, and never
//! negative: a deflection in either direction adds drag), ΔCM = dCM/dδ·δ. They act in the
//! same axes and directions as [`super::wing`] (lift ⊥ x-z velocity, drag along it, moment
//! about y, q = ½ρ(u² + w²)), about the element origin: place it at the parent wing's
//! reference point so that the increments refer to the same point as the wing's polar.
//!
//! The derivatives hold for attached flow only. When the local flow separates or reverses,
//! the increments are faded out with a C¹ smoothstep window in |α|:
//! f = 1 for |α| ≤ `fade_start_deg`, f = 0 for |α| ≥ `fade_end_deg`, and
//! f = 1 − (3s² − 2s³), s = (|α| − start)/(end − start), in between (engineering
//! assumption: a flap behind a separated or reversed flow has little authority).
//! Deflections are not limited here (limits belong to the actuators).

use serde::{Deserialize, Serialize};

use super::interp::atan2;
use super::wing::planar_loads;
use crate::loads::{ElementFlow, Wrench};
use crate::problems::Problems;

fn default_fade_start() -> f64 {
    20.0
}

fn default_fade_end() -> f64 {
    40.0
}

/// Linear control-surface derivatives, as written in an aircraft description.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ControlSurface {
    /// Reference area of the coefficients (m²), usually the wing panel's area.
    pub reference_area_m2: f64,
    /// Reference chord for the moment (m), usually the wing panel's chord.
    pub chord_m: f64,
    /// dCL/dδ (1/rad), ≥ 0 with trailing-edge-down positive.
    pub dcl_per_rad: f64,
    /// dCD/d|δ| (1/rad), ≥ 0.
    pub dcd_per_rad: f64,
    /// dCM/dδ (1/rad), usually < 0 (trailing edge down pitches nose down).
    pub dcm_per_rad: f64,
    /// |α| where the fade-out of the increments begins (deg).
    #[serde(default = "default_fade_start")]
    pub fade_start_deg: f64,
    /// |α| beyond which the increments are zero (deg).
    #[serde(default = "default_fade_end")]
    pub fade_end_deg: f64,
}

impl ControlSurface {
    /// Incremental wrench in element axes about the element origin at `deflection_rad`.
    /// Zero at zero airspeed or zero deflection; no allocation.
    /// α and its sine and cosine as in [`super::wing::PreparedWing::loads`].
    #[inline]
    pub fn loads(&self, flow: &ElementFlow, deflection_rad: f64) -> Wrench {
        let v = flow.velocity;
        let v2 = v.x * v.x + v.z * v.z;
        let q = 0.5 * flow.air.density * v2;
        if q == 0.0 {
            return Wrench::ZERO;
        }
        let alpha = atan2(v.z, v.x);
        let f = self.attached_flow_factor(alpha);
        let d = deflection_rad;
        planar_loads(
            flow.air.density,
            self.reference_area_m2,
            self.chord_m,
            v.x,
            v.z,
            v2,
            alpha,
            f * self.dcl_per_rad * d,
            f * self.dcd_per_rad * d.abs(),
            f * self.dcm_per_rad * d,
        )
    }

    /// Fade factor in [0, 1] of the increments at angle of attack `alpha_rad` (C¹ in α).
    #[inline]
    pub fn attached_flow_factor(&self, alpha_rad: f64) -> f64 {
        let (lo, hi) = (self.fade_start_deg.to_radians(), self.fade_end_deg.to_radians());
        let a = alpha_rad.abs();
        if a <= lo {
            return 1.0;
        }
        if a >= hi {
            return 0.0;
        }
        let s = (a - lo) / (hi - lo);
        1.0 - s * s * (3.0 - 2.0 * s)
    }

    /// Checks the model, naming each bad field under `key` (e.g. `elements.aileron_left`).
    pub fn validate(&self, key: &str, p: &mut Problems) {
        p.positive(&format!("{key}.reference_area_m2"), self.reference_area_m2);
        p.positive(&format!("{key}.chord_m"), self.chord_m);
        let k = format!("{key}.dcl_per_rad");
        if p.finite(&k, self.dcl_per_rad) && self.dcl_per_rad < 0.0 {
            p.push(k, format!("must be ≥ 0 (positive deflection is trailing edge down, which adds lift), got {}", self.dcl_per_rad));
        }
        p.non_negative(&format!("{key}.dcd_per_rad"), self.dcd_per_rad);
        p.finite(&format!("{key}.dcm_per_rad"), self.dcm_per_rad);
        p.within(&format!("{key}.fade_start_deg"), self.fade_start_deg, 0.0, 180.0);
        p.within(&format!("{key}.fade_end_deg"), self.fade_end_deg, 0.0, 180.0);
        if self.fade_end_deg <= self.fade_start_deg {
            p.push(format!("{key}.fade_end_deg"), format!("must be greater than fade_start_deg ({})", self.fade_start_deg));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::atmosphere::AirState;
    use glam::DVec3;

    fn flow(v: DVec3) -> ElementFlow {
        ElementFlow { velocity: v, angular_velocity: DVec3::ZERO, air: AirState::sea_level() }
    }

    fn flap() -> ControlSurface {
        ControlSurface {
            reference_area_m2: 0.5,
            chord_m: 0.25,
            dcl_per_rad: 2.0,
            dcd_per_rad: 0.1,
            dcm_per_rad: -0.5,
            fade_start_deg: 20.0,
            fade_end_deg: 40.0,
        }
    }

    #[test]
    fn positive_deflection_adds_lift_and_drag_either_way() {
        let f = flow(DVec3::new(20.0, 0.0, 0.0));
        let qs = f.dynamic_pressure() * 0.5;
        let d = 10_f64.to_radians();
        let up = flap().loads(&f, d);
        // Level flow: ΔL = qS·dCL·δ up (−z), ΔD = qS·dCD·|δ| back; closed form, 1e-12 rel.
        assert!((up.force.z + qs * 2.0 * d).abs() < 1e-12 * qs, "{:?}", up.force);
        assert!((up.force.x + qs * 0.1 * d).abs() < 1e-12 * qs);
        assert!((up.moment.y - qs * 0.25 * -0.5 * d).abs() < 1e-12 * qs);
        let down = flap().loads(&f, -d);
        assert!(down.force.z > 0.0);
        assert_eq!(down.force.x, up.force.x, "drag is even in δ");
        for a_deg in [-170.0_f64, -30.0, 0.0, 15.0, 35.0, 90.0] {
            let a = a_deg.to_radians();
            let v = 20.0 * DVec3::new(a.cos(), 0.0, a.sin());
            for defl in [-0.3, 0.3] {
                let drag = -flap().loads(&flow(v), defl).force.dot(v.normalize());
                assert!(drag >= 0.0, "α {a_deg}, δ {defl}: drag {drag}");
            }
        }
        assert_eq!(flap().loads(&f, 0.0).force.length(), 0.0);
        assert_eq!(flap().loads(&flow(DVec3::ZERO), d), Wrench::ZERO);
    }

    #[test]
    fn increments_fade_smoothly_in_separated_and_reversed_flow() {
        let c = flap();
        assert_eq!(c.attached_flow_factor(0.3), 1.0);
        assert_eq!(c.attached_flow_factor(45_f64.to_radians()), 0.0);
        assert_eq!(c.attached_flow_factor(std::f64::consts::PI), 0.0);
        assert!((c.attached_flow_factor(30_f64.to_radians()) - 0.5).abs() < 1e-12);
        // C¹: the one-sided slopes at the window ends vanish. Finite difference with
        // h = 1e-6 rad: the smoothstep's difference quotient there is 3h/Δ² ≈ 2.5e-5
        // (Δ = 20° window); a merely continuous (linear) ramp would give 1/Δ ≈ 2.9.
        let h = 1e-6;
        for edge in [20.0_f64, 40.0] {
            let e = edge.to_radians();
            let slope_in = (c.attached_flow_factor(e) - c.attached_flow_factor(e - h)) / h;
            let slope_out = (c.attached_flow_factor(e + h) - c.attached_flow_factor(e)) / h;
            assert!(slope_in.abs() < 1e-4 && slope_out.abs() < 1e-4, "{edge}: {slope_in} {slope_out}");
        }
        let reversed = c.loads(&flow(DVec3::new(-20.0, 0.0, 1.0)), 0.3);
        assert_eq!(reversed.force.length(), 0.0);
    }

    #[test]
    fn validation_names_bad_fields() {
        let mut c = flap();
        c.dcl_per_rad = -1.0;
        c.dcd_per_rad = -0.1;
        c.fade_end_deg = 10.0;
        let mut p = Problems::default();
        c.validate("elements.flap", &mut p);
        let keys: Vec<&str> = p.list.iter().map(|x| x.key.as_str()).collect();
        assert_eq!(keys, ["elements.flap.dcl_per_rad", "elements.flap.dcd_per_rad", "elements.flap.fade_end_deg"]);
        let mut p = Problems::default();
        flap().validate("f", &mut p);
        assert!(p.is_empty());
    }
}
