//! Blade-element momentum theory rotor (paper 5.3 "Rotor BEMT model", 5.4 "uniform rotor
//! inflow models") with the analytic full-range airfoil of [`crate::aero::airfoil`].
//!
//! # Discretisation
//! The blade is described by sections (r/R, c/R, twist); it is cut into `radial_elements`
//! equal-width segments between the hub and the tip, each evaluated at its middle with
//! chord and twist interpolated linearly between the two neighbouring sections, and swept
//! over `azimuthal_elements` equally spaced azimuths ψ_j = 2πj/N. Each element stands for
//! b/N of the b blades (the loads are averages over one revolution).
//!
//! # Kinematics (rotor axes, see the module doc of [`super`])
//! ψ is measured from the rear (−x) in the sense of rotation; with the spin sign s the
//! blade points along e_r = (−cos ψ, s sin ψ, 0) and moves along e_t = (sin ψ, s cos ψ, 0),
//! so ψ = 90° is the advancing side. At radius r the element moves relative to the air
//! with V_hub + Ω r e_t + ω × r e_r − v ẑ (v: induced velocity, along +z). Its tangential
//! and perpendicular airspeeds are
//! U_T = V_x sin ψ + s V_y cos ψ + Ω r − s ω_z r,
//! U_P = v − V_z − r (s ω_x sin ψ + ω_y cos ψ),
//! with any sign (reversed flow, descent, windmilling). The blade pitch is
//! θ = twist(r) + θ₀ + θ_1c cos ψ + θ_1s sin ψ (collective and cyclic effectors), the
//! angle of attack α = θ − atan2(U_P, U_T), evaluated through sin α and cos α only.
//! Radial flow is ignored (independence principle).
//!
//! # Loads
//! dL = ½ρU²c CL(α) F dr, dD = ½ρU²c CD(α) dr, U² = U_T² + U_P²; thrust
//! dT = (dL U_T − dD U_P)/U, in-plane force along e_t dF_t = −(dL U_P + dD U_T)/U, torque
//! dQ = −r dF_t. Summed: T, the in-plane force (H and Y = the x, y components of
//! Σ dF_t e_t), Q, and the hub moments of the thrust distribution Σ −r dT (s sin ψ, cos ψ)
//! (roll, pitch, rotor axes: the rotor is rigid, without flapping). F is Prandtl's tip and
//! hub loss factor applied to the lift (Leishman, *Principles of Helicopter Aerodynamics*,
//! 2nd ed., §3.6.1), per element with its own inflow angle:
//! F = (2/π)² acos(e^{−f_t}) acos(e^{−f_h}), f_t = (b/2)(R − r)/(r |sin φ|),
//! f_h = (b/2)(r − r_h)/(r_h |sin φ|).
//!
//! Reynolds number (optional, per element, Re = ρUc/μ): CD·(Re/Re_ref)^n, the low-Reynolds
//! drag scaling of Drela's QPROP (*QPROP Formulation*, MIT, 2006; n = −0.5 there), and
//! CL·(Re/Re_ref)^m with m ≥ 0. Below Re ≈ 1e5 the attached boundary layer of a thin
//! section stays laminar long enough to thicken and separate, so lift at a given angle falls
//! as Re falls (Lissaman, "Low-Reynolds-number airfoils", Annu. Rev. Fluid Mech. 15, 1983;
//! Mueller & DeLaurier, "Aerodynamics of small vehicles", Annu. Rev. Fluid Mech. 35, 2003);
//! the UIUC propellers show it as CT rising with rpm at a fixed advance ratio (Brandt &
//! Selig, AIAA 2011-1255). The power law for lift is our empirical form (the same form as
//! the drag law, one exponent, no published constant): m is fitted to measurements
//! (`bemt_fit`), 0 turns it off. It scales the whole CL, post-stall included, and the
//! Newton slopes with it.
//!
//! # Inflow (paper 5.4)
//! Uniform: v from the rotor's thrust through a momentum law (Glauert with the engine's
//! vortex-ring bridge, or Johnson's VRS model, [`super::vrs`]); the blade-element thrust and
//! the momentum inflow are made consistent by Newton's method on v. It starts from the
//! inflow consistent with linear blade aerodynamics averaged over the azimuth (closed form,
//! `PreparedBemt::linear_start`), takes a first Newton step on a coarse grid of 4
//! azimuths (when the azimuth count is a multiple of 4 above 4; without it one pass is
//! about 20× less accurate, median 2.3e−3 on the grid below), then `inflow_passes`
//! (default 1) passes over every element, each returning T
//! and its exact slope ∂T/∂v (and those of the other loads), the scalar equation
//! v = v_m(T + ∂T/∂v·(v − v_k)) being solved exactly after each. The last step's loads are
//! the last pass's extrapolated to its v (first order): T and v then satisfy the momentum
//! law exactly, and the error is that of the Newton iterate, O(Δv²). A fixed number of
//! passes keeps f(x, u) smooth. Accuracy against the converged inflow over 672 flows of the
//! Lift+Cruise lift rotor (BENCHMARKS.md, "Rotor fidelity"): thrust error median 1.1e−4,
//! 90 % 2.1e−3 with 1 pass; 2.7e−6 and 1.0e−4 with 2. Thrust control (a demanded thrust):
//! v comes from the momentum law of the demand directly (the quartic root), and the
//! collective (when the speed is given) or the speed (otherwise) that gives that thrust is
//! found by Newton passes. Dynamic inflow (Pitt–Peters, [`super::dynamic_inflow`]): the
//! inflow is a state, one pass.
//!
//! The element loop runs on 8 lanes (`wide::f64x8`: two AVX registers whose independent
//! halves interleave, hiding the latency of the loop's long dependency chains), elements
//! padded with zero weight and stored eight by eight (`Block`). Its transcendental functions are those of
//! [`crate::lanes`] (exp, ln, acos and Prandtl's factor without `wide`'s special-case
//! handling; each tested against the standard library to 1e−15), the blade pitch goes
//! through sin/cos of the twist (once) and of the collective and cyclic (once per azimuth),
//! and the slopes are computed only on the passes whose Newton step reads them. None of
//! this is an approximation beyond rounding.

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};
use wide::f64x8;

use super::{dynamic_inflow, inflow, vrs, vrs_young, AxialLoads, Disc, Rotor, RotorOperating};
use crate::aero::airfoil::{AnalyticAirfoil, PreparedAirfoil};
use crate::lanes::x8;
use crate::loads::{ElementFlow, Wrench};
use crate::problems::Problems;

/// Elements per rotor at most (radial × azimuthal), so evaluation needs no allocation.
pub const MAX_ELEMENTS: usize = 1024;

/// One blade section.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BladeSection {
    /// Radius over tip radius.
    pub r_over_radius: f64,
    /// Chord over tip radius.
    pub chord_over_radius: f64,
    /// Blade angle (geometric twist plus built-in pitch) at zero collective, degrees.
    pub twist_deg: f64,
}

/// Which uniform-inflow law closes the momentum balance.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum BemtInflow {
    /// Glauert momentum theory with the engine's C¹ vortex-ring bridge ([`super::inflow`]).
    #[default]
    Momentum,
    /// Johnson's vortex-ring-state model (NASA/TP-2005-213477), [`super::vrs`]: heave
    /// unstable in the vortex-ring state (the paper's Figure 10).
    JohnsonVrs,
    /// Young's linear vortex-ring-state curve (RAE TR 78125, 1978), [`super::vrs_young`]:
    /// axial flow, faded out with edgewise speed; no heave instability.
    YoungVrs,
    /// Pitt–Peters 3-state dynamic inflow: internal states of the simulation.
    PittPeters,
    /// Classical propeller BEMT: momentum balance per element (annulus sector),
    /// dT = 4πρ r dr/N · v √(V_xy² + (V_ax + v)²) with Prandtl's F on the blade loads; no
    /// uniform inflow. For propellers in near-axial flow (validation against UIUC data).
    Annulus,
}

