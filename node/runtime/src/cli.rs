//! The node's command-line flags, as a `clap::Args` struct: the `vtol-node` binary parses
//! them, and `vtol node` can `#[command(flatten)]` the same struct.

use std::path::PathBuf;

use vtol_bus::TransportKind;
use vtol_dynamics::limits;
use vtol_messages::{Failsafe, Pacing};

use crate::config::NodeConfig;
use crate::error::NodeError;

/// Flags of the fixed-step VTOL flight-dynamics node: trims, then steps at a fixed dt, applying the
/// effector commands it receives and publishing state, loads and health on the bus.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct NodeArgs {
    /// TOML configuration file (flags given here override it).
    #[arg(long, short)]
    pub config: Option<PathBuf>,
    /// Aircraft description (TOML).
    #[arg(long, short)]
    pub aircraft: Option<PathBuf>,
    /// Parameter override of the aircraft file, PATH=VALUE (repeatable).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
    /// Session name: topics under `vtol/<session>/` (`--session` is accepted too).
    #[arg(long = "session-name", alias = "session", value_name = "NAME")]
    pub session: Option<String>,
    /// Publisher name of this node.
    #[arg(long)]
    pub name: Option<String>,
    /// Transport.
    #[arg(long, value_enum)]
    pub transport: Option<TransportKind>,
    /// zenoh: endpoint to listen on (repeatable), e.g. tcp/127.0.0.1:7447.
    #[arg(long)]
    pub listen: Vec<String>,
    /// zenoh: endpoint to connect to (repeatable).
    #[arg(long)]
    pub connect: Vec<String>,
    /// zenoh: JSON5 configuration file.
    #[arg(long)]
    pub zenoh_config: Option<PathBuf>,
    /// Pacing.
    #[arg(long, value_enum)]
    pub pacing: Option<Pacing>,
    /// Fixed step, s (default 0.001).
    #[arg(long)]
    pub dt: Option<f64>,
    /// Realtime pacing: wall-clock speed factor (2 = twice as fast as real time).
    #[arg(long)]
    pub realtime_factor: Option<f64>,
    /// Actuators: internal (the engine runs them) or external (commands are achieved values).
    #[arg(long)]
    pub actuators: Option<String>,
    /// Initial trim: airspeed, m/s.
    #[arg(long)]
    pub airspeed: Option<f64>,
    /// Initial trim: climb rate, m/s.
    #[arg(long)]
    pub climb_rate: Option<f64>,
    /// Initial trim: altitude, m.
    #[arg(long)]
    pub altitude: Option<f64>,
    /// Publish AircraftState every n-th step.
    #[arg(long)]
    pub state_every: Option<u64>,
    /// Publish Loads every n-th step (0: never).
    #[arg(long)]
    pub loads_every: Option<u64>,
    /// Command timeout before the failsafe, s.
    #[arg(long)]
    pub timeout: Option<f64>,
    /// Failsafe when commands stop.
    #[arg(long, value_enum)]
    pub failsafe: Option<Failsafe>,
    /// Realtime: most steps caught up after a stall before steps are skipped.
    #[arg(long)]
    pub max_catch_up: Option<u64>,
    /// Stop after this many steps (0: run until SIGINT/SIGTERM).
    #[arg(long)]
    pub steps: Option<u64>,
    /// Stop after this wall-clock time, s.
    #[arg(long)]
    pub max_wall: Option<f64>,
    /// Depth of the node's receive queues (oldest dropped and counted when full).
    #[arg(long)]
    pub queue_depth: Option<usize>,
    /// The model stepped: the nonlinear engine, or its linear models scheduled on airspeed.
    #[arg(long, value_enum)]
    pub plant: Option<crate::linear::Plant>,
    /// Linear plant: the airspeeds of its trim points, m/s, comma separated (default: the
    /// initial airspeed).
    #[arg(long, value_delimiter = ',', value_name = "M_S,...")]
    pub linear_airspeeds: Vec<f64>,
    /// No physics: echo commands as states (I/O benchmark).
    #[arg(long)]
    pub no_physics: bool,
    /// Without credentials in the environment, run an open bus (anyone who reaches it is
    /// obeyed) instead of drawing the session's credentials (docs/security.md).
    #[arg(long)]
    pub open_bus: bool,
}

impl NodeArgs {
    /// The configuration: the `--config` file (if any) with these flags applied over it.
    pub fn to_config(&self) -> Result<NodeConfig, NodeError> {
        build_config(self)
    }
}

fn build_config(a: &NodeArgs) -> Result<NodeConfig, NodeError> {
    let mut c = match &a.config {
        Some(p) => NodeConfig::from_file(p)?,
        None => NodeConfig::default(),
    };
    if let Some(v) = &a.aircraft {
        c.aircraft = v.clone();
    }
    c.set.extend(a.set.iter().cloned());
    if let Some(v) = &a.session {
        c.session = v.clone();
    }
    if let Some(v) = &a.name {
        c.name = v.clone();
    }
    if let Some(v) = a.transport {
        c.bus.transport = v;
    }
    if !a.listen.is_empty() {
        c.bus.listen = a.listen.clone();
    }
    if !a.connect.is_empty() {
        c.bus.connect = a.connect.clone();
    }
    if let Some(v) = &a.zenoh_config {
        c.bus.zenoh_config = Some(v.clone());
    }
    if let Some(v) = a.pacing {
        c.pacing = v;
    }
    if let Some(v) = &a.actuators {
        c.actuators = match v.parse() {
            Ok(p) => p,
            Err(e) => return Err(NodeError::invalid(format!("--actuators: {e}"))),
        };
    }
    if let Some(v) = a.failsafe {
        c.failsafe = v;
    }
    let flag = |r: &limits::Range, name: &str, v: f64| r.check(name, v).map_err(NodeError::from);
    if let Some(v) = a.dt {
        c.dt_s = flag(&limits::DT_S, "--dt", v)?;
    }
    if let Some(v) = a.realtime_factor {
        c.realtime_factor = flag(&limits::REALTIME_FACTOR, "--realtime-factor", v)?;
    }
    if let Some(v) = a.airspeed {
        c.initial.airspeed_m_s = flag(&limits::AIRSPEED_M_S, "--airspeed", v)?;
    }
    if let Some(v) = a.climb_rate {
        c.initial.climb_rate_m_s = flag(&limits::CLIMB_RATE_M_S, "--climb-rate", v)?;
    }
    if let Some(v) = a.altitude {
        c.initial.altitude_m = flag(&limits::ALTITUDE_M, "--altitude", v)?;
    }
    if let Some(v) = a.state_every {
        c.state_every = v;
    }
    if let Some(v) = a.loads_every {
        c.loads_every = v;
    }
    if let Some(v) = a.timeout {
        c.command_timeout_s = flag(&limits::TIMEOUT_S, "--timeout", v)?;
    }
    if let Some(v) = a.max_catch_up {
        c.max_catch_up = v;
    }
    if let Some(v) = a.steps {
        c.steps = v;
    }
    if let Some(v) = a.max_wall {
        c.max_wall_s = limits::TIMEOUT_S.check_or_zero("--max-wall", v)?;
    }
    if let Some(v) = a.plant {
        c.plant = v;
    }
    if !a.linear_airspeeds.is_empty() {
        c.linear_airspeeds_m_s = a.linear_airspeeds.clone();
    }
    if a.no_physics {
        c.physics = false;
    }
    if a.open_bus {
        c.bus.open = true;
    }
    if let Some(v) = a.queue_depth {
        c.bus.queue_depth = Some(v);
    }
    Ok(c)
}
