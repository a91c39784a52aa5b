//! The session supervisor: starts processes by program and arguments, pins them to a CPU
//! core, notices when one exits, restarts it if asked, and stops every process it started
//! (SIGTERM, then SIGKILL after a grace period), by its process id. It knows nothing of
//! sessions or bridges: `vtol run` builds the [`ProcessSpec`]s.

use std::fs::File;
use std::path::PathBuf;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

use nix::sched::{sched_setaffinity, CpuSet};
use nix::sys::signal::{kill, Signal};
use nix::unistd::Pid;

/// One process to run.
#[derive(Clone, Debug)]
pub struct ProcessSpec {
    /// Name in reports (unique).
    pub name: String,
    /// The executable.
    pub program: PathBuf,
    /// Its arguments.
    pub args: Vec<String>,
    /// Pin it to this core.
    pub cpu: Option<usize>,
    /// Restart it when it exits on its own.
    pub restart: bool,
    /// Most restarts.
    pub max_restarts: u32,
    /// Where its stdout and stderr go (appended across restarts); `None`: inherited.
    pub log: Option<PathBuf>,
    /// It reads the launcher's terminal: stdin is inherited instead of null (the keyboard
    /// pilot, docs/sessions.md "Piloting from the keyboard or a game controller"). Only one
    /// process of a session may read it. Its exit with success is the end of its part (the
    /// pilot quit): it is not restarted.
    pub terminal: bool,
}

/// Why a process could not be started.
#[derive(Debug, thiserror::Error)]
pub enum SupervisorError {
    /// The program could not be spawned.
    #[error("cannot start {name} ({program}): {source}")]
    Spawn {
        /// Process name.
        name: String,
        /// Program.
        program: String,
        /// Why.
        source: std::io::Error,
    },
    /// Its log file could not be opened.
    #[error("cannot open the log {path} of {name}: {source}")]
    Log {
        /// Process name.
        name: String,
        /// Log file.
        path: String,
        /// Why.
        source: std::io::Error,
    },
    /// The core could not be set.
    #[error("cannot pin {name} (pid {pid}) to core {core}: {source}")]
    Affinity {
        /// Process name.
        name: String,
        /// Its pid.
        pid: u32,
        /// Core.
        core: usize,
        /// Why.
        source: nix::Error,
    },
}

/// Something that happened to a process; shown to a person through its `Display`
/// ("restarted pilot (pid 12, restart 2 of 4)", "pilot (pid 12) exited: exit code 1").
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Event {
    /// Started (or restarted: `restart` > 0) with this pid.
    Started {
        /// Process name.
        name: String,
        /// Its pid.
        pid: u32,
        /// Restart count (0: first start).
        restart: u32,
        /// Most restarts allowed.
        max_restarts: u32,
    },
    /// Exited on its own (not stopped by the supervisor).
    Exited {
        /// Process name.
        name: String,
        /// Its pid.
        pid: u32,
        /// How ("exit code 1", "signal 9").
        status: String,
        /// Whether it succeeded (exit code 0).
        success: bool,
    },
}

impl std::fmt::Display for Event {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Event::Started { name, pid, restart: 0, .. } => write!(f, "started {name} (pid {pid})"),
            Event::Started { name, pid, restart, max_restarts } => {
                write!(f, "restarted {name} (pid {pid}, restart {restart} of {max_restarts})")
            }
            Event::Exited { name, pid, status, success } => {
                write!(f, "{name} (pid {pid}) exited: {status}{}", if *success { "" } else { " — CRASHED" })
            }
        }
    }
}

struct Running {
    spec: ProcessSpec,
    child: Option<Child>,
    restarts: u32,
    last_status: Option<ExitStatus>,
}

/// The processes of one session.
pub struct Supervisor {
    procs: Vec<Running>,
    events: Vec<Event>,
}

/// "exit code N" or "signal N".
pub fn describe(status: &ExitStatus) -> String {
    use std::os::unix::process::ExitStatusExt;
    match (status.code(), status.signal()) {
        (Some(c), _) => format!("exit code {c}"),
        (None, Some(s)) => format!("signal {s}"),
        _ => "unknown status".into(),
    }
}

fn spawn(spec: &ProcessSpec) -> Result<Child, SupervisorError> {
    let mut cmd = Command::new(&spec.program);
    // The child stops by itself if this process dies without stopping it (`launcher`).
    let stdin = if spec.terminal { Stdio::inherit() } else { Stdio::null() };
    cmd.args(&spec.args).stdin(stdin).env(vtol_bus::launcher::LAUNCHER_PID_ENV, std::process::id().to_string());
    if let Some(path) = &spec.log {
        let open = || {
            File::options().create(true).append(true).open(path).map_err(|source| SupervisorError::Log {
                name: spec.name.clone(),
                path: path.display().to_string(),
                source,
            })
        };
        cmd.stdout(open()?).stderr(open()?);
    }
    let child = cmd.spawn().map_err(|source| SupervisorError::Spawn {
        name: spec.name.clone(),
        program: spec.program.display().to_string(),
        source,
    })?;
    if let Some(core) = spec.cpu {
        pin(child.id(), core).map_err(|source| SupervisorError::Affinity { name: spec.name.clone(), pid: child.id(), core, source })?;
    }
    Ok(child)
}

