//! The Python package (`plugins/python`, import name `vtol`): its pytest suite run against
//! the wheel installed in the test environment (tests/run builds it with maturin and
//! installs it there), comparing the package with this `vtol` binary. A missing package
//! fails at once with the command that installs it.

use std::process::Command;

mod common;
#[path = "../../../tests/support/python.rs"]
mod python;
use common::{root, VTOL};

/// What builds and installs the wheel into the interpreter `python`.
fn install_command(python: &str) -> String {
    format!(
        "tests/run (or: {python} -m pip install -r tests/python/requirements.txt && rm -f target/wheels/vtol-*.whl && \
         {python} -m maturin build --release --locked -m plugins/python/Cargo.toml -o target/wheels -i {python} --target-dir target/wheel-build && \
         {python} -m pip install --force-reinstall --no-deps target/wheels/vtol-*.whl)"
    )
}

#[test]
fn python_package_pytest_suite() {
    let interpreter = python::python_interpreter().display().to_string();
    // The test tools first (the general message), then the package itself (its own).
    let _ = python::python_with(&["pytest", "numpy", "gymnasium"]);
    let probe = Command::new(&interpreter).args(["-c", "import vtol, vtol.gym"]).output().expect("run the Python interpreter");
    assert!(
        probe.status.success(),
        "{interpreter} cannot import the vtol package ({}); build and install it with: {}",
        String::from_utf8_lossy(&probe.stderr).trim(),
        install_command(&interpreter)
    );
    let out = Command::new(&interpreter)
        .args(["-m", "pytest", "-q", "-p", "no:cacheprovider", "plugins/python/tests"])
        .current_dir(root())
        .env("VTOL_BIN", VTOL)
        .output()
        .expect("run pytest");
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    println!("{text}");
    assert!(out.status.success(), "the Python package's tests failed:\n{text}");
}
