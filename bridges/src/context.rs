//! What every bridge needs to join a session: the transport, the session and process names,
//! the aircraft file, the pacing and the step. Built by the launcher from a session file
//! (`vtol run`) or from command-line flags (`vtol bridge NAME ...`).

use std::path::{Path, PathBuf};

use vtol_bus::{self as bus, Bus, TransportConfig};
use vtol_control::LoadedAircraft;
use vtol_dynamics::model::ActuatorMode;
use vtol_messages::{Pacing, Session};

use crate::error::BridgeError;

/// One bridge's place in a session.
#[derive(Clone, Debug)]
pub struct BridgeContext {
    /// How to reach the other processes.
    pub transport: TransportConfig,
    /// The session (topics under `vtol/<session>/`).
    pub session: Session,
    /// This process's name (its publisher id is the FNV-1a hash of it).
    pub process: String,
    /// The aircraft file the node flies.
    pub aircraft_path: PathBuf,
    /// Parameter overrides `PATH=VALUE` applied to it (as the node's `--set`).
    pub aircraft_set: Vec<String>,
    /// Pacing of the session: lockstep bridges wait for the inputs of each step.
    pub pacing: Pacing,
    /// Fixed step of the node, s.
    pub dt_s: f64,
    /// The session's outside processes (`[processes.NAME] external = true`): the loop says
    /// it waits for them until its first step.
    pub outside: Vec<vtol_bus::launcher::OutsideProcess>,
}

impl BridgeContext {
    /// Connects this process to the session's bus.
    pub fn connect(&self) -> Result<Bus, BridgeError> {
        bus::connect(&self.transport, &self.session, &self.process)
            .map_err(|e| BridgeError::Connect { process: self.process.clone(), source: Box::new(e) })
    }

    /// Reads, parses and builds the aircraft file (actuators external: in a session the
    /// actuators bridge runs their dynamics).
    pub fn load_aircraft(&self) -> Result<LoadedAircraft, BridgeError> {
        load_aircraft(&self.aircraft_path, &self.aircraft_set, ActuatorMode::External)
    }
}

/// Reads an aircraft file (the contract's guarded reader: regular files of bounded size
/// only), then parses and builds it with overrides ([`vtol_control::parse_aircraft`]).
pub fn load_aircraft(path: &Path, set: &[String], mode: ActuatorMode) -> Result<LoadedAircraft, BridgeError> {
    let name = path.display().to_string();
    let text = vtol_messages::files::read_text(path).map_err(|source| BridgeError::Io { path: name.clone(), source })?;
    Ok(vtol_control::parse_aircraft(&text, &name, set, mode)?)
}
