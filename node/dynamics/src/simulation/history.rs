//! The open-loop response run (paper section 8, "OLR"; what `vtol simulate` records): from
//! the current state, the commands of an [`InputSchedule`] held over each step, the
//! instants recorded as [`Sample`]s, and the history written as CSV text. Pure: the caller
//! writes the file.

use std::fmt::Write as _;

use super::error::SimulationError;
use super::inputs::InputSchedule;
use super::stepper::Simulation;
use crate::model::Aircraft;
use crate::state::RigidBody;
use crate::trim::TrimResult;

/// One recorded instant.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    /// Time, s.
    pub time_s: f64,
    /// The full state vector ([`Simulation::state_names`] order).
    pub state: Vec<f64>,
    /// Commanded inputs (SI) at this instant.
    pub inputs: Vec<f64>,
    /// Achieved effector values (SI): the actuator states when the engine runs them, else
    /// the inputs applied over the last step.
    pub effectors: Vec<f64>,
    /// Thrust of each rotor ([`Aircraft::rotors`] order), N.
    pub rotor_thrust_n: Vec<f64>,
    /// Shaft power of each rotor, W.
    pub rotor_power_w: Vec<f64>,
}

/// The rigid body at one instant as reports give it (angles in degrees): the `final` of
/// `vtol simulate --json`; displayed as its one-line text.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct BodySummary {
    /// Position, NED, m.
    pub position_ned_m: [f64; 3],
    /// Velocity over the ground, NED, m/s.
    pub velocity_ned_m_s: [f64; 3],
    /// Roll angle, deg.
    pub roll_deg: f64,
    /// Pitch angle, deg.
    pub pitch_deg: f64,
    /// Yaw angle, deg.
    pub yaw_deg: f64,
    /// Body rates p, q, r, rad/s.
    pub rates_rad_s: [f64; 3],
}

impl std::fmt::Display for BodySummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let ([n, e, d], [vn, ve, vd]) = (self.position_ned_m, self.velocity_ned_m_s);
        write!(
            f,
            "position N {n:.3} E {e:.3} D {d:.3} m, velocity N {vn:.3} E {ve:.3} D {vd:.3} m/s, roll {:.2} pitch {:.2} yaw {:.2} deg",
            self.roll_deg, self.pitch_deg, self.yaw_deg
        )
    }
}

impl Sample {
    /// The rigid body at this instant, as reports give it.
    pub fn body_summary(&self) -> BodySummary {
        let rb = self.rigid_body();
        let [roll_deg, pitch_deg, yaw_deg] = rb.euler().map(f64::to_degrees);
        BodySummary {
            position_ned_m: rb.position_ned.to_array(),
            velocity_ned_m_s: rb.velocity_ned().to_array(),
            roll_deg,
            pitch_deg,
            yaw_deg,
            rates_rad_s: rb.rates_body.to_array(),
        }
    }

    /// The rigid-body part of the state.
    pub fn rigid_body(&self) -> RigidBody {
        RigidBody::read(&self.state)
    }

    /// This instant as one row of the history's columns ([`csv_header`]): rigid body (angles
    /// in degrees), achieved effectors in their file units, rotor thrust and power.
    pub fn csv_row(&self, ac: &Aircraft) -> Vec<f64> {
        let rb = self.rigid_body();
        let [roll, pitch, yaw] = rb.euler();
        let mut fields: Vec<f64> = vec![self.time_s];
        fields.extend(rb.position_ned.to_array());
        fields.extend(rb.velocity_ned().to_array());
        fields.extend_from_slice(&self.state[crate::state::QUAT..crate::state::QUAT + 4]);
        fields.extend([roll.to_degrees(), pitch.to_degrees(), yaw.to_degrees()]);
        fields.extend(rb.rates_body.to_array());
        fields.extend(ac.effectors.iter().zip(&self.effectors).map(|(e, v)| e.from_si(*v)));
        for (t, p) in self.rotor_thrust_n.iter().zip(&self.rotor_power_w) {
            fields.extend([*t, *p]);
        }
        fields
    }
}

/// What [`Simulation::run_history`] recorded.
#[derive(Clone, Debug, PartialEq)]
pub struct History {
    /// The initial instant, every `record_every`-th step and the last (empty when not
    /// recording).
    pub samples: Vec<Sample>,
    /// The instant the run ended at (recorded or not).
    pub last: Sample,
}

impl Simulation {
    /// Starts from a trim point of the aircraft with external actuators computed in still
    /// air (its rigid-body state and effectors), carried by the current wind: the ground
    /// velocity is the trimmed air-relative velocity plus the wind, so the trim stays
    /// steady in a steady wind. Element states (dynamic inflow) start at zero.
    pub fn start_from_still_air_trim(&mut self, trim: &TrimResult) -> Result<(), SimulationError> {
        if trim.state.len() < crate::state::RIGID_STATES {
            return Err(SimulationError::Length { what: "the trim state", got: trim.state.len(), expected: crate::state::RIGID_STATES });
        }
        let mut rb = RigidBody::read(&trim.state);
        rb.velocity_body += rb.attitude.inverse() * self.env.wind_ned;
        self.set_rigid_state(&rb, &trim.effectors)
    }

