//! What the `vtol` binary's tests share: the binary, the repository's folders, scratch
//! directories that clean up after themselves, running the binary and reading its result,
//! and whether a process still runs. Each test file takes what it needs (`mod common;`).

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output};
use std::time::{Duration, Instant};

use serde_json::Value;

/// The `vtol` binary under test.
pub const VTOL: &str = env!("CARGO_BIN_EXE_vtol");

/// The repository's root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().expect("repository root")
}

/// The example aircraft folder.
pub fn aircraft_dir() -> PathBuf {
    root().join("aircraft")
}

/// The path of an example aircraft, as an argument.
pub fn aircraft(name: &str) -> String {
    aircraft_dir().join(name).display().to_string()
}

/// A scratch folder of this test and process under the system temp dir, empty at the
/// start, removed on drop.
pub struct Scratch(pub PathBuf);

impl Scratch {
    pub fn new(test: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("vtol-cli-{test}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("cannot create {}: {e}", dir.display()));
        Self(dir)
    }

    pub fn path(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }

    pub fn write(&self, name: &str, text: &str) -> PathBuf {
        let p = self.path(name);
        std::fs::write(&p, text).unwrap_or_else(|e| panic!("cannot write {}: {e}", p.display()));
        p
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// The result of one run of the binary.
pub struct Run {
    pub code: i32,
    pub stdout: String,
    pub stderr: String,
}

impl Run {
    pub fn all(&self) -> String {
        format!("{}{}", self.stdout, self.stderr)
    }

    pub fn ok(self) -> Self {
        assert_eq!(self.code, 0, "expected success:\n{}", self.all());
        self
    }

    pub fn failed(self) -> Self {
        assert_ne!(self.code, 0, "expected a failure:\n{}", self.all());
        self
    }

    pub fn json(&self) -> Value {
        serde_json::from_str(&self.stdout).unwrap_or_else(|e| panic!("not JSON ({e}):\n{}", self.stdout))
    }
}

impl From<Output> for Run {
    fn from(out: Output) -> Self {
        Run {
            code: out.status.code().unwrap_or(-1),
            stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
            stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
        }
    }
}

/// Runs the binary in `dir` to its end.
pub fn vtol_in(dir: &Path, args: &[&str]) -> Run {
    Command::new(VTOL).args(args).current_dir(dir).output().expect("run vtol").into()
}

/// Runs the binary in the system temp dir (files it writes by default land there).
pub fn vtol(args: &[&str]) -> Run {
    vtol_in(&std::env::temp_dir(), args)
}

/// Whether process `pid` runs: not a zombie (dead, not yet reaped by its new parent).
pub fn runs(pid: &str) -> bool {
    std::fs::read_to_string(format!("/proc/{pid}/stat"))
        .is_ok_and(|s| s.rsplit(')').next().is_some_and(|rest| !rest.trim_start().starts_with('Z')))
}

/// Whether process `pid` of this session runs: [`runs`], and its command line names the
/// session (a pid reused by another program does not count).
pub fn runs_in_session(pid: u32, session: &str) -> bool {
    runs(&pid.to_string()) && std::fs::read(format!("/proc/{pid}/cmdline")).is_ok_and(|c| String::from_utf8_lossy(&c).contains(session))
}

/// Runs the binary in the working directory of the test, for tests that read the process's
/// own exit status and bytes.
pub fn vtol_output(args: &[&str]) -> Output {
    Command::new(VTOL).args(args).output().expect("run vtol")
}

/// stdout then stderr of a finished process, as text (for assertion messages).
pub fn output_text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

/// Reads a child's pipe to its end on a thread of its own, so that a child writing more
/// than a pipe holds never blocks while the test waits for it.
fn drain(pipe: Option<impl std::io::Read + Send + 'static>) -> std::thread::JoinHandle<String> {
    std::thread::spawn(move || {
        let mut text = Vec::new();
        if let Some(mut p) = pipe {
            let _ = p.read_to_end(&mut text);
        }
        String::from_utf8_lossy(&text).into_owned()
    })
}

/// Waits for `vtol run` at most `limit`, its output read as it comes; past the limit, stops
/// it with SIGTERM (it then stops its processes), and after 8 s more kills it and every
/// process it started (its pid files).
pub fn wait_bounded(mut child: Child, limit: Duration, out: &Path) -> (bool, String, String) {
    let stdout = drain(child.stdout.take());
    let stderr = drain(child.stderr.take());
    let deadline = Instant::now() + limit;
    let mut terminated_at: Option<Instant> = None;
    let status = loop {
        match child.try_wait() {
            Ok(Some(status)) => break Some(status),
            Ok(None) if Instant::now() < deadline => std::thread::sleep(Duration::from_millis(50)),
            Ok(None) if terminated_at.is_none() => {
                let _ = Command::new("kill").args(["-TERM", &child.id().to_string()]).status();
                terminated_at = Some(Instant::now());
            }
            Ok(None) if terminated_at.is_some_and(|t| t.elapsed() < Duration::from_secs(8)) => {
                std::thread::sleep(Duration::from_millis(50))
            }
            _ => {
                let _ = child.kill();
                for pid in std::fs::read_dir(out.join("pids")).into_iter().flatten().flatten() {
                    if let Ok(p) = std::fs::read_to_string(pid.path()) {
                        let _ = Command::new("kill").args(["-KILL", p.trim()]).status();
                    }
                }
                break child.wait().ok();
            }
        }
    };
    // The pipes close when the last process holding them (vtol run, its children) ends.
    let stdout = stdout.join().unwrap_or_default();
    let mut stderr = stderr.join().unwrap_or_default();
    if terminated_at.is_some() {
        stderr.push_str(&format!("\n(test: vtol run exceeded {limit:?} and was stopped)"));
    }
    (status.is_some_and(|s| s.success()), stdout, stderr)
}

/// `vtol run sessions/<session>` in lockstep as the file says, under a session name of its
/// own (and `base_port` when given), bounded by [`wait_bounded`]: its summary, its output
/// directory and a description of the run for failures. It must succeed and complete.
pub fn run_session(session: &str, base_port: Option<u16>, limit: Duration) -> (Value, PathBuf, String) {
    let stem = session.trim_end_matches(".toml");
    run_session_as(session, stem, base_port, &[], limit)
}

/// [`run_session`] under the session name and output directory of `tag` (runs of one file
/// side by side), with more `vtol run` flags (`--pacing realtime`, `--duration-s 40`).
pub fn run_session_as(session: &str, tag: &str, base_port: Option<u16>, args: &[&str], limit: Duration) -> (Value, PathBuf, String) {
    let out = std::env::temp_dir().join(format!("vtol-e2e-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let mut cmd = Command::new(VTOL);
    cmd.arg("run").arg(root().join("sessions").join(session));
    cmd.args(["--session-name", &format!("e2e-{tag}-{}", std::process::id())]);
    if let Some(port) = base_port {
        cmd.args(["--base-port", &port.to_string()]);
    }
    cmd.args(args);
    cmd.arg("--output-dir").arg(&out).arg("--quiet");
    let child = cmd.stdout(std::process::Stdio::piped()).stderr(std::process::Stdio::piped()).spawn().expect("vtol run");
    let (ok, stdout, stderr) = wait_bounded(child, limit, &out);
    let describe = format!("stdout:\n{stdout}\nstderr:\n{stderr}");
    let text = std::fs::read_to_string(out.join("summary.json")).unwrap_or_else(|e| panic!("{session}: no summary.json ({e})\n{describe}"));
    let s: Value = serde_json::from_str(&text).expect("summary");
    assert!(ok, "{session}: {describe}");
    assert_eq!(s["completed"], true, "{session}: {describe}");
    (s, out, describe)
}

/// Asserts that every tracked command of a session's summary `s` passed and that its bands are
/// `names`, in the file's order, each passed; returns the bands for the test's own bounds.
pub fn assert_tracked_within_bands<'a>(s: &'a Value, names: &[&str], describe: &str) -> &'a [Value] {
    for t in s["tracking"].as_array().expect("tracking") {
        assert_eq!(t["pass"], true, "command not tracked: {t}\n{describe}");
    }
    let bands = s["bands"].as_array().expect("bands");
    let found: Vec<&str> = bands.iter().map(|b| b["band"].as_str().unwrap_or("?")).collect();
    assert_eq!(found, names, "{bands:?}");
    for b in bands {
        assert_eq!(b["pass"], true, "band left: {b}\n{describe}");
    }
    bands
}

/// Horizontal distance of a session's last position from its start, m.
pub fn distance_flown_m(s: &Value) -> f64 {
    let p: Vec<f64> = s["last_position_ned"].as_array().expect("last_position_ned").iter().map(|v| v.as_f64().unwrap()).collect();
    p[0].hypot(p[1])
}