/// Pins process `pid` (all threads created after this; the main thread now) to `core`.
pub fn pin(pid: u32, core: usize) -> Result<(), nix::Error> {
    let mut set = CpuSet::new();
    set.set(core)?;
    sched_setaffinity(Pid::from_raw(pid as i32), &set)
}

/// Number of cores this process may run on.
pub fn available_cores() -> usize {
    std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)
}

impl Supervisor {
    /// Starts every process in order. On an error, the ones already started are stopped.
    pub fn start(specs: Vec<ProcessSpec>) -> Result<Supervisor, SupervisorError> {
        let mut s = Supervisor { procs: Vec::new(), events: Vec::new() };
        s.add(specs)?;
        Ok(s)
    }

    /// Starts more processes (e.g. once a recorder is listening). On an error, every
    /// process is stopped.
    pub fn add(&mut self, specs: Vec<ProcessSpec>) -> Result<(), SupervisorError> {
        for spec in specs {
            match spawn(&spec) {
                Ok(child) => {
                    self.events.push(Event::Started {
                        name: spec.name.clone(),
                        pid: child.id(),
                        restart: 0,
                        max_restarts: spec.max_restarts,
                    });
                    self.procs.push(Running { spec, child: Some(child), restarts: 0, last_status: None });
                }
                Err(e) => {
                    self.stop_all(Duration::from_secs(2));
                    return Err(e);
                }
            }
        }
        Ok(())
    }

    /// The pid of a running process.
    pub fn pid(&self, name: &str) -> Option<u32> {
        self.procs.iter().find(|p| p.spec.name == name).and_then(|p| p.child.as_ref().map(|c| c.id()))
    }

    /// True while process `name` runs.
    pub fn is_running(&self, name: &str) -> bool {
        self.pid(name).is_some()
    }

    /// True if process `name` has exited on its own with success (exit code 0) and is not
    /// running again.
    pub fn succeeded(&self, name: &str) -> bool {
        self.procs.iter().find(|p| p.spec.name == name).is_some_and(|p| p.child.is_none() && p.last_status.is_some_and(|s| s.success()))
    }

    /// Whether process `name` is one of this supervisor's.
    pub fn has(&self, name: &str) -> bool {
        self.procs.iter().any(|p| p.spec.name == name)
    }

    /// How process `name` last ended ("exit code 1", "signal 9"), if it has.
    pub fn last_status(&self, name: &str) -> Option<String> {
        self.procs.iter().find(|p| p.spec.name == name).and_then(|p| p.last_status.as_ref()).map(describe)
    }

    /// Restarts so far of process `name`.
    pub fn restarts(&self, name: &str) -> u32 {
        self.procs.iter().find(|p| p.spec.name == name).map_or(0, |p| p.restarts)
    }

    /// Checks every process without blocking: records exits and restarts those that may be.
    /// Returns what happened since the last call (including the start events).
    pub fn poll(&mut self) -> Vec<Event> {
        self.check();
        std::mem::take(&mut self.events)
    }

    /// [`Supervisor::poll`] that keeps the events for the next `poll` (so that a caller
    /// can ask [`Supervisor::is_running`] without taking them from whoever reports them).
    pub fn check(&mut self) {
        for p in &mut self.procs {
            let Some(child) = p.child.as_mut() else { continue };
            let pid = child.id();
            let status = match child.try_wait() {
                Ok(Some(status)) => status,
                Ok(None) => continue,
                Err(_) => continue,
            };
            p.child = None;
            p.last_status = Some(status);
            self.events.push(Event::Exited { name: p.spec.name.clone(), pid, status: describe(&status), success: status.success() });
            // A terminal process that ended with success was asked to (the pilot's quit key).
            let done = p.spec.terminal && status.success();
            if p.spec.restart && !done && p.restarts < p.spec.max_restarts {
                match spawn(&p.spec) {
                    Ok(c) => {
                        p.restarts += 1;
                        self.events.push(Event::Started {
                            name: p.spec.name.clone(),
                            pid: c.id(),
                            restart: p.restarts,
                            max_restarts: p.spec.max_restarts,
                        });
                        p.child = Some(c);
                    }
                    Err(e) => self.events.push(Event::Exited {
                        name: p.spec.name.clone(),
                        pid,
                        status: format!("restart failed: {e}"),
                        success: false,
                    }),
                }
            }
        }
    }

