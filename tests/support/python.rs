//! The Python interpreter for the test suite's external clients, shared by every crate's
//! tests (included with `#[path]`). `tests/run` makes a virtual environment with the pinned
//! packages of tests/python/requirements.txt and names its interpreter in `VTOL_TEST_PYTHON`;
//! without it, `python3` from the PATH is used. A missing package fails the test at once with
//! the exact command that installs it, instead of a Python traceback deep in a client.

use std::path::PathBuf;
use std::process::{Child, Command, Output};
use std::time::{Duration, Instant};

/// The command that sets up every Python client of the suite.
pub const PYTHON_SETUP: &str = "tests/run (or: python3 -m pip install -r tests/python/requirements.txt)";

/// The interpreter: `VTOL_TEST_PYTHON`, else `python3`.
pub fn python_interpreter() -> PathBuf {
    std::env::var_os("VTOL_TEST_PYTHON").map(PathBuf::from).unwrap_or_else(|| PathBuf::from("python3"))
}

/// A `Command` running the interpreter, after checking that it imports every one of
/// `modules` (Python import names, e.g. "zenoh", "mcap_ros2"); panics naming the missing ones
/// and the install command.
pub fn python_with(modules: &[&str]) -> Command {
    let python = python_interpreter();
    let probe =
        "import importlib.util, sys\nmissing = [m for m in sys.argv[1:] if importlib.util.find_spec(m) is None]\nprint(' '.join(missing))"
            .to_string();
    let out = Command::new(&python).arg("-c").arg(&probe).args(modules).output().unwrap_or_else(|e| {
        panic!("cannot run the Python interpreter {} ({e}); install Python 3, then run {PYTHON_SETUP}", python.display())
    });
    let missing = String::from_utf8_lossy(&out.stdout).trim().to_string();
    assert!(
        out.status.success() && missing.is_empty(),
        "{} lacks the Python module(s) `{missing}` this test's client needs; run {PYTHON_SETUP}{}",
        python.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    Command::new(python)
}

/// Waits for a client started with piped output to finish within `timeout`, else kills it and
/// panics naming `what`: a hung client must not hang the suite.
#[allow(dead_code)]
pub fn finish_within(mut child: Child, timeout: Duration, what: &str) -> Output {
    let deadline = Instant::now() + timeout;
    while child.try_wait().expect("the client's status can be read").is_none() {
        if Instant::now() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{what} did not finish within {} s", timeout.as_secs());
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().expect("the client's output can be read")
}
