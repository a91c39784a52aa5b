//! Parameter overrides (`--set lift_rotors.cant_deg=-5`): change any numeric field of a
//! file without copying it, so design sweeps need no file copies.
//!
//! A path is dotted, with array indices in brackets (`effectors[3].max`,
//! `elements.fuselage.position_m[0]`). It names a field exactly, or by a unique suffix
//! that starts at a segment boundary (`lift_rotors.cant_deg` for
//! `elements.lift_rotors.cant_deg`). The edit keeps the document's layout, so line numbers
//! in later error messages still point into the original file.

use toml_edit::{DocumentMut, Item, Value};

use super::error::DescriptionError;

/// One `PATH=VALUE` override.
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    /// Dotted key path (`mass.mass_kg`).
    pub path: String,
    /// New value, in the key’s unit.
    pub value: f64,
}

impl Override {
    /// Parses `PATH=VALUE`; the value must be a finite number.
    pub fn parse(text: &str) -> Result<Self, DescriptionError> {
        let bad = |why: String| DescriptionError::Override { spec: text.to_string(), why };
        let (path, value) = text.split_once('=').ok_or_else(|| bad("expected PATH=VALUE".to_string()))?;
        let path = path.trim();
        if path.is_empty() {
            return Err(bad("the path is empty".to_string()));
        }
        let value: f64 = value.trim().parse().map_err(|_| bad(format!("`{}` is not a number", value.trim())))?;
        if !value.is_finite() {
            return Err(bad(format!("{value} is not a finite number")));
        }
        Ok(Self { path: path.to_string(), value })
    }
}

/// Applies overrides in order. Each must name exactly one numeric field.
pub fn apply(doc: &mut DocumentMut, overrides: &[Override]) -> Result<(), DescriptionError> {
    for o in overrides {
        let paths = numeric_paths(doc);
        let target = resolve(&paths, &o.path).map_err(|why| DescriptionError::Override { spec: format!("{}={}", o.path, o.value), why })?;
        set(doc, &target, o.value);
    }
    Ok(())
}

/// Every numeric leaf of the document, as a canonical path.
fn numeric_paths(doc: &DocumentMut) -> Vec<String> {
    let mut out = Vec::new();
    walk_item(doc.as_item(), String::new(), &mut out);
    out
}

fn join(prefix: &str, key: &str) -> String {
    if prefix.is_empty() {
        key.to_string()
    } else {
        format!("{prefix}.{key}")
    }
}

fn walk_item(item: &Item, path: String, out: &mut Vec<String>) {
    match item {
        Item::Table(t) => {
            for (k, v) in t.iter() {
                walk_item(v, join(&path, k), out);
            }
        }
        Item::ArrayOfTables(a) => {
            for (i, t) in a.iter().enumerate() {
                for (k, v) in t.iter() {
                    walk_item(v, join(&format!("{path}[{i}]"), k), out);
                }
            }
        }
        Item::Value(v) => walk_value(v, path, out),
        Item::None => {}
    }
}

fn walk_value(value: &Value, path: String, out: &mut Vec<String>) {
    match value {
        Value::Integer(_) | Value::Float(_) => out.push(path),
        Value::Array(a) => {
            for (i, v) in a.iter().enumerate() {
                walk_value(v, format!("{path}[{i}]"), out);
            }
        }
        Value::InlineTable(t) => {
            for (k, v) in t.iter() {
                walk_value(v, join(&path, k), out);
            }
        }
        _ => {}
    }
}

fn resolve(paths: &[String], wanted: &str) -> Result<String, String> {
    if paths.iter().any(|p| p == wanted) {
        return Ok(wanted.to_string());
    }
    let matches: Vec<&String> = paths.iter().filter(|p| p.ends_with(wanted) && p[..p.len() - wanted.len()].ends_with('.')).collect();
    match matches.as_slice() {
        [one] => Ok((*one).clone()),
        [] => {
            let last = wanted.rsplit('.').next().unwrap_or(wanted);
            let near: Vec<&str> = paths.iter().filter(|p| p.rsplit('.').next() == Some(last)).map(String::as_str).take(6).collect();
            if near.is_empty() {
                Err("no numeric field has this path".to_string())
            } else {
                Err(format!("no numeric field has this path; fields named `{last}`: {}", near.join(", ")))
            }
        }
        many => Err(format!("the path is ambiguous, it matches {}", many.iter().map(|s| s.as_str()).collect::<Vec<_>>().join(", "))),
    }
}

