//! The pure allocation core: a total body wrench demand → effector values, no bus.
//!
//! # Model
//! Linear about the trim point (x₀, u₀): W(v) ≈ W₀ + B·(v − v₀), W = (Fx, Fy, Fz, L, M, N)
//! the total aerodynamic + propulsive wrench (gravity excluded) in FRD body axes about the
//! CG (the engine's moment reference, `dynamics::Diagnostics::total`, and the aircraft
//! reference point of `AircraftState`), v the allocation variables. B (6 × m) is computed
//! once per trim point by central differences of the engine's f(x, u)
//! ([`vtol_dynamics::dynamics::rigid_derivative`], the core of `dynamics::evaluate`; used
//! here because it takes the effector values explicitly whatever the actuator mode).
//! Element states (Pitt–Peters inflow) are put at their steady values for each perturbed
//! input (only the 13 rigid-body states of x₀ are passed): the allocation aims at the
//! steady wrench, not the first instant after a step.
//!
//! Rotor-speed effectors are allocated in v = Ω² (Ω in rad/s), others in v = u. Thrust and
//! torque of the coefficient and momentum rotor models scale with Ω² at a given advance
//! ratio (T = C_T ρ n² D⁴, Q = C_P ρ n² D⁵ / 2π: e.g. Brandt & Selig, AIAA 2011-1255;
//! Leishman, *Principles of Helicopter Aerodynamics*, 2nd ed., eq. 2.28), so in hover the
//! wrench is linear in Ω²: a stopped rotor (Ω = 0) is predicted exactly (the thrust lost is
//! −B·Ω₀² = −T₀), where linearising in Ω would predict −(dT/dΩ)·Ω₀ = −2 T₀, twice the loss;
//! and a rotor stopped at trim (a pusher in hover) keeps a non-zero column. Where that
//! scaling fails, a rotor stopped in edgewise flow (the lift rotors in cruise: loads nearly
//! linear in Ω at small Ω, ∂W/∂Ω² = (∂W/∂Ω)/2Ω unbounded), the effector is allocated in
//! Ω instead: at build time each rotor-speed effector takes the variable whose linear model
//! better predicts the engine's wrench for a step of 10 % of its range.
//!
//! # Methods
//! * **Pseudo-inverse** ([`AllocationMethod::PseudoInverse`]): the weighted minimum-norm
//!   solution Δv = W⁻¹Bᵀ(BW⁻¹Bᵀ)⁻¹ΔW about the preferred point v₀ (the trim), W =
//!   diag(w_j), default w_j = 1/(v_max − v_min)² (every effector's full range costs the
//!   same). Saturation: the redistributed pseudo-inverse (Virnig & Bodden, AIAA 94-3646,
//!   1994; Durham, Bordignon & Beck, *Aircraft Control Allocation*, Wiley 2017, §5.3):
//!   effectors beyond a limit are clamped, removed, their contribution subtracted from the
//!   demand and the rest re-solved, until none saturates or none is left free.
//!   An unattainable demand (rank-deficient or saturated) is met in the least-squares sense
//!   of Q·(BΔv − ΔW), Q = diag(priority_i / authority_i): each axis is measured in units
//!   of its own full authority ‖row_i(B W^-½)‖ and weighted by a priority, by default
//!   1 for Fz, L, M, N and 0.01 for Fx, Fy (attitude and height before translation). When
//!   the demand is attainable Q cancels (the solution is the exact weighted pseudo-inverse).
//!   Computed as Δv = W⁻¹BᵀQ·A⁺·QΔW with A = QBW⁻¹BᵀQ (6 × 6, eigen-decomposed on the
//!   stack; eigenvalues below 1e-10 of the largest are dropped): uncontrollable axes
//!   (zero rows, e.g. Fy of a quadrotor) drop out.
//! * **Mixer** ([`AllocationMethod::Mixer`]): the aircraft file's pilot-control mixers
//!   (paper section 6), u = u₀ + M·c; c solves (Fz, L, M, N) through the effectiveness
//!   B_u·M (B_u = ∂W/∂u) by the same weighted least squares, then u is clamped.
//!
//! Failed or stuck effectors (from `EffectorStatus`) are fixed at their reported value,
//! the wrench change that causes, B_j·(v_j − v₀_j), is subtracted from the demand, and
//! their columns leave the solve (no re-linearisation).

// Index loops over the 6 wrench axes and the effector columns read as the matrix algebra
// they implement.
#![allow(clippy::needless_range_loop)]

use nalgebra::{Matrix6, SymmetricEigen, Vector6};
use vtol_dynamics::description::{EffectorKind, MIXER_MODES};
use vtol_dynamics::dynamics::{rigid_derivative, Diagnostics, Environment};
use vtol_dynamics::model::Aircraft;
use vtol_dynamics::state::RIGID_STATES;

use super::decompositions::Decompositions;
pub use super::options::DEFAULT_AXIS_PRIORITY;
use super::options::{AllocationMethod, AllocationOptions};
use crate::error::ControlError;
use crate::state::EffectorHealth;

/// Relative size of the finite-difference step in each allocation variable's range.
/// Central differences: truncation O(h²) ~ 1e-8 of the curvature term, round-off
/// ~ ε·|W|/h ~ 1e-12 relative.
const FD_STEP: f64 = 1e-4;
/// Eigenvalues of A below this fraction of the largest are treated as zero.
const PINV_TOL: f64 = 1e-10;
/// Axes whose authority is below this fraction of the largest are uncontrollable.
const AXIS_TOL: f64 = 1e-9;

/// Health and value of one effector, as the actuators report them (`EffectorStatus`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EffectorState {
    /// Healthy, failed or stuck.
    pub health: EffectorHealth,
    /// The value it is stuck at or produces when failed, SI (ignored when healthy).
    pub value: f64,
}

impl EffectorState {
    /// A healthy effector.
    pub const HEALTHY: EffectorState = EffectorState { health: EffectorHealth::Healthy, value: 0.0 };

    /// True when the effector no longer follows its demand (failed or stuck).
    pub fn is_out(&self) -> bool {
        matches!(self.health, EffectorHealth::Failed | EffectorHealth::Stuck)
    }
}

/// What the last [`Allocator::allocate`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AllocationInfo {
    /// Effectors left at a limit by the saturation handling.
    pub saturated: usize,
    /// Effectors excluded as failed or stuck.
    pub excluded: usize,
    /// Solves (1 + redistributions).
    pub iterations: usize,
    /// The linear model's wrench at the allocated values (Fx, Fy, Fz, L, M, N).
    pub predicted: [f64; 6],
    /// Largest |predicted − demanded| over the controllable axes, each in units of its
    /// authority (0 when the demand is met; > 1e-6 means unattainable).
    pub shortfall: f64,
    /// The demand was not finite: the trim values were returned.
    pub fallback: bool,
}

/// The pilot-control mixers of one mode, in SI.
#[derive(Clone, Debug)]
struct MixerTable {
    /// Pilot controls, in order.
    controls: Vec<String>,
    /// gain[j * k + c]: SI change of effector j per unit of control c.
    gain: Vec<f64>,
}

