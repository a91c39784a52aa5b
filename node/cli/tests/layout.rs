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
    ("vtol-node", &["vtol-dynamics", "vtol-control", "vtol-messages", "vtol-bus", "vtol-plot"]),
    ("vtol-bridges", &["vtol-control", "vtol-dynamics", "vtol-messages", "vtol-bus"]),
    ("vtol-capi", &["vtol-dynamics"]),
    ("vtol-python", &["vtol-dynamics"]),
    ("vtol-plot", &[]),
    ("vtol-design", &["vtol-dynamics", "vtol-plot"]),
    (
        "vtol-cli",
        &[
            "vtol-dynamics",
            "vtol-control",
            "vtol-messages",
            "vtol-bus",
            "vtol-node",
            "vtol-bridges",
            "vtol-capi",
            "vtol-plot",
            "vtol-design",
        ],
    ),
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

/// Each dependency as `cargo tree` resolves it for `args`: `name version` to its feature sets
/// (a crate built for the host and for the target may appear twice).
fn resolved_features(args: &[&str]) -> BTreeMap<String, BTreeSet<String>> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args(["tree", "--offline", "--locked", "--prefix", "none", "--format", "{p}|{f}"])
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("cargo tree runs");
    assert!(out.status.success(), "cargo tree {args:?}: {}", String::from_utf8_lossy(&out.stderr));
    let mut map: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for line in String::from_utf8_lossy(&out.stdout).lines().filter(|l| !l.ends_with("(*)")) {
        if let Some((package, features)) = line.split_once('|') {
            let name_version = package.split_whitespace().take(2).collect::<Vec<_>>().join(" ");
            map.entry(name_version).or_default().insert(features.trim().to_string());
        }
    }
    map
}

/// The README's commands share one build: `cargo run --release --bin vtol` after the test
/// command (`cargo test --workspace`, which adds the dev-dependencies' features) finds every
/// dependency it needs already built, with the same features. A dev-dependency that turns
/// on a feature of a shared crate (criterion does, deep under zenoh) would otherwise make
/// cargo compile that crate and everything above it again.
#[test]
fn the_vtol_command_needs_no_dependency_built_with_other_features_than_the_tests() {
    let run = resolved_features(&["-p", "vtol-cli", "-e", "normal,build"]);
    let test = resolved_features(&["--workspace", "-e", "normal,build,dev"]);
    let differ: Vec<String> = run
        .iter()
        .filter(|(package, _)| !package.starts_with("vtol-"))
        .filter_map(|(package, features)| {
            let in_tests = test.get(package)?;
            (!features.is_subset(in_tests)).then(|| format!("{package}: run {features:?}, tests {in_tests:?}"))
        })
        .collect();
    assert!(differ.is_empty(), "`cargo run --bin vtol` would rebuild these with other features than the tests:\n{}", differ.join("\n"));
}

/// The `vtol` command parses arguments, calls the libraries and prints (DESIGN.md "Layout"):
/// its sources stay small, so that logic that belongs in a library shows when it creeps in.
/// Under 2,000 lines in all, and no file over 300: a new subcommand is its flags and its
/// printing, its computation, tables, JSON and plots in a library.
#[test]
fn the_vtol_command_stays_a_thin_front_end() {
    let src = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut total = 0;
    for entry in std::fs::read_dir(&src).expect("node/cli/src") {
        let path = entry.expect("entry").path();
        if path.extension().is_some_and(|e| e == "rs") {
            let lines = std::fs::read_to_string(&path).expect("source").lines().count();
            assert!(lines <= 300, "{} has {lines} lines (at most 300: move logic into a library)", path.display());
            total += lines;
        }
    }
    assert!(total < 2000, "node/cli/src has {total} lines (under 2,000: move logic into a library)");
}
