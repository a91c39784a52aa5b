//! Keyboard pilot (realtime pacing only): a terminal in raw mode read with crossterm.
//!
//! Keys: arrows or W/S (pitch: up/W = push, nose down) and A/D (roll); Q/E yaw; R/F the
//! vertical lever up/down; T/G the transition lever; space centres everything; 1, 2, 3, 4
//! step the law of pitch, roll, yaw, vertical to the next one the axis can fly and 0 gives
//! every axis back to the session's laws (`vtol_control::pilot::LawSelector`: sent in
//! `PilotInput.mode`, engaged by the FCS as a script's `[[law]]`); Esc or Ctrl-C stops the
//! bridge. A terminal reports key presses (and auto-repeats), not
//! releases, so a stick key counts as held for [`HOLD_S`] after its last press or repeat;
//! each press moves the stick by [`NUDGE`]. Once released, a stick springs back to centre
//! exponentially with time constant [`SPRING_TAU_S`]. Levers stay where they are put.
//!
//! Under `vtol run` the pilot inherits the launcher's terminal on stdin (docs/sessions.md,
//! "Piloting from the keyboard or a game controller"): raw mode is set on the input side
//! only, output processing stays on, so that the launcher's lines printed meanwhile still
//! begin at the left margin. Esc or Ctrl-C then ends the pilot with success, and the
//! launcher stops the session.

use std::io::{IsTerminal, Write};
use std::time::Duration;

use crossterm::event::{self, Event, KeyCode, KeyEvent, KeyEventKind, KeyModifiers};
use nix::sys::termios::{self, OutputFlags, SetArg};

use crate::error::BridgeError;
use vtol_control::laws::{Axis, LawSelection};
use vtol_control::pilot::LawSelector;
use vtol_control::PilotValues;

/// Stick travel per key press (or auto-repeat).
pub const NUDGE: f64 = 0.25;
/// Lever travel per key press.
pub const LEVER_STEP: f64 = 0.05;
/// A stick key counts as held this long after its last press or repeat, s (longer than
/// the usual auto-repeat delay, 250 to 500 ms).
pub const HOLD_S: f64 = 0.5;
/// Spring-back time constant of a released stick, s.
pub const SPRING_TAU_S: f64 = 0.3;

/// The key map, as the pilot prints it when it takes the terminal.
pub const KEY_MAP: &str = "keyboard pilot keys: W/S or Up/Down pitch (W/Up pushes, nose down) | A/D or Left/Right roll | Q/E yaw | R/F vertical lever up/down | T/G transition lever to cruise/hover | space centres | 1/2/3/4 next law in pitch/roll/yaw/vertical, 0 the session's laws | Esc or Ctrl-C quits";

/// What a key does.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum KeyAction {
    /// Moves a stick (pitch, roll, yaw) towards −1 or +1.
    Stick(Axis, f64),
    /// Moves the vertical lever up (+1) or down (−1).
    Lever(f64),
    /// Moves the transition lever towards cruise (+1) or hover (−1).
    Transition(f64),
    /// Centres sticks and the vertical lever.
    Centre,
    /// Steps the axis's law to the next one it can fly.
    NextLaw(Axis),
    /// Every axis back to the session's laws.
    SessionLaws,
    /// Stops the bridge.
    Quit,
}

