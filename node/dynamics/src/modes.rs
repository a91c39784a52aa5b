//! Eigenmodes of a linear model (paper section 7): eigenvalues, frequency, damping, time to
//! half (or double) amplitude, and a label from the dominant states.
//!
//! # Eigenvectors
//! Eigenvalues come from the real Schur form (nalgebra). Each eigenvector is found by
//! inverse iteration on the complex shifted matrix A − (λ + δ)I, δ = 1e-9·max(1, |λ|).
//! A repeated real eigenvalue (the zero eigenvalues of position and heading, or several
//! motors with one time constant) gets a basis of its null space instead, aligned with the
//! states: each basis vector is 1 on one "pivot" state and 0 on the others' pivots, so a
//! triple zero reads as "x_N", "y_E", "heading", not as an arbitrary mixture.
//!
//! # Participation
//! A simple eigenvalue (real or complex) is labelled by its participation factors
//! p_i = |l_i r_i| / Σ_j |l_j r_j| (r the right eigenvector, l the left one, A^T l = λ l, by
//! the same inverse iteration): how much the eigenvalue belongs to state i's own dynamics,
//! whatever the units (Pérez-Arriaga, Verghese & Schweppe, "Selective modal analysis",
//! IEEE Trans. PAS-101, 1982). States that nothing depends on (N, E, and the heading at a
//! level attitude: their columns of A are zero) get l_i = 0 and so no participation in any
//! non-zero mode, which is what a label wants: a slow mode that drifts far is not a
//! "position" mode for that.
//! Participation factors are ill-defined for a repeated eigenvalue (the zeros of N, E and
//! heading, identical motors, the coinciding longitudinal and lateral pairs of a symmetric
//! aircraft in vertical flight) and for a zero one: those are labelled by the right vectors'
//! components after
//! dividing each by its state's characteristic size ([`LinearModel::state_scales`]:
//! velocities and positions by V_s = max(|v|, 1 m/s) (and V_s·1 s), angles by 1 rad, rates by
//! 1 rad/s, actuators by their range), normalized to sum to 1 (`dominant_states` reports
//! these scaled shares for every mode; `participation` the factors of a simple one), the
//! displacements left out unless the mode is slow (|λ| < 0.1 s⁻¹).
//!
//! # Labels
//! The paper's vocabulary: `heave`, `pitch subsidence`, `phugoid`, `short period` in the
//! longitudinal plane (u, w, e_y, q); `roll subsidence`, `yaw`, `spiral`,
//! `lateral phugoid`, `dutch roll` in the lateral one (v, e_x, e_z, p, r); `position` for
//! the modes of N, E and altitude (the zeros, and the slow altitude mode of the density
//! gradient); `heading` for the zero eigenvalue of e_z; `motor/actuator` for any mode of the
//! actuator states; `inflow` for a mode of element states (Pitt–Peters dynamic inflow).
//! A simple eigenvalue takes the state group with the largest participation ([`group`]):
//! position (N, E, altitude), heave (w), pitch (u, e_y, q), roll (v, e_x, p), yaw (r, e_z),
//! actuators, element states. Within its group: heave and pitch, complex: q ≥ u + e_y →
//! `short period` (the pitch rate leads), else `phugoid` (speed and attitude exchange);
//! heave, real: `heave`; pitch, real: e_y + q ≥ u → `pitch subsidence`, else `phugoid`
//! (aperiodic); roll and yaw, complex: r + e_z ≥ e_x + p → `dutch roll`, else `lateral
//! phugoid` (sideslip, in both oscillations, left out of the comparison); roll, real:
//! v ≥ e_x + p → `lateral phugoid` (aperiodic), p > e_x → `roll subsidence`, else `spiral`
//! (the bank angle leads, its rate follows); yaw, real: e_x + e_z > r → `spiral` (the
//! attitudes lead: the bank and heading divergence of forward flight), else `yaw` (a
//! yaw-rate subsidence). A cluster takes the same rules from its scaled shares.

use nalgebra::{Complex, DMatrix, DVector, Schur, SVD};

