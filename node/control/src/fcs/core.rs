//! The pure FCS: state and stick in, total wrench demand out (no bus).

use glam::{DQuat, DVec3};
use vtol_dynamics::dynamics::Environment;
use vtol_dynamics::model::Aircraft;
use vtol_dynamics::state::{RigidBody, RIGID_STATES};

use super::design::Design;
use super::engage::{self, Engagement, LawSwitch};
use super::options::FcsOptions;
use super::wingborne::{airspeed_and_sideslip, heading_rate_command, pusher_share, SpeedHold, G};
use crate::error::ControlError;
use crate::law_mode::{encode_mode, ModeError};
use crate::laws::{Axis, Law, LawSelection};
use crate::pilot::PilotValues;
use crate::state::{MeasuredState, TrimReference};

/// Stick deflections smaller than this count as centred (ACVH's velocity capture), in
/// stick units (1 % of full travel).
pub const DETENT: f64 = 0.01;

/// Smallest cos φ·cos θ the heave tilt compensation divides by (60° of bank).
const MIN_TILT_COSINE: f64 = 0.5;

/// The demand of one step: the total aero + propulsive wrench, body axes FRD, about the CG.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WrenchDemand {
    /// Force, N.
    pub force_body: [f64; 3],
    /// Moment, N·m.
    pub moment_body: [f64; 3],
}

/// The commands of one step (SI), for logs and tests.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct References {
    /// Roll, pitch, yaw references, rad (the current angle on an axis that holds none).
    pub euler: [f64; 3],
    /// Body-rate references, rad/s.
    pub rates: [f64; 3],
    /// Down-position reference, m (VRC).
    pub z_down: f64,
    /// Down-velocity reference, m/s.
    pub w_down: f64,
    /// Ground-speed references in heading axes (forward, right), m/s (TRC, ACVH hold).
    pub ground_speed: [f64; 2],
    /// Airspeed reference, m/s (`ash`; NaN without a speed law).
    pub airspeed: f64,
}

pub use super::loops::{ATTITUDE_MODEL_RAD_S, MODEL_AUTHORITY, RATE_MODEL_TAU_S, VELOCITY_MODEL_TAU_S};

/// A second-order (angle) or first-order (rate) command model state.
#[derive(Clone, Copy, Debug, Default)]
struct Model {
    /// Angle (or position), rad or m.
    x: f64,
    /// Rate, rad/s or m/s.
    v: f64,
    /// Acceleration of the last step, rad/s² or m/s².
    a: f64,
}

impl Model {
    /// Second-order, critically damped towards `target`, acceleration within ±`a_max`
    /// (semi-implicit Euler at dt).
    fn angle(&mut self, target: f64, omega: f64, a_max: f64, dt: f64) {
        self.a = (omega * omega * (target - self.x) - 2.0 * omega * self.v).clamp(-a_max, a_max);
        self.v += self.a * dt;
        self.x += self.v * dt;
    }

    /// First-order rate towards `target`, acceleration within ±`a_max`; x integrates v.
    fn rate(&mut self, target: f64, tau: f64, a_max: f64, dt: f64) {
        self.a = ((target - self.v) / tau).clamp(-a_max, a_max);
        self.v += self.a * dt;
        self.x += self.v * dt;
    }
}

/// Loop memory of one horizontal axis's velocity loop (TRC, ACVH).
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct VelocityMemory {
    /// ∫(v − v_ref) dt, m.
    z: f64,
    /// ACVH: the held ground speed (Some while the stick is centred).
    pub(super) hold: Option<f64>,
    /// Ground-speed command model (TRC), m/s in `v`.
    model: Model,
}

