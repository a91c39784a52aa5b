//! The grouped element kernels of the state derivative: elements of one kind that the plan
//! ([`crate::model::plan`]) gathered into groups of four are evaluated on SIMD lanes
//! (`wide::f64x4`), each lane with the operations of the general path
//! ([`element_wrench`](super::element_wrench)) in the same order, so the sums are
//! bit-identical to it.

use wide::f64x4;

use super::frame::{Frame, WrenchSum};
use crate::aero::interp::atan2_x4;
use crate::loads::Wrench;
use crate::model::plan::{
    CoefficientGroupKernel, CoefficientRotorKernel, FlatPlateGroupKernel, LanePoses, PlanarGroupKernel, PlanarModel, RotorGroupKernel,
};
use crate::wide_n::{Lane, WideN};

/// Runs `f` out of line: the general path of the elements of a group that left its hot
/// path, so that it is not inlined at every kernel.
#[cold]
#[inline(never)]
pub(super) fn cold<R>(f: impl FnOnce() -> R) -> R {
    f()
}

/// [`element_wrench`](super::element_wrench) of a fixed k_T Ω² rotor, with its constants from the plan: the same
/// operations in the same order (bit-identical).
#[inline(always)]
pub(super) fn coefficient_rotor(k: &CoefficientRotorKernel, effectors: &[f64], effector_rates: Option<&[f64]>, frame: &Frame) -> Wrench {
    let (kt, kq) = k.model.at_density(frame.flow.air.density);
    let speed = k.speed.map_or(0.0, |i| effectors[i]);
    let w2 = speed * speed.abs();
    let force = k.axis * -(kt * w2);
    let mut m = -frame.omega.cross(k.h_per_speed * speed);
    if let (Some(rates), Some(s)) = (effector_rates, k.speed) {
        m -= k.h_per_speed * rates[s];
    }
    Wrench::new(force, m + (k.axis * (k.spin_sign * (kq * w2)) + k.position.cross(force)))
}

/// Adds the wrenches of a [`CoefficientGroupKernel`]'s rotors to `total`, lane by lane in
/// rotor order: T = k_T Ω|Ω|, Q = k_Q Ω|Ω| on lanes, then the shared [`add_axial_lanes`];
/// per lane the operations of [`coefficient_rotor`], so the same sums.
#[inline(always)]
pub(super) fn coefficient_group(
    g: &CoefficientGroupKernel,
    effectors: &[f64],
    effector_rates: Option<&[f64]>,
    frame: &Frame,
    total: &mut WrenchSum,
) {
    let sp = f64x4::splat;
    let one = sp(1.0);
    let scale = g.scaled.simd_eq(one).select(sp(frame.flow.air.density) * g.inv_rho_ref, one);
    let (kt, kq) = (g.kt * scale, g.kq * scale);
    let (mut speed, mut rate, mut has_rate) = ([0.0; 4], [0.0; 4], [0.0; 4]);
    for (j, r) in g.rotors.iter().enumerate() {
        speed[j] = r.speed.map_or(0.0, |i| effectors[i]);
        if let (Some(rates), Some(s)) = (effector_rates, r.speed) {
            (rate[j], has_rate[j]) = (rates[s], 1.0);
        }
    }
    let speed = f64x4::from(speed);
    let w2 = speed * speed.abs();
    let has_rate = f64x4::from(has_rate).simd_eq(one);
    let rates = has_rate.any().then(|| (WideN([f64x4::from(rate)]), WideN([has_rate])));
    let one_four = |v: [f64x4; 3]| v.map(|c| WideN([c]));
    let loads = [WideN([kt * w2]), WideN([kq * w2]), WideN([speed])];
    add_axial_lanes(
        &one_four(g.axis),
        &one_four(g.position),
        one_four(g.h_per_speed),
        WideN([g.spin_sign]),
        loads,
        rates,
        frame,
        g.rotors.len(),
        total,
    );
}

