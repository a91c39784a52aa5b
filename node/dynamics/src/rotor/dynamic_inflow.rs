//! Pitt–Peters three-state dynamic inflow (paper 5.4 "non-uniform rotor inflow models").
//!
//! # Model
//! Pitt, D. M. & Peters, D. A., "Theoretical prediction of dynamic-inflow derivatives",
//! *Vertica* 5(1), 1981, pp. 21–34, in the form of Peters & HaQuang, "Dynamic inflow for
//! practical applications", *JAHS* 33(4), 1988 (wake-skew function X = tan(χ/2)):
//!
//! \[M\]·λ̇ + \[V\]\[L̃\]⁻¹·λ = C   (time in rotor revolutions t̄ = Ωt),
//!
//! with the inflow field λ(r, ψ) = λ₀ + λ_s (r/R) sin ψ + λ_c (r/R) cos ψ (ψ from the
//! downstream side of the disc, in the sense of rotation: the code's ψ, see [`super::bemt`]).
//!
//! **Constants and signs used here.** Pitt & Peters write the forcing as the aerodynamic
//! thrust, roll and pitch moment coefficients (C_T, C_L, C_M) with
//! M = diag(8/(3π)·…, −16/(45π), −16/(45π)) and negative diagonal moment terms of L; their
//! moments are minus the first thrust harmonics used here,
//! C_L = −C_1s, C_M = −C_1c with C_1s = Σ dT (r/R) sin ψ/(ρA(ΩR)²), C_1c the same with
//! cos ψ. Multiplying the two moment rows by −1 gives the all-positive form used here:
//!
//! * M = diag(8/(3π), 16/(45π), 16/(45π)). M₁₁ = 8/(3π) is the apparent mass of an
//!   impermeable disc (uniform pressure, Tuckerman) that Pitt & Peters use for the
//!   uniform state; M₂₂ = M₃₃ = 16/(45π) come from their pressure-distribution solution.
//!   Some later sources use M₁₁ = 128/(75π) (the value for the p ~ √(1−r²) loading of the
//!   same potential-flow solution); it changes only the hover time constant
//!   τ = M₁₁/(4 λ₀ Ω) (test `pitt_peters_hover_time_constant`).
//! * L̃ (wind-aligned harmonics: c along the downstream direction, s perpendicular),
//!   a = 15π/64:
//!   ```text
//!   | 1/2   0          −a X     |
//!   | 0     2(1+X²)    0        |
//!   | a X   0          2(1−X²)  |
//!   ```
//!   (Peters & HaQuang's symmetric L̃ with its moment rows and columns multiplied by −1 as
//!   above: the off-diagonal pair changes sign once). The steady λ_c/λ₀ = (15π/32)·X under
//!   pure thrust is the Pitt–Peters longitudinal gradient (more inflow at the rear).
//! * V = diag(V_T, V_m, V_m): V_T = √(μ² + λ²) (total flow through the disc) and the
//!   mass-flow parameter V_m = (μ² + λ(λ + λ_i))/V_T, λ = λ_i − μ_z the total inflow.
//!
//! **Dimensional states.** The states are the induced velocities v = λ·ΩR (m/s) and the
//! forcing the thrust harmonics F = (T, T_1s, T_1c) (N, T_1s = Σ dT (r/R) sin ψ): with
//! these the equations read M ρAR·v̇ + ρA·V_dim·L̃⁻¹·v = F, with no Ω in them, so a stopped
//! or accelerating rotor has no singular state. In hover: M₁₁ρAR v̇₀ + 2ρA v₀² = T, the
//! momentum result at equilibrium, with the perturbation time constant M₁₁R/(4v₀) =
//! M₁₁/(4λ₀Ω).
//!
//! **Limits.** Momentum-based: like Glauert's theory it has no physical solution in the
//! vortex-ring state (V_T is floored at [`FLOW_FLOOR_M_S`] there), and X is limited to 1
//! (χ ≤ 90°, windmill flow beyond). Hub rates do not enter the inflow equations.

use std::f64::consts::PI;

/// M₁₁ (uniform state).
pub const M_UNIFORM: f64 = 8.0 / (3.0 * PI);
/// M₂₂ = M₃₃ (first-harmonic states).
pub const M_HARMONIC: f64 = 16.0 / (45.0 * PI);
/// Skew coupling of L̃: 15π/64.
pub const SKEW_COUPLING: f64 = 15.0 * PI / 64.0;
/// Smooth floor of the flow through the disc (m/s), V_T = √(V² + floor²).
pub const FLOW_FLOOR_M_S: f64 = 0.05;

/// Names of the three states, after the rotor's element name.
pub const STATE_NAMES: [&str; 3] = ["v0", "v1s", "v1c"];

/// The disc the equations are written for, and the air.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PittPetersDisc {
    /// kg/m³
    pub density: f64,
    /// πR² (m²)
    pub area_m2: f64,
    /// R (m)
    pub radius_m: f64,
    /// Spin sign s (+1 Ccw, −1 Cw): sets where the downstream azimuth is.
    pub spin: f64,
}

