//! Effector time tables from CSV text (`vtol simulate --table`): a header naming any subset
//! of the effectors with their units, one row per time. Pure: the caller reads the file.

use super::inputs::InputProfile;
use crate::model::Effector;

/// An effector time table read from CSV: the columns it gives, in SI.
#[derive(Clone, Debug, PartialEq)]
pub struct EffectorTable {
    /// Times of the rows, s, strictly increasing.
    pub times_s: Vec<f64>,
    /// Effector index of each value column.
    pub columns: Vec<usize>,
    /// Per row, one SI value per column.
    pub values_si: Vec<Vec<f64>>,
}

impl EffectorTable {
    /// The table as a profile over every effector: the effectors it does not give keep
    /// `base` (SI, usually the trim inputs).
    pub fn to_profile(&self, base: &[f64]) -> InputProfile {
        let values_si = self
            .values_si
            .iter()
            .map(|row| {
                let mut all = base.to_vec();
                for (c, &e) in self.columns.iter().enumerate() {
                    all[e] = row[c];
                }
                all
            })
            .collect();
        InputProfile::Table { times_s: self.times_s.clone(), values_si }
    }
}

/// A problem in an effector table, at a 1-based line and column (field number).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("line {line}, column {column}: {message}")]
pub struct TableError {
    /// 1-based line.
    pub line: usize,
    /// 1-based field number.
    pub column: usize,
    /// What is wrong.
    pub message: String,
}

/// Parses an effector time table: a header `time_s,<effector>,…` naming any subset of the
/// effectors in any order, each either by its name (values in the file's unit) or as
/// `<name>_<unit>` with a unit its kind allows (`rotor_1_rpm`, `tilt_rad`); then one row
/// per time, strictly increasing. Blank lines and lines starting with `#` are skipped.
pub fn parse_effector_table(text: &str, effectors: &[Effector]) -> Result<EffectorTable, TableError> {
    let err = |line, column, message: String| TableError { line, column, message };
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.trim())).filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let Some((hline, header)) = lines.next() else {
        return Err(err(1, 1, "the table is empty: expected a header `time_s,<effector>,...`".into()));
    };
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    if names[0] != "time_s" {
        return Err(err(hline, 1, format!("the first column must be `time_s`, got `{}`", names[0])));
    }
    let mut columns = Vec::new();
    let mut scales = Vec::new();
    for (c, name) in names.iter().enumerate().skip(1) {
        let Some((e, scale)) = resolve_column(name, effectors) else {
            let known: Vec<String> = effectors.iter().map(|e| format!("{}_{}", e.name, e.unit)).collect();
            return Err(err(
                hline,
                c + 1,
                format!("`{name}` names no effector (expected <effector> or <effector>_<unit>, e.g. {})", known.join(", ")),
            ));
        };
        if let Some(first) = columns.iter().position(|&x| x == e) {
            return Err(err(hline, c + 1, format!("effector `{}` is given twice (also column {})", effectors[e].name, first + 2)));
        }
        columns.push(e);
        scales.push(scale);
    }
    if columns.is_empty() {
        return Err(err(hline, 2, "the header names no effector column after `time_s`".into()));
    }
    let mut times_s: Vec<f64> = Vec::new();
    let mut values_si = Vec::new();
    for (line, row) in lines {
        let fields: Vec<&str> = row.split(',').map(str::trim).collect();
        if fields.len() != names.len() {
            return Err(err(
                line,
                fields.len().min(names.len()) + 1,
                format!("expected {} fields as in the header, got {}", names.len(), fields.len()),
            ));
        }
        let mut numbers = Vec::with_capacity(fields.len());
        for (c, f) in fields.iter().enumerate() {
            let v: f64 = f.parse().map_err(|_| err(line, c + 1, format!("`{f}` is not a number")))?;
            if !v.is_finite() {
                return Err(err(line, c + 1, format!("{v} is not a finite number")));
            }
            numbers.push(v);
        }
        let t = numbers[0];
        if let Some(&prev) = times_s.last() {
            if t <= prev {
                return Err(err(line, 1, format!("time {t} s does not increase (previous row {prev} s)")));
            }
        }
        times_s.push(t);
        values_si.push(numbers[1..].iter().zip(&scales).map(|(v, s)| v * s).collect());
    }
    if times_s.is_empty() {
        return Err(err(hline, 1, "the table has a header but no rows".into()));
    }
    Ok(EffectorTable { times_s, columns, values_si })
}

/// Effector index and SI scale of a header field.
fn resolve_column(name: &str, effectors: &[Effector]) -> Option<(usize, f64)> {
    if let Some(i) = effectors.iter().position(|e| e.name == name) {
        return Some((i, effectors[i].scale));
    }
    effectors.iter().enumerate().find_map(|(i, e)| {
        let unit = name.strip_prefix(e.name.as_str())?.strip_prefix('_')?;
        crate::description::unit_scale(e.kind, unit).map(|s| (i, s))
    })
}