use crate::linearize::{LinearModel, RIGID_STATES_12};

/// One eigenmode (one per complex pair).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Mode {
    /// Real part of the eigenvalue λ, 1/s.
    pub eigenvalue_re: f64,
    /// ≥ 0 (the positive member of a complex pair).
    pub eigenvalue_im: f64,
    /// |λ|, rad/s.
    pub natural_frequency_rad_s: f64,
    /// −Re λ/|λ| (±1 for real modes, 0 for a zero eigenvalue).
    pub damping_ratio: f64,
    /// 2π/Im λ for oscillatory modes, s.
    pub period_s: Option<f64>,
    /// ln 2/|Re λ|: time to half amplitude when stable, to double when unstable, s.
    pub time_to_half_or_double_s: Option<f64>,
    /// A name for the mode (short period, phugoid, …) from its dominant states.
    pub label: String,
    /// Largest participations (state name, share of the total, summing to ≤ 1), at least
    /// 5 % each, largest first. Serialized as `[{"state", "weight"}]`.
    #[serde(serialize_with = "participations")]
    pub dominant_states: Vec<(String, f64)>,
    /// The state group the label comes from ([`group`]): `position`, `heave`, `pitch`,
    /// `roll`, `yaw`, `actuator`, `element`.
    pub group: String,
    /// Participation factors |l_i r_i| / Σ|l_j r_j| of a simple eigenvalue (state name,
    /// factor), at least 5 % each, largest first; empty for a repeated eigenvalue.
    /// Serialized as `[{"state", "weight"}]`.
    #[serde(serialize_with = "participations")]
    pub participation: Vec<(String, f64)>,
}

/// `(state, weight)` pairs as `{"state": .., "weight": ..}` objects.
fn participations<S: serde::Serializer>(pairs: &[(String, f64)], s: S) -> Result<S::Ok, S::Error> {
    #[derive(serde::Serialize)]
    struct Participation<'a> {
        state: &'a str,
        weight: f64,
    }
    s.collect_seq(pairs.iter().map(|(state, weight)| Participation { state, weight: *weight }))
}

impl Mode {
    /// True when Re λ < 0.
    pub fn is_stable(&self) -> bool {
        self.eigenvalue_re < 0.0
    }
}

type C = Complex<f64>;

/// Entries of A below this fraction of its largest are taken as zero (see [`modes`]).
const CLEAN: f64 = 1e-8;

