//! Law engagement events of a pilot script: the laws the pilot selects in flight.
//!
//! ```toml
//! [[law]]
//! at_s = 10.0        # from this time on
//! axis = "pitch"     # pitch | roll | yaw | vertical
//! law = "att"        # a law the axis can fly (crate::laws)
//! ```
//!
//! From `at_s` on the axis flies `law` (until a later event on the same axis); the other
//! axes keep theirs. Events at one time apply together, and the selection they make must be
//! one the axes can fly ([`LawSelection::check`]: TRC on pitch and roll at the same
//! `at_s`). The pilot sends the selection in force in every `PilotInput.mode`
//! ([`crate::law_mode`]; 0 while it is the session's `[fcs.laws]`), and the script's
//! axis values are in the command units of the law in force at each time: a step written at
//! the switch gives the new law its command (`value = 0.0` deg/s under ATT holds the
//! attitude ACAH left). A script with `[[law]]` events cannot also set `[[mode]]`: both are
//! the same field of the pilot input.

use serde::Deserialize;
use toml::Spanned;

use crate::error::{line_of_offset, ControlError};
use crate::law_mode::encode_mode;
use crate::laws::{Axis, Law, LawSelection};

/// Tolerance on event times, s: the rule of the script's segments
/// (`pilot::script::TIME_TOLERANCE_S`: an event at t applies from t − 1 ns on).
const START_TOLERANCE_S: f64 = 1e-9;

/// One `[[law]]` table as written.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawLaw {
    at_s: Spanned<f64>,
    axis: Spanned<Axis>,
    law: Spanned<Law>,
}

/// The laws a script selects in flight, from the session's on.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LawEvents {
    /// (time s, axis, law), sorted by time (stable: file order at one time).
    pub events: Vec<(f64, Axis, Law)>,
}

impl LawEvents {
    /// Reads the `[[law]]` tables (`path` and `text` for the errors' `file:line`) against the
    /// session's `laws`, refusing a time that is negative or not finite, a law its axis cannot
    /// fly, and a selection the axes cannot fly together.
    pub(super) fn parse(raw: &[Spanned<RawLaw>], path: &str, text: &str, laws: &LawSelection) -> Result<LawEvents, ControlError> {
        let at = |span: std::ops::Range<usize>, why: String| ControlError::File {
            path: path.into(),
            line: line_of_offset(text, span.start),
            why,
        };
        let mut events = Vec::with_capacity(raw.len());
        for r in raw {
            let r = r.get_ref();
            let t = *r.at_s.get_ref();
            if !(t.is_finite() && t >= 0.0) {
                return Err(at(r.at_s.span(), format!("law: at_s = {t} must be a time from 0 on")));
            }
            let (axis, law) = (*r.axis.get_ref(), *r.law.get_ref());
            if axis == Axis::Speed {
                return Err(at(
                    r.axis.span(),
                    "law: the speed axis flies the session's law throughout; it is not engaged in flight".into(),
                ));
            }
            if !axis.allowed().contains(&law) {
                let allowed: Vec<&str> = axis.allowed().iter().map(|l| l.name()).collect();
                let why = format!("law `{}` cannot fly the {} axis (allowed: {})", law.name(), axis.name(), allowed.join(", "));
                return Err(at(r.law.span(), why));
            }
            events.push((t, axis, law, r.at_s.span()));
        }
        events.sort_by(|a, b| a.0.total_cmp(&b.0));
        let list = LawEvents { events: events.iter().map(|e| (e.0, e.1, e.2)).collect() };
        for (t, _, _, span) in &events {
            list.at(laws, *t).check().map_err(|(_, why)| at(span.clone(), format!("law at {t} s: {why}")))?;
        }
        Ok(list)
    }

    /// Whether the script selects any law.
    pub fn is_empty(&self) -> bool {
        self.events.is_empty()
    }

    /// The laws in force at `t` (s), from the session's `laws`.
    pub fn at(&self, laws: &LawSelection, t: f64) -> LawSelection {
        let mut l = *laws;
        for &(at, axis, law) in &self.events {
            if t < at - START_TOLERANCE_S {
                break;
            }
            l.set(axis, law);
        }
        l
    }

