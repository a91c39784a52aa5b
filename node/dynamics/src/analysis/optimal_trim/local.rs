//! The evaluation state of one local search in the trim space: F and the criterion at a
//! point, their finite differences (with the effector-local columns of `space.rs`), the
//! active limits and the Newton restoration into the tube |F| ≤ p; and, for the reference
//! SQP, the same as a `sqp::Problem` (the criterion's terms in epigraph form).

use nalgebra::{DMatrix, DVector};

use super::criteria::{components, Terms};
use crate::analysis::linear::{correction, norm, Limit};
use crate::analysis::space::TrimSpace;
use crate::analysis::sqp;
use crate::rotor::RotorOutput;

/// Central-difference step, scaled units (as the trim's; see `trim::solver`).
const FD_STEP: f64 = 1e-6;
/// Forward-difference step: near the optimum of h·|f''| + ε·|f|/h (ε = 2.2e-16).
const FD_STEP_FORWARD: f64 = 3e-8;
/// A limit is active within this distance (scaled units).
const ACTIVE_TOL: f64 = 1e-9;
/// Feasibility slack on the limits (scaled units).
pub(super) const FEAS_TOL: f64 = 1e-10;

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

/// Where a local search ends and its iterations.
pub(crate) struct LocalResult {
    pub z: Vec<f64>,
    pub iterations: usize,
}

impl From<sqp::Solution> for LocalResult {
    fn from(s: sqp::Solution) -> Self {
        Self { z: s.z, iterations: s.iterations }
    }
}

/// The SQP's linearization: F, every term's components c/s and their derivatives by finite
/// differences (the same evaluations as J; effector-local columns as in [`Local::derivatives`]).
fn linearize(local: &mut Local, z: &[f64]) -> Option<sqp::Linearization> {
    let n = z.len();
    let m = local.space.n_eq;
    let nt = local.terms.list.len();
    let mut buf = Vec::new();
    let mut read = |local: &mut Local, z: &[f64]| -> Option<(Vec<f64>, Vec<Vec<f64>>)> {
        local.eval(z, f64::INFINITY)?;
        let mut cs = Vec::with_capacity(nt);
        for &(q, _, s) in &local.terms.list {
            components(q, &local.rotors, &mut buf);
            cs.push(buf.iter().map(|v| v / s).collect());
        }
        Some((local.f.clone(), cs))
    };
    let (f0, c0) = read(local, z)?;
    let rotors_center = local.rotors.clone();
    let mut jac = DMatrix::zeros(m, n);
    let mut grads: Vec<Vec<Vec<f64>>> = c0.iter().map(|c| vec![vec![0.0; n]; c.len()]).collect();
    let mut zt = z.to_vec();
    let values = local.limit_values(z);
    for j in 0..n {
        let (up, down) = local.fd_steps(&values, j);
        local.rotors.copy_from_slice(&rotors_center);
        if local.space.is_local(j) {
            // Effector-local column (space.rs): F moves by its elements' wrench change.
            let (wp, cp) = local.partial_components(&mut zt, z, j, up)?;
            let (wm, cm) = local.partial_components(&mut zt, z, j, -down)?;
            let df = local.space.wrench_to_f(wp.force - wm.force, wp.moment - wm.moment);
            for i in 0..m {
                jac[(i, j)] = if i < 6 { df[i] / (up + down) } else { 0.0 };
            }
            for k in 0..nt {
                for i in 0..c0[k].len() {
                    grads[k][i][j] = (cp[k][i] - cm[k][i]) / (up + down);
                }
            }
            continue;
        }
        local.rotors.copy_from_slice(&rotors_center);
        let (fp, cp) = if up > 0.0 {
            zt[j] = z[j] + up;
            read(local, &zt)?
        } else {
            (f0.clone(), c0.clone())
        };
        let (fm, cm) = if down > 0.0 {
            zt[j] = z[j] - down;
            read(local, &zt)?
        } else {
            (f0.clone(), c0.clone())
        };
        zt[j] = z[j];
        for i in 0..m {
            jac[(i, j)] = (fp[i] - fm[i]) / (up + down);
        }
        for k in 0..nt {
            for i in 0..c0[k].len() {
                grads[k][i][j] = (cp[k][i] - cm[k][i]) / (up + down);
            }
        }
    }
    Some(sqp::Linearization { f: f0, jac, comps: c0.into_iter().zip(grads).collect() })
}

impl sqp::Problem for Local<'_, '_> {
    fn linearize(&mut self, z: &[f64]) -> Option<sqp::Linearization> {
        linearize(self, z)
    }

    fn weight(&self, k: usize) -> f64 {
        self.terms.list[k].1
    }

    fn limits(&self) -> &[Limit] {
        &self.space.limits
    }

    fn violation(&self, z: &[f64]) -> f64 {
        self.space.violation(z)
    }

    fn active(&self, z: &[f64]) -> Vec<(usize, f64)> {
        Local::active(self, z)
    }

    fn restore(&mut self, z: &mut [f64], p: f64, iterations: usize) -> Option<f64> {
        Local::restore(self, z, p, iterations)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::optimal_trim::criteria::Criterion;
    use crate::dynamics::Environment;
    use crate::model::Aircraft;
    use crate::trim::{trim, FlightCondition, TrimOptions};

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