/// Allocator about one trim point (see the module doc).
#[derive(Clone, Debug)]
pub struct Allocator {
    method: AllocationMethod,
    names: Vec<String>,
    /// Trim (preferred) effector values, SI, and their limits.
    u0: Vec<f64>,
    umin: Vec<f64>,
    umax: Vec<f64>,
    /// Allocation variable per effector: Ω² (true) or u.
    squared: Vec<bool>,
    v0: Vec<f64>,
    vmin: Vec<f64>,
    vmax: Vec<f64>,
    /// ∂W/∂v per effector (columns of B).
    b: Vec<[f64; 6]>,
    /// ∂W/∂u per effector.
    b_u: Vec<[f64; 6]>,
    /// W⁻¹ diagonal.
    w_inv: Vec<f64>,
    /// Wrench at the trim point.
    wrench0: [f64; 6],
    /// Authority of each axis ‖row_i(B W^-½)‖ (0 = uncontrollable).
    authority: [f64; 6],
    /// Priorities in use and Q = priority / authority.
    priority: [f64; 6],
    default_priority: [f64; 6],
    q: [f64; 6],
    mixer: Option<MixerTable>,
    // Work space (no allocation in `allocate`).
    v: Vec<f64>,
    free: Vec<bool>,
    excluded: Vec<bool>,
    out: Vec<f64>,
    /// Mixer: effectiveness of each control with failures removed, and controls.
    mix_cols: Vec<[f64; 6]>,
    mix_c: Vec<f64>,
    /// Decompositions of the pseudo-inverse's matrix, reused while free set and weights hold.
    decompositions: Decompositions,
    info: AllocationInfo,
}

fn design(why: impl Into<String>) -> ControlError {
    ControlError::Design { what: "allocation".into(), why: why.into() }
}

/// v of effector value u: Ω|Ω| for squared variables (monotonic, Ω² for Ω ≥ 0).
#[inline]
fn to_v(squared: bool, u: f64) -> f64 {
    if squared {
        u * u.abs()
    } else {
        u
    }
}

/// u of allocation variable v (inverse of [`to_v`]).
#[inline]
fn to_u(squared: bool, v: f64) -> f64 {
    if squared {
        v.signum() * v.abs().sqrt()
    } else {
        v
    }
}

/// Total wrench (Fx, Fy, Fz, L, M, N) at rigid-body state `x` and effectors `u`.
fn wrench(ac: &Aircraft, x: &[f64], u: &[f64], env: &Environment, diag: &mut Diagnostics) -> [f64; 6] {
    let mut dx = [0.0; RIGID_STATES];
    rigid_derivative(ac, x, u, None, env, &mut dx, Some(diag));
    let (f, m) = (diag.total.force, diag.total.moment);
    [f.x, f.y, f.z, m.x, m.y, m.z]
}

/// The engine at one rigid-body state: the finite differences of the effectiveness.
struct Probe<'a> {
    ac: &'a Aircraft,
    x: &'a [f64],
    env: &'a Environment,
    diag: Diagnostics,
}

impl Probe<'_> {
    fn wrench(&mut self, u: &[f64]) -> [f64; 6] {
        wrench(self.ac, self.x, u, self.env, &mut self.diag)
    }

    /// ∂W/∂v of effector j at `u` (v = Ω|Ω| when `squared`): central differences of
    /// [`FD_STEP`] of v's range, one-sided within [`FD_STEP`] of a limit. `u` is restored.
    fn column(&mut self, u: &mut [f64], j: usize, squared: bool, umin: f64, umax: f64) -> [f64; 6] {
        let (v0, vmin, vmax) = (to_v(squared, u[j]), to_v(squared, umin), to_v(squared, umax));
        let range = vmax - vmin;
        if range <= 0.0 {
            return [0.0; 6];
        }
        let uj = u[j];
        let h = FD_STEP * range;
        // Near a limit, one-sided from v0 rather than reaching to the limit itself: a model
        // may be discontinuous there (the rotor models' torque jumps at exactly Ω = 0 in
        // edgewise flow: 18.6 N·m for a Lift+Cruise lift rotor at 55 m/s, against 0.07 N·m
        // at 0.5 rad/s).
        let (lo, hi) = if v0 - h < vmin {
            (v0, (v0 + h).min(vmax))
        } else if v0 + h > vmax {
            (v0 - h, v0)
        } else {
            (v0 - h, v0 + h)
        };
        if hi <= lo {
            return [0.0; 6];
        }
        u[j] = to_u(squared, hi);
        let w_hi = self.wrench(u);
        u[j] = to_u(squared, lo);
        let w_lo = self.wrench(u);
        u[j] = uj;
        std::array::from_fn(|i| (w_hi[i] - w_lo[i]) / (hi - lo))
    }

    /// True when the Ω² model of rotor-speed effector j predicts the wrench of a step of
    /// 10 % of its speed range (up, or down at the upper limit) at least as well as the Ω
    /// model. In hover (and for any coefficient model at fixed advance ratio) thrust and
    /// torque are ∝ Ω² and Ω² wins exactly; a rotor whose loads are nearly linear in Ω
    /// (∂W/∂Ω² = (∂W/∂Ω)/2Ω unbounded at small Ω) takes Ω. Errors are compared as
    /// |ΔF|² + |ΔM/l|², l the radius of gyration.
    fn prefer_squared(&mut self, u: &mut [f64], j: usize, a: &Allocator, l_ref: f64) -> bool {
        let (u0, umin, umax) = (a.u0[j], a.umin[j], a.umax[j]);
        let step = 0.1 * (umax - umin);
        let ut = if u0 + step <= umax { u0 + step } else { u0 - step };
        if step <= 0.0 || ut < umin {
            return true;
        }
        let b_sq = self.column(u, j, true, umin, umax);
        let b_lin = self.column(u, j, false, umin, umax);
        u[j] = ut;
        let wt = self.wrench(u);
        u[j] = u0;
        let err = |b: &[f64; 6], dv: f64| -> f64 {
            (0..6)
                .map(|i| {
                    let e = (a.wrench0[i] + b[i] * dv - wt[i]) / if i < 3 { 1.0 } else { l_ref };
                    e * e
                })
                .sum()
        };
        err(&b_sq, to_v(true, ut) - to_v(true, u0)) <= err(&b_lin, ut - u0)
    }
}

impl Allocator {
    /// An allocator about the trim point: `x0` the trimmed state (the full state vector of
    /// `vtol_dynamics::state`, or at least its 13 rigid-body entries), `u0` the trimmed
    /// effector values (SI, aircraft order).
    pub fn new(ac: &Aircraft, x0: &[f64], u0: &[f64], options: &AllocationOptions) -> Result<Allocator, ControlError> {
        Self::with_environment(ac, x0, u0, options, &Environment::default())
    }

    /// [`Allocator::new`] in an environment other than the standard atmosphere without wind.
    pub fn with_environment(
        ac: &Aircraft,
        x0: &[f64],
        u0: &[f64],
        options: &AllocationOptions,
        env: &Environment,
    ) -> Result<Allocator, ControlError> {
        Self::build(ac, x0, u0, options, env, None)
    }

