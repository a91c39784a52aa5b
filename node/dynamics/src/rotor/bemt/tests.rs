//! The SIMD pass against the plain scalar one, and its slopes against differences.

use std::f64::consts::PI;

use super::kernel::{InflowField, Kinematics, PreparedBemt};
use super::prepare::interpolate;
use super::schema::BemtModel;
use crate::atmosphere::AirState;
use crate::loads::ElementFlow;
use crate::rotor::common::{Disc, RotorOperating};
use crate::rotor::Rotor;
use glam::DVec3;

/// The Lift+Cruise lift rotor's blade (`tests/data/lift_rotor_bemt_model.txt`, with a
/// cambered variant of its airfoil) and `extra` settings: the description and prepared.
fn blade(radial: usize, azimuthal: usize, extra: &str) -> (BemtModel, PreparedBemt) {
    let text = format!(
        "radius_m = 1.244\nblades = 3\nspin = \"cw\"\n[model]\ntype = \"bemt\"\nradial_elements = {radial}\nazimuthal_elements = {azimuthal}\n{extra}\nsections = [{{ r_over_radius = 0.2, chord_over_radius = 0.1254, twist_deg = 22.0 }}, {{ r_over_radius = 1.0, chord_over_radius = 0.1254, twist_deg = 10.0 }}]\nairfoil = {{ cn1 = 0.0447, cn2 = -0.0929, cn3 = 6.152, cn4 = 0.1469, relative_thickness = 0.1347, drag_at_90 = 1.836, friction_drag = 0.0085, angle_of_attack_no_lift_deg = -1.0, lift_slope_per_rad = 6.086, linear_lift_range_deg = 14.68, drag_bucket_drop = 0.01, linear_range_flatness = 7.673, linear_range_center_deg = 0.5 }}\n"
    );
    let rotor: Rotor = toml::from_str(&text).expect("rotor");
    let crate::rotor::RotorModel::Bemt(m) = &rotor.model else { unreachable!() };
    let prepared = m.prepare(rotor.blades, rotor.spin, Disc { radius_m: rotor.radius_m, area_m2: PI * rotor.radius_m * rotor.radius_m });
    (m.clone(), prepared)
}

/// The pass written the plain way, element by element with the standard library's
/// functions (angles through atan2, sin_cos of the full pitch, acos(exp) for Prandtl,
/// powf for the Reynolds scaling, the scalar airfoil): what the 4-lane loop must equal.
fn reference(b: &PreparedBemt, m: &BemtModel, k: &Kinematics, field: InflowField, radius: f64) -> [f64; 8] {
    let s = b.spin;
    let hub = m.hub_r_over_radius.unwrap_or(m.sections[0].r_over_radius);
    let (n_r, n_a) = (m.radial_elements, m.azimuthal_elements);
    let width = (1.0 - hub) / n_r as f64;
    let mut out = [0.0; 8];
    for i in 0..n_r {
        let x = hub + (i as f64 + 0.5) * width;
        let (c, tw) = interpolate(&m.sections, x);
        let (r, chord) = (x * radius, c * radius);
        let area = chord * width * radius * f64::from(3u8) / n_a as f64;
        for j in 0..n_a {
            let psi = 2.0 * PI * j as f64 / n_a as f64;
            let (sp, cp) = psi.sin_cos();
            let tangential = k.vx * sp + s * k.vy * cp + (k.omega - s * k.wz) * r;
            let perpendicular = field.v0 + x * (field.vs * sp + field.vc * cp) - k.vz - r * (s * k.wx * sp + k.wy * cp);
            let speed = tangential.hypot(perpendicular).max(1e-9);
            let phi = perpendicular.atan2(tangential);
            let pitch = tw.to_radians() + k.theta0 + k.theta_c * cp + k.theta_s * sp;
            let (sa, ca) = (pitch - phi).sin_cos();
            let (cl, cd, dcl, dcd) = b.airfoil.lift_drag_slopes(sa, ca);
            let mut aero = crate::aero::airfoil::LiftDrag { cl, cd };
            let sin_phi = (perpendicular / speed).abs().max(1e-9);
            let tip = if m.tip_loss {
                let g = |e: f64| (2.0 / PI) * (-e / sin_phi).exp().acos();
                g(1.5 * (1.0 - x) / x) * g(1.5 * (x - hub).max(0.0) / hub)
            } else {
                1.0
            };
            let reynolds = k.rho_over_mu * speed * chord / m.reynolds_reference;
            let drag_factor = reynolds.max(1e-9).powf(m.reynolds_drag_exponent);
            let cd = aero.cd * drag_factor;
            let lift_factor = reynolds.max(1e-9).powf(m.reynolds_lift_exponent);
            aero.cl *= lift_factor;
            let (dcl, dcd) = (dcl * lift_factor, dcd * drag_factor);
            let half_rho_s = 0.5 * k.rho * area * speed;
            let (lift, drag) = (half_rho_s * aero.cl * tip, half_rho_s * cd);
            let d_thrust = lift * tangential - drag * perpendicular;
            let d_inplane = -(lift * perpendicular + drag * tangential);
            let (up_u, ut_u) = (perpendicular / speed, tangential / speed);
            out[0] += d_thrust;
            out[1] += -r * d_inplane;
            out[2] += d_inplane * sp;
            out[3] += s * d_inplane * cp;
            out[4] += -s * r * d_thrust * sp;
            out[5] += -r * d_thrust * cp;
            let dt_dalpha = tip * dcl * tangential - dcd * perpendicular;
            out[6] += half_rho_s * (up_u * (aero.cl * tip * tangential - cd * perpendicular) / speed - dt_dalpha * ut_u / speed - cd);
            out[7] += half_rho_s * dt_dalpha;
        }
    }
    out
}

