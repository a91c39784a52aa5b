//! A C host no one here wrote against our header: plugins/capi/examples/hover.c compiled
//! with the system's `cc`, linked to the engine's shared library, run; its final state equals
//! `vtol simulate` of the same input bit for bit (the same front door, the same steps).

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use common::{aircraft, root, vtol, Scratch};

/// Where cargo put libvtol_capi.so: `deps/` beside the `vtol` binary (a test build puts the
/// shared library of a dependency there; `cargo build` copies it up beside the binary).
fn library_dir() -> PathBuf {
    Path::new(env!("CARGO_BIN_EXE_vtol")).parent().unwrap().join("deps")
}

/// Compiles hover.c into `dir`, or fails with what to install.
fn compile_hover(dir: &Scratch) -> PathBuf {
    let lib = library_dir();
    assert!(
        lib.join("libvtol_capi.so").exists(),
        "{} is missing: the test build of vtol-cli builds vtol-capi, its dev-dependency",
        lib.join("libvtol_capi.so").display()
    );
    let exe = dir.path("hover");
    let capi = root().join("plugins/capi");
    let out = Command::new("cc")
        .args(["-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-I"])
        .arg(capi.join("include"))
        .arg(capi.join("examples/hover.c"))
        .arg("-L")
        .arg(&lib)
        .arg("-lvtol_capi")
        .arg(format!("-Wl,-rpath,{}", lib.display()))
        .arg("-o")
        .arg(&exe)
        .output()
        .unwrap_or_else(|e| panic!("cannot run the C compiler `cc` ({e}); install it: apt-get install gcc"));
    assert!(out.status.success(), "hover.c does not compile:\n{}", String::from_utf8_lossy(&out.stderr));
    exe
}

/// hover's output: each line a name and its numbers.
fn parse_lines(text: &str) -> BTreeMap<String, Vec<f64>> {
    text.lines()
        .filter_map(|l| {
            let mut words = l.split_whitespace();
            let name = words.next()?.to_string();
            let numbers: Option<Vec<f64>> = words.map(|w| w.parse().ok()).collect();
            numbers.map(|n| (name, n))
        })
        .collect()
}

#[test]
fn the_c_example_equals_vtol_simulate_bit_for_bit() {
    let dir = Scratch::new("capi-hover");
    let exe = compile_hover(&dir);
    let quad = aircraft("quadrotor.toml");
    let out = Command::new(&exe).arg(&quad).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(out.status.success(), "hover failed: {stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout.contains("refused: the commands has 5 entries, the aircraft needs 4"), "{stdout}");
    let c = parse_lines(&stdout);

    let csv = dir.path("history.csv");
    let csv_arg = csv.display().to_string();
    vtol(&["simulate", &quad, "--speed", "0", "--dt", "0.004", "--duration", "10", "--step", "motor_1=50@1", "-o", &csv_arg]).ok();
    let text = std::fs::read_to_string(&csv).unwrap();
    let last: Vec<f64> = text.lines().last().unwrap().split(',').map(|f| f.parse().unwrap()).collect();
    // The CSV's columns: time, north/east/down, vn/ve/vd, qw..qz, roll/pitch/yaw (deg), p/q/r.
    let expected: [(&str, &[f64]); 5] = [
        ("time_s", &last[0..1]),
        ("position_ned_m", &last[1..4]),
        ("velocity_ned_m_s", &last[4..7]),
        ("quaternion", &last[7..11]),
        ("rates_body_rad_s", &last[14..17]),
    ];
    for (name, want) in expected {
        let got = &c[name];
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(got), bits(want), "{name}: C {got:?}, vtol simulate {want:?}");
    }
    // The run is not trivial: the step on one motor tumbles the open-loop quadrotor.
    assert!(c["rates_body_rad_s"][0].abs() > 1.0, "{stdout}");
}
