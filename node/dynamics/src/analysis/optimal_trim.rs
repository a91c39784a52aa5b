//! Optimal trim of over-actuated aircraft (paper section 6): among all trims, the one that
//! minimises a criterion (total power, maximum rotor thrust, maximum rotor torque, or a
//! weighted sum), within the effector and attitude limits, with the trim residual held
//! within a tolerance p.
//!
//! # The paper's method ([`Method::Kernel`])
//! Near a trim the dynamics are linear, ẋ ≈ A·x + B·u (paper eq. 2), so every change of
//! the unknowns inside the kernel of the trim Jacobian J = ∂F/∂z (the control matrix B
//! extended by the attitude columns) keeps the accelerations zero to first order: the
//! search runs in that kernel, inside a "tube" |F| ≤ p. Each iteration:
//! 1. J and the criterion gradient g by central differences (one-sided at a limit); a
//!    column that moves only a few elements (a rotor speed, a control surface) recomputes
//!    only their wrenches, exactly as a whole evaluation would (`space.rs`, `partial`);
//! 2. the active limits join J as equality rows, and a limit whose multiplier has the
//!    wrong sign is released; the steepest descent direction is −P·g, P the projector on
//!    the kernel of [J; active limits]. When every active limit bounds one unknown (the
//!    all-effectors space), that kernel is the kernel of J restricted to the free unknowns,
//!    and one thin SVD of that 7 × |free| block gives P, the multipliers and the
//!    corrections below (`Split`); other spaces (mixers) take the general SVDs;
//! 3. a line search along it (expansion by doubling, dichotomy by thirds, then one
//!    quadratic interpolation), first trial at twice the previous iteration's accepted
//!    step (at most h), each trial point brought back into the tube by chord Newton
//!    corrections with the iteration's J;
//! 4. when the gradient step gives nothing, the exploratory directions: ± every kernel
//!    basis vector at the current step size, the best one followed by a line search;
//! 5. when neither improves, the step size shrinks; at its floor the next "funnel" stage
//!    starts with a smaller p (and, for the max criteria, a sharper smooth maximum).
//!
//! After the multi-start, the power search restarts from the best optimum with its step
//! sizes reset while that gains (a search that stalled in the flat landscape descends
//! again), and the reference SQP, started there, polishes it for every criterion: power
//! trims on the 17-effector Lift+Cruise reach optima 0.1–0.2 % lower at 30–38 m/s and
//! 0.7 % at 68 m/s, and no longer end above the SQP's own optimum (they did by 1.7e-4 at
//! 60 m/s once the local differences changed the round-off: the search is sensitive to it).
//!
//! The max criteria are not differentiable where two rotors share the maximum: the
//! gradient stages use the p-norm (Σ cᵢᵏ)^(1/k), which tends to the maximum as k grows
//! (k = 8, then 32; (Σ cᵢᵏ)^(1/k) exceeds max cᵢ by at most n^(1/k) − 1, 8 % for 12 rotors
//! at k = 32). The reported value is the exact maximum. The funnel's last stage for them is
//! the reference SQP's exact epigraph form, started at the best kernel optimum (with
//! second-order corrections): the smooth maximum's minimiser lies within ~ln(n)/k of the
//! minimax one. Sharper smoothing (k = 128, 512, as before) left mirror-image failure cases
//! of a symmetric aircraft up to 4e-4 apart after 600 iterations; the SQP converges onto the
//! minimax point in 5-15 iterations, to the same optimum from k = 32 as from k = 512 (the 12
//! OEI cases of the Lift+Cruise to 7 digits) with a third of the evaluations.
//!
//! Multi-start (the paper's "optional number of multi-starts"): the minimum-norm trim of
//! [`crate::trim`], the trims of the file's mixer strategies (hover, airplane, both) that
//! this search space can represent, and trims nearest random references. The best local
//! optimum wins. Because every start is a trim of the space and the search only accepts
//! improvements, the result is never worse than any of them. The starts run best first,
//! duplicates once (within 1e-6 in every scaled unknown, the trims' own convergence: in
//! hover every strategy finds the same trim), and a start that is
//! more than 10 % above the best optimum so far and closing the gap too slowly to catch up
//! is abandoned (`PRUNE_*`: on the 17-effector Lift+Cruise the hover-mixer start in
//! cruise took half of all evaluations to reach a local optimum 50 % above the best).
//!
//! # Reference optimiser ([`Method::Sqp`])
//! A general SQP (see `analysis::sqp`) whose quadratic subproblems are solved by the
//! Clarabel interior-point solver: the max criteria become the smooth epigraph problem
//! min s s.t. cᵢ(z) ≤ s, so it needs no smoothing.

use nalgebra::{DMatrix, DVector, SVD};

use super::space::TrimSpace;
use crate::dynamics::Environment;
use crate::model::Aircraft;
use crate::rotor::RotorOutput;
use crate::trim::{trim, FlightCondition, TrimControls, TrimError, TrimOptions, TrimResult};

/// What the optimal trim minimises.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Criterion {
    /// Sum of the rotor shaft powers.
    Power,
    /// Largest rotor thrust (the failure case's sizing criterion, paper section 10).
    MaxThrust,
    /// Largest |rotor torque| (motor sizing).
    MaxTorque,
    /// w_P·P/P₀ + w_T·T_max/T₀ + w_Q·Q_max/Q₀, each term normalised by its value at the
    /// minimum-norm trim.
    Weighted { power: f64, max_thrust: f64, max_torque: f64 },
}

impl Criterion {
    pub fn name(&self) -> &'static str {
        match self {
            Criterion::Power => "power",
            Criterion::MaxThrust => "max rotor thrust",
            Criterion::MaxTorque => "max rotor torque",
            Criterion::Weighted { .. } => "weighted sum",
        }
    }
}

/// Which optimiser.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// The paper's kernel-of-B gradient/exploration search (module doc).
    Kernel,
    /// The reference SQP with Clarabel subproblems.
    Sqp,
}

/// How to optimise.
#[derive(Clone, Debug, PartialEq)]
pub struct OptimalTrimOptions {
    pub criterion: Criterion,
    pub method: Method,
    /// The search space: controls (all effectors or mixers), free roll/pitch, fixed
    /// (e.g. failed) effectors. Its `reference` gives the minimum-norm start.
    pub trim: TrimOptions,
    /// Trim residual tolerance p (norm of the accelerations, m/s² and rad/s²).
    pub residual_tolerance: f64,
    /// Limit of |roll| and |pitch| when free, rad.
    pub max_attitude_rad: f64,
    /// Start also from the trims of the file's mixer strategies.
    pub strategy_starts: bool,
    /// Extra starts from trims nearest random references.
    pub random_starts: usize,
    pub seed: u64,
    /// Iterations per funnel stage (kernel) or in all (SQP), per start.
    pub max_iterations: usize,
}

