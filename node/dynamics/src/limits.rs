//! Practical and physical limits of the values a user gives (files, flags, `SimControl`),
//! and the checks that apply them. One place, so a value refused in a file is refused on the
//! bus too, and every refusal names the key, the value and the allowed range.
//!
//! A value that reaches a `Duration`, an allocation or a loop bound must be checked here
//! first: `Duration::from_secs_f64` panics above about 1.8e19 s, and a huge step count or
//! speed factor otherwise turns into a hang or a divergence instead of an error.

use std::time::Duration;

/// A value outside its allowed range.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{key} = {} is outside [{}, {}]{unit}", show(*value), show(*min), show(*max))]
pub struct OutOfRange {
    /// The key or flag that carried the value.
    pub key: String,
    /// The value given.
    pub value: f64,
    /// Lower bound (inclusive).
    pub min: f64,
    /// Upper bound (inclusive).
    pub max: f64,
    /// The unit, with its leading space (" s", " m/s"), or empty.
    pub unit: &'static str,
}

/// A number for a message: plain between 0.001 and 10^7, else in exponent form (Rust's
/// `{}` writes 1e300 as 301 digits).
pub fn show(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || (1e-3..1e7).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// An inclusive range with its unit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    /// Lower bound (inclusive).
    pub min: f64,
    /// Upper bound (inclusive).
    pub max: f64,
    /// With its leading space (" s"), or empty.
    pub unit: &'static str,
}

impl Range {
    /// A range `[min, max]` with its unit (leading space, or empty).
    pub const fn new(min: f64, max: f64, unit: &'static str) -> Self {
        Self { min, max, unit }
    }

    /// `value` if finite and in the range, else the error naming `key`.
    pub fn check(&self, key: &str, value: f64) -> Result<f64, OutOfRange> {
        if value.is_finite() && value >= self.min && value <= self.max {
            Ok(value)
        } else {
            Err(OutOfRange { key: key.to_string(), value, min: self.min, max: self.max, unit: self.unit })
        }
    }

    /// Like [`Range::check`], and 0 is also allowed (a "0: no limit" setting).
    pub fn check_or_zero(&self, key: &str, value: f64) -> Result<f64, OutOfRange> {
        if value == 0.0 {
            Ok(0.0)
        } else {
            self.check(key, value)
        }
    }

    /// Seconds in the range as a `Duration` (the range must lie within what a `Duration`
    /// holds, as every range below does).
    pub fn seconds(&self, key: &str, value: f64) -> Result<Duration, OutOfRange> {
        let s = self.check(key, value)?;
        Duration::try_from_secs_f64(s).map_err(|_| OutOfRange {
            key: key.to_string(),
            value,
            min: self.min,
            max: self.max,
            unit: self.unit,
        })
    }
}

/// One day: the longest wait, timeout or wall-clock limit a session or node accepts.
pub const DAY_S: f64 = 86_400.0;

/// Timeouts, waits and periods, s: from a microsecond to a day.
pub const TIMEOUT_S: Range = Range::new(1e-6, DAY_S, " s");
/// The fixed step, s. Below 1 µs a second of flight is a million steps of round-off; above
/// 0.1 s the rigid body and the rotor inflow (time constants of tens of ms) are not resolved.
pub const DT_S: Range = Range::new(1e-6, 0.1, " s");
/// Most steps of one run: a day at 1 kHz. `duration / dt` above it is a typo, not a plan.
pub const MAX_STEPS: u64 = 86_400_000;
/// Wall-clock speed factor of realtime pacing: a thousandth to a thousand times real time.
/// Outside it the pacer period of a 1 ms step leaves the range a clock can keep.
pub const REALTIME_FACTOR: Range = Range::new(1e-3, 1e3, "");
/// Health publication rate, Hz.
pub const HEALTH_HZ: Range = Range::new(1e-3, 1e4, " Hz");
/// Steady wind speed, each NED component, m/s: above the strongest gusts ever measured on
/// the ground (113 m/s, Barrow Island 1996).
pub const WIND_M_S: Range = Range::new(-150.0, 150.0, " m/s");
/// Trim airspeed, m/s: hover to well beyond any VTOL's cruise, below the speed of sound where
/// the incompressible aerodynamics of the models stop being valid.
pub const AIRSPEED_M_S: Range = Range::new(0.0, 300.0, " m/s");
/// Trim climb or descent rate, m/s.
pub const CLIMB_RATE_M_S: Range = Range::new(-100.0, 100.0, " m/s");
/// Flight-path angle of a trim, rad (±90°).
pub const FLIGHT_PATH_ANGLE_RAD: Range = Range::new(-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2, " rad");
/// Altitude, m: the standard atmosphere's range of validity (`atmosphere`: −1 km to 20 km).
pub const ALTITUDE_M: Range = Range::new(-1_000.0, 20_000.0, " m");
/// A heading or an angle given in radians: one turn either way.
pub const HEADING_RAD: Range = Range::new(-std::f64::consts::TAU, std::f64::consts::TAU, " rad");
/// The same in degrees, at the edges that take degrees.
pub const ANGLE_DEG: Range = Range::new(-360.0, 360.0, " deg");
/// Turn rate of a trim, deg/s.
pub const TURN_RATE_DEG_S: Range = Range::new(-360.0, 360.0, " deg/s");

