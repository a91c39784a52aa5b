//! Statistics of how each axis followed its commands over a whole session, in constant
//! memory: for a piloted session (keyboard, game controller), whose command changes at
//! nearly every step, one tracking row per stretch of constant command
//! ([`super::tracking::CommandReport`]) would be one row per input change (a 12 s flight
//! gave 18,423 rows). The figures are the usual ones of handling-qualities tracking tasks
//! (ADS-33E-PRF's tracking error, Cooper-Harper tasks' "time within the desired band"):
//! RMS and largest error, and the share of time spent inside the response's band
//! ([`super::tracking::band`]).

use serde::Serialize;
use vtol_control::laws::{Axis, CommandScaling, Law};

use super::sample::{band, quantity, response, Sample};

/// One axis over the session, edge units ([`CommandScaling::edge_unit`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AxisStats {
    /// Axis name.
    pub axis: String,
    /// Law name.
    pub law: String,
    /// The quantity the law commands ("pitch attitude", "forward speed", ...).
    pub quantity: String,
    /// Unit of every figure ("deg", "deg/s", "m/s").
    pub unit: String,
    /// States with a command (after the first pilot input).
    pub samples: u64,
    /// Stretches of constant command (command changes + 1).
    pub commands: u64,
    /// Time covered, s.
    pub time_s: f64,
    /// Smallest and largest command.
    pub command_range: [f64; 2],
    /// Smallest and largest response.
    pub response_range: [f64; 2],
    /// RMS of response − command.
    pub rms_error: f64,
    /// Largest |response − command|.
    pub max_error: f64,
    /// Half-width of the band.
    pub band: f64,
    /// Time with |error| within the band, s.
    pub time_in_band_s: f64,
}

/// The running figures of one axis.
#[derive(Clone, Debug)]
pub struct AxisAccumulator {
    axis: Axis,
    law: Law,
    ai: usize,
    samples: u64,
    commands: u64,
    last: Option<(f64, f64)>,
    time_s: f64,
    in_band_s: f64,
    sum_sq: f64,
    max_err: f64,
    command: [f64; 2],
    response: [f64; 2],
}

impl AxisAccumulator {
    /// An empty accumulator of `axis` flown under `law`.
    pub fn new(axis: Axis, law: Law) -> AxisAccumulator {
        let ai = Axis::ALL.iter().position(|&a| a == axis).unwrap_or(0);
        AxisAccumulator {
            axis,
            law,
            ai,
            samples: 0,
            commands: 0,
            last: None,
            time_s: 0.0,
            in_band_s: 0.0,
            sum_sq: 0.0,
            max_err: 0.0,
            command: [f64::INFINITY, f64::NEG_INFINITY],
            response: [f64::INFINITY, f64::NEG_INFINITY],
        }
    }

    /// Adds the next sample (in time order); one without a command (NaN) is skipped.
    pub fn push(&mut self, s: &Sample) {
        if s.laws.is_some_and(|l| l.of(self.axis) != self.law) {
            // Flown under a law engaged in flight: other units, not this law's figures.
            return;
        }
        let c = s.command[self.ai];
        let r = response(s, self.axis, self.law);
        if !c.is_finite() || !r.is_finite() {
            return;
        }
        let err = r - c;
        let inside = err.abs() <= band(self.law);
        match self.last {
            Some((t, prev)) => {
                // Each interval is counted with the state at its end.
                let dt = (s.t - t).max(0.0);
                self.time_s += dt;
                if inside {
                    self.in_band_s += dt;
                }
                if prev.to_bits() != c.to_bits() {
                    self.commands += 1;
                }
            }
            None => self.commands = 1,
        }
        self.last = Some((s.t, c));
        self.samples += 1;
        self.sum_sq += err * err;
        self.max_err = self.max_err.max(err.abs());
        self.command = [self.command[0].min(c), self.command[1].max(c)];
        self.response = [self.response[0].min(r), self.response[1].max(r)];
    }

    /// The figures so far; `None` before any sample with a command (or for an axis the
    /// law does not command).
    pub fn stats(&self) -> Option<AxisStats> {
        if self.samples == 0 {
            return None;
        }
        let edge = |v: f64| CommandScaling::si_to_edge(self.law, v);
        Some(AxisStats {
            axis: self.axis.name().into(),
            law: self.law.name().into(),
            quantity: quantity(self.axis, self.law).into(),
            unit: CommandScaling::edge_unit(self.law).into(),
            samples: self.samples,
            commands: self.commands,
            time_s: self.time_s,
            command_range: self.command.map(edge),
            response_range: self.response.map(edge),
            rms_error: edge((self.sum_sq / self.samples as f64).sqrt()),
            max_error: edge(self.max_err),
            band: edge(band(self.law)),
            time_in_band_s: self.in_band_s,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stick_moving_every_step_gives_one_row_of_figures() {
        // The pitch command changes at every step (a stick springing back); θ lags by 0.5°.
        let mut acc = AxisAccumulator::new(Axis::Pitch, Law::Acah);
        let n = 2000;
        for k in 0..n {
            let t = k as f64 * 1e-3;
            let c = (-5.0 * (1.0 - t)).to_radians();
            let s = Sample { t, euler: [0.0, c - 0.5f64.to_radians(), 0.0], command: [c, 0.0, 0.0, 0.0], ..Default::default() };
            acc.push(&s);
        }
        let s = acc.stats().unwrap();
        assert_eq!((s.samples, s.commands), (n, n));
        assert!((s.rms_error - 0.5).abs() < 1e-9, "{s:?}");
        assert!((s.max_error - 0.5).abs() < 1e-9);
        assert!((s.time_s - 1.999).abs() < 1e-9 && (s.time_in_band_s - s.time_s).abs() < 1e-9, "{s:?}");
        assert!((s.command_range[0] + 5.0).abs() < 1e-9 && s.command_range[1] > 4.9 && s.response_range[0] < -5.4, "{s:?}");
        assert_eq!((s.unit.as_str(), s.quantity.as_str()), ("deg", "pitch attitude"));
        // An axis the law does not command (RCHH on pitch) has no figures.
        let mut none = AxisAccumulator::new(Axis::Pitch, Law::Rchh);
        none.push(&Sample { command: [0.0; 4], ..Default::default() });
        assert!(none.stats().is_none());
    }
}
