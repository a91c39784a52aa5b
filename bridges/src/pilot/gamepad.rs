//! Game-controller pilot (cargo feature `gamepad`, gilrs; needs libudev on Linux).
//!
//! The standard layout ("mode 2"): right stick = pitch and roll (pushed forward = nose
//! down), left stick X = yaw, left stick Y = the vertical lever (centre = 0.5, zero climb
//! rate under VRC), D-pad up/down = transition lever steps of 0.05. Buttons South, East,
//! North, West are bits 0 to 3 of `PilotInput.buttons`. Laws in flight
//! (`vtol_control::pilot::LawSelector`, the keyboard's 1 to 4 and 0): the left and right
//! bumpers step the law of pitch and roll, the left and right stick clicks yaw and vertical,
//! Select gives every axis back to the session's laws; the selection goes in
//! `PilotInput.mode`. The first connected controller is used; with none, the sticks are
//! centred.

use gilrs::{Axis as PadAxis, Button, EventType, Gilrs};

use crate::error::BridgeError;
use crate::pilot::keyboard::KeyAction;
use vtol_control::laws::{Axis, LawSelection};
use vtol_control::pilot::LawSelector;
use vtol_control::PilotValues;

/// Stick values with |v| below this are centred (controllers rarely rest at exactly 0).
pub const DEADBAND: f64 = 0.05;

/// Transition lever step per D-pad press.
pub const TRANSITION_STEP: f64 = 0.05;

/// Raw pad axes → pilot values (pure; `transition` and `buttons` passed through).
pub fn map_axes(right_x: f64, right_y: f64, left_x: f64, left_y: f64, transition: f64, buttons: u32) -> PilotValues {
    let db = |v: f64| if v.abs() < DEADBAND { 0.0 } else { v.clamp(-1.0, 1.0) };
    PilotValues {
        roll: db(right_x),
        // gilrs: stick Y is +1 pushed away from the player, which is a push (nose down, −1).
        pitch: -db(right_y),
        yaw: db(left_x),
        throttle: (0.5 + 0.5 * db(left_y)).clamp(0.0, 1.0),
        transition: transition.clamp(0.0, 1.0),
        buttons,
        mode: 0,
    }
}

/// The law action of a button (module doc).
pub fn law_button(b: Button) -> Option<KeyAction> {
    Some(match b {
        Button::LeftTrigger => KeyAction::NextLaw(Axis::Pitch),
        Button::RightTrigger => KeyAction::NextLaw(Axis::Roll),
        Button::LeftThumb => KeyAction::NextLaw(Axis::Yaw),
        Button::RightThumb => KeyAction::NextLaw(Axis::Vertical),
        Button::Select => KeyAction::SessionLaws,
        _ => return None,
    })
}

/// A game controller source.
pub struct GamepadPilot {
    gilrs: Gilrs,
    transition: f64,
    laws: LawSelector,
}

impl GamepadPilot {
    /// Opens the controller subsystem; the session's `laws` are asked for at first.
    pub fn open(laws: LawSelection) -> Result<GamepadPilot, BridgeError> {
        let gilrs = Gilrs::new()
            .map_err(|e| BridgeError::Design { what: "pilot gamepad".into(), why: format!("cannot open game controllers: {e}") })?;
        Ok(GamepadPilot { gilrs, transition: 0.0, laws: LawSelector::new(laws) })
    }

    /// Name of the controller in use, if any.
    pub fn name(&self) -> Option<String> {
        self.gilrs.gamepads().next().map(|(_, g)| g.name().to_string())
    }

    /// Reads pending events and returns the present values.
    pub fn poll(&mut self) -> PilotValues {
        while let Some(ev) = self.gilrs.next_event() {
            match ev.event {
                EventType::ButtonPressed(Button::DPadUp, _) => self.transition = (self.transition + TRANSITION_STEP).min(1.0),
                EventType::ButtonPressed(Button::DPadDown, _) => self.transition = (self.transition - TRANSITION_STEP).max(0.0),
                EventType::ButtonPressed(b, _) => match law_button(b) {
                    Some(KeyAction::NextLaw(axis)) => {
                        self.laws.step(axis);
                    }
                    Some(KeyAction::SessionLaws) => self.laws.session_laws(),
                    _ => {}
                },
                _ => {}
            }
        }
        let mode = self.laws.mode();
        let Some((_, g)) = self.gilrs.gamepads().next() else {
            return PilotValues { transition: self.transition, mode, ..PilotValues::default() };
        };
        let v = |a: PadAxis| f64::from(g.value(a));
        let mut buttons = 0u32;
        for (bit, b) in [Button::South, Button::East, Button::North, Button::West].into_iter().enumerate() {
            if g.is_pressed(b) {
                buttons |= 1 << bit;
            }
        }
        let axes = map_axes(
            v(PadAxis::RightStickX),
            v(PadAxis::RightStickY),
            v(PadAxis::LeftStickX),
            v(PadAxis::LeftStickY),
            self.transition,
            buttons,
        );
        PilotValues { mode, ..axes }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn standard_axes() {
        let p = map_axes(0.5, 1.0, -0.02, 0.5, 0.3, 5);
        assert_eq!(p.roll, 0.5);
        assert_eq!(p.pitch, -1.0);
        assert_eq!(p.yaw, 0.0); // inside the deadband
        assert_eq!(p.throttle, 0.75);
        assert_eq!((p.transition, p.buttons), (0.3, 5));
        assert_eq!(map_axes(0.0, 0.0, 0.0, -1.0, 0.0, 0).throttle, 0.0);
    }

    #[test]
    fn law_buttons() {
        assert_eq!(law_button(Button::LeftTrigger), Some(KeyAction::NextLaw(Axis::Pitch)));
        assert_eq!(law_button(Button::RightThumb), Some(KeyAction::NextLaw(Axis::Vertical)));
        assert_eq!(law_button(Button::Select), Some(KeyAction::SessionLaws));
        assert_eq!(law_button(Button::South), None);
    }
}