    /// The `PilotInput.mode` at `t`: 0 while the session's `laws` are in force, else the
    /// selection ([`encode_mode`]).
    pub fn mode_at(&self, laws: &LawSelection, t: f64) -> u32 {
        let now = self.at(laws, t);
        if now == *laws {
            0
        } else {
            encode_mode(&now)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::law_mode::decode_mode;
    use crate::pilot::PilotScript;
    use std::path::Path;
    use vtol_dynamics::model::ActuatorMode;

    fn parse(text: &str) -> Result<PilotScript, ControlError> {
        let ac = crate::aircraft::example("lift_cruise.toml", ActuatorMode::External).aircraft;
        PilotScript::parse(text, Path::new("p.toml"), &LawSelection::default(), &Default::default(), &ac)
    }

    #[test]
    fn law_events_set_the_mode_and_the_units_of_the_axis() {
        let s = parse(
            "[[pitch]]\nkind = \"step\"\nat_s = 1.0\nvalue = -5.0\n\
             [[pitch]]\nkind = \"step\"\nat_s = 6.0\nvalue = 3.0\n\
             [[law]]\nat_s = 6.0\naxis = \"pitch\"\nlaw = \"att\"\n\
             [[law]]\nat_s = 9.0\naxis = \"pitch\"\nlaw = \"acah\"\n",
        )
        .unwrap();
        let session = LawSelection::default();
        assert_eq!(s.input_at(5.0).mode, 0);
        // −5° under ACAH (20° full stick), then 3°/s under ATT (30°/s full stick).
        assert!((s.input_at(5.0).pitch + 0.25).abs() < 1e-12);
        assert!((s.input_at(6.0).pitch - 0.1).abs() < 1e-12);
        assert!((s.command_at(Axis::Pitch, 7.0) - 3.0).abs() < 1e-12);
        let at7 = decode_mode(s.input_at(7.0).mode, &session).unwrap();
        assert_eq!(at7, LawSelection { pitch: Law::Att, ..session });
        assert_eq!(s.laws_at(7.0), at7);
        // Back to the session's laws: mode 0, and 3 deg under ACAH.
        assert_eq!(s.input_at(9.0).mode, 0);
        assert!((s.input_at(9.0).pitch - 0.15).abs() < 1e-12);
    }

    #[test]
    fn events_take_the_segments_time_tolerance() {
        assert_eq!(START_TOLERANCE_S, crate::pilot::script::TIME_TOLERANCE_S);
    }

    #[test]
    fn malformed_law_events_name_their_line() {
        let cases = [
            ("[[law]]\nat_s = 1.0\naxis = \"yaw\"\nlaw = \"acah\"\n", 4, "cannot fly the yaw axis"),
            ("[[law]]\nat_s = 1.0\naxis = \"pitch\"\nlaw = \"trc\"\n", 2, "trc must fly both"),
            ("[[law]]\nat_s = -1.0\naxis = \"pitch\"\nlaw = \"att\"\n", 2, "from 0 on"),
            ("[[law]]\nat_s = 1.0\naxis = \"pich\"\nlaw = \"att\"\n", 3, "pich"),
            ("[[law]]\nat_s = 1.0\naxis = \"pitch\"\nlaw = \"att\"\n[[mode]]\nat_s = 1.0\nvalue = 3\n", 6, "[[mode]]"),
        ];
        for (text, line, needle) in cases {
            let e = parse(text).map(|_| ()).unwrap_err().to_string();
            assert!(e.starts_with(&format!("p.toml:{line}:")), "want line {line}: {e}");
            assert!(e.contains(needle), "want {needle:?}: {e}");
        }
        // TRC on both axes at one time is a selection the axes can fly.
        parse("[[law]]\nat_s = 1.0\naxis = \"pitch\"\nlaw = \"trc\"\n[[law]]\nat_s = 1.0\naxis = \"roll\"\nlaw = \"trc\"\n").unwrap();
    }
}