    /// [`Allocator::with_environment`] with the allocation variable of each effector given
    /// (`squared[j]`: Ω² rather than u) instead of chosen at this trim point: allocators at
    /// several trim points that share their variables can be interpolated
    /// ([`Allocator::interpolate`]; `crate::schedule`).
    pub fn with_variables(
        ac: &Aircraft,
        x0: &[f64],
        u0: &[f64],
        options: &AllocationOptions,
        env: &Environment,
        squared: &[bool],
    ) -> Result<Allocator, ControlError> {
        if squared.len() != ac.n_effectors() {
            return Err(design(format!("{} allocation variables given, the aircraft has {} effectors", squared.len(), ac.n_effectors())));
        }
        Self::build(ac, x0, u0, options, env, Some(squared))
    }

    fn build(
        ac: &Aircraft,
        x0: &[f64],
        u0: &[f64],
        options: &AllocationOptions,
        env: &Environment,
        forced: Option<&[bool]>,
    ) -> Result<Allocator, ControlError> {
        let m = ac.n_effectors();
        if x0.len() < RIGID_STATES {
            return Err(design(format!("trim state has {} entries, at least {RIGID_STATES} needed", x0.len())));
        }
        if u0.len() != m {
            return Err(design(format!("trim has {} effector values, the aircraft {m} effectors", u0.len())));
        }
        if x0[..RIGID_STATES].iter().chain(u0).any(|v| !v.is_finite()) {
            return Err(design("trim state or effector values not finite"));
        }
        if m == 0 {
            return Err(design("the aircraft has no effectors"));
        }
        options.validate(ac)?;
        let mut probe = Probe { ac, x: &x0[..RIGID_STATES], env, diag: Diagnostics::new(ac) };
        let mut a = Allocator {
            method: options.method,
            names: ac.effectors.iter().map(|e| e.name.clone()).collect(),
            u0: vec![0.0; m],
            umin: ac.effectors.iter().map(|e| e.min).collect(),
            umax: ac.effectors.iter().map(|e| e.max).collect(),
            squared: ac
                .effectors
                .iter()
                .map(|e| options.rotor_speed_squared && e.kind == EffectorKind::RotorSpeed && e.min >= 0.0)
                .collect(),
            v0: vec![0.0; m],
            vmin: vec![0.0; m],
            vmax: vec![0.0; m],
            b: vec![[0.0; 6]; m],
            b_u: vec![[0.0; 6]; m],
            w_inv: vec![0.0; m],
            wrench0: [0.0; 6],
            authority: [0.0; 6],
            priority: options.axis_priority,
            default_priority: options.axis_priority,
            q: [0.0; 6],
            mixer: None,
            v: vec![0.0; m],
            free: vec![false; m],
            excluded: vec![false; m],
            out: vec![0.0; m],
            mix_cols: Vec::new(),
            mix_c: Vec::new(),
            decompositions: Decompositions::new(m),
            info: AllocationInfo::default(),
        };
        for j in 0..m {
            a.u0[j] = u0[j].clamp(a.umin[j], a.umax[j]);
        }
        a.wrench0 = probe.wrench(&a.u0);
        let mut u = a.u0.clone();
        // Ω² or Ω: Ω² unless the linear-in-Ω model predicts a 10 %-of-range step better.
        let l_ref = (ac.inertia.x_axis.x + ac.inertia.y_axis.y + ac.inertia.z_axis.z).max(0.0).sqrt() / ac.mass_kg.sqrt();
        match forced {
            Some(squared) => a.squared.copy_from_slice(squared),
            None => {
                for j in 0..m {
                    if a.squared[j] {
                        a.squared[j] = probe.prefer_squared(&mut u, j, &a, l_ref.max(1e-3));
                    }
                }
            }
        }
        for j in 0..m {
            let s = a.squared[j];
            a.v0[j] = to_v(s, a.u0[j]);
            a.vmin[j] = to_v(s, a.umin[j]);
            a.vmax[j] = to_v(s, a.umax[j]);
            let range = a.vmax[j] - a.vmin[j];
            let weight = options.effector_weight.get(&a.names[j]).copied().unwrap_or(1.0);
            // w_j = weight / range²: W⁻¹ = range² / weight (a fixed effector, range 0, gets
            // W⁻¹ = 0 and never moves).
            a.w_inv[j] = if range > 0.0 { range * range / weight } else { 0.0 };
            a.b[j] = probe.column(&mut u, j, s, a.umin[j], a.umax[j]);
            // ∂W/∂u = ∂W/∂v · dv/du, dv/du = 2|Ω| for Ω² variables.
            let dvdu = if s { 2.0 * a.u0[j].abs() } else { 1.0 };
            for i in 0..6 {
                a.b_u[j][i] = a.b[j][i] * dvdu;
            }
        }
        if a.b.iter().chain(std::iter::once(&a.wrench0)).flatten().any(|v| !v.is_finite()) {
            return Err(design("the effectiveness matrix at the trim point is not finite"));
        }
        for i in 0..6 {
            a.authority[i] = (0..m).map(|j| a.b[j][i] * a.b[j][i] * a.w_inv[j]).sum::<f64>().sqrt();
        }
        let top = a.authority.iter().cloned().fold(0.0, f64::max);
        if top <= 0.0 {
            return Err(design("no effector changes the wrench at the trim point"));
        }
        for v in a.authority.iter_mut() {
            if *v < AXIS_TOL * top {
                *v = 0.0;
            }
        }
        a.update_q();
        if options.method == AllocationMethod::Mixer {
            let table = mixer_table(ac, &options.mixer_mode)?;
            a.mix_cols = vec![[0.0; 6]; table.controls.len()];
            a.mix_c = vec![0.0; table.controls.len()];
            a.mixer = Some(table);
        }
        Ok(a)
    }

    fn update_q(&mut self) {
        for i in 0..6 {
            self.q[i] = if self.authority[i] > 0.0 { self.priority[i] / self.authority[i] } else { 0.0 };
        }
    }

    /// Sets the axis priorities of (Fx, Fy, Fz, L, M, N) (`ControlDemand.axis_weight`);
    /// all zero (or any negative or non-finite) restores the defaults of the options.
    pub fn set_axis_priority(&mut self, priority: [f64; 6]) {
        let valid = priority.iter().all(|p| p.is_finite() && *p >= 0.0) && priority.iter().any(|p| *p > 0.0);
        let p = if valid { priority } else { self.default_priority };
        if p != self.priority {
            self.priority = p;
            self.update_q();
        }
    }

    /// The allocation variables of each effector (true: Ω²), as
    /// [`Allocator::with_variables`] takes them.
    pub fn variables(&self) -> &[bool] {
        &self.squared
    }