/// Adds the wrenches of a [`RotorGroupKernel`]'s 4N rotors to `total`, lane by lane in
/// element order (the lanes of [`crate::rotor::PreparedRotor::speed_driven_lanes`]), and
/// returns true; false (and nothing added) when a lane needs the scalar path. Per lane the
/// operations of [`element_wrench`](super::element_wrench), so the same sums.
#[inline(never)]
pub(super) fn rotor_group<const N: usize>(
    g: &RotorGroupKernel<N>,
    effectors: &[f64],
    effector_rates: Option<&[f64]>,
    frame: &Frame,
    total: &mut WrenchSum,
) -> bool {
    let p = &g.poses;
    let c = p.z_axis;
    // The in-plane speed squared v_x² + v_y² and the axial v_z.
    let [ex, ey, vz] = lane_local_velocity(p, frame);
    let vx2 = ex * ex + ey * ey;
    let (speed, rates) = lane_speeds(g, effectors, effector_rates);
    let Some((thrust, torque, omega)) = g.rotor.speed_driven_lanes(frame.flow.air.density, speed, vx2, vz) else {
        return false;
    };
    add_axial_lanes(&c, &p.position, g.h_per_speed, g.spin_sign, [thrust, torque, omega], rates, frame, 4 * N, total);
    true
}

/// Adds the wrenches of `lanes` axial rotors (the first lanes of N fours) to `total` in lane
/// order: thrust −T along the shaft `c`, gyroscopic −ω × (h·Ω), minus h·Ω̇ where the rate is
/// known (`rates`: the rates and the mask of the lanes that have one), reaction torque s·Q
/// along the shaft, r × F: per lane the operations of [`element_wrench`](super::element_wrench) (glam's cross
/// products written out), so the same sums.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn add_axial_lanes<const N: usize>(
    c: &[WideN<N>; 3],
    position: &[WideN<N>; 3],
    h: [WideN<N>; 3],
    spin_sign: WideN<N>,
    [thrust, torque, omega]: [WideN<N>; 3],
    rates: Option<(WideN<N>, WideN<N>)>,
    frame: &Frame,
    lanes: usize,
    total: &mut WrenchSum,
) {
    let [px, py, pz] = *position;
    let t = -thrust;
    let force = [c[0] * t, c[1] * t, c[2] * t];
    let [fx, fy, fz] = force;
    let o = frame.omega;
    let sp = WideN::<N>::splat;
    let (hx, hy, hz) = (h[0] * omega, h[1] * omega, h[2] * omega);
    let mut m = [-(sp(o.y) * hz - hy * sp(o.z)), -(sp(o.z) * hx - hz * sp(o.x)), -(sp(o.x) * hy - hx * sp(o.y))];
    if let Some((rate, mask)) = rates {
        for (mk, hk) in m.iter_mut().zip(h) {
            *mk = mask.select(*mk - hk * rate, *mk);
        }
    }
    let q = spin_sign * torque;
    let moment =
        [m[0] + (c[0] * q + (py * fz - fy * pz)), m[1] + (c[1] * q + (pz * fx - fz * px)), m[2] + (c[2] * q + (px * fy - fx * py))];
    for k in 0..N {
        add_lanes(total, lanes.saturating_sub(4 * k).min(4), force.map(|f| f.0[k]), moment.map(|m| m.0[k]));
    }
}

/// The lanes' rotor speeds (0 without a speed effector) and, when some lane has a known
/// speed rate, the rates with the mask of the lanes that have one. One slice read when the
/// speed effectors are consecutive (the plan's `speeds_from`), else lane by lane.
#[inline(always)]
fn lane_speeds<const N: usize>(
    g: &RotorGroupKernel<N>,
    effectors: &[f64],
    effector_rates: Option<&[f64]>,
) -> (WideN<N>, Option<(WideN<N>, WideN<N>)>) {
    let lanes = |v: &[f64]| WideN(std::array::from_fn(|k| f64x4::from([v[4 * k], v[4 * k + 1], v[4 * k + 2], v[4 * k + 3]])));
    if let Some(s0) = g.speeds_from {
        let speed = lanes(&effectors[s0..s0 + 4 * N]);
        let rates = effector_rates.map(|r| (lanes(&r[s0..s0 + 4 * N]), WideN::ZERO.simd_eq(WideN::ZERO)));
        return (speed, rates);
    }
    let (mut speed, mut rate, mut has_rate) = ([[0.0; 4]; N], [[0.0; 4]; N], [[0.0; 4]; N]);
    for (k, four) in g.lanes.iter().enumerate() {
        for (j, lane) in four.iter().enumerate() {
            speed[k][j] = lane.speed.map_or(0.0, |i| effectors[i]);
            if let (Some(rates), Some(s)) = (effector_rates, lane.speed) {
                (rate[k][j], has_rate[k][j]) = (rates[s], 1.0);
            }
        }
    }
    let rates = has_rate.iter().flatten().any(|&k| k != 0.0).then(|| (WideN::from(rate), WideN::from(has_rate).simd_eq(WideN::splat(1.0))));
    (WideN::from(speed), rates)
}