/// One step of a canonical path.
enum Step {
    Key(String),
    Index(usize),
}

fn steps(path: &str) -> Vec<Step> {
    let mut out = Vec::new();
    for seg in path.split('.') {
        let mut parts = seg.split('[');
        out.push(Step::Key(parts.next().unwrap_or_default().to_string()));
        out.extend(parts.filter_map(|p| p.trim_end_matches(']').parse().ok()).map(Step::Index));
    }
    out
}

/// Sets a numeric leaf that [`numeric_paths`] listed.
fn set(doc: &mut DocumentMut, path: &str, value: f64) {
    set_item(doc.as_item_mut(), &steps(path), value);
}

fn set_item(item: &mut Item, steps: &[Step], value: f64) {
    match (item, steps.first()) {
        (Item::Value(v), _) => set_value(v, steps, value),
        (Item::Table(t), Some(Step::Key(k))) => set_table(t, k, &steps[1..], value),
        (Item::ArrayOfTables(a), Some(Step::Index(i))) => {
            if let (Some(t), Some(Step::Key(k))) = (a.get_mut(*i), steps.get(1)) {
                set_table(t, k, &steps[2..], value);
            }
        }
        _ => {}
    }
}

fn set_table(table: &mut toml_edit::Table, key: &str, rest: &[Step], value: f64) {
    if let Some(item) = table.get_mut(key) {
        set_item(item, rest, value);
    }
}

fn set_value(v: &mut Value, steps: &[Step], value: f64) {
    match (v, steps.first()) {
        (v, None) => write_number(v, value),
        (Value::InlineTable(t), Some(Step::Key(k))) => {
            if let Some(v) = t.get_mut(k) {
                set_value(v, &steps[1..], value);
            }
        }
        (Value::Array(a), Some(Step::Index(i))) => {
            if let Some(v) = a.get_mut(*i) {
                set_value(v, &steps[1..], value);
            }
        }
        _ => {}
    }
}

/// Replaces a number, keeping an integer field integral when the new value is integral
/// (so `blades = 3` stays an integer), and the surrounding comments and layout.
fn write_number(v: &mut Value, value: f64) {
    let decor = v.decor().clone();
    let mut new = if matches!(v, Value::Integer(_)) && value.fract() == 0.0 && value.abs() < 9.0e15 {
        Value::from(value as i64)
    } else {
        Value::from(value)
    };
    *new.decor_mut() = decor;
    *v = new;
}

#[cfg(test)]
mod tests {
    use super::*;

    const DOC: &str = "a = 1\n[elements.lift_rotors]\ncant_deg = 0.0 # cant\nposition_m = [1.0, 2.0, 3.0]\n[elements.pusher]\ncant_deg = 2\nrotor = { radius_m = 0.5 }\n[[effectors]]\nmax = 10\n[[effectors]]\nmax = 20\n";

    fn doc() -> DocumentMut {
        DOC.parse().unwrap()
    }

    fn apply_one(spec: &str) -> Result<String, DescriptionError> {
        let mut d = doc();
        apply(&mut d, &[Override::parse(spec)?])?;
        Ok(d.to_string())
    }

    #[test]
    fn suffix_exact_index_and_inline_paths() {
        let out = apply_one("lift_rotors.cant_deg=-5").unwrap();
        assert!(out.contains("cant_deg = -5.0 # cant"), "{out}");
        let out = apply_one("effectors[1].max=25").unwrap();
        assert!(out.contains("max = 25\n") && out.contains("max = 10"), "{out}");
        let out = apply_one("lift_rotors.position_m[2]=7.5").unwrap();
        assert!(out.contains("[1.0, 2.0, 7.5]"), "{out}");
        let out = apply_one("pusher.rotor.radius_m=0.25").unwrap();
        assert!(out.contains("radius_m = 0.25"), "{out}");
        assert_eq!(out.lines().count(), DOC.lines().count(), "layout kept");
    }

    #[test]
    fn bad_overrides_say_why() {
        let err = |s: &str| apply_one(s).unwrap_err().to_string();
        assert!(err("cant_deg=1").contains("ambiguous"));
        assert!(err("lift_rotors.cant=1").contains("no numeric field"));
        assert!(err("lift_rotors.cant_deg").contains("PATH=VALUE"));
        assert!(err("lift_rotors.cant_deg=abc").contains("not a number"));
        assert!(err("lift_rotors.cant_deg=nan").contains("finite"));
        assert!(err("=3").contains("empty"));
    }
}