    /// Makes this allocator the linear interpolation `(1 − t)·lo + t·hi` of two allocators of
    /// the same aircraft, options and allocation variables (built by
    /// [`Allocator::with_variables`]): trim effectors, trim wrench and effectiveness columns
    /// are interpolated, the axis authorities recomputed from the interpolated columns, the
    /// limits kept, the weights interpolated geometrically where they differ (scheduled
    /// weights, [`crate::schedule`]). The kept decompositions are dropped (the
    /// columns changed); the priorities set by [`Allocator::set_axis_priority`] stay. No heap
    /// allocation. False (and nothing changed) when the three do not match in size or
    /// variables.
    pub fn interpolate(&mut self, lo: &Allocator, hi: &Allocator, t: f64) -> bool {
        let m = self.u0.len();
        if lo.u0.len() != m || hi.u0.len() != m || lo.squared != self.squared || hi.squared != self.squared || !t.is_finite() {
            return false;
        }
        let mix = |a: f64, b: f64| a + t * (b - a);
        for j in 0..m {
            self.u0[j] = mix(lo.u0[j], hi.u0[j]).clamp(self.umin[j], self.umax[j]);
            self.v0[j] = to_v(self.squared[j], self.u0[j]);
            // Weights scheduled on the grid (`[schedule] effector_weights`): geometric
            // between the points; equal ones copied (the weights of an unscheduled grid).
            self.w_inv[j] = if lo.w_inv[j] != hi.w_inv[j] && lo.w_inv[j] > 0.0 && hi.w_inv[j] > 0.0 {
                lo.w_inv[j] * (hi.w_inv[j] / lo.w_inv[j]).powf(t)
            } else {
                lo.w_inv[j]
            };
            for i in 0..6 {
                self.b[j][i] = mix(lo.b[j][i], hi.b[j][i]);
                self.b_u[j][i] = mix(lo.b_u[j][i], hi.b_u[j][i]);
            }
        }
        for i in 0..6 {
            self.wrench0[i] = mix(lo.wrench0[i], hi.wrench0[i]);
            self.authority[i] = (0..m).map(|j| self.b[j][i] * self.b[j][i] * self.w_inv[j]).sum::<f64>().sqrt();
        }
        let top = self.authority.iter().cloned().fold(0.0, f64::max);
        for v in self.authority.iter_mut() {
            if *v < AXIS_TOL * top {
                *v = 0.0;
            }
        }
        self.update_q();
        self.decompositions.clear();
        true
    }

    /// Number of effectors.
    pub fn n_effectors(&self) -> usize {
        self.u0.len()
    }

    /// The trim (preferred) effector values, SI.
    pub fn trim_effectors(&self) -> &[f64] {
        &self.u0
    }

    /// The wrench at the trim point (Fx, Fy, Fz, L, M, N), N and N·m.
    pub fn trim_wrench(&self) -> [f64; 6] {
        self.wrench0
    }

    /// Columns of B = ∂W/∂v (v = Ω² for rotor speeds, see the module doc).
    pub fn effectiveness(&self) -> &[[f64; 6]] {
        &self.b
    }

    /// Columns of ∂W/∂u (per SI unit of each effector).
    pub fn effectiveness_per_unit(&self) -> &[[f64; 6]] {
        &self.b_u
    }

    /// True when effector `j` is allocated in Ω².
    pub fn is_squared(&self, j: usize) -> bool {
        self.squared.get(j).copied().unwrap_or(false)
    }

    /// What the last allocation did.
    pub fn info(&self) -> &AllocationInfo {
        &self.info
    }

    /// The method in use.
    pub fn method(&self) -> AllocationMethod {
        self.method
    }

    /// Effector demands (SI, aircraft order, each within its limits) for a total body
    /// wrench demand (aerodynamic + propulsive, gravity excluded, FRD, about the CG).
    /// `health` has one entry per effector (missing entries are healthy). A non-finite
    /// demand returns the trim values. No heap allocation.
    pub fn allocate(&mut self, force_body: [f64; 3], moment_body: [f64; 3], health: &[EffectorState]) -> &[f64] {
        let m = self.u0.len();
        let demand = [force_body[0], force_body[1], force_body[2], moment_body[0], moment_body[1], moment_body[2]];
        let mut info = AllocationInfo::default();
        // Failed/stuck effectors: fixed at their reported value (trim if not finite).
        let mut dw = [0.0; 6];
        for i in 0..6 {
            dw[i] = demand[i] - self.wrench0[i];
        }
        for j in 0..m {
            let st = health.get(j).copied().unwrap_or(EffectorState::HEALTHY);
            self.free[j] = !st.is_out();
            self.excluded[j] = st.is_out();
            if st.is_out() {
                info.excluded += 1;
                let u = if st.value.is_finite() { st.value.clamp(self.umin[j], self.umax[j]) } else { self.u0[j] };
                self.out[j] = u;
                self.v[j] = to_v(self.squared[j], u);
                let dv = self.v[j] - self.v0[j];
                for i in 0..6 {
                    dw[i] -= self.b[j][i] * dv;
                }
            }
        }
        if demand.iter().any(|d| !d.is_finite()) {
            for j in 0..m {
                if self.free[j] {
                    self.out[j] = self.u0[j];
                    self.v[j] = self.v0[j];
                }
            }
            info.fallback = true;
            info.predicted = self.predict();
            self.info = info;
            return &self.out;
        }
        match self.method {
            AllocationMethod::PseudoInverse => self.redistributed(&dw, &mut info),
            AllocationMethod::Mixer => self.mix(&dw, &mut info),
        }
        info.predicted = self.predict();
        info.shortfall = (0..6)
            .filter(|&i| self.authority[i] > 0.0)
            .map(|i| (info.predicted[i] - demand[i]).abs() / self.authority[i])
            .fold(0.0, f64::max);
        self.info = info;
        &self.out
    }

    /// W₀ + B·(v − v₀) at the current `v`.
    fn predict(&self) -> [f64; 6] {
        let mut w = self.wrench0;
        for j in 0..self.v.len() {
            let dv = self.v[j] - self.v0[j];
            for i in 0..6 {
                w[i] += self.b[j][i] * dv;
            }
        }
        w
    }

    /// Redistributed weighted pseudo-inverse over the free effectors for `dw` (the demand
    /// change left for them).
    fn redistributed(&mut self, dw: &[f64; 6], info: &mut AllocationInfo) {
        let m = self.u0.len();
        let mut rem = *dw;
        loop {
            info.iterations += 1;
            let eig = self.decompositions.get(&self.free, &self.q, || normal_matrix(&self.b, &self.w_inv, &self.free, &self.q));
            let y = pseudo_inverse_apply(eig, &self.q, &rem);
            let mut any = false;
            for j in 0..m {
                if !self.free[j] {
                    continue;
                }
                let dv = self.w_inv[j] * dot_q(&self.b[j], &self.q, &y);
                self.v[j] = self.v0[j] + dv;
                if self.beyond_limits(j) {
                    any = true;
                }
            }
            if !any {
                break;
            }
            // Clamp every saturated effector, remove it, subtract its contribution.
            let mut free_left = 0;
            for j in 0..m {
                if !self.free[j] {
                    continue;
                }
                if self.beyond_limits(j) {
                    self.v[j] = self.v[j].clamp(self.vmin[j], self.vmax[j]);
                    self.free[j] = false;
                    info.saturated += 1;
                    let dv = self.v[j] - self.v0[j];
                    for i in 0..6 {
                        rem[i] -= self.b[j][i] * dv;
                    }
                } else {
                    free_left += 1;
                }
            }
            if free_left == 0 {
                break;
            }
            // Reset the remaining free ones to the preferred point before the re-solve.
            for j in 0..m {
                if self.free[j] {
                    self.v[j] = self.v0[j];
                }
            }
        }
        for j in 0..m {
            if self.excluded[j] {
                continue;
            }
            self.v[j] = self.v[j].clamp(self.vmin[j], self.vmax[j]);
            self.out[j] = to_u(self.squared[j], self.v[j]).clamp(self.umin[j], self.umax[j]);
        }
    }

