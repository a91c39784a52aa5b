//! `vtol-node`: the fixed-step flight-dynamics node (DESIGN.md "Pacing" and "Data flow").
//!
//! The node loads an aircraft file, trims at the requested condition (or starts from a
//! given state), publishes the `TrimPoint`, then steps at a fixed dt under `realtime`,
//! `lockstep` or `free` pacing, applying the effector commands it receives and publishing
//! `AircraftState`, `Loads` and `Health`. The decisions are pure and unit-tested apart from
//! the I/O: [`pacing`] (deadlines, catch-up and skips), [`gate`] (validation, command
//! holding, failsafe), [`control`] (SimControl scheduling and actions), [`engine`]
//! (physics); [`node`] is the loop around them and the only module that touches the bus;
//! [`resim`] runs the same parts over a recorded session instead of the bus.
//!
//! # The protocol, as a client sees it
//! - At start the node publishes `TrimPoint` (step 0) and the `AircraftState` of step 0,
//!   and re-publishes the same `TrimPoint` bytes every `announce_s` (0.1 s) until a valid
//!   command arrives, then every second: the bus keeps no history for late joiners.
//! - `EffectorCommand.header.step = k` means "apply these values from state k to k+1".
//!   **Lockstep**: the node integrates step k only once a valid command for step k has
//!   arrived, then publishes the state of k+1. While it waits it re-publishes the state of
//!   step k (same bytes, same sequence number) every `announce_s`, so a lost command or a
//!   late subscriber costs a re-send, not a deadlock. A command for a later step than the
//!   awaited one is rejected (`UnexpectedStep`); one for an earlier step is valid (it resets
//!   the timeout and ends a failsafe) but not held, so a re-sent duplicate cannot replace
//!   the command of the step being computed. Before the first valid command the node waits
//!   indefinitely (no failsafe: nobody is connected yet).
//! - **Realtime** and **free**: every step takes the newest valid command received.
//! - **Timeout**: valid commands older than `command_timeout_s` (wall clock, in lockstep
//!   too) engage the failsafe (`hold`, `idle` or `trim`): `Health.state = Failsafe` and
//!   `Health.failsafe` say which; in lockstep the node then steps on at realtime pace. The
//!   next valid command (e.g. a restarted publisher: new epoch, sequence from 0) ends it.
//! - **SimControl** requests are queued by `apply_at_step` (`u64::MAX`: the next step
//!   boundary; a past step: the next boundary too) and applied at that boundary before the
//!   step is integrated; each is acknowledged on `control/ack` with `effective_step` (or
//!   refused with `ack_result = 1 + RejectReason`). Controls are drained before every
//!   step, so a request published before the command of its step is applied
//!   deterministically. Failure injection is applied by the node only with internal
//!   actuators (DESIGN.md: by whoever runs the actuators); it then publishes
//!   `EffectorStatus`.
//! - Rejections of every input are counted in `Health.rejected` by `RejectReason`.

// Bus messages are large fixed-size structs (arrays of 64): filling a default one field by
// field is clearer than struct-update syntax with every array spelled out.
#![allow(clippy::field_reassign_with_default)]

pub mod cli;
pub mod config;
pub mod control;
pub mod engine;
pub mod gate;
pub mod node;
pub mod pacing;
pub mod resim;
pub mod summary;
pub mod supervisor;

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

pub use config::NodeConfig;
pub use node::run_until;
pub use summary::{StopReason, Summary};

