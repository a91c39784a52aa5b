//! Mean induced velocity of a rotor disc from momentum theory, with a continuous bridge
//! through the vortex-ring state (paper section 5.3: "momentum theory", DESIGN.md:
//! "inflow: uniform momentum, vortex-ring-state extension").
//!
//! # Conventions
//! Everything here is normalised by the hover induced velocity v_h = √(|T| / (2ρA)):
//! `x = Vx / v_h` is the edgewise (in-plane) speed of the disc relative to the air, ≥ 0, and
//! `d = Vz / v_h` is the axial speed along the rotor z axis, **positive downwards in rotor
//! axes**, i.e. the rotor moving toward its own wake: descent for a lifting rotor
//! (`flow.velocity.z` of an upright rotor). Internally the classical climb-positive
//! `z = −d` is used, as in Johnson's report. λ = v / v_h is the induced velocity, positive
//! along the wake (rotor +z) for positive thrust.
//!
//! # Momentum theory (Glauert)
//! λ² · (x² + (z + λ)²) = 1, i.e. v = v_h² / √(Vx² + (v − Vz)²) in dimensional form.
//! For x = 0 it has the closed forms
//! * climb and hover (normal working state): λ = −z/2 + √((z/2)² + 1),
//! * windmill brake state (d ≥ 2): λ = d/2 − √((d/2)² − 1),
//!
//! and no physical solution in between (vortex ring and turbulent wake states).
//! The quartic is solved by a safeguarded Halley iteration inside a bracket that isolates
//! the wanted root (see [`momentum`]); from the initial guesses used here it takes 1 to 3
//! iterations in hover, climb and forward flight (at most 6 anywhere, in the corner of the
//! vortex-ring region near x = 0.7), to a relative error below 1e-13.
//!
//! # Vortex-ring bridge: Johnson's baseline model
//! W. Johnson, "Model for Vortex Ring State Influence on Rotorcraft Flight Dynamics",
//! NASA/TP-2005-213477 (2005), baseline model (report pp. 14 and 23-24, as cited by the
//! public implementation `iff-gsc/LADAC`, `inducedVelocityBaselineModel.m`, which we read
//! to check the parameters; no code was copied). Climb-positive, normalised by v_h:
//! * for x < x_C = 0.75 the momentum solution is replaced between
//!   z_A = −1.5 + 0.2 (x/x_C)² (on the normal-working branch) and
//!   z_B = −2.1 + 0.2 (x/x_C)² (on the windmill branch) by a cubic in z;
//! * for x/x_C > 0.5 the LADAC implementation narrows the interval,
//!   z_B ← z_B + 0.7 (z_A − z_B)(2x/x_C − 1)³. We adopt it: without it the cubic misses
//!   the (then unique) momentum solution at x = x_C by 0.07 v_h, with it by 0.001 v_h.
//!
//! Our cubic differs from the TP's on purpose. The TP (Table 3, step 2.2, as transcribed by
//! LADAC and independently by Eyas `vortex_ring_reference.hpp` and a HELI-04 reference
//! kernel) uses v = b z + c z² + d z³, no constant term, fitted to the
//! value and slope at A and to the value at B, so it is only C⁰ at B. We use the cubic
//! Hermite interpolant of the value **and slope** at both A and B, so λ(x, z) is C¹ across
//! both ends (slopes from implicit differentiation of the quartic, exact). At x = 0 the
//! bridge peaks at λ ≈ 2.013 near z = −1.55 and both cubics give λ(z_B) = 0.7298 and
//! λ(z_A) = 2.0; in between ours is lower, by up to 0.41 at z = −1.9 (1.20 against 1.61).
//!
//! The last, small step is ours as well: for 0.70 ≤ x < 0.75 the bridge is blended into
//! the momentum solution with a C¹ smoothstep weight, so λ is continuous (and C¹) across
//! x = x_C too. There the momentum solution is unique (the three-root region of the
//! quartic ends at the cusp x = (256/27)^¼ / (2√2) ≈ 0.6204, z ≈ −1.755).
//!
//! Outside the bridge the branch is chosen where the quartic has three roots: the largest
//! (normal working state) for z ≥ z_A and the smallest (windmill) for z ≤ z_B. The folds of
//! both branches lie strictly inside (z_B, z_A) for every x < x_C, so each chosen branch is
//! smooth where it is used.

use crate::wide_n::WideN;

/// Johnson's baseline: z_A at x = 0 (climb-positive, normalised).
pub const VZ_A0: f64 = -1.5;
/// Johnson's baseline: z_B at x = 0 (climb-positive, normalised).
pub const VZ_B0: f64 = -2.1;
/// Johnson's baseline: edgewise speed beyond which momentum theory is used everywhere.
pub const VX_C: f64 = 0.75;
/// Start of the C¹ blend of the bridge into momentum theory (ours).
pub const VX_BLEND: f64 = 0.70;

