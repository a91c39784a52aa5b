//! The FMU's variables, in one table that both sides read: `vtol fmu` writes it into
//! `modelDescription.xml`, the library maps value references through it at run time, so
//! the two cannot disagree. Value references: 0 the time, 1-4 the parameters, 90-92 the
//! wind, 100 + i effector i's command, 1000 and up the outputs (rotor k at 2000 + 2k).

use vtol_dynamics::description::EffectorKind;
use vtol_dynamics::simulation::Simulation;

/// FMI causality of a variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    /// The independent variable (time).
    Independent,
    /// Fixed before initialization: the trim condition and the engine's step.
    Parameter,
    /// Set by the host before each step.
    Input,
    /// Computed by the FMU.
    Output,
}

/// What a variable is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// Simulated time, s.
    Time,
    /// Trim airspeed, m/s.
    TrimAirspeed,
    /// Trim climb rate, m/s.
    TrimClimbRate,
    /// Trim altitude, m.
    TrimAltitude,
    /// The engine's fixed step, s.
    EngineStep,
    /// Wind component (0 north, 1 east, 2 down), m/s.
    Wind(usize),
    /// Effector i's command, SI.
    Command(usize),
    /// Position component, NED, m.
    Position(usize),
    /// Velocity component, NED, m/s.
    Velocity(usize),
    /// Quaternion component (w, x, y, z).
    Quaternion(usize),
    /// Euler angle (roll, pitch, yaw), rad.
    Euler(usize),
    /// Body rate (p, q, r), rad/s.
    Rate(usize),
    /// Airspeed, m/s.
    Airspeed,
    /// Angle of attack, rad.
    Alpha,
    /// Sideslip, rad.
    Beta,
    /// Total aerodynamic and propulsive force component, body axes, N.
    Force(usize),
    /// Total moment component about the CG, body axes, N·m.
    Moment(usize),
    /// Total rotor shaft power, W.
    Power,
    /// Rotor k's thrust, N.
    RotorThrust(usize),
    /// Rotor k's shaft power, W.
    RotorPower(usize),
}

/// One variable of the FMU.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    /// Its name in modelDescription.xml.
    pub name: String,
    /// Its value reference.
    pub value_reference: u32,
    /// Its causality.
    pub causality: Causality,
    /// Its unit (SI).
    pub unit: &'static str,
    /// What it is.
    pub quantity: Quantity,
    /// One line for the model description.
    pub description: String,
}

fn command_unit(kind: EffectorKind) -> &'static str {
    match kind {
        EffectorKind::RotorSpeed => "rad/s",
        EffectorKind::CollectivePitch | EffectorKind::Tilt | EffectorKind::Deflection => "rad",
        EffectorKind::Thrust => "N",
        EffectorKind::Translation => "m",
    }
}

/// The variables of an FMU of the aircraft `sim` simulates.
pub fn variables(sim: &Simulation) -> Vec<Variable> {
    use Causality::*;
    use Quantity::*;
    let v = |name: String, value_reference: u32, causality, unit, quantity, description: String| Variable {
        name,
        value_reference,
        causality,
        unit,
        quantity,
        description,
    };
    let mut out = vec![
        v("time".into(), 0, Independent, "s", Time, "simulated time".into()),
        v("trim_airspeed_m_s".into(), 1, Parameter, "m/s", TrimAirspeed, "airspeed of the trim the simulation starts from".into()),
        v("trim_climb_rate_m_s".into(), 2, Parameter, "m/s", TrimClimbRate, "climb rate of that trim".into()),
        v("trim_altitude_m".into(), 3, Parameter, "m", TrimAltitude, "altitude of that trim".into()),
        v(
            "engine_dt_s".into(),
            4,
            Parameter,
            "s",
            EngineStep,
            "the engine's fixed step (RK4); each communication step is a whole multiple of it".into(),
        ),
    ];
    for (k, axis) in ["north", "east", "down"].into_iter().enumerate() {
        out.push(v(format!("wind_{axis}_m_s"), 90 + k as u32, Input, "m/s", Wind(k), format!("steady wind, {axis} component (NED)")));
    }
    for (i, e) in sim.aircraft().effectors.iter().enumerate() {
        let unit = command_unit(e.kind);
        out.push(v(format!("{}_cmd", e.name), 100 + i as u32, Input, unit, Command(i), format!("command of effector {} ({unit})", e.name)));
    }
    let mut r = 1000;
    let mut push3 = |out: &mut Vec<Variable>, names: [&str; 3], unit: &'static str, q: fn(usize) -> Quantity, what: &str| {
        for (k, n) in names.into_iter().enumerate() {
            out.push(v(n.to_string(), r, Output, unit, q(k), format!("{what}, {n}")));
            r += 1;
        }
    };
    push3(&mut out, ["north_m", "east_m", "down_m"], "m", Position, "position of the CG, NED");
    push3(&mut out, ["vn_m_s", "ve_m_s", "vd_m_s"], "m/s", Velocity, "velocity, NED");
    push3(&mut out, ["roll_rad", "pitch_rad", "yaw_rad"], "rad", Euler, "attitude, Z-Y-X Euler angles");
    push3(&mut out, ["p_rad_s", "q_rad_s", "r_rad_s"], "rad/s", Rate, "body rate");
    push3(&mut out, ["fx_n", "fy_n", "fz_n"], "N", Force, "total aerodynamic and propulsive force, body axes");
    push3(&mut out, ["mx_nm", "my_nm", "mz_nm"], "N.m", Moment, "total moment about the CG, body axes");
    for (k, n) in ["qw", "qx", "qy", "qz"].into_iter().enumerate() {
        out.push(v(n.to_string(), r, Output, "1", Quaternion(k), format!("attitude quaternion body to NED, {n}")));
        r += 1;
    }
    out.push(v("airspeed_m_s".into(), r, Output, "m/s", Airspeed, "speed relative to the air".into()));
    out.push(v("alpha_rad".into(), r + 1, Output, "rad", Alpha, "angle of attack".into()));
    out.push(v("beta_rad".into(), r + 2, Output, "rad", Beta, "sideslip".into()));
    out.push(v("power_w".into(), r + 3, Output, "W", Power, "total rotor shaft power".into()));
    for (k, name) in sim.rotor_names().into_iter().enumerate() {
        let base = 2000 + 2 * k as u32;
        out.push(v(format!("{name}_thrust_n"), base, Output, "N", RotorThrust(k), format!("thrust of rotor {name}")));
        out.push(v(format!("{name}_power_w"), base + 1, Output, "W", RotorPower(k), format!("shaft power of rotor {name}")));
    }
    out
}

/// The value of output `q` of `sim` now.
pub(crate) fn output(sim: &mut Simulation, q: Quantity) -> Option<f64> {
    use Quantity::*;
    Some(match q {
        Position(k) => sim.position_ned()[k],
        Velocity(k) => sim.velocity_ned()[k],
        Quaternion(k) => sim.quaternion()[k],
        Euler(k) => sim.euler()[k],
        Rate(k) => sim.rates_body()[k],
        Airspeed => sim.air_data().airspeed_m_s,
        Alpha => sim.air_data().alpha_rad,
        Beta => sim.air_data().beta_rad,
        Force(k) => sim.total_load().force.to_array()[k],
        Moment(k) => sim.total_load().moment.to_array()[k],
        Power => sim.total_power_w(),
        RotorThrust(k) => sim.rotor_loads().get(k)?.thrust_n,
        RotorPower(k) => sim.rotor_loads().get(k)?.power_w,
        _ => return None,
    })
}
