//! The one loop every bridge runs (DESIGN.md "Layout": thin bridges on one shared loop; in
//! the spirit of copper-rs tasks and dora operators): each bridge supplies its inputs, its
//! outputs and its step ([`Bridge`]); the loop does the rest, once for all:
//!
//! - the primary input, whose message of step k drives the bridge's step k (DESIGN.md
//!   "Pacing": lockstep takes every message in order, realtime and free the newest);
//! - stale and resync handling: a message for a step already handled is skipped, a later
//!   step than the next is taken (a restarted upstream, the node in failsafe); both counted;
//!   a reset (a new TrimPoint) restarts the count at its step ([`Turn::restart_at`]);
//! - the lockstep waits for the other input a step needs ([`Companion`]), bounded, in the
//!   order their producers answer: when the companion's producer answers the primary's (the
//!   pilot answers the node's state, as the FCS does), the loop waits for the companion
//!   first, and finds the primary queued by then: one wake-up per step instead of two on
//!   the loop's one core (DESIGN.md "Transports": a wake-up is what a lockstep step costs);
//! - the 10 Hz Health report ([`HealthReporter`]), its input ages computed only when due;
//! - the stop flag, every wait bounded by [`io::MAX_WAIT`] so that it is seen;
//! - the end: the last Health, the counts of what was published ([`Published`]).

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use vtol_bus::launcher::{waiting_for_outside, OutsideProcess, WaitingNote};
use vtol_bus::Bus;
use vtol_messages::{Message, MessageKind, Pacing, ProcessState, MAX_INPUTS};

use crate::error::BridgeError;
use crate::io::{self, HealthReporter, Input, InputCounters, Published};

/// An input as Health sees it: the age of its last accepted message, what the transport
/// dropped from its queue.
pub trait Port {
    /// Wall-clock instant of the last accepted message.
    fn last_at(&self) -> Option<Instant>;
    /// Messages the transport dropped from its full queue.
    fn dropped(&self) -> u64;
}

impl<M: Message> Port for Input<M> {
    fn last_at(&self) -> Option<Instant> {
        self.last_at
    }

    fn dropped(&self) -> u64 {
        Input::dropped(self)
    }
}

/// The other input a lockstep step needs besides the primary (the FCS: the pilot's input of
/// the step; the allocation: the actuators' status of the step before). The bridge keeps
/// what comes; the loop decides when to wait ([`CompanionWait`]).
pub trait Companion {
    /// Takes every queued message without waiting; true if any came.
    fn drain(&mut self, counters: &mut InputCounters) -> Result<bool, BridgeError>;
    /// Waits for one message until `deadline` and keeps it; true if one came.
    fn wait(&mut self, deadline: Instant, counters: &mut InputCounters) -> Result<bool, BridgeError>;
    /// True when step `k` (the primary's) has what it needs from this input.
    fn has(&self, k: u64) -> bool;
}

/// How the loop waits for a bridge's [`Companion`] under lockstep pacing.
#[derive(Clone, Copy, Debug)]
pub struct CompanionWait {
    /// The companion's producer takes part in the lockstep (else the loop never waits).
    pub expected: bool,
    /// Longest wait for the companion of one step; then the step goes on without it,
    /// counted, and the loop stops waiting until the companion is heard again.
    pub bound: Duration,
    /// The companion's producer answers the primary's (its message of step k comes after
    /// the primary of step k): waited for first.
    pub answers_primary: bool,
}

/// What a bridge supplies to the loop: its inputs, its step, its outputs.
pub trait Bridge {
    /// The message whose step k drives step k.
    type Primary: Message;
    /// The kinds of its inputs, in the order of `Health.input_kind` (at most 16).
    const INPUTS: &'static [MessageKind];
    /// Its inputs in [`Bridge::INPUTS`] order (for Health: ages, drops).
    fn ports(&self) -> Vec<&dyn Port>;
    /// The primary input.
    fn primary(&mut self) -> &mut Input<Self::Primary>;
    /// The companion input, if the bridge has one.
    fn companion(&mut self) -> Option<&mut dyn Companion> {
        None
    }
    /// Reads the inputs other than the primary and the companion (trim points, controls,
    /// a keyboard), every turn before the primary's wait. A reset calls
    /// [`Turn::restart_at`].
    fn poll(&mut self, turn: &mut Turn) -> Result<(), BridgeError>;
    /// True when a step can be handled (a design, a bank: after the first TrimPoint).
    fn ready(&self) -> bool {
        true
    }
    /// Handles the primary of step `msg.header().step` and publishes; false if the message
    /// was refused (the step is not counted as handled).
    fn step(&mut self, msg: Self::Primary, turn: &mut Turn) -> Result<bool, BridgeError>;
    /// True when the bridge asks to end (a pilot's quit key).
    fn quit(&self) -> bool {
        false
    }
    /// Adds what its outputs published.
    fn count_published(&self, published: &mut Published);
}

