//! What a user reads when an aircraft file is wrong or suspicious: the key once, in the
//! file's words, with physical bounds and warnings. Each case is a small edit of an example.

use std::path::PathBuf;

use vtol_dynamics::description::{self, DescriptionError};

fn example(name: &str) -> String {
    std::fs::read_to_string(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../aircraft").join(name)).unwrap()
}

fn problems(text: &str) -> Vec<String> {
    match description::parse(text, "a.toml", &[]) {
        Err(DescriptionError::Invalid { problems, .. }) => problems.iter().map(|p| format!("{}: {}", p.key, p.message)).collect(),
        Err(e) => vec![e.to_string()],
        Ok(_) => Vec::new(),
    }
}

fn edit(text: &str, from: &str, to: &str) -> String {
    assert_eq!(text.matches(from).count(), 1, "{from}");
    text.replacen(from, to, 1)
}

#[test]
fn a_typo_in_a_group_instance_lists_every_instance_key() {
    let text = edit(&example("lift_cruise.toml"), "{ name = \"lift_rotor_3\", position_m", "{ name = \"lift_rotor_3\", postion_m");
    let p = problems(&text);
    assert_eq!(p.len(), 1, "{p:?}");
    assert!(p[0].starts_with("elements.lift_rotors.instances[2].postion_m: unknown field `postion_m`"), "{p:?}");
    for k in ["name", "position_m", "spin", "speed_effector", "orientation_deg"] {
        assert!(p[0].contains(k), "{k} missing: {p:?}");
    }
}

#[test]
fn a_problem_of_a_group_shared_rotor_is_reported_once_at_its_key() {
    let base = example("lift_cruise.toml");
    // A type error and a semantic one, each in the table every instance shares.
    for (from, to, want) in [
        ("radius_m = 1.244", "radius_m = \"big\"", "elements.lift_rotors.rotor.radius_m: invalid type"),
        ("radius_m = 1.244", "radius_m = -1.0", "elements.lift_rotors.rotor.radius_m: must be > 0"),
    ] {
        let p = problems(&edit(&base, from, to));
        assert_eq!(p.len(), 1, "{p:?}");
        assert!(p[0].starts_with(want), "{p:?}");
    }
}

#[test]
fn messages_use_the_file_words_for_effector_kinds() {
    let text = example("quadrotor.toml");
    let first_unit = text.find("unit = \"rpm\"").expect("an rpm effector");
    let mut bad = text.clone();
    bad.replace_range(first_unit..first_unit + "unit = \"rpm\"".len(), "unit = \"deg\"");
    let p = problems(&bad);
    assert!(p.iter().any(|m| m.contains("for a rotor_speed effector")), "{p:?}");
    assert!(!p.iter().any(|m| m.contains("RotorSpeed")), "{p:?}");
}

#[test]
fn physical_upper_bounds_refuse_and_suspicious_values_warn() {
    let base = example("lift_cruise.toml");
    let p = problems(&edit(&base, "radius_m = 1.244", "radius_m = 1e300"));
    assert!(p.iter().any(|m| m.starts_with("elements.lift_rotors.rotor.radius_m: must be at most 100")), "{p:?}");
    let mass = base.lines().find(|l| l.trim_start().starts_with("mass_kg =")).expect("a mass").to_string();
    let p = problems(&edit(&base, &format!("{mass}\n"), "mass_kg = 1e308\n"));
    assert!(p.iter().any(|m| m.contains("must be at most 1000000 (above any aircraft ever flown)")), "{p:?}");

    // 127 m: refused (above the bound); 25 m: accepted with a warning.
    let p = problems(&edit(&base, "radius_m = 1.244", "radius_m = 127.0"));
    assert!(p.iter().any(|m| m.contains("must be at most 100")), "{p:?}");
    let loaded = description::parse(&edit(&base, "radius_m = 1.244", "radius_m = 25.0"), "a.toml", &[]).unwrap();
    assert!(
        loaded.warnings.iter().any(|w| w.key == "elements.lift_rotors.rotor.radius_m" && w.message.contains("larger than any rotor built")),
        "{:?}",
        loaded.warnings
    );
    assert_eq!(loaded.warnings.len(), 1, "once for the group: {:?}", loaded.warnings);
    assert!(description::parse(&base, "a.toml", &[]).unwrap().warnings.is_empty());
}

#[test]
fn an_effector_that_drives_nothing_is_a_warning() {
    let text = format!(
        "{}\n[[effectors]]\nname = \"spare\"\nkind = \"deflection\"\nunit = \"deg\"\nmin = -10.0\nmax = 10.0\nactuator = {{ model = \"first_order\", time_constant_s = 0.05 }}\n",
        example("quadrotor.toml")
    );
    let loaded = description::parse(&text, "a.toml", &[]).unwrap();
    let w: Vec<_> = loaded.warnings.iter().map(|w| w.describe("a.toml")).collect();
    assert!(w.iter().any(|w| w.contains("effector `spare` drives nothing")), "{w:?}");
}
