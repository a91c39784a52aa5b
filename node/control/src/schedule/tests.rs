//! The schedule on the Lift+Cruise from hover to 40 m/s: a slow ramp of airspeed through
//! the grid points gives demands without steps.

use vtol_dynamics::model::{ActuatorMode, Aircraft};

use super::*;
use crate::allocation::{AllocationOptions, EffectorState};
use crate::fcs::FcsOptions;
use crate::pilot::PilotValues;
use crate::state::MeasuredState;

const GRID: [f64; 5] = [0.0, 10.0, 20.0, 30.0, 40.0];

fn setup() -> (Aircraft, TrimGrid) {
    let ac = crate::aircraft::example("lift_cruise.toml", ActuatorMode::External).aircraft;
    let o = ScheduleOptions {
        airspeeds_m_s: GRID.to_vec(),
        interpolation: Interpolation::Linear,
        effector_weights: Default::default(),
        tilt_deg: Default::default(),
        speed_force_share: Vec::new(),
    };
    let grid = TrimGrid::new(&ac, &o, 50.0).expect("grid trims");
    (ac, grid)
}

fn centred() -> PilotValues {
    PilotValues { throttle: 0.5, ..Default::default() }
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// A ramp of the scheduling airspeed 0 → 40 m/s at 1 m/s² (a gentle transition: 4000
/// steps of 10 ms), the measured state held (hover trim) and the sticks centred, with SAS
/// in pitch and roll, RCHH, VRC: every loop error stays zero, so what moves the demand is the
/// schedule alone (trim wrench, trim attitude in the heave tilt compensation, trim effectors,
/// effectiveness). Within an interval of the grid every scheduled quantity is linear in V
/// (the demand and the allocation smooth functions of them), so the change of one step is
/// at most about the chord slope of the interval times the airspeed change of one step; the
/// test asserts at most twice the steepest chord slope times ΔV, on the force, the moment
/// and each effector (the chords measured at the grid points of the ramp itself), while a
/// schedule switching to the nearest grid point would step by the whole chord (asserted to
/// be over 100 times the bound).
#[test]
fn a_slow_airspeed_ramp_through_the_grid_gives_bounded_steps() {
    let (ac, grid) = setup();
    let dt = 0.01;
    let mut options = FcsOptions::default();
    options.laws.pitch = crate::laws::Law::Sas;
    options.laws.roll = crate::laws::Law::Sas;
    let mut fcs = ScheduledFcs::new(&ac, &grid, &options, dt).expect("fcs designs");
    let mut alloc = ScheduledAllocator::new(&ac, &grid, &AllocationOptions::default()).expect("allocators");
    eprintln!("fcs {}, allocation {}", fcs.cost(), alloc.cost());
    let healthy = vec![EffectorState::HEALTHY; ac.n_effectors()];
    let state = MeasuredState::from_state(&grid.points[0].state);
    let dv = 1.0 * dt;
    let per_point = (10.0 / dv).round() as usize;
    let steps = per_point * (GRID.len() - 1);
    let mut rows: Vec<(Vec<f64>, Vec<f64>)> = Vec::with_capacity(steps + 1);
    for k in 0..=steps {
        let v = GRID[0] + k as f64 * dv;
        let d = fcs.step(v, &state, &centred(), dt);
        let u = alloc.allocate(v, d.force_body, d.moment_body, &healthy).to_vec();
        rows.push(([d.force_body, d.moment_body].concat(), u));
    }
    let diff = |a: &[f64], b: &[f64], r: std::ops::Range<usize>| norm(&r.map(|i| a[i] - b[i]).collect::<Vec<_>>());
    // Chord slopes (per m/s) and the largest chord (a nearest-point switch).
    let (mut s_f, mut s_m, mut chord_f) = (0.0f64, 0.0f64, 0.0f64);
    let mut s_u = vec![0.0f64; ac.n_effectors()];
    for i in 0..GRID.len() - 1 {
        let span = GRID[i + 1] - GRID[i];
        let (a, b) = (&rows[i * per_point], &rows[(i + 1) * per_point]);
        s_f = s_f.max(diff(&a.0, &b.0, 0..3) / span);
        s_m = s_m.max(diff(&a.0, &b.0, 3..6) / span);
        chord_f = chord_f.max(diff(&a.0, &b.0, 0..3));
        for (j, s) in s_u.iter_mut().enumerate() {
            *s = s.max((b.1[j] - a.1[j]).abs() / span);
        }
    }
    let (mut max_f, mut max_m, mut max_u) = (0.0f64, 0.0f64, 0.0f64);
    for w in rows.windows(2) {
        max_f = max_f.max(diff(&w[0].0, &w[1].0, 0..3));
        max_m = max_m.max(diff(&w[0].0, &w[1].0, 3..6));
        for (j, (s, e)) in s_u.iter().zip(&ac.effectors).enumerate() {
            max_u = max_u.max((w[1].1[j] - w[0].1[j]).abs() / (2.0 * s * dv + 1e-9 * (e.max - e.min)));
        }
    }
    let (bound_f, bound_m) = (2.0 * s_f * dv, 2.0 * s_m * dv + 1e-6);
    eprintln!(
        "largest step: force {max_f:.3} N (bound {bound_f:.3}), moment {max_m:.4} N·m (bound {bound_m:.4}), effectors {max_u:.3} of their bound; nearest-point switch: {chord_f:.1} N"
    );
    assert!(max_f <= bound_f, "force step {max_f} N > {bound_f}");
    assert!(max_m <= bound_m, "moment step {max_m} N·m > {bound_m}");
    assert!(max_u <= 1.0, "an effector stepped {max_u} times its bound");
    assert!(chord_f > 100.0 * bound_f, "the test would not see a switch: {chord_f} N");
}

/// At a grid point the interpolated design and allocator are that point's, and the
/// allocators share their allocation variables.
#[test]
fn at_a_grid_point_the_schedule_is_that_points_design() {
    let (ac, grid) = setup();
    let mut fcs = ScheduledFcs::new(&ac, &grid, &FcsOptions::default(), 0.01).unwrap();
    let mut alloc = ScheduledAllocator::new(&ac, &grid, &AllocationOptions::default()).unwrap();
    for (i, v) in GRID.iter().enumerate() {
        fcs.schedule_at(*v);
        alloc.schedule_at(*v);
        let (d, p) = (fcs.fcs().design(), fcs.design_at(i).unwrap());
        assert!((d.trim_force - p.trim_force).length() <= 1e-9 * p.trim_force.length().max(1.0), "{v} m/s");
        assert!(d.attitude.iter().zip(&p.attitude).all(|(a, b)| a
            .k
            .iter()
            .zip(&b.k)
            .all(|(x, y)| (x - y).abs() <= 1e-12 * y.abs().max(1.0))));
        let (a, b) = (alloc.current(), alloc.allocator_at(i).unwrap());
        assert_eq!(a.variables(), b.variables());
        assert!(a.trim_effectors().iter().zip(b.trim_effectors()).all(|(x, y)| (x - y).abs() <= 1e-9 * y.abs().max(1.0)), "{v} m/s");
    }
    // The lift rotors stop at 40 m/s: allocated in Ω at every point.
    let lift = ac.effector_index("lift_1").unwrap();
    assert!(!alloc.current().variables()[lift]);
}

/// `effector_weights`: at 40 m/s the lift rotors ten thousand times dearer stay (nearly)
/// parked for a roll demand the unweighted schedule gives them a share of; at the grid
/// points where the factor is 1 the allocation is that of the unweighted schedule, bit for
/// bit.
#[test]
fn scheduled_weights_park_the_lift_rotors_in_cruise_only() {
    let ac = crate::aircraft::example("lift_cruise.toml", ActuatorMode::External).aircraft;
    let mut o = ScheduleOptions {
        airspeeds_m_s: GRID.to_vec(),
        interpolation: Interpolation::Linear,
        effector_weights: Default::default(),
        tilt_deg: Default::default(),
        speed_force_share: Vec::new(),
    };
    let plain = TrimGrid::new(&ac, &o, 50.0).unwrap();
    for i in 1..=12 {
        o.effector_weights.insert(format!("lift_{i}"), vec![1.0, 1.0, 1.0, 1.0, 1e4]);
    }
    let weighted = TrimGrid::new(&ac, &o, 50.0).unwrap();
    let healthy = vec![EffectorState::HEALTHY; ac.n_effectors()];
    let lift: Vec<usize> = (1..=12).map(|i| ac.effector_index(&format!("lift_{i}")).unwrap()).collect();
    let use_of_lift = |grid: &TrimGrid, v: f64| {
        let mut a = ScheduledAllocator::new(&ac, grid, &AllocationOptions::default()).unwrap();
        a.schedule_at(v);
        let w = a.current().trim_wrench();
        let u0 = a.current().trim_effectors().to_vec();
        let u = a.allocate(v, [w[0], w[1], w[2]], [w[3] + 300.0, w[4], w[5]], &healthy).to_vec();
        (lift.iter().map(|&j| (u[j] - u0[j]).abs()).sum::<f64>(), u)
    };
    let (plain_40, _) = use_of_lift(&plain, 40.0);
    let (weighted_40, _) = use_of_lift(&weighted, 40.0);
    assert!(weighted_40 < 0.01 * plain_40, "lift rotors moved {weighted_40} rad/s weighted, {plain_40} unweighted");
    for v in [0.0, 15.0, 30.0] {
        assert_eq!(use_of_lift(&plain, v).1, use_of_lift(&weighted, v).1, "{v} m/s");
    }
}

/// The tandem tilt-rotor's conversion corridor (as in `sessions/tilt_transition.toml`):
/// the tilts from 0 (thrust up) in hover to 90° (forward) at 24 m/s.
pub(crate) const CORRIDOR_V: [f64; 7] = [0.0, 4.0, 8.0, 12.0, 16.0, 20.0, 24.0];
pub(crate) const CORRIDOR_TILT_DEG: [f64; 7] = [0.0, 10.0, 25.0, 45.0, 65.0, 85.0, 90.0];

fn corridor_grid() -> (Aircraft, TrimGrid) {
    let ac = crate::aircraft::example("tandem_tilt.toml", ActuatorMode::External).aircraft;
    let mut o = ScheduleOptions {
        airspeeds_m_s: CORRIDOR_V.to_vec(),
        interpolation: Interpolation::Linear,
        effector_weights: Default::default(),
        tilt_deg: Default::default(),
        speed_force_share: Vec::new(),
    };
    for i in 1..=4 {
        o.tilt_deg.insert(format!("tilt_{i}"), CORRIDOR_TILT_DEG.to_vec());
    }
    let grid = TrimGrid::new(&ac, &o, 50.0).expect("the corridor trims");
    (ac, grid)
}

/// Along the corridor the trims are smooth and inside the limits: between neighbouring
/// points (4 m/s apart) the pitch changes by at most 1.5°, and every effector by at most 8 %
/// of its range, per m/s (the standard trims with the tilts free jump by 35 % of the tilt's
/// range from 4 to 6 m/s, corridor module doc); the pitch stays within 10°; no effector is
/// at a limit but the held tilts (0° in hover is their minimum) and the lift rotors stopped
/// where the tilting rotors are forward (24 m/s, parked).
#[test]
fn the_corridors_trims_are_smooth_and_inside_the_limits() {
    let (ac, grid) = corridor_grid();
    let lift: Vec<usize> = (1..=8).map(|i| ac.effector_index(&format!("lift_{i}")).unwrap()).collect();
    for (k, p) in grid.points.iter().enumerate() {
        let row: Vec<String> = ac.effectors.iter().zip(&p.effectors).map(|(e, u)| format!("{:.0}", e.from_si(*u))).collect();
        eprintln!("{:4} m/s pitch {:5.2}° power {:5.0} W: {}", CORRIDOR_V[k], p.pitch_rad.to_degrees(), p.total_power_w, row.join(" "));
        assert!(p.pitch_rad.to_degrees().abs() <= 10.0, "{} m/s: pitch {}°", CORRIDOR_V[k], p.pitch_rad.to_degrees());
        for &j in &p.at_limits {
            let parked = CORRIDOR_TILT_DEG[k] == 90.0 && lift.contains(&j);
            assert!(grid.held_effectors.contains(&j) || parked, "{} m/s: {} at a limit", CORRIDOR_V[k], ac.effectors[j].name);
        }
        for (j, a) in grid.held_effectors.iter().zip(1..) {
            assert_eq!(p.effectors[*j], CORRIDOR_TILT_DEG[k].to_radians(), "tilt_{a} held");
        }
    }
    let (mut pitch, mut effector) = (0.0f64, 0.0f64);
    for (w, v) in grid.points.windows(2).zip(CORRIDOR_V.windows(2)) {
        let dv = v[1] - v[0];
        pitch = pitch.max((w[1].pitch_rad - w[0].pitch_rad).abs().to_degrees() / dv);
        for (j, e) in ac.effectors.iter().enumerate().filter(|(j, _)| !grid.held_effectors.contains(j)) {
            effector = effector.max((w[1].effectors[j] - w[0].effectors[j]).abs() / (e.max - e.min) / dv);
        }
    }
    eprintln!("largest change per m/s: pitch {pitch:.2}°, effector {:.1} % of its range", 100.0 * effector);
    assert!(pitch <= 1.5, "pitch {pitch}°/(m/s)");
    assert!(effector <= 0.08, "effector {effector}/(m/s)");
}

/// The allocation leaves the held tilts at the corridor's angle, interpolated on airspeed,
/// whatever the moment demanded, and the FCS designs at every point.
#[test]
fn the_allocation_holds_the_corridors_tilts() {
    let (ac, grid) = corridor_grid();
    let mut alloc = ScheduledAllocator::new(&ac, &grid, &AllocationOptions::default()).expect("allocators");
    ScheduledFcs::new(&ac, &grid, &FcsOptions::default(), 0.01).expect("fcs designs");
    let healthy = vec![EffectorState::HEALTHY; ac.n_effectors()];
    for v in [0.0, 3.0, 10.0, 17.5, 24.0] {
        alloc.schedule_at(v);
        let w = alloc.current().trim_wrench();
        let (i, t) = locate(&CORRIDOR_V, v);
        let tilt = (CORRIDOR_TILT_DEG[i] + t * (CORRIDOR_TILT_DEG[i + 1] - CORRIDOR_TILT_DEG[i])).to_radians();
        for dm in [[20.0, 0.0, 0.0], [0.0, 30.0, 0.0], [0.0, 0.0, 10.0]] {
            let u = alloc.allocate(v, [w[0], w[1], w[2] - 20.0], [w[3] + dm[0], w[4] + dm[1], w[5] + dm[2]], &healthy).to_vec();
            for &j in &grid.held_effectors {
                assert!(
                    (u[j] - tilt).abs() <= 1e-9,
                    "{v} m/s {dm:?}: {} at {}° (corridor {}°)",
                    ac.effectors[j].name,
                    u[j].to_degrees(),
                    tilt.to_degrees()
                );
            }
        }
    }
}
