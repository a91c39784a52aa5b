//! The launcher's terminal in a session piloted from the keyboard.
//!
//! How the keys reach the pilot: the pilot bridge, a child process like every other,
//! inherits the launcher's terminal on stdin and reads its keys itself (crossterm), exactly
//! as it does when run by hand (`vtol bridge pilot`). The other way, the launcher reading
//! keys in its foreground and forwarding them, would put a second key reader and a message
//! path into the launcher, and the pilot bridge would still need its own reader for the
//! in-process transport and for running it by hand. One reader: only the pilot's stdin is
//! the terminal, every other process's is null.
//!
//! The pilot sets the terminal's input to raw mode (keys as they are pressed, no echo) but
//! keeps output processing on, so the launcher's status and progress lines still start at
//! the left margin. It restores the terminal when it stops (SIGTERM from the launcher
//! reaches its stop flag, the bridge loop ends, its terminal guard is dropped). A pilot
//! killed with SIGKILL cannot: so the launcher saves the terminal's mode before the session
//! starts and puts it back once every process has stopped ([`TerminalGuard`]).

use std::io::IsTerminal;

use nix::sys::termios::{self, SetArg, Termios};

use super::error::SessionError;
use super::plan::SessionPlan;

/// The terminal's mode as it was before the session; put back when dropped.
pub struct TerminalGuard {
    saved: Option<Termios>,
}

impl TerminalGuard {
    /// For a session one of whose processes reads the terminal (the keyboard pilot): checks
    /// that stdin is a terminal and saves its mode. `None` for any other session.
    pub fn for_plan(plan: &SessionPlan) -> Result<Option<TerminalGuard>, SessionError> {
        if !plan.processes.iter().any(|p| p.terminal) {
            return Ok(None);
        }
        let stdin = std::io::stdin();
        if !stdin.is_terminal() {
            return Err(SessionError::NoTerminal);
        }
        // A terminal whose mode cannot be read is still one the pilot may use: it then
        // restores it itself.
        Ok(Some(TerminalGuard { saved: termios::tcgetattr(&stdin).ok() }))
    }
}

impl Drop for TerminalGuard {
    fn drop(&mut self) {
        if let Some(t) = &self.saved {
            let _ = termios::tcsetattr(std::io::stdin(), SetArg::TCSANOW, t);
        }
    }
}
