//! Laws engaged in flight by the pilot's request (`PilotInput.mode`, read by
//! [`vtol_control::fcs::decode_mode`]; the transfer is the FCS core's,
//! [`vtol_control::fcs::engage`]): each switch logged as it happens and kept in the
//! bridge's report (its result file); a request the axes cannot fly is refused, logged once
//! per distinct mode, and the laws in force kept.
//!
//! Laws engaged by SimControl (`EngageLaw`, `SimControl.law_mode`, the same encoding): queued
//! by their step, latched axis by axis at that step and laid over the pilot's mode
//! ([`vtol_control::law_mode::overlay`]); the one mode that results is engaged as a pilot's
//! request is, so the switch is the same bit for bit. Each is acknowledged on `control/ack`
//! (at its step, or refused on receipt when its mode names no law or a selection the axes
//! cannot fly) and logged.

use vtol_control::fcs::{decode_mode, LawSwitch, ModeError};
use vtol_control::law_mode::{latch, overlay};
use vtol_control::laws::LawSelection;
use vtol_messages::{RejectReason, SimCommand, SimControl, APPLY_NEXT_STEP};

/// One switch as the bridge made it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EngagedSwitch {
    /// The step from which the new law flies.
    pub step: u64,
    /// Its simulation time, s.
    pub time_s: f64,
    /// The axis and the laws.
    pub switch: LawSwitch,
}

impl std::fmt::Display for EngagedSwitch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "step {} ({:.3} s) {}", self.step, self.time_s, self.switch)
    }
}

/// What the bridge needs to follow the pilot's requests.
#[derive(Clone, Debug, Default)]
pub struct Requests {
    /// The switches made, in order.
    pub switches: Vec<EngagedSwitch>,
    /// Steps whose mode was refused.
    pub refused: u64,
    /// The last mode refused (logged once until another comes).
    last_refused: Option<u32>,
    /// SimControl law engagements applied.
    pub sim_controls: u64,
    /// SimControl law engagements refused.
    pub sim_controls_refused: u64,
    /// What SimControl engaged so far (a mode, 0: nothing).
    engaged: u32,
    /// SimControl requests waiting for their step, in arrival order.
    queued: Vec<SimControl>,
}

/// Most SimControl requests queued (more are refused: a flood cannot grow memory).
pub const QUEUE_CAPACITY: usize = 256;

impl Requests {
    /// Takes a SimControl `c` (others than `EngageLaw` are not the FCS's: `None`); `Some`
    /// refusal to acknowledge now when its mode cannot be flown with the `session`'s laws
    /// or the queue is full, else it waits for its step.
    pub fn receive(&mut self, c: SimControl, session: &LawSelection) -> Option<Result<(), RejectReason>> {
        if c.command() != Some(SimCommand::EngageLaw) {
            return None;
        }
        let refused = match decode_mode(c.law_mode, session) {
            Err(ModeError::UnknownCode { .. }) => Some(RejectReason::InvalidCode),
            Err(ModeError::Refused { .. }) => Some(RejectReason::InvalidValue),
            Ok(_) if self.queued.len() >= QUEUE_CAPACITY => Some(RejectReason::CountAboveCapacity),
            Ok(_) => None,
        };
        match refused {
            Some(r) => {
                self.sim_controls_refused += 1;
                eprintln!("fcs: SimControl engage {:#010x} (sequence {}) refused: {}", c.law_mode, c.header.sequence, r.name());
                Some(Err(r))
            }
            None => {
                self.queued.push(c);
                None
            }
        }
    }

    /// Latches the SimControl requests due at step `k` (their step reached, or the next step
    /// asked), in step then arrival order; returns them to acknowledge at `k`.
    pub fn due(&mut self, k: u64) -> Vec<SimControl> {
        let at = |c: &SimControl| if c.apply_at_step == APPLY_NEXT_STEP { k } else { c.apply_at_step };
        let (mut due, rest): (Vec<SimControl>, Vec<SimControl>) = self.queued.drain(..).partition(|c| at(c) <= k);
        self.queued = rest;
        due.sort_by_key(at);
        for c in &due {
            self.engaged = latch(self.engaged, c.law_mode);
            self.sim_controls += 1;
            eprintln!("fcs: step {k}: SimControl engage {:#010x} (sequence {}) applied", c.law_mode, c.header.sequence);
        }
        due
    }

    /// The mode to engage at a step: the pilot's, with what SimControl engaged over it.
    pub fn mode(&self, pilot: u32) -> u32 {
        overlay(pilot, self.engaged)
    }

    /// The laws `mode` asks for against the `session`'s, or `None` when it is refused (the
    /// refusal logged and counted).
    pub fn wanted(&mut self, mode: u32, session: &LawSelection, step: u64) -> Option<LawSelection> {
        match decode_mode(mode, session) {
            Ok(laws) => {
                self.last_refused = None;
                Some(laws)
            }
            Err(e) => {
                self.refuse(&e, mode, step);
                None
            }
        }
    }

    fn refuse(&mut self, e: &ModeError, mode: u32, step: u64) {
        self.refused += 1;
        if self.last_refused != Some(mode) {
            eprintln!("fcs: step {step}: {e}; the laws in force are kept");
            self.last_refused = Some(mode);
        }
    }

    /// Records and logs the `switches` made at `step` (time `time_s`).
    pub fn engaged(&mut self, switches: &[LawSwitch], step: u64, time_s: f64) {
        for s in switches {
            let e = EngagedSwitch { step, time_s, switch: *s };
            eprintln!("fcs: engaged {e} (bumpless transfer)");
            self.switches.push(e);
        }
    }

    /// A refusal by the FCS itself.
    pub fn refused_by_fcs(&mut self, e: &ModeError, mode: u32, step: u64) {
        self.refuse(e, mode, step);
    }
}
