//! The ten bus messages of the ESSENCE loop (DESIGN.md "Data flow").
//!
//! Conventions: every value is `f64` in SI units (rad, rad/s, m, m/s, N, N·m, W, s) unless the
//! field name carries its unit; earth axes NED, body axes FRD; quaternion body→NED,
//! scalar first `[w, x, y, z]`; effector arrays follow the aircraft file's `[[effectors]]`
//! order and carry a count. Enumerations travel as raw `u32`/`u8` codes (an invalid
//! discriminant read from shared memory would be undefined behaviour in a Rust `enum`);
//! each has a typed accessor. Fixed capacities: [`MAX_EFFECTORS`] = 64,
//! [`MAX_ROTORS`] = 32, [`MAX_ELEMENTS`] = 64, [`MAX_INPUTS`] = 16.

#[cfg(feature = "zero-copy")]
use crate::__private::ZeroCopySend;
use crate::header::layout::MessageHeader;
use crate::reject::RejectReason;
use crate::schema::bus_struct;

/// Capacity of every effector array (aircraft file `[[effectors]]`).
pub const MAX_EFFECTORS: usize = 64;
/// Capacity of every per-rotor array.
pub const MAX_ROTORS: usize = 32;
/// Capacity of every per-element array (the model's element order).
pub const MAX_ELEMENTS: usize = 64;
/// Capacity of the per-input arrays of [`Health`].
pub const MAX_INPUTS: usize = 16;
/// Capacity of the rejection-count array of [`Health`] (indexed by [`RejectReason`]).
pub const MAX_REJECT_REASONS: usize = 16;

const _: () = assert!(RejectReason::COUNT <= MAX_REJECT_REASONS);
/// Number of auxiliary channels of [`PilotInput`].
pub const PILOT_AUX_CHANNELS: usize = 8;

