//! A session name claimed on this machine. Two sessions under one name share their topics
//! (`vtol/<session>/...`) and their iceoryx2 services, and each then takes the other's
//! messages for its own (rejections, spurious restarts, a summary of the wrong run), so the
//! launcher, and a node started by hand, claim the name first: an exclusive `flock` on
//! `<dir>/<name>.lock` ([`CLAIM_DIR`], or [`CLAIM_DIR_ENV`]), which holds who claimed it.
//! The kernel releases the lock when its holder dies, however it dies: a crash never
//! leaves a stale claim, and the file left behind is only read to name a live holder.

use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use std::fs::TryLockError;

/// Where the claims live unless [`CLAIM_DIR_ENV`] says otherwise: machine-wide, so that two
/// users' sessions see each other.
pub const CLAIM_DIR: &str = "/tmp/vtol/sessions";

/// The environment variable naming another claim directory.
pub const CLAIM_DIR_ENV: &str = "VTOL_SESSION_DIR";

/// Who holds a claim, as its file says.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Holder {
    /// Its process id.
    pub pid: Option<u32>,
    /// What it is (`vtol run`, `vtol node`).
    pub program: String,
    /// When it claimed the name, s since the Unix epoch.
    pub started_unix_s: Option<u64>,
    /// Its output directory.
    pub output_dir: String,
}

impl Holder {
    fn parse(text: &str) -> Holder {
        let mut h = Holder::default();
        for line in text.lines() {
            match line.split_once('=') {
                Some(("pid", v)) => h.pid = v.trim().parse().ok(),
                Some(("program", v)) => h.program = v.to_string(),
                Some(("started_unix_s", v)) => h.started_unix_s = v.trim().parse().ok(),
                Some(("output_dir", v)) => h.output_dir = v.to_string(),
                _ => {}
            }
        }
        h
    }

    fn text(&self) -> String {
        format!(
            "pid={}\nprogram={}\nstarted_unix_s={}\noutput_dir={}\n",
            self.pid.map_or(String::new(), |p| p.to_string()),
            self.program,
            self.started_unix_s.map_or(String::new(), |s| s.to_string()),
            self.output_dir
        )
    }
}

impl std::fmt::Display for Holder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let program = if self.program.is_empty() { "a process" } else { &self.program };
        match self.pid {
            Some(p) => write!(f, "{program} (pid {p}")?,
            None => write!(f, "{program} (pid unknown")?,
        }
        if let Some(s) = self.started_unix_s {
            write!(f, ", started {} s ago", now_s().saturating_sub(s))?;
        }
        if !self.output_dir.is_empty() {
            write!(f, ", output {}", self.output_dir)?;
        }
        write!(f, ")")
    }
}

/// Why a name could not be claimed.
#[derive(Debug, thiserror::Error)]
pub enum ClaimError {
    /// Another live process holds it.
    #[error(
        "session `{name}` is already running on this machine: {holder}; claim {path}. Two sessions under one name would take each other's messages; run this one under another name (`vtol run FILE --session-name OTHER`, or `name` in the session file)"
    )]
    InUse {
        /// The session name.
        name: String,
        /// Who holds it.
        holder: Holder,
        /// The claim file.
        path: String,
    },
    /// The claim file or its directory could not be used.
    #[error("cannot claim session `{name}`: {path}: {source}")]
    Io {
        /// The session name.
        name: String,
        /// The file or directory.
        path: String,
        /// Why.
        source: std::io::Error,
    },
}

/// A claimed name, released when dropped (or when this process dies).
#[derive(Debug)]
pub struct Claim {
    /// Held locked (`flock(2)` through std's `File::try_lock`) for the claim's lifetime.
    _lock: File,
    path: PathBuf,
}

impl Claim {
    /// The claim file.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

fn now_s() -> u64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_secs())
}

/// The claim directory: [`CLAIM_DIR_ENV`] or [`CLAIM_DIR`].
pub fn claim_dir() -> PathBuf {
    std::env::var_os(CLAIM_DIR_ENV).map_or_else(|| PathBuf::from(CLAIM_DIR), PathBuf::from)
}

/// The claim file of session `name` (a validated session name: no `/`).
pub fn claim_path(name: &str) -> PathBuf {
    claim_dir().join(format!("{name}.lock"))
}

/// Who holds the claim of `name` now, if anyone.
pub fn holder(name: &str) -> Option<Holder> {
    let path = claim_path(name);
    let file = File::open(&path).ok()?;
    let mut file = file;
    match file.try_lock_shared() {
        Ok(()) => None,
        Err(TryLockError::WouldBlock) => Some(read_holder(&mut file)),
        Err(TryLockError::Error(_)) => None,
    }
}

