//! The engine inside another program: load an aircraft, trim it, step it, read it.
//! `cargo run --release --example embed -p vtol-dynamics`

use vtol_dynamics::prelude::*;

fn main() -> Result<(), SimulationError> {
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/../../aircraft/quadrotor.toml");
    let mut sim = Simulation::from_file(file, &[], 0.004)?;
    sim.trim(&FlightCondition::level(5.0))?;
    sim.set_command("motor_1", sim.commands()[0] + 20.0)?; // rad/s more on one rotor
    for _ in 0..5 {
        sim.step_n(50)?; // 0.2 s, commands held
        let [n, e, d] = sim.position_ned();
        let [roll, pitch, yaw] = sim.euler().map(f64::to_degrees);
        let thrust = sim.rotor_load(0)?.thrust_n;
        println!(
            "t {:.1} s  NED {n:.2} {e:.2} {d:.2} m  roll {roll:.1} pitch {pitch:.1} yaw {yaw:.1} deg  rotor 1 {thrust:.2} N",
            sim.time_s()
        );
    }
    Ok(())
}
