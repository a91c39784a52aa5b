//! What the monitor makes of the states it receives: how each response followed its command
//! (the paper's Figure 25 criteria: settled in its band within [`SETTLE_LIMIT_S`]), how far
//! the aircraft drifted after an effector failure, and a bounded log of samples for the
//! report and the plot; pure functions ([`track_axis`], [`failure_deviation`]), no bus.

use std::collections::{BTreeMap, VecDeque};

use serde::Serialize;
use vtol_control::laws::{Axis, CommandScaling, Law, LawSelection};

pub use super::sample::{band, quantity, response, Sample};
use super::stats::{AxisAccumulator, AxisStats};

/// Longest time a response may take to enter its band, s.
pub const SETTLE_LIMIT_S: f64 = 3.0;

/// How long the position is watched after an effector failure, s.
pub const FAILURE_WINDOW_S: f64 = 10.0;

/// How one response followed one command (a stretch of constant command on one axis).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CommandReport {
    /// Axis name.
    pub axis: String,
    /// Law name.
    pub law: String,
    /// Unit of `command` and the errors ("deg", "deg/s", "m/s").
    pub unit: String,
    /// When the command started and ended (the next command, or the end), s.
    pub from_s: f64,
    /// End of the stretch, s.
    pub to_s: f64,
    /// The command, edge units.
    pub command: f64,
    /// Half-width of the band, edge units.
    pub band: f64,
    /// Time after the command from which the response stayed in its band to the end of the
    /// stretch, s (`None`: never settled).
    pub settled_after_s: Option<f64>,
    /// Mean error over the last second of the stretch (steady-state error), edge units.
    pub steady_state_error: f64,
    /// Largest |error| after [`SETTLE_LIMIT_S`], edge units.
    pub max_error_after_limit: f64,
    /// Settled within [`SETTLE_LIMIT_S`] and stayed in the band.
    pub pass: bool,
}

/// Splits the samples of `axis` into stretches of constant command and reports each.
/// Stretches shorter than [`SETTLE_LIMIT_S`] are reported but cannot fail on settling.
pub fn track_axis(samples: &[Sample], axis: Axis, law: Law) -> Vec<CommandReport> {
    let mut t = AxisTracker::new(axis, law);
    for s in samples {
        t.push(s);
    }
    t.finish()
}

/// [`track_axis`] one sample at a time, keeping only the last second of the current
/// stretch (for its steady-state error): a session's memory does not grow with its length.
#[derive(Clone, Debug)]
pub struct AxisTracker {
    axis: Axis,
    /// The session's law of the axis, and the law in force (a pilot may engage another).
    session_law: Law,
    law: Law,
    ai: usize,
    stretch: Option<Stretch>,
    reports: Vec<CommandReport>,
}

/// The running figures of one stretch of constant command.
#[derive(Clone, Debug)]
struct Stretch {
    command: f64,
    from: f64,
    to: f64,
    /// Some sample was out of the band; the last one was.
    any_out: bool,
    last_out: bool,
    /// Time of the sample after the last one out of the band.
    back_in_t: f64,
    /// (t, error) of the last second.
    tail: VecDeque<(f64, f64)>,
    max_after: f64,
}

impl AxisTracker {
    /// An empty tracker of `axis` flown under `law`.
    pub fn new(axis: Axis, law: Law) -> AxisTracker {
        let ai = Axis::ALL.iter().position(|&a| a == axis).unwrap_or(0);
        AxisTracker { axis, session_law: law, law, ai, stretch: None, reports: Vec::new() }
    }

