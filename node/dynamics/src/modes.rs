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
//! Components are compared after dividing each by its state's characteristic size
//! ([`LinearModel::state_scales`]: velocities and positions by V_s = max(|v|, 1 m/s) (and
//! V_s·1 s), angles by 1 rad, rates by 1 rad/s, actuators by their range), then normalized
//! to sum to 1. Position components are ignored by the labels of non-zero eigenvalues
//! (a slow mode always drifts far; that does not make it a "position" mode). Scale-free
//! participation factors (left × right eigenvectors) would avoid the choice of scales but
//! are ill-defined for the repeated eigenvalues met here (positions, identical motors).
//! They are used where the scaled shares fail: in hover (V_s at its 1 m/s floor), for the
//! rigid-body rules of a *simple real* eigenvalue (see Labels). There a velocity is compared
//! with an attitude, and the
//! velocity a mode carries per radian of attitude is ~g/|λ| (gravity acting through the
//! tilt for a time 1/|λ|): 15 m/s at λ = −0.65 s⁻¹ in hover, where V_s = 1 m/s. The
//! scaled shares then call every hover subsidence a speed mode. The participation
//! factor of state i, |l_i r_i| / Σ_j |l_j r_j| (l the left eigenvector, A^T l = λ l, by
//! the same inverse iteration), measures how much the eigenvalue belongs to that state's
//! own dynamics, whatever the units (Pérez-Arriaga, Verghese & Schweppe, "Selective modal
//! analysis", IEEE Trans. PAS-101, 1982).
//!
//! # Labels
//! The paper's vocabulary: `heave`, `pitch subsidence`, `phugoid`, `short period` in the
//! longitudinal plane (u, w, e_y, q); `roll subsidence`, `yaw`, `spiral`,
//! `lateral phugoid`, `dutch roll` in the lateral one (v, e_x, e_z, p, r); `position` for
//! the zero eigenvalues of N, E and altitude; `heading` for the zero eigenvalue of e_z;
//! `motor/actuator` for any mode of the actuator states (their rows of A do not depend on
//! the rigid body, so rigid modes have exactly zero actuator components); `inflow` for a
//! mode dominated by element states (Pitt–Peters dynamic inflow). Rules:
//! complex longitudinal: u ≥ w → phugoid, else short period; real longitudinal: largest of
//! w (heave), pitch e_y+q (pitch subsidence), u (phugoid, aperiodic); complex lateral: yaw
//! (e_z + r) ≥ roll (e_x + p) → dutch roll, else lateral phugoid; real lateral: yaw largest →
//! yaw, v largest → lateral phugoid (aperiodic), roll largest → roll subsidence when the
//! rate dominates the angle, else spiral. In hover a simple real eigenvalue is classified
//! (slow displacement, longitudinal or lateral, then these rules) by its participation
//! factors; a complex one, a member of a cluster, or any mode in forward flight (where V_s is
//! the airspeed and the labels were set with the shares) by the scaled shares (the complex
//! rules compare like with like: u with w, angle plus rate with angle plus rate).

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
    // Hover: the velocity scale V_s is at its 1 m/s floor (u is state 3).
    let hover = scales.get(3).is_some_and(|&v| v <= 1.0);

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
            // A simple eigenvalue's left eigenvector gives its participation factors (in
            // hover only, see the module doc).
            let left = (members.len() == 1 && hover).then(|| inverse_iteration(&a.transpose(), C::new(mean, 0.0), scale)).flatten();
            for (&j, v) in members.iter().zip(&vectors) {
                done[j] = true;
                out.push(make_mode(lin, eig[j], v, left.as_ref(), &scales, scale));
            }
        } else {
            done[k] = true;
            let v = inverse_iteration(a, lam, scale).unwrap_or_else(|| DVector::from_element(n, C::new(0.0, 0.0)));
            out.push(make_mode(lin, lam, &v, None, &scales, scale));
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

/// `left`: the left eigenvector of a simple real eigenvalue (participation factors).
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
    let mut dominant: Vec<(String, f64)> = share
        .iter()
        .enumerate()
        .filter(|(_, s)| **s >= 0.05)
        .map(|(i, s)| (lin.state_names.get(i).cloned().unwrap_or_else(|| format!("x{i}")), *s))
        .collect();
    dominant.sort_by(|x, y| y.1.total_cmp(&x.1));
    dominant.truncate(6);
    Mode {
        eigenvalue_re: lam.re,
        eigenvalue_im: lam.im,
        natural_frequency_rad_s: wn,
        damping_ratio: if wn > 0.0 { -lam.re / wn } else { 0.0 },
        period_s: (lam.im > 0.0).then(|| 2.0 * std::f64::consts::PI / lam.im),
        time_to_half_or_double_s: (lam.re != 0.0).then(|| std::f64::consts::LN_2 / lam.re.abs()),
        label: label(lam, &share, participation.as_deref(), zero, actuator_states(lin)).to_string(),
        dominant_states: dominant,
    }
}