impl Default for OptimalTrimOptions {
    fn default() -> Self {
        Self {
            criterion: Criterion::Power,
            method: Method::Kernel,
            trim: TrimOptions::default(),
            residual_tolerance: 1e-6,
            max_attitude_rad: 30f64.to_radians(),
            strategy_starts: true,
            random_starts: 0,
            seed: 1,
            max_iterations: 200,
        }
    }
}

/// The optimal trim and how it was found.
#[derive(Clone, Debug, PartialEq)]
pub struct OptimalTrim {
    pub trim: TrimResult,
    /// The criterion at the optimum (W, N, N·m, or dimensionless for the weighted sum).
    pub value: f64,
    /// The criterion at the minimum-norm trim of the same space.
    pub minimum_norm_value: f64,
    pub max_thrust_n: f64,
    pub max_torque_nm: f64,
    /// Norm of the whole trim residual at the optimum (with the climb-angle equation).
    pub residual_norm: f64,
    pub starts: usize,
    /// Whole evaluations of f.
    pub evaluations: usize,
    /// Partial evaluations (a few elements' wrenches: the effector-local differences).
    pub partial_evaluations: usize,
    pub iterations: usize,
    pub method: Method,
}

/// Why an optimal trim failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum OptimalTrimError {
    #[error("optimal trim at {speed_m_s} m/s: no trim to start from: {source}")]
    NoStart { speed_m_s: f64, source: TrimError },
    #[error("optimal trim: {0}")]
    Space(#[from] TrimError),
    #[error("optimal trim: invalid option: {what}")]
    Invalid { what: String },
    #[error("optimal trim at {speed_m_s} m/s: the {method:?} search lost the trim (residual {residual:.3e} > p = {tolerance:.1e})")]
    Lost { speed_m_s: f64, method: Method, residual: f64, tolerance: f64 },
}

// ---------------------------------------------------------------------------------------
// The criterion as terms of maxima.

#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Quantity {
    Power,
    Thrust,
    Torque,
}

/// Σ weight · max(components of quantity) / scale.
#[derive(Clone, Debug)]
pub(crate) struct Terms {
    pub list: Vec<(Quantity, f64, f64)>,
}

pub(crate) fn components(q: Quantity, rotors: &[RotorOutput], out: &mut Vec<f64>) {
    out.clear();
    match q {
        Quantity::Power => out.push(rotors.iter().map(|r| r.power_w).sum()),
        Quantity::Thrust => out.extend(rotors.iter().map(|r| r.thrust_n)),
        Quantity::Torque => out.extend(rotors.iter().map(|r| r.torque_nm.abs())),
    }
}

fn max_of(q: Quantity, rotors: &[RotorOutput]) -> f64 {
    match q {
        Quantity::Power => rotors.iter().map(|r| r.power_w).sum(),
        Quantity::Thrust => rotors.iter().map(|r| r.thrust_n).fold(f64::NEG_INFINITY, f64::max),
        Quantity::Torque => rotors.iter().map(|r| r.torque_nm.abs()).fold(f64::NEG_INFINITY, f64::max),
    }
}

/// max·(Σ (max(c,0)/max)^k)^(1/k): the p-norm, computed without overflow.
fn smooth_max(c: &[f64], k: f64) -> f64 {
    let m = c.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if c.len() == 1 || !k.is_finite() || m <= 0.0 {
        return m;
    }
    m * c.iter().map(|v| (v.max(0.0) / m).powf(k)).sum::<f64>().powf(1.0 / k)
}

impl Terms {
    fn new(criterion: Criterion, reference: &[RotorOutput]) -> Self {
        let scale = |q| max_of(q, reference).abs().max(1e-9);
        let list = match criterion {
            Criterion::Power => vec![(Quantity::Power, 1.0, scale(Quantity::Power))],
            Criterion::MaxThrust => vec![(Quantity::Thrust, 1.0, scale(Quantity::Thrust))],
            Criterion::MaxTorque => vec![(Quantity::Torque, 1.0, scale(Quantity::Torque))],
            Criterion::Weighted { power, max_thrust, max_torque } => {
                [(Quantity::Power, power), (Quantity::Thrust, max_thrust), (Quantity::Torque, max_torque)]
                    .into_iter()
                    .filter(|(_, w)| *w != 0.0)
                    .map(|(q, w)| (q, w, scale(q)))
                    .collect()
            }
        };
        Self { list }
    }

    /// Normalised criterion; `k` infinite for the exact maxima.
    pub fn value(&self, rotors: &[RotorOutput], k: f64, buf: &mut Vec<f64>) -> f64 {
        let mut v = 0.0;
        for &(q, w, s) in &self.list {
            components(q, rotors, buf);
            v += w * smooth_max(buf, k) / s;
        }
        v
    }

    pub fn smooth(&self) -> bool {
        self.list.iter().all(|(q, _, _)| *q == Quantity::Power)
    }

    /// The criterion in its physical unit (undoes the normalisation of a single term).
    fn physical(&self, normalised: f64) -> f64 {
        if self.list.len() == 1 {
            normalised * self.list[0].2
        } else {
            normalised
        }
    }
}

// ---------------------------------------------------------------------------------------
// Linear algebra helpers.

pub(crate) fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

fn svd(a: DMatrix<f64>) -> Option<SVD<f64, nalgebra::Dyn, nalgebra::Dyn>> {
    SVD::try_new(a, true, true, 1e-15, 10_000)
}

/// Orthonormal basis (n × (n − rank)) of the null space of the k×n matrix `a`.
pub(crate) fn null_space(a: &DMatrix<f64>, n: usize) -> DMatrix<f64> {
    let k = a.nrows();
    if k == 0 {
        return DMatrix::identity(n, n);
    }
    let rows = k.max(n);
    let mut padded = DMatrix::zeros(rows, n);
    padded.rows_mut(0, k).copy_from(a);
    // Only V is needed: skipping U saves a third of the decomposition.
    let Some(s) = SVD::try_new(padded, false, true, 1e-15, 10_000) else { return DMatrix::zeros(n, 0) };
    let eps = 1e-10 * s.singular_values.max().max(f64::MIN_POSITIVE);
    let rank = s.singular_values.iter().filter(|v| **v > eps).count();
    let Some(v_t) = s.v_t.as_ref() else { return DMatrix::zeros(n, 0) };
    // v_t is min(rows, n) × n = n × n.
    v_t.rows(rank, n - rank).transpose()
}