    /// Whole steps of `dt_s` in `duration_s`, rounded to the nearest (0 for a duration or
    /// step that is not positive and finite).
    pub fn steps_in(duration_s: f64, dt_s: f64) -> usize {
        if dt_s > 0.0 && duration_s.is_finite() && duration_s > 0.0 {
            (duration_s / dt_s).round() as usize
        } else {
            0
        }
    }

    /// Starts at rest, level, at `altitude_m`, every effector at its trim reference (not
    /// trimmed).
    pub fn start_at_rest(&mut self, altitude_m: f64) -> Result<(), SimulationError> {
        let mut rb = RigidBody::at_rest();
        rb.position_ned.z = -altitude_m;
        let references: Vec<f64> = self.ac.effectors.iter().map(|e| e.reference).collect();
        self.set_rigid_state(&rb, &references)
    }

    /// Runs `steps` steps from the current state, the commands of `schedule` at the start
    /// of each step held over it, recording the initial instant, every `record_every`-th
    /// step and the last when `record_every` is given. Stops at the first error (a
    /// divergence keeps the state before it).
    pub fn run_history(&mut self, steps: usize, schedule: &InputSchedule, record_every: Option<usize>) -> Result<History, SimulationError> {
        if record_every == Some(0) {
            return Err(SimulationError::RecordEvery);
        }
        schedule.check(&self.ac)?;
        let mut u = vec![0.0; self.ac.n_effectors()];
        let mut samples = Vec::new();
        if record_every.is_some() {
            samples.push(self.sample(schedule, &mut u));
        }
        for k in 1..=steps {
            schedule.at(self.time_s(), self.dt, &mut u);
            self.set_commands(&u)?;
            self.step()?;
            if record_every.is_some_and(|every| k % every == 0 || k == steps) {
                samples.push(self.sample(schedule, &mut u));
            }
        }
        let last = self.sample(schedule, &mut u);
        Ok(History { samples, last })
    }

    /// The current instant, with the commanded inputs of its time (`u` is scratch); the
    /// rotor loads are evaluated with the commands that led to it (with the engine running
    /// the actuators they depend on the actuator states only).
    fn sample(&mut self, schedule: &InputSchedule, u: &mut [f64]) -> Sample {
        let time_s = self.time_s();
        schedule.at(time_s, self.dt, u);
        let (rotor_thrust_n, rotor_power_w) = self.rotor_loads().iter().map(|r| (r.thrust_n, r.power_w)).unzip();
        Sample {
            time_s,
            state: self.state().to_vec(),
            inputs: u.to_vec(),
            effectors: self.effector_states().to_vec(),
            rotor_thrust_n,
            rotor_power_w,
        }
    }
}

/// The CSV header of a history: rigid body, achieved effectors in their file units, rotor
/// thrust and power.
pub fn csv_header(ac: &Aircraft) -> Vec<String> {
    let mut h: Vec<String> = [
        "time_s",
        "north_m",
        "east_m",
        "down_m",
        "vn_m_s",
        "ve_m_s",
        "vd_m_s",
        "qw",
        "qx",
        "qy",
        "qz",
        "roll_deg",
        "pitch_deg",
        "yaw_deg",
        "p_rad_s",
        "q_rad_s",
        "r_rad_s",
    ]
    .map(String::from)
    .to_vec();
    h.extend(ac.effectors.iter().map(|e| format!("{}_{}", e.name, e.unit)));
    for r in ac.rotor_names() {
        h.push(format!("{r}_thrust_n"));
        h.push(format!("{r}_power_w"));
    }
    h
}

impl History {
    /// The recorded samples as CSV text ([`csv_header`], then one row per sample), every
    /// number written so that it reads back to the same `f64` ([`exact`]).
    pub fn to_csv(&self, ac: &Aircraft) -> String {
        let mut out = csv_header(ac).join(",");
        out.push('\n');
        for s in &self.samples {
            let fields = s.csv_row(ac);
            for (i, f) in fields.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                let _ = write!(out, "{}", exact(*f));
            }
            out.push('\n');
        }
        out
    }
}

/// `x` as the shortest text that reads back to the same `f64`: plain for magnitudes in
/// [1e-4, 1e15) and zero, scientific otherwise.
pub fn exact(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 || (1e-4..1e15).contains(&a) || !x.is_finite() {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::exact;

    #[test]
    fn exact_numbers_read_back() {
        assert_eq!(exact(-2.5e-17), "-2.5e-17");
        assert_eq!(exact(5189.735616384519), "5189.735616384519");
        assert_eq!(exact(0.0).parse::<f64>().unwrap(), 0.0);
    }
}
