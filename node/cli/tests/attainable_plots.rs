//! `vtol attainable`'s figures (paper section 8): the 3-D sets (Figure 22, `--plot3d`) and
//! the normalised authority over a cant sweep given as one range (Figure 23, `--bars` with
//! `--overlay PATH=FROM:TO:STEP`; its expansion, one overlay per value, is tested in
//! `vtol_dynamics::analysis::attainable_study`).

mod common;

use common::{aircraft, vtol, Scratch};

fn is_png(path: &std::path::Path) -> bool {
    std::fs::read(path).is_ok_and(|b| b.starts_with(&[0x89, b'P', b'N', b'G']))
}

#[test]
fn a_cant_range_overlays_one_set_per_value_in_3d_and_in_bars() {
    let dir = Scratch::new("attainable-plots");
    let (solid, bars) = (dir.path("sets3d.png"), dir.path("bars.png"));
    let qlc = aircraft("quad_lift_cruise.toml");
    let args = [
        "attainable",
        &qlc,
        "--overlay",
        "lift_rotors.cant_deg=-10:-2:4",
        "--baseline",
        "lift_rotors.cant_deg=0",
        "--plot3d",
        solid.to_str().unwrap(),
        "--bars",
        bars.to_str().unwrap(),
    ];
    let out = vtol(&args).ok();
    assert!(is_png(&solid) && is_png(&bars), "{}", out.all());
    // A bad range is an error, not an empty plot.
    vtol(&["attainable", &qlc, "--overlay", "lift_rotors.cant_deg=0:-2:1", "--bars", bars.to_str().unwrap()]).failed();
}