/// Blade-element momentum theory rotor model (`type = "bemt"`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BemtModel {
    /// Blade sections from root to tip, r/R strictly increasing within (0, 1].
    pub sections: Vec<BladeSection>,
    /// The blade airfoil (13 parameters).
    pub airfoil: AnalyticAirfoil,
    /// Number of radial segments.
    #[serde(default = "default_radial")]
    pub radial_elements: usize,
    /// Number of azimuthal positions (1 is enough in axial flow).
    #[serde(default = "default_azimuthal")]
    pub azimuthal_elements: usize,
    /// Hub (root cut-out) radius over R; defaults to the first section.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hub_r_over_radius: Option<f64>,
    /// Prandtl tip and hub loss (default on).
    #[serde(default = "yes")]
    pub tip_loss: bool,
    /// Inflow model.
    #[serde(default)]
    pub inflow: BemtInflow,
    /// Passes over every element per evaluation for uniform inflow, each a Newton step on
    /// the inflow after a start from linear aerodynamics and a coarse step (≥ 1; default 1;
    /// see the module doc for the accuracy).
    #[serde(default = "default_passes")]
    pub inflow_passes: usize,
    /// Johnson VRS parameters (defaults: the published ones).
    #[serde(default)]
    pub vrs: vrs::JohnsonVrs,
    /// Young VRS parameters (defaults: the published ones).
    #[serde(default)]
    pub young_vrs: vrs_young::YoungVrs,
    /// Reynolds scaling of the section drag, CD·(Re/Re_ref)^n with Re = ρUc/μ per element
    /// (the low-Reynolds correction of Drela's QPROP, whose default is n = −0.5); 0 (the
    /// default) turns it off.
    #[serde(default)]
    pub reynolds_drag_exponent: f64,
    /// Reynolds scaling of the section lift, CL·(Re/Re_ref)^m (m ≥ 0: lift falls at low
    /// Reynolds numbers); 0 (the default) turns it off. See the module doc, "Loads".
    #[serde(default)]
    pub reynolds_lift_exponent: f64,
    /// Re_ref of the drag and lift scalings.
    #[serde(default = "default_re_ref")]
    pub reynolds_reference: f64,
}

fn default_re_ref() -> f64 {
    1.0e5
}

fn default_radial() -> usize {
    10
}
fn default_azimuthal() -> usize {
    12
}
fn default_passes() -> usize {
    1
}
fn yes() -> bool {
    true
}

impl BemtModel {
    pub fn validate(&self, key: &str, rotor: &Rotor, p: &mut Problems) {
        if self.sections.len() < 2 {
            p.push(format!("{key}.sections"), "needs at least 2 sections (root and tip)");
        }
        let mut last = 0.0;
        for (i, s) in self.sections.iter().enumerate() {
            let k = format!("{key}.sections[{i}]");
            if p.finite(&format!("{k}.r_over_radius"), s.r_over_radius) && !(s.r_over_radius > last && s.r_over_radius <= 1.0 + 1e-9) {
                p.push(format!("{k}.r_over_radius"), format!("must increase strictly within (0, 1], got {} after {last}", s.r_over_radius));
            }
            last = s.r_over_radius;
            p.positive(&format!("{k}.chord_over_radius"), s.chord_over_radius);
            p.finite(&format!("{k}.twist_deg"), s.twist_deg);
        }
        self.airfoil.validate(&format!("{key}.airfoil"), p);
        let n = self.radial_elements * self.azimuthal_elements;
        if self.radial_elements == 0 || self.azimuthal_elements == 0 || n > MAX_ELEMENTS {
            p.push(
                format!("{key}.radial_elements"),
                format!(
                    "radial × azimuthal elements must be within 1…{MAX_ELEMENTS}, got {} × {}",
                    self.radial_elements, self.azimuthal_elements
                ),
            );
        }
        if self.inflow_passes == 0 || self.inflow_passes > 20 {
            p.push(format!("{key}.inflow_passes"), format!("must be within 1…20, got {}", self.inflow_passes));
        }
        if let (Some(h), Some(first)) = (self.hub_r_over_radius, self.sections.first()) {
            if p.finite(&format!("{key}.hub_r_over_radius"), h) && !(h >= first.r_over_radius - 1e-9 && h < 1.0) {
                p.push(
                    format!("{key}.hub_r_over_radius"),
                    format!("must be within [{}, 1) (the first section and the tip), got {h}", first.r_over_radius),
                );
            }
        }
        self.vrs.validate(&format!("{key}.vrs"), p);
        self.young_vrs.validate(&format!("{key}.young_vrs"), p);
        if p.finite(&format!("{key}.reynolds_drag_exponent"), self.reynolds_drag_exponent)
            && !(-1.0..=0.0).contains(&self.reynolds_drag_exponent)
        {
            p.push(format!("{key}.reynolds_drag_exponent"), format!("must be within [-1, 0], got {}", self.reynolds_drag_exponent));
        }
        if p.finite(&format!("{key}.reynolds_lift_exponent"), self.reynolds_lift_exponent)
            && !(0.0..=1.0).contains(&self.reynolds_lift_exponent)
        {
            p.push(format!("{key}.reynolds_lift_exponent"), format!("must be within [0, 1], got {}", self.reynolds_lift_exponent));
        }
        p.positive(&format!("{key}.reynolds_reference"), self.reynolds_reference);
        let _ = rotor;
    }

    pub(crate) fn prepare(&self, rotor: &Rotor, disc: Disc) -> PreparedBemt {
        let r_tip = disc.radius_m;
        let secs = &self.sections;
        let hub = self.hub_r_over_radius.unwrap_or(secs[0].r_over_radius);
        let n_r = self.radial_elements;
        let n_a = self.azimuthal_elements;
        let n = n_r * n_a;
        let padded = n.div_ceil(LANES) * LANES;
        let blades = f64::from(rotor.blades);
        let weight = blades / n_a as f64;
        let width = (1.0 - hub) / n_r as f64;
        let mut e = ElementArrays::default();
        let mut lanes = Vec::with_capacity(padded);
        for i in 0..n_r {
            let x = hub + (i as f64 + 0.5) * width;
            let (c, tw) = interpolate(secs, x);
            for j in 0..n_a {
                let psi = 2.0 * PI * j as f64 / n_a as f64;
                e.r.push(x * r_tip);
                e.annulus.push(4.0 * PI * x * r_tip * width * r_tip / n_a as f64);
                lanes.push(Lane {
                    r: x * r_tip,
                    chord_dr: c * r_tip * width * r_tip * weight,
                    twist: tw.to_radians(),
                    psi,
                    x,
                    chord: c * r_tip,
                    azimuth: j,
                });
            }
        }
        for _ in n..padded {
            e.r.push(0.5 * r_tip);
            e.annulus.push(0.0);
            lanes.push(Lane::padding(r_tip));
        }
        let half_blades = 0.5 * blades;
        let blocks = lanes.chunks_exact(LANES).map(|l| Block::new(l, half_blades, hub)).collect();
        // The coarse grid of the inflow's first Newton step: every k-th azimuth, weighted k×,
        // 4 azimuths (the lowest count that integrates the harmonics ≤ 3 of the loads over
        // the azimuth exactly; those of linear aerodynamics in edgewise flow are ≤ 2).
        let coarse_blocks = if n_a > 4 && n_a.is_multiple_of(4) {
            let step = n_a / 4;
            let mut coarse: Vec<Lane> = lanes[..n]
                .iter()
                .filter(|l| l.azimuth.is_multiple_of(step))
                .map(|l| Lane { chord_dr: l.chord_dr * step as f64, ..*l })
                .collect();
            while !coarse.len().is_multiple_of(LANES) {
                coarse.push(Lane::padding(r_tip));
            }
            coarse.chunks_exact(LANES).map(|l| Block::new(l, half_blades, hub)).collect()
        } else {
            Vec::new()
        };
        let solidity_area = lanes.iter().map(|l| l.chord_dr).sum::<f64>(); // Σ b c dr = σ π R²
        PreparedBemt {
            airfoil: self.airfoil.prepare(),
            lift_slope: self.airfoil.lift_slope_per_rad,
            e,
            blocks,
            coarse_blocks,
            azimuths: n_a,
            spin: rotor.spin.sign(),
            tip_loss: self.tip_loss,
            inflow: self.inflow,
            passes: self.inflow_passes,
            vrs: self.vrs.clone(),
            young_vrs: self.young_vrs.clone(),
            re_exponent: self.reynolds_drag_exponent,
            re_lift_exponent: self.reynolds_lift_exponent,
            inv_re_ref: 1.0 / self.reynolds_reference,
            blade_area: solidity_area,
            start: {
                let a0 = self.airfoil.angle_of_attack_no_lift_deg.to_radians();
                let mut st = LinearStart { chord_75: interpolate(secs, 0.75).0 * r_tip, ..Default::default() };
                for l in &lanes {
                    let (w, beta) = (l.chord_dr, l.twist - a0);
                    st.w += w;
                    st.w_r += w * l.r;
                    st.w_r2 += w * l.r * l.r;
                    st.w_beta += w * beta;
                    st.w_beta_r2 += w * beta * l.r * l.r;
                }
                st
            },
        }
    }
}

