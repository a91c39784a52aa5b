//! The paper's "Rotor Performance Model" (section 5.3): a rotor disc with global
//! coefficients, thrust from a mean lift coefficient and power from the energy balance
//! (profile power + induced power + climb power).
//!
//! # Thrust, and the tip-loss factor B
//! Blade-element lift, per blade, with the local speed Ωr and a mean lift coefficient C_zm
//! acting over the effective part of the blade 0 ≤ r ≤ BR (the outer (1 − B)R carries no
//! lift, the usual tip-loss idealisation):
//!
//! T = b ∫₀^{BR} ½ρ(Ωr)² c C_zm dr = (ρ/6) b c R B³ V_tip² C_zm = (ρ/6) σ S B³ V_tip² C_zm,
//!
//! with σ = bc/(πR) and S = πR², so σS = bcR. The paper prints T = (ρ/6) σ S V_tip² C_zm
//! without B³, but its two inverse formulas, V_tip = √(6T/(ρB³σSC_zm)) and
//! C_zm = 6T/(ρB³σSV_tip²), carry B³. We use the integrated form above, which makes the three
//! consistent (the paper's thrust formula is the case B = 1) and makes thrust control an
//! exact inverse of speed control.
//!
//! # Power (paper eq. 1)
//! P = (1 + 4.65μ²)(ρ/8) b c R V_tip³ C_xp + T(κ v_im − V_z)
//!
//! μ = V_x/V_tip (edgewise speed over tip speed; the profile term is evaluated as
//! (ρ/8) b c R C_xp |V_tip| (V_tip² + 4.65 V_x²), the same for V_tip ≠ 0 and finite at
//! V_tip = 0). v_im is the momentum induced velocity of [`super::inflow`] (Glauert, with
//! Johnson's vortex-ring bridge) for the full disc S, and V_z is the axial speed positive
//! downwards in rotor axes (descent), so climb (V_z < 0) adds T·V_c. In hover this is
//! P = κ T^{3/2}/√(2ρS) + P_profile. Q = P/Ω.
//!
//! # Operation
//! * Speed given (`thrust_demand_n` NaN): V_tip = ΩR. Fixed pitch: C_zm is the design value.
//!   Variable pitch: C_zm = C_zm,design + (dC_zm/dθ)·collective, clamped to ±C_zm,max
//!   (collective measured from the design setting; with the default slope 0 the collective
//!   is ignored).
//! * Thrust control (`thrust_demand_n` finite; paper "thrust control"). Fixed pitch:
//!   V_tip = √(6T/(ρB³σSC_zm)) at the design C_zm. Variable pitch: C_zm = 6T/(ρB³σSV_tip²)
//!   at the nominal tip speed `tip_speed_m_s`; when |C_zm| > C_zm,max, C_zm = ±C_zm,max and
//!   V_tip is recomputed from the first formula (the rotor speeds up). The resulting Ω is
//!   reported in [`super::RotorOutput::speed_rad_s`].
//!
//! Reversed rotation and negative thrust are odd extensions: T ∝ V_tip|V_tip|, and a negative
//! demand on a fixed-pitch rotor reverses it (a variable-pitch one reverses C_zm).
//! Edgewise flow enters only through μ in the profile power and through the induced
//! velocity; there is no H-force or hub moment.

use serde::{Deserialize, Serialize};

use super::common::{AxialLoads, Disc, RotorOperating};
use super::inflow;
use crate::loads::ElementFlow;
use crate::problems::Problems;
use crate::wide_n::WideN;

/// Blade pitch mechanism.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Pitch {
    /// Fixed pitch: thrust is controlled by speed; C_zm is a constant of the rotor.
    Fixed,
    /// Variable pitch: thrust is controlled by C_zm at a nominal tip speed.
    Variable,
}