/// Pseudo-inverse solve min |a x − b|, minimum norm.
fn lstsq(a: &DMatrix<f64>, b: &DVector<f64>) -> Option<DVector<f64>> {
    if a.nrows() == 0 || a.ncols() == 0 {
        return Some(DVector::zeros(a.ncols()));
    }
    let s = svd(a.clone())?;
    let tol = 1e-10 * s.singular_values.max().max(f64::MIN_POSITIVE);
    s.solve(b, tol).ok()
}

/// Tiny deterministic generator (SplitMix64) for the random starts.
pub(crate) struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed ^ 0x9E37_79B9_7F4A_7C15)
    }
    pub fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
}

// ---------------------------------------------------------------------------------------
// Shared evaluation state of a local search.

/// Central-difference step, scaled units (as the trim's; see `trim::solver`).
const FD_STEP: f64 = 1e-6;
/// Forward-difference step: near the optimum of h·|f''| + ε·|f|/h (ε = 2.2e-16).
const FD_STEP_FORWARD: f64 = 3e-8;
/// Starts closer than this in every scaled unknown are one start (the standard trims
/// converge to about 1e-7 here: the hover strategies' trims differ by 1e-7 to 3e-7).
const DUPLICATE_START: f64 = 1e-6;
/// A limit is active within this distance (scaled units).
const ACTIVE_TOL: f64 = 1e-9;
/// Feasibility slack on the limits (scaled units).
const FEAS_TOL: f64 = 1e-10;

pub(crate) struct Local<'s, 'a> {
    pub space: &'s mut TrimSpace<'a>,
    pub terms: Terms,
    pub f: Vec<f64>,
    pub rotors: Vec<RotorOutput>,
    pub buf: Vec<f64>,
    /// Scratch rotor outputs of the partial evaluations.
    patched: Vec<RotorOutput>,
}

impl<'s, 'a> Local<'s, 'a> {
    pub fn new(space: &'s mut TrimSpace<'a>, terms: Terms) -> Self {
        let m = space.n_eq;
        let nr = space.ac.rotors.len();
        Self { space, terms, f: vec![0.0; m], rotors: vec![RotorOutput::ZERO; nr], buf: Vec::new(), patched: Vec::new() }
    }

    /// F at z into self.f, criterion (exponent k) returned; None if non-finite.
    pub fn eval(&mut self, z: &[f64], k: f64) -> Option<f64> {
        if !self.space.eval(z, &mut self.f, &mut self.rotors) {
            return None;
        }
        let v = self.terms.value(&self.rotors, k, &mut self.buf);
        v.is_finite().then_some(v)
    }

    /// Steps (up, down) for a central difference of unknown j that stays within limits.
    /// `values`: every limit row times z (moving z[j] moves row·z by row[j]·step).
    pub fn fd_steps(&self, values: &[f64], j: usize) -> (f64, f64) {
        let ok = |step: f64| {
            self.space.limits.iter().zip(values).all(|(l, v)| {
                let v = v + l.row[j] * step;
                l.lo - v <= FEAS_TOL && v - l.hi <= FEAS_TOL
            })
        };
        match (ok(FD_STEP), ok(-FD_STEP)) {
            (true, true) | (false, false) => (FD_STEP, FD_STEP),
            (true, false) => (FD_STEP, 0.0),
            (false, true) => (0.0, FD_STEP),
        }
    }

    /// Every limit row times z (for [`Self::fd_steps`]).
    pub fn limit_values(&self, z: &[f64]) -> Vec<f64> {
        self.space.limits.iter().map(|l| l.row.iter().zip(z).map(|(a, b)| a * b).sum()).collect()
    }

    /// J (n_eq × n) and the gradient of the criterion (exponent k) by finite differences:
    /// central (2n evaluations, error O(h²)), or forward (n evaluations, error O(h·f'')
    /// ≈ 3e-8 of the curvature: enough for the Newton corrections of [`Self::restore`],
    /// whose result the tube check verifies; the search's directions stay central: with
    /// forward ones the flat power landscape led some starts to other local optima).
    /// One-sided towards the feasible side at a limit. Leaves self.f = F(z).
    pub fn derivatives(&mut self, z: &[f64], k: f64, central: bool) -> Option<(DMatrix<f64>, Vec<f64>)> {
        let n = z.len();
        let m = self.space.n_eq;
        let v0 = self.eval(z, k)?;
        let f_center = self.f.clone();
        let rotors_center = self.rotors.clone();
        let mut jac = DMatrix::zeros(m, n);
        let mut g = vec![0.0; n];
        let mut zt = z.to_vec();
        let mut fp = vec![0.0; m];
        let values = self.limit_values(z);
        for j in 0..n {
            let (mut up, mut down) = self.fd_steps(&values, j);
            if !central && up > 0.0 {
                down = 0.0;
                up = FD_STEP_FORWARD;
            } else if !central {
                up = 0.0;
                down = FD_STEP_FORWARD;
            }
            if self.space.is_local(j) {
                // Effector-local column: only its elements' wrenches change (space.rs).
                let (vp, wp) = self.partial_value(&mut zt, z, j, up, k)?;
                let (vm, wm) = self.partial_value(&mut zt, z, j, -down, k)?;
                let df = self.space.wrench_to_f(wp.force - wm.force, wp.moment - wm.moment);
                for i in 0..m {
                    jac[(i, j)] = if i < 6 { df[i] / (up + down) } else { 0.0 };
                }
                g[j] = (vp - vm) / (up + down);
                continue;
            }
            let vp = if up > 0.0 {
                zt[j] = z[j] + up;
                let v = self.eval(&zt, k)?;
                fp.copy_from_slice(&self.f);
                v
            } else {
                fp.copy_from_slice(&f_center);
                v0
            };
            let vm = if down > 0.0 {
                zt[j] = z[j] - down;
                self.eval(&zt, k)?
            } else {
                self.f.copy_from_slice(&f_center);
                v0
            };
            zt[j] = z[j];
            for i in 0..m {
                jac[(i, j)] = (fp[i] - self.f[i]) / (up + down);
            }
            g[j] = (vp - vm) / (up + down);
            self.rotors.copy_from_slice(&rotors_center);
        }
        self.f.copy_from_slice(&f_center);
        Some((jac, g))
    }