    /// True when effector `j`'s allocated v is outside its limits by more than round-off
    /// (1e-9 of its range): an effector trimmed at a limit (the pusher stopped in hover) is
    /// otherwise pushed past it by 1e-13 by any demand and counted as saturated. Within
    /// the tolerance the final clamp puts it back on the limit.
    fn beyond_limits(&self, j: usize) -> bool {
        let range = self.vmax[j] - self.vmin[j];
        let tol = if range.is_finite() { 1e-9 * range } else { 0.0 };
        self.v[j] > self.vmax[j] + tol || self.v[j] < self.vmin[j] - tol
    }

    /// Mixer: u = u₀ + M·c, c from the (Fz, L, M, N) rows by weighted least squares.
    fn mix(&mut self, dw: &[f64; 6], info: &mut AllocationInfo) {
        let Some(table) = self.mixer.as_ref() else { return };
        let k = table.controls.len();
        let m = self.u0.len();
        for c in 0..k {
            let mut col = [0.0; 6];
            for j in 0..m {
                if self.free[j] {
                    let g = table.gain[j * k + c];
                    for i in 0..6 {
                        col[i] += self.b_u[j][i] * g;
                    }
                }
            }
            self.mix_cols[c] = col;
        }
        // Fz, L, M, N only (a hover mixer has four controls for them).
        let mut q = self.q;
        q[0] = 0.0;
        q[1] = 0.0;
        let mut qn = [0.0; 6];
        for (i, qi) in qn.iter_mut().enumerate().skip(2) {
            *qi = if self.authority[i] > 0.0 { q[i] } else { 0.0 };
        }
        let ones = [1.0; 64];
        let all = [true; 64];
        let kk = k.min(64);
        let y = solve_weighted(&self.mix_cols[..kk], &ones[..kk], &all[..kk], &qn, dw);
        for c in 0..kk {
            self.mix_c[c] = dot_q(&self.mix_cols[c], &qn, &y);
        }
        info.iterations = 1;
        for j in 0..m {
            if !self.free[j] {
                continue;
            }
            let mut u = self.u0[j];
            for c in 0..kk {
                u += table.gain[j * k + c] * self.mix_c[c];
            }
            let clamped = u.clamp(self.umin[j], self.umax[j]);
            if clamped != u {
                info.saturated += 1;
            }
            self.out[j] = clamped;
            self.v[j] = to_v(self.squared[j], clamped);
        }
    }
}

/// Σ_i b_i q_i y_i.
#[inline]
fn dot_q(b: &[f64; 6], q: &[f64; 6], y: &Vector6<f64>) -> f64 {
    (0..6).map(|i| b[i] * q[i] * y[i]).sum()
}

/// y = A⁺·Q·r with A = Σ_{free j} w⁻¹_j (Q b_j)(Q b_j)ᵀ; the allocation is then
/// Δv_j = w⁻¹_j (Q b_j)·y. Stack only (6 × 6 symmetric eigen-decomposition).
fn solve_weighted(cols: &[[f64; 6]], w_inv: &[f64], free: &[bool], q: &[f64; 6], r: &[f64; 6]) -> Vector6<f64> {
    pseudo_inverse_apply(&SymmetricEigen::new(normal_matrix(cols, w_inv, free, q)), q, r)
}

/// A = Σ_{free j} w⁻¹_j (Q b_j)(Q b_j)ᵀ.
fn normal_matrix(cols: &[[f64; 6]], w_inv: &[f64], free: &[bool], q: &[f64; 6]) -> Matrix6<f64> {
    let mut a = Matrix6::<f64>::zeros();
    for ((b, &wi), &f) in cols.iter().zip(w_inv).zip(free) {
        if !f || wi == 0.0 {
            continue;
        }
        let qb = Vector6::from_fn(|i, _| q[i] * b[i]);
        a += qb * qb.transpose() * wi;
    }
    a
}

/// y = A⁺·Q·r from A's eigen-decomposition, eigenvalues below `PINV_TOL` of the largest
/// dropped (the directions no free effector can produce).
fn pseudo_inverse_apply(eig: &SymmetricEigen<f64, nalgebra::U6>, q: &[f64; 6], r: &[f64; 6]) -> Vector6<f64> {
    let qr = Vector6::from_fn(|i, _| q[i] * r[i]);
    let top = eig.eigenvalues.iter().cloned().fold(0.0, f64::max);
    let mut y = Vector6::zeros();
    if top <= 0.0 {
        return y;
    }
    for k in 0..6 {
        let l = eig.eigenvalues[k];
        if l > PINV_TOL * top {
            let e = eig.eigenvectors.column(k);
            y += e * (e.dot(&qr) / l);
        }
    }
    y
}

/// The SI mixer table of `mode`.
fn mixer_table(ac: &Aircraft, mode: &str) -> Result<MixerTable, ControlError> {
    let mixers = &ac.description.mixers;
    let Some(table) = mixers.get(mode) else {
        let known: Vec<&str> = mixers.keys().map(String::as_str).collect();
        return Err(design(format!("mixer mode `{mode}` is not in the aircraft file (it has: {})", known.join(", "))));
    };
    let controls: Vec<String> = match MIXER_MODES.iter().find(|(name, _)| *name == mode) {
        Some((_, names)) => names.iter().filter(|n| table.contains_key(**n)).map(|n| n.to_string()).collect(),
        None => table.keys().cloned().collect(),
    };
    if controls.is_empty() || controls.len() > 64 {
        return Err(design(format!("mixer mode `{mode}` has {} controls (1 to 64)", controls.len())));
    }
    let m = ac.n_effectors();
    let k = controls.len();
    let mut gain = vec![0.0; m * k];
    for (c, control) in controls.iter().enumerate() {
        for (name, g) in &table[control.as_str()] {
            let j = ac.effector_index(name).ok_or_else(|| design(format!("mixer {mode}.{control}: no effector `{name}`")))?;
            gain[j * k + c] = ac.effectors[j].to_si(*g);
        }
    }
    Ok(MixerTable { controls, gain })
}

#[cfg(test)]
mod tests {
    use super::*;
    use vtol_dynamics::model::ActuatorMode;
    use vtol_dynamics::trim::{trim, FlightCondition, TrimOptions, TrimResult};

    fn load(file: &str) -> Aircraft {
        crate::aircraft::example(file, ActuatorMode::External).aircraft
    }

    fn hover(ac: &Aircraft) -> TrimResult {
        trim(ac, &FlightCondition::level(0.0), &Environment::default(), &TrimOptions::default()).expect("hover trim")
    }

    /// The engine's wrench at the allocated values (the truth the linear model aims at).
    fn actual(ac: &Aircraft, x: &[f64], u: &[f64]) -> [f64; 6] {
        wrench(ac, &x[..RIGID_STATES], u, &Environment::default(), &mut Diagnostics::new(ac))
    }

    fn within_limits(ac: &Aircraft, u: &[f64]) {
        for (e, v) in ac.effectors.iter().zip(u) {
            assert!(v.is_finite() && *v >= e.min && *v <= e.max, "{} = {v} outside [{}, {}]", e.name, e.min, e.max);
        }
    }

    /// Largest |a − b| per axis in units of the axis authority (controllable axes only).
    fn error_in_authority(a: &Allocator, x: &[f64; 6], y: &[f64; 6]) -> f64 {
        (0..6).filter(|&i| a.authority[i] > 0.0).map(|i| (x[i] - y[i]).abs() / a.authority[i]).fold(0.0, f64::max)
    }