/// The loop's state a bridge's `poll` and `step` see.
pub struct Turn {
    /// Lockstep pacing.
    pub lockstep: bool,
    /// The counters of every input, reported in Health.
    pub counters: InputCounters,
    /// The Health report (a bridge sets its state and `step_duration_max`).
    pub health: HealthReporter,
    /// Step of the last primary handled.
    pub last_step: Option<u64>,
    /// Simulation time of the last step handled, s (for Health's stamp).
    pub last_time: f64,
    /// The primary taken and not yet handled (waiting for a design, or the companion).
    held: Option<u64>,
    restarted: bool,
    /// Until the first step: what the process waits for, said (Health `Waiting`, standard
    /// error) once the wait is longer than [`WaitingNote::GRACE`], when the session has
    /// outside processes the loop depends on.
    waiting: Option<(String, String, WaitingNote)>,
}

impl Turn {
    /// A reset: the node restarts at `step`, so the next primary expected is of `step`; a
    /// primary held from before is dropped.
    pub fn restart_at(&mut self, step: u64) {
        self.last_step = step.checked_sub(1);
        self.restarted = true;
    }

    /// The deadline of the next wait: now + [`io::MAX_WAIT`], earlier if Health is due.
    pub fn deadline(&self) -> Instant {
        io::next_deadline(&self.health)
    }

    /// Publishes Health if due: the counters and the inputs' ages are computed then only,
    /// not at every step.
    fn tick<B: Bridge>(&mut self, bridge: &B) -> Result<(), BridgeError> {
        if !self.health.is_due() {
            return Ok(());
        }
        let ports = bridge.ports();
        self.health.update_counters(&self.counters);
        let now = Instant::now();
        for (age, p) in self.health.health.input_age.iter_mut().zip(ports.iter().take(MAX_INPUTS)) {
            *age = p.last_at().map_or(-1.0, |t| now.duration_since(t).as_secs_f64());
        }
        if self.last_step.is_some() {
            self.waiting = None;
        }
        let (step, time) = (self.last_step.unwrap_or(0), self.last_time);
        match &mut self.waiting {
            Some((process, line, note)) if note.is_waiting() => {
                note.say_if_due(process, || line.clone());
                // Reported as Waiting, the bridge's own state kept for after.
                let own = self.health.health.state;
                self.health.set_state(ProcessState::Waiting);
                let sent = self.health.publish_now(step, time);
                self.health.health.state = own;
                sent
            }
            _ => self.health.publish_now(step, time),
        }
    }
}

/// What the loop counted over a run, for the bridge's report and its process result.
#[derive(Clone, Debug, Default)]
pub struct LoopEnd {
    /// Primaries for a step already handled (skipped).
    pub stale: u64,
    /// Primaries later than the next step (taken).
    pub resyncs: u64,
    /// Lockstep steps that went on without their companion after [`CompanionWait::bound`].
    pub companion_timeouts: u64,
    /// Input messages refused, all reasons.
    pub rejected: u64,
    /// Step of the last primary handled.
    pub last_step: Option<u64>,
    /// What this process published, by topic (Health included).
    pub published: Published,
}

/// How a bridge joins the loop.
#[derive(Clone, Copy, Debug)]
pub struct LoopOptions<'a> {
    /// The session's pacing.
    pub pacing: Pacing,
    /// The companion's wait (with [`Bridge::companion`]).
    pub companion: Option<CompanionWait>,
    /// The state Health reports until the bridge says otherwise (Starting: until its first
    /// TrimPoint).
    pub initial_state: ProcessState,
    /// The session's outside processes: until its first step the bridge says it waits for
    /// them (`BridgeContext::outside`).
    pub outside: &'a [OutsideProcess],
}

