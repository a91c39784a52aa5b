//! Node configuration: a TOML file and/or command-line flags (flags win). Everything has a
//! default except the aircraft file.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use vtol_dynamics::limits::{self, OutOfRange};

use vtol_bus::{TransportConfig, TransportKind};

use crate::error::{ConfigError, NodeError};
use crate::gate::Failsafe;
use crate::linear::{check_grid, Plant, PlantOptions};
use crate::pacing::Pacing;

/// Where actuator dynamics run (DESIGN.md: engine or actuators bridge, never both).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Actuators {
    /// The engine integrates the actuator models; commands are actuator inputs.
    #[default]
    Internal,
    /// Commands are achieved values (an actuators bridge runs the dynamics).
    External,
}

impl std::str::FromStr for Actuators {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "internal" => Ok(Actuators::Internal),
            "external" => Ok(Actuators::External),
            other => Err(format!("unknown actuators `{other}` (internal or external)")),
        }
    }
}

/// The initial flight condition to trim at (degrees only at this edge, and named so).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct InitialCondition {
    pub airspeed_m_s: f64,
    pub climb_rate_m_s: f64,
    pub altitude_m: f64,
    pub turn_rate_deg_s: f64,
    pub sideslip_deg: f64,
    /// Start at rest on the ground (needs `environment.ground_height_m` and gear in the
    /// aircraft file) instead of trimming.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub on_ground: bool,
}

impl Default for InitialCondition {
    fn default() -> Self {
        Self { airspeed_m_s: 0.0, climb_rate_m_s: 0.0, altitude_m: 0.0, turn_rate_deg_s: 0.0, sideslip_deg: 0.0, on_ground: false }
    }
}

/// A given initial state instead of a trim (SI except the named degree fields).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GivenState {
    #[serde(default)]
    pub position_ned_m: [f64; 3],
    #[serde(default)]
    pub velocity_body_m_s: [f64; 3],
    /// Roll, pitch, yaw.
    #[serde(default)]
    pub euler_deg: [f64; 3],
    #[serde(default)]
    pub rates_body_rad_s: [f64; 3],
    /// Effector values, SI, in the file's effector order.
    pub effectors_si: Vec<f64>,
}

/// Which bus and how to reach it.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct BusConfig {
    /// `iceoryx2`, `zenoh` or `in_process`.
    pub transport: TransportKind,
    /// zenoh: endpoints to listen on (default `tcp/127.0.0.1:7447`).
    pub listen: Vec<String>,
    /// zenoh: endpoints to connect to.
    pub connect: Vec<String>,
    /// zenoh: a JSON5 config file for anything else.
    pub zenoh_config: Option<PathBuf>,
    /// Depth of the node's receive queues (commands, controls): when full the oldest message
    /// is dropped and counted in `Health.dropped`. Default: 1024 on zenoh and in-process (a
    /// burst of bad input between two drains cannot push a valid command out); the bus
    /// default on iceoryx2, where every process of a service must agree on it.
    pub queue_depth: Option<usize>,
    /// Run without authentication when no credentials are given (docs/security.md): anyone
    /// who reaches the bus is obeyed. Off by default: a node started by hand then draws the
    /// session's credentials itself ([`crate::run`]).
    pub open: bool,
}

impl BusConfig {
    /// The bus's transport configuration (one mapping for every process:
    /// [`TransportConfig::new`]).
    pub fn transport_config(&self) -> TransportConfig {
        TransportConfig::new(self.transport, &self.listen, &self.connect, self.zenoh_config.clone(), self.queue_depth)
    }
}

impl Default for BusConfig {
    fn default() -> Self {
        Self {
            transport: TransportKind::Iceoryx2,
            listen: Vec::new(),
            connect: Vec::new(),
            zenoh_config: None,
            queue_depth: None,
            open: false,
        }
    }
}

