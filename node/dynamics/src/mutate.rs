//! Value mutations of TOML documents, for the property tests that prove every file reader
//! (aircraft, session, pilot script, node configuration) returns Ok or a clear error, never
//! panics or hangs, whatever the values: each mutation replaces a few leaf values of a valid
//! file by extreme or ill-typed ones (1e300, 1e-300, NaN, −1, i64::MAX, a long string, ...).
//! The random source is the caller's, so a failing case is reproduced from its seed.

use toml_edit::{DocumentMut, Item, Value};

/// SplitMix64 (Steele, Lea & Flood 2014): a seeded source for the mutations, so a failing
/// case is reproduced from its seed without a random-number dependency.
#[derive(Clone, Debug)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// An index below `n` (n > 0).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
}

/// One step into a document: a table key or an array index.
#[derive(Clone, Debug)]
enum Seg {
    Key(String),
    Index(usize),
}

/// Floats that break naive range checks and conversions.
pub const EXTREME_FLOATS: [f64; 20] = [
    0.0,
    -0.0,
    -1.0,
    1e-300,
    -1e-300,
    5e-324,
    1e300,
    -1e300,
    f64::MAX,
    f64::MIN,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    1e-12,
    1e12,
    1.8e19,
    127.0,
    65_535.0,
    0.5,
    1e6,
];

/// The text of `text` with `count` leaf values replaced; `next` gives random numbers.
/// Returns the text unchanged if it is not TOML.
pub fn mutate(text: &str, count: usize, next: &mut dyn FnMut() -> u64) -> String {
    let parsed = crate::guard::parse_without_panics(|| text.parse::<DocumentMut>());
    let Ok(Ok(mut doc)) = parsed else { return text.to_string() };
    let mut leaves = Vec::new();
    collect(doc.as_item(), &mut Vec::new(), &mut leaves);
    if leaves.is_empty() {
        return text.to_string();
    }
    for _ in 0..count {
        let path = &leaves[(next() % leaves.len() as u64) as usize];
        let new = extreme(next);
        set(doc.as_item_mut(), path, new);
    }
    doc.to_string()
}

fn extreme(next: &mut dyn FnMut() -> u64) -> Value {
    let pick = |n: usize, next: &mut dyn FnMut() -> u64| (next() % n as u64) as usize;
    match pick(8, next) {
        0..=3 => Value::from(EXTREME_FLOATS[pick(EXTREME_FLOATS.len(), next)]),
        4 => {
            let ints = [0, -1, 1, i64::MAX, i64::MIN, 65_533, 1 << 40, 4_294_967_296];
            Value::from(ints[pick(ints.len(), next)])
        }
        5 => {
            let strings = [String::new(), "x".into(), "a/b".into(), "é".repeat(3), "y".repeat(100_000)];
            Value::from(strings[pick(strings.len(), next)].clone())
        }
        6 => Value::from(next().is_multiple_of(2)),
        _ => {
            // A float spread over every decade, either sign.
            let e = pick(640, next) as i32 - 320;
            let sign = if next().is_multiple_of(2) { 1.0 } else { -1.0 };
            Value::from(sign * 10f64.powi(e))
        }
    }
}

fn collect(item: &Item, path: &mut Vec<Seg>, out: &mut Vec<Vec<Seg>>) {
    match item {
        Item::Table(t) => {
            for (k, v) in t.iter() {
                path.push(Seg::Key(k.to_string()));
                collect(v, path, out);
                path.pop();
            }
        }
        Item::ArrayOfTables(a) => {
            for (i, t) in a.iter().enumerate() {
                path.push(Seg::Index(i));
                for (k, v) in t.iter() {
                    path.push(Seg::Key(k.to_string()));
                    collect(v, path, out);
                    path.pop();
                }
                path.pop();
            }
        }
        Item::Value(v) => collect_value(v, path, out),
        Item::None => {}
    }
}

fn collect_value(v: &Value, path: &mut Vec<Seg>, out: &mut Vec<Vec<Seg>>) {
    match v {
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                path.push(Seg::Index(i));
                collect_value(x, path, out);
                path.pop();
            }
        }
        Value::InlineTable(t) => {
            for (k, x) in t.iter() {
                path.push(Seg::Key(k.to_string()));
                collect_value(x, path, out);
                path.pop();
            }
        }
        _ => out.push(path.clone()),
    }
}

/// Sets the leaf at `path` to `new`.
fn set(item: &mut Item, path: &[Seg], new: Value) {
    let Some((first, rest)) = path.split_first() else {
        *item = Item::Value(new);
        return;
    };
    match (item, first) {
        (Item::Table(t), Seg::Key(k)) => {
            if let Some(x) = t.get_mut(k) {
                set(x, rest, new);
            }
        }
        (Item::ArrayOfTables(a), Seg::Index(i)) => {
            if let (Some(t), Some((Seg::Key(k), rest))) = (a.get_mut(*i), rest.split_first()) {
                if let Some(x) = t.get_mut(k) {
                    set(x, rest, new);
                }
            }
        }
        (Item::Value(v), _) => set_value(v, path, new),
        _ => {}
    }
}

fn set_value(v: &mut Value, path: &[Seg], new: Value) {
    let Some((first, rest)) = path.split_first() else {
        *v = new;
        return;
    };
    match (v, first) {
        (Value::Array(a), Seg::Index(i)) => {
            if let Some(x) = a.get_mut(*i) {
                set_value(x, rest, new);
            }
        }
        (Value::InlineTable(t), Seg::Key(k)) => {
            if let Some(x) = t.get_mut(k) {
                set_value(x, rest, new);
            }
        }
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mutations_change_values_and_keep_toml() {
        let text = "a = 1.0\nb = [1.0, 2.0]\n[t]\nc = \"x\"\nd = { e = 3 }\n[[arr]]\nf = 4\n";
        let mut rng = SplitMix64(1);
        let mut next = || rng.next_u64();
        let mut changed = 0;
        for _ in 0..100 {
            let m = mutate(text, 2, &mut next);
            assert!(m.parse::<DocumentMut>().is_ok(), "{m}");
            changed += usize::from(m != text);
        }
        assert!(changed > 80, "{changed}");
    }
}