/// Chord and twist at r/R = x, linear between sections (held beyond the ends).
fn interpolate(secs: &[BladeSection], x: f64) -> (f64, f64) {
    let k = secs.partition_point(|s| s.r_over_radius < x).clamp(1, secs.len() - 1);
    let (a, b) = (secs[k - 1], secs[k]);
    let t = ((x - a.r_over_radius) / (b.r_over_radius - a.r_over_radius)).clamp(0.0, 1.0);
    (a.chord_over_radius + t * (b.chord_over_radius - a.chord_over_radius), a.twist_deg + t * (b.twist_deg - a.twist_deg))
}

/// Per-element values the scalar code (per-annulus momentum) reads.
#[derive(Clone, Debug, Default, PartialEq)]
struct ElementArrays {
    /// m
    r: Vec<f64>,
    /// 4π r dr / N (m²): the annulus-sector area factor of the per-element momentum.
    annulus: Vec<f64>,
}

/// One element while preparing.
struct Lane {
    r: f64,
    chord_dr: f64,
    twist: f64,
    psi: f64,
    x: f64,
    chord: f64,
    azimuth: usize,
}

impl Lane {
    /// A zero-weight lane that fills the last block.
    fn padding(r_tip: f64) -> Self {
        Lane { r: 0.5 * r_tip, chord_dr: 0.0, twist: 0.0, psi: 0.0, x: 0.5, chord: 0.0, azimuth: 0 }
    }
}

/// Elements per SIMD block of the element loop.
const LANES: usize = 8;

/// Eight consecutive elements, as the SIMD loop reads them (one load per quantity).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Block {
    /// m
    r: f64x8,
    /// c·dr·b/N (m²)
    chord_dr: f64x8,
    /// cos and sin of the twist (the blade angle at zero collective)
    cos_twist: f64x8,
    sin_twist: f64x8,
    cos_psi: f64x8,
    sin_psi: f64x8,
    /// m
    chord: f64x8,
    /// Prandtl exponents times |sin φ|: (b/2)(1 − x)/x and (b/2)(x − x_h)/x_h.
    tip: f64x8,
    hub: f64x8,
    /// Azimuth index of each lane (the per-pass cyclic-pitch table).
    azimuth: [usize; LANES],
}

impl Block {
    fn new(l: &[Lane], half_blades: f64, hub_x: f64) -> Self {
        let v = |f: &dyn Fn(&Lane) -> f64| f64x8::from(std::array::from_fn::<f64, LANES, _>(|k| f(&l[k])));
        Self {
            r: v(&|l| l.r),
            chord_dr: v(&|l| l.chord_dr),
            cos_twist: v(&|l| l.twist.cos()),
            sin_twist: v(&|l| l.twist.sin()),
            cos_psi: v(&|l| l.psi.cos()),
            sin_psi: v(&|l| l.psi.sin()),
            chord: v(&|l| l.chord),
            tip: v(&|l| half_blades * (1.0 - l.x) / l.x),
            hub: v(&|l| half_blades * (l.x - hub_x).max(0.0) / hub_x),
            azimuth: std::array::from_fn(|k| l[k].azimuth),
        }
    }
}

/// Azimuths up to which the cyclic pitch goes through a per-pass table of sin and cos.
const CYCLIC_TABLE: usize = 64;

/// Induced velocity field over the disc (m/s, along rotor +z):
/// v(r, ψ) = v₀ + (r/R)(v_s sin ψ + v_c cos ψ).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct InflowField {
    pub v0: f64,
    pub vs: f64,
    pub vc: f64,
}

/// Sums of one pass over the elements (rotor axes).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PassSums {
    /// Thrust along −z (N).
    pub thrust: f64,
    /// Shaft torque resisting rotation (N·m).
    pub torque: f64,
    /// In-plane force (N), x and y.
    pub fx: f64,
    pub fy: f64,
    /// Hub moments (N·m) about x and y.
    pub mx: f64,
    pub my: f64,
    /// ∂T/∂v₀ (N·s/m) at fixed Prandtl factors and Reynolds numbers (0 when the pass was
    /// not asked for slopes).
    pub dthrust_dv: f64,
    /// ∂T/∂θ₀ (N/rad), likewise.
    pub dthrust_dtheta: f64,
    /// ∂/∂v₀ of torque, fx, fy, mx, my, likewise.
    pub dothers_dv: [f64; 5],
}

impl PassSums {
    /// The loads at v₀ + dv to first order (from a pass with slopes).
    fn extrapolated(&self, dv: f64) -> PassSums {
        let d = &self.dothers_dv;
        PassSums {
            thrust: self.thrust + self.dthrust_dv * dv,
            torque: self.torque + d[0] * dv,
            fx: self.fx + d[1] * dv,
            fy: self.fy + d[2] * dv,
            mx: self.mx + d[3] * dv,
            my: self.my + d[4] * dv,
            ..*self
        }
    }
}

/// A uniform-inflow BEMT solution with its details.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BemtSolution {
    pub sums: PassSums,
    /// Uniform induced velocity (m/s, along rotor +z).
    pub induced_velocity_m_s: f64,
    /// Rotor speed (rad/s): the input, or the one found by thrust control.
    pub speed_rad_s: f64,
    /// Collective (rad): the input, or the one found by thrust control.
    pub collective_rad: f64,
}

/// Everything one element sees and produces, for diagnostics.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ElementDiagnostic {
    pub r_m: f64,
    pub psi_rad: f64,
    pub alpha_rad: f64,
    pub cl: f64,
    pub cd: f64,
    /// Thrust and torque of the element (N, N·m; for all blades at that azimuth share).
    pub thrust_n: f64,
    pub torque_nm: f64,
    pub tip_loss: f64,
}

/// Per-evaluation operating point of the element loop.
#[derive(Clone, Copy, Debug)]
struct Kinematics {
    rho: f64,
    /// ρ/μ (s/m²)
    rho_over_mu: f64,
    omega: f64,
    vx: f64,
    vy: f64,
    vz: f64,
    wx: f64,
    wy: f64,
    wz: f64,
    theta0: f64,
    theta_c: f64,
    theta_s: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct PreparedBemt {
    airfoil: PreparedAirfoil,
    lift_slope: f64,
    e: ElementArrays,
    blocks: Vec<Block>,
    /// [`Self::blocks`] on 4 azimuths (empty when the azimuth count is not a multiple of 4
    /// above 4).
    coarse_blocks: Vec<Block>,
    /// Azimuthal positions.
    azimuths: usize,
    spin: f64,
    tip_loss: bool,
    pub(crate) inflow: BemtInflow,
    passes: usize,
    vrs: vrs::JohnsonVrs,
    young_vrs: vrs_young::YoungVrs,
    re_exponent: f64,
    re_lift_exponent: f64,
    inv_re_ref: f64,
    /// Σ b c dr (m²): blade area.
    blade_area: f64,
    /// Blade sums of the inflow's linear-aerodynamics start.
    start: LinearStart,
}

/// Blade sums of the linear-aerodynamics thrust that starts the uniform inflow
/// (`PreparedBemt::linear_start`); w = c·dr·b/N, β = twist − α₀ (rad), sums over elements.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct LinearStart {
    /// Σ w (m²), Σ w r (m³), Σ w r² (m⁴)
    w: f64,
    w_r: f64,
    w_r2: f64,
    /// Σ w β (m²), Σ w β r² (m⁴)
    w_beta: f64,
    w_beta_r2: f64,
    /// Chord at 0.75 R (m), for the Reynolds scaling of the lift.
    chord_75: f64,
}

impl PreparedBemt {
    /// Number of elements (padding excluded is not tracked: the padded lanes weigh 0).
    pub fn n_lanes(&self) -> usize {
        self.e.r.len()
    }

    /// Blade area Σ b c dr (m²); solidity σ = blade area / (πR²).
    pub fn blade_area_m2(&self) -> f64 {
        self.blade_area
    }

    fn kinematics(&self, flow: &ElementFlow, op: &RotorOperating, omega: f64, theta0: f64) -> Kinematics {
        let v = flow.velocity;
        let w = flow.angular_velocity;
        Kinematics {
            rho: flow.air.density,
            rho_over_mu: flow.air.density / flow.air.dynamic_viscosity,
            omega,
            vx: v.x,
            vy: v.y,
            vz: v.z,
            wx: w.x,
            wy: w.y,
            wz: w.z,
            theta0,
            theta_c: op.cyclic_cos_rad,
            theta_s: op.cyclic_sin_rad,
        }
    }

    /// One pass over every element with the inflow `field`; with `SLOPES` also the
    /// approximate ∂T/∂v₀ and ∂T/∂θ₀ (zero without: only the Newton steps read them).
    #[inline]
    fn pass<const SLOPES: bool>(
        &self,
        k: &Kinematics,
        field: InflowField,
        radius: f64,
        diag: Option<&mut Vec<ElementDiagnostic>>,
    ) -> PassSums {
        self.pass_local::<SLOPES>(k, field, radius, diag, None)
    }

