//! Laws engaged in flight by the pilot's request (`PilotInput.mode`, read by
//! [`vtol_control::fcs::decode_mode`]; the transfer is the FCS core's,
//! [`vtol_control::fcs::engage`]): each switch logged as it happens and kept in the
//! bridge's report (its result file); a request the axes cannot fly is refused, logged once
//! per distinct mode, and the laws in force kept.

use vtol_control::fcs::{decode_mode, LawSwitch, ModeError};
use vtol_control::laws::LawSelection;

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
}

impl Requests {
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
