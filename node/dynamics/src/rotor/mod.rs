//! Rotor and propeller models (paper section 5.3).
//!
//! A [`Rotor`] is the description (from the aircraft file); [`Rotor::prepare`] turns it into
//! a [`PreparedRotor`] whose [`PreparedRotor::evaluate`] is the hot path: no allocation, no
//! branches on strings, one momentum solve at most.
//!
//! # Rotor axes and signs
//! Rotor axes are element axes (FRD-like): the rotor thrusts along its own −z axis, so an
//! unrotated rotor on a level aircraft lifts. `flow.velocity` is the velocity of the hub
//! relative to the air in rotor axes: `velocity.z > 0` is the rotor moving toward its wake
//! (descent of a lifting rotor), `velocity.z < 0` is the rotor moving along its thrust
//! (climb, or a tractor propeller in forward flight).
//!
//! **Spin.** [`Spin::Ccw`] means counter-clockwise seen from the side the thrust points to,
//! i.e. the rotor angular velocity is ω_r = +Ω t̂ with t̂ = −ẑ the thrust direction;
//! [`Spin::Cw`] means ω_r = −Ω t̂. With the spin sign s = +1 (Ccw) or −1 (Cw):
//! ω_r = −s Ω ẑ, and the angular momentum of the spinning parts is h = −s J Ω ẑ
//! ([`PreparedRotor::angular_momentum`]).
//!
//! **Reaction torque.** The air's torque on the blades opposes their rotation:
//! τ_air = −Q ω̂_r = +s Q ẑ, with Q = [`RotorOutput::torque_nm`] > 0 when the rotor absorbs
//! power. In steady rotation the motor applies +Q ω̂_r to the rotor and, by reaction,
//! −Q ω̂_r to the airframe through its stator; the net moment of the rotor–motor pair on the
//! airframe about the hub is therefore the air torque, **M = +s Q ẑ**: for a Ccw rotor
//! +Q along rotor z (a Ccw-from-above lift rotor yaws an FRD body nose-right). Hub moments
//! and in-plane (H) forces from flapping are not modelled by these models.
//!
//! **Reversed rotation.** `speed_rad_s` is signed in the sense of `spin`; a negative speed
//! means the rotor turns backwards. Thrust and torque laws are extended as odd functions
//! (documented per model), so that `power_w = torque_nm · speed_rad_s` always holds and
//! torque keeps its meaning "positive when it resists rotation in the nominal sense".

pub mod bemt;
pub mod bemt_fit;
pub mod coefficient;
pub mod dynamic_inflow;
pub mod inflow;
pub mod performance;
pub mod performance_fit;
pub mod vrs;
pub mod vrs_young;

use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::loads::{ElementFlow, Wrench};
use crate::problems::Problems;
use crate::wide_n::WideN;

pub use bemt::{BemtInflow, BemtModel, BladeSection};
pub use coefficient::{parse_uiuc_static, parse_uiuc_table, CoefficientModel, CoefficientTable, UiucColumns, UiucParseError};
pub use performance::{PerformanceModel, Pitch};

/// Sense of rotation seen from the side the thrust points to (from above for a lifting rotor,
/// from ahead for a tractor propeller).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Spin {
    /// Counter-clockwise: angular velocity +Ω along the thrust direction (rotor −z).
    Ccw,
    /// Clockwise: angular velocity +Ω along rotor +z.
    Cw,
}

impl Spin {
    /// +1 for [`Spin::Ccw`], −1 for [`Spin::Cw`].
    #[inline]
    pub fn sign(self) -> f64 {
        match self {
            Spin::Ccw => 1.0,
            Spin::Cw => -1.0,
        }
    }
}

/// A rotor or propeller: geometry common to every model, and the model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Rotor {
    /// Tip radius R (m).
    pub radius_m: f64,
    /// Number of blades.
    pub blades: u32,
    /// Sense of rotation, seen from the side the thrust points to.
    pub spin: Spin,
    /// Polar moment of inertia of the spinning parts (blades, hub, motor rotor) about the
    /// shaft (kg·m²). Used for gyroscopic moments only.
    #[serde(default)]
    pub spin_inertia_kg_m2: f64,
    /// Aerodynamic model.
    pub model: RotorModel,
}