/// Deepest receive queue, messages: each slot holds a message of up to a few kB.
pub const MAX_QUEUE_DEPTH: usize = 65_536;

/// The number of steps `duration_s / dt_s`, refused above [`MAX_STEPS`].
pub fn step_count(key: &str, duration_s: f64, dt_s: f64) -> Result<u64, OutOfRange> {
    let n = (duration_s / dt_s).round();
    if n.is_finite() && n >= 0.0 && n <= MAX_STEPS as f64 {
        Ok(n as u64)
    } else {
        Err(OutOfRange { key: key.to_string(), value: n, min: 0.0, max: MAX_STEPS as f64, unit: " steps" })
    }
}

/// `text` cut to `max` characters with an ellipsis and the full length: a value quoted in
/// an error message must not echo megabytes back.
pub fn truncate_quoted(text: &str, max: usize) -> String {
    let n = text.chars().count();
    if n <= max {
        text.to_string()
    } else {
        let head: String = text.chars().take(max).collect();
        format!("{head}… ({n} characters)")
    }
}

/// Longest quoted value kept whole in a message, characters.
pub const MAX_QUOTED_CHARS: usize = 64;

/// `message` with every value quoted in it (between `"` or `` ` ``) longer than
/// [`MAX_QUOTED_CHARS`] cut by [`truncate_quoted`], and the whole cut to a few kB: parser
/// and serde messages quote the offending value verbatim.
pub fn shorten_quoted_values(message: &str) -> String {
    let mut out = String::new();
    let mut rest = message;
    while let Some(start) = rest.find(['"', '`']) {
        let d = rest[start..].chars().next().unwrap_or('"');
        let after = &rest[start + 1..];
        let Some(len) = after.find(d) else { break };
        out.push_str(&rest[..=start]);
        out.push_str(&truncate_quoted(&after[..len], MAX_QUOTED_CHARS));
        out.push(d);
        rest = &after[len + 1..];
    }
    out.push_str(rest);
    truncate_quoted(&out, 16 * MAX_QUOTED_CHARS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_refuse_what_a_duration_cannot_hold_and_name_the_key() {
        for v in [1e300, -1.0, 0.0, f64::NAN, f64::INFINITY, 1e-300, DAY_S * 1.01] {
            let e = TIMEOUT_S.seconds("supervision.progress_s", v).unwrap_err();
            let m = e.to_string();
            assert!(m.starts_with("supervision.progress_s = "), "{m}");
            assert!(m.contains("outside [1e-6, 86400] s"), "{m}");
        }
        assert_eq!(TIMEOUT_S.seconds("k", 0.5).unwrap(), Duration::from_millis(500));
        assert_eq!(TIMEOUT_S.seconds("k", DAY_S).unwrap(), Duration::from_secs(86_400));
        assert_eq!(TIMEOUT_S.check_or_zero("k", 0.0).unwrap(), 0.0);
        assert!(TIMEOUT_S.check_or_zero("k", -1e-9).is_err());
        // Every range's bounds fit a Duration where seconds are meant.
        for r in [TIMEOUT_S, DT_S] {
            assert!(Duration::try_from_secs_f64(r.max).is_ok());
        }
    }

    #[test]
    fn step_counts_are_bounded() {
        assert_eq!(step_count("duration_s", 30.0, 1e-3).unwrap(), 30_000);
        let e = step_count("duration_s", 2.0, 1e-12).unwrap_err().to_string();
        assert!(e.contains("duration_s = 2e12 is outside [0, 8.64e7] steps"), "{e}");
        assert!(step_count("d", 1e300, 1e-3).is_err());
        assert!(step_count("d", f64::NAN, 1e-3).is_err());
    }

    #[test]
    fn long_quoted_values_are_cut() {
        let long = "x".repeat(10_000_000);
        let t = truncate_quoted(&long, 64);
        assert!(t.len() < 100, "{}", t.len());
        assert!(t.ends_with("(10000000 characters)"));
        assert_eq!(truncate_quoted("short", 64), "short");
        let m = shorten_quoted_values(&format!("invalid type: string \"{}\", expected f64", "y".repeat(1_000_000)));
        assert!(m.starts_with("invalid type: string \"yyy") && m.ends_with("(1000000 characters)\", expected f64"), "{m}");
        assert!(m.len() < 200);
        assert_eq!(shorten_quoted_values("unknown variant `x`, expected `a`"), "unknown variant `x`, expected `a`");
        assert!(shorten_quoted_values(&"z".repeat(100_000)).len() < 1200);
        // Cut at a character boundary.
        assert!(truncate_quoted(&"é".repeat(100), 3).starts_with("ééé…"));
    }
}
