//! The aircraft's identity: a SHA-256 of the normalised content.
//!
//! Normalised means: comments, whitespace, key order and number spelling (`6000`,
//! `6000.0`, `6_000`) do not matter; every value does. Messages and recordings carry the
//! first 8 bytes as a `u64`; reports show the hex digest.

use sha2::{Digest, Sha256};

/// SHA-256 of the normalised aircraft content.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct AircraftHash(pub [u8; 32]);

impl AircraftHash {
    /// Hash of a parsed TOML document.
    pub fn of_table(table: &toml::Table) -> Self {
        let mut canonical = String::new();
        write_table(table, &mut canonical);
        Self(Sha256::digest(canonical.as_bytes()).into())
    }

    /// The first 8 bytes, big-endian: what fixed-size messages carry.
    pub fn short(&self) -> u64 {
        let mut b = [0u8; 8];
        b.copy_from_slice(&self.0[..8]);
        u64::from_be_bytes(b)
    }

    /// The hash as lowercase hexadecimal.
    pub fn hex(&self) -> String {
        self.0.iter().map(|b| format!("{b:02x}")).collect()
    }
}

impl std::fmt::Display for AircraftHash {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.hex())
    }
}

fn write_table(table: &toml::Table, out: &mut String) {
    let mut keys: Vec<&String> = table.keys().collect();
    keys.sort();
    out.push('{');
    for k in keys {
        write_string(k, out);
        out.push(':');
        write_value(&table[k.as_str()], out);
        out.push(',');
    }
    out.push('}');
}

fn write_value(v: &toml::Value, out: &mut String) {
    match v {
        toml::Value::String(s) => write_string(s, out),
        // Numbers as f64 with the shortest round-trip spelling: 6000 and 6000.0 are equal.
        toml::Value::Integer(i) => out.push_str(&format!("n{:?}", *i as f64)),
        toml::Value::Float(x) => out.push_str(&format!("n{x:?}")),
        toml::Value::Boolean(b) => out.push_str(if *b { "true" } else { "false" }),
        toml::Value::Datetime(d) => write_string(&d.to_string(), out),
        toml::Value::Array(a) => {
            out.push('[');
            for x in a {
                write_value(x, out);
                out.push(',');
            }
            out.push(']');
        }
        toml::Value::Table(t) => write_table(t, out),
    }
}

fn write_string(s: &str, out: &mut String) {
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c => out.push(c),
        }
    }
    out.push('"');
}

#[cfg(test)]
mod tests {
    use super::*;

    fn h(text: &str) -> AircraftHash {
        AircraftHash::of_table(&text.parse::<toml::Table>().unwrap())
    }

    #[test]
    fn layout_comments_order_and_number_spelling_do_not_matter() {
        let a = h("x = 6000\n[t]\nb = 1.5\na = 'q'\n");
        let b = h("# comment\nx = 6_000.0\n[t]\na = \"q\"   # other\nb = 1.50\n");
        assert_eq!(a, b);
    }

    #[test]
    fn any_value_change_changes_the_hash() {
        assert_ne!(h("x = 1.0"), h("x = 1.0000000001"));
        assert_ne!(h("x = [1, 2]"), h("x = [2, 1]"));
        assert_ne!(h("x = 'a'"), h("y = 'a'"));
        assert_eq!(h("x = 1").hex().len(), 64);
    }
}