/// Adds the wrenches of a [`PlanarGroupKernel`]'s wings and control surfaces to `total`,
/// lane by lane in element order, and returns true; false (and nothing added) when a lane
/// needs the scalar path (zero airspeed, a flow angle or speed outside the hot path of
/// [`crate::aero::interp::atan2`] and `planar_loads`). Per lane the operations of
/// [`element_wrench`](super::element_wrench) (local airspeed), the models' `loads` and [`planar_wrench`](super::planar_wrench), in the
/// same order, so the same sums; only the coefficients (table look-up, fade factor) are
/// computed lane by lane in scalar code.
#[inline(never)]
pub(super) fn planar_group(g: &PlanarGroupKernel, effectors: &[f64], frame: &Frame, total: &mut WrenchSum) -> bool {
    let sp = f64x4::splat;
    let p = &g.poses;
    let [px, py, pz] = p.position;
    let [bx, by, bz] = lane_velocity(p, frame);
    // The element x and z components (to_element).
    let u = p.x_axis[0] * bx + p.x_axis[1] * by + p.x_axis[2] * bz;
    let w = p.z_axis[0] * bx + p.z_axis[1] * by + p.z_axis[2] * bz;
    // wing.rs / control_surface.rs `loads`.
    let v2 = u * u + w * w;
    let q = sp(0.5 * frame.flow.air.density) * v2;
    if q.simd_eq(f64x4::ZERO).any() {
        return false;
    }
    let Some(alpha) = atan2_x4(w, u) else { return false };
    // planar_loads's hot path: √v2 a normal number.
    let r = v2.sqrt();
    if !(r.simd_ge(sp(f64::MIN_POSITIVE)) & r.simd_lt(sp(f64::INFINITY))).all() {
        return false;
    }
    let (cl, cd, cm) = planar_coefficients(g, effectors, alpha.to_array());
    // planar_loads
    let half_rho = sp(0.5 * frame.flow.air.density);
    let qs = half_rho * v2 * g.area;
    let k = half_rho * r * g.area;
    let fx = k * (cl * w - cd * u);
    let fz = k * (-cl * u - cd * w);
    let my = qs * g.chord * cm;
    // planar_wrench
    let force = [p.x_axis[0] * fx + p.z_axis[0] * fz, p.x_axis[1] * fx + p.z_axis[1] * fz, p.x_axis[2] * fx + p.z_axis[2] * fz];
    let [gx, gy, gz] = force;
    let zero = f64x4::ZERO;
    let mx = zero + (p.y_axis[0] * my + (py * gz - gy * pz));
    let mym = zero + (p.y_axis[1] * my + (pz * gx - gz * px));
    let mz = zero + (p.y_axis[2] * my + (px * gy - gx * py));
    add_lanes(total, g.models.len(), force, [mx, mym, mz]);
    true
}

/// The lanes' (cl, cd, cm), lane by lane in scalar code (the models' own functions, with
/// constant lane numbers so that the values stay in registers: a loop over a lane array
/// stores scalars that the vector load then waits for); lanes past the models are zero.
#[inline(always)]
fn planar_coefficients(g: &PlanarGroupKernel, effectors: &[f64], alpha: [f64; 4]) -> (f64x4, f64x4, f64x4) {
    #[inline(always)]
    fn lane(g: &PlanarGroupKernel, effectors: &[f64], alpha: &[f64; 4], j: usize) -> (f64, f64, f64) {
        match g.models.get(j) {
            None => (0.0, 0.0, 0.0),
            Some(PlanarModel::Wing(wing)) => {
                let k = wing.polar().coefficients(alpha[j]);
                (k.cl, k.cd, k.cm)
            }
            Some(PlanarModel::Surface { surface, effector, gain }) => {
                let f = surface.attached_flow_factor(alpha[j]);
                let d = gain * effectors[*effector];
                (f * surface.dcl_per_rad * d, f * surface.dcd_per_rad * d.abs(), f * surface.dcm_per_rad * d)
            }
        }
    }
    let lane = |j| lane(g, effectors, &alpha, j);
    let (l0, l1, l2, l3) = (lane(0), lane(1), lane(2), lane(3));
    (f64x4::new([l0.0, l1.0, l2.0, l3.0]), f64x4::new([l0.1, l1.1, l2.1, l3.1]), f64x4::new([l0.2, l1.2, l2.2, l3.2]))
}

