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
    let o = ScheduleOptions { airspeeds_m_s: GRID.to_vec(), interpolation: Interpolation::Linear, effector_weights: Default::default() };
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
    let mut o =
        ScheduleOptions { airspeeds_m_s: GRID.to_vec(), interpolation: Interpolation::Linear, effector_weights: Default::default() };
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