/// Beyond this normalised speed √(x² + z²), λ = 1/√(x² + z²) to better than 1e-12.
const FAR_FIELD: f64 = 1.0e6;
/// Halley stops when the relative step falls below this and returns that last step: Halley
/// converges cubically, so the error after it is of order (1e-5)³ = 1e-15 times a modest
/// constant (checked against bisection to 1e-13 over the whole envelope in the tests).
const STEP_TOL: f64 = 1.0e-5;
const MAX_ITER: usize = 60;

/// Which root of the momentum quartic to take where it has three.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Branch {
    /// Largest root: hover, climb, forward flight, slow descent.
    NormalWorking,
    /// Smallest root: fast descent (windmill brake state).
    Windmill,
}

/// Hover induced velocity v_h = √(|T| / (2ρA)) (m/s). Zero for zero thrust.
#[inline]
pub fn hover_induced_velocity(thrust_n: f64, density_kg_m3: f64, disc_area_m2: f64) -> f64 {
    (thrust_n.abs() / (2.0 * density_kg_m3 * disc_area_m2)).sqrt()
}

/// Plain momentum theory in axial flight, normal working state (m/s):
/// v = −V_c/2 + √((V_c/2)² + v_h²), with `climb_m_s` = V_c positive upwards (along the
/// thrust). Valid for climb, hover and descent slower than 2 v_h (beyond which it is no
/// longer physical). For tests and quick estimates.
pub fn momentum_climb(v_h: f64, climb_m_s: f64) -> f64 {
    let half = 0.5 * climb_m_s;
    let r = (half * half + v_h * v_h).sqrt();
    if half > 0.0 {
        v_h * v_h / (half + r) // same value, without cancellation
    } else {
        r - half
    }
}

/// Plain momentum theory in the windmill brake state (m/s): v = V_d/2 − √((V_d/2)² − v_h²)
/// with `descent_m_s` = V_d ≥ 2 v_h positive downwards. NaN for slower descent.
pub fn momentum_windmill(v_h: f64, descent_m_s: f64) -> f64 {
    let half = 0.5 * descent_m_s;
    v_h * v_h / (half + (half * half - v_h * v_h).sqrt())
}

/// Mean induced velocity (m/s) of a disc with hover induced velocity `v_h` ≥ 0 (m/s), edgewise
/// speed `vx` (m/s, sign ignored) and axial speed `vz` (m/s, positive downwards in rotor axes:
/// descent). Momentum theory with Johnson's vortex-ring bridge; see the module doc.
/// Zero when `v_h` is zero; NaN when an input is NaN.
#[inline]
pub fn induced_velocity(v_h: f64, vx: f64, vz: f64) -> f64 {
    if v_h > 0.0 {
        let inv = 1.0 / v_h;
        v_h * normalized_induced_velocity(vx * inv, vz * inv)
    } else if v_h == 0.0 && !vx.is_nan() && !vz.is_nan() {
        0.0
    } else {
        f64::NAN
    }
}

/// Induced velocity (m/s) for a signed thrust `thrust_n` (along the rotor −z axis). For
/// negative thrust the problem is mirrored about the disc plane: v(−T, Vz) = −v(T, −Vz), so
/// the result is negative (wake toward rotor −z).
#[inline]
pub fn induced_velocity_for_thrust(thrust_n: f64, density_kg_m3: f64, disc_area_m2: f64, vx: f64, vz: f64) -> f64 {
    // 1/v_h = √(2ρA/|T|) and v_h = |T|/(2ρA) · (1/v_h): one division and one square root on
    // the critical path instead of two divisions and a square root.
    let t = thrust_n.abs();
    let two_rho_a = 2.0 * density_kg_m3 * disc_area_m2;
    // Hot path, one branch: finite non-zero thrust, v_h and 1/v_h normal. The mirror for
    // negative thrust is a multiplication by ±1 (bit-identical to the negations below).
    let inv_vh = (two_rho_a / t).sqrt();
    let v_h = t * inv_vh / two_rho_a;
    if t < f64::INFINITY && v_h > 0.0 && inv_vh < f64::INFINITY {
        let sign = 1.0_f64.copysign(thrust_n);
        return sign * (v_h * normalized_induced_velocity(vx * inv_vh, sign * vz * inv_vh));
    }
    // Zero, infinite or NaN thrust, or a v_h that under- or overflows.
    let vz = if thrust_n < 0.0 { -vz } else { vz };
    let v = induced_velocity(hover_induced_velocity(t, density_kg_m3, disc_area_m2), vx, vz);
    if thrust_n < 0.0 {
        -v
    } else {
        v
    }
}