/// The flight control laws at one trim point (see the module doc of [`crate::fcs`]).
#[derive(Clone, Debug)]
pub struct Fcs {
    design: Design,
    /// The options; their laws are the laws in force ([`Fcs::engage`] changes them).
    pub(super) options: FcsOptions,
    /// Integrators of the attitude loops (roll, pitch, heading), rad·s; for SAS axes ∫ė, rad.
    z_att: [f64; 3],
    /// Lagged angular-acceleration increments (the design's lag states), rad/s².
    lag_att: [f64; 3],
    /// Height loop integrator, m·s, and its lagged acceleration, m/s².
    z_height: f64,
    lag_height: f64,
    /// Velocity loops (lateral, forward).
    pub(super) vel: [VelocityMemory; 2],
    /// Speed axis (`ash`).
    speed: SpeedHold,
    /// Command models: roll, pitch, yaw (angle in x, rate in v), vertical (down position,
    /// down velocity).
    models: [Model; 4],
    pub(super) started: bool,
    /// What a law switch in flight starts from ([`super::engage`]).
    pub(super) engagement: Engagement,
    /// Steps in which a control increment hit its limit.
    pub saturated_steps: u64,
    last: References,
}

/// Rotation vector of a unit quaternion, the shortest way round.
fn log(q: DQuat) -> DVec3 {
    let q = if q.w < 0.0 { -q } else { q };
    q.to_scaled_axis()
}

/// Heading-axes ground speed (forward, right) from the NED velocity and the yaw ψ.
fn heading_axes(v_ned: DVec3, psi: f64) -> [f64; 2] {
    let (s, c) = psi.sin_cos();
    [c * v_ned.x + s * v_ned.y, -s * v_ned.x + c * v_ned.y]
}

/// Wraps an angle to (−π, π].
fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let r = (a + std::f64::consts::PI).rem_euclid(t) - std::f64::consts::PI;
    if r <= -std::f64::consts::PI {
        r + t
    } else {
        r
    }
}

/// Conditional integration (anti-windup; Åström & Murray, *Feedback Systems*, 2nd ed.,
/// §11.3): the integrator stops while the output is at its limit and the error would
/// push it further.
fn integrate(z: &mut f64, k_z: f64, error: f64, dt: f64, saturated: bool, raw: f64) {
    // The output is −k_z·z − …: integrating moves it by −k_z·error·dt.
    if !(saturated && (-k_z * error).signum() == raw.signum()) {
        *z += dt * error;
    }
}

impl Fcs {
    /// The FCS at the trim point `x0` (full state of `ac`: rigid body and, with external
    /// actuators, the element states) and `u0` (effector values), stepping at `dt`.
    pub fn new(ac: &Aircraft, x0: &[f64], u0: &[f64], options: &FcsOptions, dt: f64) -> Result<Fcs, ControlError> {
        options.laws.check().map_err(|(axis, why)| ControlError::Design { what: format!("fcs laws ({axis})"), why })?;
        options.scaling.check().map_err(|(k, why)| ControlError::Design { what: format!("fcs scaling ({k})"), why })?;
        let tilt_max = options.scaling.attitude_deg.to_radians();
        let design = Design::new(ac, x0, u0, &Environment::default(), dt, tilt_max)?;
        if options.laws.speed.is_some() && design.speed.is_none() {
            return Err(ControlError::Design {
                what: "fcs laws (speed)".into(),
                why: "`ash` needs a body-x force (a pusher): the aircraft has no Fx authority at the trim point".into(),
            });
        }
        Ok(Fcs {
            design,
            options: options.clone(),
            z_att: [0.0; 3],
            lag_att: [0.0; 3],
            z_height: 0.0,
            lag_height: 0.0,
            vel: [VelocityMemory::default(); 2],
            speed: SpeedHold::default(),
            models: [Model::default(); 4],
            started: false,
            engagement: Engagement::default(),
            saturated_steps: 0,
            last: References::default(),
        })
    }

