//! A node as a process of its own: the stop flag of SIGINT/SIGTERM, the session's claim on
//! this machine and, for a node started by hand, the session's credentials
//! (docs/security.md); then [`run_until`].

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use crate::config::NodeConfig;
use crate::error::NodeError;
use crate::node::run_until;
use crate::summary::Summary;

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
    let session =
        vtol_messages::Session::new(&config.session).map_err(|source| NodeError::Session { name: config.session.clone(), source })?;
    let dir = claim.path().with_extension("credentials");
    // The claim is exclusive: a directory left there is a dead node's of this session. It is
    // made anew, owner only, and made by this node: one that cannot be removed and made again
    // (planted by another user) is refused.
    let _ = std::fs::remove_dir_all(&dir);
    let io = |source| NodeError::CredentialsDir { dir: dir.clone(), source };
    {
        use std::os::unix::fs::DirBuilderExt;
        std::fs::DirBuilder::new().mode(0o700).create(&dir).map_err(io)?;
    }
    let issued = IssuedCredentials(dir.clone());
    let credentials = |source| NodeError::Credentials { session: config.session.clone(), dir: dir.clone(), source: Box::new(source) };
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