/// Why the node could not start or had to stop.
#[derive(Debug, thiserror::Error)]
pub enum NodeError {
    #[error("aircraft file {path}: {why}")]
    Aircraft { path: String, why: String },
    #[error("cannot read {path}: {source}")]
    Io { path: String, source: std::io::Error },
    #[error("configuration: {0}")]
    Config(String),
    #[error("trim at the initial condition failed: {0}")]
    Trim(String),
    #[error("the state diverged at step {step} (state index {index} became non-finite)")]
    Diverged { step: u64, index: usize },
    #[error("transport: {0}")]
    Transport(String),
    #[error("cannot install the SIGINT/SIGTERM handler: {0}")]
    Signal(String),
    #[error("{0}")]
    Claim(#[from] vtol_bus::claim::ClaimError),
}

/// The process-wide stop flag set by SIGINT/SIGTERM, or by the launcher's death
/// ([`vtol_bus::launcher::stop_flag`]).
fn signal_flag() -> Result<Arc<AtomicBool>, NodeError> {
    vtol_bus::launcher::stop_flag("node").map_err(NodeError::Signal)
}

/// Runs a node until SIGINT/SIGTERM, its step or wall-time limit, or an error; the bus
/// resources (iceoryx2 shared memory, zenoh sockets) are released on return. Installs a
/// process-wide SIGINT/SIGTERM handler (once); a program with its own handler calls
/// [`run_until`] with its own flag instead.
/// With `config.result`, writes the node's result there at the end (its error too).
pub fn run(config: NodeConfig) -> Result<Summary, NodeError> {
    let result = config.result.clone();
    let name = config.name.clone();
    let run = || {
        let flag = signal_flag()?;
        let claim = claim_session(&config.session)?;
        let _credentials = match &claim {
            Some(claim) => secure_standalone(&config, claim)?,
            None => None,
        };
        run_until(config, &flag)
    };
    let outcome = run();
    if let Some(path) = result {
        let r = match &outcome {
            Ok(s) => s.result(&name),
            Err(e) => vtol_bus::launcher::ProcessResult { process: name, report: e.to_string(), ..Default::default() },
        };
        if let Err(e) = r.write(&path) {
            eprintln!("vtol-node: cannot write its result: {e}");
        }
    }
    outcome
}

/// The processes a hand-started node draws credentials for: those of a session
/// (DESIGN.md, Data flow), so that bridges started by hand beside it can join.
const STANDALONE_PROCESSES: [&str; 7] = ["node", "pilot", "fcs", "allocation", "actuators", "recorder", "monitor"];

/// The credentials a hand-started node drew; removed when it stops.
struct IssuedCredentials(std::path::PathBuf);

impl Drop for IssuedCredentials {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// A node started by hand (it holds the session's claim itself) with no credentials in its
/// environment does not run an open bus over iceoryx2 or zenoh: it draws the session's
/// credentials (docs/security.md) into `<claim dir>/<session>.credentials/`, next to its
/// claim, and tells where; `--open-bus` (`[bus] open = true`) opts out. In-process buses
/// are reachable from this process only and stay open.
fn secure_standalone(config: &NodeConfig, claim: &vtol_bus::claim::Claim) -> Result<Option<IssuedCredentials>, NodeError> {
    use vtol_bus::auth;
    let in_env = std::env::var_os(auth::CREDENTIALS_ENV).is_some() || std::env::var_os(auth::CREDENTIALS_DIR_ENV).is_some();
    if in_env || config.bus.transport == vtol_bus::TransportKind::InProcess {
        return Ok(None);
    }
    if config.bus.open {
        eprintln!("vtol-node: open bus (--open-bus): anyone who reaches session {} is obeyed", config.session);
        return Ok(None);
    }
    let session = vtol_messages::Session::new(&config.session).map_err(|e| NodeError::Config(e.to_string()))?;
    let dir = claim.path().with_extension("credentials");
    // The claim is exclusive: a directory left there is a dead node's of this session. It is
    // made anew, owner only, and made by this node: one that cannot be removed and made again
    // (planted by another user) is refused.
    let _ = std::fs::remove_dir_all(&dir);
    let io = |source| NodeError::Io { path: dir.display().to_string(), source };
    {
        use std::os::unix::fs::DirBuilderExt;
        std::fs::DirBuilder::new().mode(0o700).create(&dir).map_err(io)?;
    }
    let issued = IssuedCredentials(dir.clone());
    let credentials = |e: auth::CredentialsError| NodeError::Config(format!("credentials: {e}"));
    let operator = auth::issue_session_credentials(&session, &dir, &STANDALONE_PROCESSES).map_err(credentials)?;
    eprintln!(
        "vtol-node: bus authenticated (docs/security.md); the session's credentials are in {}: start its bridges with \
         VTOL_CREDENTIALS_DIR={} and give tools VTOL_CREDENTIALS={}, or restart with --open-bus",
        dir.display(),
        dir.display(),
        operator.display()
    );
    Ok(Some(issued))
}

/// Claims the session name on this machine ([`vtol_bus::claim`]), unless this node's
/// own launcher holds it (`vtol run` claims the name for all the processes it starts).
fn claim_session(name: &str) -> Result<Option<vtol_bus::claim::Claim>, NodeError> {
    let launcher = std::env::var(vtol_bus::launcher::LAUNCHER_PID_ENV).ok().and_then(|v| v.trim().parse::<u32>().ok());
    if launcher.is_some() && vtol_bus::claim::holder(name).and_then(|h| h.pid) == launcher {
        return Ok(None);
    }
    let here = std::env::current_dir().unwrap_or_default();
    Ok(Some(vtol_bus::claim::claim(name, "vtol node", &here)?))
}
