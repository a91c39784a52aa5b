//! TOML deserialization whose errors name the key of the offending value
//! (`elements.rotor_1.rotor.model.sections[2].twist_deg`), for every file the tools read.
//!
//! The key path is tracked by `serde_path_to_error`. serde's internally tagged enums (rotor
//! models, drag models, actuators: `type = "..."`) buffer their table before choosing the
//! variant, so tracking stops at the enum; below it the value that serde's message quotes
//! (`invalid type: string "x"`, ``unknown variant `y` ``) is looked up in the table, and the
//! path extended when it occurs exactly once.

use serde::de::DeserializeOwned;

use crate::limits::shorten_quoted_values;

/// Why a TOML text or value could not be deserialized.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TomlProblem {
    /// Byte offset in the text that TOML's parser points at (for text input).
    pub offset: Option<usize>,
    /// Dotted key path of the offending value, array indices in brackets; empty for the root.
    pub key: String,
    pub message: String,
}

impl TomlProblem {
    /// 1-based line of [`Self::offset`] in `text`.
    pub fn line(&self, text: &str) -> Option<usize> {
        self.offset.map(|o| text[..o.min(text.len())].matches('\n').count() + 1)
    }

    /// `key: message`, or the message alone for the root.
    pub fn describe(&self) -> String {
        if self.key.is_empty() {
            self.message.clone()
        } else {
            format!("{}: {}", self.key, self.message)
        }
    }
}

/// Deserializes a TOML document.
pub fn from_str<T: DeserializeOwned>(text: &str) -> Result<T, TomlProblem> {
    let de = toml::Deserializer::parse(text).map_err(|e| TomlProblem {
        offset: e.span().map(|s| s.start),
        key: String::new(),
        message: shorten_quoted_values(e.message().trim()),
    })?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let tracked = e.path().to_string();
        let inner = e.into_inner();
        let root = toml::from_str::<toml::Table>(text).ok().map(toml::Value::Table);
        let (key, message) = refine(root.as_ref(), tracked, inner.message().trim());
        TomlProblem { offset: inner.span().map(|s| s.start), key, message: shorten_quoted_values(&message) }
    })
}

/// Deserializes a TOML value (a table read before).
pub fn from_value<T: DeserializeOwned>(value: toml::Value) -> Result<T, TomlProblem> {
    serde_path_to_error::deserialize(value.clone()).map_err(|e| {
        let tracked = e.path().to_string();
        let inner = e.into_inner();
        let (key, message) = refine(Some(&value), tracked, inner.message().trim());
        TomlProblem { offset: None, key, message: shorten_quoted_values(&message) }
    })
}

/// The key path and message of an error tracked to `tracked` below `root`.
fn refine(root: Option<&toml::Value>, tracked: String, message: &str) -> (String, String) {
    let mut path = if tracked == "." { String::new() } else { tracked };
    let below = root.and_then(|r| sub_value(r, &path));
    if let Some(found) = below.and_then(|v| quoted_value(v, message)) {
        path = join(&path, &found);
    }
    if let Some(f) = message.strip_prefix("unknown field `").and_then(|rest| rest.split('`').next()) {
        // Tracking already ends at the unknown key, except below a tagged enum.
        let last = path.rsplit('.').next().unwrap_or_default();
        if last != f {
            path = join(&path, f);
        }
    }
    // toml's words for a non-string where the name of a choice belongs.
    let message = match (message, root.and_then(|r| sub_value(r, &path))) {
        ("invalid type: unit variant, expected string only" | "wanted string or table", Some(v)) => {
            format!("expected a string naming one of the choices, got {v}")
        }
        _ => message.to_string(),
    };
    (path, message)
}

/// `a.b`, or `a[i]` when `b` is an index; either alone when the other is empty.
pub(crate) fn join(a: &str, b: &str) -> String {
    if a.is_empty() {
        b.to_string()
    } else if b.is_empty() || b.starts_with('[') {
        format!("{a}{b}")
    } else {
        format!("{a}.{b}")
    }
}

/// The value at a tracked path (`rotor.model`, `sections[2]`) below `v`.
fn sub_value<'a>(v: &'a toml::Value, path: &str) -> Option<&'a toml::Value> {
    let mut v = v;
    for seg in path.split('.').filter(|s| !s.is_empty()) {
        let mut parts = seg.split('[');
        let k = parts.next().unwrap_or_default();
        if !k.is_empty() {
            v = v.as_table()?.get(k)?;
        }
        for i in parts {
            v = v.as_array()?.get(i.trim_end_matches(']').parse::<usize>().ok()?)?;
        }
    }
    Some(v)
}

/// The path (relative to `v`) of the one value that serde's message quotes; `None` when it
/// quotes no value or the value occurs more than once.
fn quoted_value(v: &toml::Value, message: &str) -> Option<String> {
    let quoted = |after: &str, open: char, close: char| {
        let rest = message.split_once(after)?.1.strip_prefix(open)?;
        Some(rest[..rest.find(close)?].to_string())
    };
    let wanted: Box<dyn Fn(&toml::Value) -> bool> = if let Some(s) = quoted("invalid type: string ", '"', '"') {
        Box::new(move |x| x.as_str() == Some(s.as_str()))
    } else if let Some(s) = quoted("unknown variant ", '`', '`') {
        Box::new(move |x| x.as_str() == Some(s.as_str()))
    } else if let Some(n) = quoted("integer ", '`', '`').and_then(|s| s.parse::<i64>().ok()) {
        Box::new(move |x| x.as_integer() == Some(n))
    } else if let Some(n) = quoted("floating point ", '`', '`').and_then(|s| s.parse::<f64>().ok()) {
        Box::new(move |x| x.as_float() == Some(n))
    } else if let Some(b) = quoted("invalid type: boolean ", '`', '`').and_then(|s| s.parse::<bool>().ok()) {
        Box::new(move |x| x.as_bool() == Some(b))
    } else {
        return None;
    };
    let mut found = Vec::new();
    find_values(v, "", &*wanted, &mut found);
    (found.len() == 1).then(|| found.remove(0))
}