    /// Criterion and partial wrench ([`TrimSpace::partial`]) at z with z[j] moved by `step`,
    /// the other rotors as at the centre (`self.rotors`, left unchanged).
    fn partial_value(&mut self, zt: &mut [f64], z: &[f64], j: usize, step: f64, k: f64) -> Option<(f64, crate::loads::Wrench)> {
        zt[j] = z[j] + step;
        let mut rotors = std::mem::take(&mut self.patched);
        rotors.clone_from(&self.rotors);
        let w = self.space.partial(zt, j, &mut rotors);
        zt[j] = z[j];
        let v = self.terms.value(&rotors, k, &mut self.buf);
        self.patched = rotors;
        (v.is_finite() && w.is_some_and(|w| w.force.is_finite() && w.moment.is_finite())).then_some((v, w?))
    }

    /// [`Self::partial_value`] with every term's components (c/s) instead of the criterion.
    pub fn partial_components(&mut self, zt: &mut [f64], z: &[f64], j: usize, step: f64) -> Option<(crate::loads::Wrench, Vec<Vec<f64>>)> {
        zt[j] = z[j] + step;
        let mut rotors = std::mem::take(&mut self.patched);
        rotors.clone_from(&self.rotors);
        let w = self.space.partial(zt, j, &mut rotors);
        zt[j] = z[j];
        let mut cs = Vec::with_capacity(self.terms.list.len());
        for &(q, _, s) in &self.terms.list {
            components(q, &rotors, &mut self.buf);
            cs.push(self.buf.iter().map(|v| v / s).collect::<Vec<f64>>());
        }
        self.patched = rotors;
        let w = w.filter(|w| w.force.is_finite() && w.moment.is_finite())?;
        cs.iter().flatten().all(|v| v.is_finite()).then_some((w, cs))
    }

    /// Active limits at z: (limit index, +1 lower / −1 upper).
    pub fn active(&self, z: &[f64]) -> Vec<(usize, f64)> {
        let mut out = Vec::new();
        for (c, l) in self.space.limits.iter().enumerate() {
            let v: f64 = l.row.iter().zip(z).map(|(a, b)| a * b).sum();
            if v - l.lo <= ACTIVE_TOL {
                out.push((c, 1.0));
            } else if l.hi - v <= ACTIVE_TOL {
                out.push((c, -1.0));
            }
        }
        out
    }

    /// Newton corrections until |F| ≤ p (fresh Jacobian each time, minimum-norm steps in the
    /// null space of the active limits). Returns the residual norm reached.
    pub fn restore(&mut self, z: &mut [f64], p: f64, iterations: usize) -> Option<f64> {
        self.eval(z, f64::INFINITY)?;
        for _ in 0..iterations {
            let r = norm(&self.f);
            if r <= p {
                return Some(r);
            }
            let (jac, _) = self.derivatives(z, f64::INFINITY, false)?;
            let active = self.active(z);
            let c = correction(&jac, &self.space.limits, &active, z.len());
            let fv = DVector::from_column_slice(&self.f);
            let dz = &c * fv;
            let mut t = 1.0;
            let z0 = z.to_vec();
            let mut improved = false;
            for _ in 0..20 {
                for j in 0..z.len() {
                    z[j] = z0[j] - t * dz[j];
                }
                if self.space.violation(z) <= FEAS_TOL && self.eval(z, f64::INFINITY).is_some() && norm(&self.f) < r {
                    improved = true;
                    break;
                }
                t *= 0.5;
            }
            if !improved {
                z.copy_from_slice(&z0);
                self.eval(z, f64::INFINITY)?;
                return Some(r);
            }
        }
        Some(norm(&self.f))
    }
}

/// C = N_A (J N_A)⁺: the minimum-norm correction −C·F that zeroes the linearised residual
/// without moving the active limits.
pub(crate) fn correction(jac: &DMatrix<f64>, limits: &[super::space::Limit], active: &[(usize, f64)], n: usize) -> DMatrix<f64> {
    if let Some(f) = Split::new(jac, limits, active, n) {
        return f.correction();
    }
    let ga = DMatrix::from_fn(active.len(), n, |r, j| limits[active[r].0].row[j]);
    let na = null_space(&ga, n);
    if na.ncols() == 0 {
        return DMatrix::zeros(n, jac.nrows());
    }
    let jn = jac * &na;
    let Some(s) = svd(jn) else { return DMatrix::zeros(n, jac.nrows()) };
    let tol = 1e-10 * s.singular_values.max().max(f64::MIN_POSITIVE);
    match s.pseudo_inverse(tol) {
        Ok(pinv) => na * pinv,
        Err(_) => DMatrix::zeros(n, jac.nrows()),
    }
}

/// [J; active limits] factorised once, when every active limit bounds a single unknown
/// (the effector limits of the all-effectors space, the attitude limits): the kernel of the
/// active rows is then the free unknowns F themselves (N_A a selection, exactly
/// orthonormal), and one thin SVD J_F = U Σ Vᵀ (m × |F|, m = 6 or 7) gives the projection
/// on the kernel of J_F, J_F's pseudo-inverse (the correction C) and the active limits'
/// multipliers. It replaces three SVDs of n × n matrices per iteration (the padded null
/// spaces of [J; active] and of the active rows, and the multipliers' least squares), a
/// quarter of all the time before; the same quantities to round-off.
struct Split {
    n: usize,
    m: usize,
    free: Vec<usize>,
    /// (column, coefficient·sign) of each active row.
    fixed: Vec<(usize, f64)>,
    /// Rows of Vᵀ for the nonzero singular values (r × |F|).
    vr: DMatrix<f64>,
    /// Σ⁻¹Uᵀ for the same (r × m).
    su: DMatrix<f64>,
}

impl Split {
    fn new(jac: &DMatrix<f64>, limits: &[super::space::Limit], active: &[(usize, f64)], n: usize) -> Option<Self> {
        let mut is_fixed = vec![false; n];
        let mut fixed = Vec::with_capacity(active.len());
        for &(c, sign) in active {
            let mut nz = limits[c].row.iter().enumerate().filter(|(_, v)| **v != 0.0);
            let (j, &a) = nz.next()?;
            if nz.next().is_some() || is_fixed[j] {
                return None;
            }
            is_fixed[j] = true;
            fixed.push((j, sign * a));
        }
        let free: Vec<usize> = (0..n).filter(|&j| !is_fixed[j]).collect();
        let m = jac.nrows();
        let (vr, su) = if free.is_empty() || m == 0 {
            (DMatrix::zeros(0, free.len()), DMatrix::zeros(0, m))
        } else {
            let jf = DMatrix::from_fn(m, free.len(), |i, k| jac[(i, free[k])]);
            let s = SVD::try_new(jf, true, true, 1e-15, 10_000)?;
            let (u, v_t) = (s.u.as_ref()?, s.v_t.as_ref()?);
            let tol = 1e-10 * s.singular_values.max().max(f64::MIN_POSITIVE);
            let keep: Vec<usize> = (0..s.singular_values.len()).filter(|&i| s.singular_values[i] > tol).collect();
            let vr = DMatrix::from_fn(keep.len(), free.len(), |r, k| v_t[(keep[r], k)]);
            let su = DMatrix::from_fn(keep.len(), m, |r, i| u[(i, keep[r])] / s.singular_values[keep[r]]);
            (vr, su)
        };
        Some(Self { n, m, free, fixed, vr, su })
    }