/// Without tip loss and Reynolds scaling the pass's ∂T/∂v₀ and ∂T/∂θ₀ are exact: they
/// equal central differences of the thrust (h = 1e−5 m/s and rad: truncation ~h²·T''',
/// ≲ 1e−7 of the thrust scale) to 1e−6 of the scale, in hover, edgewise flight with
/// cyclic and rates, and in descent with stalled and reversed elements.
#[test]
fn pass_slopes_are_the_derivatives_of_the_thrust() {
    let cases = [
        (DVec3::ZERO, DVec3::ZERO, 5.0, 0.05, 0.0),
        (DVec3::new(25.0, 4.0, -2.0), DVec3::new(0.3, -0.2, 0.1), 7.0, 0.1, 0.04),
        (DVec3::new(5.0, 0.0, 30.0), DVec3::ZERO, -3.0, 0.3, 0.0),
    ];
    let (_, b) = blade(8, 12, "tip_loss = false");
    for (n, (v, w, v0, theta0, cyc)) in cases.into_iter().enumerate() {
        let flow = ElementFlow { velocity: v, angular_velocity: w, air: AirState::sea_level() };
        let op =
            RotorOperating { cyclic_cos_rad: cyc, cyclic_sin_rad: -0.5 * cyc, collective_rad: theta0, ..RotorOperating::at_speed(130.0) };
        let thrust = |v0: f64, theta0: f64| {
            let k = b.kinematics(&flow, &op, op.speed_rad_s, theta0);
            b.pass::<false>(&k, InflowField { v0, ..Default::default() }, 1.244, None).thrust
        };
        let k = b.kinematics(&flow, &op, op.speed_rad_s, theta0);
        let sums = b.pass::<true>(&k, InflowField { v0, ..Default::default() }, 1.244, None);
        let h = 1e-5;
        let dv = (thrust(v0 + h, theta0) - thrust(v0 - h, theta0)) / (2.0 * h);
        let dth = (thrust(v0, theta0 + h) - thrust(v0, theta0 - h)) / (2.0 * h);
        let scale = sums.thrust.abs().max(100.0);
        assert!((sums.dthrust_dv - dv).abs() < 1e-6 * scale, "case {n}: dT/dv {} vs {dv}", sums.dthrust_dv);
        assert!((sums.dthrust_dtheta - dth).abs() < 1e-6 * scale * 10.0, "case {n}: dT/dθ {} vs {dth}", sums.dthrust_dtheta);
    }
}