/// [`induced_velocity_for_thrust`] given the hover induced velocity v_h = √(|T|/(2ρA)), its
/// reciprocal and the sign of the thrust (±1), for models that know v_h without dividing by
/// the thrust (the fixed-pitch performance model: v_h ∝ |V_tip|). `None` when v_h or 1/v_h
/// is not a normal number (zero or infinite thrust): the caller takes the general path.
#[inline]
pub(crate) fn induced_velocity_from_hover(v_h: f64, inv_vh: f64, sign: f64, vx2: f64, vz: f64) -> Option<f64> {
    if v_h > 0.0 && v_h < f64::INFINITY && inv_vh < f64::INFINITY {
        Some(sign * (v_h * normalized_induced_velocity_sq(vx2 * inv_vh * inv_vh, sign * vz * inv_vh)))
    } else {
        None
    }
}

/// [`induced_velocity_from_hover`] of 4N rotors, when every lane takes the hot path of
/// [`normalized_induced_velocity`] (the region of [`fast_root`] and its convergence); `None`
/// otherwise, and the caller evaluates the lanes one by one. Lane for lane the same IEEE
/// operations in the same order as the scalar path (no fused operations), so the same bits:
/// the engine's groups of identical rotors use it.
#[inline]
pub(crate) fn induced_velocity_from_hover_lanes<const N: usize>(
    v_h: WideN<N>,
    inv_vh: WideN<N>,
    sign: WideN<N>,
    vx2: WideN<N>,
    vz: WideN<N>,
) -> Option<WideN<N>> {
    let sp = WideN::<N>::splat;
    let zero = WideN::<N>::ZERO;
    let hot = v_h.simd_gt(zero) & v_h.simd_lt(sp(f64::INFINITY)) & inv_vh.simd_lt(sp(f64::INFINITY));
    if !hot.all() {
        return None;
    }
    let x2 = vx2 * inv_vh * inv_vh;
    let d = sign * vz * inv_vh;
    // normalized_induced_velocity_sq's hot branch: x² ≥ x_C² or z = −d ≥ 0, then fast_root.
    let z = d ^ sp(-0.0);
    if !(x2.simd_ge(sp(VX_C * VX_C)) | z.simd_ge(zero)).all() {
        return None;
    }
    let l = fast_root_lanes(x2, z)?;
    Some(sign * (v_h * l))
}

/// [`fast_root`] on 4N lanes (see [`induced_velocity_for_thrust_lanes`]): each lane stops
/// at its own convergence with the scalar stop rule; `None` if any lane would decline.
#[inline(always)]
fn fast_root_lanes<const N: usize>(x2: WideN<N>, z: WideN<N>) -> Option<WideN<N>> {
    let sp = WideN::<N>::splat;
    let zero = WideN::<N>::ZERO;
    let one = sp(1.0);
    let z2 = z * z;
    let region = (z.simd_ge(zero) | (z2.simd_lt(sp(8.0) * x2) & z2.simd_le(sp(4.0) + x2))) & (x2 + z2).simd_le(sp(FAR_FIELD * FAR_FIELD));
    if !region.all() {
        return None;
    }
    // axial_normal_working(z)
    let half = sp(0.5) * z;
    let r = (half * half + one).sqrt();
    // Each division only when some lane takes its side: a lifting rotor in level flight or
    // descent (z ≤ 0) and at moderate x needs neither, and the divider is the kernel's
    // bottleneck (the same bits either way).
    let climb = half.simd_gt(zero);
    let l_ax = if climb.any() { climb.select(one / (half + r), r - half) } else { r - half };
    let hi = l_ax * sp(1.0 + 1e-12);
    // forward_guess(x2, l_ax)
    let a = x2 * l_ax * l_ax;
    let near = a.simd_lt(sp(1.0e3));
    let guess = l_ax * (sp(0.5) * ((a * a + sp(4.0)).sqrt() - a)).sqrt();
    let mut l = if near.all() { guess } else { near.select(guess, one / x2.sqrt()) };
    let mut active = zero.simd_eq(zero);
    let mut root = zero;
    for _ in 0..FAST_MAX_ITER {
        let u = z + l;
        let s = x2 + u * u;
        let ll = l * l;
        let f = ll * s - one;
        let lu = l * u;
        let a = l * (s + lu);
        let b = s + sp(4.0) * lu + ll;
        let step = sp(-2.0) * f * a / (sp(4.0) * a * a - f * b);
        let next = l + step;
        let done = step.abs().simd_le(sp(STEP_TOL) * l) & active;
        root = done.select(next, root);
        active = active & !done;
        if active.none() {
            return Some(root);
        }
        l = active.select(next, l);
        if !((l.simd_gt(zero) & l.simd_le(hi)) | !active).all() {
            return None;
        }
    }
    None
}