    /// [`Self::pass`] with, optionally, a per-element extra inflow (added to the field) and
    /// per-element outputs dT and (with `SLOPES`) ∂dT/∂v.
    #[inline]
    fn pass_local<const SLOPES: bool>(
        &self,
        k: &Kinematics,
        field: InflowField,
        radius: f64,
        diag: Option<&mut Vec<ElementDiagnostic>>,
        local: Option<(&[f64], &mut [f64], &mut [f64])>,
    ) -> PassSums {
        self.pass_over::<SLOPES>(&self.blocks, k, field, radius, diag, local)
    }

    /// [`Self::pass_local`] over the elements `blocks` (always inlined, so that the
    /// callers' `None`s remove the diagnostic and per-element branches from the loop).
    #[inline(always)]
    fn pass_over<const SLOPES: bool>(
        &self,
        blocks: &[Block],
        k: &Kinematics,
        field: InflowField,
        radius: f64,
        mut diag: Option<&mut Vec<ElementDiagnostic>>,
        mut local: Option<(&[f64], &mut [f64], &mut [f64])>,
    ) -> PassSums {
        let s = self.spin;
        let sp = f64x8::splat;
        let (vx, vy, vz) = (sp(k.vx), sp(k.vy * s), sp(k.vz));
        let (swx, wy) = (sp(s * k.wx), sp(k.wy));
        let rot = sp(k.omega - s * k.wz);
        let (v0, vs, vc) = (sp(field.v0), sp(field.vs / radius), sp(field.vc / radius));
        let (th0, thc, ths) = (sp(k.theta0), sp(k.theta_c), sp(k.theta_s));
        let half_rho = sp(0.5 * k.rho);
        let tiny = sp(1e-9);
        let zero = f64x8::ZERO;
        let one = sp(1.0);
        let mut acc = [zero; 8];
        let mut dacc = [zero; 5];
        // Blade pitch θ = twist + b(ψ), b = θ₀ + θ_1c cos ψ + θ_1s sin ψ, through
        // sin θ = sin tw cos b + cos tw sin b (and cos likewise): sin and cos of b once per
        // azimuth (or once, without cyclic), of the twist once in `prepare`.
        let cyclic = k.theta_c != 0.0 || k.theta_s != 0.0;
        let table = (cyclic && self.azimuths <= CYCLIC_TABLE).then(|| {
            let (mut sin_b, mut cos_b) = ([0.0; CYCLIC_TABLE], [0.0; CYCLIC_TABLE]);
            for j in 0..self.azimuths {
                let psi = 2.0 * PI * j as f64 / self.azimuths as f64;
                (sin_b[j], cos_b[j]) = (k.theta0 + k.theta_c * psi.cos() + k.theta_s * psi.sin()).sin_cos();
            }
            (sin_b, cos_b)
        });
        let (sin_b0, cos_b0) = k.theta0.sin_cos();
        for (block, e) in blocks.iter().enumerate() {
            let i = LANES * block;
            let (r, cdr, cp, spsi) = (e.r, e.chord_dr, e.cos_psi, e.sin_psi);
            let ut = vx * spsi + vy * cp + rot * r;
            let mut up = v0 + r * (vs * spsi + vc * cp) - vz - r * (swx * spsi + wy * cp);
            if let Some((v, _, _)) = local.as_ref() {
                up += f64x8::from(std::array::from_fn::<f64, LANES, _>(|k| v[i + k]));
            }
            let u2 = ut * ut + up * up;
            let u = u2.sqrt().max(tiny);
            // 1/U and, for Prandtl, 1/|sin φ| = U/|U_P| (clamped at 1e−9) from one division.
            let abs_up = up.abs().max(tiny * u);
            let inv_u_up = one / (u * abs_up);
            let inv_u = abs_up * inv_u_up;
            let (sb, cb) = if let Some((sin_b, cos_b)) = &table {
                let a = e.azimuth;
                (f64x8::from(a.map(|a| sin_b[a])), f64x8::from(a.map(|a| cos_b[a])))
            } else if cyclic {
                (th0 + thc * cp + ths * spsi).sin_cos()
            } else {
                (sp(sin_b0), sp(cos_b0))
            };
            let st = e.sin_twist * cb + e.cos_twist * sb;
            let ct = e.cos_twist * cb - e.sin_twist * sb;
            let (cphi, sphi) = (ut * inv_u, up * inv_u);
            let sa = st * cphi - ct * sphi;
            let ca = ct * cphi + st * sphi;
            let (cl, cd, dcl, dcd) = if SLOPES {
                self.airfoil.lift_drag_slopes(sa, ca)
            } else {
                let (cl, cd) = self.airfoil.lift_drag(sa, ca);
                (cl, cd, zero, zero)
            };
            let f = if self.tip_loss {
                // f_t = (b/2)(R − r)/(r |sin φ|), f_h = (b/2)(r − r_h)/(r_h |sin φ|).
                let inv_sin = u * u * inv_u_up;
                let ft = e.tip * inv_sin;
                let fh = e.hub * inv_sin;
                x8::prandtl(ft) * x8::prandtl(fh)
            } else {
                one
            };
            // Reynolds scalings (Re = ρUc/μ): CD·(Re/Re_ref)^n, CL·(Re/Re_ref)^m (the
            // slopes at fixed Re scale alike).
            let (cl, cd, dcl, dcd) = if self.re_exponent != 0.0 || self.re_lift_exponent != 0.0 {
                let ln_re = x8::ln((sp(k.rho_over_mu * self.inv_re_ref) * u * e.chord).max(tiny));
                let (cd, dcd) = if self.re_exponent != 0.0 {
                    let g = x8::exp(ln_re * sp(self.re_exponent));
                    (cd * g, dcd * g)
                } else {
                    (cd, dcd)
                };
                if self.re_lift_exponent != 0.0 {
                    let g = x8::exp(ln_re * sp(self.re_lift_exponent));
                    (cl * g, cd, dcl * g, dcd)
                } else {
                    (cl, cd, dcl, dcd)
                }
            } else {
                (cl, cd, dcl, dcd)
            };
            let q = half_rho * cdr * u; // ½ρ c dr U: dL = q U CL
            let lift = q * cl * f; // dL / U
            let drag = q * cd; // dD / U
            let dt = lift * ut - drag * up;
            let dft = -(lift * up + drag * ut);
            let dq = -(r * dft);
            acc[0] += dt;
            acc[1] += dq;
            acc[2] += dft * spsi;
            acc[3] += dft * cp;
            acc[4] += r * dt * spsi;
            acc[5] += r * dt * cp;
            if SLOPES {
                // dT = ½ρ w U (F CL U_T − CD U_P) with α = θ − atan2(U_P, U_T):
                // ∂α/∂U_P = −U_T/U², ∂U/∂U_P = U_P/U, ∂α/∂θ = 1 (Prandtl's F and the
                // Reynolds number held: their dependence on φ and U is second order here).
                let inv_u2 = inv_u * inv_u;
                let dt_dup = q * (sphi * (cl * f * ut - cd * up) * inv_u - (f * dcl * ut - dcd * up) * ut * inv_u2 - cd);
                let dt_dth = q * (f * dcl * ut - dcd * up);
                acc[6] += dt_dup;
                acc[7] += dt_dth;
                // dF_T = −½ρ w U (F CL U_P + CD U_T), differentiated the same way.
                let dft_dup = -(q * (sphi * (cl * f * up + cd * ut) * inv_u + cl * f - (f * dcl * up + dcd * ut) * ut * inv_u2));
                dacc[0] -= r * dft_dup;
                dacc[1] += dft_dup * spsi;
                dacc[2] += dft_dup * cp;
                dacc[3] += r * dt_dup * spsi;
                dacc[4] += r * dt_dup * cp;
                if let Some((_, _, s_out)) = local.as_mut() {
                    s_out[i..i + LANES].copy_from_slice(&dt_dup.to_array());
                }
            }
            if let Some((_, t_out, _)) = local.as_mut() {
                t_out[i..i + LANES].copy_from_slice(&dt.to_array());
            }
            if let Some(d) = diag.as_deref_mut() {
                let arr = |v: f64x8| v.to_array();
                let (ra, sa_, ca_, cla, cda, dta, dqa, fa) = (arr(r), arr(sa), arr(ca), arr(cl), arr(cd), arr(dt), arr(dq), arr(f));
                let (cpa, spa, cdra) = (arr(cp), arr(spsi), arr(cdr));
                for l in 0..LANES {
                    if cdra[l] != 0.0 {
                        d.push(ElementDiagnostic {
                            r_m: ra[l],
                            psi_rad: spa[l].atan2(cpa[l]).rem_euclid(2.0 * PI),
                            alpha_rad: sa_[l].atan2(ca_[l]),
                            cl: cla[l],
                            cd: cda[l],
                            thrust_n: dta[l],
                            torque_nm: dqa[l],
                            tip_loss: fa[l],
                        });
                    }
                }
            }
        }
        let sum = |v: f64x8| v.reduce_add();
        PassSums {
            thrust: sum(acc[0]),
            torque: sum(acc[1]),
            fx: sum(acc[2]),
            fy: s * sum(acc[3]),
            mx: -s * sum(acc[4]),
            my: -sum(acc[5]),
            dthrust_dv: sum(acc[6]),
            dthrust_dtheta: sum(acc[7]),
            dothers_dv: [sum(dacc[0]), sum(dacc[1]), s * sum(dacc[2]), -s * sum(dacc[3]), -sum(dacc[4])],
        }
    }