/// Parameters of the paper's Rotor Performance Model (radius and blade count come from the
/// [`Rotor`](super::Rotor)).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PerformanceModel {
    /// Mean blade chord c (m).
    pub chord_m: f64,
    /// Design mean lift coefficient C_zm (dimensionless). For fixed pitch, the constant
    /// C_zm of the rotor; for variable pitch, the value at zero collective.
    pub czm: f64,
    /// Maximum mean lift coefficient C_zm,max (dimensionless, > 0): the variable-pitch
    /// clamp.
    pub czm_max: f64,
    /// Mean blade profile drag coefficient C_xp (dimensionless).
    pub cxp: f64,
    /// Induced power factor κ (dimensionless, ≥ 1 for a real rotor, typically 1.1 to 1.2).
    pub kappa: f64,
    /// Tip-loss factor B: fraction of the radius that produces lift (dimensionless,
    /// 0 < B ≤ 1, typically 0.97).
    pub tip_loss: f64,
    /// Blade pitch mechanism: `"fixed"` or `"variable"`.
    pub pitch: Pitch,
    /// Nominal tip speed ΩR for thrust control of a variable-pitch rotor (m/s). Required
    /// for `pitch = "variable"`, unused for fixed pitch.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tip_speed_m_s: Option<f64>,
    /// dC_zm/dθ: change of the mean lift coefficient per radian of collective from the
    /// design setting, for a speed-driven variable-pitch rotor (1/rad). 0 (default):
    /// collective ignored.
    #[serde(default)]
    pub czm_per_collective_rad: f64,
}

impl PerformanceModel {
    /// Collects every problem of this model under `key`; the solidity check needs the
    /// rotor's `blades` and `radius_m`.
    pub fn validate(&self, key: &str, blades: u32, radius_m: f64, p: &mut Problems) {
        p.positive(&format!("{key}.chord_m"), self.chord_m);
        let czm_ok = p.finite(&format!("{key}.czm"), self.czm);
        p.positive(&format!("{key}.czm_max"), self.czm_max);
        p.non_negative(&format!("{key}.cxp"), self.cxp);
        p.within(&format!("{key}.kappa"), self.kappa, 0.5, 5.0);
        if p.finite(&format!("{key}.tip_loss"), self.tip_loss) && !(self.tip_loss > 0.0 && self.tip_loss <= 1.0) {
            p.push(format!("{key}.tip_loss"), format!("must be within (0, 1], got {}", self.tip_loss));
        }
        p.finite(&format!("{key}.czm_per_collective_rad"), self.czm_per_collective_rad);
        if czm_ok && self.czm_max.is_finite() && self.czm.abs() > self.czm_max {
            p.push(format!("{key}.czm"), format!("|czm| = {} exceeds czm_max = {}", self.czm.abs(), self.czm_max));
        }
        match self.pitch {
            Pitch::Fixed => {
                if czm_ok && self.czm <= 0.0 {
                    p.push(format!("{key}.czm"), format!("must be > 0 for a fixed-pitch rotor, got {}", self.czm));
                }
            }
            Pitch::Variable => match self.tip_speed_m_s {
                Some(v) => p.positive(&format!("{key}.tip_speed_m_s"), v),
                None => p.push(format!("{key}.tip_speed_m_s"), "is required for a variable-pitch rotor (nominal tip speed, m/s)"),
            },
        }
        if radius_m > 0.0 && self.chord_m > 0.0 {
            let solidity = f64::from(blades) * self.chord_m / (std::f64::consts::PI * radius_m);
            if solidity >= 1.0 {
                p.push(format!("{key}.chord_m"), format!("gives a solidity bc/(πR) = {solidity:.3} ≥ 1"));
            }
        }
    }