    /// P·g: g's component in the kernel of [J; active limits].
    fn project(&self, g: &[f64]) -> Vec<f64> {
        let gf = DVector::from_iterator(self.free.len(), self.free.iter().map(|&j| g[j]));
        let pf = &gf - self.vr.transpose() * (&self.vr * &gf);
        let mut out = vec![0.0; self.n];
        for (k, &j) in self.free.iter().enumerate() {
            out[j] = pf[k];
        }
        out
    }

    /// The active limits' multipliers w in g = Jᵀλ + Σ w_r·(sign·row_r) + P·g, λ the
    /// minimum-norm least-squares one of the free unknowns.
    fn multipliers(&self, jac: &DMatrix<f64>, g: &[f64]) -> Vec<f64> {
        let gf = DVector::from_iterator(self.free.len(), self.free.iter().map(|&j| g[j]));
        let lambda = self.su.transpose() * (&self.vr * gf);
        self.fixed.iter().map(|&(j, a)| (g[j] - (0..self.m).map(|i| jac[(i, j)] * lambda[i]).sum::<f64>()) / a).collect()
    }

    /// C = N_A (J N_A)⁺ (n × m).
    fn correction(&self) -> DMatrix<f64> {
        let cf = self.vr.transpose() * &self.su;
        let mut c = DMatrix::zeros(self.n, self.m);
        for (k, &j) in self.free.iter().enumerate() {
            c.row_mut(j).copy_from(&cf.row(k));
        }
        c
    }
}

// ---------------------------------------------------------------------------------------
// The kernel search.

struct Stage {
    p: f64,
    k: f64,
    h0: f64,
    h_min: f64,
}

pub(crate) struct LocalResult {
    pub z: Vec<f64>,
    pub iterations: usize,
}

/// A start is abandoned (multi-start pruning) when, at a check every `PRUNE_EVERY`
/// iterations, its exact criterion is more than `PRUNE_MARGIN` (relative) above the best
/// optimum of the earlier starts and the decrease since the last check, kept up, would
/// need more than `PRUNE_HORIZON` checks to close the gap. Descent slows down near an
/// optimum, so the linear extrapolation is optimistic: a start is dropped only when it
/// could not plausibly catch up. The result stays a trim within p (no worse than its start).
const PRUNE_EVERY: usize = 10;
const PRUNE_MARGIN: f64 = 0.1;
const PRUNE_HORIZON: f64 = 10.0;

/// Restarts of the kernel search from the best optimum, while each gains more than
/// `RESTART_GAIN` (relative).
const RESTARTS: usize = 3;

/// The gradient line search's first trial is this many times the previous accepted step
/// (at most the stage's step size h).
const LS_GROWTH: f64 = 2.0;
const RESTART_GAIN: f64 = 1e-7;

/// `bound`: the best (exact, normalised) optimum of the earlier starts, for pruning.
fn kernel_search(local: &mut Local, z0: &[f64], p_final: f64, max_iterations: usize, bound: Option<f64>) -> Option<LocalResult> {
    let smooth = local.terms.smooth();
    let stages: Vec<Stage> = if smooth {
        vec![
            Stage { p: (1e2 * p_final).min(1e-4), k: f64::INFINITY, h0: 0.05, h_min: 1e-4 },
            Stage { p: p_final, k: f64::INFINITY, h0: 0.01, h_min: 1e-7 },
        ]
    } else {
        // Two smoothing stages; the exact minimax SQP (in `optimal_trim`) is the last one.
        [8.0, 32.0]
            .iter()
            .enumerate()
            .map(|(i, &k)| Stage {
                p: if i < 1 { (1e2 * p_final).min(1e-4) } else { p_final },
                k,
                h0: 0.05 / (1 << (2 * i)) as f64,
                h_min: 1e-4 / (1 << (2 * i)) as f64,
            })
            .collect()
    };
    let mut z = z0.to_vec();
    let mut iterations = 0;
    let mut last_check = local.eval(z0, f64::INFINITY)?;
    'search: for stage in &stages {
        let mut h = stage.h0;
        let mut stalls = 0;
        let mut t_prev: Option<f64> = None;
        for _ in 0..max_iterations {
            iterations += 1;
            if let Some(b) = bound.filter(|_| iterations % PRUNE_EVERY == 0) {
                let v = local.eval(&z, f64::INFINITY)?;
                let gap = v - b;
                if gap > PRUNE_MARGIN * b.abs() && (last_check - v) * PRUNE_HORIZON < gap {
                    break 'search;
                }
                last_check = v;
            }
            local.restore(&mut z, stage.p, 8)?;
            let phi0 = local.eval(&z, stage.k)?;
            let (jac, g) = local.derivatives(&z, stage.k, true)?;
            let active = local.active(&z);
            let (dir, active, corr) = descent(&jac, &g, &local.space.limits, active, z.len());
            let mut best: Option<(Vec<f64>, f64)> = None;
            let dmax = dir.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            if dmax > 1e-12 {
                let d: Vec<f64> = dir.iter().map(|v| v / dmax).collect();
                // First trial a few times the last accepted step (Nocedal & Wright §3.5's
                // initial step): in the narrow valleys the accepted steps stay well below h,
                // and starting at h cost a dozen divisions by three per iteration.
                let t0 = t_prev.map_or(h, |t| h.min(LS_GROWTH * t));
                best = line_search(local, &corr, &z, phi0, &d, t0, stage).map(|(zs, v, t)| {
                    t_prev = Some(t);
                    (zs, v)
                });
            }
            if best.is_none() {
                // Exploratory directions: ± each kernel basis vector.
                let basis = null_space(&stacked(&jac, &local.space.limits, &active, z.len()), z.len());
                let mut cand: Option<(Vec<f64>, f64, Vec<f64>)> = None;
                for c in 0..basis.ncols() {
                    for sign in [1.0, -1.0] {
                        let d: Vec<f64> = basis.column(c).iter().map(|v| sign * v).collect();
                        let dm = d.iter().fold(0.0f64, |a, v| a.max(v.abs())).max(1e-300);
                        let d: Vec<f64> = d.iter().map(|v| v / dm).collect();
                        let tmax = ratio_test(&local.space.limits, &z, &d).min(h);
                        if tmax <= 1e-14 {
                            continue;
                        }
                        let zt: Vec<f64> = z.iter().zip(&d).map(|(a, b)| a + tmax * b).collect();
                        if let Some((zs, v)) = settle(local, &corr, zt, stage) {
                            if v < phi0 - 1e-13 * phi0.abs() && cand.as_ref().is_none_or(|c| v < c.1) {
                                cand = Some((zs, v, d));
                            }
                        }
                    }
                }
                if let Some((zs, v, d)) = cand {
                    best =
                        line_search(local, &corr, &z, phi0, &d, h, stage).map(|(zs, v, _)| (zs, v)).filter(|b| b.1 < v).or(Some((zs, v)));
                }
            }
            match best {
                Some((zn, v)) => {
                    if phi0 - v <= 1e-10 * phi0.abs().max(1e-12) {
                        stalls += 1;
                    } else {
                        stalls = 0;
                    }
                    z = zn;
                    if stalls >= 3 {
                        break;
                    }
                }
                None => {
                    h /= 4.0;
                    if h < stage.h_min {
                        break;
                    }
                }
            }
        }
    }
    local.restore(&mut z, p_final.min(1e-9), 6)?;
    // The wider tubes of the first stages may have ended slightly off the manifold and,
    // once restored, above the start: never return worse than the start.
    let v_end = local.eval(&z, f64::INFINITY).filter(|_| norm(&local.f) <= p_final);
    let v_start = local.eval(z0, f64::INFINITY).filter(|_| norm(&local.f) <= p_final);
    if let (Some(a), Some(b)) = (v_end, v_start) {
        if b < a {
            z = z0.to_vec();
        }
    }
    Some(LocalResult { z, iterations })
}