    /// Adds the next sample (in time order).
    pub fn push(&mut self, x: &Sample) {
        let c = x.command[self.ai];
        let law = x.laws.map_or(self.session_law, |l| l.of(self.axis));
        if law != self.law || self.stretch.as_ref().is_some_and(|s| s.command.to_bits() != c.to_bits()) {
            // A law engaged in flight ends the stretch too: its command has other units.
            self.close();
            self.law = law;
        }
        let (axis, law, b) = (self.axis, self.law, band(self.law));
        let s = self.stretch.get_or_insert_with(|| Stretch {
            command: c,
            from: x.t,
            to: x.t,
            any_out: false,
            last_out: false,
            back_in_t: x.t,
            tail: VecDeque::new(),
            max_after: 0.0,
        });
        let err = response(x, axis, law) - c;
        s.to = x.t;
        if !err.is_finite() {
            // Not measured at this sample (`pac` below the pusher's speeds): neither in nor out.
            return;
        }
        if err.abs() > b {
            (s.any_out, s.last_out) = (true, true);
        } else if s.last_out {
            (s.last_out, s.back_in_t) = (false, x.t);
        }
        while s.tail.front().is_some_and(|&(t, _)| t < x.t - 1.0) {
            s.tail.pop_front();
        }
        s.tail.push_back((x.t, err));
        if x.t - s.from >= SETTLE_LIMIT_S {
            s.max_after = s.max_after.max(err.abs());
        }
    }

    fn close(&mut self) {
        let Some(s) = self.stretch.take() else { return };
        if !s.command.is_finite() {
            return;
        }
        let settled_after_s = match (s.any_out, s.last_out) {
            (false, _) => Some(0.0),
            (true, true) => None,
            (true, false) => Some(s.back_in_t - s.from),
        };
        let steady = s.tail.iter().map(|&(_, e)| e).sum::<f64>() / s.tail.len().max(1) as f64;
        let long_enough = s.to - s.from >= SETTLE_LIMIT_S;
        let pass = !long_enough || settled_after_s.is_some_and(|t| t <= SETTLE_LIMIT_S);
        let edge = |v: f64| CommandScaling::si_to_edge(self.law, v);
        self.reports.push(CommandReport {
            axis: self.axis.name().into(),
            law: self.law.name().into(),
            unit: CommandScaling::edge_unit(self.law).into(),
            from_s: s.from,
            to_s: s.to,
            command: edge(s.command),
            band: edge(band(self.law)),
            settled_after_s,
            steady_state_error: edge(steady),
            max_error_after_limit: edge(s.max_after),
            pass,
        });
    }

    /// The reports so far, the current stretch ended at its last sample.
    pub fn reports(&self) -> Vec<CommandReport> {
        let mut t = self.clone();
        t.close();
        t.reports
    }

    /// Every report, the last stretch ended at its last sample.
    pub fn finish(mut self) -> Vec<CommandReport> {
        self.close();
        self.reports
    }

    /// Samples held (the last second of the current stretch).
    pub fn retained(&self) -> usize {
        self.stretch.as_ref().map_or(0, |s| s.tail.len())
    }
}

/// Position deviation after a failure: the largest distance from the position at `at_s`
/// over the following `window_s`, m (horizontal, and 3-D).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FailureReport {
    /// Effector name.
    pub effector: String,
    /// When it failed, s.
    pub at_s: f64,
    /// Window observed, s (shorter than asked when the session ended first).
    pub window_s: f64,
    /// Largest horizontal distance from the position at failure, m.
    pub max_horizontal_m: f64,
    /// Largest 3-D distance, m.
    pub max_distance_m: f64,
}

/// See [`FailureReport`].
pub fn failure_deviation(samples: &[Sample], effector: &str, at_s: f64, window_s: f64) -> Option<FailureReport> {
    let mut w = FailureWatch::new(effector, at_s, window_s);
    for s in samples {
        w.push(s);
    }
    w.report()
}

/// [`failure_deviation`] one sample at a time.
#[derive(Clone, Debug)]
pub struct FailureWatch {
    effector: String,
    at_s: f64,
    window_s: f64,
    /// Position at the failure (the first sample at or after `at_s`).
    p0: Option<[f64; 3]>,
    horizontal: f64,
    distance: f64,
    last_t: f64,
}

impl FailureWatch {
    /// Watches the aircraft's position from `at_s` on, over `window_s`.
    pub fn new(effector: &str, at_s: f64, window_s: f64) -> FailureWatch {
        FailureWatch { effector: effector.into(), at_s, window_s, p0: None, horizontal: 0.0, distance: 0.0, last_t: f64::NAN }
    }