/// v_air + ω × r of each lane's origin, body axes (glam's cross and add, lane by lane).
#[inline(always)]
fn lane_velocity<T: Lane>(p: &LanePoses<T>, frame: &Frame) -> [T; 3] {
    let sp = T::splat;
    let (v, o) = (frame.v_air, frame.omega);
    let [px, py, pz] = p.position;
    [sp(v.x) + (sp(o.y) * pz - py * sp(o.z)), sp(v.y) + (sp(o.z) * px - pz * sp(o.x)), sp(v.z) + (sp(o.x) * py - px * sp(o.y))]
}

/// [`lane_velocity`] in element axes (to_element: one dot product per element axis).
#[inline(always)]
fn lane_local_velocity<T: Lane>(p: &LanePoses<T>, frame: &Frame) -> [T; 3] {
    let [bx, by, bz] = lane_velocity(p, frame);
    [p.x_axis, p.y_axis, p.z_axis].map(|a| a[0] * bx + a[1] * by + a[2] * bz)
}

/// Running sum of element wrenches as (F_x, F_y, F_z, M_x) and (M_y, M_z, 0, 0): each
/// component gets the same additions in the same order as `Wrench +=` (so the same bits),
/// two vector additions per wrench instead of six scalar ones.
/// Adds the wrenches of lanes `0..n` to `total`, in lane (element) order: the lane
/// components transposed into one (F, M_x) and one (M_y, M_z) vector per lane.
#[inline(always)]
fn add_lanes(total: &mut WrenchSum, n: usize, force: [f64x4; 3], moment: [f64x4; 3]) {
    let a = f64x4::transpose([force[0], force[1], force[2], moment[0]]);
    let b = f64x4::transpose([moment[1], moment[2], f64x4::ZERO, f64x4::ZERO]);
    for j in 0..n.min(4) {
        total.a += a[j];
        total.b += b[j];
    }
}

/// Adds the wrenches of a [`FlatPlateGroupKernel`]'s elements to `total`, lane by lane in
/// element order. Per lane the operations of [`element_wrench`](super::element_wrench) for a flat plate: local
/// airspeed v = Rᵀ(v_air + ω × r), local force −½ρ|v|·C_D·S·v (`AirframeDrag::loads`),
/// then [`general_wrench`](super::general_wrench) with its full 3×3 products (the zero local moment included).
#[inline(never)]
pub(super) fn flat_plate_group(g: &FlatPlateGroupKernel, frame: &Frame, total: &mut WrenchSum) {
    let sp = f64x4::splat;
    let p = &g.poses;
    let [px, py, pz] = p.position;
    let (a, b, c) = (p.x_axis, p.y_axis, p.z_axis);
    let [lx, ly, lz] = lane_local_velocity(p, frame);
    let length = (lx * lx + ly * ly + lz * lz).sqrt();
    let k = sp(-0.5 * frame.flow.air.density) * length * g.cds;
    let (lx, ly, lz) = (k * lx, k * ly, k * lz);
    // R·f (glam's mul_vec3: x axis·f.x + y axis·f.y + z axis·f.z).
    let force = [a[0] * lx + b[0] * ly + c[0] * lz, a[1] * lx + b[1] * ly + c[1] * lz, a[2] * lx + b[2] * ly + c[2] * lz];
    let [gx, gy, gz] = force;
    // R·0 (the zero local moment), then ZERO + (R·0 + r × f).
    let zero = f64x4::ZERO;
    let r0 = [a[0] * zero + b[0] * zero + c[0] * zero, a[1] * zero + b[1] * zero + c[1] * zero, a[2] * zero + b[2] * zero + c[2] * zero];
    let moment = [zero + (r0[0] + (py * gz - gy * pz)), zero + (r0[1] + (pz * gx - gz * px)), zero + (r0[2] + (px * gy - gx * py))];
    add_lanes(total, g.elements.len(), force, moment);
}