    /// The FCS at the node's trim point (element states, if any, at their steady values).
    pub fn from_trim(ac: &Aircraft, tr: &TrimReference, options: &FcsOptions, dt: f64) -> Result<Fcs, ControlError> {
        let n = tr.effectors.len();
        if n != ac.n_effectors() {
            return Err(ControlError::Design {
                what: "fcs trim point".into(),
                why: format!("{n} effector values, the aircraft has {}", ac.n_effectors()),
            });
        }
        let u0 = tr.effectors.clone();
        let x0 = trim_state(ac, tr, &u0);
        Fcs::new(ac, &x0, &u0, options, dt)
    }

    /// The design (gains, lags, authorities).
    pub fn design(&self) -> &Design {
        &self.design
    }

    /// The design to change in place, the loop memory (integrators, lag estimates,
    /// command models) kept: the gain schedule ([`crate::schedule`]) writes the design
    /// interpolated at the current flight condition here before each step.
    pub(crate) fn design_mut(&mut self) -> &mut Design {
        &mut self.design
    }

    /// The references of the last step.
    pub fn references(&self) -> &References {
        &self.last
    }

    fn command(&self, axis: Axis, pilot: &PilotValues) -> f64 {
        let law = self.options.laws.of(axis);
        let stick = match axis {
            Axis::Pitch => pilot.pitch,
            Axis::Roll => pilot.roll,
            Axis::Yaw => pilot.yaw,
            Axis::Vertical => pilot.throttle,
            Axis::Speed => pilot.transition,
        };
        let stick = if stick.is_finite() {
            stick
        } else if axis == Axis::Vertical {
            0.5
        } else {
            0.0
        };
        self.options.scaling.stick_to_command(axis, law, stick)
    }

    fn stick_centred(axis: Axis, pilot: &PilotValues) -> bool {
        let s = match axis {
            Axis::Pitch => pilot.pitch,
            Axis::Roll => pilot.roll,
            _ => 0.0,
        };
        s.abs() < DETENT
    }

