//! The page's keys: a browser's `KeyboardEvent.key` names turned into the terminal pilot's
//! key codes, so that the page and the terminal share ONE key map
//! ([`crate::pilot::keyboard::key_action`]) and one stick model
//! ([`crate::pilot::keyboard::KeyboardPilot`]: nudge per press, hold, spring-back).
//!
//! A browser, like a terminal, repeats a held key's `keydown`, so the hold and spring-back
//! behave the same. Escape and Ctrl-C stop the terminal pilot; a page cannot stop the
//! session, so its quit is ignored.

use crossterm::event::{KeyCode, KeyModifiers};

use crate::pilot::keyboard::{key_action, KeyAction};

/// The most bytes of a key name the bridge takes (`ArrowRight` is the longest it maps).
pub const MAX_KEY_NAME: usize = 16;

/// The terminal key code of a browser key name (`KeyboardEvent.key`), if the pilot maps it.
pub fn key_code(name: &str) -> Option<KeyCode> {
    Some(match name {
        "ArrowUp" => KeyCode::Up,
        "ArrowDown" => KeyCode::Down,
        "ArrowLeft" => KeyCode::Left,
        "ArrowRight" => KeyCode::Right,
        "Escape" => KeyCode::Esc,
        " " | "Spacebar" => KeyCode::Char(' '),
        _ => {
            let mut chars = name.chars();
            match (chars.next(), chars.next()) {
                (Some(c), None) => KeyCode::Char(c),
                _ => return None,
            }
        }
    })
}

/// The pilot's action for a browser key, with the Ctrl key held or not; never
/// [`KeyAction::Quit`] (module doc).
pub fn page_action(name: &str, ctrl: bool) -> Option<KeyAction> {
    let modifiers = if ctrl { KeyModifiers::CONTROL } else { KeyModifiers::NONE };
    key_action(key_code(name)?, modifiers).filter(|a| *a != KeyAction::Quit)
}

#[cfg(test)]
mod tests {
    use super::*;
    use vtol_control::laws::Axis;

    #[test]
    fn browser_keys_follow_the_terminal_key_map_and_never_quit() {
        assert_eq!(page_action("ArrowUp", false), Some(KeyAction::Stick(Axis::Pitch, -1.0)));
        assert_eq!(page_action("s", false), Some(KeyAction::Stick(Axis::Pitch, 1.0)));
        assert_eq!(page_action("D", false), Some(KeyAction::Stick(Axis::Roll, 1.0)));
        assert_eq!(page_action("r", false), Some(KeyAction::Lever(1.0)));
        assert_eq!(page_action("t", false), Some(KeyAction::Transition(1.0)));
        assert_eq!(page_action(" ", false), Some(KeyAction::Centre));
        assert_eq!(page_action("Escape", false), None);
        assert_eq!(page_action("c", true), None);
        assert_eq!(page_action("Shift", false), None);
        assert_eq!(page_action("x", false), None);
        assert_eq!(page_action("2", false), Some(KeyAction::NextLaw(Axis::Roll)));
        assert_eq!(page_action("0", false), Some(KeyAction::SessionLaws));
    }
}
