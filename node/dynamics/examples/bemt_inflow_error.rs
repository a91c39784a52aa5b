//! Accuracy of the uniform-inflow BEMT solution for 1, 2 and 3 passes against the converged
//! inflow (20 passes), over 672 flows of the Lift+Cruise lift rotor
//! (`tests/data/lift_rotor_bemt_model.txt`): Ω 60…170 rad/s (7), edgewise 0…60 m/s (6),
//! axial velocity V_z −15…+20 m/s (4, positive down: descent), collective −0.1…0.1 rad (4).
//! `cargo run --release -p vtol-dynamics --example bemt_inflow_error [VZ_MAX]` prints the
//! 10/50/90/100 % quantiles of the thrust and torque errors, relative to the converged value
//! (floored at 1 % of ρ(ΩR)²πR²·0.01, resp. 0.1 % of the torque scale, so that near-zero
//! loads do not divide by zero), over the flows with V_z ≤ VZ_MAX (default: all).

use glam::DVec3;
use vtol_dynamics::atmosphere::AirState;
use vtol_dynamics::loads::ElementFlow;
use vtol_dynamics::rotor::{PreparedRotor, Rotor, RotorOperating};

const BEMT_MODEL: &str = include_str!("../tests/data/lift_rotor_bemt_model.txt");
const RADIUS_M: f64 = 1.244;

fn rotor(passes: usize) -> PreparedRotor {
    let model =
        BEMT_MODEL.trim().replace("model = ", "").replace("type = \"bemt\",", &format!("type = \"bemt\", inflow_passes = {passes},"));
    let t: toml::Table =
        toml::from_str(&format!("r = {{ radius_m = {RADIUS_M}, blades = 3, spin = \"ccw\", model = {model} }}")).expect("rotor");
    let r: Rotor = t["r"].clone().try_into().expect("rotor");
    r.prepare()
}

fn quantile(v: &mut [f64], p: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * p).round() as usize]
}

fn main() {
    let vz_max: f64 = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(f64::INFINITY);
    let reference = rotor(20);
    let candidates: Vec<_> = (1..=3).map(rotor).collect();
    let mut errors = vec![(Vec::new(), Vec::new()); candidates.len()];
    let mut worst = vec![(0.0, String::new()); candidates.len()];
    for i in 0..7 {
        let omega = 60.0 + 110.0 * i as f64 / 6.0;
        // Scales: ρ(ΩR)²πR² × 0.01 × 1 % for thrust, × R × 0.1 % for torque.
        let t_floor = 0.01 * 1.2 * (omega * RADIUS_M).powi(2) * RADIUS_M.powi(2) * 0.01;
        let q_floor = 1e-3 * 1.2 * (omega * RADIUS_M).powi(2) * RADIUS_M.powi(3) * 0.01;
        for j in 0..6 {
            let vx = 60.0 * j as f64 / 5.0;
            for k in 0..4 {
                let vz = -15.0 + 35.0 * k as f64 / 3.0;
                if vz > vz_max {
                    continue;
                }
                for m in 0..4 {
                    let collective = -0.1 + 0.2 * m as f64 / 3.0;
                    let flow = ElementFlow { velocity: DVec3::new(vx, 0.0, vz), angular_velocity: DVec3::ZERO, air: AirState::sea_level() };
                    let op = RotorOperating { collective_rad: collective, ..RotorOperating::at_speed(omega) };
                    let r = reference.evaluate(&flow, &op);
                    for (p, c) in candidates.iter().enumerate() {
                        let o = c.evaluate(&flow, &op);
                        let et = (o.thrust_n - r.thrust_n).abs() / r.thrust_n.abs().max(t_floor);
                        let eq = (o.torque_nm - r.torque_nm).abs() / r.torque_nm.abs().max(q_floor);
                        errors[p].0.push(et);
                        errors[p].1.push(eq);
                        if et > worst[p].0 {
                            worst[p] = (
                                et,
                                format!(
                                    "Ω {omega:.0} rad/s, V_x {vx:.0}, V_z {vz:.1} m/s, θ {collective:.3}: T {:.1} N against {:.1}",
                                    o.thrust_n, r.thrust_n
                                ),
                            );
                        }
                    }
                }
            }
        }
    }
    println!("{} flows (V_z ≤ {vz_max} m/s); relative error quantiles 10 / 50 / 90 / 100 %", errors[0].0.len());
    for (p, (t, q)) in errors.iter_mut().enumerate() {
        println!(
            "{} pass(es): thrust {:.1e} {:.1e} {:.1e} {:.1e}; torque {:.1e} {:.1e} {:.1e} {:.1e}; worst thrust at {}",
            p + 1,
            quantile(t, 0.1),
            quantile(t, 0.5),
            quantile(t, 0.9),
            quantile(t, 1.0),
            quantile(q, 0.1),
            quantile(q, 0.5),
            quantile(q, 0.9),
            quantile(q, 1.0),
            worst[p].1
        );
    }
}