/// Rotor aerodynamic models, by increasing physical content.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum RotorModel {
    /// T = k_T Ω², Q = k_Q Ω².
    Coefficients(CoefficientModel),
    /// Propeller table CT(J), CP(J) in the UIUC convention.
    CoefficientTable(CoefficientTable),
    /// The paper's "Rotor Performance Model" (momentum theory and power balance).
    Performance(PerformanceModel),
    /// Blade-element momentum theory with the analytic airfoil (paper 5.3, [`bemt`]).
    Bemt(BemtModel),
}

/// What drives the rotor at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RotorOperating {
    /// Rotor speed Ω (rad/s), in the sense of `spin`; negative = turning backwards.
    /// Ignored by thrust-controlled evaluations (finite `thrust_demand_n`).
    pub speed_rad_s: f64,
    /// Collective pitch (rad) for models that use it (variable-pitch performance model).
    pub collective_rad: f64,
    /// Demanded thrust (N) for thrust-controlled models (paper "thrust control"); NaN when
    /// not used. When finite, models that support it compute the speed (fixed pitch) or the
    /// mean lift coefficient (variable pitch) that delivers it.
    pub thrust_demand_n: f64,
    /// Cyclic pitch θ_1c (rad) of θ = … + θ_1c cos ψ + θ_1s sin ψ, ψ from the rear in the
    /// sense of rotation (models with blades: BEMT).
    pub cyclic_cos_rad: f64,
    /// Cyclic pitch θ_1s (rad).
    pub cyclic_sin_rad: f64,
}

impl RotorOperating {
    /// Speed-controlled operation: Ω given, zero collective, no thrust demand.
    pub fn at_speed(speed_rad_s: f64) -> Self {
        Self { speed_rad_s, collective_rad: 0.0, thrust_demand_n: f64::NAN, cyclic_cos_rad: 0.0, cyclic_sin_rad: 0.0 }
    }

    /// Thrust-controlled operation (paper "thrust control").
    pub fn at_thrust(thrust_demand_n: f64) -> Self {
        Self { speed_rad_s: 0.0, collective_rad: 0.0, thrust_demand_n, cyclic_cos_rad: 0.0, cyclic_sin_rad: 0.0 }
    }
}

/// Loads and operating point of one rotor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RotorOutput {
    /// Force and moment on the airframe, in rotor axes, about the hub: thrust along −z and
    /// the reaction torque +s·Q along z (s = spin sign; see the module doc).
    pub wrench: Wrench,
    /// Thrust along the rotor −z axis (N).
    pub thrust_n: f64,
    /// Aerodynamic shaft torque (N·m): positive when it resists rotation in the nominal
    /// sense, so > 0 when a forward-turning rotor absorbs power.
    pub torque_nm: f64,
    /// Aerodynamic shaft power (W) = torque · speed; > 0 when the rotor absorbs power.
    pub power_w: f64,
    /// Mean induced velocity (m/s), positive along rotor +z (the wake of a positive thrust).
    pub induced_velocity_m_s: f64,
    /// Actual rotor speed (rad/s): the input, or the speed computed by thrust control.
    pub speed_rad_s: f64,
}

impl RotorOutput {
    /// No loads at rest.
    pub const ZERO: RotorOutput =
        RotorOutput { wrench: Wrench::ZERO, thrust_n: 0.0, torque_nm: 0.0, power_w: 0.0, induced_velocity_m_s: 0.0, speed_rad_s: 0.0 };
}

/// Scalar result of a model, before it is turned into a wrench.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct AxialLoads {
    pub thrust_n: f64,
    pub torque_nm: f64,
    pub power_w: f64,
    pub induced_velocity_m_s: f64,
    pub speed_rad_s: f64,
}

/// Geometry the models share, precomputed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Disc {
    /// R (m)
    pub radius_m: f64,
    /// πR² (m²)
    pub area_m2: f64,
}