/// Eigenmodes of `lin.a`, in order of increasing natural frequency. Empty when A has
/// non-finite entries or the eigenvalue iteration fails.
pub fn modes(lin: &LinearModel) -> Vec<Mode> {
    let a = &lin.a;
    let n = a.nrows();
    if n == 0 || a.ncols() != n || a.iter().any(|v| !v.is_finite()) {
        return Vec::new();
    }
    let scale = a.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    // Entries that are zero in exact arithmetic come out of central differences as
    // round-off, ~ε·|f|/h ≈ 2e-16·10/1e-6 = 2e-9; left in, they split every Jordan chain
    // (position ← velocity ← attitude ← rate in a drag-free hover) into spurious modes of
    // size (2e-9)^(1/4) ≈ 0.01. Entries below 1e-8 of the largest are therefore zeroed.
    let a = &a.map(|v| if v.abs() <= CLEAN * scale { 0.0 } else { v });
    let Some(schur) = Schur::try_new(a.clone(), 1e-15, 100_000) else { return Vec::new() };
    let mut eig: Vec<C> = schur
        .complex_eigenvalues()
        .iter()
        .map(|l| {
            let snap = |v: f64| if v.abs() <= 1e-10 * scale { 0.0 } else { v };
            C::new(snap(l.re), snap(l.im))
        })
        .collect();
    eig.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
    let scales: Vec<f64> = if lin.state_scales.len() == n { lin.state_scales.clone() } else { vec![1.0; n] };

    let mut out = Vec::new();
    let mut done = vec![false; eig.len()];
    for k in 0..eig.len() {
        if done[k] || eig[k].im < 0.0 {
            done[k] = true;
            continue;
        }
        let lam = eig[k];
        if lam.im == 0.0 {
            // Cluster of (nearly) equal real eigenvalues.
            let tol = 1e-6 * lam.re.abs().max(1.0);
            let members: Vec<usize> =
                (k..eig.len()).filter(|&j| !done[j] && eig[j].im == 0.0 && (eig[j].re - lam.re).abs() <= tol).collect();
            let mean = members.iter().map(|&j| eig[j].re).sum::<f64>() / members.len() as f64;
            let mut vectors = if members.len() > 1 { aligned_null_space(a, mean, &scales, members.len()) } else { Vec::new() };
            while vectors.len() < members.len() {
                let v = inverse_iteration(a, C::new(mean, 0.0), scale).unwrap_or_else(|| DVector::from_element(n, C::new(0.0, 0.0)));
                vectors.push(v);
            }
            // A simple eigenvalue's left eigenvector gives its participation factors.
            let left = (members.len() == 1).then(|| inverse_iteration(&a.transpose(), C::new(mean, 0.0), scale)).flatten();
            for (&j, v) in members.iter().zip(&vectors) {
                done[j] = true;
                out.push(make_mode(lin, eig[j], v, left.as_ref(), &scales, scale));
            }
        } else {
            done[k] = true;
            let v = inverse_iteration(a, lam, scale).unwrap_or_else(|| DVector::from_element(n, C::new(0.0, 0.0)));
            // A repeated pair (the longitudinal and lateral modes of a symmetric aircraft
            // in vertical flight) has no participation factors: its shares label it.
            let tol = 1e-6 * lam.norm().max(1.0);
            let repeated = eig.iter().enumerate().any(|(j, e)| j != k && (*e - lam).norm() <= tol);
            let left = (!repeated).then(|| inverse_iteration(&a.transpose(), lam, scale)).flatten();
            out.push(make_mode(lin, lam, &v, left.as_ref(), &scales, scale));
        }
    }
    out.sort_by(|x, y| x.natural_frequency_rad_s.total_cmp(&y.natural_frequency_rad_s));
    out
}

/// Eigenvector for λ by inverse iteration on A − (λ + δ)I.
fn inverse_iteration(a: &DMatrix<f64>, lam: C, scale: f64) -> Option<DVector<C>> {
    let n = a.nrows();
    let delta = 1e-9 * lam.norm().max(1.0).max(1e-3 * scale);
    let shift = lam + C::new(delta, 0.5 * delta);
    let m = DMatrix::from_fn(n, n, |i, j| C::new(a[(i, j)], 0.0) - if i == j { shift } else { C::new(0.0, 0.0) });
    let lu = m.lu();
    // A start vector with no special structure.
    let mut v = DVector::from_fn(n, |i, _| C::new(1.0 + 0.1 * i as f64, 0.05 * (i % 3) as f64));
    for _ in 0..4 {
        let w = lu.solve(&v)?;
        let norm = w.norm();
        if !(norm > 0.0 && norm.is_finite()) {
            return None;
        }
        v = w.unscale(norm);
    }
    Some(v)
}