fn find_values(v: &toml::Value, path: &str, wanted: &dyn Fn(&toml::Value) -> bool, out: &mut Vec<String>) {
    match v {
        toml::Value::Table(t) => {
            for (k, x) in t {
                find_values(x, &join(path, k), wanted, out);
            }
        }
        toml::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                find_values(x, &format!("{path}[{i}]"), wanted, out);
            }
        }
        x if wanted(x) => out.push(path.to_string()),
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct File {
        name: String,
        #[serde(default)]
        parts: Vec<Part>,
        model: Model,
    }

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Part {
        mass_kg: f64,
        side: Side,
    }

    #[derive(Debug, Deserialize)]
    #[serde(rename_all = "snake_case")]
    enum Side {
        Left,
        Right,
    }

    #[derive(Debug, Deserialize)]
    #[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
    #[allow(dead_code)]
    enum Model {
        Simple { gain: f64 },
        Table { points: Vec<[f64; 2]> },
    }

    const GOOD: &str = "name = \"a\"\nmodel = { type = \"simple\", gain = 2.0 }\n[[parts]]\nmass_kg = 1.0\nside = \"left\"\n[[parts]]\nmass_kg = 2.0\nside = \"right\"\n";

    fn problem(from: &str, to: &str) -> (String, String, Option<usize>) {
        assert_eq!(GOOD.matches(from).count(), 1, "{from}");
        let text = GOOD.replacen(from, to, 1);
        let p = from_str::<File>(&text).expect_err(&text);
        (p.key.clone(), p.message.clone(), p.line(&text))
    }

    #[test]
    fn errors_name_the_offending_key() {
        assert!(from_str::<File>(GOOD).is_ok());
        let (key, msg, line) = problem("mass_kg = 2.0", "mass_kg = \"two\"");
        assert_eq!((key.as_str(), line), ("parts[1].mass_kg", Some(7)), "{msg}");
        let (key, msg, _) = problem("side = \"left\"", "side = 3");
        assert_eq!(key, "parts[0].side");
        assert!(msg.contains("expected a string naming one of the choices, got 3"), "{msg}");
        // Below a tagged enum: the quoted value is found.
        let (key, _, _) = problem("gain = 2.0", "gain = \"x\"");
        assert_eq!(key, "model.gain");
        let (key, msg, _) = problem("type = \"simple\"", "type = \"simpel\"");
        assert_eq!(key, "model.type", "{msg}");
        let (key, _, _) = problem("gain = 2.0", "gain = 2.0, extra = 1");
        assert_eq!(key, "model.extra");
        // An unknown key of a plain table is named once (was `parts[0].extra.extra`).
        let (key, msg, _) = problem("mass_kg = 1.0\n", "mass_kg = 1.0\nextra = 1\n");
        assert_eq!(key, "parts[0].extra", "{msg}");
        let (key, _, _) = problem("name = \"a\"\n", "name = \"a\"\nextra = 1\n");
        assert_eq!(key, "extra");
        // A value the message does not quote stays at the enum.
        let (key, _, _) = problem("gain = 2.0", "gain = [2.0]");
        assert_eq!(key, "model");
        // A missing field names the table that lacks it; the root has an empty key.
        let (key, msg, _) = problem("mass_kg = 1.0\n", "");
        assert_eq!(key, "parts[0]", "{msg}");
        let (key, msg, _) = problem("name = \"a\"\n", "");
        assert!(key.is_empty() && msg.contains("name"), "{key}: {msg}");
        // Syntax errors have a line and no key.
        let p = from_str::<File>("name = \n").unwrap_err();
        assert_eq!((p.key.as_str(), p.line("name = \n")), ("", Some(1)));
    }

    #[test]
    fn a_huge_value_is_not_echoed_whole() {
        let text = GOOD.replace("side = \"left\"", &format!("side = \"{}\"", "x".repeat(10_000_000)));
        let p = from_str::<File>(&text).unwrap_err();
        assert!(p.message.len() < 200 && p.message.contains("expected `left` or `right`"), "{}", p.message);
        let text = GOOD.replace("mass_kg = 1.0", &format!("mass_kg = \"{}\"", "x".repeat(10_000_000)));
        let p = from_str::<File>(&text).unwrap_err();
        assert!(p.message.len() < 200 && p.message.contains("(10000000 characters)"), "{}", p.message);
    }

    #[test]
    fn an_ambiguous_quoted_value_is_not_guessed() {
        // Two parts with the same wrong value: the error stays at what serde tracked.
        let text = GOOD.replace("side = \"left\"", "side = \"up\"").replace("side = \"right\"", "side = \"up\"");
        let p = from_str::<File>(&text).unwrap_err();
        assert_eq!(p.key, "parts[0].side", "{p:?}");
        let v: toml::Value =
            toml::from_str::<toml::Table>("model = { type = \"simple\", gain = \"x\" }\nother = \"x\"\n").map(toml::Value::Table).unwrap();
        let p = from_value::<std::collections::BTreeMap<String, Model>>(v).unwrap_err();
        // The search looks only below the tracked path, so `other` does not count.
        assert_eq!(p.key, "model.gain", "{p:?}");
    }
}