/// A rotor ready for evaluation: constants folded, tables' slopes computed.
#[derive(Clone, Debug, PartialEq)]
pub struct PreparedRotor {
    disc: Disc,
    spin_sign: f64,
    spin_inertia_kg_m2: f64,
    model: PreparedModel,
}

#[derive(Clone, Debug, PartialEq)]
enum PreparedModel {
    Coefficients(coefficient::PreparedCoefficients),
    Table(coefficient::PreparedTable),
    Performance(performance::PreparedPerformance),
    Bemt(bemt::PreparedBemt),
}

/// Largest rotor radius ever flown, m (Mi-12, 35 m diameter).
pub const LARGEST_BUILT_RADIUS_M: f64 = 17.5;
/// Largest radius accepted, m: past it the models' assumptions (rigid blades, uniform
/// inflow over the disc) mean nothing.
pub const MAX_RADIUS_M: f64 = 100.0;

impl Rotor {
    /// Collects every problem of this description under `key` (e.g. `elements.rotor_1`).
    pub fn validate(&self, key: &str, p: &mut Problems) {
        let rkey = format!("{key}.radius_m");
        p.positive_at_most(&rkey, self.radius_m, MAX_RADIUS_M, "far beyond any rotor built");
        if self.radius_m.is_finite() && self.radius_m > LARGEST_BUILT_RADIUS_M && self.radius_m <= MAX_RADIUS_M {
            p.warn(&rkey, format!("{} m is larger than any rotor built (Mi-12: 17.5 m); a diameter given as the radius?", self.radius_m));
        }
        if self.blades == 0 {
            p.push(format!("{key}.blades"), "must be at least 1");
        }
        p.non_negative(&format!("{key}.spin_inertia_kg_m2"), self.spin_inertia_kg_m2);
        let mkey = format!("{key}.model");
        match &self.model {
            RotorModel::Coefficients(m) => m.validate(&mkey, p),
            RotorModel::CoefficientTable(m) => m.validate(&mkey, p),
            RotorModel::Performance(m) => m.validate(&mkey, self, p),
            RotorModel::Bemt(m) => m.validate(&mkey, self, p),
        }
    }

    /// Folds constants for [`PreparedRotor::evaluate`]. Call on a validated rotor.
    pub fn prepare(&self) -> PreparedRotor {
        let disc = Disc { radius_m: self.radius_m, area_m2: std::f64::consts::PI * self.radius_m * self.radius_m };
        let model = match &self.model {
            RotorModel::Coefficients(m) => PreparedModel::Coefficients(m.prepare()),
            RotorModel::CoefficientTable(m) => PreparedModel::Table(m.prepare(disc)),
            RotorModel::Performance(m) => PreparedModel::Performance(m.prepare(self, disc)),
            RotorModel::Bemt(m) => PreparedModel::Bemt(m.prepare(self, disc)),
        };
        PreparedRotor { disc, spin_sign: self.spin.sign(), spin_inertia_kg_m2: self.spin_inertia_kg_m2, model }
    }
}

/// How much of [`ElementFlow`] a rotor model reads; the engine builds only that part.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum FlowUse {
    /// Air density only (k_T Ω², k_Q Ω²): velocity and rotation left at zero.
    Density,
    /// Air and hub velocity (tables, performance model).
    Velocity,
    /// Also the angular velocity of the rotor frame (BEMT).
    Full,
}

impl PreparedRotor {
    /// What this model reads of the flow (see [`FlowUse`]).
    #[inline]
    pub(crate) fn flow_use(&self) -> FlowUse {
        match &self.model {
            PreparedModel::Coefficients(_) => FlowUse::Density,
            PreparedModel::Table(_) | PreparedModel::Performance(_) => FlowUse::Velocity,
            PreparedModel::Bemt(_) => FlowUse::Full,
        }
    }