/// What surrounds the aircraft (the engine's `Environment`): gravity and the ground.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct EnvironmentConfig {
    /// Gravitational acceleration, m/s² (default standard gravity, 9.80665).
    pub gravity_m_s2: f64,
    /// Height of a ground plane (altitude, m): the gear rests on it and the rotors feel
    /// its ground effect. None (the default): free air.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ground_height_m: Option<f64>,
}

impl Default for EnvironmentConfig {
    fn default() -> Self {
        Self { gravity_m_s2: vtol_dynamics::atmosphere::G0, ground_height_m: None }
    }
}

impl EnvironmentConfig {
    fn is_default(&self) -> bool {
        *self == Self::default()
    }

    /// The engine's environment: still air, this gravity and ground.
    pub fn environment(&self) -> vtol_dynamics::dynamics::Environment {
        vtol_dynamics::dynamics::Environment {
            gravity: self.gravity_m_s2,
            ground: self.ground_height_m.map(vtol_dynamics::ground::GroundPlane::at),
            ..Default::default()
        }
    }
}

/// The whole configuration of one node run.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct NodeConfig {
    pub aircraft: PathBuf,
    /// Parameter overrides `PATH=VALUE` applied to the aircraft file.
    pub set: Vec<String>,
    /// Session name: topics live under `vtol/<session>/`.
    pub session: String,
    /// Publisher name (its id is the FNV-1a hash of the name).
    pub name: String,
    pub dt_s: f64,
    pub pacing: Pacing,
    pub actuators: Actuators,
    pub initial: InitialCondition,
    /// Gravity and ground.
    #[serde(skip_serializing_if = "EnvironmentConfig::is_default")]
    pub environment: EnvironmentConfig,
    /// Start from this state instead of trimming.
    pub initial_state: Option<GivenState>,
    /// Publish AircraftState every n-th step.
    pub state_every: u64,
    /// Publish Loads every n-th step (0: never).
    pub loads_every: u64,
    /// Health rate, Hz (wall clock).
    pub health_hz: f64,
    /// Valid commands older than this start the failsafe, s.
    pub command_timeout_s: f64,
    pub failsafe: Failsafe,
    /// Realtime: most steps caught up after a stall before steps are skipped.
    pub max_catch_up: u64,
    /// Realtime: wall-clock speed factor (2 = twice as fast as real time).
    pub realtime_factor: f64,
    /// Lockstep: before the first valid command, re-send the TrimPoint and the current
    /// state this often (late subscribers, lossy starts), s.
    pub announce_s: f64,
    /// Stop after this many steps (0: run until a signal).
    pub steps: u64,
    /// Stop after this wall-clock time, s (0: no limit).
    pub max_wall_s: f64,
    /// False: no physics, the state is echoed (the I/O benchmark).
    pub physics: bool,
    /// The model stepped: `nonlinear` (the engine) or `linear` ([`crate::linear`]).
    #[serde(skip_serializing_if = "Plant::is_nonlinear")]
    pub plant: Plant,
    /// The linear plant's airspeed grid, m/s, strictly increasing (empty: the initial
    /// airspeed alone); trimmed in level flight at the initial altitude.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub linear_airspeeds_m_s: Vec<f64>,
    pub bus: BusConfig,
    /// Where the node writes its [`vtol_bus::launcher::ProcessResult`] at its end (a
    /// session's launcher reads it).
    pub result: Option<PathBuf>,
    /// The session's outside processes (`[processes.NAME] external = true`): a lockstep
    /// node waiting for its first command names them.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub outside: Vec<vtol_bus::launcher::OutsideProcess>,
}

impl Default for NodeConfig {
    fn default() -> Self {
        Self {
            aircraft: PathBuf::new(),
            set: Vec::new(),
            session: "default".into(),
            name: "node".into(),
            dt_s: 1e-3,
            pacing: Pacing::Realtime,
            actuators: Actuators::Internal,
            initial: InitialCondition::default(),
            environment: EnvironmentConfig::default(),
            initial_state: None,
            state_every: 1,
            loads_every: 10,
            health_hz: 10.0,
            command_timeout_s: 0.5,
            failsafe: Failsafe::Trim,
            max_catch_up: 50,
            realtime_factor: 1.0,
            announce_s: 0.1,
            steps: 0,
            max_wall_s: 0.0,
            physics: true,
            plant: Plant::Nonlinear,
            linear_airspeeds_m_s: Vec::new(),
            bus: BusConfig::default(),
            result: None,
            outside: Vec::new(),
        }
    }
}

