//! Pacing decisions, pure: given the monotonic time, what the loop does next.
//!
//! `realtime` keeps absolute deadlines `t0 + k·dt` (no drift: the deadline of step k never
//! depends on when step k−1 happened to finish). After a stall the loop catches up by
//! running late steps back to back, up to [`RealtimePacer::max_catch_up`] steps behind; if
//! it is further behind, the schedule is moved forward and the dropped deadlines are
//! counted as skipped (simulated time is never skipped: every step integrates `dt`, so a
//! stall makes simulated time lag wall time by the skipped steps, and Health says so).
//! DESIGN.md: "realtime pacing should expect VM stalls of tens of milliseconds: count them,
//! never hide them".

use std::time::Duration;

/// The pacing mode: the contract's, one definition for the wire, files and flags.
pub use vtol_messages::Pacing;

/// What the realtime loop does at time `now`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tick {
    /// Nothing is due: wait until this monotonic time.
    WaitUntil(Duration),
    /// Run one step now; `lateness` is how far past its deadline it starts.
    Step { lateness: Duration },
}

/// Counters of a realtime run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PacingCounters {
    /// Steps that started after their deadline plus one period (the previous step overran).
    pub overruns: u64,
    /// Deadlines dropped after a stall longer than the catch-up bound.
    pub skipped: u64,
    /// Number of stalls that needed skipping.
    pub stalls: u64,
}

/// Absolute-deadline scheduler for `realtime` pacing.
#[derive(Clone, Debug)]
pub struct RealtimePacer {
    dt: Duration,
    /// Deadline of the next step (monotonic time).
    next: Duration,
    /// Largest number of whole periods the loop may be behind and still catch up.
    pub max_catch_up: u64,
    pub counters: PacingCounters,
}

impl RealtimePacer {
    /// First deadline at `start`.
    pub fn new(dt: Duration, start: Duration, max_catch_up: u64) -> Self {
        assert!(!dt.is_zero(), "dt must be positive");
        Self { dt, next: start, max_catch_up, counters: PacingCounters::default() }
    }

    pub fn dt(&self) -> Duration {
        self.dt
    }

    /// The deadline of the next step.
    pub fn next_deadline(&self) -> Duration {
        self.next
    }

    /// Restarts the schedule at `now` (after a pause, a pacing change or a lockstep wait).
    pub fn restart(&mut self, now: Duration) {
        self.next = now;
    }

    /// Changes the period (a realtime speed factor), restarting the schedule at `now`.
    pub fn set_period(&mut self, dt: Duration, now: Duration) {
        assert!(!dt.is_zero(), "dt must be positive");
        self.dt = dt;
        self.next = now;
    }

    /// Decides at `now`; a `Step` consumes the deadline.
    pub fn tick(&mut self, now: Duration) -> Tick {
        if now < self.next {
            return Tick::WaitUntil(self.next);
        }
        let mut late = now - self.next;
        let behind = (late.as_nanos() / self.dt.as_nanos()) as u64;
        if behind > self.max_catch_up {
            // Drop the deadlines beyond the bound: keep `max_catch_up` steps to catch up.
            let skip = behind - self.max_catch_up;
            self.next += self.dt * skip as u32;
            self.counters.skipped += skip;
            self.counters.stalls += 1;
            late = now - self.next;
        }
        if late >= self.dt {
            self.counters.overruns += 1;
        }
        self.next += self.dt;
        Tick::Step { lateness: late }
    }
}

/// A lateness histogram: exact percentiles up to its resolution (1 µs bins to 100 ms, one
/// overflow bin), no allocation after creation, cheap enough for every step.
#[derive(Clone, Debug)]
pub struct LatenessHistogram {
    bins: Vec<u64>,
    count: u64,
    max: Duration,
    sum_ns: u128,
}

const HIST_BINS: usize = 100_000;

impl Default for LatenessHistogram {
    fn default() -> Self {
        Self { bins: vec![0; HIST_BINS + 1], count: 0, max: Duration::ZERO, sum_ns: 0 }
    }
}

impl LatenessHistogram {
    pub fn record(&mut self, d: Duration) {
        let us = d.as_micros() as usize;
        self.bins[us.min(HIST_BINS)] += 1;
        self.count += 1;
        self.max = self.max.max(d);
        self.sum_ns += d.as_nanos();
    }

