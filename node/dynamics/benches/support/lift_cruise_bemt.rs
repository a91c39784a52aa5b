// The Lift+Cruise of `aircraft/lift_cruise.toml` with its rotors on BEMT (the rotor-fidelity benchmarks' RK4
// benchmark configuration), shared by `benches/rotor.rs` and `examples/bemt_steps.rs`
// through `include!`.
//
// - Lift rotors: the file's performance model replaced by the blade of
//   `tests/data/lift_rotor_bemt_model.txt` (linear twist 22° → 10°, c/R 0.1254, the
//   NACA 0012-like analytic airfoil; 8 radial × 12 azimuthal elements).
// - Pusher: the file's CT(J) table (the APC 11x7E stretched to pitch ratio ~1.0, see the
//   aircraft file's sources) replaced by `tests/data/pusher_bemt_model.txt`: the UIUC APC 11x7E
//   geometry (`apce_11x7_geom.txt`, r/R and c/R) with its blade angles stretched the same
//   way, tan β' = 1.6 tan β, and the lift rotors' airfoil (full-scale Reynolds numbers, no
//   low-Reynolds scaling); 8 × 12 elements. A benchmark configuration, not a validated
//   propeller model.

/// The lift rotors' performance model in `aircraft/lift_cruise.toml`.
const PERFORMANCE_MODEL: &str = r#"model = { type = "performance", chord_m = 0.156, czm = 0.75, czm_max = 1.2, cxp = 0.012, kappa = 1.15, tip_loss = 0.97, pitch = "fixed" }"#;
const BEMT_MODEL: &str = include_str!("../../tests/data/lift_rotor_bemt_model.txt");
const PUSHER_BEMT_MODEL: &str = include_str!("../../tests/data/pusher_bemt_model.txt");

/// Which rotors of the Lift+Cruise run on BEMT.
#[derive(Clone, Copy, PartialEq)]
#[allow(dead_code)]
enum Rotors {
    /// The aircraft file as it is.
    File,
    /// The 12 lift rotors on BEMT (`inflow` inserted into their model table, e.g.
    /// `" inflow = \"pitt_peters\","`; empty: the uniform momentum inflow).
    LiftBemt(&'static str),
    /// Every rotor on BEMT, with the same `inflow` for all 13.
    AllBemt(&'static str),
}

fn lift_cruise_text(rotors: Rotors) -> (String, String) {
    let path = format!("{}/../../aircraft/lift_cruise.toml", env!("CARGO_MANIFEST_DIR"));
    let mut text = std::fs::read_to_string(&path).expect("aircraft file");
    assert!(text.contains(PERFORMANCE_MODEL), "lift_cruise.toml lift-rotor model changed");
    let with_inflow = |model: &str, inflow: &str| model.trim().replace("type = \"bemt\",", &format!("type = \"bemt\",{inflow}"));
    if let Rotors::LiftBemt(inflow) | Rotors::AllBemt(inflow) = rotors {
        text = text.replace(PERFORMANCE_MODEL, &with_inflow(BEMT_MODEL, inflow));
    }
    if let Rotors::AllBemt(inflow) = rotors {
        let start = text.find("model = { type = \"coefficient_table\"").expect("pusher table");
        let end = start + text[start..].find("] }").expect("end of the pusher table") + 3;
        text.replace_range(start..end, &with_inflow(PUSHER_BEMT_MODEL, inflow));
    }
    (text, path)
}
