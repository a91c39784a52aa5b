//! The prepared BEMT rotor and one pass of the element loop over it: the SIMD kernel
//! (eight elements per block, `wide::f64x8`; exp, ln, acos and Prandtl's factor by
//! `lanes`), with the blade loads summed into rotor-axis forces and moments.

use std::f64::consts::PI;

use wide::f64x8;

use super::schema::BemtInflow;
use crate::aero::airfoil::PreparedAirfoil;
use crate::lanes::x8;
use crate::loads::ElementFlow;
use crate::rotor::common::RotorOperating;
use crate::rotor::{vrs, vrs_young};

/// Per-element values the scalar code (per-annulus momentum) reads.
#[derive(Clone, Debug, Default, PartialEq)]
pub(super) struct ElementArrays {
    /// m
    pub(super) r: Vec<f64>,
    /// 4π r dr / N (m²): the annulus-sector area factor of the per-element momentum.
    pub(super) annulus: Vec<f64>,
}

/// One element while preparing.
pub(super) struct Lane {
    pub(super) r: f64,
    pub(super) chord_dr: f64,
    pub(super) twist: f64,
    pub(super) psi: f64,
    pub(super) x: f64,
    pub(super) chord: f64,
    pub(super) azimuth: usize,
}

impl Lane {
    /// A zero-weight lane that fills the last block.
    pub(super) fn padding(r_tip: f64) -> Self {
        Lane { r: 0.5 * r_tip, chord_dr: 0.0, twist: 0.0, psi: 0.0, x: 0.5, chord: 0.0, azimuth: 0 }
    }
}

/// Elements per SIMD block of the element loop.
pub(super) const LANES: usize = 8;

/// Eight consecutive elements, as the SIMD loop reads them (one load per quantity).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Block {
    /// m
    pub(super) r: f64x8,
    /// c·dr·b/N (m²)
    pub(super) chord_dr: f64x8,
    /// cos and sin of the twist (the blade angle at zero collective)
    pub(super) cos_twist: f64x8,
    pub(super) sin_twist: f64x8,
    pub(super) cos_psi: f64x8,
    pub(super) sin_psi: f64x8,
    /// m
    pub(super) chord: f64x8,
    /// Prandtl exponents times |sin φ|: (b/2)(1 − x)/x and (b/2)(x − x_h)/x_h.
    pub(super) tip: f64x8,
    pub(super) hub: f64x8,
    /// Azimuth index of each lane (the per-pass cyclic-pitch table).
    pub(super) azimuth: [usize; LANES],
}

impl Block {
    pub(super) fn new(l: &[Lane], half_blades: f64, hub_x: f64) -> Self {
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
pub(super) const CYCLIC_TABLE: usize = 64;

/// Induced velocity field over the disc (m/s, along rotor +z):
/// v(r, ψ) = v₀ + (r/R)(v_s sin ψ + v_c cos ψ).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct InflowField {
    /// Uniform part v₀, m/s.
    pub v0: f64,
    /// Sine (lateral) gradient v_s, m/s.
    pub vs: f64,
    /// Cosine (longitudinal) gradient v_c, m/s.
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
    /// In-plane force along y (N).
    pub fy: f64,
    /// Hub moments (N·m) about x and y.
    pub mx: f64,
    /// Hub moment about y (N·m).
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
    pub(super) fn extrapolated(&self, dv: f64) -> PassSums {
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

/// Everything one element sees and produces, for diagnostics.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ElementDiagnostic {
    /// Radius of the element, m.
    pub r_m: f64,
    /// Azimuth ψ, rad.
    pub psi_rad: f64,
    /// Angle of attack of the element, rad.
    pub alpha_rad: f64,
    /// Lift coefficient.
    pub cl: f64,
    /// Drag coefficient.
    pub cd: f64,
    /// Thrust and torque of the element (N, N·m; for all blades at that azimuth share).
    pub thrust_n: f64,
    /// Torque of the element, N·m.
    pub torque_nm: f64,
    /// Prandtl tip-loss factor F.
    pub tip_loss: f64,
}

/// Per-evaluation operating point of the element loop.
#[derive(Clone, Copy, Debug)]
pub(super) struct Kinematics {
    pub(super) rho: f64,
    /// ρ/μ (s/m²)
    pub(super) rho_over_mu: f64,
    pub(super) omega: f64,
    pub(super) vx: f64,
    pub(super) vy: f64,
    pub(super) vz: f64,
    pub(super) wx: f64,
    pub(super) wy: f64,
    pub(super) wz: f64,
    pub(super) theta0: f64,
    pub(super) theta_c: f64,
    pub(super) theta_s: f64,
}

/// A BEMT rotor prepared for evaluation: blade elements, airfoil and coefficients (paper §5.3).
#[derive(Clone, Debug, PartialEq)]
pub struct PreparedBemt {
    pub(super) airfoil: PreparedAirfoil,
    pub(super) lift_slope: f64,
    pub(super) e: ElementArrays,
    pub(super) blocks: Vec<Block>,
    /// [`Self::blocks`] on 4 azimuths (empty when the azimuth count is not a multiple of 4
    /// above 4).
    pub(super) coarse_blocks: Vec<Block>,
    /// Azimuthal positions.
    pub(super) azimuths: usize,
    pub(super) spin: f64,
    pub(super) tip_loss: bool,
    pub(crate) inflow: BemtInflow,
    pub(super) passes: usize,
    pub(super) vrs: vrs::JohnsonVrs,
    pub(super) young_vrs: vrs_young::YoungVrs,
    pub(super) re_exponent: f64,
    pub(super) re_lift_exponent: f64,
    pub(super) inv_re_ref: f64,
    /// Σ b c dr (m²): blade area.
    pub(super) blade_area: f64,
    /// Blade sums of the inflow's linear-aerodynamics start.
    pub(super) start: LinearStart,
}

/// Blade sums of the linear-aerodynamics thrust that starts the uniform inflow
/// (`PreparedBemt::linear_start`); w = c·dr·b/N, β = twist − α₀ (rad), sums over elements.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct LinearStart {
    /// Σ w (m²), Σ w r (m³), Σ w r² (m⁴)
    pub(super) w: f64,
    pub(super) w_r: f64,
    pub(super) w_r2: f64,
    /// Σ w β (m²), Σ w β r² (m⁴)
    pub(super) w_beta: f64,
    pub(super) w_beta_r2: f64,
    /// Chord at 0.75 R (m), for the Reynolds scaling of the lift.
    pub(super) chord_75: f64,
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

    pub(super) fn kinematics(&self, flow: &ElementFlow, op: &RotorOperating, omega: f64, theta0: f64) -> Kinematics {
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
    pub(super) fn pass<const SLOPES: bool>(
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
    pub(super) fn pass_local<const SLOPES: bool>(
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
    pub(super) fn pass_over<const SLOPES: bool>(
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
}
