//! The command gate, pure: validates each incoming effector command, keeps the last valid
//! one, tracks its age and decides the failsafe. No I/O and no clock: times are passed in.
//!
//! Rules (bad input never crashes the node and loses nothing): a message is rejected,
//! and counted by [`RejectReason`], when its format version, type or size is wrong, a value
//! is not finite, its session id or aircraft hash is foreign, its effector count is not the
//! aircraft's, a value is outside the effector's limits, (lockstep) it is for another step
//! than the one the node waits for, or its sequence number is not newer than the last
//! accepted one of the same publisher and epoch ([`SequenceGate`]: a newer epoch, i.e. a
//! restarted publisher, is accepted from sequence 0). A rejected message changes nothing
//! but its counter: the last valid command stays held.
//!
//! Effector count: more entries than the aircraft has is `CountAboveCapacity`, fewer is
//! `InvalidValue` (finite but meaningless: the command would leave effectors undefined).

use std::time::Duration;

use vtol_messages::{EffectorCommand, Message, MessageKind, RejectReason, SequenceGate};

/// Rejection counters indexed by [`RejectReason`] code (the layout of `Health::rejected`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RejectCounts(pub [u64; vtol_messages::MAX_REJECT_REASONS]);

impl RejectCounts {
    pub fn add(&mut self, r: RejectReason) {
        self.0[r as usize] += 1;
    }

    pub fn get(&self, r: RejectReason) -> u64 {
        self.0[r as usize]
    }

    pub fn total(&self) -> u64 {
        self.0.iter().sum()
    }
}

/// What every accepted message must match.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Expect {
    pub session_id: u64,
    pub aircraft_hash: u64,
}

/// Checks a command against everything but the sequence number and the step.
pub fn check_command(expect: &Expect, c: &EffectorCommand, min: &[f64], max: &[f64]) -> Result<(), RejectReason> {
    c.validate()?;
    c.header.check_origin(MessageKind::EffectorCommand, expect.session_id, expect.aircraft_hash)?;
    let n = min.len();
    let count = c.effector_count as usize;
    if count > n {
        return Err(RejectReason::CountAboveCapacity);
    }
    if count < n {
        return Err(RejectReason::InvalidValue);
    }
    c.check_limits(min, max)
}

/// What to command when valid commands stop arriving: the contract's, one definition for
/// node and session files and flags.
pub use vtol_messages::Failsafe;

/// Outcome of offering one command to the gate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Offer {
    Accepted {
        /// The step the command belongs to.
        step: u64,
        /// It ended a failsafe (the node resynchronised).
        resync: bool,
        /// Lockstep: for a step already computed. Valid (it resets the timeout and ends a
        /// failsafe) but not held, so a duplicate answer cannot replace the command of the
        /// step being computed.
        late: bool,
    },
    Rejected(RejectReason),
}

/// Holds the last valid command and decides the failsafe.
#[derive(Clone, Debug)]
pub struct CommandGate {
    pub expect: Expect,
    min: Vec<f64>,
    max: Vec<f64>,
    sequence: SequenceGate,
    held: Vec<f64>,
    held_step: Option<u64>,
    trim: Vec<f64>,
    idle: Vec<f64>,
    failsafe_values: Vec<f64>,
    pub failsafe: Failsafe,
    pub timeout: Duration,
    /// Monotonic time of the last accepted command (or of the arming).
    last_valid_at: Option<Duration>,
    in_failsafe: bool,
    pub rejected: RejectCounts,
    pub received: u64,
    pub accepted: u64,
    pub failsafe_entries: u64,
    pub resyncs: u64,
}

impl CommandGate {
    /// `trim` is the command held before any command arrives; `idle` the idle values;
    /// `min`/`max` the effector limits (SI, aircraft order).
    pub fn new(
        expect: Expect,
        min: Vec<f64>,
        max: Vec<f64>,
        trim: Vec<f64>,
        idle: Vec<f64>,
        failsafe: Failsafe,
        timeout: Duration,
    ) -> Self {
        Self {
            expect,
            min,
            max,
            sequence: SequenceGate::new(),
            held: trim.clone(),
            held_step: None,
            failsafe_values: trim.clone(),
            trim,
            idle,
            failsafe,
            timeout,
            last_valid_at: None,
            in_failsafe: false,
            rejected: RejectCounts::default(),
            received: 0,
            accepted: 0,
            failsafe_entries: 0,
            resyncs: 0,
        }
    }

    /// A new trim point (after a reset): the held command becomes the trim.
    pub fn retrim(&mut self, trim: Vec<f64>, now: Duration) {
        self.held.copy_from_slice(&trim);
        self.trim = trim;
        self.held_step = None;
        if self.last_valid_at.is_some() {
            self.last_valid_at = Some(now);
        }
        self.in_failsafe = false;
    }

    /// Restarts the timeout clock at `now` (after a pause: time stood still).
    pub fn touch(&mut self, now: Duration) {
        self.last_valid_at = Some(now);
    }