/// Normalised induced velocity λ = v/v_h at normalised edgewise speed `x` = Vx/v_h (sign
/// ignored) and axial speed `d` = Vz/v_h positive downwards (descent). See the module doc.
///
/// Hot path (inlined): hover, climb and forward flight with a unique root (`fast_root`);
/// everything else (vortex-ring bridge, windmill, far field, NaN) goes to the general
/// solver, out of line.
#[inline]
pub fn normalized_induced_velocity(x: f64, d: f64) -> f64 {
    normalized_induced_velocity_sq(x * x, d)
}

/// [`normalized_induced_velocity`] from x² (the hot path needs only x², which saves the
/// rotor kernels a square root).
#[inline]
pub(crate) fn normalized_induced_velocity_sq(x2: f64, d: f64) -> f64 {
    let z = -d;
    // x ≥ x_C, or z ≥ 0 ≥ z_A: momentum theory on the normal-working branch (NaN: false).
    if x2 >= VX_C * VX_C || z >= 0.0 {
        if let Some((l, _)) = fast_root(x2, z) {
            return l;
        }
    }
    normalized_induced_velocity_general(x2.sqrt(), d)
}

#[inline(never)]
fn normalized_induced_velocity_general(x: f64, d: f64) -> f64 {
    if x.is_nan() || d.is_nan() {
        return f64::NAN;
    }
    let x = x.abs();
    let z = -d;
    let s2 = x * x + z * z;
    if s2 > FAR_FIELD * FAR_FIELD {
        // λ ≈ 1/√(x² + (z+λ)²) with λ/s < 1e-12: also covers infinite speeds (λ = 0).
        return 1.0 / s2.sqrt();
    }
    if x >= VX_C {
        return momentum(x, z, Branch::NormalWorking);
    }
    let (za, zb) = bridge_ends(x);
    if z >= za {
        return momentum(x, z, Branch::NormalWorking);
    }
    if z <= zb {
        return momentum(x, z, Branch::Windmill);
    }
    let h = bridge(x, z, za, zb);
    if x <= VX_BLEND {
        h
    } else {
        let mt = momentum(x, z, Branch::NormalWorking);
        let t = (VX_C - x) / (VX_C - VX_BLEND);
        let w = t * t * (3.0 - 2.0 * t);
        mt + w * (h - mt)
    }
}

/// Ends (z_A, z_B) of Johnson's baseline bridge, climb-positive, for x < x_C.
#[inline]
pub fn bridge_ends(x: f64) -> (f64, f64) {
    let r = x / VX_C;
    let q = 0.2 * r * r;
    let za = VZ_A0 + q;
    let mut zb = VZ_B0 + q;
    if r > 0.5 {
        let k = 2.0 * r - 1.0;
        zb += 0.7 * (za - zb) * k * k * k;
    }
    (za, zb)
}

/// Cubic Hermite bridge between B (windmill) and A (normal working) at climb-positive z.
fn bridge(x: f64, z: f64, za: f64, zb: f64) -> f64 {
    let la = momentum(x, za, Branch::NormalWorking);
    let lb = momentum(x, zb, Branch::Windmill);
    let sa = slope_dz(x, za, la);
    let sb = slope_dz(x, zb, lb);
    let h = za - zb;
    let t = (z - zb) / h;
    let t2 = t * t;
    let t3 = t2 * t;
    let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
    let h10 = t3 - 2.0 * t2 + t;
    let h01 = 3.0 * t2 - 2.0 * t3;
    let h11 = t3 - t2;
    h00 * lb + h10 * h * sb + h01 * la + h11 * h * sa
}

/// dλ/dz (climb-positive z) on a momentum branch at its root λ: −P_z / P_λ.
#[inline]
fn slope_dz(x: f64, z: f64, lambda: f64) -> f64 {
    let u = z + lambda;
    let s = x * x + u * u;
    -lambda * u / (s + lambda * u)
}

/// Normal-working root of the axial quartic (x = 0): −z/2 + √((z/2)² + 1), without
/// cancellation in climb. An upper bound of every root for x ≥ 0.
#[inline]
fn axial_normal_working(z: f64) -> f64 {
    let half = 0.5 * z;
    let r = (half * half + 1.0).sqrt();
    if half > 0.0 {
        1.0 / (half + r)
    } else {
        r - half
    }
}

/// Turns an axial (x = 0) root λ₀ into a forward-flight guess: the exact solution of
/// λ²(x² + 1/λ₀²·(λ/λ₀)²) = 1, i.e. λ = λ₀ √((√(a² + 4) − a)/2) with a = x²λ₀². Exact for
/// x = 0 and for level flight through λ₀ = 1, and asymptotically exact at high speed.
/// (The difference form avoids a division; it is accurate to ~a²·1e-16, so large a switch to
/// the asymptote λ₀/√a.)
#[inline]
fn forward_guess(x2: f64, lambda0: f64) -> f64 {
    let a = x2 * lambda0 * lambda0;
    if a < 1.0e3 {
        lambda0 * (0.5 * ((a * a + 4.0).sqrt() - a)).sqrt()
    } else {
        1.0 / x2.sqrt()
    }
}