    pub fn count(&self) -> u64 {
        self.count
    }

    pub fn max(&self) -> Duration {
        self.max
    }

    pub fn mean(&self) -> Duration {
        if self.count == 0 {
            Duration::ZERO
        } else {
            Duration::from_nanos((self.sum_ns / self.count as u128) as u64)
        }
    }

    /// The q-quantile (0..=1), to the µs bin's upper edge; the max for the overflow bin.
    pub fn quantile(&self, q: f64) -> Duration {
        if self.count == 0 {
            return Duration::ZERO;
        }
        let target = ((q.clamp(0.0, 1.0) * self.count as f64).ceil() as u64).max(1);
        let mut seen = 0;
        for (i, &n) in self.bins.iter().enumerate() {
            seen += n;
            if seen >= target {
                return if i == HIST_BINS { self.max } else { Duration::from_micros(i as u64 + 1).min(self.max) };
            }
        }
        self.max
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MS: Duration = Duration::from_millis(1);

    fn us(n: u64) -> Duration {
        Duration::from_micros(n)
    }

    #[test]
    fn deadlines_are_absolute_and_do_not_drift() {
        let mut p = RealtimePacer::new(MS, Duration::ZERO, 10);
        // Each step starts 300 µs late: the next deadline is still k·dt.
        for k in 0..1000u64 {
            let now = MS * k as u32 + us(300);
            assert_eq!(p.tick(now), Tick::Step { lateness: us(300) });
            assert_eq!(p.next_deadline(), MS * (k as u32 + 1));
        }
        assert_eq!(p.counters, PacingCounters::default());
    }

    #[test]
    fn early_tick_waits_for_the_deadline() {
        let mut p = RealtimePacer::new(MS, MS * 5, 10);
        assert_eq!(p.tick(MS * 4), Tick::WaitUntil(MS * 5));
        assert_eq!(p.tick(MS * 5), Tick::Step { lateness: Duration::ZERO });
        assert_eq!(p.tick(MS * 5), Tick::WaitUntil(MS * 6));
    }

    #[test]
    fn short_stall_is_caught_up_and_counted_as_overruns() {
        let mut p = RealtimePacer::new(MS, Duration::ZERO, 10);
        assert!(matches!(p.tick(Duration::ZERO), Tick::Step { .. }));
        // A 5 ms stall: steps 1..=5 run back to back at t = 5.5 ms.
        let now = us(5_500);
        let mut steps = 0;
        while let Tick::Step { .. } = p.tick(now) {
            steps += 1;
            assert!(steps < 100);
        }
        assert_eq!(steps, 5, "steps 1..=5 are due at 5.5 ms");
        assert_eq!(p.counters.skipped, 0);
        assert_eq!(p.counters.overruns, 4, "steps 1..=4 start more than one period late");
        assert_eq!(p.next_deadline(), MS * 6);
    }

    #[test]
    fn long_stall_skips_beyond_the_bound_and_counts() {
        let mut p = RealtimePacer::new(MS, Duration::ZERO, 10);
        assert!(matches!(p.tick(Duration::ZERO), Tick::Step { .. }));
        // 50 ms stall: deadline of step 1 was 1 ms; 49 periods behind, 10 may be caught up.
        let now = MS * 50;
        let mut steps = 0;
        while let Tick::Step { .. } = p.tick(now) {
            steps += 1;
            assert!(steps < 100);
        }
        assert_eq!(p.counters.skipped, 39);
        assert_eq!(p.counters.stalls, 1);
        assert_eq!(steps, 11, "10 late steps plus the one due now");
        assert_eq!(p.next_deadline(), MS * 51);
    }

    #[test]
    fn histogram_quantiles() {
        let mut h = LatenessHistogram::default();
        for i in 0..100u64 {
            h.record(us(i));
        }
        assert_eq!(h.count(), 100);
        assert_eq!(h.quantile(0.5), us(50));
        assert_eq!(h.quantile(0.99), us(99).min(h.max()));
        assert_eq!(h.max(), us(99));
        h.record(Duration::from_secs(1));
        assert_eq!(h.quantile(1.0), Duration::from_secs(1));
    }
}