    /// Uniform-inflow induced velocity of thrust `t` (m/s, along +z).
    fn momentum_inflow(&self, t: f64, rho: f64, disc: &Disc, flow: &ElementFlow) -> f64 {
        let vxy = (flow.velocity.x * flow.velocity.x + flow.velocity.y * flow.velocity.y).sqrt();
        match self.inflow {
            BemtInflow::JohnsonVrs => self.vrs.induced_velocity_for_thrust(t, rho, disc.area_m2, vxy, flow.velocity.z),
            BemtInflow::YoungVrs => self.young_vrs.induced_velocity_for_thrust(t, rho, disc.area_m2, vxy, flow.velocity.z),
            _ => inflow::induced_velocity_for_thrust(t, rho, disc.area_m2, vxy, flow.velocity.z),
        }
    }

    /// Solves v = v_m(T_k + S·(v − v_k)) for v: Newton (derivative of v_m by a difference),
    /// then, if that has not converged, a bracketed secant (Illinois).
    /// `near`: the inflow the pass was made at, when it is a good start (after a pass;
    /// `false` for the linear start).
    #[allow(clippy::too_many_arguments)]
    fn consistent_inflow(&self, tk: f64, slope: f64, vk: f64, near: bool, rho: f64, disc: &Disc, flow: &ElementFlow) -> f64 {
        if self.inflow == BemtInflow::Momentum {
            // Without a near start: v ≈ T/(2ρA √(V_xy² + V_z² + |T|/(2ρA))), exact in hover
            // and in the limits of fast axial or edgewise flow.
            let start = if near {
                vk
            } else {
                let c = 2.0 * rho * disc.area_m2;
                let v = flow.velocity;
                tk / (c * (v.x * v.x + v.y * v.y + v.z * v.z + tk.abs() / c).sqrt())
            };
            if let Some(v) = self.glauert_consistent(tk, slope, vk, start, rho, disc, flow) {
                return v;
            }
        }
        let h = |v: f64| v - self.momentum_inflow(tk + slope * (v - vk), rho, disc, flow);
        let v1 = self.momentum_inflow(tk, rho, disc, flow);
        let scale = v1.abs().max(vk.abs()).max(0.1);
        let tol = 1e-10 * scale;
        let mut v = v1;
        for _ in 0..6 {
            let t = tk + slope * (v - vk);
            let dt = 1e-6 * t.abs().max(1e-3);
            let vm = self.momentum_inflow(t, rho, disc, flow);
            let dvm = (self.momentum_inflow(t + dt, rho, disc, flow) - vm) / dt;
            let r = v - vm;
            if r.abs() <= tol {
                return v;
            }
            let d = 1.0 - dvm * slope;
            if !(d.abs() > 1e-6) || !r.is_finite() {
                break;
            }
            v -= r / d;
        }
        if h(v).abs() <= tol {
            return v;
        }
        let (mut a, mut b) = (v1 - scale, v1 + scale);
        let (mut fa, mut fb) = (h(a), h(b));
        let mut grow = 0;
        while fa * fb > 0.0 && grow < 30 {
            let w = b - a;
            if fa.abs() < fb.abs() {
                a -= w;
                fa = h(a);
            } else {
                b += w;
                fb = h(b);
            }
            grow += 1;
        }
        if !(fa * fb <= 0.0) || !fa.is_finite() || !fb.is_finite() {
            return v1;
        }
        let mut side = 0;
        for _ in 0..80 {
            let c = (a * fb - b * fa) / (fb - fa);
            let fc = h(c);
            if fc.abs() <= tol || (b - a).abs() < 1e-13 * scale {
                return c;
            }
            if fc * fb < 0.0 {
                a = b;
                fa = fb;
                side = 0;
            } else {
                if side == 1 {
                    fa *= 0.5;
                }
                side = 1;
            }
            b = c;
            fb = fc;
        }
        0.5 * (a + b)
    }

    /// [`Self::consistent_inflow`] where the momentum law is Glauert's (normal working
    /// state or windmill, T = 2ρA v √(V_xy² + (v − V_z)²), the form that holds for either sign
    /// of T): Newton on that residual directly, each step one square root instead of two
    /// momentum solves. `None` (and the general solver) when a step leaves the branch where
    /// the residual increases with v, or when the law at the result is not known to be this
    /// root and one evaluation of the law does not confirm it (the vortex-ring bridge). Known:
    /// T, v and the flow through the disc v − V_z of one sign (the normal working state, where
    /// the root is unique: both factors of v·√(…) grow with |v|), and the law on that branch
    /// there: in climb (V_z·T ≤ 0) or edgewise beyond x_C (V_xy ≥ x_C·v_h),
    /// [`inflow::normalized_induced_velocity`].
    #[allow(clippy::too_many_arguments)]
    fn glauert_consistent(&self, tk: f64, slope: f64, vk: f64, start: f64, rho: f64, disc: &Disc, flow: &ElementFlow) -> Option<f64> {
        let c = 2.0 * rho * disc.area_m2;
        let vz = flow.velocity.z;
        let vxy2 = flow.velocity.x * flow.velocity.x + flow.velocity.y * flow.velocity.y;
        let scale = start.abs().max(vk.abs()).max(0.1);
        let mut v = start;
        let mut converged = false;
        for _ in 0..12 {
            let w = v - vz;
            let q = (vxy2 + w * w).sqrt().max(1e-12);
            let r = c * v * q - (tk + slope * (v - vk));
            let dr = c * (q + v * w / q) - slope;
            if !(dr > 0.0) {
                return None;
            }
            let step = r / dr;
            v -= step;
            if step.abs() <= 1e-13 * scale {
                converged = true;
                break;
            }
        }
        if !converged {
            return None;
        }
        let t = tk + slope * (v - vk);
        let one_sign = (t > 0.0 && v > 0.0 && v > vz) || (t < 0.0 && v < 0.0 && v < vz);
        let law_is_glauert = vz * t <= 0.0 || vxy2 * c >= inflow::VX_C * inflow::VX_C * t.abs();
        (one_sign && law_is_glauert || (v - self.momentum_inflow(t, rho, disc, flow)).abs() <= 1e-10 * scale).then_some(v)
    }

    /// Classical propeller BEMT: per-element momentum, Newton on each element's inflow.
    fn solve_annulus(
        &self,
        flow: &ElementFlow,
        op: &RotorOperating,
        disc: &Disc,
        diag: Option<&mut Vec<ElementDiagnostic>>,
    ) -> (PassSums, f64, f64, f64) {
        let rho = flow.air.density;
        let k = self.kinematics(flow, op, op.speed_rad_s, op.collective_rad);
        let n = self.e.r.len();
        let mut v = [0.0; MAX_ELEMENTS + 4];
        let mut t = [0.0; MAX_ELEMENTS + 4];
        let mut s = [0.0; MAX_ELEMENTS + 4];
        let vax = -flow.velocity.z; // along the thrust
        let vxy2 = flow.velocity.x * flow.velocity.x + flow.velocity.y * flow.velocity.y;
        // Start from the uniform momentum inflow.
        let first = self.pass::<false>(&k, InflowField::default(), disc.radius_m, None);
        let v0 = self.momentum_inflow(first.thrust, rho, disc, flow);
        v[..n].iter_mut().for_each(|x| *x = v0);
        let zero = InflowField::default();
        for _ in 0..(2 * self.passes + 4) {
            self.pass_local::<true>(&k, zero, disc.radius_m, None, Some((&v[..n], &mut t[..n], &mut s[..n])));
            for i in 0..n {
                let a = rho * self.e.annulus[i];
                if a == 0.0 {
                    continue;
                }
                let w = vax + v[i];
                let q = (vxy2 + w * w).sqrt().max(1e-9);
                let tm = a * v[i] * q;
                let dtm = a * (q + v[i] * w / q);
                let g = t[i] - tm;
                let dg = s[i] - dtm;
                if dg < 0.0 {
                    let step = -g / dg;
                    let lim = 0.5 * (v[i].abs() + 0.05 * (k.omega.abs() * self.e.r[i]));
                    v[i] += step.clamp(-lim, lim);
                }
            }
        }
        let mut sums = self.pass_local::<false>(&k, zero, disc.radius_m, None, Some((&v[..n], &mut t[..n], &mut s[..n])));
        if let Some(d) = diag {
            d.clear();
            sums = self.pass_local::<false>(&k, zero, disc.radius_m, Some(d), Some((&v[..n], &mut t[..n], &mut s[..n])));
        }
        // Report the thrust-weighted mean inflow.
        let tw: f64 = t[..n].iter().sum();
        let vm = if tw != 0.0 { (0..n).map(|i| v[i] * t[i]).sum::<f64>() / tw } else { v0 };
        (sums, vm, op.speed_rad_s, op.collective_rad)
    }

