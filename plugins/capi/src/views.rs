//! The plain C structs of the boundary: a flight condition in, typed views of the state and
//! of the loads out. Each mirrors a type of `vtol_dynamics` field for field (SI, radians,
//! NED earth axes, FRD body axes, scalar-first quaternion).

use vtol_dynamics::loads::Wrench;
use vtol_dynamics::rotor::RotorOutput;
use vtol_dynamics::simulation::{Accelerations, AirData};
use vtol_dynamics::trim::FlightCondition;

/// A trim condition (`vtol_dynamics::trim::FlightCondition`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VtolFlightCondition {
    /// Speed relative to the air, m/s (the total, climb included).
    pub airspeed_m_s: f64,
    /// Flight-path angle relative to the air mass, rad (positive climbing).
    pub climb_angle_rad: f64,
    /// Sideslip, rad.
    pub sideslip_rad: f64,
    /// Rate of change of heading, rad/s (positive turning right).
    pub turn_rate_rad_s: f64,
    /// Geopotential altitude, m.
    pub altitude_m: f64,
}

impl From<VtolFlightCondition> for FlightCondition {
    fn from(c: VtolFlightCondition) -> Self {
        FlightCondition {
            airspeed_m_s: c.airspeed_m_s,
            climb_angle_rad: c.climb_angle_rad,
            sideslip_rad: c.sideslip_rad,
            turn_rate_rad_s: c.turn_rate_rad_s,
            altitude_m: c.altitude_m,
        }
    }
}

impl From<FlightCondition> for VtolFlightCondition {
    fn from(c: FlightCondition) -> Self {
        VtolFlightCondition {
            airspeed_m_s: c.airspeed_m_s,
            climb_angle_rad: c.climb_angle_rad,
            sideslip_rad: c.sideslip_rad,
            turn_rate_rad_s: c.turn_rate_rad_s,
            altitude_m: c.altitude_m,
        }
    }
}

/// Straight and level flight at `airspeed_m_s`, sea level (0 is a hover).
#[no_mangle]
pub extern "C" fn vtol_flight_condition_level(airspeed_m_s: f64) -> VtolFlightCondition {
    FlightCondition::level(airspeed_m_s).into()
}

/// Straight flight at `airspeed_m_s` climbing at `climb_rate_m_s` (negative: descent),
/// sea level: the climb angle asin(rate / speed), 0 at zero airspeed.
#[no_mangle]
pub extern "C" fn vtol_flight_condition_climbing(airspeed_m_s: f64, climb_rate_m_s: f64) -> VtolFlightCondition {
    FlightCondition::with_climb_rate(airspeed_m_s, climb_rate_m_s).into()
}

/// The rigid-body state and the clock.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VtolRigidBody {
    /// Simulated time, s.
    pub time_s: f64,
    /// Position of the CG, NED, m.
    pub position_ned_m: [f64; 3],
    /// Velocity, body axes, m/s.
    pub velocity_body_m_s: [f64; 3],
    /// Velocity, NED, m/s.
    pub velocity_ned_m_s: [f64; 3],
    /// Attitude quaternion body to NED, scalar first (w, x, y, z).
    pub quaternion: [f64; 4],
    /// Roll, pitch, yaw (Z-Y-X Euler angles), rad.
    pub euler_rad: [f64; 3],
    /// Body rates p, q, r, rad/s.
    pub rates_body_rad_s: [f64; 3],
}

/// Accelerations at the current state (`vtol_dynamics::simulation::Accelerations`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VtolAccelerations {
    /// Derivative of the body velocity, m/s².
    pub linear_body_m_s2: [f64; 3],
    /// Acceleration of the CG, NED, m/s².
    pub linear_ned_m_s2: [f64; 3],
    /// Body angular acceleration, rad/s².
    pub angular_body_rad_s2: [f64; 3],
    /// Specific force (what an accelerometer at the CG reads), body axes, m/s².
    pub specific_force_body_m_s2: [f64; 3],
}

impl From<Accelerations> for VtolAccelerations {
    fn from(a: Accelerations) -> Self {
        VtolAccelerations {
            linear_body_m_s2: a.linear_body,
            linear_ned_m_s2: a.linear_ned,
            angular_body_rad_s2: a.angular_body,
            specific_force_body_m_s2: a.specific_force_body,
        }
    }
}

/// Air data at the CG (`vtol_dynamics::simulation::AirData`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VtolAirData {
    /// Speed relative to the air mass, m/s.
    pub airspeed_m_s: f64,
    /// Angle of attack, rad.
    pub alpha_rad: f64,
    /// Sideslip, rad.
    pub beta_rad: f64,
    /// Air-relative velocity, body axes, m/s.
    pub velocity_body_m_s: [f64; 3],
    /// Dynamic pressure, Pa.
    pub dynamic_pressure_pa: f64,
    /// Air density, kg/m³.
    pub density_kg_m3: f64,
    /// Static pressure, Pa.
    pub pressure_pa: f64,
    /// Static temperature, K.
    pub temperature_k: f64,
}

impl From<AirData> for VtolAirData {
    fn from(a: AirData) -> Self {
        VtolAirData {
            airspeed_m_s: a.airspeed_m_s,
            alpha_rad: a.alpha_rad,
            beta_rad: a.beta_rad,
            velocity_body_m_s: a.velocity_body,
            dynamic_pressure_pa: a.dynamic_pressure_pa,
            density_kg_m3: a.density_kg_m3,
            pressure_pa: a.pressure_pa,
            temperature_k: a.temperature_k,
        }
    }
}

/// A force and a moment. Totals and element loads are in body axes about the CG.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VtolWrench {
    /// Force, N.
    pub force_n: [f64; 3],
    /// Moment, N·m.
    pub moment_nm: [f64; 3],
}

impl From<Wrench> for VtolWrench {
    fn from(w: Wrench) -> Self {
        VtolWrench { force_n: w.force.to_array(), moment_nm: w.moment.to_array() }
    }
}

/// One rotor's outputs (`vtol_dynamics::rotor::RotorOutput`, without its wrench).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VtolRotorLoad {
    /// Thrust along the rotor's −z axis, N.
    pub thrust_n: f64,
    /// Aerodynamic shaft torque, N·m (positive absorbing power).
    pub torque_nm: f64,
    /// Aerodynamic shaft power, W (positive absorbing power).
    pub power_w: f64,
    /// Mean induced velocity along the rotor's +z, m/s.
    pub induced_velocity_m_s: f64,
    /// Rotor speed, rad/s.
    pub speed_rad_s: f64,
}

impl From<&RotorOutput> for VtolRotorLoad {
    fn from(r: &RotorOutput) -> Self {
        VtolRotorLoad {
            thrust_n: r.thrust_n,
            torque_nm: r.torque_nm,
            power_w: r.power_w,
            induced_velocity_m_s: r.induced_velocity_m_s,
            speed_rad_s: r.speed_rad_s,
        }
    }
}
