//! Plain text of the analyses' reports, as the `vtol` command prints them: aligned tables
//! ([`Table`]), number formats, and one table per report ([`reports`]). Beside each report's
//! serde form (its JSON), so that every front end (the command, the Python package) prints
//! the same text.

pub mod headlines;
pub mod reports;

/// A right-aligned text table with a header row.
pub struct Table {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
    /// Columns aligned left (text), by index.
    left: Vec<usize>,
}

impl Table {
    /// A table with these column names and no rows.
    pub fn new(header: Vec<String>) -> Self {
        Self { header, rows: Vec::new(), left: Vec::new() }
    }

    /// Aligns these columns to the left (for text).
    pub fn left_align(mut self, columns: &[usize]) -> Self {
        self.left = columns.to_vec();
        self
    }

    /// Appends a row (cells in column order).
    pub fn row(&mut self, cells: Vec<String>) {
        self.rows.push(cells);
    }

    /// Renders the table; a row shorter than the header (e.g. a failure message after the
    /// first cell) lets its last cell run on unaligned.
    pub fn render(&self) -> String {
        let n = self.header.len();
        let mut width: Vec<usize> = self.header.iter().map(|h| h.chars().count()).collect();
        for r in self.rows.iter().filter(|r| r.len() == n) {
            for (w, c) in width.iter_mut().zip(r) {
                *w = (*w).max(c.chars().count());
            }
        }
        let line = |cells: &[String]| {
            let mut s = String::new();
            for (i, c) in cells.iter().enumerate() {
                if i > 0 {
                    s.push_str("  ");
                }
                if self.left.contains(&i) {
                    s.push_str(&format!("{c:<w$}", w = width[i.min(n - 1)]));
                } else if cells.len() == n || i + 1 < cells.len() {
                    s.push_str(&format!("{c:>w$}", w = width[i.min(n - 1)]));
                } else {
                    s.push_str(c);
                }
            }
            s.trim_end().to_string()
        };
        let mut out = line(&self.header);
        out.push('\n');
        for r in &self.rows {
            out.push_str(&line(r));
            out.push('\n');
        }
        out
    }
}

/// A number with `sig` significant digits, plain when of a readable size, else scientific.
pub fn num(x: f64, sig: usize) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == 0.0 {
        return "0".to_string();
    }
    let mag = x.abs().log10().floor() as i32;
    if (-3..6).contains(&mag) {
        let decimals = (sig as i32 - 1 - mag).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.prec$e}", prec = sig.saturating_sub(1))
    }
}

/// Fixed decimals, without a minus sign on a value that rounds to zero.
pub fn fixed(x: f64, decimals: usize) -> String {
    let s = format!("{x:.decimals$}");
    match s.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => s,
    }
}

/// An effector value in its file unit, with the decimals that unit deserves.
pub fn effector_value(unit: &str, x: f64) -> String {
    let decimals = match unit {
        "rpm" => 1,
        "rad_per_s" | "N" => 2,
        "deg" => 3,
        "m" => 4,
        _ => 5,
    };
    fixed(x, decimals)
}

/// A speed as given (shortest exact spelling: 0, 2.5, 10).
pub fn speed(x: f64) -> String {
    format!("{x}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers() {
        assert_eq!(num(1234.5678, 4), "1235");
        assert_eq!(num(0.012345, 3), "0.0123");
        assert_eq!(num(1.5e-7, 3), "1.50e-7");
        assert_eq!(num(0.0, 3), "0");
        assert_eq!(fixed(-0.0001, 3), "0.000");
        assert_eq!(fixed(-0.01, 2), "-0.01");
        assert_eq!(effector_value("rpm", 5189.73), "5189.7");
    }

    #[test]
    fn table_aligns_and_lets_messages_run() {
        let mut t = Table::new(vec!["a".into(), "bb".into(), "c".into()]);
        t.row(vec!["1".into(), "22222".into(), "3".into()]);
        t.row(vec!["3".into(), "untrimmable: long reason".into()]);
        assert_eq!(t.render(), "a     bb  c\n1  22222  3\n3  untrimmable: long reason\n");
    }
}