    /// Loads at a given inflow field (Pitt–Peters, or any prescribed inflow).
    pub(crate) fn loads_at(&self, flow: &ElementFlow, op: &RotorOperating, disc: &Disc, field: InflowField) -> (PassSums, f64) {
        let k = self.kinematics(flow, op, op.speed_rad_s, op.collective_rad);
        (self.pass::<false>(&k, field, disc.radius_m, None), op.speed_rad_s)
    }

    /// Start of the uniform inflow: the inflow consistent with the thrust of linear blade
    /// aerodynamics averaged over the azimuth. Per element dT ≈ ½ρ a w ((θ − α₀) U_T² − U_P U_T)
    /// (small inflow angles, no stall, no tip loss; the classical blade-element thrust,
    /// Johnson, "Helicopter Theory", 1980, §5.2, e.g. C_T = (σa/2)(θ(1/3 + μ²/2) − λ/2)
    /// for constant chord and pitch), whose azimuthal mean is linear in v:
    /// T ≈ A − B v with ⟨U_T²⟩ = Ω'²r² + V_xy²/2, ⟨U_T U_P⟩ = Ω'r(v − V_z) − r(V_x ω_x + V_y ω_y)/2,
    /// and the cyclic's ⟨θ U_T²⟩ term Ω'r(V_x θ_1s + V_y θ_1c) (rotor axes with the spin
    /// folded in, as in the element loop). The lift is scaled as the elements' by the
    /// Reynolds number at 0.75 R.
    fn linear_start(&self, k: &Kinematics, rho: f64, disc: &Disc, flow: &ElementFlow) -> f64 {
        let st = &self.start;
        let s = self.spin;
        let rot = k.omega - s * k.wz;
        let (vy, wx) = (s * k.vy, s * k.wx);
        let g = if self.re_lift_exponent != 0.0 {
            (k.rho_over_mu * self.inv_re_ref * (rot * 0.75 * disc.radius_m).abs() * st.chord_75).max(1e-300).powf(self.re_lift_exponent)
        } else {
            1.0
        };
        let c = 0.5 * rho * self.lift_slope * g;
        let vxy2 = k.vx * k.vx + vy * vy;
        let a = c
            * (rot * rot * (st.w_beta_r2 + k.theta0 * st.w_r2)
                + 0.5 * vxy2 * (st.w_beta + k.theta0 * st.w)
                + rot * st.w_r * (k.vx * k.theta_s + vy * k.theta_c + k.vz)
                + 0.5 * st.w_r * (k.vx * wx + vy * k.wy));
        let b = c * rot * st.w_r;
        self.consistent_inflow(a, -b, 0.0, false, rho, disc, flow)
    }

    /// Uniform inflow (classical or thrust control): loads, the consistent inflow and the speed.
    /// With `diag`, the element diagnostics come from one more pass at the returned inflow;
    /// their sums differ from the returned (extrapolated) loads by the Newton error.
    pub(crate) fn solve_uniform(
        &self,
        flow: &ElementFlow,
        op: &RotorOperating,
        disc: &Disc,
        diag: Option<&mut Vec<ElementDiagnostic>>,
    ) -> (PassSums, f64, f64, f64) {
        let rho = flow.air.density;
        if op.thrust_demand_n.is_finite() {
            return self.thrust_control(flow, op, disc, diag, None);
        }
        if self.inflow == BemtInflow::Annulus {
            return self.solve_annulus(flow, op, disc, diag);
        }
        let omega = op.speed_rad_s;
        let k = self.kinematics(flow, op, omega, op.collective_rad);
        let mut v = self.linear_start(&k, rho, disc, flow);
        // Each pass (with slopes) feeds a Newton step on v; the last step's loads are the
        // pass's, extrapolated to the new v to first order instead of a further pass: the
        // same O(Δv²) error as evaluating them there (which would leave T inconsistent with
        // v by ½T''Δv²), and the returned T and v satisfy the momentum law exactly.
        let field = |v: f64| InflowField { v0: v, ..Default::default() };
        if !self.coarse_blocks.is_empty() {
            // First Newton step on the coarse grid: a quarter or less of a pass brings the
            // start within the coarse grid's error of the first full Newton step.
            let coarse = self.pass_over::<true>(&self.coarse_blocks, &k, field(v), disc.radius_m, None, None);
            v = self.consistent_inflow(coarse.thrust, coarse.dthrust_dv, v, true, rho, disc, flow);
        }
        let mut sums = self.pass::<true>(&k, field(v), disc.radius_m, None);
        for p in 0..self.passes {
            let next = self.consistent_inflow(sums.thrust, sums.dthrust_dv, v, true, rho, disc, flow);
            if p + 1 < self.passes {
                sums = self.pass::<true>(&k, field(next), disc.radius_m, None);
            } else {
                sums = sums.extrapolated(next - v);
            }
            v = next;
        }
        if let Some(d) = diag {
            d.clear();
            self.pass::<false>(&k, field(v), disc.radius_m, Some(d));
        }
        (sums, v, omega, op.collective_rad)
    }

    /// Thrust control: the inflow from the demanded thrust (momentum quartic), then the
    /// collective (speed given) or the speed (otherwise) that makes the blade thrust match.
    fn thrust_control(
        &self,
        flow: &ElementFlow,
        op: &RotorOperating,
        disc: &Disc,
        diag: Option<&mut Vec<ElementDiagnostic>>,
        given: Option<InflowField>,
    ) -> (PassSums, f64, f64, f64) {
        let rho = flow.air.density;
        let t = op.thrust_demand_n;
        let field = match given {
            Some(f) => f,
            None => InflowField { v0: self.momentum_inflow(t, rho, disc, flow), ..Default::default() },
        };
        let v = field.v0;
        let solve_collective = op.speed_rad_s != 0.0;
        let mut omega = op.speed_rad_s;
        let mut theta = op.collective_rad;
        if !solve_collective {
            // Speed guess from a mean lift coefficient of 0.5: T = (ρ/6) A_b (ΩR)² C.
            let guess = (6.0 * t.abs() / (rho * self.blade_area * 0.5)).sqrt() / disc.radius_m;
            omega = guess.max(1.0);
        }
        let n = self.passes + 4;
        for _ in 0..n {
            let k = self.kinematics(flow, op, omega, theta);
            let sums = self.pass::<true>(&k, field, disc.radius_m, None);
            let err = t - sums.thrust;
            if solve_collective {
                if sums.dthrust_dtheta.abs() > 0.0 {
                    theta += (err / sums.dthrust_dtheta).clamp(-0.2, 0.2);
                }
            } else if sums.thrust > 0.0 && t > 0.0 {
                omega *= (t / sums.thrust).sqrt().clamp(0.5, 2.0);
            } else {
                omega *= 1.5;
            }
        }
        let k = self.kinematics(flow, op, omega, theta);
        let sums = match diag {
            Some(d) => {
                d.clear();
                self.pass::<false>(&k, field, disc.radius_m, Some(d))
            }
            None => self.pass::<false>(&k, field, disc.radius_m, None),
        };
        (sums, v, omega, theta)
    }

    /// Loads as the rotor module reports them. Pitt–Peters without states: the steady
    /// (quasi-static) inflow of [`Self::steady_inflow`].
    pub(crate) fn evaluate(&self, disc: &Disc, flow: &ElementFlow, op: &RotorOperating) -> (AxialLoads, Wrench) {
        if self.inflow == BemtInflow::PittPeters {
            let (s, field, omega) = self.steady_inflow(disc, flow, op);
            return to_loads(&s, field.v0, omega, self.spin);
        }
        let (s, v, omega, _) = self.solve_uniform(flow, op, disc, None);
        to_loads(&s, v, omega, self.spin)
    }

    /// Internal states of the model: 3 (v₀, v_1s, v_1c, m/s) with Pitt–Peters inflow.
    pub fn n_states(&self) -> usize {
        if self.inflow == BemtInflow::PittPeters {
            3
        } else {
            0
        }
    }

