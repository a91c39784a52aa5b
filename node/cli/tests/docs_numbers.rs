//! The numbers the docs quote from the `vtol` commands are the commands' numbers: each test
//! runs the command the docs name and fails, saying what to write, when the docs go stale
//! (a change of the model or of an analysis that moves a quoted number fails here until the
//! docs follow). The yaw authority against cant is checked in `cli.rs`
//! (`the_docs_quote_the_yaw_authority_the_attainable_command_gives`).

mod common;

use std::path::Path;

use common::{aircraft, aircraft_dir, vtol};
use serde_json::Value;

fn doc(name: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs").join(name);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// A table cell as (Re, Im): `−0.168`, `+0.478`, `0.166 ± 0.431i`; `–` is `None`.
fn cell(text: &str) -> Option<(f64, f64)> {
    let t = text.trim().replace('−', "-").replace('+', "");
    if t == "–" {
        return None;
    }
    let num = |s: &str| s.trim().trim_end_matches('i').trim().parse::<f64>().unwrap_or_else(|e| panic!("cell `{text}`: {e}"));
    Some(match t.split_once('±') {
        Some((re, im)) => (num(re), num(im)),
        None => (num(&t), 0.0),
    })
}

/// docs/aircraft.md's hover mode table of the quad Lift+Cruise (cants −10° to +10°) is the
/// one `vtol sweep aircraft/quad_lift_cruise.toml --set lift_rotors.cant_deg=…` gives, to
/// the three decimals quoted, label by label (a `–` where the command gives no such mode).
#[test]
fn the_docs_quote_the_hover_modes_the_sweep_command_gives() {
    let docs = doc("aircraft.md");
    let header = "| cant | heave | yaw | pitch subs. | phugoid | roll subs. | lateral phugoid | spiral |";
    let start = docs.find(header).expect("docs/aircraft.md: the hover mode table");
    let labels = ["heave", "yaw", "pitch subsidence", "phugoid", "roll subsidence", "lateral phugoid", "spiral"];
    let rows: Vec<Vec<String>> = docs[start..]
        .lines()
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .map(|l| l.trim_matches('|').split('|').map(|c| c.trim().to_string()).collect())
        .collect();
    assert_eq!(rows.len(), 5, "five cants in the table");
    let v = vtol(&["sweep", &aircraft("quad_lift_cruise.toml"), "--set", "lift_rotors.cant_deg=-10:10:5", "--json"]).ok().json();
    let points = v["points"].as_array().unwrap();
    for row in &rows {
        let cant = cell(row[0].trim_end_matches('°')).unwrap().0;
        let p = points.iter().find(|p| p["value"].as_f64() == Some(cant)).unwrap_or_else(|| panic!("no point at {cant}"));
        for (k, label) in labels.iter().enumerate() {
            let modes: Vec<(f64, f64)> = p["modes"]
                .as_array()
                .unwrap()
                .iter()
                .filter(|m| m["label"] == *label)
                .map(|m| (m["eigenvalue_re"].as_f64().unwrap(), m["eigenvalue_im"].as_f64().unwrap()))
                .collect();
            let want = match modes.as_slice() {
                [] => "–".to_string(),
                [(re, 0.0)] => format!("{re:.3}"),
                [(re, im)] => format!("{re:.3} ± {im:.3}i"),
                more => panic!("cant {cant}: {} {label} modes {more:?}", more.len()),
            };
            let quoted = cell(&row[k + 1]);
            let same = match (quoted, modes.first()) {
                (None, None) => true,
                (Some((re, im)), Some(&(r, i))) => (re - r).abs() <= 0.0005 + 1e-9 && (im - i).abs() <= 0.0005 + 1e-9,
                _ => false,
            };
            assert!(same, "docs/aircraft.md, hover table, cant {cant}°, {label}: quoted `{}`, the command gives {want}", row[k + 1]);
        }
    }
}

/// docs/aircraft.md quotes the hover power's relative increase with the cant (the paper's
/// Figure 17) as `vtol sweep … --json` gives it (power_ratio − 1), to the two decimals of a
/// percent quoted.
#[test]
fn the_docs_quote_the_hover_power_change_the_sweep_command_gives() {
    let docs = doc("aircraft.md");
    let v = vtol(&["sweep", &aircraft("quad_lift_cruise.toml"), "--set", "lift_rotors.cant_deg=-10:0:5", "--json"]).ok().json();
    let ratio = |cant: f64| -> f64 {
        let p: &Value = v["points"].as_array().unwrap().iter().find(|p| p["value"].as_f64() == Some(cant)).unwrap();
        p["power_ratio"].as_f64().unwrap()
    };
    for cant in [-5.0, -10.0] {
        let quoted = format!("ΔP/P0 = +{:.2} % at −{}°", 100.0 * (ratio(cant) - 1.0), -cant);
        assert!(docs.contains(&quoted), "docs/aircraft.md should quote `{quoted}` (the sweep command's)");
    }
}

/// docs/aircraft.md counts the example aircraft in `aircraft/` as they are.
#[test]
fn the_docs_count_the_example_aircraft() {
    let n = std::fs::read_dir(aircraft_dir()).unwrap().flatten().filter(|e| e.path().extension().is_some_and(|x| x == "toml")).count();
    let words = ["zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten"];
    let quoted = format!("The {} aircraft in `aircraft/`", words[n]);
    assert!(doc("aircraft.md").contains(&quoted), "docs/aircraft.md should say `{quoted}`");
}
