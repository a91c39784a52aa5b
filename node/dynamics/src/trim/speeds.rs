//! The airspeeds of a trim sweep (the x axis of the paper's power-versus-speed curves,
//! Figure 15), written `START:END:STEP` (END included), one value, or a comma list.

/// Why a speed list is not one.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SpeedsError {
    /// A value that does not parse (the text given).
    #[error("`{0}` is not a number")]
    NotANumber(String),
    /// A speed that is infinite or NaN.
    #[error("{0} is not a finite speed")]
    NotFinite(f64),
    /// A negative speed, m/s.
    #[error("speed {0} m/s is negative")]
    Negative(f64),
    /// A `:` form that is not `START:END:STEP`.
    #[error("`{0}`: a range is START:END:STEP, e.g. 0:60:5")]
    NotARange(String),
    /// A range whose step is not positive.
    #[error("`{0}`: the step must be > 0")]
    Step(String),
    /// A range that ends below its start.
    #[error("`{text}`: the end {end} is below the start {start}")]
    Backwards {
        /// The range as given.
        text: String,
        /// Its start, m/s.
        start: f64,
        /// Its end, m/s.
        end: f64,
    },
    /// A range of more speeds than a sweep takes.
    #[error("`{text}`: {count} speeds is too many")]
    TooMany {
        /// The range as given.
        text: String,
        /// How many speeds it makes.
        count: usize,
    },
    /// An empty list.
    #[error("no speed given")]
    Empty,
}

/// Most speeds one list may give.
pub const MAX_SPEEDS: usize = 100_000;

/// Speeds from `a:b:step` (inclusive of b), a single value, or a comma list; each finite and
/// ≥ 0, m/s.
pub fn parse_speeds(text: &str) -> Result<Vec<f64>, SpeedsError> {
    let parse = |s: &str| s.trim().parse::<f64>().map_err(|_| SpeedsError::NotANumber(s.trim().to_string()));
    let number = |s: &str| -> Result<f64, SpeedsError> {
        let v = parse(s)?;
        if !v.is_finite() {
            return Err(SpeedsError::NotFinite(v));
        }
        if v < 0.0 {
            return Err(SpeedsError::Negative(v));
        }
        Ok(v)
    };
    let speeds = if text.contains(':') {
        let parts: Vec<&str> = text.split(':').collect();
        if parts.len() != 3 {
            return Err(SpeedsError::NotARange(text.to_string()));
        }
        let (a, b) = (number(parts[0])?, number(parts[1])?);
        let step = parse(parts[2])?;
        if !(step.is_finite() && step > 0.0) {
            return Err(SpeedsError::Step(text.to_string()));
        }
        if b < a {
            return Err(SpeedsError::Backwards { text: text.to_string(), start: a, end: b });
        }
        let n = ((b - a) / step + 1e-9).floor() as usize;
        if n > MAX_SPEEDS {
            return Err(SpeedsError::TooMany { text: text.to_string(), count: n });
        }
        (0..=n).map(|i| a + i as f64 * step).collect()
    } else {
        text.split(',').map(number).collect::<Result<Vec<f64>, _>>()?
    };
    if speeds.is_empty() {
        return Err(SpeedsError::Empty);
    }
    Ok(speeds)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn speeds() {
        assert_eq!(parse_speeds("0:10:5").unwrap(), vec![0.0, 5.0, 10.0]);
        assert_eq!(parse_speeds("0:0.3:0.1").unwrap().len(), 4);
        assert_eq!(parse_speeds("12").unwrap(), vec![12.0]);
        assert_eq!(parse_speeds("1, 2,4").unwrap(), vec![1.0, 2.0, 4.0]);
        assert!(parse_speeds("0:10").is_err());
        assert!(parse_speeds("0:10:0").is_err());
        assert!(parse_speeds("10:0:1").is_err());
        assert!(parse_speeds("-1").is_err());
        assert!(parse_speeds("a").is_err());
    }
}