/// Actuator states follow the 12 rigid-body ones and carry the effector names; element
/// states (dynamic inflow, `<element>.<state>`) come after them.
fn actuator_states(lin: &LinearModel) -> usize {
    lin.state_names.iter().skip(RIGID_STATES_12).take_while(|n| lin.input_names.contains(n)).count()
}

/// `s`: scaled shares; `part`: participation factors (simple real eigenvalues), which then
/// decide the rigid-body rules.
fn label(lam: C, s: &[f64], part: Option<&[f64]>, zero: bool, n_actuators: usize) -> &'static str {
    let get = |i: usize| s.get(i).copied().unwrap_or(0.0);
    let act: f64 = s.iter().skip(RIGID_STATES_12).take(n_actuators).sum();
    if act > 1e-4 {
        return "motor/actuator";
    }
    // Element states couple with the rigid body (inflow responds to heave, and back), so
    // only a mode they dominate is theirs.
    let element: f64 = s.iter().skip(RIGID_STATES_12 + n_actuators).sum();
    if element > 0.5 {
        return "inflow";
    }
    let (pos, alt) = (get(0) + get(1), get(2));
    let (u, v, w) = (get(3), get(4), get(5));
    let (ex, ey, ez) = (get(6), get(7), get(8));
    let (p, q, r) = (get(9), get(10), get(11));
    let lon = u + w + ey + q;
    let lat = v + ex + ez + p + r;
    if zero {
        if pos + alt >= 0.5 {
            return "position";
        }
        if ez >= 0.5 {
            return "heading";
        }
    }
    let complex = lam.im > 0.0;
    // A slow mode that is mostly displacement (e.g. the altitude oscillation from the
    // density gradient in hover) is a position mode too. Shares alone would also call so
    // any slow mode that drifts far (the yaw subsidence of canted hover rotors, y_E 0.63):
    // a simple real one must belong to the displacement states by participation.
    let displacement = match part {
        Some(f) if !complex => f.iter().take(3).sum::<f64>(),
        _ => pos + alt,
    };
    if displacement >= 0.5 && lam.norm() < 0.1 {
        return "position";
    }
    let (u, v, w, ex, ey, ez, p, q, r, lon, lat) = match part {
        Some(f) if !complex => {
            let g = |i: usize| f.get(i).copied().unwrap_or(0.0);
            (g(3), g(4), g(5), g(6), g(7), g(8), g(9), g(10), g(11), g(3) + g(5) + g(7) + g(10), g(4) + g(6) + g(8) + g(9) + g(11))
        }
        _ => (u, v, w, ex, ey, ez, p, q, r, lon, lat),
    };
    if lon >= lat {
        if complex {
            if u >= w {
                "phugoid"
            } else {
                "short period"
            }
        } else if w >= u && w >= ey + q {
            "heave"
        } else if ey + q >= u {
            "pitch subsidence"
        } else {
            "phugoid"
        }
    } else {
        let (roll, yaw) = (ex + p, ez + r);
        if complex {
            if yaw >= roll {
                "dutch roll"
            } else {
                "lateral phugoid"
            }
        } else if yaw >= roll && yaw >= v {
            "yaw"
        } else if v >= roll {
            "lateral phugoid"
        } else if p > ex {
            "roll subsidence"
        } else {
            "spiral"
        }
    }
}