/// The key → action map (module doc).
pub fn key_action(code: KeyCode, modifiers: KeyModifiers) -> Option<KeyAction> {
    if modifiers.contains(KeyModifiers::CONTROL) {
        return matches!(code, KeyCode::Char('c') | KeyCode::Char('C')).then_some(KeyAction::Quit);
    }
    Some(match code {
        KeyCode::Up => KeyAction::Stick(Axis::Pitch, -1.0),
        KeyCode::Down => KeyAction::Stick(Axis::Pitch, 1.0),
        KeyCode::Left => KeyAction::Stick(Axis::Roll, -1.0),
        KeyCode::Right => KeyAction::Stick(Axis::Roll, 1.0),
        KeyCode::Esc => KeyAction::Quit,
        KeyCode::Char(c) => match c.to_ascii_lowercase() {
            'w' => KeyAction::Stick(Axis::Pitch, -1.0),
            's' => KeyAction::Stick(Axis::Pitch, 1.0),
            'a' => KeyAction::Stick(Axis::Roll, -1.0),
            'd' => KeyAction::Stick(Axis::Roll, 1.0),
            'q' => KeyAction::Stick(Axis::Yaw, -1.0),
            'e' => KeyAction::Stick(Axis::Yaw, 1.0),
            'r' => KeyAction::Lever(1.0),
            'f' => KeyAction::Lever(-1.0),
            't' => KeyAction::Transition(1.0),
            'g' => KeyAction::Transition(-1.0),
            ' ' => KeyAction::Centre,
            '1' => KeyAction::NextLaw(Axis::Pitch),
            '2' => KeyAction::NextLaw(Axis::Roll),
            '3' => KeyAction::NextLaw(Axis::Yaw),
            '4' => KeyAction::NextLaw(Axis::Vertical),
            '0' => KeyAction::SessionLaws,
            _ => return None,
        },
        _ => return None,
    })
}

/// The keyboard pilot's sticks (pure: time is passed in, s).
#[derive(Clone, Debug, Default)]
pub struct KeyboardPilot {
    values: PilotValues,
    /// Last press of pitch, roll, yaw keys, s.
    last_press: [Option<f64>; 3],
    last_advance: Option<f64>,
    laws: LawSelector,
}

fn stick_index(axis: Axis) -> Option<usize> {
    match axis {
        Axis::Pitch => Some(0),
        Axis::Roll => Some(1),
        Axis::Yaw => Some(2),
        Axis::Vertical | Axis::Speed => None,
    }
}

impl KeyboardPilot {
    /// Sticks centred, the session's `laws` asked for.
    pub fn with_laws(laws: LawSelection) -> KeyboardPilot {
        KeyboardPilot { laws: LawSelector::new(laws), ..KeyboardPilot::default() }
    }

    /// The present values.
    pub fn values(&self) -> PilotValues {
        self.values
    }

    /// The laws asked for now.
    pub fn laws(&self) -> LawSelection {
        self.laws.laws()
    }

    fn stick_mut(&mut self, i: usize) -> &mut f64 {
        match i {
            0 => &mut self.values.pitch,
            1 => &mut self.values.roll,
            _ => &mut self.values.yaw,
        }
    }

    /// Applies a key action at time `now_s`.
    pub fn apply(&mut self, action: KeyAction, now_s: f64) {
        self.advance(now_s);
        match action {
            KeyAction::Stick(axis, dir) => {
                if let Some(i) = stick_index(axis) {
                    let s = self.stick_mut(i);
                    *s = (*s + dir * NUDGE).clamp(-1.0, 1.0);
                    self.last_press[i] = Some(now_s);
                }
            }
            KeyAction::Lever(dir) => self.values.throttle = (self.values.throttle + dir * LEVER_STEP).clamp(0.0, 1.0),
            KeyAction::Transition(dir) => self.values.transition = (self.values.transition + dir * LEVER_STEP).clamp(0.0, 1.0),
            KeyAction::Centre => {
                let (transition, mode) = (self.values.transition, self.values.mode);
                self.values = PilotValues { transition, mode, ..PilotValues::default() };
                self.last_press = [None; 3];
            }
            KeyAction::NextLaw(axis) => {
                self.laws.step(axis);
                self.values.mode = self.laws.mode();
            }
            KeyAction::SessionLaws => {
                self.laws.session_laws();
                self.values.mode = self.laws.mode();
            }
            KeyAction::Quit => {}
        }
    }