/// Up to `k` eigenvectors spanning the null space of A − λI, aligned with the states.
fn aligned_null_space(a: &DMatrix<f64>, lam: f64, scales: &[f64], k: usize) -> Vec<DVector<C>> {
    let n = a.nrows();
    let mut m = a.clone();
    for i in 0..n {
        m[(i, i)] -= lam;
    }
    let Some(svd) = SVD::try_new(m, false, true, 1e-15, 10_000) else { return Vec::new() };
    let Some(v_t) = svd.v_t.as_ref() else { return Vec::new() };
    let smax = svd.singular_values.max().max(1e-300);
    let tol = 1e-7 * smax.max(1.0);
    let null_rows: Vec<usize> = (0..n).filter(|&i| svd.singular_values[i] <= tol).take(k).collect();
    let d = null_rows.len();
    if d == 0 {
        return Vec::new();
    }
    // Scaled basis W (n × d): components in comparable units.
    let mut w = DMatrix::from_fn(n, d, |i, c| v_t[(null_rows[c], i)] / scales[i]);
    // Row-pivoted elimination so that column t is 1 at pivot p_t and 0 at the others.
    let mut pivots: Vec<usize> = Vec::with_capacity(d);
    for t in 0..d {
        let Some(p) = (0..n).filter(|i| !pivots.contains(i)).max_by(|&x, &y| w[(x, t)].abs().total_cmp(&w[(y, t)].abs())) else {
            break;
        };
        let pv = w[(p, t)];
        if pv.abs() < 1e-12 {
            break;
        }
        for i in 0..n {
            w[(i, t)] /= pv;
        }
        for c in 0..d {
            if c != t {
                let f = w[(p, c)];
                if f != 0.0 {
                    for i in 0..n {
                        w[(i, c)] -= f * w[(i, t)];
                    }
                }
            }
        }
        pivots.push(p);
    }
    (0..pivots.len()).map(|c| DVector::from_fn(n, |i, _| C::new(w[(i, c)] * scales[i], 0.0))).collect()
}

/// `left`: the left eigenvector of a simple eigenvalue (participation factors).
fn make_mode(lin: &LinearModel, lam: C, v: &DVector<C>, left: Option<&DVector<C>>, scales: &[f64], scale: f64) -> Mode {
    let n = v.len();
    let normalized = |mut x: Vec<f64>| {
        let total: f64 = x.iter().sum();
        (total > 0.0 && total.is_finite()).then(|| {
            x.iter_mut().for_each(|s| *s /= total);
            x
        })
    };
    let share = normalized((0..n).map(|i| v[i].norm() / scales[i]).collect()).unwrap_or_else(|| vec![0.0; n]);
    let participation = left.and_then(|l| normalized((0..n).map(|i| (l[i] * v[i]).norm()).collect()));
    let wn = lam.norm();
    let zero = wn <= 1e-7 * scale;
    let largest = |x: &[f64]| {
        let mut d: Vec<(String, f64)> = x
            .iter()
            .enumerate()
            .filter(|(_, s)| **s >= 0.05)
            .map(|(i, s)| (lin.state_names.get(i).cloned().unwrap_or_else(|| format!("x{i}")), *s))
            .collect();
        d.sort_by(|x, y| y.1.total_cmp(&x.1));
        d.truncate(6);
        d
    };
    let n_act = actuator_states(lin);
    // A zero eigenvalue is a repeated one's member or a pure integrator: its scaled shares
    // decide (participation factors of a zero eigenvalue of N, E or heading are 1 on that
    // state, which the shares also give).
    // The shares of a mode that is not slow ignore the displacements (any mode drifts far).
    let mut moving = share.clone();
    if wn >= 0.1 {
        moving.iter_mut().take(3).for_each(|s| *s = 0.0);
    }
    let basis = match &participation {
        Some(f) if !zero => f.as_slice(),
        _ => moving.as_slice(),
    };
    // Rigid-body modes have exactly zero actuator components (the actuator rows of A do not
    // depend on the rigid body), so in the shares any actuator component makes the mode theirs.
    let actuated = participation.is_none() && share.iter().skip(RIGID_STATES_12).take(n_act).sum::<f64>() > 1e-4;
    let g = if actuated { Group::Actuator } else { group(basis, n_act) };
    Mode {
        eigenvalue_re: lam.re,
        eigenvalue_im: lam.im,
        natural_frequency_rad_s: wn,
        damping_ratio: if wn > 0.0 { -lam.re / wn } else { 0.0 },
        period_s: (lam.im > 0.0).then(|| 2.0 * std::f64::consts::PI / lam.im),
        time_to_half_or_double_s: (lam.re != 0.0).then(|| std::f64::consts::LN_2 / lam.re.abs()),
        label: label(lam, basis, g, zero).to_string(),
        dominant_states: largest(&share),
        group: g.name().to_string(),
        participation: participation.as_deref().map(largest).unwrap_or_default(),
    }
}

