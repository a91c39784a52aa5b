//! The crate layout of DESIGN.md ("Layout"): dependencies between our crates go one way only,
//! as `cargo metadata` reports them. The table the README draws is this one.

use std::collections::{BTreeMap, BTreeSet};
use std::process::Command;

/// Our crates and which of ours each may depend on (normal and dev dependencies alike: a
/// test that links a crate drags its build in too). `vtol-bridges` still reads the engine's
/// types directly (the aircraft model the cores are built from, the session file's limits,
/// the recorder's description check), hence its engine dependency beside `vtol-control`.
const ALLOWED: &[(&str, &[&str])] = &[
    ("vtol-dynamics", &[]),
    ("vtol-control", &["vtol-dynamics"]),
    ("vtol-messages", &[]),
    ("vtol-bus", &["vtol-messages"]),
    ("vtol-node", &["vtol-dynamics", "vtol-control", "vtol-messages", "vtol-bus"]),
    ("vtol-bridges", &["vtol-control", "vtol-dynamics", "vtol-messages", "vtol-bus"]),
    ("vtol-cli", &["vtol-dynamics", "vtol-control", "vtol-messages", "vtol-bus", "vtol-node", "vtol-bridges"]),
];

#[test]
fn dependencies_between_our_crates_follow_the_design() {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args(["metadata", "--no-deps", "--format-version", "1", "--offline"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("cargo metadata runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let meta: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let ours: BTreeSet<String> = meta["packages"].as_array().unwrap().iter().map(|p| p["name"].as_str().unwrap().to_string()).collect();
    let allowed: BTreeMap<&str, &[&str]> = ALLOWED.iter().copied().collect();
    assert_eq!(ours, allowed.keys().map(|s| s.to_string()).collect(), "a crate was added or renamed: update ALLOWED and the README");
    for p in meta["packages"].as_array().unwrap() {
        let name = p["name"].as_str().unwrap();
        let deps: BTreeSet<&str> =
            p["dependencies"].as_array().unwrap().iter().map(|d| d["name"].as_str().unwrap()).filter(|d| ours.contains(*d)).collect();
        let extra: Vec<&&str> = deps.iter().filter(|d| !allowed[name].contains(d)).collect();
        assert!(extra.is_empty(), "{name} depends on {extra:?}, which DESIGN.md's dependency rule forbids");
    }
}

/// The contract builds without any transport: `vtol-messages` pulls iceoryx2 in only through
/// its `zero-copy` feature, and never zenoh.
#[test]
fn the_contract_depends_on_no_transport() {
    let manifest = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../messages/contract/Cargo.toml")).unwrap();
    let deps = manifest.split("[dependencies]").nth(1).unwrap().split("\n[").next().unwrap();
    for line in deps.lines().filter(|l| !l.trim().is_empty() && !l.starts_with('#')) {
        assert!(!line.contains("zenoh") && !line.contains("crossbeam"), "the contract depends on a transport: {line}");
        if line.starts_with("iceoryx2") {
            assert!(line.contains("optional = true"), "iceoryx2 must stay behind the zero-copy feature: {line}");
        }
    }
}