    /// Advances the spring-back to time `now_s`: a stick whose key was released (no press
    /// for [`HOLD_S`]) decays as exp(−Δt/τ) over the time since it was released or last
    /// advanced.
    pub fn advance(&mut self, now_s: f64) {
        let from = self.last_advance.unwrap_or(now_s);
        self.last_advance = Some(now_s.max(from));
        for i in 0..3 {
            let released_at = self.last_press[i].map_or(f64::NEG_INFINITY, |t| t + HOLD_S);
            let start = from.max(released_at);
            if now_s > start {
                let s = self.stick_mut(i);
                *s *= (-(now_s - start) / SPRING_TAU_S).exp();
            }
        }
    }
}

/// Raw mode of the terminal, restored when dropped.
pub struct Terminal {
    _private: (),
}

impl Terminal {
    /// Checks that stdin is a terminal, puts its input in raw mode (output processing kept
    /// on: module doc) and prints [`KEY_MAP`] on the terminal (and on stdout when that is a
    /// log).
    pub fn open() -> Result<Terminal, BridgeError> {
        let fail = |why: String| BridgeError::Design { what: "pilot keyboard".into(), why };
        let stdin = std::io::stdin();
        if !stdin.is_terminal() {
            return Err(fail("stdin is not a terminal: run the pilot bridge in a terminal, or use input = \"script\"".into()));
        }
        crossterm::terminal::enable_raw_mode().map_err(|e| fail(format!("cannot set the terminal to raw mode: {e}")))?;
        let terminal = Terminal { _private: () };
        let mut mode = termios::tcgetattr(&stdin).map_err(|e| fail(format!("cannot read the terminal's mode: {e}")))?;
        mode.output_flags |= OutputFlags::OPOST | OutputFlags::ONLCR;
        termios::tcsetattr(&stdin, SetArg::TCSANOW, &mode).map_err(|e| fail(format!("cannot set the terminal's mode: {e}")))?;
        let mut out = std::io::stdout();
        let _ = writeln!(out, "{KEY_MAP}");
        if !out.is_terminal() {
            // stdout is the pilot's log: the person at the keyboard reads it on the terminal.
            if let Ok(mut tty) = std::fs::OpenOptions::new().write(true).open("/dev/tty") {
                let _ = writeln!(tty, "{KEY_MAP}");
            }
        }
        Ok(terminal)
    }

    /// The actions of every key event queued now (no waiting).
    pub fn poll(&mut self) -> Result<Vec<KeyAction>, BridgeError> {
        let err = |e: std::io::Error| BridgeError::Design { what: "pilot keyboard".into(), why: e.to_string() };
        let mut out = Vec::new();
        while event::poll(Duration::ZERO).map_err(err)? {
            if let Event::Key(KeyEvent { code, modifiers, kind, .. }) = event::read().map_err(err)? {
                if kind != KeyEventKind::Release {
                    out.extend(key_action(code, modifiers));
                }
            }
        }
        Ok(out)
    }
}