/// Actuator states follow the 12 rigid-body ones and carry the effector names; element
/// states (dynamic inflow, `<element>.<state>`) come after them.
fn actuator_states(lin: &LinearModel) -> usize {
    lin.state_names.iter().skip(RIGID_STATES_12).take_while(|n| lin.input_names.contains(n)).count()
}

/// The state groups a mode is labelled from (module doc, Labels).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Group {
    /// N, E, altitude.
    Position,
    /// w.
    Heave,
    /// u, e_y, q.
    Pitch,
    /// v, e_x, p.
    Roll,
    /// r, e_z.
    Yaw,
    /// The actuator states.
    Actuator,
    /// Element states (dynamic inflow).
    Element,
}

impl Group {
    /// Its name in [`Mode::group`].
    pub fn name(self) -> &'static str {
        match self {
            Group::Position => "position",
            Group::Heave => "heave",
            Group::Pitch => "pitch",
            Group::Roll => "roll",
            Group::Yaw => "yaw",
            Group::Actuator => "actuator",
            Group::Element => "element",
        }
    }
}

/// The rigid-body states of each group, indices into the 12 rigid-body states (N, E, z,
/// u, v, w, e_x, e_y, e_z, p, q, r).
const RIGID_GROUPS: [(Group, &[usize]); 5] =
    [(Group::Position, &[0, 1, 2]), (Group::Heave, &[5]), (Group::Pitch, &[3, 7, 10]), (Group::Roll, &[4, 6, 9]), (Group::Yaw, &[8, 11])];

/// The group with the largest sum of `weights` (participation factors or scaled shares,
/// one per state; `n_actuators` actuator states after the 12 rigid-body ones, element
/// states after those). Ties (within 1e-3) go to the group listed first: the undamped
/// altitude oscillation of a hover (w and z, one half each) is a position mode.
pub fn group(weights: &[f64], n_actuators: usize) -> Group {
    let get = |i: usize| weights.get(i).copied().unwrap_or(0.0);
    let mut sums: Vec<(Group, f64)> = RIGID_GROUPS.iter().map(|(g, idx)| (*g, idx.iter().map(|&i| get(i)).sum())).collect();
    sums.push((Group::Actuator, weights.iter().skip(RIGID_STATES_12).take(n_actuators).sum()));
    sums.push((Group::Element, weights.iter().skip(RIGID_STATES_12 + n_actuators).sum()));
    let top = sums.iter().map(|s| s.1).fold(f64::NEG_INFINITY, f64::max);
    sums.iter().find(|s| s.1 >= top - 1e-3).map_or(Group::Position, |s| s.0)
}

/// The label of a mode in group `g` from its per-state `w`eights (module doc, Labels).
fn label(lam: C, w: &[f64], g: Group, zero: bool) -> &'static str {
    let get = |i: usize| w.get(i).copied().unwrap_or(0.0);
    let (u, v) = (get(3), get(4));
    let (ex, ey, ez) = (get(6), get(7), get(8));
    let (p, q, r) = (get(9), get(10), get(11));
    let complex = lam.im > 0.0;
    match g {
        Group::Actuator => "motor/actuator",
        Group::Element => "inflow",
        Group::Position => "position",
        Group::Yaw if zero && ez >= r => "heading",
        Group::Heave | Group::Pitch if complex => {
            if q >= u + ey {
                "short period"
            } else {
                "phugoid"
            }
        }
        Group::Heave => "heave",
        Group::Pitch if ey + q >= u => "pitch subsidence",
        Group::Pitch => "phugoid",
        Group::Roll | Group::Yaw if complex => {
            if ez + r >= ex + p {
                "dutch roll"
            } else {
                "lateral phugoid"
            }
        }
        Group::Roll if v >= ex + p => "lateral phugoid",
        Group::Roll if p > ex => "roll subsidence",
        Group::Roll => "spiral",
        Group::Yaw if ex + ez > r => "spiral",
        Group::Yaw => "yaw",
    }
}