    /// Adds the next sample (in time order).
    pub fn push(&mut self, s: &Sample) {
        self.last_t = s.t;
        if s.t < self.at_s || s.t > self.at_s + self.window_s {
            return;
        }
        let p0 = *self.p0.get_or_insert(s.position_ned);
        let dx = [s.position_ned[0] - p0[0], s.position_ned[1] - p0[1], s.position_ned[2] - p0[2]];
        self.horizontal = self.horizontal.max(dx[0].hypot(dx[1]));
        self.distance = self.distance.max((dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2]).sqrt());
    }

    /// The report, `None` when no sample reached `at_s`.
    pub fn report(&self) -> Option<FailureReport> {
        self.p0?;
        // The window actually observed (a session may end before `window_s` has passed).
        let seen_s = (self.last_t - self.at_s).min(self.window_s);
        Some(FailureReport {
            effector: self.effector.clone(),
            at_s: self.at_s,
            window_s: seen_s,
            max_horizontal_m: self.horizontal,
            max_distance_m: self.distance,
        })
    }
}

/// How long a received state waits for the pilot input of its step before it is final, s
/// of simulated time: in lockstep the pilot answers each state after it, in the other
/// pacings its input of a step may arrive a little after the state.
pub const PENDING_S: f64 = 1.0;

/// Samples kept for the plot: between this and twice as many, evenly spaced.
pub const PLOT_SAMPLES: usize = 3000;

/// Every state of a session reduced as it arrives to what the report needs: tracking per
/// axis, failure deviations, a hash of the state stream, evenly decimated samples for the
/// plot, the first and last sample. What it holds is bounded by [`PENDING_S`],
/// [`PLOT_SAMPLES`] and one second per axis, whatever the session's length (a launcher that
/// kept every state grew by about 200 bytes a step: 0.75 GB an hour at 1 kHz).
#[derive(Clone, Debug)]
pub struct SampleLog {
    pending: VecDeque<(u64, Sample)>,
    /// Pilot commands by step (and the laws they command, when not the session's), from
    /// the last one at or before the oldest pending state on.
    pilot_by_step: BTreeMap<u64, ([f64; 4], Option<LawSelection>)>,
    trackers: Vec<AxisTracker>,
    /// Whether `trackers` run (a row per stretch of constant command), or only `stats`.
    rows: bool,
    stats: Vec<AxisAccumulator>,
    watches: Vec<FailureWatch>,
    plot: Vec<Sample>,
    plot_stride: u64,
    first: Option<Sample>,
    last: Option<Sample>,
    finals: u64,
    hash: u64,
}

impl SampleLog {
    /// An empty log tracking every axis under `laws`.
    pub fn new(laws: LawSelection) -> SampleLog {
        SampleLog {
            pending: VecDeque::new(),
            pilot_by_step: BTreeMap::new(),
            trackers: Axis::ALL.iter().map(|&a| AxisTracker::new(a, laws.of(a))).collect(),
            rows: true,
            stats: Axis::ALL.iter().map(|&a| AxisAccumulator::new(a, laws.of(a))).collect(),
            watches: Vec::new(),
            plot: Vec::new(),
            plot_stride: 1,
            first: None,
            last: None,
            finals: 0,
            // FNV-1a 64 over the bit patterns: cheap, stable, enough to compare two runs.
            hash: 0xcbf2_9ce4_8422_2325,
        }
    }

    /// Keeps only the statistics per axis ([`SampleLog::axis_stats`]), no row per stretch of
    /// constant command: for a pilot whose command changes at nearly every step.
    pub fn statistics_only(mut self) -> SampleLog {
        self.rows = false;
        self.trackers.clear();
        self
    }

    /// The pilot's commands (SI) from `step` on, under the session's laws.
    pub fn pilot(&mut self, step: u64, command: [f64; 4]) {
        self.pilot_by_step.insert(step, (command, None));
    }

    /// The pilot's commands (SI) from `step` on, under `laws` (`None`: the session's).
    pub fn pilot_under(&mut self, step: u64, command: [f64; 4], laws: Option<LawSelection>) {
        self.pilot_by_step.insert(step, (command, laws));
    }