/// Runs `bridge` until `stop` is set (or it asks to quit, or fails); returns what the loop
/// counted. The last Health (Stopping, or Error with the run's error) is published in any
/// case.
pub fn run<B: Bridge>(bridge: &mut B, bus: &Bus, options: LoopOptions<'_>, stop: &AtomicBool) -> Result<LoopEnd, BridgeError> {
    let mut health = HealthReporter::new(bus, options.pacing, B::INPUTS)?;
    health.set_state(options.initial_state);
    let lockstep = options.pacing == Pacing::Lockstep;
    let waiting = waiting_for_outside(options.outside).map(|outside| {
        let line = format!("waiting for {} (no step yet); the loop is {outside}", bridge.primary().topic());
        (bus.process().to_string(), line, WaitingNote::new())
    });
    let mut turn = Turn {
        lockstep,
        counters: InputCounters::default(),
        health,
        last_step: None,
        last_time: 0.0,
        held: None,
        restarted: false,
        waiting,
    };
    let mut end = LoopEnd::default();
    let wait = options.companion.filter(|w| lockstep && w.expected);
    let mut waiting = wait.is_some();
    let mut held: Option<B::Primary> = None;
    let result = (|| -> Result<(), BridgeError> {
        while !stop.load(Ordering::Relaxed) && !bridge.quit() {
            bridge.poll(&mut turn)?;
            if std::mem::take(&mut turn.restarted) {
                held = None;
            }
            if let Some(c) = bridge.companion() {
                if c.drain(&mut turn.counters)? {
                    waiting = wait.is_some();
                }
                // The companion first when its producer answers the primary's: bounded by
                // the Health period, no timeout counted (a silent producer is found by the
                // bounded wait below, once the primary of its step came).
                if let (Some(w), true, None, Some(l)) = (wait, waiting, &held, turn.last_step) {
                    if w.answers_primary && !c.has(l + 1) {
                        c.wait(turn.deadline(), &mut turn.counters)?;
                    }
                }
            }
            if held.is_none() {
                let deadline = turn.deadline();
                if let Some(m) = bridge.primary().next_primary(lockstep, deadline, &mut turn.counters)? {
                    let k = m.header().step;
                    match turn.last_step {
                        Some(l) if k <= l => end.stale += 1,
                        Some(l) if k > l + 1 => {
                            end.resyncs += 1;
                            held = Some(m);
                        }
                        _ => held = Some(m),
                    }
                }
            }
            turn.held = held.as_ref().map(|m| m.header().step);
            let Some(k) = turn.held else {
                turn.tick(&*bridge)?;
                continue;
            };
            if !bridge.ready() {
                // No design yet: lockstep keeps the primary for it, the others take the
                // newest later.
                turn.tick(&*bridge)?;
                if !lockstep {
                    held = None;
                }
                std::thread::sleep(Duration::from_millis(1));
                continue;
            }
            if let (Some(w), true, Some(c)) = (wait, waiting, bridge.companion()) {
                // Usually the companion is there by now (waited for first, or queued before
                // the primary): no clock read then.
                let started = (!c.has(k)).then(Instant::now);
                while let Some(started) = started.filter(|_| !c.has(k) && !stop.load(Ordering::Relaxed)) {
                    let waited = started.elapsed();
                    if waited >= w.bound {
                        end.companion_timeouts += 1;
                        waiting = false;
                        break;
                    }
                    let deadline = turn.deadline().min(Instant::now() + (w.bound - waited));
                    c.wait(deadline, &mut turn.counters)?;
                    if turn.health.is_due() {
                        // The companion borrowed: its age is reported at the next tick.
                        turn.health.update_counters(&turn.counters);
                        turn.health.publish_now(turn.last_step.unwrap_or(0), turn.last_time)?;
                    }
                }
                if stop.load(Ordering::Relaxed) {
                    break;
                }
            }
            let Some(m) = held.take() else { continue };
            if bridge.step(m, &mut turn)? {
                turn.last_step = Some(k);
            }
            turn.tick(&*bridge)?;
        }
        Ok(())
    })();
    end.rejected = turn.counters.rejected_total();
    end.last_step = turn.last_step;
    let dropped = bridge.ports().iter().map(|p| p.dropped()).sum();
    let (step, time) = (turn.last_step.unwrap_or(0), turn.last_time);
    let finished = turn.health.finish(result, &turn.counters, dropped, step, time);
    bridge.count_published(&mut end.published);
    turn.health.count_into(&mut end.published);
    finished.map(|()| end)
}

/// The loop of a bridge without a step (the recorder: every topic drained as it comes):
/// `turn` runs until `stop` is set or it returns false; the stop flag is read with SeqCst so
/// that everything published before the stop request is seen after it.
pub fn until_stopped(stop: &AtomicBool, mut turn: impl FnMut() -> Result<bool, BridgeError>) -> Result<(), BridgeError> {
    while !stop.load(Ordering::SeqCst) {
        if !turn()? {
            break;
        }
    }
    Ok(())
}
