//! Laws selected in flight from an interactive input (the keyboard, the cockpit page's keys,
//! a game controller): one key or button per axis steps that axis through the laws it can
//! fly, another gives every axis back to the session's laws. The selection travels in
//! `PilotInput.mode` as a script's `[[law]]` events do ([`crate::law_mode`]; 0 while it is
//! the session's `[fcs.laws]`), so the FCS engages it the same way, with the same bumpless
//! transfer.
//!
//! A step skips a selection the axes cannot fly together ([`LawSelection::check`]): TRC, which
//! commands the horizontal velocity vector, is selected on pitch and roll at once, and
//! stepping one of them away from TRC gives the other its session law (or the same law, when
//! the session flies TRC).

use crate::law_mode::encode_mode;
use crate::laws::{Axis, Law, LawSelection};

/// The laws an interactive pilot asks for.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LawSelector {
    session: LawSelection,
    now: LawSelection,
}

impl LawSelector {
    /// Starts with the session's laws.
    pub fn new(session: LawSelection) -> LawSelector {
        LawSelector { session, now: session }
    }

    /// The laws asked for now.
    pub fn laws(&self) -> LawSelection {
        self.now
    }

    /// The `PilotInput.mode` asking for them: 0 while they are the session's.
    pub fn mode(&self) -> u32 {
        if self.now == self.session {
            0
        } else {
            encode_mode(&self.now)
        }
    }

    /// Every axis back to the session's law.
    pub fn session_laws(&mut self) {
        self.now = self.session;
    }

    /// Steps `axis` to the next law it can fly (module doc); returns its law. An axis with
    /// one law (vertical: VRC) and the speed axis (the session's throughout) stay.
    pub fn step(&mut self, axis: Axis) -> Law {
        if axis == Axis::Speed {
            return self.now.of(axis);
        }
        let allowed = axis.allowed();
        let at = allowed.iter().position(|l| *l == self.now.of(axis)).unwrap_or(0);
        for k in 1..allowed.len() {
            let law = allowed[(at + k) % allowed.len()];
            if let Some(laws) = self.with(axis, law) {
                self.now = laws;
                break;
            }
        }
        self.now.of(axis)
    }

    /// The selection with `law` on `axis`, its horizontal partner adjusted for TRC, if the
    /// axes can fly it.
    fn with(&self, axis: Axis, law: Law) -> Option<LawSelection> {
        let mut laws = self.now;
        laws.set(axis, law);
        if laws.check().is_ok() {
            return Some(laws);
        }
        let partner = match axis {
            Axis::Pitch => Axis::Roll,
            Axis::Roll => Axis::Pitch,
            _ => return None,
        };
        [self.session.of(partner), law]
            .into_iter()
            .map(|p| {
                let mut l = laws;
                l.set(partner, p);
                l
            })
            .find(|l| l.check().is_ok())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::law_mode::decode_mode;

    #[test]
    fn each_axis_steps_through_its_laws_and_the_mode_says_so() {
        let session = LawSelection::default();
        let mut s = LawSelector::new(session);
        assert_eq!(s.mode(), 0);
        assert_eq!(s.step(Axis::Pitch), Law::Att);
        assert_eq!(decode_mode(s.mode(), &session), Ok(LawSelection { pitch: Law::Att, ..session }));
        assert_eq!(s.step(Axis::Pitch), Law::Sas);
        // TRC on pitch takes roll with it; the next step gives roll its session law back.
        assert_eq!(s.step(Axis::Pitch), Law::Trc);
        assert_eq!((s.laws().pitch, s.laws().roll), (Law::Trc, Law::Trc));
        assert_eq!(s.step(Axis::Pitch), Law::Acvh);
        assert_eq!((s.laws().pitch, s.laws().roll), (Law::Acvh, Law::Acah));
        assert_eq!(s.step(Axis::Pitch), Law::Pac);
        assert_eq!(s.step(Axis::Pitch), Law::Acah);
        assert_eq!(s.mode(), 0, "round the cycle: the session's laws");
        // Yaw: RCHH -> SAS -> CT -> RCHH; vertical has one law.
        assert_eq!([s.step(Axis::Yaw), s.step(Axis::Yaw), s.step(Axis::Yaw)], [Law::Sas, Law::Ct, Law::Rchh]);
        assert_eq!(s.step(Axis::Vertical), Law::Vrc);
        s.step(Axis::Roll);
        assert_ne!(s.mode(), 0);
        s.session_laws();
        assert_eq!((s.laws(), s.mode()), (session, 0));
        // Every selection reached is one the axes can fly.
        let mut s = LawSelector::new(session);
        for axis in [Axis::Pitch, Axis::Roll, Axis::Roll, Axis::Pitch, Axis::Yaw].iter().cycle().take(40) {
            s.step(*axis);
            assert!(s.laws().check().is_ok(), "{:?}", s.laws());
            assert_eq!(decode_mode(s.mode(), &session), Ok(s.laws()));
        }
    }
}