    /// True when the wrench is a thrust along −z and a torque along z only (every model
    /// but BEMT, whose in-plane forces and hub moments are general).
    #[inline]
    pub(crate) fn is_axial(&self) -> bool {
        !matches!(self.model, PreparedModel::Bemt(_))
    }
    /// Loads of the rotor in the flow `flow` (rotor axes) at the operating point `op`.
    #[inline(always)]
    pub fn evaluate(&self, flow: &ElementFlow, op: &RotorOperating) -> RotorOutput {
        self.evaluate_for::<true>(flow, op)
    }

    /// [`Self::evaluate`]; with `DIAG` = false outputs only diagnostics read (the induced
    /// velocity of table rotors) may be left at zero: wrench, thrust, torque and speed are
    /// the same bits.
    #[inline(always)]
    pub(crate) fn evaluate_for<const DIAG: bool>(&self, flow: &ElementFlow, op: &RotorOperating) -> RotorOutput {
        let (a, wrench) = match &self.model {
            PreparedModel::Coefficients(m) => self.axial(m.evaluate(&self.disc, flow, op)),
            PreparedModel::Table(m) => self.axial(m.evaluate_with::<DIAG>(&self.disc, flow, op)),
            PreparedModel::Performance(m) => self.axial(m.evaluate(&self.disc, flow, op)),
            PreparedModel::Bemt(m) => m.evaluate(&self.disc, flow, op),
        };
        RotorOutput {
            wrench,
            thrust_n: a.thrust_n,
            torque_nm: a.torque_nm,
            power_w: a.power_w,
            induced_velocity_m_s: a.induced_velocity_m_s,
            speed_rad_s: a.speed_rad_s,
        }
    }

    /// Number of internal states of the model (Pitt–Peters inflow: 3), which the aircraft
    /// places in the simulation state vector after the actuator states.
    pub fn n_states(&self) -> usize {
        match &self.model {
            PreparedModel::Bemt(m) => m.n_states(),
            _ => 0,
        }
    }