/// Tolerance 1e−12 of the sum of |dT| (resp. |dQ|/r): the loop's functions are within
/// 1e−15 of the standard library's and each element's value goes through a few tens of
/// roundings; the passes are summed in a different order (8 lanes).
#[test]
fn simd_pass_equals_the_plain_scalar_pass() {
    // (elements, azimuths, group overrides, velocity, rates, inflow harmonics, collective, cyclic)
    type Case = (usize, usize, &'static str, DVec3, DVec3, [f64; 3], f64, f64);
    let cases: [Case; 8] = [
        // hover, no cyclic
        (8, 12, "", DVec3::ZERO, DVec3::ZERO, [0.0; 3], 0.05, 0.0),
        // edgewise with cyclic (the per-azimuth table), rates, Pitt–Peters harmonics
        (8, 12, "", DVec3::new(25.0, 4.0, -2.0), DVec3::new(0.3, -0.2, 0.1), [7.0, 0.5, -1.2], 0.1, 0.04),
        // cyclic with more azimuths than the table (per-lane sin_cos), Reynolds scaling
        (5, 70, "reynolds_drag_exponent = -0.5", DVec3::new(-15.0, 0.0, 3.0), DVec3::ZERO, [4.0, 0.0, 0.0], 0.2, -0.05),
        // Reynolds scaling of lift and drag (hover, cyclic through the table)
        (
            8,
            12,
            "reynolds_drag_exponent = -0.5\nreynolds_lift_exponent = 0.25",
            DVec3::new(3.0, 0.0, -1.0),
            DVec3::ZERO,
            [6.0, 0.0, 0.0],
            0.1,
            0.03,
        ),
        // lift scaling alone
        (6, 1, "reynolds_lift_exponent = 0.3", DVec3::new(0.0, 0.0, -8.0), DVec3::ZERO, [2.0, 0.0, 0.0], 0.15, 0.0),
        // windmill / descent, stalled and reversed elements, no tip loss
        (7, 9, "tip_loss = false", DVec3::new(5.0, 0.0, 30.0), DVec3::ZERO, [-3.0, 0.0, 0.0], 0.3, 0.0),
        // high advance ratio: reversed flow on the retreating side
        (10, 16, "hub_r_over_radius = 0.25", DVec3::new(90.0, -10.0, 1.0), DVec3::new(0.0, 0.5, 0.0), [2.0, 0.3, 1.5], -0.02, 0.08),
        // 1 azimuth (axial propeller), padded lanes
        (13, 1, "", DVec3::new(0.0, 0.0, -12.0), DVec3::ZERO, [3.0, 0.0, 0.0], 0.15, 0.0),
    ];
    for (n, (n_r, n_a, extra, v, w, inflow, theta0, cyc)) in cases.into_iter().enumerate() {
        let (text_model, b) = blade(n_r, n_a, extra);
        let flow = ElementFlow { velocity: v, angular_velocity: w, air: AirState::sea_level() };
        let op =
            RotorOperating { cyclic_cos_rad: cyc, cyclic_sin_rad: -0.5 * cyc, collective_rad: theta0, ..RotorOperating::at_speed(130.0) };
        let k = b.kinematics(&flow, &op, op.speed_rad_s, op.collective_rad);
        let field = InflowField { v0: inflow[0], vs: inflow[1], vc: inflow[2] };
        let fast = b.pass::<true>(&k, field, 1.244, None);
        let exact = reference(&b, &text_model, &k, field, 1.244);
        let mut diag = Vec::new();
        b.pass::<false>(&k, field, 1.244, Some(&mut diag));
        let scale_t: f64 = diag.iter().map(|d| d.thrust_n.abs()).sum::<f64>().max(1e-3);
        let scale_q: f64 = diag.iter().map(|d| (d.torque_nm / d.r_m).abs()).sum::<f64>().max(1e-3);
        let got = [fast.thrust, fast.torque, fast.fx, fast.fy, fast.mx, fast.my, fast.dthrust_dv, fast.dthrust_dtheta];
        let scales = [scale_t, scale_q * 1.244, scale_q, scale_q, scale_t * 1.244, scale_t * 1.244, scale_t, scale_t * 10.0];
        for q in 0..8 {
            let err = (got[q] - exact[q]).abs() / scales[q];
            assert!(err < 1e-12, "case {n}, sum {q}: {} against {} (error {err:e} of the scale)", got[q], exact[q]);
        }
    }
}