impl Drop for Terminal {
    fn drop(&mut self) {
        let _ = crossterm::terminal::disable_raw_mode();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn key_map() {
        let none = KeyModifiers::NONE;
        assert_eq!(key_action(KeyCode::Up, none), Some(KeyAction::Stick(Axis::Pitch, -1.0)));
        assert_eq!(key_action(KeyCode::Char('S'), none), Some(KeyAction::Stick(Axis::Pitch, 1.0)));
        assert_eq!(key_action(KeyCode::Char('a'), none), Some(KeyAction::Stick(Axis::Roll, -1.0)));
        assert_eq!(key_action(KeyCode::Right, none), Some(KeyAction::Stick(Axis::Roll, 1.0)));
        assert_eq!(key_action(KeyCode::Char('e'), none), Some(KeyAction::Stick(Axis::Yaw, 1.0)));
        assert_eq!(key_action(KeyCode::Char('r'), none), Some(KeyAction::Lever(1.0)));
        assert_eq!(key_action(KeyCode::Char('f'), none), Some(KeyAction::Lever(-1.0)));
        assert_eq!(key_action(KeyCode::Char(' '), none), Some(KeyAction::Centre));
        assert_eq!(key_action(KeyCode::Char('c'), KeyModifiers::CONTROL), Some(KeyAction::Quit));
        assert_eq!(key_action(KeyCode::Char('x'), none), None);
        assert_eq!(key_action(KeyCode::Char('1'), none), Some(KeyAction::NextLaw(Axis::Pitch)));
        assert_eq!(key_action(KeyCode::Char('3'), none), Some(KeyAction::NextLaw(Axis::Yaw)));
        assert_eq!(key_action(KeyCode::Char('0'), none), Some(KeyAction::SessionLaws));
    }

    #[test]
    fn law_keys_set_the_mode_a_scripts_law_events_would() {
        use vtol_control::law_mode::{decode_mode, encode_mode};
        use vtol_control::laws::Law;
        let session = LawSelection::default();
        let mut k = KeyboardPilot::with_laws(session);
        assert_eq!(k.values().mode, 0);
        k.apply(KeyAction::NextLaw(Axis::Pitch), 1.0);
        let att = LawSelection { pitch: Law::Att, ..session };
        assert_eq!((k.laws(), k.values().mode), (att, encode_mode(&att)));
        // Centring the sticks keeps the laws; two yaw steps give CT; 0 the session's laws.
        k.apply(KeyAction::Centre, 1.1);
        assert_eq!(k.values().mode, encode_mode(&att));
        k.apply(KeyAction::NextLaw(Axis::Yaw), 1.2);
        k.apply(KeyAction::NextLaw(Axis::Yaw), 1.3);
        assert_eq!(decode_mode(k.values().mode, &session), Ok(LawSelection { pitch: Law::Att, yaw: Law::Ct, ..session }));
        k.apply(KeyAction::SessionLaws, 1.4);
        assert_eq!((k.laws(), k.values().mode), (session, 0));
    }

    #[test]
    fn sticks_nudge_hold_and_spring_back() {
        let mut k = KeyboardPilot::default();
        k.apply(KeyAction::Stick(Axis::Pitch, 1.0), 0.0);
        k.apply(KeyAction::Stick(Axis::Pitch, 1.0), 0.03);
        assert!((k.values().pitch - 2.0 * NUDGE).abs() < 1e-12);
        // Held: no decay within HOLD_S of the last press.
        k.advance(0.03 + HOLD_S);
        assert!((k.values().pitch - 2.0 * NUDGE).abs() < 1e-12);
        // Released: exp(−t/τ), whatever the advance steps.
        let t_rel = 0.03 + HOLD_S;
        for i in 1..=10 {
            k.advance(t_rel + 0.1 * i as f64 / 10.0);
        }
        k.advance(t_rel + SPRING_TAU_S);
        assert!((k.values().pitch - 2.0 * NUDGE * (-1.0f64).exp()).abs() < 1e-12, "{}", k.values().pitch);
        // Saturates at full stick; the lever holds; space centres (transition kept).
        for i in 0..10 {
            k.apply(KeyAction::Stick(Axis::Roll, -1.0), 2.0 + 0.01 * i as f64);
            k.apply(KeyAction::Lever(1.0), 2.0);
            k.apply(KeyAction::Transition(1.0), 2.0);
        }
        assert_eq!(k.values().roll, -1.0);
        assert!((k.values().throttle - 1.0).abs() < 1e-12);
        k.advance(20.0);
        assert!((k.values().throttle - 1.0).abs() < 1e-12);
        assert!(k.values().roll.abs() < 1e-12);
        k.apply(KeyAction::Centre, 20.0);
        assert_eq!(k.values().throttle, 0.5);
        assert!((k.values().transition - 0.5).abs() < 1e-12);
    }
}