    /// Stops every running process: SIGTERM, then SIGKILL to those still running after
    /// `grace`. Returns (name, how it ended) of every process that was running.
    pub fn stop_all(&mut self, grace: Duration) -> Vec<(String, String)> {
        self.stop_where(|_| true, grace)
    }

    /// [`Supervisor::stop_all`] for the processes whose name `which` accepts (the others run
    /// on: e.g. a recorder stopped after the processes it records).
    pub fn stop_where(&mut self, which: impl Fn(&str) -> bool, grace: Duration) -> Vec<(String, String)> {
        for p in self.procs.iter().filter(|p| which(&p.spec.name)) {
            if let Some(c) = &p.child {
                // Already gone is fine: try_wait below reaps it.
                let _ = kill(Pid::from_raw(c.id() as i32), Signal::SIGTERM);
            }
        }
        let deadline = Instant::now() + grace;
        let mut ended = Vec::new();
        loop {
            let mut left = 0;
            for p in self.procs.iter_mut().filter(|p| which(&p.spec.name)) {
                let Some(c) = p.child.as_mut() else { continue };
                match c.try_wait() {
                    Ok(Some(status)) => {
                        ended.push((p.spec.name.clone(), describe(&status)));
                        p.last_status = Some(status);
                        p.child = None;
                    }
                    _ => left += 1,
                }
            }
            if left == 0 {
                return ended;
            }
            if Instant::now() >= deadline {
                break;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        for p in self.procs.iter_mut().filter(|p| which(&p.spec.name)) {
            if let Some(mut c) = p.child.take() {
                let _ = c.kill();
                let how = c.wait().map(|s| format!("killed after {grace:?} ({})", describe(&s)));
                ended.push((p.spec.name.clone(), how.unwrap_or_else(|e| format!("kill failed: {e}"))));
            }
        }
        ended
    }
}

impl Drop for Supervisor {
    /// Never leaves a process behind, even when the launcher unwinds.
    fn drop(&mut self) {
        self.stop_all(Duration::from_secs(2));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sh(name: &str, script: &str, restart: bool) -> ProcessSpec {
        ProcessSpec {
            name: name.into(),
            program: "/bin/sh".into(),
            args: vec!["-c".into(), script.into()],
            cpu: Some(0),
            restart,
            max_restarts: 2,
            log: None,
            terminal: false,
        }
    }

    #[test]
    fn restarts_crashed_process_and_stops_the_rest() {
        let mut s = Supervisor::start(vec![sh("crasher", "exit 3", true), sh("sleeper", "sleep 30", false)]).unwrap();
        let deadline = Instant::now() + Duration::from_secs(10);
        let mut exits = 0;
        while s.restarts("crasher") < 2 && Instant::now() < deadline {
            exits += s.poll().iter().filter(|e| matches!(e, Event::Exited { name, .. } if name == "crasher")).count();
            std::thread::sleep(Duration::from_millis(5));
        }
        assert_eq!(s.restarts("crasher"), 2, "restarted up to max_restarts");
        let sleeper = s.pid("sleeper").unwrap();
        let ended = s.stop_all(Duration::from_secs(5));
        assert!(ended.iter().any(|(n, how)| n == "sleeper" && how == "signal 15"), "{ended:?}");
        assert!(exits >= 1);
        // The sleeper is gone: signal 0 probes for existence.
        assert!(kill(Pid::from_raw(sleeper as i32), None).is_err());
    }

    #[test]
    fn events_read_as_sentences() {
        let started = Event::Started { name: "pilot".into(), pid: 12, restart: 2, max_restarts: 4 };
        assert_eq!(started.to_string(), "restarted pilot (pid 12, restart 2 of 4)");
        let exited = Event::Exited { name: "pilot".into(), pid: 12, status: "exit code 1".into(), success: false };
        assert_eq!(exited.to_string(), "pilot (pid 12) exited: exit code 1 — CRASHED");
    }

    #[test]
    fn a_terminal_process_that_quits_is_not_restarted() {
        let spec = ProcessSpec { terminal: true, ..sh("pilot", "exit 0", true) };
        let mut s = Supervisor::start(vec![spec]).unwrap();
        let deadline = Instant::now() + Duration::from_secs(5);
        while s.last_status("pilot").is_none() && Instant::now() < deadline {
            s.check();
            std::thread::sleep(Duration::from_millis(5));
        }
        std::thread::sleep(Duration::from_millis(50));
        s.check();
        assert!(s.succeeded("pilot") && s.restarts("pilot") == 0);
    }

    #[test]
    fn missing_program_is_a_clear_error() {
        let spec = ProcessSpec { program: "/nonexistent/vtol".into(), ..sh("ghost", "", false) };
        let e = Supervisor::start(vec![spec]).err().unwrap().to_string();
        assert!(e.contains("ghost") && e.contains("/nonexistent/vtol"), "{e}");
    }
}