impl NodeConfig {
    /// The plant the node steps, with its grid.
    pub fn plant_options(&self) -> PlantOptions {
        PlantOptions { plant: self.plant, airspeeds_m_s: self.linear_airspeeds_m_s.clone() }
    }

    /// Reads a TOML configuration file; relative aircraft paths are taken relative to it.
    pub fn from_file(path: &std::path::Path) -> Result<Self, NodeError> {
        let text = vtol_messages::files::read_text(path).map_err(|source| NodeError::Io { path: path.display().to_string(), source })?;
        let mut c: NodeConfig = vtol_dynamics::toml_located::from_str(&text).map_err(|problem| {
            let at = problem.line(&text).map(|l| format!(":{l}")).unwrap_or_default();
            NodeError::ConfigFile { place: format!("{}{at}", path.display()), problem }
        })?;
        if c.aircraft.is_relative() && !c.aircraft.as_os_str().is_empty() {
            if let Some(dir) = path.parent() {
                c.aircraft = dir.join(&c.aircraft);
            }
        }
        // A bad value is reported with the file it came from.
        c.validate_values().map_err(|source| NodeError::Config { file: Some(path.to_path_buf()), source })?;
        Ok(c)
    }

    /// Writes the configuration as a TOML file that [`NodeConfig::from_file`] reads back
    /// (a launcher's plan for its node); paths are written as they are, so give them absolute.
    pub fn write_file(&self, path: &std::path::Path) -> Result<(), NodeError> {
        let text = toml::to_string(self).map_err(|source| NodeError::ConfigText { path: path.to_path_buf(), source })?;
        std::fs::write(path, text).map_err(|source| NodeError::Write { path: path.display().to_string(), source })
    }

    /// Checks values that serde cannot.
    pub fn validate(&self) -> Result<(), NodeError> {
        if self.aircraft.as_os_str().is_empty() {
            return Err(NodeError::invalid("no aircraft file given"));
        }
        self.validate_values().map_err(|source| NodeError::Config { file: None, source })
    }