/// [J; active limits] as one matrix, the active rows signed.
fn stacked(jac: &DMatrix<f64>, limits: &[super::space::Limit], active: &[(usize, f64)], n: usize) -> DMatrix<f64> {
    let m = jac.nrows();
    let mut mm = DMatrix::zeros(m + active.len(), n);
    mm.rows_mut(0, m).copy_from(jac);
    for (r, &(c, s)) in active.iter().enumerate() {
        for j in 0..n {
            mm[(m + r, j)] = s * limits[c].row[j];
        }
    }
    mm
}

/// Steepest descent −P·g in the kernel of [J; active limits], releasing active limits
/// with a negative multiplier; also returns the final active set and the correction
/// C = N_A (J N_A)⁺ for it ([`correction`]). The kernel basis (for the exploratory
/// directions) is left to [`null_space`] of [`stacked`]: most iterations do not need it.
fn descent(
    jac: &DMatrix<f64>,
    g: &[f64],
    limits: &[super::space::Limit],
    mut active: Vec<(usize, f64)>,
    n: usize,
) -> (Vec<f64>, Vec<(usize, f64)>, DMatrix<f64>) {
    let m = jac.nrows();
    let gv = DVector::from_column_slice(g);
    let gn = gv.norm().max(1e-300);
    loop {
        // The multipliers of the active limits decide which one to release.
        let (d, w, c) = if let Some(f) = Split::new(jac, limits, &active, n) {
            let d: Vec<f64> = f.project(g).iter().map(|v| -v).collect();
            (d, f.multipliers(jac, g), Some(f))
        } else {
            let mm = stacked(jac, limits, &active, n);
            let basis = null_space(&mm, n);
            let d = -(&basis * (basis.transpose() * &gv));
            // g = Mᵀ w + P g: multipliers of the active limits are w[m..].
            let w = if active.is_empty() { None } else { lstsq(&mm.transpose(), &gv) };
            (d.as_slice().to_vec(), w.map_or_else(Vec::new, |w| w.iter().skip(m).copied().collect()), None)
        };
        let corr_for = |active: &[(usize, f64)]| c.as_ref().map_or_else(|| correction(jac, limits, active, n), Split::correction);
        if w.len() < active.len() {
            return (d, active.clone(), corr_for(&active));
        }
        let (worst, value) = (0..active.len()).fold((0, 0.0f64), |acc, r| if w[r] < acc.1 { (r, w[r]) } else { acc });
        if value < -1e-9 * gn {
            active.remove(worst);
            continue;
        }
        let c = corr_for(&active);
        return (d, active, c);
    }
}

/// Largest t ≥ 0 with z + t·d within every limit.
pub(crate) fn ratio_test(limits: &[super::space::Limit], z: &[f64], d: &[f64]) -> f64 {
    let mut t = f64::INFINITY;
    for l in limits {
        let v: f64 = l.row.iter().zip(z).map(|(a, b)| a * b).sum();
        let rate: f64 = l.row.iter().zip(d).map(|(a, b)| a * b).sum();
        if rate < -1e-15 {
            t = t.min(((v - l.lo).max(0.0)) / -rate);
        } else if rate > 1e-15 {
            t = t.min(((l.hi - v).max(0.0)) / rate);
        }
    }
    t
}

/// Brings a trial point into the tube |F| ≤ p by chord corrections; None if it cannot or
/// leaves the limits.
fn settle(local: &mut Local, corr: &DMatrix<f64>, mut z: Vec<f64>, stage: &Stage) -> Option<(Vec<f64>, f64)> {
    for it in 0..4 {
        let v = local.eval(&z, stage.k)?;
        if norm(&local.f) <= stage.p {
            return (local.space.violation(&z) <= FEAS_TOL).then_some((z, v));
        }
        if it == 3 {
            return None;
        }
        let dz = corr * DVector::from_column_slice(&local.f);
        for j in 0..z.len() {
            z[j] -= dz[j];
        }
    }
    None
}

