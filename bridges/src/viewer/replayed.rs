//! The live viewer of a replay (`vtol replay --view`): a thread on its own bus connection,
//! with the recording's aircraft, serving what the replay republishes.

use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::Duration;

use vtol_bus::launcher::ViewerOptions;
use vtol_bus::TransportConfig;
use vtol_messages::{Pacing, Session};

use super::{run_with, ViewerReport};
use crate::context::BridgeContext;
use crate::error::BridgeError;
use crate::recorder::reader::Recording;

/// How long the viewer may take to start listening.
const START_TIMEOUT: Duration = Duration::from_secs(10);

/// Starts the viewer of `rec` (read from `file`) on `transport` for `session`; returns once it
/// listens (so that its subscriptions count in the replay's wait for subscribers), with the
/// address it serves. `stop` ends it.
pub fn start(
    rec: &Recording,
    file: &str,
    session: &Session,
    transport: TransportConfig,
    options: ViewerOptions,
    stop: &Arc<AtomicBool>,
) -> Result<(JoinHandle<Result<ViewerReport, BridgeError>>, SocketAddr), BridgeError> {
    options.check().map_err(|(key, why)| BridgeError::ViewerAddress { key, why })?;
    let meta = |k: &str| rec.session_meta(k).map(String::from);
    let text = meta("aircraft_text").ok_or_else(|| BridgeError::File {
        path: file.into(),
        line: 0,
        why: "no aircraft in the recording's metadata".into(),
    })?;
    let set: Vec<String> = meta("aircraft_set").unwrap_or_default().split_whitespace().map(String::from).collect();
    let aircraft = PathBuf::from(meta("aircraft_file").unwrap_or_else(|| "recorded aircraft".into()));
    let loaded = vtol_control::parse_aircraft(&text, &aircraft.display().to_string(), &set, vtol_dynamics::model::ActuatorMode::External)?;
    let ctx = BridgeContext {
        transport,
        session: session.clone(),
        process: "viewer".into(),
        aircraft_path: aircraft,
        aircraft_set: set,
        pacing: meta("pacing").and_then(|p| p.parse().ok()).unwrap_or(Pacing::Realtime),
        dt_s: meta("dt_s").and_then(|d| d.parse().ok()).unwrap_or(1e-3),
        outside: Vec::new(),
    };
    let (tx, rx) = std::sync::mpsc::channel();
    let stop = stop.clone();
    let handle = std::thread::Builder::new()
        .name("viewer".into())
        .spawn(move || {
            run_with(&ctx, &loaded, &options, &stop, &mut |addr| {
                let _ = tx.send(addr);
            })
        })
        .map_err(|source| BridgeError::Spawn { what: "viewer", source })?;
    match rx.recv_timeout(START_TIMEOUT) {
        Ok(addr) => Ok((handle, addr)),
        Err(_) => Err(match handle.join() {
            Ok(Err(e)) => e,
            _ => BridgeError::NotStarted { what: "viewer", within_s: START_TIMEOUT.as_secs() },
        }),
    }
}