#[inline]
fn residual(x2: f64, z: f64, l: f64) -> f64 {
    let u = z + l;
    l * l * (x2 + u * u) - 1.0
}

/// Root of the momentum quartic P(λ) = λ²(x² + (z+λ)²) − 1 on the requested branch
/// (climb-positive z, x ≥ 0, finite).
///
/// P(0) = −1 and P has, for λ > 0, critical points only when z < 0 and z² ≥ 8x², at
/// c₁,₂ = (3|z| ∓ √(z² − 8x²))/4 (local maximum, then minimum). The bracket [lo, hi] is
/// chosen between critical points so that P increases on it and changes sign: the largest
/// root lies in [c₂, λ_ax] when P(c₂) < 0, the smallest in [0, min(c₁, λ_ax)] when
/// P(c₁) > 0 (λ_ax: axial normal-working root, P(λ_ax) ≥ 0). If the wanted root
/// does not exist the other one is returned, so the function is total. Halley steps that
/// leave the bracket are replaced by a Newton step or, failing that, bisection: at most `MAX_ITER` iterations, never a hang.
pub fn momentum(x: f64, z: f64, branch: Branch) -> f64 {
    solve(x, z, branch).0
}

/// Iterations of [`fast_root`] before it hands over to the bracketed solver.
const FAST_MAX_ITER: usize = 4;

/// The root of the momentum quartic where it is unique and the forward guess is good:
/// z ≥ 0 (climb, hover), or z < 0 with z² < 8x² (no critical point of P for λ > 0, so
/// P increases from P(0) = −1 through a single root) and z² ≤ 4 + x² (the region where
/// [`solve`] starts from the same normal-working guess, [`forward_guess`]), inside the far
/// field. There the bracket of [`solve`] is never needed in practice: this takes the same
/// Halley steps from the same guess with the same stop rule (so the same accuracy, and
/// almost always the same bits), without the bracket bookkeeping. `None` (the caller uses
/// the general solver) outside that region, if a step leaves (0, λ_ax] (λ_ax bounds the
/// root) or if it has not converged after [`FAST_MAX_ITER`] steps.
/// Returns the root and the number of Halley steps.
#[inline(always)]
fn fast_root(x2: f64, z: f64) -> Option<(f64, usize)> {
    let z2 = z * z;
    if !((z >= 0.0 || (z2 < 8.0 * x2 && z2 <= 4.0 + x2)) && x2 + z2 <= FAR_FIELD * FAR_FIELD) {
        return None;
    }
    let l_ax = axial_normal_working(z);
    let hi = l_ax * (1.0 + 1e-12);
    let mut l = forward_guess(x2, l_ax);
    for k in 1..=FAST_MAX_ITER {
        let u = z + l;
        let s = x2 + u * u;
        let ll = l * l;
        let f = ll * s - 1.0;
        let lu = l * u;
        // Halley with P' = 2a, P'' = 2b: −2PP'/(2P'² − PP'') = −2Pa/(4a² − Pb).
        let a = l * (s + lu);
        let b = s + 4.0 * lu + ll;
        let step = -2.0 * f * a / (4.0 * a * a - f * b);
        if step.abs() <= STEP_TOL * l {
            return Some((l + step, k));
        }
        l += step;
        if !(l > 0.0 && l <= hi) {
            return None;
        }
    }
    None
}

/// [`momentum`] with the number of Halley iterations taken.
#[inline(always)]
fn solve(x: f64, z: f64, branch: Branch) -> (f64, usize) {
    if let Some(r) = fast_root(x * x, z) {
        return r;
    }
    solve_bracketed(x, z, branch)
}

