//! The inflow solutions over passes of the element loop: uniform momentum inflow (with the
//! vortex-ring-state laws), per-annulus momentum, Pitt–Peters dynamic inflow, thrust
//! control; and the axial loads and wrench of a pass.

use super::kernel::{ElementDiagnostic, InflowField, Kinematics, PassSums, PreparedBemt};
use super::schema::{BemtInflow, MAX_ELEMENTS};
use crate::loads::{ElementFlow, Wrench};
use crate::rotor::common::{AxialLoads, Disc, RotorOperating};
use crate::rotor::{dynamic_inflow, inflow};

/// A uniform-inflow BEMT solution with its details.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BemtSolution {
    /// Loads and slopes of the converged pass.
    pub sums: PassSums,
    /// Uniform induced velocity (m/s, along rotor +z).
    pub induced_velocity_m_s: f64,
    /// Rotor speed (rad/s): the input, or the one found by thrust control.
    pub speed_rad_s: f64,
    /// Collective (rad): the input, or the one found by thrust control.
    pub collective_rad: f64,
}

impl PreparedBemt {
    /// Uniform-inflow induced velocity of thrust `t` (m/s, along +z).
    pub(super) fn momentum_inflow(&self, t: f64, rho: f64, disc: &Disc, flow: &ElementFlow) -> f64 {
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
    pub(super) fn consistent_inflow(&self, tk: f64, slope: f64, vk: f64, near: bool, rho: f64, disc: &Disc, flow: &ElementFlow) -> f64 {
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
    pub(super) fn glauert_consistent(
        &self,
        tk: f64,
        slope: f64,
        vk: f64,
        start: f64,
        rho: f64,
        disc: &Disc,
        flow: &ElementFlow,
    ) -> Option<f64> {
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
    pub(super) fn solve_annulus(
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
    pub(super) fn linear_start(&self, k: &Kinematics, rho: f64, disc: &Disc, flow: &ElementFlow) -> f64 {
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
    pub(super) fn thrust_control(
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

    pub(super) fn pp_disc(&self, disc: &Disc, flow: &ElementFlow) -> dynamic_inflow::PittPetersDisc {
        dynamic_inflow::PittPetersDisc { density: flow.air.density, area_m2: disc.area_m2, radius_m: disc.radius_m, spin: self.spin }
    }

    /// Blade loads with a given inflow field (classical control, or thrust control with
    /// the collective or speed solved at that inflow): sums and speed.
    pub(super) fn loads_with_field(&self, flow: &ElementFlow, op: &RotorOperating, disc: &Disc, field: InflowField) -> (PassSums, f64) {
        if op.thrust_demand_n.is_finite() {
            let (s, _, omega, _) = self.thrust_control(flow, op, disc, None, Some(field));
            (s, omega)
        } else {
            self.loads_at(flow, op, disc, field)
        }
    }

    /// Pitt–Peters forcing (T, T_1s, T_1c) (N) of a pass: T_1s = Σ dT (r/R) sin ψ etc.
    pub(super) fn pp_forcing(&self, s: &PassSums, disc: &Disc) -> [f64; 3] {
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
