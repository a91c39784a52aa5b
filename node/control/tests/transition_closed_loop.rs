//! The transition of the Lift+Cruise without the bus: the FCS and the allocation scheduled on
//! airspeed (`vtol_control::schedule`, with the scheduled effector weights of
//! `sessions/transition.toml`), the wing-borne laws (PAC, ACAH, CT, VRC, ASH), the engine
//! with internal actuators, RK4 at 1 ms, flown by the session's pilot script
//! (`sessions/transition_pilot.toml`): hover → 40 m/s → coordinated turn → hover. The
//! session itself (separate processes, external actuators) is `node/cli/tests/transition_session.rs`.

use std::path::Path;

use vtol_control::allocation::{AllocationOptions, EffectorState};
use vtol_control::fcs::wingborne::{airspeed_and_sideslip, BLEND_FROM_M_S};
use vtol_control::fcs::FcsOptions;
use vtol_control::laws::{Law, LawSelection};
use vtol_control::parse_aircraft;
use vtol_control::pilot::PilotScript;
use vtol_control::schedule::{Interpolation, ScheduleOptions, ScheduledAllocator, ScheduledFcs, TrimGrid};
use vtol_control::state::MeasuredState;
use vtol_dynamics::model::ActuatorMode;
use vtol_dynamics::simulation::Simulation;
use vtol_dynamics::trim::FlightCondition;

const DT: f64 = 1e-3;
const GRID: [f64; 5] = [0.0, 10.0, 20.0, 30.0, 40.0];

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

#[test]
fn the_lift_cruise_flies_the_transition_profile_in_its_bands() {
    let path = root().join("aircraft/lift_cruise.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let ext = parse_aircraft(&text, &path.display().to_string(), &[], ActuatorMode::External).unwrap().aircraft;
    let mut schedule = ScheduleOptions {
        airspeeds_m_s: GRID.to_vec(),
        interpolation: Interpolation::Linear,
        effector_weights: Default::default(),
        tilt_deg: Default::default(),
        speed_force_share: Vec::new(),
    };
    for i in 1..=12 {
        schedule.effector_weights.insert(format!("lift_{i}"), vec![1.0, 1.0, 1.0, 1.0, 1e4]);
    }
    let grid = TrimGrid::new(&ext, &schedule, 50.0).unwrap();
    let laws = LawSelection { pitch: Law::Pac, roll: Law::Acah, yaw: Law::Ct, vertical: Law::Vrc, speed: Some(Law::Ash) };
    let options = FcsOptions { laws, ..Default::default() };
    let mut fcs = ScheduledFcs::new(&ext, &grid, &options, DT).unwrap();
    let mut alloc = ScheduledAllocator::new(&ext, &grid, &AllocationOptions::default()).unwrap();
    let script_path = root().join("sessions/transition_pilot.toml");
    let script = PilotScript::parse(&std::fs::read_to_string(&script_path).unwrap(), &script_path, &laws, &options.scaling, &ext).unwrap();

    let ac = ext.with_actuator_mode(ActuatorMode::Internal);
    let mut sim = Simulation::new(ac, DT).unwrap();
    // The engine starts at the hover trim, as the node does.
    sim.trim(&FlightCondition { altitude_m: 50.0, ..FlightCondition::level(0.0) }).unwrap();
    let health = vec![EffectorState::HEALTHY; ext.n_effectors()];
    // A trace every second with TRANSITION_TRACE set (debugging aid).
    let trace = std::env::var_os("TRANSITION_TRACE").is_some();
    let duration = 160.0;
    let steps = (duration / DT).round() as u64;
    let (mut worst_h, mut worst_beta) = (0.0f64, 0.0f64);
    let mut top_speed = 0.0f64;
    for k in 0..steps {
        let t = k as f64 * DT;
        let x = sim.state().to_vec();
        let m = MeasuredState::from_state(&x);
        let (v, beta) = airspeed_and_sideslip(m.velocity_body);
        let pilot = script.input_at(t);
        let d = fcs.step(v, &m, &pilot, DT);
        let u = alloc.allocate(v, d.force_body, d.moment_body, &health).to_vec();
        if trace && k % 1000 == 0 {
            let lift: f64 = u[..12].iter().sum::<f64>() / 12.0;
            let r = fcs.fcs().references();
            println!(
                "t {t:6.1} simt {:7.2} pos {:8.1} {:8.1} vned {:6.2} {:6.2} {:6.2} V {v:6.2} Vref {:6.2} h {:7.2} th {:6.2} thref {:6.2} ph {:6.2} psi {:7.2} beta {:6.2} Fx {:8.1} Fz {:9.1} lift {lift:7.1} pusher {:7.1} elev {:6.2} sat {}",
                sim.time_s(),
                m.position_ned[0],
                m.position_ned[1],
                m.velocity_ned[0],
                m.velocity_ned[1],
                m.velocity_ned[2],
                r.airspeed,
                -m.position_ned[2],
                m.euler[1].to_degrees(),
                r.euler[1].to_degrees(),
                m.euler[0].to_degrees(),
                m.euler[2].to_degrees(),
                beta.to_degrees(),
                d.force_body[0],
                d.force_body[2],
                u[12],
                u[15].to_degrees(),
                fcs.saturated_steps()
            );
        }
        worst_h = worst_h.max((-m.position_ned[2] - 50.0).abs());
        if v > BLEND_FROM_M_S {
            worst_beta = worst_beta.max(beta.abs());
        }
        top_speed = top_speed.max(v);
        sim.set_commands(&u).unwrap();
        sim.step().unwrap();
    }
    eprintln!("altitude error {worst_h:.2} m, sideslip {:.2} deg, top speed {top_speed:.2} m/s", worst_beta.to_degrees());
    assert!(top_speed >= 39.0, "{top_speed}");
    assert!(worst_h <= 5.0, "{worst_h}");
    assert!(worst_beta.to_degrees() <= 3.0, "{}", worst_beta.to_degrees());
}