    /// One step: the total aero + propulsive wrench demand (trim wrench plus the control
    /// increment) for the measured `state` and the pilot's `pilot` input, `dt` after the
    /// previous step.
    pub fn step(&mut self, state: &MeasuredState, pilot: &PilotValues, dt: f64) -> WrenchDemand {
        let dt = if dt > 0.0 && dt.is_finite() { dt } else { self.design.dt };
        let q = DQuat::from_xyzw(state.quaternion[1], state.quaternion[2], state.quaternion[3], state.quaternion[0]).normalize();
        let rb = RigidBody {
            position_ned: DVec3::from(state.position_ned),
            velocity_body: DVec3::from(state.velocity_body),
            attitude: q,
            rates_body: DVec3::from(state.body_rates),
        };
        let [phi, theta, psi] = rb.euler();
        let omega = rb.rates_body;
        let v_ned = DVec3::from(state.velocity_ned);
        if !self.started {
            self.started = true;
            self.models = [
                Model { x: phi, ..Default::default() },
                Model { x: theta, ..Default::default() },
                Model { x: psi, ..Default::default() },
                Model { x: rb.position_ned.z, ..Default::default() },
            ];
            for (i, m) in self.vel.iter_mut().enumerate() {
                m.model.v = heading_axes(v_ned, psi)[1 - i];
            }
        }
        let d = &self.design;
        let e0 = d.euler0;
        let laws = self.options.laws;
        let a_max = [
            MODEL_AUTHORITY[0] * d.attitude[0].nu_max,
            MODEL_AUTHORITY[1] * d.attitude[1].nu_max,
            MODEL_AUTHORITY[2] * d.attitude[2].nu_max,
            MODEL_AUTHORITY[3] * d.height.nu_max,
        ];
        let tilt_lim = self.options.scaling.attitude_deg.to_radians();

        // Speed (ASH): the transition lever's airspeed; the acceleration increment split
        // between the pusher (a body-x force about the trim force) and the pitch attitude
        // (the rotors' thrust tilted) by the airspeed (wingborne module doc).
        let (airspeed, beta) = airspeed_and_sideslip(state.velocity_body);
        let v_cmd = self.command(Axis::Speed, pilot);
        let mut speed_sat = false;
        let nu_x = if laws.speed.is_some() {
            // Signed by the forward velocity: near hover a drift backwards must read as a
            // negative speed, not as a positive airspeed to slow down from.
            let v_signed = if state.velocity_body[0] < 0.0 { -airspeed } else { airspeed };
            let (nu, sat) = self.speed.step(v_cmd, v_signed, d.speed.as_ref(), dt);
            speed_sat = sat;
            Some(nu)
        } else {
            None
        };
        let share = d.force_share.unwrap_or_else(|| pusher_share(airspeed));
        let pitch_for_speed = nu_x.map_or(0.0, |nu| -(1.0 - share) * nu / G);

        // Horizontal axes, i = 0 roll (lateral speed), 1 pitch (forward speed).
        let speed = heading_axes(v_ned, psi);
        let mut angle_ref = [phi, theta];
        let mut euler_rate_ref = [0.0; 3];
        let mut euler_acc_ref = [0.0; 3];
        let mut ground_ref = [f64::NAN; 2];
        for (i, axis) in [Axis::Roll, Axis::Pitch].into_iter().enumerate() {
            let cmd = self.command(axis, pilot);
            let vi = 1 - i;
            let vloop = if i == 0 { &d.lateral } else { &d.forward };
            let model = &mut self.models[i];
            let velocity_ref = match laws.of(axis) {
                Law::Trc => {
                    let m = &mut self.vel[i].model;
                    if self.engagement.pending[i] {
                        // Engaged in flight: from the measured ground speed.
                        *m = Model { v: speed[vi], ..Default::default() };
                    }
                    m.rate(cmd, VELOCITY_MODEL_TAU_S, f64::INFINITY, dt);
                    Some(m.v)
                }
                Law::Acvh if Self::stick_centred(axis, pilot) => {
                    let mem = &mut self.vel[i];
                    if mem.hold.is_none() {
                        mem.hold = Some(speed[vi]);
                        mem.z = 0.0;
                    }
                    mem.hold
                }
                _ => None,
            };
            match (laws.of(axis), velocity_ref) {
                (_, Some(v_ref)) => {
                    let ang = if i == 0 { phi } else { theta };
                    let rate = omega[i];
                    let e_v = speed[vi] - v_ref;
                    let mem = &mut self.vel[i];
                    let mut x = [mem.z, self.z_att[i], e_v, ang - e0[i], rate, self.lag_att[i], model.x - e0[i], model.v];
                    if self.engagement.pending[i] {
                        let c = engage::continuing_target(model.x, model.v, model.a, ATTITUDE_MODEL_RAD_S) - e0[i];
                        mem.z = engage::velocity_integrator(vloop, x, c);
                        x[0] = mem.z;
                    }
                    let (c, raw, sat) = vloop.command(x);
                    integrate(&mut mem.z, vloop.k[0], e_v, dt, sat, raw);
                    model.angle(e0[i] + c, ATTITUDE_MODEL_RAD_S, a_max[i], dt);
                    (angle_ref[i], euler_rate_ref[i], euler_acc_ref[i]) = (model.x, model.v, model.a);
                    ground_ref[vi] = v_ref;
                }
                (Law::Acah | Law::Acvh | Law::Pac, None) => {
                    self.vel[i].hold = None;
                    let target = if i == 1 && nu_x.is_some() { e0[i] + cmd + pitch_for_speed } else { e0[i] + cmd };
                    model.angle(target, ATTITUDE_MODEL_RAD_S, a_max[i], dt);
                    (angle_ref[i], euler_rate_ref[i], euler_acc_ref[i]) = (model.x, model.v, model.a);
                }
                (Law::Att, None) => {
                    model.rate(cmd, RATE_MODEL_TAU_S, a_max[i], dt);
                    model.x = model.x.clamp(e0[i] - tilt_lim, e0[i] + tilt_lim);
                    (angle_ref[i], euler_rate_ref[i], euler_acc_ref[i]) = (model.x, model.v, model.a);
                }
                (_, None) => {
                    // SAS: the rate model; no attitude held.
                    model.rate(cmd, RATE_MODEL_TAU_S, a_max[i], dt);
                    model.x = if i == 0 { phi } else { theta };
                    (euler_rate_ref[i], euler_acc_ref[i]) = (model.v, model.a);
                }
            }
        }
        // Yaw: RCHH heading reference integrates the rate model; CT likewise, its rate that
        // of the coordinated turn at the roll reference (wingborne module doc); SAS: rate only.
        let yaw_cmd = match laws.yaw {
            Law::Ct => heading_rate_command(self.command(Axis::Yaw, pilot), angle_ref[0], airspeed, beta),
            _ => self.command(Axis::Yaw, pilot),
        };
        let ym = &mut self.models[2];
        ym.rate(yaw_cmd, RATE_MODEL_TAU_S, a_max[2], dt);
        if !matches!(laws.yaw, Law::Rchh | Law::Ct) {
            ym.x = psi;
        }
        ym.x = wrap(ym.x);
        let psi_ref = ym.x;
        (euler_rate_ref[2], euler_acc_ref[2]) = (ym.v, ym.a);
        // Body-rate references from the Euler-rate references (3-2-1 kinematics, e.g.
        // Stevens, Lewis & Johnson eq. 1.4-4): p = φ̇ − ψ̇ sθ, q = θ̇ cφ + ψ̇ sφ cθ,
        // r = −θ̇ sφ + ψ̇ cφ cθ; accelerations by the same map (rate products neglected).
        let (sf, cf) = phi.sin_cos();
        let (st, ct) = theta.sin_cos();
        let to_body = |e: [f64; 3]| DVec3::new(e[0] - e[2] * st, e[1] * cf + e[2] * sf * ct, -e[1] * sf + e[2] * cf * ct);
        let rate_ref = to_body(euler_rate_ref);
        let acc_ref = to_body(euler_acc_ref);
        // Attitude error in body axes: q = q_ref ⊗ Exp(e) (the linear model's e).
        let q_ref = RigidBody::attitude_from_euler(angle_ref[0], angle_ref[1], psi_ref);
        let e = log(q_ref.inverse() * q);
        let de = omega - rate_ref;
        let laws_att = [laws.roll, laws.pitch, laws.yaw];
        let mut nu = [0.0; 3];
        let mut any_sat = false;
        for i in 0..3 {
            let rate_only = laws_att[i] == Law::Sas;
            let (n, raw, sat, err, k_z, alpha) = if rate_only {
                let l = &d.rate[i];
                if self.engagement.rebase {
                    let nu_old = self.engagement.last_nu[i];
                    self.z_att[i] = engage::rate_integrator(l, de[i], self.lag_att[i], rate_ref[i], acc_ref[i], nu_old);
                }
                let (n, raw, sat) = l.control(self.z_att[i], de[i], self.lag_att[i], rate_ref[i], acc_ref[i]);
                (n, raw, sat, de[i], l.k[0], l.alpha)
            } else {
                let l = &d.attitude[i];
                if self.engagement.rebase {
                    let nu_old = self.engagement.last_nu[i];
                    self.z_att[i] = engage::angle_integrator(l, e[i], de[i], self.lag_att[i], rate_ref[i], acc_ref[i], nu_old);
                }
                let (n, raw, sat) = l.control(self.z_att[i], e[i], de[i], self.lag_att[i], rate_ref[i], acc_ref[i]);
                (n, raw, sat, e[i], l.k[0], l.alpha)
            };
            integrate(&mut self.z_att[i], k_z, err, dt, sat, raw);
            self.lag_att[i] += alpha * (n - self.lag_att[i]);
            nu[i] = n;
            any_sat |= sat;
        }
        self.engagement = Engagement { last_nu: nu, ..Engagement::default() };
        // Vertical (VRC): climb-rate command model, height hold on its integrated position.
        let w_cmd = -self.command(Axis::Vertical, pilot);
        let vm = &mut self.models[3];
        vm.rate(w_cmd, RATE_MODEL_TAU_S, a_max[3], dt);
        let h = &d.height;
        let e_z = rb.position_ned.z - vm.x;
        let e_w = v_ned.z - vm.v;
        let (nu_z, raw_z, sat_z) = h.control(self.z_height, e_z, e_w, self.lag_height, vm.v, vm.a);
        integrate(&mut self.z_height, h.k[0], e_z, dt, sat_z, raw_z);
        self.lag_height += h.alpha * (nu_z - self.lag_height);
        any_sat |= sat_z | speed_sat;
        if any_sat {
            self.saturated_steps += 1;
        }

        // The wrench: trim + I·ν (so that I⁻¹·ΔM = ν exactly: no inertia cross-coupling),
        // vertical: (trim + m·ν_z) scaled by the tilt (cos φ₀ cos θ₀)/(cos φ cos θ).
        let moment = d.trim_moment + d.inertia * DVec3::from(nu);
        let tilt = (e0[0].cos() * e0[1].cos()) / (cf * ct).max(MIN_TILT_COSINE);
        let mut force = d.trim_force;
        force.z = (d.trim_force.z + d.mass * nu_z) * tilt;
        if let Some(nu_x) = nu_x {
            force.x = d.trim_force.x + d.mass * share * nu_x;
        }
        self.last = References {
            euler: [angle_ref[0], angle_ref[1], psi_ref],
            rates: rate_ref.to_array(),
            z_down: vm.x,
            w_down: vm.v,
            ground_speed: ground_ref,
            airspeed: if nu_x.is_some() { self.speed.reference() } else { f64::NAN },
        };
        WrenchDemand { force_body: force.to_array(), moment_body: moment.to_array() }
    }
}

