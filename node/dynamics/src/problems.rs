//! Collected problems found while validating an aircraft description.
//!
//! Every problem names the key path inside the file (`elements.rotor_1.radius_m`) so the
//! caller can map it to a line and print `file:line: key: message`.

/// One thing wrong with a description, at a key path.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Problem {
    /// Dotted key path, array indices in brackets: `effectors[3].max`.
    pub key: String,
    pub message: String,
}

/// Accumulates problems so a file reports all of them at once, not only the first.
#[derive(Clone, Debug, Default)]
pub struct Problems {
    pub list: Vec<Problem>,
    /// Legal but suspicious values (a rotor larger than any ever built, an effector that
    /// drives nothing): reported, never refused.
    pub warnings: Vec<Problem>,
}

impl Problems {
    pub fn warn(&mut self, key: impl Into<String>, message: impl Into<String>) {
        self.warnings.push(Problem { key: key.into(), message: message.into() });
    }

    /// `value` must be finite, > 0 and at most `max` (a physical bound, named in `why`).
    pub fn positive_at_most(&mut self, key: &str, value: f64, max: f64, why: &str) {
        self.positive(key, value);
        if value.is_finite() && value > max {
            self.push(key, format!("must be at most {max} ({why}), got {value}"));
        }
    }

    /// Records a problem. A message that quotes a huge value from the file (a 100 kB unit
    /// name) is cut: the reader needs the key and the start of the value, not all of it.
    pub fn push(&mut self, key: impl Into<String>, message: impl Into<String>) {
        let message = crate::limits::shorten_quoted_values(&message.into());
        self.list.push(Problem { key: key.into(), message });
    }

    pub fn is_empty(&self) -> bool {
        self.list.is_empty()
    }

    /// `value` must be finite.
    pub fn finite(&mut self, key: &str, value: f64) -> bool {
        if value.is_finite() {
            true
        } else {
            self.push(key, format!("must be a finite number, got {value}"));
            false
        }
    }

    /// `value` must be finite and > 0.
    /// Subnormal values (below 2.2e-308) are refused too: no SI quantity of an aircraft is
    /// that small, and their reciprocals (1/m, 1/τ, which f uses) overflow to infinity.
    pub fn positive(&mut self, key: &str, value: f64) {
        if !self.finite(key, value) {
            return;
        }
        if value <= 0.0 {
            self.push(key, format!("must be > 0, got {value}"));
        } else if value < f64::MIN_POSITIVE {
            self.push(key, format!("must be at least {:.1e} (a normal number), got {value:e}", f64::MIN_POSITIVE));
        }
    }

    /// `value` must be finite and ≥ 0.
    pub fn non_negative(&mut self, key: &str, value: f64) {
        if self.finite(key, value) && value < 0.0 {
            self.push(key, format!("must be ≥ 0, got {value}"));
        }
    }

    /// `value` must be finite and inside [lo, hi].
    pub fn within(&mut self, key: &str, value: f64, lo: f64, hi: f64) {
        if self.finite(key, value) && !(lo..=hi).contains(&value) {
            self.push(key, format!("must be within [{lo}, {hi}], got {value}"));
        }
    }

    /// Every entry finite.
    pub fn all_finite(&mut self, key: &str, values: &[f64]) {
        for (i, v) in values.iter().enumerate() {
            self.finite(&format!("{key}[{i}]"), *v);
        }
    }

    /// Strictly increasing, finite abscissae of a table, at least `min_len` of them.
    pub fn increasing(&mut self, key: &str, values: &[f64], min_len: usize) {
        if values.len() < min_len {
            self.push(key, format!("needs at least {min_len} entries, got {}", values.len()));
            return;
        }
        self.all_finite(key, values);
        if let Some(i) = values.windows(2).position(|w| w[1] <= w[0]) {
            self.push(format!("{key}[{}]", i + 1), format!("must be strictly increasing ({} follows {})", values[i + 1], values[i]));
        }
    }

    /// Two columns of one table have the same length.
    pub fn same_length(&mut self, key: &str, name: &str, len: usize, expected: usize) {
        if len != expected {
            self.push(key, format!("{name} has {len} entries but the table has {expected} rows"));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positive_refuses_zero_negative_non_finite_and_subnormal_values() {
        let mut p = Problems::default();
        for (i, v) in [1.0, 1e-300, f64::MIN_POSITIVE].into_iter().enumerate() {
            p.positive(&format!("ok[{i}]"), v);
        }
        assert!(p.is_empty(), "{:?}", p.list);
        for (i, v) in [0.0, -1.0, f64::NAN, f64::INFINITY, 1e-320].into_iter().enumerate() {
            p.positive(&format!("bad[{i}]"), v);
        }
        let keys: Vec<_> = p.list.iter().map(|q| q.key.as_str()).collect();
        assert_eq!(keys, ["bad[0]", "bad[1]", "bad[2]", "bad[3]", "bad[4]"]);
        assert!(p.list[4].message.contains("at least 2.2e-308 (a normal number), got 1e-320"), "{}", p.list[4].message);
    }
}
