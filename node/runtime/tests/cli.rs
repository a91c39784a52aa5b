//! The binary's configuration paths: a TOML config file with flags over it, and
//! human-readable errors.

mod common;

use std::process::Command;

use common::*;

fn node() -> Command {
    Command::new(env!("CARGO_BIN_EXE_vtol-node"))
}

#[test]
fn errors_are_human_readable() {
    let out = node().args(["--aircraft", "no/such/file.toml", "--transport", "inprocess", "--steps", "1"]).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("cannot read no/such/file.toml"), "{err}");

    let out = node().arg("--aircraft").arg(quadrotor()).args(["--pacing", "sometimes"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("invalid value 'sometimes' for '--pacing") && err.contains("lockstep"), "{err}");

    let out = node().arg("--aircraft").arg(quadrotor()).args(["--set", "mass.mass_kg=-1", "--transport", "inprocess"]).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("mass"), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn toml_config_with_flags_over_it() {
    let dir = std::env::temp_dir().join(session_name("cli-config"));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("node.toml");
    std::fs::write(
        &path,
        format!(
            "aircraft = {:?}\nsession = {:?}\npacing = \"free\"\nsteps = 5000\n[bus]\ntransport = \"inprocess\"\n",
            quadrotor().display().to_string(),
            session_name("cli-config")
        ),
    )
    .unwrap();
    let out = node().arg("--config").arg(&path).args(["--steps", "2000", "--json"]).output().unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let s = String::from_utf8_lossy(&out.stdout);
    assert!(s.contains("\"stop\":\"steps\",\"steps\":2000"), "{s}");
    assert!(s.contains("\"transport\":\"in_process\""), "{s}");
}