    /// Names of the internal states (suffixes of `<rotor>.`).
    pub fn state_names(&self) -> &'static [&'static str] {
        if self.n_states() == 3 {
            &dynamic_inflow::STATE_NAMES
        } else {
            &[]
        }
    }

    /// [`Self::evaluate`] for a model with internal states: with `states` (length
    /// [`Self::n_states`]) the loads at those states and, in `derivative`, their rates;
    /// without, the loads at the steady states (derivative zero). Models without states
    /// ignore both.
    #[inline]
    pub fn evaluate_with_states(
        &self,
        flow: &ElementFlow,
        op: &RotorOperating,
        states: Option<&[f64]>,
        derivative: Option<&mut [f64]>,
    ) -> RotorOutput {
        let (PreparedModel::Bemt(m), Some(x)) = (&self.model, states) else {
            if let Some(d) = derivative {
                d.iter_mut().for_each(|v| *v = 0.0);
            }
            return self.evaluate(flow, op);
        };
        if x.len() < 3 || m.n_states() != 3 {
            return self.evaluate(flow, op);
        }
        let (a, wrench, dv) = m.evaluate_dynamic(&self.disc, flow, op, [x[0], x[1], x[2]]);
        if let Some(d) = derivative {
            d[..3].copy_from_slice(&dv);
        }
        RotorOutput {
            wrench,
            thrust_n: a.thrust_n,
            torque_nm: a.torque_nm,
            power_w: a.power_w,
            induced_velocity_m_s: a.induced_velocity_m_s,
            speed_rad_s: a.speed_rad_s,
        }
    }

    /// Steady values of the internal states at this flow and operating point (zero rates).
    pub fn steady_states(&self, flow: &ElementFlow, op: &RotorOperating, out: &mut [f64]) {
        if let PreparedModel::Bemt(m) = &self.model {
            if m.n_states() == 3 && out.len() >= 3 {
                let (_, f, _) = m.steady_inflow(&self.disc, flow, op);
                out[..3].copy_from_slice(&[f.v0, f.vs, f.vc]);
            }
        }
    }

    /// Thrust along −z and reaction torque +s·Q along z: the wrench of an axial model.
    #[inline]
    fn axial(&self, a: AxialLoads) -> (AxialLoads, Wrench) {
        let w = Wrench { force: DVec3::new(0.0, 0.0, -a.thrust_n), moment: DVec3::new(0.0, 0.0, self.spin_sign * a.torque_nm) };
        (a, w)
    }

    /// The k_T Ω² model, when this rotor uses one (the engine's rotor kernel).
    pub(crate) fn coefficients(&self) -> Option<&coefficient::PreparedCoefficients> {
        match &self.model {
            PreparedModel::Coefficients(m) => Some(m),
            _ => None,
        }
    }

    /// True when `other` has the same disc and aerodynamic model (spin and inertia may
    /// differ): rotors that can be evaluated together.
    pub(crate) fn same_aerodynamics(&self, other: &PreparedRotor) -> bool {
        self.disc == other.disc
            && match (&self.model, &other.model) {
                // Field by field with NaN equal to NaN (the unused tip speed of fixed pitch).
                (PreparedModel::Performance(a), PreparedModel::Performance(b)) => a.same_as(b),
                (a, b) => a == b,
            }
    }

    /// [`performance::PreparedPerformance::speed_driven_lanes`] of 4N speed-driven rotors
    /// with this rotor's aerodynamics: (thrust, torque, speed) per lane, `None` for other
    /// models or when a lane needs the scalar path.
    #[inline]
    pub(crate) fn speed_driven_lanes<const N: usize>(
        &self,
        rho: f64,
        speed_rad_s: WideN<N>,
        vx2: WideN<N>,
        vz: WideN<N>,
    ) -> Option<(WideN<N>, WideN<N>, WideN<N>)> {
        match &self.model {
            PreparedModel::Performance(m) => m.speed_driven_lanes(&self.disc, rho, speed_rad_s, vx2, vz),
            _ => None,
        }
    }

    /// True for the performance model with fixed pitch (the model of
    /// [`Self::speed_driven_lanes`]).
    pub(crate) fn is_fixed_pitch_performance(&self) -> bool {
        matches!(&self.model, PreparedModel::Performance(m) if m.is_fixed_pitch())
    }

    /// The BEMT model, when this rotor uses one (analyses, diagnostics, fits).
    pub fn bemt(&self) -> Option<&bemt::PreparedBemt> {
        match &self.model {
            PreparedModel::Bemt(m) => Some(m),
            _ => None,
        }
    }

    /// BEMT solution details (inflow, speed, collective and, on request, per-element
    /// diagnostics); `None` for other models.
    pub fn bemt_solution(
        &self,
        flow: &ElementFlow,
        op: &RotorOperating,
        elements: Option<&mut Vec<bemt::ElementDiagnostic>>,
    ) -> Option<bemt::BemtSolution> {
        let m = self.bemt()?;
        let (sums, v, speed, collective) = m.solve_uniform(flow, op, &self.disc, elements);
        Some(bemt::BemtSolution { sums, induced_velocity_m_s: v, speed_rad_s: speed, collective_rad: collective })
    }

    /// Angular momentum of the spinning parts in rotor axes (kg·m²/s): h = −s·J·Ω·ẑ, i.e.
    /// along the thrust for a Ccw rotor. The gyroscopic moment on the airframe is −ω × h
    /// (added by the caller, ω the airframe angular velocity).
    #[inline]
    pub fn angular_momentum(&self, speed_rad_s: f64) -> DVec3 {
        DVec3::new(0.0, 0.0, -self.spin_sign * self.spin_inertia_kg_m2 * speed_rad_s)
    }

    /// Rotor radius (m).
    pub fn radius_m(&self) -> f64 {
        self.disc.radius_m
    }

    /// Disc area πR² (m²).
    pub fn disc_area_m2(&self) -> f64 {
        self.disc.area_m2
    }

    /// Spin sign s: +1 Ccw, −1 Cw.
    pub fn spin_sign(&self) -> f64 {
        self.spin_sign
    }
}

#[cfg(test)]
mod tests;