    fn pp_disc(&self, disc: &Disc, flow: &ElementFlow) -> dynamic_inflow::PittPetersDisc {
        dynamic_inflow::PittPetersDisc { density: flow.air.density, area_m2: disc.area_m2, radius_m: disc.radius_m, spin: self.spin }
    }

    /// Blade loads with a given inflow field (classical control, or thrust control with
    /// the collective or speed solved at that inflow): sums and speed.
    fn loads_with_field(&self, flow: &ElementFlow, op: &RotorOperating, disc: &Disc, field: InflowField) -> (PassSums, f64) {
        if op.thrust_demand_n.is_finite() {
            let (s, _, omega, _) = self.thrust_control(flow, op, disc, None, Some(field));
            (s, omega)
        } else {
            self.loads_at(flow, op, disc, field)
        }
    }

    /// Pitt–Peters forcing (T, T_1s, T_1c) (N) of a pass: T_1s = Σ dT (r/R) sin ψ etc.
    fn pp_forcing(&self, s: &PassSums, disc: &Disc) -> [f64; 3] {
        [s.thrust, -self.spin * s.mx / disc.radius_m, -s.my / disc.radius_m]
    }

    /// Pitt–Peters: loads at the state field `v` and the state derivative.
    pub(crate) fn evaluate_dynamic(
        &self,
        disc: &Disc,
        flow: &ElementFlow,
        op: &RotorOperating,
        v: [f64; 3],
    ) -> (AxialLoads, Wrench, [f64; 3]) {
        let field = InflowField { v0: v[0], vs: v[1], vc: v[2] };
        let (s, omega) = self.loads_with_field(flow, op, disc, field);
        let hub = flow.velocity.to_array();
        let dv = dynamic_inflow::derivative(&self.pp_disc(disc, flow), hub, v, self.pp_forcing(&s, disc));
        let (a, w) = to_loads(&s, v[0], omega, self.spin);
        (a, w, dv)
    }

    /// The steady Pitt–Peters inflow (zero state derivative) with its loads: Newton on the
    /// three inflow states (Jacobian by forward differences, 3 extra passes per iteration)
    /// from the uniform momentum solution, to 1e-12 of the thrust scale. Returns the best
    /// iterate if Newton stalls (vortex-ring state, where momentum theory has no solution).
    pub(crate) fn steady_inflow(&self, disc: &Disc, flow: &ElementFlow, op: &RotorOperating) -> (PassSums, InflowField, f64) {
        let ppd = self.pp_disc(disc, flow);
        let hub = flow.velocity.to_array();
        let (_, v_uniform, _, _) = self.solve_uniform(flow, op, disc, None);
        let eval = |v: [f64; 3]| {
            let (s, omega) = self.loads_with_field(flow, op, disc, InflowField { v0: v[0], vs: v[1], vc: v[2] });
            (dynamic_inflow::residual(&ppd, hub, v, self.pp_forcing(&s, disc)), s, omega)
        };
        let norm = |h: &[f64; 3]| h.iter().map(|x| x * x).sum::<f64>().sqrt();
        let mut v = [v_uniform, 0.0, 0.0];
        let (mut h, mut s, mut omega) = eval(v);
        let (mut best_v, mut best_n) = (v, norm(&h));
        for _ in 0..30 {
            let scale = s.thrust.abs().max(flow.air.density * disc.area_m2 * 1e-2);
            if best_n <= 1e-12 * scale {
                break;
            }
            let step_size = 1e-7 * v[0].abs().max(1.0);
            let mut j = nalgebra::Matrix3::<f64>::zeros();
            for k in 0..3 {
                let mut vp = v;
                vp[k] += step_size;
                let (hp, _, _) = eval(vp);
                for r in 0..3 {
                    j[(r, k)] = (hp[r] - h[r]) / step_size;
                }
            }
            let Some(inv) = j.try_inverse() else { break };
            let d = inv * nalgebra::Vector3::new(h[0], h[1], h[2]);
            let lim = 0.5 * v[0].abs().max(1.0);
            let dmax = d.amax();
            let f = if dmax > lim { lim / dmax } else { 1.0 };
            let mut vn = v;
            for k in 0..3 {
                vn[k] -= f * d[k];
            }
            let (hn, sn, on) = eval(vn);
            if !hn.iter().all(|x| x.is_finite()) {
                break;
            }
            v = vn;
            h = hn;
            s = sn;
            omega = on;
            if norm(&h) < best_n {
                best_n = norm(&h);
                best_v = v;
            }
        }
        if best_v != v {
            let (_, sb, ob) = eval(best_v);
            s = sb;
            omega = ob;
            v = best_v;
        }
        (s, InflowField { v0: v[0], vs: v[1], vc: v[2] }, omega)
    }
}