    /// Starts the timeout clock (the node starts it at its first step, or at the first
    /// command in lockstep).
    pub fn arm(&mut self, now: Duration) {
        if self.last_valid_at.is_none() {
            self.last_valid_at = Some(now);
        }
    }

    pub fn armed(&self) -> bool {
        self.last_valid_at.is_some()
    }

    /// Offers a decoded command. `expected_step`: in lockstep, the step the node waits for:
    /// a command for a later step is rejected (`UnexpectedStep`: a client cannot be ahead of
    /// the state it answers), an earlier one is valid but not held (a late answer: a
    /// re-sent command, or a restarted client catching up). `None`: any step.
    pub fn offer(&mut self, c: &EffectorCommand, expected_step: Option<u64>, now: Duration) -> Offer {
        self.received += 1;
        let from_future = matches!(expected_step, Some(k) if c.header.step > k);
        let verdict = check_command(&self.expect, c, &self.min, &self.max)
            .and(if from_future { Err(RejectReason::UnexpectedStep) } else { Ok(()) })
            .and_then(|()| self.sequence.accept(&c.header));
        match verdict {
            Err(r) => {
                self.rejected.add(r);
                Offer::Rejected(r)
            }
            Ok(()) => {
                let late = matches!(expected_step, Some(k) if c.header.step < k);
                if !late {
                    self.held.copy_from_slice(c.values());
                    self.held_step = Some(c.header.step);
                }
                self.last_valid_at = Some(now);
                self.accepted += 1;
                let resync = std::mem::replace(&mut self.in_failsafe, false);
                if resync {
                    self.resyncs += 1;
                }
                Offer::Accepted { step: c.header.step, resync, late }
            }
        }
    }

    /// Counts a message rejected before it could be decoded (size, encoding, version).
    pub fn reject(&mut self, r: RejectReason) {
        self.received += 1;
        self.rejected.add(r);
    }

    /// Updates the failsafe state at `now`; true while the failsafe applies.
    pub fn update(&mut self, now: Duration) -> bool {
        if let Some(t) = self.last_valid_at {
            if !self.in_failsafe && now.saturating_sub(t) > self.timeout {
                self.in_failsafe = true;
                self.failsafe_entries += 1;
                self.failsafe_values = self.failsafe.values(&self.held, &self.idle, &self.trim).to_vec();
            }
        }
        self.in_failsafe
    }

    pub fn in_failsafe(&self) -> bool {
        self.in_failsafe
    }

    /// The command to apply now: the failsafe's while it applies, else the last valid one.
    pub fn command(&self) -> &[f64] {
        if self.in_failsafe {
            &self.failsafe_values
        } else {
            &self.held
        }
    }

    /// Step of the last accepted command.
    pub fn held_step(&self) -> Option<u64> {
        self.held_step
    }

    /// Age of the last valid command at `now`.
    pub fn age(&self, now: Duration) -> Option<Duration> {
        self.last_valid_at.map(|t| now.saturating_sub(t))
    }

