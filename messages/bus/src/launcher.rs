//! How a session's processes stop: SIGINT/SIGTERM set a process-wide flag ([`stop_flag`]),
//! and a process started by a launcher (`vtol run`) stops when the launcher is gone, so that
//! a killed launcher (SIGKILL, a crash) leaves no loop process waiting for ever on a bus that
//! no one drives.
//!
//! The launcher names itself in [`LAUNCHER_PID_ENV`]; [`stop_when_launcher_is_gone`] polls
//! the parent process id (a dead parent's children are re-parented, so it changes) and then
//! raises SIGTERM in its own process: the process's SIGTERM handler sets its stop flag and
//! wakes its bus waits, the same path as a `kill`, which releases the bus resources.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};
use std::time::Duration;

/// The environment variable holding the launcher's process id.
pub const LAUNCHER_PID_ENV: &str = "VTOL_LAUNCHER_PID";

/// How often the parent is checked.
const POLL: Duration = Duration::from_millis(200);

/// The process-wide stop flag, set by SIGINT and SIGTERM; the handler is installed on the
/// first call, with [`stop_when_launcher_is_gone`]. The error says why the handler could not
/// be installed.
pub fn stop_flag(process: &str) -> Result<Arc<AtomicBool>, String> {
    static FLAG: OnceLock<Result<Arc<AtomicBool>, String>> = OnceLock::new();
    FLAG.get_or_init(|| {
        let flag = Arc::new(AtomicBool::new(false));
        let f = flag.clone();
        ctrlc::set_handler(move || f.store(true, Ordering::SeqCst)).map_err(|e| e.to_string())?;
        stop_when_launcher_is_gone(process);
        Ok(flag)
    })
    .clone()
}

/// When this process was started by a launcher ([`LAUNCHER_PID_ENV`] is set), starts a
/// thread that raises SIGTERM once the parent is no longer that launcher. Call it after the
/// SIGTERM handler is installed. Does nothing without the variable (a process started by
/// hand), and says so when its value is not a process id.
pub fn stop_when_launcher_is_gone(process: &str) {
    let Ok(value) = std::env::var(LAUNCHER_PID_ENV) else {
        return;
    };
    let Ok(launcher) = value.trim().parse::<u32>() else {
        eprintln!("{process}: {LAUNCHER_PID_ENV}={value:?} is not a process id: the launcher is not watched");
        return;
    };
    let name = process.to_string();
    let spawned = std::thread::Builder::new().name("launcher-watch".into()).spawn(move || loop {
        let parent = std::os::unix::process::parent_id();
        if parent != launcher {
            eprintln!("{name}: the launcher (pid {launcher}) is gone (parent now {parent}): stopping");
            let _ = nix::sys::signal::raise(nix::sys::signal::Signal::SIGTERM);
            return;
        }
        std::thread::sleep(POLL);
    });
    if let Err(e) = spawned {
        eprintln!("{process}: cannot watch the launcher (pid {launcher}): {e}");
    }
}
