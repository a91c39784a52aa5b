//! The effector demands of a session for its plot, in bounded memory: each effector's
//! demand as a fraction of its range, and which steps were saturated. A step is saturated
//! when an effector's demand sits on one of its limits (the allocation's redistributed
//! pseudo-inverse clamps it there: Durham, Bordignon & Beck, *Aircraft Control
//! Allocation*, 2017, §5.3), except a limit the effector was already on at the trim (a
//! pusher stopped in hover) and an effector that failed (the allocation leaves it out).

/// Demands kept for the plot: between this and twice as many, evenly spaced.
pub const PLOT_DEMANDS: usize = 2000;

/// One kept demand.
#[derive(Clone, Debug, PartialEq)]
pub struct EffectorSample {
    /// Simulation time, s.
    pub t: f64,
    /// Each effector's demand as a fraction of its range: 0 at its minimum, 1 at its maximum.
    pub fraction: Vec<f64>,
    /// Some step since the sample kept before this one was saturated.
    pub saturated: bool,
}

/// Every effector demand of a session reduced as it arrives (module doc).
#[derive(Clone, Debug, Default)]
pub struct EffectorLog {
    limits: Vec<(f64, f64)>,
    /// Per effector: on its minimum (-1) or maximum (+1) at the first demand, else 0.
    at_trim: Option<Vec<i8>>,
    excluded: Vec<bool>,
    plot: Vec<EffectorSample>,
    stride: u64,
    seen: u64,
    saturated_since_kept: bool,
    saturated_steps: u64,
    last_t: f64,
}

/// Which limit `v` is on (within 1e-6 of the range): -1, +1, or 0.
fn on_limit(v: f64, (lo, hi): (f64, f64)) -> i8 {
    let tol = 1e-6 * (hi - lo).abs().max(1e-12);
    if v <= lo + tol {
        -1
    } else if v >= hi - tol {
        1
    } else {
        0
    }
}

impl EffectorLog {
    /// An empty log of effectors with these limits (min, max), SI.
    pub fn new(limits: Vec<(f64, f64)>) -> EffectorLog {
        let n = limits.len();
        EffectorLog { limits, excluded: vec![false; n], stride: 1, last_t: f64::NEG_INFINITY, ..Default::default() }
    }

    /// Effector `i` failed: from now on its limits do not count.
    pub fn exclude(&mut self, i: usize) {
        if let Some(e) = self.excluded.get_mut(i) {
            *e = true;
        }
    }

    /// Adds the demand of the step at `t` (later than the last one; a repeat is skipped).
    pub fn push(&mut self, t: f64, values: &[f64]) {
        if t <= self.last_t {
            return;
        }
        self.last_t = t;
        let n = values.len().min(self.limits.len());
        // The first demand is the trim's: the limits it already sits on do not count.
        let limits = &self.limits;
        let trim = self.at_trim.get_or_insert_with(|| (0..n).map(|i| on_limit(values[i], limits[i])).collect());
        let saturated = (0..n).any(|i| {
            let side = on_limit(values[i], limits[i]);
            side != 0 && !self.excluded[i] && trim.get(i) != Some(&side)
        });
        self.saturated_steps += u64::from(saturated);
        self.saturated_since_kept |= saturated;
        if self.seen.is_multiple_of(self.stride) {
            let fraction = (0..n)
                .map(|i| {
                    let (lo, hi) = self.limits[i];
                    if hi > lo {
                        (values[i] - lo) / (hi - lo)
                    } else {
                        0.0
                    }
                })
                .collect();
            self.plot.push(EffectorSample { t, fraction, saturated: self.saturated_since_kept });
            self.saturated_since_kept = false;
            if self.plot.len() >= 2 * PLOT_DEMANDS {
                // Keep every other one; a dropped sample's saturation passes to the next kept.
                let old = std::mem::take(&mut self.plot);
                let mut carry = false;
                for (k, mut s) in old.into_iter().enumerate() {
                    if k % 2 == 0 {
                        s.saturated |= carry;
                        carry = false;
                        self.plot.push(s);
                    } else {
                        carry |= s.saturated;
                    }
                }
                self.saturated_since_kept |= carry;
                self.stride *= 2;
            }
        }
        self.seen += 1;
    }

    /// Steps with some effector saturated (module doc).
    pub fn saturated_steps(&self) -> u64 {
        self.saturated_steps
    }

    /// The kept demands, evenly spaced.
    pub fn plot_samples(&self) -> &[EffectorSample] {
        &self.plot
    }

    /// The intervals of simulation time with saturated steps, s: runs of kept samples that
    /// saw one, each from the sample before it (the steps it stands for) to the sample.
    pub fn saturated_intervals(&self) -> Vec<(f64, f64)> {
        let mut out: Vec<(f64, f64)> = Vec::new();
        for (k, s) in self.plot.iter().enumerate() {
            if !s.saturated {
                continue;
            }
            let from = if k == 0 { s.t } else { self.plot[k - 1].t };
            match out.last_mut() {
                Some(last) if last.1 >= from => last.1 = s.t,
                _ => out.push((from, s.t)),
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn saturation_counts_limits_left_at_trim_and_failed_effectors_out() {
        // Rotor 0..100 trimmed at 50, pusher 0..10 trimmed on its minimum.
        let mut log = EffectorLog::new(vec![(0.0, 100.0), (0.0, 10.0)]);
        for k in 0..100_000u64 {
            let t = k as f64 * 1e-3;
            let rotor = if (20_000..20_500).contains(&k) { 100.0 } else { 50.0 };
            log.push(t, &[rotor, 0.0]);
        }
        assert_eq!(log.saturated_steps(), 500);
        let plot = log.plot_samples();
        assert!(plot.len() >= PLOT_DEMANDS && plot.len() < 2 * PLOT_DEMANDS, "{}", plot.len());
        assert!((plot[0].fraction[0] - 0.5).abs() < 1e-12 && plot[0].fraction[1] == 0.0);
        let spans = log.saturated_intervals();
        assert_eq!(spans.len(), 1, "{spans:?}");
        assert!(spans[0].0 <= 20.0 && spans[0].1 >= 20.499 && spans[0].1 - spans[0].0 < 0.7, "{spans:?}");
        // A failed rotor stopped on its minimum is not saturated.
        log.exclude(0);
        log.push(100.0, &[0.0, 0.0]);
        assert_eq!(log.saturated_steps(), 500);
    }
}