/// ρA·V·L̃⁻¹·v − F, the residual whose zero is the steady inflow (N; rows 0, s, c in the
/// rotor's harmonics). `hub` is the hub velocity relative to the air in rotor axes
/// (z > 0 toward the wake, as everywhere in [`super`]); `v` = (v₀, v_s, v_c) (m/s);
/// `forcing` = (T, T_1s, T_1c) (N).
pub fn residual(d: &PittPetersDisc, hub: [f64; 3], v: [f64; 3], forcing: [f64; 3]) -> [f64; 3] {
    let [vx, vy, vz] = hub;
    let vxy = (vx * vx + vy * vy).sqrt();
    // Azimuth of the downstream direction: e_r(ψ)·(−V_xy/|V_xy|) = cos(ψ − ψ_d).
    let (cd, sd) = if vxy > 1e-12 { (vx / vxy, -d.spin * vy / vxy) } else { (1.0, 0.0) };
    let lambda = v[0] - vz; // total flow through the disc, along +z
    let vt = (vxy * vxy + lambda * lambda + FLOW_FLOOR_M_S * FLOW_FLOOR_M_S).sqrt();
    let vm = (vxy * vxy + lambda * (lambda + v[0])) / vt;
    // tan(χ/2) = sin χ/(1 + cos χ), sin χ = V_xy/V_T, cos χ = λ/V_T.
    let x = (vxy / (vt + lambda).max(1e-12)).min(1.0);
    let a = SKEW_COUPLING * x;
    // Wind-aligned harmonics.
    let rot = |s: f64, c: f64| (-c * sd + s * cd, c * cd + s * sd);
    let (vs_w, vc_w) = rot(v[1], v[2]);
    let (fs_w, fc_w) = rot(forcing[1], forcing[2]);
    // Inverse of the {0, c} block [[1/2, −a],[a, 2(1−X²)]] and of the s entry.
    let w = 2.0 * (1.0 - x * x);
    let det = 0.5 * w + a * a;
    let (i00, i0c, ic0, icc) = (w / det, a / det, -a / det, 0.5 / det);
    let iss = 1.0 / (2.0 * (1.0 + x * x));
    let ra = d.density * d.area_m2;
    let h0 = ra * vt * (i00 * v[0] + i0c * vc_w) - forcing[0];
    let hc_w = ra * vm * (ic0 * v[0] + icc * vc_w) - fc_w;
    let hs_w = ra * vm * iss * vs_w - fs_w;
    // Back to rotor harmonics (the inverse rotation).
    let hs = hs_w * cd + hc_w * sd;
    let hc = -hs_w * sd + hc_w * cd;
    [h0, hs, hc]
}

/// v̇ = −(M ρAR)⁻¹ · [`residual`] (m/s²).
pub fn derivative(d: &PittPetersDisc, hub: [f64; 3], v: [f64; 3], forcing: [f64; 3]) -> [f64; 3] {
    let h = residual(d, hub, v, forcing);
    let k = d.density * d.area_m2 * d.radius_m;
    [-h[0] / (M_UNIFORM * k), -h[1] / (M_HARMONIC * k), -h[2] / (M_HARMONIC * k)]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn disc() -> PittPetersDisc {
        PittPetersDisc { density: 1.225, area_m2: PI * 25.0, radius_m: 5.0, spin: 1.0 }
    }

    /// Hover: the steady uniform state is momentum theory, T = 2ρA v₀² (up to the flow
    /// floor, 0.05 m/s against v₀ ≈ 10 m/s: 1e-5 relative).
    #[test]
    fn hover_equilibrium_is_momentum_theory() {
        let d = disc();
        let t = 20_000.0;
        let vh = (t / (2.0 * d.density * d.area_m2)).sqrt();
        let h = residual(&d, [0.0; 3], [vh, 0.0, 0.0], [t, 0.0, 0.0]);
        assert!(h[0].abs() < 1e-4 * t, "{h:?}");
        assert_eq!(h[1], 0.0);
    }

    /// Forward flight, pure thrust: the equilibrium has λ_c/λ₀ = (15π/32)·tan(χ/2) (the
    /// Pitt–Peters longitudinal gradient, more inflow downstream) and no lateral gradient,
    /// whatever the edgewise flow direction and spin: the moment rows vanish there.
    #[test]
    fn skewed_wake_gradient() {
        for (vx, vy, spin) in [(20.0f64, 0.0f64, 1.0), (0.0, 20.0, 1.0), (0.0, 20.0, -1.0), (-14.0, 14.0, -1.0)] {
            let d = PittPetersDisc { spin, ..disc() };
            let v0 = 3.0;
            let vxy: f64 = (vx * vx + vy * vy).sqrt();
            let vt = (vxy * vxy + v0 * v0 + FLOW_FLOOR_M_S * FLOW_FLOOR_M_S).sqrt();
            let along = 15.0 * PI / 32.0 * (vxy / (vt + v0)) * v0;
            // Downstream azimuth ψ_d: cos ψ_d = vx/|V|, sin ψ_d = −s vy/|V|; a gradient
            // `along` in the direction ψ_d is v_c = along·cos ψ_d, v_s = along·sin ψ_d.
            let (cd, sd) = (vx / vxy, -spin * vy / vxy);
            let h = residual(&d, [vx, vy, 0.0], [v0, along * sd, along * cd], [0.0; 3]);
            let scale = d.density * d.area_m2 * v0 * vt;
            assert!(h[1].abs() < 1e-12 * scale && h[2].abs() < 1e-12 * scale, "{vx},{vy},{spin}: {h:?}");
            // And the gradient is not zero: the other sign leaves a residual.
            let h = residual(&d, [vx, vy, 0.0], [v0, -along * sd, -along * cd], [0.0; 3]);
            assert!(h[1].abs() + h[2].abs() > 0.1 * scale, "{h:?}");
        }
    }
}