/// The holder's record; it writes it right after locking, so an empty file is read again
/// a few times.
fn read_holder(file: &mut File) -> Holder {
    let mut h = Holder::default();
    for _ in 0..20 {
        let mut text = String::new();
        if file.seek(SeekFrom::Start(0)).is_ok() && file.read_to_string(&mut text).is_ok() {
            h = Holder::parse(&text);
            if h.pid.is_some() {
                break;
            }
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    h
}

/// Claims session `name` for this process (`program`, writing into `output_dir`), or says
/// who holds it.
pub fn claim(name: &str, program: &str, output_dir: &Path) -> Result<Claim, ClaimError> {
    let dir = claim_dir();
    let io = |path: &Path| {
        let (name, path) = (name.to_string(), path.display().to_string());
        move |source| ClaimError::Io { name, path, source }
    };
    if !dir.is_dir() {
        std::fs::create_dir_all(&dir).map_err(io(&dir))?;
        // Shared by every user of the machine, as /tmp is (sticky: each removes only its own).
        use std::os::unix::fs::PermissionsExt;
        for d in [dir.parent(), Some(dir.as_path())].into_iter().flatten() {
            let _ = std::fs::set_permissions(d, std::fs::Permissions::from_mode(0o1777));
        }
    }
    let path = claim_path(name);
    // Read-write to record the holder; read-only still locks a file another user created.
    let file = OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&path)
        .or_else(|_| File::open(&path))
        .map_err(io(&path))?;
    let mut file = file;
    match file.try_lock() {
        Ok(()) => {
            let mut lock = file;
            use std::os::unix::fs::PermissionsExt;
            let _ = lock.set_permissions(std::fs::Permissions::from_mode(0o666));
            let me = Holder {
                pid: Some(std::process::id()),
                program: program.to_string(),
                started_unix_s: Some(now_s()),
                output_dir: output_dir.display().to_string(),
            };
            // A read-only claim (another user's file) holds the name without a record.
            let _ = lock.set_len(0).and_then(|_| lock.seek(SeekFrom::Start(0))).and_then(|_| lock.write_all(me.text().as_bytes()));
            Ok(Claim { _lock: lock, path })
        }
        Err(TryLockError::WouldBlock) => {
            Err(ClaimError::InUse { name: name.to_string(), holder: read_holder(&mut file), path: path.display().to_string() })
        }
        Err(TryLockError::Error(e)) => Err(ClaimError::Io { name: name.to_string(), path: path.display().to_string(), source: e }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_claimed_name_is_refused_naming_its_holder_and_is_free_again_once_released() {
        let name = format!("launch-claim-unit-{}", std::process::id());
        let out = Path::new("/tmp/launch-claim-out");
        let first = claim(&name, "vtol run", out).expect("first claim");
        let e = claim(&name, "vtol node", Path::new("elsewhere")).expect_err("second claim");
        let text = e.to_string();
        let ClaimError::InUse { holder: who, .. } = &e else { panic!("{e}") };
        assert_eq!(who.pid, Some(std::process::id()), "{text}");
        assert_eq!(who.output_dir, out.display().to_string());
        assert!(text.contains(&format!("session `{name}` is already running")) && text.contains("/tmp/launch-claim-out"), "{text}");
        assert!(text.contains("--session-name"), "says how to run both: {text}");
        assert_eq!(holder(&name).and_then(|h| h.pid), Some(std::process::id()));
        let path = first.path().to_path_buf();
        drop(first);
        // A process another test of this binary starts at this moment holds a copy of every
        // descriptor between its fork and its exec (close-on-exec closes it there), and with it
        // the lock: wait that window out (bounded) instead of failing on it.
        let deadline = std::time::Instant::now() + std::time::Duration::from_secs(2);
        while holder(&name).is_some() && std::time::Instant::now() < deadline {
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
        assert!(holder(&name).is_none());
        let again = claim(&name, "vtol run", out).expect("free again");
        drop(again);
        let _ = std::fs::remove_file(path);
    }

    /// The kernel releases a dead holder's lock: another process holds the claim (`flock(1)`),
    /// then is killed.
    #[test]
    fn the_claim_of_a_killed_process_is_released() {
        let name = format!("launch-claim-killed-{}", std::process::id());
        let path = claim_path(&name);
        let _ = std::fs::create_dir_all(claim_dir());
        // One process (exec keeps the pid and the locked descriptor 9) to kill.
        let script = format!("exec 9>>'{}' && flock -x 9 && exec sleep 30", path.display());
        let mut other = std::process::Command::new("sh").args(["-c", &script]).spawn().expect("sh with flock(1)");
        let deadline = std::time::Instant::now() + Duration::from_secs(10);
        while holder(&name).is_none() && std::time::Instant::now() < deadline {
            std::thread::sleep(Duration::from_millis(10));
        }
        assert!(matches!(claim(&name, "vtol run", Path::new(".")), Err(ClaimError::InUse { .. })));
        other.kill().unwrap();
        other.wait().unwrap();
        let c = claim(&name, "vtol run", Path::new(".")).expect("released by the kernel");
        drop(c);
        let _ = std::fs::remove_file(path);
    }
}