impl Fcs {
    /// The laws in force.
    pub fn laws(&self) -> LawSelection {
        self.options.laws
    }

    /// Engages `laws` from the next step on, with a bumpless transfer on every axis whose
    /// law changes (module doc); returns those changes (none: nothing to do). A selection
    /// the axes cannot fly is refused and the laws in force are kept.
    pub fn engage(&mut self, laws: LawSelection) -> Result<Vec<LawSwitch>, ModeError> {
        laws.check().map_err(|(_, why)| ModeError::Refused { mode: encode_mode(&laws), why })?;
        let old = self.options.laws;
        let mut switches = Vec::new();
        for axis in Axis::ALL {
            let (from, to) = (old.of(axis), laws.of(axis));
            if from == to {
                continue;
            }
            switches.push(LawSwitch { axis, from, to });
            if let Some(i) = engage::loop_index(axis) {
                // Before the first step there is no old law to transfer from.
                self.engagement.pending[i] = self.started;
                self.engagement.rebase |= self.started;
                if i < 2 {
                    // An ACVH hold is captured anew at the switch.
                    self.vel[i].hold = None;
                }
            }
        }
        self.options.laws = laws;
        Ok(switches)
    }
}

/// The full state of `ac` at a trim point (element states at their steady values).
pub fn trim_state(ac: &Aircraft, tr: &TrimReference, u0: &[f64]) -> Vec<f64> {
    let mut x0 = vec![0.0; ac.n_states()];
    x0[..RIGID_STATES].copy_from_slice(&tr.rigid_state());
    if ac.actuator_mode == vtol_dynamics::model::ActuatorMode::Internal {
        let n = ac.n_effectors();
        x0[13..13 + n].copy_from_slice(u0);
    }
    if ac.n_element_states > 0 {
        let start = ac.element_state_start();
        let mut out = vec![0.0; ac.n_element_states];
        vtol_dynamics::dynamics::steady_element_states(ac, &x0, u0, &Environment::default(), &mut out);
        x0[start..start + ac.n_element_states].copy_from_slice(&out);
    }
    x0
}