    pub(crate) fn prepare(&self, blades: u32, disc: Disc) -> PreparedPerformance {
        let bcr = f64::from(blades) * self.chord_m * disc.radius_m;
        let k_thrust = bcr * self.tip_loss.powi(3) / 6.0;
        PreparedPerformance {
            k_thrust,
            k_profile: bcr * self.cxp / 8.0,
            czm: self.czm,
            czm_max: self.czm_max,
            kappa: self.kappa,
            pitch: self.pitch,
            tip_speed_m_s: self.tip_speed_m_s.unwrap_or(f64::NAN),
            czm_per_collective_rad: self.czm_per_collective_rad,
            inv_radius: 1.0 / disc.radius_m,
            vh_per_tip_speed: (k_thrust * self.czm.abs() / (2.0 * disc.area_m2)).sqrt(),
            tip_speed_per_vh: 1.0 / (k_thrust * self.czm.abs() / (2.0 * disc.area_m2)).sqrt(),
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub(crate) struct PreparedPerformance {
    /// b c R B³ / 6 (m²): T = ρ k_thrust V_tip|V_tip| C_zm.
    k_thrust: f64,
    /// b c R C_xp / 8 (m²): P_profile = ρ k_profile |V_tip| (V_tip² + 4.65 V_x²).
    k_profile: f64,
    czm: f64,
    czm_max: f64,
    kappa: f64,
    pitch: Pitch,
    tip_speed_m_s: f64,
    czm_per_collective_rad: f64,
    inv_radius: f64,
    /// √(k_thrust |C_zm| / (2S)) at the design C_zm (m/s per m/s): the hover induced
    /// velocity per tip speed, v_h = √(|T|/(2ρS)) = |V_tip| √(k_thrust |C_zm| / (2S))
    /// (ρ cancels), so v_h needs no division by the thrust.
    vh_per_tip_speed: f64,
    /// 1 / `vh_per_tip_speed`.
    tip_speed_per_vh: f64,
}

impl PreparedPerformance {
    /// V_tip that gives thrust `t` at lift coefficient `czm`: signed √(T/(ρ k C_zm)).
    #[inline]
    fn tip_speed_for(&self, rho: f64, t: f64, czm: f64) -> f64 {
        let r = t / (rho * self.k_thrust * czm);
        if r == 0.0 {
            0.0
        } else {
            r.signum() * r.abs().sqrt()
        }
    }

    #[inline]
    pub(crate) fn evaluate(&self, disc: &Disc, flow: &ElementFlow, op: &RotorOperating) -> AxialLoads {
        let rho = flow.air.density;
        let vz = flow.velocity.z;
        // Edgewise speed squared: the hot path needs no square root.
        let vx2 = flow.velocity.x * flow.velocity.x + flow.velocity.y * flow.velocity.y;
        let (vtip, czm) = if op.thrust_demand_n.is_finite() {
            let t = op.thrust_demand_n;
            match self.pitch {
                Pitch::Fixed => (self.tip_speed_for(rho, t, self.czm), self.czm),
                Pitch::Variable => {
                    let v = self.tip_speed_m_s;
                    let c = t / (rho * self.k_thrust * v * v);
                    if c.abs() <= self.czm_max {
                        (v, c)
                    } else {
                        let c = self.czm_max.copysign(t);
                        (self.tip_speed_for(rho, t, c), c)
                    }
                }
            }
        } else {
            let vtip = op.speed_rad_s * disc.radius_m;
            let czm = match self.pitch {
                Pitch::Fixed => self.czm,
                Pitch::Variable => (self.czm + self.czm_per_collective_rad * op.collective_rad).clamp(-self.czm_max, self.czm_max),
            };
            (vtip, czm)
        };
        let thrust = rho * self.k_thrust * vtip * vtip.abs() * czm;
        // v_h and 1/v_h from |V_tip| and one reciprocal 1/V_tip, which also gives 1/Ω: one
        // division instead of three and a square root (the speed-driven lanes do the same).
        let (vh_per_tip, tip_per_vh) = if self.pitch == Pitch::Fixed {
            (self.vh_per_tip_speed, self.tip_speed_per_vh)
        } else {
            let k = (self.k_thrust * czm.abs() / (2.0 * disc.area_m2)).sqrt();
            (k, 1.0 / k)
        };
        let inv_vtip = 1.0 / vtip;
        let sign = 1.0_f64.copysign(vtip) * 1.0_f64.copysign(czm);
        let vi = inflow::induced_velocity_from_hover(vtip.abs() * vh_per_tip, inv_vtip.abs() * tip_per_vh, sign, vx2, vz)
            .unwrap_or_else(|| inflow::induced_velocity_for_thrust(thrust, rho, disc.area_m2, vx2.sqrt(), vz));
        let profile = rho * self.k_profile * vtip.abs() * (vtip * vtip + 4.65 * vx2);
        let power = profile + thrust * (self.kappa * vi - vz);
        let omega = vtip * self.inv_radius;
        let inv_omega = if vtip != 0.0 { disc.radius_m * inv_vtip } else { 0.0 };
        AxialLoads {
            thrust_n: thrust,
            torque_nm: power * inv_omega,
            power_w: if omega != 0.0 { power } else { 0.0 },
            induced_velocity_m_s: vi,
            speed_rad_s: omega,
        }
    }

    /// Equality of every constant, bit for bit (so NaN, the tip speed of fixed pitch,
    /// equals NaN).
    pub(crate) fn same_as(&self, other: &PreparedPerformance) -> bool {
        let bits = |p: &PreparedPerformance| {
            [
                p.k_thrust,
                p.k_profile,
                p.czm,
                p.czm_max,
                p.kappa,
                p.tip_speed_m_s,
                p.czm_per_collective_rad,
                p.inv_radius,
                p.vh_per_tip_speed,
                p.tip_speed_per_vh,
            ]
            .map(f64::to_bits)
        };
        self.pitch == other.pitch && bits(self) == bits(other)
    }

    pub(crate) fn is_fixed_pitch(&self) -> bool {
        self.pitch == Pitch::Fixed
    }

    /// [`Self::evaluate`] of 4N speed-driven rotors of this fixed-pitch model at one
    /// density (no thrust demand): (thrust, torque, speed) per lane, or `None` where the
    /// scalar path must run (variable pitch, or a lane off the inflow hot path). Lane for
    /// lane the scalar operations in the same order, so the same bits.
    #[inline]
    pub(crate) fn speed_driven_lanes<const N: usize>(
        &self,
        disc: &Disc,
        rho: f64,
        speed_rad_s: WideN<N>,
        vx2: WideN<N>,
        vz: WideN<N>,
    ) -> Option<(WideN<N>, WideN<N>, WideN<N>)> {
        if self.pitch != Pitch::Fixed {
            return None;
        }
        let sp = WideN::<N>::splat;
        let vtip = speed_rad_s * sp(disc.radius_m);
        let thrust = sp(rho * self.k_thrust) * vtip * vtip.abs() * sp(self.czm);
        let inv_vtip = sp(1.0) / vtip;
        // 1.copysign(V_tip) · 1.copysign(C_zm) with C_zm > 0 (fixed pitch); V_tip = ±0 gives
        // v_h = 0 and the scalar path.
        let sign = vtip.simd_lt(WideN::ZERO).select(sp(-1.0), sp(1.0));
        let v_h = vtip.abs() * sp(self.vh_per_tip_speed);
        let inv_vh = inv_vtip.abs() * sp(self.tip_speed_per_vh);
        let vi = inflow::induced_velocity_from_hover_lanes(v_h, inv_vh, sign, vx2, vz)?;
        let profile = sp(rho * self.k_profile) * vtip.abs() * (vtip * vtip + sp(4.65) * vx2);
        let power = profile + thrust * (sp(self.kappa) * vi - vz);
        let omega = vtip * sp(self.inv_radius);
        let inv_omega = vtip.simd_ne(WideN::ZERO).select(sp(disc.radius_m) * inv_vtip, WideN::ZERO);
        Some((thrust, power * inv_omega, omega))
    }
}