/// The safeguarded Halley iteration of [`momentum`], without the [`fast_root`] shortcut.
fn solve_bracketed(x: f64, z: f64, branch: Branch) -> (f64, usize) {
    let x2 = x * x;
    let l_ax = axial_normal_working(z);
    // λ_ax bounds every root (P(λ_ax) ≥ 0 and P increases beyond the largest root); it is
    // enlarged by 1e-12 so that a root equal to it (x = 0) never sits on the bracket end,
    // where rounding would push the steps out of the bracket.
    let hi_ax = l_ax * (1.0 + 1e-12);
    let mut lo = 0.0;
    let mut hi = hi_ax;
    let disc = z * z - 8.0 * x2;
    let mut windmill_like = false;
    if z < 0.0 && disc >= 0.0 {
        let d = -z;
        let r = disc.sqrt();
        let c1 = 0.25 * (3.0 * d - r);
        let c2 = 0.25 * (3.0 * d + r);
        let upper = match branch {
            Branch::NormalWorking => residual(x2, z, c2) < 0.0,
            Branch::Windmill => residual(x2, z, c1) <= 0.0,
        };
        if upper {
            lo = c2;
        } else {
            hi = hi.min(c1);
            windmill_like = true;
        }
    }
    // Initial guess.
    let mut l = if z < 0.0 && (windmill_like || z * z > 4.0 + x2) {
        // Windmill-like: the flow through the disc is upward, λ ≈ 1/√(x² + z²) at speed.
        let d = -z;
        let l0 = if d >= 2.0 {
            let half = 0.5 * d;
            1.0 / (half + (half * half - 1.0).sqrt())
        } else {
            1.0 / (x2 + d * d).sqrt()
        };
        let gw = forward_guess(x2, l0);
        if windmill_like {
            gw
        } else {
            // Unique root, either kind: keep the better of the two guesses.
            let gn = forward_guess(x2, l_ax);
            if residual(x2, z, gw).abs() < residual(x2, z, gn).abs() {
                gw
            } else {
                gn
            }
        }
    } else {
        forward_guess(x2, l_ax)
    };
    if !(l >= lo && l <= hi) {
        l = 0.5 * (lo + hi);
    }
    let mut iterations = 0;
    while iterations < MAX_ITER {
        iterations += 1;
        let u = z + l;
        let s = x2 + u * u;
        let f = l * l * s - 1.0;
        if f == 0.0 {
            return (l, iterations);
        }
        if f < 0.0 {
            lo = l;
        } else {
            hi = l;
        }
        let lu = l * u;
        let fp = 2.0 * l * (s + lu);
        let fpp = 2.0 * s + 8.0 * lu + 2.0 * l * l;
        let step = -2.0 * f * fp / (2.0 * fp * fp - f * fpp);
        if step.abs() <= STEP_TOL * l {
            // Converged Halley step (it may cross a bracket end by rounding only).
            return (l + step, iterations);
        }
        let next = l + step;
        l = if next >= lo && next <= hi {
            next
        } else {
            // Halley left the bracket: try Newton, else bisect.
            let newton = l - f / fp;
            if newton >= lo && newton <= hi {
                newton
            } else {
                0.5 * (lo + hi)
            }
        };
        if hi - lo <= 4.0 * f64::EPSILON * hi {
            break;
        }
    }
    (l, iterations)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Bisection to full precision on the requested branch (reference for the solver).
    fn reference(x: f64, z: f64, branch: Branch) -> f64 {
        let x2 = x * x;
        let mut lo = 0.0;
        let mut hi = axial_normal_working(z).min(if x > 0.0 { 1.0 / x } else { f64::INFINITY });
        let disc = z * z - 8.0 * x2;
        if z < 0.0 && disc >= 0.0 {
            let c1 = 0.25 * (-3.0 * z - disc.sqrt());
            let c2 = 0.25 * (-3.0 * z + disc.sqrt());
            let upper = match branch {
                Branch::NormalWorking => residual(x2, z, c2) < 0.0,
                Branch::Windmill => residual(x2, z, c1) <= 0.0,
            };
            if upper {
                lo = c2;
                hi = axial_normal_working(z);
            } else {
                hi = hi.min(c1);
            }
        }
        for _ in 0..200 {
            let m = 0.5 * (lo + hi);
            if residual(x2, z, m) < 0.0 {
                lo = m;
            } else {
                hi = m;
            }
        }
        0.5 * (lo + hi)
    }

    #[test]
    fn solver_matches_bisection_over_the_envelope() {
        // Relative error 1e-13: the bisection reference is exact to a few ulps; Halley's stop
        // rule leaves an error of order (1e-8)³.
        let mut worst = 0.0_f64;
        let mut xs = vec![0.0, 1e-6, 0.01, 0.1, 0.3, 0.5, 0.6, 0.62, 0.7, 0.74, 0.75, 1.0, 2.0];
        xs.extend([3.0, 5.0, 10.0, 30.0, 100.0, 1e3, 1e5]);
        for &x in &xs {
            for k in 0..=400 {
                let d = -10.0 + 0.05 * k as f64; // descent-positive, −10 … 10
                let z = -d;
                // Each branch where it is used (and at the bridge ends); elsewhere a branch
                // may sit on a fold, where the root is ill-conditioned and never used.
                let (za, zb) = if x < VX_C { bridge_ends(x) } else { (f64::NEG_INFINITY, 0.0) };
                let mut branches = vec![];
                if z >= za - 1e-9 {
                    branches.push(Branch::NormalWorking);
                }
                if z <= zb + 1e-9 {
                    branches.push(Branch::Windmill);
                }
                for branch in branches {
                    let got = momentum(x, z, branch);
                    let want = reference(x, z, branch);
                    let e = ((got - want) / want).abs();
                    worst = worst.max(e);
                    assert!(e < 1e-13, "x={x} d={d} {branch:?}: {got} vs {want}");
                    assert!(residual(x * x, z, got).abs() < 1e-12);
                }
            }
        }
        assert!(worst < 1e-13);
    }

    #[test]
    fn fast_root_matches_the_bracketed_solver_and_bisection() {
        // Dense sweep of the fast region (hover, climb, forward flight, moderate descent at
        // speed): the shortcut must take it (almost) everywhere, agree with the bracketed
        // solver to 1e-14 and with bisection to 1e-13, like the solver itself.
        let (mut taken, mut total, mut worst, mut most) = (0, 0, 0.0_f64, 0);
        for i in 0..=400 {
            let x = 0.025 * i as f64; // 0 … 10
            for k in 0..=400 {
                let z = -5.0 + 0.025 * k as f64; // descent 5 … climb 5
                let z2 = z * z;
                if !(z >= 0.0 || (z2 < 8.0 * x * x && z2 <= 4.0 + x * x)) {
                    continue;
                }
                total += 1;
                let Some((got, n)) = fast_root(x * x, z) else { continue };
                taken += 1;
                most = most.max(n);
                let (want, _) = solve_bracketed(x, z, Branch::NormalWorking);
                assert!(((got - want) / want).abs() < 1e-14, "x={x} z={z}: {got} vs {want}");
                let exact = reference(x, z, Branch::NormalWorking);
                worst = worst.max(((got - exact) / exact).abs());
            }
        }
        eprintln!("fast root: {taken}/{total} points, at most {most} steps, worst {worst:e}");
        assert!(worst < 1e-13, "{worst:e}");
        assert!(taken as f64 >= 0.99 * total as f64, "{taken}/{total}");
        // The benchmark's lift rotors at 27.5 m/s and its pusher: two steps.
        assert_eq!(fast_root(3.8 * 3.8, -0.76).map(|r| r.1), Some(2));
        assert_eq!(fast_root(0.39 * 0.39, 2.0).map(|r| r.1), Some(2));
        // Outside its region it declines.
        assert!(fast_root(0.3 * 0.3, -1.8).is_none() && fast_root(0.0, -2.5).is_none());
    }

    #[test]
    fn climb_and_hover_match_closed_form() {
        // Agreement with the exact axial momentum formula to 1e-10 relative (the brief's
        // tolerance; the solver is in fact exact to ~1e-15 here).
        let vh = 7.3;
        for k in 0..=200 {
            let vc = -1.5 * vh + 0.1 * k as f64 * vh; // from slow descent to fast climb
            if vc < -1.5 * vh + 1e-9 {
                continue; // z_A: the bridge starts here
            }
            let got = induced_velocity(vh, 0.0, -vc);
            let want = momentum_climb(vh, vc);
            assert!(((got - want) / want).abs() < 1e-10, "Vc={vc}: {got} vs {want}");
        }
        assert!((induced_velocity(vh, 0.0, 0.0) - vh).abs() < 1e-14);
    }

    #[test]
    fn windmill_matches_closed_form() {
        let vh = 4.0;
        for k in 0..=300 {
            let vd = 2.1 * vh + 0.1 * k as f64 * vh;
            let got = induced_velocity(vh, 0.0, vd);
            let want = momentum_windmill(vh, vd);
            assert!(((got - want) / want).abs() < 1e-10, "Vd={vd}: {got} vs {want}");
        }
    }

    #[test]
    fn level_flight_matches_closed_form() {
        // λ⁴ + x²λ² = 1 → λ² = (√(x⁴ + 4) − x²)/2.
        for k in 0..=100 {
            let x = 0.1 * k as f64;
            let want = ((x.powi(4) + 4.0).sqrt() - x * x).mul_add(0.5, 0.0).sqrt();
            let got = normalized_induced_velocity(x, 0.0);
            assert!(((got - want) / want).abs() < 1e-12, "x={x}");
        }
    }

    /// Samples λ on a fine grid along d for fixed x (or along x for fixed d) and returns the
    /// largest jump between neighbours and the largest jump of the finite-difference slope.
    fn max_jumps(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> (f64, f64) {
        let h = (b - a) / n as f64;
        let vals: Vec<f64> = (0..=n).map(|i| f(a + h * i as f64)).collect();
        let mut jump = 0.0_f64;
        let mut dslope = 0.0_f64;
        for i in 1..=n {
            jump = jump.max((vals[i] - vals[i - 1]).abs());
            if i >= 2 {
                let s1 = (vals[i - 1] - vals[i - 2]) / h;
                let s2 = (vals[i] - vals[i - 1]) / h;
                dslope = dslope.max((s2 - s1).abs());
            }
        }
        (jump, dslope)
    }

    #[test]
    fn continuous_and_c1_through_the_vortex_ring_state_in_vz() {
        // Step 1e-5 in d: a C⁰ curve with slope ≤ ~5 jumps ≤ 5e-5; a C¹ curve with curvature
        // ≤ ~50 changes its difference slope by ≤ ~5e-4 per step. A jump in value (or slope)
        // would show up as O(0.01) or more.
        for k in 0..=40 {
            let x = 0.025 * k as f64; // 0 … 1, across x_C and the blend
            let n = 400_000;
            let (jump, dslope) = max_jumps(|d| normalized_induced_velocity(x, d), 0.5, 4.5, n);
            assert!(jump < 1e-4, "x={x}: jump {jump}");
            assert!(dslope < 5e-3, "x={x}: slope jump {dslope}");
        }
    }

    #[test]
    fn continuous_and_c1_in_vx() {
        for k in 0..=60 {
            let d = 0.5 + 0.05 * k as f64; // 0.5 … 3.5 descent, through A, B and the VRS
            let n = 200_000;
            let (jump, dslope) = max_jumps(|x| normalized_induced_velocity(x, d), 0.0, 1.5, n);
            assert!(jump < 1e-4, "d={d}: jump {jump}");
            assert!(dslope < 5e-2, "d={d}: slope jump {dslope}");
        }
    }

    #[test]
    fn bridge_is_johnson_shaped_at_zero_edgewise_speed() {
        // End values from the closed forms, and a single maximum near 2 in between.
        let la = normalized_induced_velocity(0.0, 1.5);
        let lb = normalized_induced_velocity(0.0, 2.1);
        assert!((la - 2.0).abs() < 1e-12);
        assert!((lb - (1.05 - (1.05_f64 * 1.05 - 1.0).sqrt())).abs() < 1e-12);
        let peak = (0..=600).map(|i| normalized_induced_velocity(0.0, 1.5 + 0.001 * i as f64)).fold(0.0, f64::max);
        assert!(peak > 2.0 && peak < 2.05, "{peak}");
    }

    #[test]
    fn far_field_and_degenerate_inputs() {
        assert_eq!(induced_velocity(0.0, 10.0, -3.0), 0.0);
        assert!(induced_velocity(f64::NAN, 1.0, 1.0).is_nan());
        assert!(induced_velocity(1.0, f64::NAN, 1.0).is_nan());
        assert!(induced_velocity(1.0, 1.0, f64::NAN).is_nan());
        assert_eq!(induced_velocity(1.0, f64::INFINITY, 0.0), 0.0);
        assert_eq!(induced_velocity(1.0, 0.0, f64::NEG_INFINITY), 0.0);
        // Tiny thrust at speed: v ≈ v_h²/V.
        let v = induced_velocity(1e-8, 30.0, 0.0);
        assert!((v - 1e-16 / 30.0).abs() < 1e-28);
        // Negative thrust mirrors.
        let up = induced_velocity_for_thrust(100.0, 1.2, 1.0, 3.0, -2.0);
        let down = induced_velocity_for_thrust(-100.0, 1.2, 1.0, 3.0, 2.0);
        assert_eq!(up, -down);
    }

    #[test]
    fn iteration_count_is_small() {
        // Histogram over the envelope used by the accuracy test; the hot regimes (hover,
        // climb, forward flight) must take at most 4 iterations, the whole envelope few.
        let mut hist = [0usize; MAX_ITER + 1];
        let mut worst_hot = 0;
        for i in 0..=200 {
            let x = 0.05 * i as f64; // 0 … 10
            for k in 0..=400 {
                let d = -10.0 + 0.05 * k as f64;
                let z = -d;
                let (za, zb) = if x < VX_C { bridge_ends(x) } else { (f64::NEG_INFINITY, 0.0) };
                let branch = if z >= za { Branch::NormalWorking } else { Branch::Windmill };
                if x < VX_C && z < za && z > zb {
                    continue;
                }
                let (_, n) = solve(x, z, branch);
                hist[n] += 1;
                if z >= -0.5 {
                    worst_hot = worst_hot.max(n);
                }
            }
        }
        let worst = hist.iter().rposition(|&c| c > 0).unwrap();
        eprintln!("iterations histogram: {:?}", &hist[..=worst]);
        // Counts include the final, converged step.
        assert!(worst_hot <= 3, "hot regime took {worst_hot} iterations");
        assert!(worst <= 6, "worst case took {worst} iterations");
    }
}