/// Line search along the unit (max-norm) direction d from z: doubling while it improves,
/// thirds while it does not, then one quadratic interpolation through the best point and
/// its neighbours.
fn line_search(
    local: &mut Local,
    corr: &DMatrix<f64>,
    z: &[f64],
    phi0: f64,
    d: &[f64],
    h: f64,
    stage: &Stage,
) -> Option<(Vec<f64>, f64, f64)> {
    let t_max = ratio_test(&local.space.limits, z, d);
    if t_max <= 1e-14 {
        return None;
    }
    let mut tried: Vec<(f64, f64)> = vec![(0.0, phi0)];
    let mut best: Option<(f64, Vec<f64>, f64)> = None;
    let trial = |local: &mut Local, t: f64, tried: &mut Vec<(f64, f64)>| -> Option<(Vec<f64>, f64)> {
        let zt: Vec<f64> = z.iter().zip(d).map(|(a, b)| a + t * b).collect();
        let r = settle(local, corr, zt, stage);
        if let Some((_, v)) = &r {
            tried.push((t, *v));
        }
        r
    };
    let improves = |v: f64, best: &Option<(f64, Vec<f64>, f64)>| v < best.as_ref().map_or(phi0 - 1e-14 * phi0.abs(), |b| b.2);
    let mut t = h.min(t_max);
    if let Some((zs, v)) = trial(local, t, &mut tried).filter(|(_, v)| improves(*v, &best)) {
        best = Some((t, zs, v));
        for _ in 0..10 {
            let t2 = (2.0 * t).min(t_max);
            if t2 <= t * (1.0 + 1e-12) {
                break;
            }
            match trial(local, t2, &mut tried) {
                Some((zs, v)) if improves(v, &best) => {
                    best = Some((t2, zs, v));
                    t = t2;
                }
                _ => break,
            }
        }
    } else {
        for _ in 0..14 {
            t /= 3.0;
            if let Some((zs, v)) = trial(local, t, &mut tried).filter(|(_, v)| improves(*v, &best)) {
                best = Some((t, zs, v));
                break;
            }
        }
    }
    let (tb, _, _) = best.as_ref()?;
    let tb = *tb;
    // Quadratic through the best and its nearest tried neighbours on each side.
    tried.sort_by(|a, b| a.0.total_cmp(&b.0));
    if let Some(i) = tried.iter().position(|p| p.0 == tb) {
        if i > 0 && i + 1 < tried.len() {
            let (t0, f0) = tried[i - 1];
            let (t1, f1) = tried[i];
            let (t2, f2) = tried[i + 1];
            let den = (t0 - t1) * (t0 - t2) * (t1 - t2);
            if den.abs() > 0.0 {
                let a = (t2 * (f1 - f0) + t1 * (f0 - f2) + t0 * (f2 - f1)) / den;
                let b = (t2 * t2 * (f0 - f1) + t1 * t1 * (f2 - f0) + t0 * t0 * (f1 - f2)) / den;
                if a > 0.0 {
                    let tv = -b / (2.0 * a);
                    if tv > t0 && tv < t2 && (tv - t1).abs() > 1e-6 * t1 {
                        if let Some((zs, v)) = trial(local, tv.min(t_max), &mut tried) {
                            if improves(v, &best) {
                                best = Some((tv, zs, v));
                            }
                        }
                    }
                }
            }
        }
    }
    best.map(|(t, zs, v)| (zs, v, t))
}

// ---------------------------------------------------------------------------------------
// Starts and the driver.

/// The starting trims: minimum-norm, strategies, random references (module doc).
fn starts(
    ac: &Aircraft,
    condition: &FlightCondition,
    env: &Environment,
    opts: &OptimalTrimOptions,
) -> Result<Vec<TrimResult>, OptimalTrimError> {
    let mut out = Vec::new();
    let first = trim(ac, condition, env, &opts.trim);
    let first_err = match first {
        Ok(r) => {
            out.push(r);
            None
        }
        Err(e) => Some(e),
    };
    if opts.strategy_starts {
        let modes: Vec<&String> = ac.description.mixers.keys().collect();
        let mut combos: Vec<Vec<String>> = modes.iter().map(|m| vec![m.to_string()]).collect();
        if modes.len() > 1 {
            combos.push(modes.iter().map(|m| m.to_string()).collect());
        }
        let mut variants: Vec<TrimOptions> = Vec::new();
        for combo in combos {
            variants.push(TrimOptions { controls: TrimControls::Mixers(combo), ..opts.trim.clone() });
        }
        if opts.trim.free_pitch {
            // The same strategies with the pitch held level (paper Figure 15's "pitch-level").
            let level: Vec<TrimOptions> = std::iter::once(opts.trim.clone())
                .chain(variants.iter().cloned())
                .map(|o| TrimOptions { free_pitch: false, ..o })
                .collect();
            variants.extend(level);
        }
        for o in variants {
            if o == opts.trim {
                continue;
            }
            if let Ok(r) = trim(ac, condition, env, &o) {
                out.push(r);
            }
        }
    }
    let mut rng = Rng::new(opts.seed);
    for _ in 0..opts.random_starts {
        let reference: Vec<f64> = ac.effectors.iter().map(|e| e.min + rng.uniform() * (e.max - e.min)).collect();
        let o = TrimOptions { reference: Some(reference), ..opts.trim.clone() };
        if let Ok(r) = trim(ac, condition, env, &o) {
            out.push(r);
        }
    }
    if out.is_empty() {
        return Err(OptimalTrimError::NoStart { speed_m_s: condition.airspeed_m_s, source: first_err.unwrap_or(TrimError::NoControls) });
    }
    Ok(out)
}