    /// Watches the position after a failure of `effector` at `at_s` (samples already final
    /// are not seen again: the status of a failure arrives within a step or two, well
    /// inside [`PENDING_S`]).
    pub fn failure(&mut self, effector: &str, at_s: f64, window_s: f64) {
        self.watches.push(FailureWatch::new(effector, at_s, window_s));
    }

    /// Adds the state of `step` (later than the last one); states older than [`PENDING_S`]
    /// become final.
    pub fn state(&mut self, step: u64, sample: Sample) {
        let (command, laws) = self.command_at(step).unwrap_or(([f64::NAN; 4], None));
        let s = Sample { command, laws, ..sample };
        self.first.get_or_insert(s);
        self.last = Some(s);
        self.pending.push_back((step, s));
        while self.pending.front().is_some_and(|(_, p)| p.t < s.t - PENDING_S) {
            self.finalize_oldest();
        }
    }

    fn command_at(&self, step: u64) -> Option<([f64; 4], Option<LawSelection>)> {
        self.pilot_by_step.range(..=step).next_back().map(|(_, c)| *c)
    }

    fn finalize_oldest(&mut self) {
        let Some((step, mut s)) = self.pending.pop_front() else { return };
        if let Some((c, laws)) = self.command_at(step) {
            (s.command, s.laws) = (c, laws);
        }
        // Only the command in force at this step is needed from now on.
        while let Some(second) = self.pilot_by_step.keys().nth(1) {
            if *second > step {
                break;
            }
            self.pilot_by_step.pop_first();
        }
        for v in s.euler.iter().chain(&s.rates).chain(&s.velocity_ned).chain(&s.position_ned).chain([&s.t]) {
            for b in v.to_bits().to_le_bytes() {
                self.hash ^= b as u64;
                self.hash = self.hash.wrapping_mul(0x0100_0000_01b3);
            }
        }
        for t in &mut self.trackers {
            t.push(&s);
        }
        for a in &mut self.stats {
            a.push(&s);
        }
        for w in &mut self.watches {
            w.push(&s);
        }
        if self.finals.is_multiple_of(self.plot_stride) {
            self.plot.push(s);
            if self.plot.len() >= 2 * PLOT_SAMPLES {
                let mut k = 0;
                self.plot.retain(|_| {
                    k += 1;
                    k % 2 == 1
                });
                self.plot_stride *= 2;
            }
        }
        self.finals += 1;
    }

    /// Makes every pending state final (the pilot inputs of every step are in): call once
    /// the session has ended, before reporting.
    pub fn settle(&mut self) {
        while !self.pending.is_empty() {
            self.finalize_oldest();
        }
    }

    /// States received.
    pub fn len(&self) -> u64 {
        self.finals + self.pending.len() as u64
    }

    /// No state received.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The first state received, with its command as it arrived.
    pub fn first(&self) -> Option<&Sample> {
        self.first.as_ref()
    }

    /// The last state received.
    pub fn last(&self) -> Option<&Sample> {
        self.last.as_ref()
    }

    /// Hash of every final state (position, velocity, attitude, rates, time; bit
    /// patterns), hex: equal hashes = bit-identical state streams.
    pub fn state_hash(&self) -> String {
        format!("{:016x}", self.hash)
    }

    /// Every command of every axis, tracked over the final states.
    pub fn tracking(&self) -> Vec<CommandReport> {
        self.trackers.iter().flat_map(AxisTracker::reports).collect()
    }

    /// The figures of every commanded axis over the final states.
    pub fn axis_stats(&self) -> Vec<AxisStats> {
        self.stats.iter().filter_map(AxisAccumulator::stats).collect()
    }

    /// Whether a row per stretch of constant command is kept ([`SampleLog::statistics_only`]).
    pub fn keeps_rows(&self) -> bool {
        self.rows
    }

    /// The failures watched.
    pub fn failure_reports(&self) -> Vec<FailureReport> {
        self.watches.iter().filter_map(FailureWatch::report).collect()
    }

    /// Final states evenly spaced, for a plot.
    pub fn plot_samples(&self) -> &[Sample] {
        &self.plot
    }