macro_rules! code_enum {
    ($(#[$meta:meta])* $name:ident : $repr:ty, prefix $prefix:literal { $( $(#[$vmeta:meta])* $v:ident = $c:literal, )* }) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        #[repr($repr)]
        pub enum $name { $( $(#[$vmeta])* $v = $c, )* }
        impl $name {
            /// Every variant, in code order.
            pub const ALL: &'static [$name] = &[$($name::$v),*];
            /// The variant with this wire code, if any.
            pub fn from_code(code: $repr) -> Option<Self> {
                match code { $( $c => Some($name::$v), )* _ => None }
            }
            /// The wire code.
            pub fn code(self) -> $repr { self as $repr }
        }
        impl $crate::schema::MsgConstants for $name {
            const PREFIX: &'static str = $prefix;
            fn codes() -> Vec<(&'static str, u64)> {
                vec![$( (stringify!($v), $c as u64), )*]
            }
        }
    };
}

code_enum! {
    /// Health of one effector ([`EffectorStatus::health`], [`SimControl::failure`]).
    EffectorHealth: u8, prefix "" {
        /// Works normally.
        Healthy = 0,
        /// Produces nothing: value forced to the failed value (e.g. a stopped rotor, 0 rad/s).
        Failed = 1,
        /// Stuck at a value ([`EffectorStatus::value`]).
        Stuck = 2,
    }
}

code_enum! {
    /// Commands of [`SimControl::command`].
    SimCommand: u32, prefix "" {
        /// Re-trim at the flight condition in the message and restart from it.
        Reset = 1,
        /// Stop stepping (time stands still).
        Pause = 2,
        /// Resume stepping.
        Resume = 3,
        /// While paused: compute `step_count` steps, then pause again.
        SingleStep = 4,
        /// Change pacing to `pacing` (and `realtime_factor`).
        SetPacing = 5,
        /// Apply `failure` to effector `effector_index` (value `failure_value` when stuck).
        InjectFailure = 6,
        /// Make effector `effector_index` healthy again.
        ClearFailure = 7,
        /// Set the steady wind to `wind_ned`.
        SetWind = 8,
        /// Acknowledgement (published by the receiver on the `control/ack` topic): the command
        /// `ack_publisher_id`/`ack_sequence` took effect at `effective_step` (`ack_result` 0)
        /// or was refused (`ack_result` = a `RejectReason` code + 1).
        Acknowledge = 9,
        /// Engage in the FCS the laws of `law_mode` from `apply_at_step` on (a law selection
        /// encoded as in `PilotInput.mode`: bit 31, four bits per axis; an axis at 0 is left
        /// to the pilot's request; without bit 31, every axis back to the pilot's request).
        /// Applied and acknowledged by the FCS bridge, not the node.
        EngageLaw = 10,
    }
}

code_enum! {
    /// Pacing modes (DESIGN.md "Pacing"): the one definition, for the wire (its code), files
    /// (serde, lowercase) and flags (clap); [`crate::modes`] has its names.
    #[derive(serde::Serialize, serde::Deserialize, clap::ValueEnum)]
    #[serde(rename_all = "lowercase")]
    #[value(rename_all = "lowercase")]
    Pacing: u32, prefix "PACING_" {
        /// Absolute wall-clock deadlines.
        Realtime = 0,
        /// Step k+1 only once the inputs of step k arrived.
        Lockstep = 1,
        /// As fast as possible with the latest inputs.
        Free = 2,
    }
}

code_enum! {
    /// State of a process in [`Health::state`].
    ProcessState: u32, prefix "STATE_" {
        /// Loading, trimming, connecting.
        Starting = 0,
        /// Stepping normally.
        Running = 1,
        /// Paused by `SimControl`.
        Paused = 2,
        /// Inputs timed out: the failsafe in [`Health::failsafe`] applies.
        Failsafe = 3,
        /// Shutting down.
        Stopping = 4,
        /// Stopped by an error.
        Error = 5,
        /// Waiting for an input no message has come on yet (the inputs with a negative
        /// [`Health::input_age`]): a lockstep node before its first command, or a process
        /// waiting for an outside process that takes a bridge's place (`[processes.NAME]
        /// external = true`, docs/sessions.md).
        Waiting = 6,
    }
}

code_enum! {
    /// Failsafe policies ([`Health::failsafe`]).
    FailsafeMode: u32, prefix "FAILSAFE_" {
        /// No failsafe active.
        None = 0,
        /// Hold the last valid command.
        Hold = 1,
        /// Effectors to idle.
        Idle = 2,
        /// Effectors back to the trim values of the last [`TrimPoint`].
        Trim = 3,
    }
}

code_enum! {
    /// Why a [`TrimPoint`] was published.
    TrimReason: u32, prefix "REASON_" {
        /// Initial trim at start-up.
        Startup = 0,
        /// Reset by a [`SimCommand::Reset`].
        Reset = 1,
        /// Started from a given state, not trimmed.
        GivenState = 2,
    }
}

/// Sentinel for [`SimControl::apply_at_step`]: apply at the next step boundary.
pub const APPLY_NEXT_STEP: u64 = u64::MAX;

bus_struct! {
    /// Achieved effector values the node applies (published by the actuators bridge, or by
    /// the allocation when actuators run inside the engine).
    pub struct EffectorCommand {
        /// Common header; `step` = the step these values are applied at.
        pub header: MessageHeader,
        /// Number of used entries of `value` (the aircraft's effector count), at most 64.
        pub effector_count: u32,
        /// Reserved, 0 (keeps the arrays 8-byte aligned in C and in CDR alike).
        pub reserved: u32,
        /// Effector values in `[[effectors]]` order, SI: rad/s (rotor speed), rad (pitch,
        /// tilt, deflection), m (translation), N (thrust).
        pub value: [f64; 64],
    }
}

bus_struct! {
    /// Health of every effector, published by whoever applies failures (the actuators bridge,
    /// or the node when actuators run inside the engine).
    pub struct EffectorStatus {
        /// Common header.
        pub header: MessageHeader,
        /// Number of used entries, at most 64.
        pub effector_count: u32,
        /// Reserved, 0.
        pub reserved: u32,
        /// Per effector: 0 healthy, 1 failed, 2 stuck (`EffectorHealth`).
        #[codes(EffectorHealth)]
        pub health: [u8; 64],
        /// Per effector: the value it is stuck at or produces when failed, SI; 0 when healthy.
        pub value: [f64; 64],
    }
}

bus_struct! {
    /// Pilot stick, pedals and levers, normalized (dimensionless).
    pub struct PilotInput {
        /// Common header.
        pub header: MessageHeader,
        /// Requested flight mode (0 = default of the FCS).
        pub mode: u32,
        /// Button bit field.
        pub buttons: u32,
        /// Lateral stick, -1 (left) to 1 (right).
        pub roll: f64,
        /// Longitudinal stick, -1 (push, nose down) to 1 (pull, nose up).
        pub pitch: f64,
        /// Pedals, -1 (left) to 1 (right).
        pub yaw: f64,
        /// Throttle / collective lever, 0 to 1.
        pub throttle: f64,
        /// Transition (tilt) lever, 0 (hover) to 1 (cruise).
        pub transition: f64,
        /// Auxiliary channels, -1 to 1.
        pub aux: [f64; 8],
    }
}

bus_struct! {
    /// Demand of the flight control laws to the control allocation: a body wrench about the
    /// aircraft reference point (aerodynamic + propulsive, gravity excluded).
    pub struct ControlDemand {
        /// Common header.
        pub header: MessageHeader,
        /// Control mode of the FCS (0 = wrench demand).
        pub mode: u32,
        /// Reserved, 0.
        pub reserved: u32,
        /// Demanded force, body axes FRD, N.
        pub force_body: [f64; 3],
        /// Demanded moment about the reference point, body axes FRD, N·m.
        pub moment_body: [f64; 3],
        /// Allocation weights of (Fx, Fy, Fz, L, M, N); all 0 = the allocation's defaults.
        pub axis_weight: [f64; 6],
        /// Transition schedule hint for over-actuated aircraft, 0 (hover) to 1 (cruise).
        pub transition: f64,
    }
}

bus_struct! {
    /// Effector values demanded by the control allocation (input of the actuator models).
    pub struct EffectorDemand {
        /// Common header.
        pub header: MessageHeader,
        /// Number of used entries, at most 64.
        pub effector_count: u32,
        /// Reserved, 0.
        pub reserved: u32,
        /// Demanded effector values in `[[effectors]]` order, SI (as `EffectorCommand`).
        pub value: [f64; 64],
    }
}

bus_struct! {
    /// Aircraft state after a step, published by the node.
    pub struct AircraftState {
        /// Common header; `step`/`time` = the state at the end of that step.
        pub header: MessageHeader,
        /// Position of the reference point in earth axes NED, m.
        pub position_ned: [f64; 3],
        /// Velocity in earth axes NED, m/s.
        pub velocity_ned: [f64; 3],
        /// Velocity in body axes FRD, m/s.
        pub velocity_body: [f64; 3],
        /// Attitude quaternion body to NED, scalar first [w, x, y, z].
        pub quaternion: [f64; 4],
        /// Euler angles roll, pitch, yaw (ZYX), rad.
        pub euler: [f64; 3],
        /// Body rates p, q, r, rad/s.
        pub body_rates: [f64; 3],
        /// Acceleration of the reference point in earth axes NED, m/s^2.
        pub acceleration_ned: [f64; 3],
        /// Angular acceleration in body axes, rad/s^2.
        pub angular_acceleration_body: [f64; 3],
        /// Specific force (accelerometer: non-gravitational force / mass), body axes, m/s^2.
        pub specific_force_body: [f64; 3],
        /// Wind velocity in earth axes NED, m/s.
        pub wind_ned: [f64; 3],
        /// True airspeed, m/s.
        pub airspeed: f64,
        /// Angle of attack, rad.
        pub alpha: f64,
        /// Sideslip angle, rad.
        pub beta: f64,
        /// Altitude above the NED origin's reference altitude, m.
        pub altitude: f64,
    }
}

bus_struct! {
    /// The trimmed state and effector values the node started from or reset to.
    pub struct TrimPoint {
        /// Common header; `step` = the step the node (re)starts from.
        pub header: MessageHeader,
        /// Why: 0 start-up, 1 reset, 2 given state (`TrimReason`).
        #[codes(TrimReason)]
        pub reason: u32,
        /// 1 if the trim converged, 0 otherwise.
        pub converged: u32,
        /// Publisher id of the `SimControl` that caused it (0 at start-up).
        pub source_publisher_id: u64,
        /// Sequence number of that `SimControl` (0 at start-up).
        pub source_sequence: u64,
        /// Requested true airspeed, m/s.
        pub airspeed: f64,
        /// Requested flight-path angle, rad.
        pub flight_path_angle: f64,
        /// Requested heading, rad.
        pub heading: f64,
        /// Requested altitude, m.
        pub altitude: f64,
        /// Trimmed position, NED, m.
        pub position_ned: [f64; 3],
        /// Trimmed velocity, body axes FRD, m/s.
        pub velocity_body: [f64; 3],
        /// Trimmed attitude quaternion body to NED, scalar first.
        pub quaternion: [f64; 4],
        /// Trimmed body rates, rad/s.
        pub body_rates: [f64; 3],
        /// Trimmed velocity, NED, m/s.
        pub velocity_ned: [f64; 3],
        /// Trimmed Euler angles roll, pitch, yaw, rad.
        pub euler: [f64; 3],
        /// Trimmed angle of attack, rad.
        pub alpha: f64,
        /// Trimmed sideslip, rad.
        pub beta: f64,
        /// Norm of the remaining accelerations at the trim point (m/s^2 and rad/s^2 mixed).
        pub residual: f64,
        /// Total shaft power at trim, W.
        pub power: f64,
        /// Number of used effector entries, at most 64.
        pub effector_count: u32,
        /// Reserved, 0.
        pub reserved: u32,
        /// Trimmed effector values in `[[effectors]]` order, SI.
        pub effector_value: [f64; 64],
    }
}

bus_struct! {
    /// Loads of the last step: per element wrench, per rotor performance, totals.
    pub struct Loads {
        /// Common header.
        pub header: MessageHeader,
        /// Number of used element entries (the model's element order), at most 64.
        pub element_count: u32,
        /// Number of used rotor entries (rotor order of the model), at most 32.
        pub rotor_count: u32,
        /// Element force x (forward), body axes, N.
        pub element_force_x: [f64; 64],
        /// Element force y (right), body axes, N.
        pub element_force_y: [f64; 64],
        /// Element force z (down), body axes, N.
        pub element_force_z: [f64; 64],
        /// Element moment about the reference point, body x, N·m.
        pub element_moment_x: [f64; 64],
        /// Element moment about the reference point, body y, N·m.
        pub element_moment_y: [f64; 64],
        /// Element moment about the reference point, body z, N·m.
        pub element_moment_z: [f64; 64],
        /// Rotor thrust along its shaft, N.
        pub rotor_thrust: [f64; 32],
        /// Rotor shaft torque, N·m.
        pub rotor_torque: [f64; 32],
        /// Rotor shaft power, W.
        pub rotor_power: [f64; 32],
        /// Rotor speed, rad/s.
        pub rotor_speed: [f64; 32],
        /// Rotor induced velocity at the disk, m/s.
        pub rotor_inflow: [f64; 32],
        /// Total aerodynamic + propulsive force, body axes, N.
        pub total_force_body: [f64; 3],
        /// Total moment about the reference point, body axes, N·m.
        pub total_moment_body: [f64; 3],
        /// Total shaft power, W.
        pub total_power: f64,
    }
}

bus_struct! {
    /// Health of one process (10 Hz): progress, pacing, inputs, rejections.
    pub struct Health {
        /// Common header; `publisher_id` says which process.
        pub header: MessageHeader,
        /// Process state (`ProcessState`).
        #[codes(ProcessState)]
        pub state: u32,
        /// Active failsafe (`FailsafeMode`, 0 = none).
        #[codes(FailsafeMode)]
        pub failsafe: u32,
        /// Pacing in use (`Pacing`).
        #[codes(Pacing)]
        pub pacing: u32,
        /// Number of used input entries, at most 16.
        pub input_count: u32,
        /// Last completed step.
        pub step: u64,
        /// Steps that finished after their deadline (realtime pacing).
        pub overruns: u64,
        /// Steps skipped after a stall (realtime pacing).
        pub skipped_steps: u64,
        /// Messages received (all inputs).
        pub received: u64,
        /// Messages accepted (all inputs).
        pub accepted: u64,
        /// Messages lost to full receive queues.
        pub dropped: u64,
        /// Lateness of the last step against its deadline, s.
        pub lateness_last: f64,
        /// Largest lateness so far, s.
        pub lateness_max: f64,
        /// Longest step computation so far, s.
        pub step_duration_max: f64,
        /// Per input: `MessageKind` code of the input.
        #[codes(crate::kind::MessageKind)]
        pub input_kind: [u32; 16],
        /// Per input: age of its last valid message, s; negative if none yet.
        pub input_age: [f64; 16],
        /// Rejected messages, indexed by `RejectReason` code.
        #[codes(RejectReason)]
        pub rejected: [u64; 16],
    }
}

bus_struct! {
    /// Session control: reset, pause, resume, single step, pacing, failures, wind, laws engaged
    /// in the FCS; and its acknowledgement. Applied at `apply_at_step` so that lockstep runs stay deterministic.
    pub struct SimControl {
        /// Common header.
        pub header: MessageHeader,
        /// Command (`SimCommand`).
        #[codes(SimCommand)]
        pub command: u32,
        /// New pacing for SetPacing (`Pacing`).
        #[codes(Pacing)]
        pub pacing: u32,
        /// Step at which the command takes effect; u64::MAX = the next step boundary.
        pub apply_at_step: u64,
        /// SingleStep: number of steps to compute.
        pub step_count: u64,
        /// Reset: true airspeed, m/s.
        pub airspeed: f64,
        /// Reset: flight-path angle, rad.
        pub flight_path_angle: f64,
        /// Reset: heading, rad.
        pub heading: f64,
        /// Reset: altitude, m.
        pub altitude: f64,
        /// SetPacing: wall-clock speed factor of realtime pacing (1 = real time).
        pub realtime_factor: f64,
        /// InjectFailure/ClearFailure: effector index in `[[effectors]]` order.
        pub effector_index: u32,
        /// InjectFailure: `EffectorHealth` code (1 failed, 2 stuck).
        #[codes(EffectorHealth)]
        pub failure: u32,
        /// InjectFailure: the stuck or failed value, SI.
        pub failure_value: f64,
        /// SetWind: steady wind, NED, m/s.
        pub wind_ned: [f64; 3],
        /// Acknowledge: publisher id of the acknowledged command.
        pub ack_publisher_id: u64,
        /// Acknowledge: sequence number of the acknowledged command.
        pub ack_sequence: u64,
        /// Acknowledge: step at which it took effect.
        pub effective_step: u64,
        /// Acknowledge: 0 done, else 1 + the `RejectReason` code that refused it.
        pub ack_result: u32,
        /// EngageLaw: the laws to engage, encoded as `PilotInput.mode` (0 otherwise).
        pub law_mode: u32,
    }
}

fn count_ok(count: u32, capacity: usize) -> Result<(), RejectReason> {
    if count as usize > capacity {
        Err(RejectReason::CountAboveCapacity)
    } else {
        Ok(())
    }
}

fn unit_quaternion(q: &[f64; 4]) -> Result<(), RejectReason> {
    let n2: f64 = q.iter().map(|v| v * v).sum();
    if (n2 - 1.0).abs() > 1e-6 {
        Err(RejectReason::InvalidValue)
    } else {
        Ok(())
    }
}

fn within(v: f64, lo: f64, hi: f64) -> Result<(), RejectReason> {
    if v < lo || v > hi {
        Err(RejectReason::OutOfLimits)
    } else {
        Ok(())
    }
}

/// Checks a value array against per-effector limits `[min, max]` (SI, aircraft order); used
/// by the node for [`EffectorCommand`] and by the actuators for [`EffectorDemand`].
pub fn check_effector_limits(count: u32, value: &[f64; MAX_EFFECTORS], min: &[f64], max: &[f64]) -> Result<(), RejectReason> {
    let n = count as usize;
    if n > MAX_EFFECTORS || n > min.len() || n > max.len() {
        return Err(RejectReason::CountAboveCapacity);
    }
    for i in 0..n {
        if !(value[i] >= min[i] && value[i] <= max[i]) {
            return Err(RejectReason::OutOfLimits);
        }
    }
    Ok(())
}

impl EffectorCommand {
    /// The used values, `value[..effector_count]` (clamped to capacity).
    pub fn values(&self) -> &[f64] {
        &self.value[..(self.effector_count as usize).min(MAX_EFFECTORS)]
    }
    /// Checks the values against per-effector limits (see [`check_effector_limits`]).
    pub fn check_limits(&self, min: &[f64], max: &[f64]) -> Result<(), RejectReason> {
        check_effector_limits(self.effector_count, &self.value, min, max)
    }
}

impl EffectorDemand {
    /// The used values, `value[..effector_count]` (clamped to capacity).
    pub fn values(&self) -> &[f64] {
        &self.value[..(self.effector_count as usize).min(MAX_EFFECTORS)]
    }
    /// Checks the values against per-effector limits (see [`check_effector_limits`]).
    pub fn check_limits(&self, min: &[f64], max: &[f64]) -> Result<(), RejectReason> {
        check_effector_limits(self.effector_count, &self.value, min, max)
    }
}

impl EffectorStatus {
    /// Health of effector `i` (`None` for an invalid code or index).
    pub fn health_of(&self, i: usize) -> Option<EffectorHealth> {
        self.health.get(i).and_then(|&c| EffectorHealth::from_code(c))
    }
}

impl Health {
    /// Counts one rejection.
    pub fn count_rejection(&mut self, reason: RejectReason) {
        self.rejected[reason as usize] += 1;
    }
    /// Rejections counted for `reason`.
    pub fn rejections(&self, reason: RejectReason) -> u64 {
        self.rejected[reason as usize]
    }
}

impl SimControl {
    /// The command (`None` for an invalid code).
    pub fn command(&self) -> Option<SimCommand> {
        SimCommand::from_code(self.command)
    }
}

/// Per-type content checks beyond finiteness and the header (called by `validate`).
pub(crate) trait CheckContents {
    fn check_contents(&self) -> Result<(), RejectReason>;
}

impl CheckContents for EffectorCommand {
    fn check_contents(&self) -> Result<(), RejectReason> {
        count_ok(self.effector_count, MAX_EFFECTORS)
    }
}

impl CheckContents for EffectorDemand {
    fn check_contents(&self) -> Result<(), RejectReason> {
        count_ok(self.effector_count, MAX_EFFECTORS)
    }
}

impl CheckContents for EffectorStatus {
    fn check_contents(&self) -> Result<(), RejectReason> {
        count_ok(self.effector_count, MAX_EFFECTORS)?;
        if self.health.iter().any(|&c| EffectorHealth::from_code(c).is_none()) {
            return Err(RejectReason::InvalidCode);
        }
        Ok(())
    }
}

impl CheckContents for PilotInput {
    fn check_contents(&self) -> Result<(), RejectReason> {
        within(self.roll, -1.0, 1.0)?;
        within(self.pitch, -1.0, 1.0)?;
        within(self.yaw, -1.0, 1.0)?;
        within(self.throttle, 0.0, 1.0)?;
        within(self.transition, 0.0, 1.0)?;
        self.aux.iter().try_for_each(|&v| within(v, -1.0, 1.0))
    }
}

impl CheckContents for ControlDemand {
    fn check_contents(&self) -> Result<(), RejectReason> {
        within(self.transition, 0.0, 1.0)?;
        if self.axis_weight.iter().any(|&w| w < 0.0) {
            return Err(RejectReason::InvalidValue);
        }
        Ok(())
    }
}

impl CheckContents for AircraftState {
    fn check_contents(&self) -> Result<(), RejectReason> {
        unit_quaternion(&self.quaternion)
    }
}

impl CheckContents for TrimPoint {
    fn check_contents(&self) -> Result<(), RejectReason> {
        count_ok(self.effector_count, MAX_EFFECTORS)?;
        if TrimReason::from_code(self.reason).is_none() || self.converged > 1 {
            return Err(RejectReason::InvalidCode);
        }
        unit_quaternion(&self.quaternion)
    }
}

impl CheckContents for Loads {
    fn check_contents(&self) -> Result<(), RejectReason> {
        count_ok(self.element_count, MAX_ELEMENTS)?;
        count_ok(self.rotor_count, MAX_ROTORS)
    }
}

impl CheckContents for Health {
    fn check_contents(&self) -> Result<(), RejectReason> {
        count_ok(self.input_count, MAX_INPUTS)?;
        if ProcessState::from_code(self.state).is_none()
            || FailsafeMode::from_code(self.failsafe).is_none()
            || Pacing::from_code(self.pacing).is_none()
        {
            return Err(RejectReason::InvalidCode);
        }
        Ok(())
    }
}

impl CheckContents for SimControl {
    fn check_contents(&self) -> Result<(), RejectReason> {
        let command = self.command().ok_or(RejectReason::InvalidCode)?;
        match command {
            SimCommand::SetPacing => {
                if Pacing::from_code(self.pacing).is_none() {
                    return Err(RejectReason::InvalidCode);
                }
                if self.pacing == Pacing::Realtime as u32 && self.realtime_factor <= 0.0 {
                    return Err(RejectReason::InvalidValue);
                }
            }
            SimCommand::InjectFailure | SimCommand::ClearFailure => {
                if self.effector_index as usize >= MAX_EFFECTORS {
                    return Err(RejectReason::CountAboveCapacity);
                }
                if command == SimCommand::InjectFailure
                    && !matches!(
                        u8::try_from(self.failure).ok().and_then(EffectorHealth::from_code),
                        Some(EffectorHealth::Failed | EffectorHealth::Stuck)
                    )
                {
                    return Err(RejectReason::InvalidCode);
                }
            }
            SimCommand::SingleStep if self.step_count == 0 => {
                return Err(RejectReason::InvalidValue);
            }
            _ => {}
        }
        Ok(())
    }
}