/// The optimal trim at `condition` (module doc).
pub fn optimal_trim(
    ac: &Aircraft,
    condition: &FlightCondition,
    env: &Environment,
    opts: &OptimalTrimOptions,
) -> Result<OptimalTrim, OptimalTrimError> {
    let p = opts.residual_tolerance;
    if !(p > 0.0 && p.is_finite()) {
        return Err(OptimalTrimError::Invalid { what: format!("residual tolerance p must be positive and finite (got {p})") });
    }
    if opts.max_iterations == 0 {
        return Err(OptimalTrimError::Invalid { what: "max_iterations must be at least 1".into() });
    }
    if let Criterion::Weighted { power, max_thrust, max_torque } = opts.criterion {
        let w = [power, max_thrust, max_torque];
        if w.iter().any(|v| !v.is_finite() || *v < 0.0) || w.iter().all(|v| *v == 0.0) {
            return Err(OptimalTrimError::Invalid { what: format!("weights must be finite, ≥ 0 and not all 0 (got {w:?})") });
        }
    }
    let mut space = TrimSpace::new(ac, condition, env, &opts.trim, opts.max_attitude_rad)?;
    let starts = starts(ac, condition, env, opts)?;
    let terms = Terms::new(opts.criterion, &starts[0].rotors);
    let mut local = Local::new(&mut space, terms);
    let mut buf = Vec::new();
    let minimum_norm_value = local.terms.physical(local.terms.value(&starts[0].rotors, f64::INFINITY, &mut buf));
    // The starts as points of the space, inside the tube, best first (a good bound early
    // lets the pruning drop hopeless starts), without duplicates (strategies that reach
    // the same trim: all of them in hover).
    let mut prepared: Vec<(Vec<f64>, f64)> = Vec::new();
    for s in &starts {
        let Some(mut z0) = local.space.coordinates_of(s) else { continue };
        if local.space.violation(&z0) > 1e-9 {
            continue;
        }
        if local.restore(&mut z0, p, 8).is_none_or(|r| r > p) {
            continue;
        }
        let Some(v0) = local.eval(&z0, f64::INFINITY) else { continue };
        if prepared.iter().any(|(z, _)| z.iter().zip(&z0).all(|(a, b)| (a - b).abs() <= DUPLICATE_START)) {
            continue;
        }
        prepared.push((z0, v0));
    }
    prepared.sort_by(|a, b| a.1.total_cmp(&b.1));
    let mut best: Option<(Vec<f64>, f64)> = None;
    let mut iterations = 0;
    let mut used = 0;
    for (z0, _) in &prepared {
        used += 1;
        let evaluations_before = local.space.evaluations;
        let r = match opts.method {
            Method::Kernel => kernel_search(&mut local, z0, p, opts.max_iterations, best.as_ref().map(|b| b.1)),
            Method::Sqp => super::sqp::sqp(&mut local, z0, p, opts.max_iterations, false),
        };
        let Some(r) = r else { continue };
        iterations += r.iterations;
        let Some(v) = local.eval(&r.z, f64::INFINITY) else { continue };
        if std::env::var_os("VTOL_DEBUG_OPTIMAL").is_some() {
            let v0 = local.eval(z0, f64::INFINITY).unwrap_or(f64::NAN);
            let _ = local.eval(&r.z, f64::INFINITY);
            eprintln!(
                "start {:.9} -> {:.9} (res {:.1e}, viol {:.1e}, {} it, {} evaluations)",
                v0,
                v,
                norm(&local.f),
                local.space.violation(&r.z),
                r.iterations,
                local.space.evaluations - evaluations_before
            );
        }
        if norm(&local.f) > p || local.space.violation(&r.z) > 1e-9 {
            continue;
        }
        if best.as_ref().is_none_or(|b| v < b.1) {
            best = Some((r.z, v));
        }
    }
    let Some((mut z, mut v)) = best else {
        return Err(OptimalTrimError::Lost {
            speed_m_s: condition.airspeed_m_s,
            method: opts.method,
            residual: norm(&local.f),
            tolerance: p,
        });
    };
    if opts.method == Method::Kernel && local.terms.smooth() {
        // Restarts from the best optimum with the step sizes reset: a search that stalled
        // (its step size shrunk to the floor in the flat power landscape) often descends
        // again; one at a true local optimum stops within a few iterations. Not for the max
        // criteria: their exact SQP stage below converges onto the minimax point anyway, and
        // restarting the smoothed stages made the 66 TEI cases 35 % slower.
        for _ in 0..RESTARTS {
            let Some(r) = kernel_search(&mut local, &z, p, opts.max_iterations, None) else { break };
            iterations += r.iterations;
            let Some(vr) = local.eval(&r.z, f64::INFINITY) else { break };
            if !(vr < v - RESTART_GAIN * v.abs()) || norm(&local.f) > p || local.space.violation(&r.z) > 1e-9 {
                break;
            }
            (z, v) = (r.z, vr);
        }
    }
    if opts.method == Method::Kernel {
        // Last funnel stage. Max criteria: the smooth maximum's minimiser is within
        // ~ln(n)/k of the true minimax one, a fuzz in which mirror-image problems ended on
        // different points (0.06 % apart); the SQP's exact epigraph form, started at the
        // kernel optimum, converges onto the minimax point. Power: the steepest descent
        // stops where its steps no longer resolve the flat landscape; the SQP's
        // quasi-Newton steps finish the descent. Kept only if better.
        if let Some(r) = super::sqp::sqp(&mut local, &z, p, opts.max_iterations, true) {
            iterations += r.iterations;
            if let Some(vs) = local.eval(&r.z, f64::INFINITY) {
                if vs < v && norm(&local.f) <= p && local.space.violation(&r.z) <= 1e-9 {
                    (z, v) = (r.z, vs);
                }
            }
        }
    }
    local.eval(&z, f64::INFINITY);
    let residual_norm = norm(&local.f);
    let value = local.terms.physical(v);
    let evaluations = local.space.evaluations;
    let result = local.space.result(&z, iterations);
    Ok(OptimalTrim {
        max_thrust_n: max_of(Quantity::Thrust, &result.rotors),
        max_torque_nm: max_of(Quantity::Torque, &result.rotors),
        trim: result,
        value,
        minimum_norm_value,
        residual_norm,
        starts: used,
        evaluations,
        partial_evaluations: local.space.partial_evaluations,
        iterations,
        method: opts.method,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lift_cruise() -> Aircraft {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../aircraft/lift_cruise.toml");
        let text = std::fs::read_to_string(path).unwrap();
        let loaded = crate::description::parse(&text, path, &[]).unwrap();
        Aircraft::build(&loaded, crate::model::ActuatorMode::External).unwrap()
    }

    /// The effector-local finite differences (only the moved elements' wrenches recomputed)
    /// agree with whole evaluations of f. Tolerance: the whole difference carries the
    /// round-off of f itself, ε·|f|/h ≈ 2e-16·10/2e-6 ≈ 1e-9 absolute in J (scaled units),
    /// the local one the round-off of the moved elements only; 1e-7 relative to max |J|
    /// leaves a margin of 100 and still catches any missing element (an effector's whole
    /// contribution).
    #[test]
    fn local_derivatives_equal_whole_evaluations() {
        let ac = lift_cruise();
        let env = Environment::default();
        for speed in [0.0, 30.0] {
            let c = FlightCondition::level(speed);
            let opts = TrimOptions::default();
            let start = trim(&ac, &c, &env, &opts).unwrap();
            let mut space = TrimSpace::new(&ac, &c, &env, &opts, 0.5).unwrap();
            let local_columns = (0..space.n).filter(|&k| space.is_local(k)).count();
            assert!(local_columns >= 17, "{speed} m/s: only {local_columns} local columns");
            let z = space.coordinates_of(&start).unwrap();
            let terms = Terms::new(Criterion::Power, &start.rotors);
            let mut local = Local::new(&mut space, terms.clone());
            let (jl, gl) = local.derivatives(&z, f64::INFINITY, true).unwrap();
            let partial = local.space.partial_evaluations;
            local.space.local = None;
            let (jw, gw) = local.derivatives(&z, f64::INFINITY, true).unwrap();
            assert!(partial >= 2 * 17, "{speed} m/s: {partial} partial evaluations");
            let scale = jw.amax();
            let gscale = gw.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            assert!((&jl - &jw).amax() <= 1e-7 * scale, "{speed} m/s: J differs by {:e} of {scale:e}", (&jl - &jw).amax());
            for (a, b) in gl.iter().zip(&gw) {
                assert!((a - b).abs() <= 1e-7 * gscale, "{speed} m/s: gradient {a} vs {b}");
            }
        }
    }
}