    fn split(w: &[f64; 6]) -> ([f64; 3], [f64; 3]) {
        ([w[0], w[1], w[2]], [w[3], w[4], w[5]])
    }

    fn healthy(ac: &Aircraft) -> Vec<EffectorState> {
        vec![EffectorState::HEALTHY; ac.n_effectors()]
    }

    #[test]
    fn reused_decompositions_give_the_allocation_computed_afresh_bit_for_bit() {
        let ac = load("lift_cruise.toml");
        let t = hover(&ac);
        let mut reusing = Allocator::new(&ac, &t.state, &t.effectors, &AllocationOptions::default()).unwrap();
        let mut fresh = reusing.clone();
        let w0 = reusing.trim_wrench();
        let mut failed = healthy(&ac);
        let mut saturating_steps = 0;
        // Demands from small to saturating (several redistribution rounds), repeated, with
        // an engine out half way and the axis weights changed: every free set and weight
        // set meets both a reused and a new decomposition.
        for step in 0..60 {
            let scale = [0.01, 0.3, 0.6, 0.05][step % 4];
            let mut d = w0;
            d[3] += scale * reusing.authority[3];
            d[4] -= 0.5 * scale * reusing.authority[4];
            if step == 30 {
                failed[0] = EffectorState { health: EffectorHealth::Failed, value: 0.0 };
            }
            if step == 45 {
                reusing.set_axis_priority([1.0, 1.0, 2.0, 1.0, 1.0, 0.5]);
                fresh.set_axis_priority([1.0, 1.0, 2.0, 1.0, 1.0, 0.5]);
            }
            let (f, m) = split(&d);
            fresh.decompositions = Decompositions::new(ac.n_effectors());
            let a = reusing.allocate(f, m, &failed).to_vec();
            let b = fresh.allocate(f, m, &failed).to_vec();
            assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()), "step {step}: {a:?} vs {b:?}");
            assert_eq!(reusing.info().saturated, fresh.info().saturated, "step {step}");
            saturating_steps += usize::from(fresh.info().iterations > 1);
        }
        assert!(saturating_steps >= 10, "only {saturating_steps} steps redistributed");
    }

    #[test]
    fn small_demand_is_reproduced_lift_cruise() {
        let ac = load("lift_cruise.toml");
        let t = hover(&ac);
        let mut a = Allocator::new(&ac, &t.state, &t.effectors, &AllocationOptions::default()).unwrap();
        // Trim wrench: −weight on Fz, the rest ~0 (the trim residual is < 1e-8).
        let w0 = a.trim_wrench();
        let weight = ac.mass_kg * vtol_dynamics::atmosphere::G0;
        assert!((w0[2] + weight).abs() < 1e-6 * weight, "trim Fz {} vs weight {weight}", w0[2]);
        // 2 % of each controllable axis's authority on Fz, L, M, N at once.
        let mut d = w0;
        for (i, s) in [(2, -0.02), (3, 0.02), (4, -0.02), (5, 0.02)] {
            d[i] += s * a.authority[i];
        }
        let (f, m) = split(&d);
        let u = a.allocate(f, m, &healthy(&ac)).to_vec();
        within_limits(&ac, &u);
        let info = *a.info();
        assert_eq!(info.saturated, 0);
        // The linear model meets the demand to round-off.
        assert!(info.shortfall < 1e-9, "shortfall {}", info.shortfall);
        // The engine at u: the only error is the model's curvature (second order in the
        // 2 % step, ~ (0.02)^2 of the authority at most): allow 1e-3 of the authority.
        let w = actual(&ac, &t.state, &u);
        let err = error_in_authority(&a, &w, &d);
        eprintln!("lift_cruise 2 % demand: engine error {err:.2e} of the axis authority");
        assert!(err < 1e-3, "engine wrench error {err:.3e} of authority; {w:?} vs {d:?}");
    }

    #[test]
    fn small_demand_in_cruise_and_actuator_mode_independence() {
        let ac = load("lift_cruise.toml");
        let fc = FlightCondition::level(55.0);
        let t = trim(&ac, &fc, &Environment::default(), &TrimOptions::default()).expect("cruise trim");
        let mut a = Allocator::new(&ac, &t.state, &t.effectors, &AllocationOptions::default()).unwrap();
        // Surfaces, pusher and lift rotors: 1 % of each axis authority on Fx, Fz and M.
        // (L and N would also drive lift rotors to Ω = 0 exactly, where the rotor model's
        // torque jumps in edgewise flow; see `column`.)
        let mut d = a.trim_wrench();
        for (i, s) in [(0, 0.01), (2, -0.01), (4, -0.01)] {
            d[i] += s * a.authority[i];
        }
        let (f, m) = split(&d);
        let u = a.allocate(f, m, &healthy(&ac)).to_vec();
        within_limits(&ac, &u);
        assert!(a.info().shortfall < 1e-6, "{:?}", a.info());
        // Against the engine: observed 1.6e-3 of the yaw authority, and it is not the
        // linearisation: some lift rotors end at their 0 limit, where the rotor model's
        // torque jumps by ~18.6 N·m each in edgewise flow (≈ −50 N·m for three). Allow 3e-3.
        let err = error_in_authority(&a, &actual(&ac, &t.state, &u), &d);
        eprintln!("lift_cruise 55 m/s, 1 % demand: engine error {err:.2e} of the axis authority");
        assert!(err < 3e-3, "{err}");
        // The same trim point with the actuators inside the engine (the state then carries
        // the actuator states, which the allocator ignores): the same B.
        let internal = ac.with_actuator_mode(ActuatorMode::Internal);
        let ti = trim(&internal, &fc, &Environment::default(), &TrimOptions::default()).expect("cruise trim");
        let ai = Allocator::new(&internal, &ti.state, &ti.effectors, &AllocationOptions::default()).unwrap();
        for (bi, be) in ai.effectiveness().iter().zip(a.effectiveness()) {
            for k in 0..6 {
                assert!((bi[k] - be[k]).abs() <= 1e-6 * be[k].abs().max(1e-9 * a.authority[k].max(1.0)), "{bi:?} vs {be:?}");
            }
        }
    }

    #[test]
    fn omega_squared_predicts_a_stopped_rotor_exactly() {
        let ac = load("quadrotor.toml");
        let t = hover(&ac);
        let a = Allocator::new(&ac, &t.state, &t.effectors, &AllocationOptions::default()).unwrap();
        assert!(a.is_squared(0));
        let omega0 = t.effectors[0];
        let thrust0 = t.rotors[0].thrust_n;
        // Ω² column: −B·Ω₀² is the thrust lost by stopping the rotor (|Fz| of the rotor).
        let lost_sq = a.effectiveness()[0][2] * omega0 * omega0;
        // Ω column (dT/dΩ · Ω₀): twice as much.
        let lost_lin = a.effectiveness_per_unit()[0][2] * omega0;
        assert!((lost_sq + thrust0).abs() < 1e-6 * thrust0, "{lost_sq} vs {thrust0}");
        assert!((lost_lin + 2.0 * thrust0).abs() < 1e-6 * thrust0, "{lost_lin} vs 2 x {thrust0}");
    }

    #[test]
    fn saturation_is_redistributed() {
        let ac = load("lift_cruise.toml");
        let t = hover(&ac);
        let mut a = Allocator::new(&ac, &t.state, &t.effectors, &AllocationOptions::default()).unwrap();
        let w0 = a.trim_wrench();
        // A roll moment large enough that the plain pseudo-inverse drives rotors past
        // their limits, small enough that the other rotors can still make it up.
        let mut d = w0;
        // (Hover at 1270 rpm of 1650: at half the roll authority the outer rotors of one
        // side would exceed 1650 rpm; the inner ones still have room.)
        d[3] += 0.5 * a.authority[3];
        // The unredistributed solution, for comparison: one solve, then clamp.
        let mut dw = [0.0; 6];
        for i in 0..6 {
            dw[i] = d[i] - w0[i];
        }
        let all = vec![true; ac.n_effectors()];
        let y = solve_weighted(&a.b, &a.w_inv, &all, &a.q, &dw);
        let plain: Vec<f64> = (0..ac.n_effectors()).map(|j| a.v0[j] + a.w_inv[j] * dot_q(&a.b[j], &a.q, &y)).collect();
        let over = (0..ac.n_effectors()).filter(|&j| plain[j] > a.vmax[j] || plain[j] < a.vmin[j]).count();
        assert!(over > 0, "the test demand must saturate the plain pseudo-inverse");
        let mut clamped_pred = w0;
        for j in 0..ac.n_effectors() {
            let dv = plain[j].clamp(a.vmin[j], a.vmax[j]) - a.v0[j];
            for i in 0..6 {
                clamped_pred[i] += a.b[j][i] * dv;
            }
        }
        let clamped_err = error_in_authority(&a, &clamped_pred, &d);

        let (f, m) = split(&d);
        let u = a.allocate(f, m, &healthy(&ac)).to_vec();
        within_limits(&ac, &u);
        let info = *a.info();
        assert!(info.saturated > 0 && info.iterations > 1, "{info:?}");
        assert!(info.shortfall < 1e-9, "redistribution should meet the demand: {info:?}");
        assert!(clamped_err > 1e-3, "clamping alone should miss: {clamped_err}");
        let at_limit = (0..ac.n_effectors()).filter(|&j| u[j] == ac.effectors[j].max || u[j] == ac.effectors[j].min).count();
        assert!(at_limit > 0);
        // Against the engine: the hover wrench is linear in Ω² (observed error ~1e-12 of
        // the authority); allow 1e-3 for the performance model's departure from it.
        let err = error_in_authority(&a, &actual(&ac, &t.state, &u), &d);
        eprintln!("saturation: {} clamped, plain-clamp error {clamped_err:.3e}, engine error {err:.2e}", info.saturated);
        assert!(err < 1e-3, "engine error {err:.3e}");
    }

    #[test]
    fn failed_lift_rotor_is_excluded_and_hover_kept() {
        let ac = load("lift_cruise.toml");
        assert_eq!(ac.n_effectors(), 17);
        let t = hover(&ac);
        let mut a = Allocator::new(&ac, &t.state, &t.effectors, &AllocationOptions::default()).unwrap();
        let j3 = ac.effector_index("lift_3").unwrap();
        let mut h = healthy(&ac);
        h[j3] = EffectorState { health: EffectorHealth::Failed, value: 0.0 };
        let w0 = a.trim_wrench();
        let (f, m) = split(&w0);
        let u = a.allocate(f, m, &h).to_vec();
        within_limits(&ac, &u);
        assert_eq!(u[j3], 0.0, "the failed rotor is never commanded");
        let info = *a.info();
        assert_eq!(info.excluded, 1);
        // The others make up for it: some speed up.
        assert!((0..12).any(|j| j != j3 && u[j] > t.effectors[j] * 1.01));
        let w = actual(&ac, &t.state, &u);
        let weight = ac.mass_kg * vtol_dynamics::atmosphere::G0;
        // Fz within 2 % of the weight, moments within 2 % of weight x 1 m, against the
        // engine (in Ω² the hover wrench is linear; the rest is the performance model's
        // departure from Ω² scaling).
        let fz_err = (w[2] - w0[2]).abs() / weight;
        let m_err = (3..6).map(|i| (w[i] - w0[i]).abs()).fold(0.0, f64::max) / weight;
        eprintln!("lift_3 failed: u = {:?}", u.iter().map(|v| (v * 30.0 / std::f64::consts::PI).round()).collect::<Vec<_>>());
        eprintln!(
            "lift_3 failed: Fz error {:.3} %, moment error {:.3} % of W x 1 m, {} saturated",
            fz_err * 100.0,
            m_err * 100.0,
            info.saturated
        );
        assert!(fz_err < 0.02 && m_err < 0.02, "{w:?} vs {w0:?}");
        // Stuck: held at its value (here the trim value + 100 rpm), still excluded.
        h[j3] = EffectorState { health: EffectorHealth::Stuck, value: t.effectors[j3] + 10.0 };
        let u = a.allocate(f, m, &h).to_vec();
        assert_eq!(u[j3], t.effectors[j3] + 10.0);
    }

    #[test]
    fn unattainable_demand_follows_the_axis_priorities() {
        let ac = load("lift_cruise.toml");
        let t = hover(&ac);
        let mut a = Allocator::new(&ac, &t.state, &t.effectors, &AllocationOptions::default()).unwrap();
        let w0 = a.trim_wrench();
        // Roll at 0.8 of its authority with a 10 % Fz change: beyond what the rotors can
        // give together (the roll alone leaves a 0.22 shortfall).
        let mut d = w0;
        d[2] -= 0.1 * a.authority[2];
        d[3] += 0.8 * a.authority[3];
        let (f, m) = split(&d);
        let h = healthy(&ac);
        let err = |a: &Allocator, i: usize| (a.info().predicted[i] - d[i]).abs() / a.authority[i];
        // Roll given the lowest priority: Fz, M and N are kept, the roll is what is short.
        a.set_axis_priority([0.01, 0.01, 1.0, 1e-3, 1.0, 1.0]);
        let u = a.allocate(f, m, &h).to_vec();
        within_limits(&ac, &u);
        let (fz_lo, l_lo) = (err(&a, 2), err(&a, 3));
        // Fz given the lowest priority instead: now the roll comes first.
        a.set_axis_priority([0.01, 0.01, 1e-3, 1.0, 1.0, 1.0]);
        let u = a.allocate(f, m, &h).to_vec();
        within_limits(&ac, &u);
        let (fz_hi, l_hi) = (err(&a, 2), err(&a, 3));
        eprintln!("priorities: roll last -> Fz err {fz_lo:.3}, L err {l_lo:.3}; Fz last -> Fz err {fz_hi:.3}, L err {l_hi:.3}");
        assert!(a.info().shortfall > 1e-3, "the demand must be unattainable");
        assert!(fz_lo < fz_hi && l_hi < l_lo, "priorities must move the shortfall");
        // The first-priority axis is met (to 1 % of its authority) in each case.
        assert!(fz_lo < 0.01 && l_hi < 0.01);
        // All zero restores the defaults.
        a.set_axis_priority([0.0; 6]);
        assert_eq!(a.priority, DEFAULT_AXIS_PRIORITY);
    }

    #[test]
    fn mixer_reproduces_fz_l_m_n_quadrotor() {
        let ac = load("quadrotor.toml");
        let t = hover(&ac);
        let options = AllocationOptions { method: AllocationMethod::Mixer, ..Default::default() };
        let mut a = Allocator::new(&ac, &t.state, &t.effectors, &options).unwrap();
        let w0 = a.trim_wrench();
        for (axis, s) in [(2, -0.03), (3, 0.03), (4, -0.03), (5, 0.03)] {
            let mut d = w0;
            d[axis] += s * a.authority[axis];
            let (f, m) = split(&d);
            let u = a.allocate(f, m, &healthy(&ac)).to_vec();
            within_limits(&ac, &u);
            let info = *a.info();
            // Four mixer controls for four axes, but mixers are linear in Ω while the wrench
            // is linear in Ω²: the miss is the (ΔΩ)² term the Ω² model sees and the
            // Ω-linear solve ignores, second order in the 3 % step (observed 3.0e-4 of the
            // authority on each axis, in the model and the engine alike); allow 3e-3.
            let err = error_in_authority(&a, &actual(&ac, &t.state, &u), &d);
            eprintln!("mixer axis {axis}: engine error {err:.2e} of authority");
            assert!(info.shortfall < 3e-3, "axis {axis}: {info:?}");
            assert!(err < 3e-3, "axis {axis}: {err}");
        }
    }

    #[test]
    fn mixer_excludes_a_failed_motor_but_cannot_redistribute() {
        let ac = load("lift_cruise.toml");
        let t = hover(&ac);
        let j3 = ac.effector_index("lift_3").unwrap();
        let mut h = healthy(&ac);
        h[j3] = EffectorState { health: EffectorHealth::Failed, value: 0.0 };
        let mut shortfall = Vec::new();
        for method in [AllocationMethod::Mixer, AllocationMethod::PseudoInverse] {
            let options = AllocationOptions { method, ..Default::default() };
            let mut a = Allocator::new(&ac, &t.state, &t.effectors, &options).unwrap();
            let (f, m) = split(&a.trim_wrench());
            let u = a.allocate(f, m, &h).to_vec();
            within_limits(&ac, &u);
            assert_eq!(u[j3], 0.0);
            assert_eq!(a.info().excluded, 1);
            eprintln!("{method:?}, lift_3 failed: {:?}", a.info());
            shortfall.push(a.info().shortfall);
        }
        // The mixer's four fixed patterns saturate and are only clamped (observed shortfall
        // 0.19 of an axis authority); the redistributed pseudo-inverse meets the demand.
        assert!(shortfall[0] > 0.01 && shortfall[1] < 1e-9, "{shortfall:?}");
    }

    #[test]
    fn pseudo_inverse_matches_mixer_demands_on_quadrotor() {
        let ac = load("quadrotor.toml");
        let t = hover(&ac);
        let mut a = Allocator::new(&ac, &t.state, &t.effectors, &AllocationOptions::default()).unwrap();
        // Fx and Fy are not controllable in hover: zero authority, dropped.
        assert_eq!(a.authority[0], 0.0);
        assert_eq!(a.authority[1], 0.0);
        let mut d = a.trim_wrench();
        d[0] += 1.0; // unattainable Fx: ignored, the rest met
        d[5] += 0.05 * a.authority[5];
        let (f, m) = split(&d);
        let u = a.allocate(f, m, &healthy(&ac)).to_vec();
        within_limits(&ac, &u);
        let p = a.info().predicted;
        for i in 2..6 {
            assert!((p[i] - d[i]).abs() < 1e-9 * a.authority[i], "axis {i}");
        }
    }

    #[test]
    fn non_finite_demand_gives_the_trim() {
        let ac = load("lift_cruise.toml");
        let t = hover(&ac);
        for method in [AllocationMethod::PseudoInverse, AllocationMethod::Mixer] {
            let options = AllocationOptions { method, ..Default::default() };
            let mut a = Allocator::new(&ac, &t.state, &t.effectors, &options).unwrap();
            let u0 = a.trim_effectors().to_vec();
            for (f, m) in [
                ([f64::NAN, 0.0, -1000.0], [0.0; 3]),
                ([0.0; 3], [0.0, f64::INFINITY, 0.0]),
                ([0.0, f64::NEG_INFINITY, 0.0], [f64::NAN; 3]),
            ] {
                let u = a.allocate(f, m, &healthy(&ac)).to_vec();
                assert_eq!(u, u0, "{method:?}");
                assert!(a.info().fallback);
            }
            // A finite demand afterwards works again.
            let (f, m) = split(&a.trim_wrench());
            let u = a.allocate(f, m, &healthy(&ac)).to_vec();
            assert!(u.iter().all(|v| v.is_finite()) && !a.info().fallback);
        }
    }

    #[test]
    fn bad_trim_and_options_are_errors() {
        let ac = load("quadrotor.toml");
        let t = hover(&ac);
        let o = AllocationOptions::default();
        assert!(Allocator::new(&ac, &t.state[..5], &t.effectors, &o).is_err());
        assert!(Allocator::new(&ac, &t.state, &t.effectors[..3], &o).is_err());
        let mut x = t.state.clone();
        x[3] = f64::NAN;
        assert!(Allocator::new(&ac, &x, &t.effectors, &o).is_err());
        let bad_mode = AllocationOptions { method: AllocationMethod::Mixer, mixer_mode: "nope".into(), ..Default::default() };
        assert!(Allocator::new(&ac, &t.state, &t.effectors, &bad_mode).is_err());
        let mut bad_weight = AllocationOptions::default();
        bad_weight.effector_weight.insert("motor_9".into(), 1.0);
        assert!(Allocator::new(&ac, &t.state, &t.effectors, &bad_weight).is_err());
    }

    /// Cost of one allocation (printed, never asserted): `cargo test --release -p
    /// vtol-bridges --lib allocation::allocator::tests::allocate_cost -- --nocapture`.
    #[test]
    fn allocate_cost() {
        let ac = load("lift_cruise.toml");
        let t = hover(&ac);
        let mut a = Allocator::new(&ac, &t.state, &t.effectors, &AllocationOptions::default()).unwrap();
        let mut h = healthy(&ac);
        let w0 = a.trim_wrench();
        let cases: [(&str, f64, bool); 3] = [("nominal", 0.02, false), ("saturating", 0.5, false), ("lift_3 failed", 0.0, true)];
        for (name, roll, failed) in cases {
            h[2] = if failed { EffectorState { health: EffectorHealth::Failed, value: 0.0 } } else { EffectorState::HEALTHY };
            let mut d = w0;
            d[3] += roll * a.authority[3];
            let (f, m) = split(&d);
            let n = 20_000;
            let start = std::time::Instant::now();
            let mut sink = 0.0;
            for i in 0..n {
                let mut f = f;
                f[2] += (i % 7) as f64 * 1e-3;
                sink += a.allocate(f, m, &h)[0];
            }
            let per = start.elapsed().as_secs_f64() / n as f64;
            eprintln!(
                "allocate ({name}, 17 effectors): {:.2} us per call ({} solves){}",
                per * 1e6,
                a.info().iterations,
                if sink.is_finite() { "" } else { "!" }
            );
        }
    }
}