/// Axial loads and the full wrench (rotor axes, about the hub) of a pass.
pub(crate) fn to_loads(s: &PassSums, v: f64, omega: f64, spin: f64) -> (AxialLoads, Wrench) {
    let loads =
        AxialLoads { thrust_n: s.thrust, torque_nm: s.torque, power_w: s.torque * omega, induced_velocity_m_s: v, speed_rad_s: omega };
    let wrench = Wrench { force: glam::DVec3::new(s.fx, s.fy, -s.thrust), moment: glam::DVec3::new(s.mx, s.my, spin * s.torque) };
    (loads, wrench)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::atmosphere::AirState;
    use glam::DVec3;

    /// The Lift+Cruise lift rotor's blade (`tests/data/lift_rotor_bemt_model.txt`, with a
    /// cambered variant of its airfoil) and `extra` settings: the description and prepared.
    fn blade(radial: usize, azimuthal: usize, extra: &str) -> (BemtModel, PreparedBemt) {
        let text = format!(
            "radius_m = 1.244\nblades = 3\nspin = \"cw\"\n[model]\ntype = \"bemt\"\nradial_elements = {radial}\nazimuthal_elements = {azimuthal}\n{extra}\nsections = [{{ r_over_radius = 0.2, chord_over_radius = 0.1254, twist_deg = 22.0 }}, {{ r_over_radius = 1.0, chord_over_radius = 0.1254, twist_deg = 10.0 }}]\nairfoil = {{ cn1 = 0.0447, cn2 = -0.0929, cn3 = 6.152, cn4 = 0.1469, relative_thickness = 0.1347, drag_at_90 = 1.836, friction_drag = 0.0085, angle_of_attack_no_lift_deg = -1.0, lift_slope_per_rad = 6.086, linear_lift_range_deg = 14.68, drag_bucket_drop = 0.01, linear_range_flatness = 7.673, linear_range_center_deg = 0.5 }}\n"
        );
        let rotor: Rotor = toml::from_str(&text).expect("rotor");
        let crate::rotor::RotorModel::Bemt(m) = &rotor.model else { unreachable!() };
        let prepared = m.prepare(&rotor, Disc { radius_m: rotor.radius_m, area_m2: PI * rotor.radius_m * rotor.radius_m });
        (m.clone(), prepared)
    }

    /// The pass written the plain way, element by element with the standard library's
    /// functions (angles through atan2, sin_cos of the full pitch, acos(exp) for Prandtl,
    /// powf for the Reynolds scaling, the scalar airfoil): what the 4-lane loop must equal.
    fn reference(b: &PreparedBemt, m: &BemtModel, k: &Kinematics, field: InflowField, radius: f64) -> [f64; 8] {
        let s = b.spin;
        let hub = m.hub_r_over_radius.unwrap_or(m.sections[0].r_over_radius);
        let (n_r, n_a) = (m.radial_elements, m.azimuthal_elements);
        let width = (1.0 - hub) / n_r as f64;
        let mut out = [0.0; 8];
        for i in 0..n_r {
            let x = hub + (i as f64 + 0.5) * width;
            let (c, tw) = interpolate(&m.sections, x);
            let (r, chord) = (x * radius, c * radius);
            let area = chord * width * radius * f64::from(3u8) / n_a as f64;
            for j in 0..n_a {
                let psi = 2.0 * PI * j as f64 / n_a as f64;
                let (sp, cp) = psi.sin_cos();
                let tangential = k.vx * sp + s * k.vy * cp + (k.omega - s * k.wz) * r;
                let perpendicular = field.v0 + x * (field.vs * sp + field.vc * cp) - k.vz - r * (s * k.wx * sp + k.wy * cp);
                let speed = tangential.hypot(perpendicular).max(1e-9);
                let phi = perpendicular.atan2(tangential);
                let pitch = tw.to_radians() + k.theta0 + k.theta_c * cp + k.theta_s * sp;
                let (sa, ca) = (pitch - phi).sin_cos();
                let (cl, cd, dcl, dcd) = b.airfoil.lift_drag_slopes(sa, ca);
                let mut aero = crate::aero::airfoil::LiftDrag { cl, cd };
                let sin_phi = (perpendicular / speed).abs().max(1e-9);
                let tip = if m.tip_loss {
                    let g = |e: f64| (2.0 / PI) * (-e / sin_phi).exp().acos();
                    g(1.5 * (1.0 - x) / x) * g(1.5 * (x - hub).max(0.0) / hub)
                } else {
                    1.0
                };
                let reynolds = k.rho_over_mu * speed * chord / m.reynolds_reference;
                let drag_factor = reynolds.max(1e-9).powf(m.reynolds_drag_exponent);
                let cd = aero.cd * drag_factor;
                let lift_factor = reynolds.max(1e-9).powf(m.reynolds_lift_exponent);
                aero.cl *= lift_factor;
                let (dcl, dcd) = (dcl * lift_factor, dcd * drag_factor);
                let half_rho_s = 0.5 * k.rho * area * speed;
                let (lift, drag) = (half_rho_s * aero.cl * tip, half_rho_s * cd);
                let d_thrust = lift * tangential - drag * perpendicular;
                let d_inplane = -(lift * perpendicular + drag * tangential);
                let (up_u, ut_u) = (perpendicular / speed, tangential / speed);
                out[0] += d_thrust;
                out[1] += -r * d_inplane;
                out[2] += d_inplane * sp;
                out[3] += s * d_inplane * cp;
                out[4] += -s * r * d_thrust * sp;
                out[5] += -r * d_thrust * cp;
                let dt_dalpha = tip * dcl * tangential - dcd * perpendicular;
                out[6] += half_rho_s * (up_u * (aero.cl * tip * tangential - cd * perpendicular) / speed - dt_dalpha * ut_u / speed - cd);
                out[7] += half_rho_s * dt_dalpha;
            }
        }
        out
    }

    /// Without tip loss and Reynolds scaling the pass's ∂T/∂v₀ and ∂T/∂θ₀ are exact: they
    /// equal central differences of the thrust (h = 1e−5 m/s and rad: truncation ~h²·T''',
    /// ≲ 1e−7 of the thrust scale) to 1e−6 of the scale, in hover, edgewise flight with
    /// cyclic and rates, and in descent with stalled and reversed elements.
    #[test]
    fn pass_slopes_are_the_derivatives_of_the_thrust() {
        let cases = [
            (DVec3::ZERO, DVec3::ZERO, 5.0, 0.05, 0.0),
            (DVec3::new(25.0, 4.0, -2.0), DVec3::new(0.3, -0.2, 0.1), 7.0, 0.1, 0.04),
            (DVec3::new(5.0, 0.0, 30.0), DVec3::ZERO, -3.0, 0.3, 0.0),
        ];
        let (_, b) = blade(8, 12, "tip_loss = false");
        for (n, (v, w, v0, theta0, cyc)) in cases.into_iter().enumerate() {
            let flow = ElementFlow { velocity: v, angular_velocity: w, air: AirState::sea_level() };
            let op = RotorOperating {
                cyclic_cos_rad: cyc,
                cyclic_sin_rad: -0.5 * cyc,
                collective_rad: theta0,
                ..RotorOperating::at_speed(130.0)
            };
            let thrust = |v0: f64, theta0: f64| {
                let k = b.kinematics(&flow, &op, op.speed_rad_s, theta0);
                b.pass::<false>(&k, InflowField { v0, ..Default::default() }, 1.244, None).thrust
            };
            let k = b.kinematics(&flow, &op, op.speed_rad_s, theta0);
            let sums = b.pass::<true>(&k, InflowField { v0, ..Default::default() }, 1.244, None);
            let h = 1e-5;
            let dv = (thrust(v0 + h, theta0) - thrust(v0 - h, theta0)) / (2.0 * h);
            let dth = (thrust(v0, theta0 + h) - thrust(v0, theta0 - h)) / (2.0 * h);
            let scale = sums.thrust.abs().max(100.0);
            assert!((sums.dthrust_dv - dv).abs() < 1e-6 * scale, "case {n}: dT/dv {} vs {dv}", sums.dthrust_dv);
            assert!((sums.dthrust_dtheta - dth).abs() < 1e-6 * scale * 10.0, "case {n}: dT/dθ {} vs {dth}", sums.dthrust_dtheta);
        }
    }

    /// Tolerance 1e−12 of the sum of |dT| (resp. |dQ|/r): the loop's functions are within
    /// 1e−15 of the standard library's and each element's value goes through a few tens of
    /// roundings; the passes are summed in a different order (8 lanes).
    #[test]
    fn simd_pass_equals_the_plain_scalar_pass() {
        // (elements, azimuths, group overrides, velocity, rates, inflow harmonics, collective, cyclic)
        type Case = (usize, usize, &'static str, DVec3, DVec3, [f64; 3], f64, f64);
        let cases: [Case; 8] = [
            // hover, no cyclic
            (8, 12, "", DVec3::ZERO, DVec3::ZERO, [0.0; 3], 0.05, 0.0),
            // edgewise with cyclic (the per-azimuth table), rates, Pitt–Peters harmonics
            (8, 12, "", DVec3::new(25.0, 4.0, -2.0), DVec3::new(0.3, -0.2, 0.1), [7.0, 0.5, -1.2], 0.1, 0.04),
            // cyclic with more azimuths than the table (per-lane sin_cos), Reynolds scaling
            (5, 70, "reynolds_drag_exponent = -0.5", DVec3::new(-15.0, 0.0, 3.0), DVec3::ZERO, [4.0, 0.0, 0.0], 0.2, -0.05),
            // Reynolds scaling of lift and drag (hover, cyclic through the table)
            (
                8,
                12,
                "reynolds_drag_exponent = -0.5\nreynolds_lift_exponent = 0.25",
                DVec3::new(3.0, 0.0, -1.0),
                DVec3::ZERO,
                [6.0, 0.0, 0.0],
                0.1,
                0.03,
            ),
            // lift scaling alone
            (6, 1, "reynolds_lift_exponent = 0.3", DVec3::new(0.0, 0.0, -8.0), DVec3::ZERO, [2.0, 0.0, 0.0], 0.15, 0.0),
            // windmill / descent, stalled and reversed elements, no tip loss
            (7, 9, "tip_loss = false", DVec3::new(5.0, 0.0, 30.0), DVec3::ZERO, [-3.0, 0.0, 0.0], 0.3, 0.0),
            // high advance ratio: reversed flow on the retreating side
            (10, 16, "hub_r_over_radius = 0.25", DVec3::new(90.0, -10.0, 1.0), DVec3::new(0.0, 0.5, 0.0), [2.0, 0.3, 1.5], -0.02, 0.08),
            // 1 azimuth (axial propeller), padded lanes
            (13, 1, "", DVec3::new(0.0, 0.0, -12.0), DVec3::ZERO, [3.0, 0.0, 0.0], 0.15, 0.0),
        ];
        for (n, (n_r, n_a, extra, v, w, inflow, theta0, cyc)) in cases.into_iter().enumerate() {
            let (text_model, b) = blade(n_r, n_a, extra);
            let flow = ElementFlow { velocity: v, angular_velocity: w, air: AirState::sea_level() };
            let op = RotorOperating {
                cyclic_cos_rad: cyc,
                cyclic_sin_rad: -0.5 * cyc,
                collective_rad: theta0,
                ..RotorOperating::at_speed(130.0)
            };
            let k = b.kinematics(&flow, &op, op.speed_rad_s, op.collective_rad);
            let field = InflowField { v0: inflow[0], vs: inflow[1], vc: inflow[2] };
            let fast = b.pass::<true>(&k, field, 1.244, None);
            let exact = reference(&b, &text_model, &k, field, 1.244);
            let mut diag = Vec::new();
            b.pass::<false>(&k, field, 1.244, Some(&mut diag));
            let scale_t: f64 = diag.iter().map(|d| d.thrust_n.abs()).sum::<f64>().max(1e-3);
            let scale_q: f64 = diag.iter().map(|d| (d.torque_nm / d.r_m).abs()).sum::<f64>().max(1e-3);
            let got = [fast.thrust, fast.torque, fast.fx, fast.fy, fast.mx, fast.my, fast.dthrust_dv, fast.dthrust_dtheta];
            let scales = [scale_t, scale_q * 1.244, scale_q, scale_q, scale_t * 1.244, scale_t * 1.244, scale_t, scale_t * 10.0];
            for q in 0..8 {
                let err = (got[q] - exact[q]).abs() / scales[q];
                assert!(err < 1e-12, "case {n}, sum {q}: {} against {} (error {err:e} of the scale)", got[q], exact[q]);
            }
        }
    }
}