    pub fn trim(&self) -> &[f64] {
        &self.trim
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use vtol_messages::{Stamper, FORMAT_VERSION};

    const EXPECT: Expect = Expect { session_id: 77, aircraft_hash: 0xABCD };

    fn cmd(publisher: u64, epoch: u64, sequence: u64, values: &[f64]) -> EffectorCommand {
        let mut s = Stamper::new(77, publisher, epoch, 0xABCD);
        let mut c = EffectorCommand::default();
        c.effector_count = values.len() as u32;
        c.value[..values.len()].copy_from_slice(values);
        s.stamp(&mut c, sequence, sequence as f64 * 1e-3);
        c.header.sequence = sequence;
        c
    }

    fn gate() -> CommandGate {
        CommandGate::new(
            EXPECT,
            vec![0.0, -1.0],
            vec![10.0, 1.0],
            vec![5.0, 0.0],
            vec![0.0, 0.0],
            Failsafe::Trim,
            Duration::from_millis(100),
        )
    }

    const T: Duration = Duration::from_millis(1);

    #[test]
    fn every_bad_case_is_rejected_counted_and_the_last_valid_command_held() {
        let mut g = gate();
        assert!(matches!(g.offer(&cmd(1, 9, 0, &[6.0, 0.5]), None, T), Offer::Accepted { .. }));
        let good = cmd(1, 9, 1, &[1.0, 0.0]);
        let with = |f: &dyn Fn(&mut EffectorCommand)| {
            let mut c = good;
            f(&mut c);
            c
        };
        let cases: Vec<(EffectorCommand, RejectReason)> = vec![
            (with(&|c| c.header.format_version = FORMAT_VERSION + 1), RejectReason::WrongVersion),
            (with(&|c| c.header.type_id = 6), RejectReason::WrongType),
            (with(&|c| c.header.session_id = 78), RejectReason::ForeignSession),
            (with(&|c| c.header.aircraft_hash = 1), RejectReason::ForeignAircraft),
            (with(&|c| c.effector_count = 1), RejectReason::InvalidValue),
            (with(&|c| c.effector_count = 3), RejectReason::CountAboveCapacity),
            (with(&|c| c.effector_count = 65), RejectReason::CountAboveCapacity),
            (with(&|c| c.value[0] = f64::NAN), RejectReason::NonFinite),
            (with(&|c| c.value[1] = f64::INFINITY), RejectReason::NonFinite),
            (with(&|c| c.value[0] = 10.5), RejectReason::OutOfLimits),
            (with(&|c| c.value[1] = -1.5), RejectReason::OutOfLimits),
            (cmd(1, 9, 0, &[1.0, 0.0]), RejectReason::DuplicateSequence),
            (cmd(1, 8, 7, &[1.0, 0.0]), RejectReason::StaleEpoch),
        ];
        for (c, why) in &cases {
            assert_eq!(g.offer(c, None, T), Offer::Rejected(*why), "{why:?}");
            assert_eq!(g.command(), &[6.0, 0.5], "{why:?} must not change the held command");
        }
        g.reject(RejectReason::Malformed);
        assert_eq!(g.rejected.total(), cases.len() as u64 + 1);
        assert_eq!(g.rejected.get(RejectReason::NonFinite), 2);
        assert_eq!(g.rejected.get(RejectReason::Malformed), 1);
        assert_eq!(g.accepted, 1);
        // Limits are inclusive.
        assert!(matches!(g.offer(&cmd(1, 9, 1, &[10.0, -1.0]), None, T), Offer::Accepted { .. }));
        assert_eq!(g.offer(&cmd(1, 9, 0, &[1.0, 0.0]), None, T), Offer::Rejected(RejectReason::OldSequence));
    }

    #[test]
    fn lockstep_rejects_commands_from_the_future() {
        let mut g = gate();
        let mut c = cmd(1, 9, 0, &[1.0, 0.0]);
        c.header.step = 6;
        assert_eq!(g.offer(&c, Some(5), T), Offer::Rejected(RejectReason::UnexpectedStep));
        // Rejected on step: the sequence number was not consumed.
        c.header.step = 5;
        assert!(matches!(g.offer(&c, Some(5), T), Offer::Accepted { step: 5, .. }));
        g.arm(T);
        assert!(g.update(Duration::from_secs(1)));
        let mut c = cmd(1, 9, 1, &[2.0, 0.0]);
        c.header.step = 3;
        // A late answer resynchronises but is not held.
        assert!(matches!(g.offer(&c, Some(900), Duration::from_secs(1)), Offer::Accepted { resync: true, late: true, .. }));
        assert_eq!(g.command(), &[1.0, 0.0]);
    }

    #[test]
    fn a_restarted_publisher_is_accepted_from_sequence_zero() {
        let mut g = gate();
        assert!(matches!(g.offer(&cmd(1, 9, 500, &[1.0, 0.0]), None, T), Offer::Accepted { .. }));
        assert!(matches!(g.offer(&cmd(1, 10, 0, &[2.0, 0.0]), None, T), Offer::Accepted { .. }));
        assert_eq!(g.command(), &[2.0, 0.0]);
        // Another publisher has its own sequence.
        assert!(matches!(g.offer(&cmd(2, 1, 0, &[3.0, 0.0]), None, T), Offer::Accepted { .. }));
    }

    #[test]
    fn failsafe_after_timeout_and_resync() {
        let ms = Duration::from_millis;
        for (mode, expected) in [(Failsafe::Hold, [7.0, 0.25]), (Failsafe::Idle, [0.0, 0.0]), (Failsafe::Trim, [5.0, 0.0])] {
            let mut g = gate();
            g.failsafe = mode;
            assert!(!g.update(ms(10_000)), "not armed: no failsafe before the clock starts");
            g.arm(ms(0));
            assert!(matches!(g.offer(&cmd(1, 9, 0, &[7.0, 0.25]), None, ms(50)), Offer::Accepted { resync: false, .. }));
            assert!(!g.update(ms(150)), "100 ms after the last command: not yet");
            assert!(g.update(ms(151)));
            assert_eq!(g.command(), &expected, "{mode:?}");
            assert_eq!(g.failsafe_entries, 1);
            // Bad input does not end the failsafe.
            assert_eq!(g.offer(&cmd(1, 9, 0, &[1.0, 0.0]), None, ms(160)), Offer::Rejected(RejectReason::DuplicateSequence));
            assert!(g.update(ms(161)));
            // A restarted publisher does.
            assert!(matches!(g.offer(&cmd(1, 11, 0, &[3.0, 0.0]), None, ms(200)), Offer::Accepted { resync: true, .. }));
            assert!(!g.update(ms(201)));
            assert_eq!(g.command(), &[3.0, 0.0]);
            assert_eq!(g.resyncs, 1);
        }
    }
}
