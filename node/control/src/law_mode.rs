//! The laws a pilot asks for in `PilotInput.mode`: the encoding shared by the pilot (its
//! scripts' `[[law]]` events), the FCS (which engages them, [`crate::fcs::engage`]) and the
//! session monitor (which tracks each axis under the law in force).
//!
//! A mode with bit 31 set ([`LAW_MODE_FLAG`]) is a law selection: four bits per axis in
//! [`Axis::ALL`] order (pitch bits 0–3, roll 4–7, yaw 8–11, vertical 12–15), each the code
//! of a law ([`law_code`]: 1 acah, 2 att, 3 sas, 4 trc, 5 acvh, 6 rchh, 7 vrc, 8 pac,
//! 9 ct) or 0 for the session's own law on that axis. The speed axis (`ash`, the transition
//! lever) is not in a mode: its law is the session's throughout. Any mode without the flag
//! (0 included) asks for the session's laws (`[fcs.laws]`), so every existing session,
//! script and recording means what it meant.

use crate::laws::{Axis, Law, LawSelection};

/// Bit of `PilotInput.mode` that marks a law selection (module doc).
pub const LAW_MODE_FLAG: u32 = 1 << 31;

/// Every law, in code order (code = index + 1).
const LAWS: [Law; 9] = [Law::Acah, Law::Att, Law::Sas, Law::Trc, Law::Acvh, Law::Rchh, Law::Vrc, Law::Pac, Law::Ct];

/// The 4-bit code of a law in a mode (module doc).
pub fn law_code(law: Law) -> u32 {
    LAWS.iter().position(|l| *l == law).map_or(0, |i| i as u32 + 1)
}

/// Why a mode's law selection was refused.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ModeError {
    /// A nibble holds no law's code.
    #[error("pilot mode {mode:#010x}: code {code} on the {axis} axis is no law (1 acah, 2 att, 3 sas, 4 trc, 5 acvh, 6 rchh, 7 vrc, 8 pac, 9 ct)")]
    UnknownCode {
        /// The mode.
        mode: u32,
        /// Axis name.
        axis: &'static str,
        /// The code.
        code: u32,
    },
    /// The laws cannot fly these axes together.
    #[error("pilot mode {mode:#010x}: {why}")]
    Refused {
        /// The mode.
        mode: u32,
        /// Why (names the axis).
        why: String,
    },
}

/// The mode asking for `laws`, every axis named (module doc).
pub fn encode_mode(laws: &LawSelection) -> u32 {
    Axis::ALL.iter().enumerate().fold(LAW_MODE_FLAG, |m, (i, a)| m | (law_code(laws.of(*a)) << (4 * i)))
}

/// The laws `mode` asks for, the session's `session` where it names none (module doc).
pub fn decode_mode(mode: u32, session: &LawSelection) -> Result<LawSelection, ModeError> {
    if mode & LAW_MODE_FLAG == 0 {
        return Ok(*session);
    }
    let mut laws = *session;
    for (i, axis) in Axis::ALL.into_iter().enumerate() {
        let code = (mode >> (4 * i)) & 0xf;
        if code == 0 {
            continue;
        }
        let law = *LAWS.get(code as usize - 1).ok_or(ModeError::UnknownCode { mode, axis: axis.name(), code })?;
        laws.set(axis, law);
    }
    laws.check().map_err(|(_, why)| ModeError::Refused { mode, why })?;
    Ok(laws)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn modes_encode_and_decode_law_selections() {
        let session = LawSelection::default();
        // Without the flag: the session's laws, whatever else the mode holds.
        assert_eq!(decode_mode(0, &session), Ok(session));
        assert_eq!(decode_mode(0x0000_0123, &session), Ok(session));
        let att = LawSelection { pitch: Law::Att, ..session };
        assert_eq!(decode_mode(encode_mode(&att), &session), Ok(att));
        // A nibble 0 keeps the session's law on that axis.
        assert_eq!(decode_mode(LAW_MODE_FLAG | 2, &session), Ok(att));
        for laws in [LawSelection { pitch: Law::Trc, roll: Law::Trc, ..session }, LawSelection { yaw: Law::Sas, ..session }] {
            assert_eq!(decode_mode(encode_mode(&laws), &session), Ok(laws));
        }
        assert_eq!(encode_mode(&session), LAW_MODE_FLAG | 0x7611);
        assert!(matches!(decode_mode(LAW_MODE_FLAG | 10, &session), Err(ModeError::UnknownCode { code: 10, axis: "pitch", .. })));
        let wingborne = LawSelection { pitch: Law::Pac, yaw: Law::Ct, ..session };
        assert_eq!(decode_mode(encode_mode(&wingborne), &session), Ok(wingborne));
        // ACAH cannot fly yaw; TRC needs both horizontal axes.
        assert!(matches!(decode_mode(LAW_MODE_FLAG | 0x100, &session), Err(ModeError::Refused { .. })));
        let e = decode_mode(LAW_MODE_FLAG | 4, &session).unwrap_err().to_string();
        assert!(e.contains("trc must fly both"), "{e}");
    }
}