    /// Samples held in memory: pending, for the plot, and the trackers' last seconds.
    pub fn retained(&self) -> usize {
        self.pending.len() + self.plot.len() + self.trackers.iter().map(AxisTracker::retained).sum::<usize>() + self.pilot_by_step.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn first_order(t: f64, t0: f64, target: f64, tau: f64) -> f64 {
        if t < t0 {
            0.0
        } else {
            target * (1.0 - (-(t - t0) / tau).exp())
        }
    }

    #[test]
    fn settling_time_of_a_first_order_response() {
        // θ follows a −5° command with τ = 0.5 s: |e| = 5 e^(−t/τ) < 1° after τ ln 5 = 0.80 s.
        let cmd = (-5f64).to_radians();
        let samples: Vec<Sample> = (0..8000)
            .map(|k| {
                let t = k as f64 * 1e-3;
                let c = if t >= 1.0 { cmd } else { 0.0 };
                Sample { t, euler: [0.0, first_order(t, 1.0, cmd, 0.5), 0.0], command: [c, 0.0, 0.0, 0.0], ..Default::default() }
            })
            .collect();
        let r = track_axis(&samples, Axis::Pitch, Law::Acah);
        assert_eq!(r.len(), 2);
        assert_eq!(r[0].settled_after_s, Some(0.0));
        let t = r[1].settled_after_s.unwrap();
        assert!((t - 0.5 * 5f64.ln()).abs() < 2e-3, "{t}");
        assert!(r[1].pass && r[1].steady_state_error.abs() < 1e-3);
        assert_eq!(r[1].unit, "deg");
        assert!((r[1].command + 5.0).abs() < 1e-12);
        // Too slow (τ = 2 s: 3.2 s to settle) fails.
        let slow: Vec<Sample> = samples.iter().map(|s| Sample { euler: [0.0, first_order(s.t, 1.0, cmd, 2.0), 0.0], ..*s }).collect();
        assert!(!track_axis(&slow, Axis::Pitch, Law::Acah)[1].pass);
    }

    /// A pitch command stepping every 7 s, θ following it with τ = 0.5 s (too slow after
    /// 100 s: τ = 2 s), a failure at 50 s; states at 1 kHz.
    fn session_samples(n: usize) -> Vec<(u64, Sample)> {
        let dt = 1e-3;
        (0..n as u64)
            .map(|k| {
                let t = k as f64 * dt;
                let stretch = (t / 7.0).floor();
                let c = (if (stretch as u64).is_multiple_of(2) { -5f64 } else { 3.0 }).to_radians();
                let prev = (if (stretch as u64).is_multiple_of(2) { 3f64 } else { -5.0 }).to_radians();
                let tau = if t > 100.0 { 2.0 } else { 0.5 };
                let theta = c + (prev - c) * (-(t - 7.0 * stretch) / tau).exp();
                let x = if t >= 50.0 { (t - 50.0).min(3.0) } else { 0.0 };
                let s = Sample {
                    t,
                    euler: [0.0, theta, 0.0],
                    position_ned: [x, 0.0, -50.0],
                    command: [c, 0.0, 0.0, 0.0],
                    ..Default::default()
                };
                (k, s)
            })
            .collect()
    }

    #[test]
    fn the_sample_log_reports_what_the_whole_stream_gives_and_holds_a_bounded_number_of_samples() {
        let n = 300_000;
        let samples = session_samples(n);
        let mut log = SampleLog::new(LawSelection::default());
        let mut most = 0;
        for (k, s) in &samples {
            // Lockstep order: the pilot input of a step follows its state.
            log.state(*k, Sample { command: [f64::NAN; 4], ..*s });
            log.pilot(*k, s.command);
            if *k == 50_000 {
                log.failure("lift_3", 50.0, FAILURE_WINDOW_S);
            }
            most = most.max(log.retained());
        }
        log.settle();
        // Pending (1 s), the plot, one second per axis, the pilot inputs of the pending steps.
        let bound = 1001 + 2 * PLOT_SAMPLES + 4 * 1001 + 1002;
        assert!(most <= bound, "held {most} samples of {n}, more than {bound}");
        let whole: Vec<Sample> = samples.iter().map(|(_, s)| *s).collect();
        let laws = LawSelection::default();
        let expected: Vec<CommandReport> = Axis::ALL.iter().flat_map(|&a| track_axis(&whole, a, laws.of(a))).collect();
        let got = log.tracking();
        assert_eq!(got, expected);
        assert!(got.iter().any(|r| !r.pass) && got.iter().any(|r| r.pass), "both outcomes are exercised");
        assert_eq!(log.failure_reports(), vec![failure_deviation(&whole, "lift_3", 50.0, FAILURE_WINDOW_S).unwrap()]);
        assert_eq!(log.len(), n as u64);
        let plot = log.plot_samples();
        assert!(plot.len() >= PLOT_SAMPLES && plot.len() < 2 * PLOT_SAMPLES, "{}", plot.len());
        assert!(plot.windows(2).all(|w| ((w[1].t - w[0].t) - (plot[1].t - plot[0].t)).abs() < 1e-9), "evenly spaced");
        // The hash sees every bit of every state.
        let mut other = SampleLog::new(laws);
        for (i, (k, s)) in samples.iter().enumerate() {
            let s = if i == n / 2 { Sample { t: f64::from_bits(s.t.to_bits() ^ 1), ..*s } } else { *s };
            other.state(*k, s);
        }
        other.settle();
        assert_ne!(other.state_hash(), log.state_hash());
    }

    #[test]
    fn failure_deviation_is_the_largest_distance_in_the_window() {
        let samples: Vec<Sample> = (0..200)
            .map(|k| {
                let t = k as f64 * 0.1;
                let x = if t >= 5.0 { (t - 5.0).min(3.0) } else { 0.0 };
                Sample { t, position_ned: [x, 0.0, -50.0 + 0.5 * x], ..Default::default() }
            })
            .collect();
        let r = failure_deviation(&samples, "lift_3", 5.0, 2.0).unwrap();
        assert!((r.max_horizontal_m - 2.0).abs() < 1e-9);
        assert!((r.max_distance_m - (4.0f64 + 1.0).sqrt()).abs() < 1e-9);
    }

    /// A law engaged in flight ends the stretch: the rows after it are the new law's, in its
    /// units; the attitude is measured about the datum.
    #[test]
    fn a_law_switch_starts_a_row_of_the_new_law_and_attitudes_are_about_the_datum() {
        let att = LawSelection { pitch: Law::Att, ..LawSelection::default() };
        let datum = [0.0, 7.5f64.to_radians()];
        let samples: Vec<Sample> = (0..6000)
            .map(|k| {
                let t = k as f64 * 1e-3;
                let laws = (t >= 3.0).then_some(att);
                Sample { t, euler: [0.0, datum[1], 0.0], command: [0.0; 4], datum, laws, ..Default::default() }
            })
            .collect();
        let r = track_axis(&samples, Axis::Pitch, Law::Acah);
        assert_eq!(r.len(), 2, "{r:?}");
        assert_eq!((r[0].law.as_str(), r[0].unit.as_str(), r[0].to_s), ("acah", "deg", 2.999));
        assert_eq!((r[1].law.as_str(), r[1].unit.as_str(), r[1].from_s), ("att", "deg/s", 3.0));
        // The trim pitch held with the stick centred: no error about the datum.
        assert!(r.iter().all(|x| x.pass && x.steady_state_error.abs() < 1e-12), "{r:?}");
    }

    #[test]
    fn responses_of_the_laws() {
        let s = Sample { euler: [0.1, -0.05, 0.3], rates: [0.01, 0.02, 0.2], velocity_ned: [3.0, 1.0, -1.5], ..Default::default() };
        assert_eq!(response(&s, Axis::Pitch, Law::Acah), -0.05);
        assert_eq!(response(&s, Axis::Vertical, Law::Vrc), 1.5);
        let fwd = response(&s, Axis::Pitch, Law::Trc);
        let right = response(&s, Axis::Roll, Law::Trc);
        assert!((fwd.hypot(right) - 10f64.sqrt()).abs() < 1e-12);
        assert!(response(&s, Axis::Yaw, Law::Vrc).is_nan());
    }
}