    /// [`NodeConfig::validate`] but for the aircraft file, which flags may still give.
    fn validate_values(&self) -> Result<(), ConfigError> {
        let bad = |s: String| Err(ConfigError::Invalid(s));
        let range = |r: Result<f64, OutOfRange>| r.map(drop).map_err(ConfigError::Range);
        range(limits::DT_S.check("dt_s", self.dt_s))?;
        if self.state_every == 0 {
            return bad("state_every must be at least 1".into());
        }
        range(limits::HEALTH_HZ.check("health_hz", self.health_hz))?;
        range(limits::TIMEOUT_S.check("command_timeout_s", self.command_timeout_s))?;
        range(limits::REALTIME_FACTOR.check("realtime_factor", self.realtime_factor))?;
        range(limits::TIMEOUT_S.check("announce_s", self.announce_s))?;
        range(limits::TIMEOUT_S.check_or_zero("max_wall_s", self.max_wall_s))?;
        let i = &self.initial;
        range(limits::AIRSPEED_M_S.check("initial.airspeed_m_s", i.airspeed_m_s))?;
        range(limits::CLIMB_RATE_M_S.check("initial.climb_rate_m_s", i.climb_rate_m_s))?;
        range(limits::ALTITUDE_M.check("initial.altitude_m", i.altitude_m))?;
        range(limits::TURN_RATE_DEG_S.check("initial.turn_rate_deg_s", i.turn_rate_deg_s))?;
        range(limits::ANGLE_DEG.check("initial.sideslip_deg", i.sideslip_deg))?;
        let g = self.environment.gravity_m_s2;
        if !(g.is_finite() && (0.0..=100.0).contains(&g)) {
            return bad(format!("environment.gravity_m_s2 must be within [0, 100], got {g}"));
        }
        if let Some(h) = self.environment.ground_height_m {
            range(limits::ALTITUDE_M.check("environment.ground_height_m", h))?;
        }
        if i.on_ground && self.environment.ground_height_m.is_none() {
            return bad("initial.on_ground needs environment.ground_height_m".into());
        }
        if let Some(g) = &self.initial_state {
            let fields = [
                ("position_ned_m", &g.position_ned_m),
                ("velocity_body_m_s", &g.velocity_body_m_s),
                ("euler_deg", &g.euler_deg),
                ("rates_body_rad_s", &g.rates_body_rad_s),
            ];
            for (key, v) in fields {
                if v.iter().any(|x| !x.is_finite()) {
                    return bad(format!("initial_state.{key} {v:?} must be finite"));
                }
            }
            if g.effectors_si.iter().any(|x| !x.is_finite()) {
                return bad("initial_state.effectors_si must be finite".into());
            }
        }
        if self.plant == Plant::Linear {
            check_grid(&self.linear_airspeeds_m_s).map_err(|e| ConfigError::Invalid(e.to_string()))?;
            if i.on_ground || self.environment.ground_height_m.is_some() {
                return bad("plant = \"linear\" takes no ground (initial.on_ground, environment.ground_height_m): gear contact is not a linear model".into());
            }
        }
        if let Some(d) = self.bus.queue_depth {
            if !(1..=limits::MAX_QUEUE_DEPTH).contains(&d) {
                return bad(format!("bus.queue_depth = {d} is outside [1, {}]", limits::MAX_QUEUE_DEPTH));
            }
        }
        if self.session.is_empty() || self.session.contains('/') {
            return bad(format!(
                "session name `{}` must be non-empty and without `/`",
                limits::truncate_quoted(&self.session, limits::MAX_QUOTED_CHARS)
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn environment_and_a_start_on_the_ground() {
        let c: NodeConfig = toml::from_str(
            r#"
            aircraft = "tilt_wing.toml"
            [initial]
            on_ground = true
            [environment]
            gravity_m_s2 = 3.71
            ground_height_m = 12.0
            "#,
        )
        .unwrap();
        c.validate().unwrap();
        let env = c.environment.environment();
        assert_eq!(env.gravity, 3.71);
        assert_eq!(env.ground.map(|g| g.height_m), Some(12.0));
        assert!(matches!(crate::node::initial_of(&c), crate::engine::Initial::OnGround));
        // Defaults: standard gravity, free air, and nothing written for them.
        let d = NodeConfig { aircraft: "a.toml".into(), ..NodeConfig::default() };
        assert_eq!(d.environment.environment(), vtol_dynamics::dynamics::Environment::default());
        let text = toml::to_string(&d).unwrap();
        assert!(!text.contains("environment") && !text.contains("on_ground"), "{text}");
        let no_ground = NodeConfig { environment: EnvironmentConfig::default(), ..c };
        assert!(no_ground.validate().unwrap_err().to_string().contains("on_ground"));
    }

    #[test]
    fn the_linear_plant_from_a_file_or_flags() {
        let c: NodeConfig = toml::from_str("aircraft = \"a.toml\"\nplant = \"linear\"\nlinear_airspeeds_m_s = [0.0, 5.0, 10.0]\n").unwrap();
        c.validate().unwrap();
        assert_eq!(c.plant_options(), PlantOptions { plant: Plant::Linear, airspeeds_m_s: vec![0.0, 5.0, 10.0] });
        let e = NodeConfig { linear_airspeeds_m_s: vec![5.0, 5.0], ..c.clone() }.validate().unwrap_err().to_string();
        assert!(e.contains("strictly increasing"), "{e}");
        let ground = EnvironmentConfig { ground_height_m: Some(0.0), ..Default::default() };
        let e = NodeConfig { environment: ground, ..c.clone() }.validate().unwrap_err().to_string();
        assert!(e.contains("gear contact"), "{e}");
        // The default plant is not written (a launcher's plan file stays as it was).
        let d = NodeConfig { aircraft: "a.toml".into(), ..NodeConfig::default() };
        assert!(!toml::to_string(&d).unwrap().contains("plant"));
        let flags = crate::cli::NodeArgs {
            aircraft: Some("a.toml".into()),
            plant: Some(Plant::Linear),
            linear_airspeeds: vec![0.0, 20.0],
            ..Default::default()
        };
        assert_eq!(flags.to_config().unwrap().plant_options().airspeeds_m_s, [0.0, 20.0]);
    }

    #[test]
    fn toml_with_defaults() {
        let c: NodeConfig = toml::from_str(
            r#"
            aircraft = "quadrotor.toml"
            pacing = "lockstep"
            failsafe = "idle"
            [initial]
            airspeed_m_s = 5.0
            [bus]
            transport = "zenoh"
            listen = ["tcp/127.0.0.1:7500"]
            "#,
        )
        .unwrap();
        assert_eq!(c.pacing, Pacing::Lockstep);
        assert_eq!(c.failsafe, Failsafe::Idle);
        assert_eq!(c.initial.airspeed_m_s, 5.0);
        assert_eq!(c.dt_s, 1e-3);
        assert_eq!(c.bus.listen, vec!["tcp/127.0.0.1:7500"]);
        c.validate().unwrap();
        assert!(toml::from_str::<NodeConfig>("bogus = 1").is_err());
        assert!(NodeConfig { state_every: 0, ..c.clone() }.validate().is_err());
    }

    #[test]
    fn values_that_reach_a_duration_are_range_checked_by_key() {
        let c = NodeConfig { aircraft: "a.toml".into(), ..Default::default() };
        c.validate().unwrap();
        let cases = [
            (NodeConfig { command_timeout_s: 1e300, ..c.clone() }, "command_timeout_s = 1e300 is outside [1e-6, 86400] s"),
            (NodeConfig { realtime_factor: 1e-300, ..c.clone() }, "realtime_factor = 1e-300 is outside [0.001, 1000]"),
            (NodeConfig { max_wall_s: 1e300, ..c.clone() }, "max_wall_s = 1e300 is outside"),
            (NodeConfig { health_hz: 1e-300, ..c.clone() }, "health_hz = 1e-300 is outside"),
            (NodeConfig { announce_s: f64::NAN, ..c.clone() }, "announce_s = NaN is outside"),
            (NodeConfig { dt_s: 1e-12, ..c.clone() }, "dt_s = 1e-12 is outside [1e-6, 0.1] s"),
            (
                NodeConfig { initial: InitialCondition { altitude_m: -1e9, ..Default::default() }, ..c.clone() },
                "initial.altitude_m = -1e9 is outside",
            ),
            (
                NodeConfig { bus: BusConfig { queue_depth: Some(usize::MAX), ..Default::default() }, ..c.clone() },
                "bus.queue_depth = 18446744073709551615 is outside [1, 65536]",
            ),
        ];
        for (bad, want) in cases {
            let e = bad.validate().unwrap_err().to_string();
            assert!(e.contains(want), "{e}");
        }
        assert!(NodeConfig { max_wall_s: 0.0, ..c.clone() }.validate().is_ok());
    }

    #[test]
    fn a_bad_value_in_a_config_file_is_reported_with_the_file() {
        let dir = std::env::temp_dir().join(format!("vtol-config-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("node.toml");
        // No aircraft in the file: flags may give it, so that is not an error of the file.
        std::fs::write(&path, "dt_s = 1.0\n").unwrap();
        let e = NodeConfig::from_file(&path).unwrap_err().to_string();
        assert!(e.contains(&format!("{}: dt_s = 1 is outside", path.display())), "{e}");
        std::fs::write(&path, "dt_s = 0.002\n").unwrap();
        assert_eq!(NodeConfig::from_file(&path).unwrap().dt_s, 0.002);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
