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
//!
//! A SimControl `EngageLaw` request carries a mode of the same encoding; the FCS latches it
//! axis by axis ([`latch`]) and lays it over the pilot's request at each step ([`overlay`]):
//! what reaches the law engagement is one mode either way, so a law engaged by SimControl
//! switches exactly as the same law asked for by the pilot.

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

/// The mode asking for `law` on `axis` alone (the others left as they are). The speed axis
/// is not in a mode: its mode names no law.
pub fn axis_mode(axis: Axis, law: Law) -> u32 {
    match Axis::ALL.iter().position(|a| *a == axis) {
        Some(i) => LAW_MODE_FLAG | (law_code(law) << (4 * i)),
        None => LAW_MODE_FLAG,
    }
}

/// The laws a SimControl `EngageLaw` request (`SimControl.law_mode`, same encoding) leaves
/// engaged on top of those engaged before (`engaged`, a mode): an axis it names takes its
/// law, the others keep theirs; a request without [`LAW_MODE_FLAG`] releases every axis
/// (0: none engaged by SimControl).
pub fn latch(engaged: u32, request: u32) -> u32 {
    if request & LAW_MODE_FLAG == 0 {
        return 0;
    }
    (0..4).fold(engaged | LAW_MODE_FLAG, |m, i| match (request >> (4 * i)) & 0xf {
        0 => m,
        code => (m & !(0xf << (4 * i))) | (code << (4 * i)),
    })
}

/// The mode the FCS flies at a step: the pilot's `pilot` mode with the axes that SimControl
/// engaged (`engaged`, from [`latch`]) in place of the pilot's choice on them. With nothing
/// engaged it is the pilot's mode, bit for bit; an axis SimControl engaged flies that law
/// whatever the pilot asks, the others what the pilot asks (its nibble, or the session's law
/// when the pilot's mode names none).
pub fn overlay(pilot: u32, engaged: u32) -> u32 {
    if engaged & LAW_MODE_FLAG == 0 {
        return pilot;
    }
    let base = if pilot & LAW_MODE_FLAG != 0 { pilot } else { LAW_MODE_FLAG };
    latch(base, engaged)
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

    #[test]
    fn sim_control_engagements_latch_per_axis_and_overlay_the_pilots_request() {
        let session = LawSelection::default();
        let att_pitch = LAW_MODE_FLAG | law_code(Law::Att);
        let sas_yaw = LAW_MODE_FLAG | (law_code(Law::Sas) << 8);
        assert_eq!((axis_mode(Axis::Pitch, Law::Att), axis_mode(Axis::Yaw, Law::Sas)), (att_pitch, sas_yaw));
        // Nothing engaged: the pilot's mode, whatever it is.
        for pilot in [0, 0x0000_0123, att_pitch, encode_mode(&session)] {
            assert_eq!(overlay(pilot, 0), pilot);
        }
        // Latched axis by axis; a request without the flag releases them all.
        let both = latch(latch(0, att_pitch), sas_yaw);
        assert_eq!(both, att_pitch | sas_yaw);
        assert_eq!(latch(both, LAW_MODE_FLAG | law_code(Law::Acah)), LAW_MODE_FLAG | law_code(Law::Acah) | (law_code(Law::Sas) << 8));
        assert_eq!(latch(both, 0), 0);
        // Over a pilot asking for the session's laws (0): the same laws as the pilot asking
        // for them itself, so the FCS engages them alike.
        let laws = |m| decode_mode(m, &session).unwrap();
        assert_eq!(laws(overlay(0, att_pitch)), laws(att_pitch));
        assert_eq!(laws(overlay(0, both)), LawSelection { pitch: Law::Att, yaw: Law::Sas, ..session });
        // Over a pilot's own selection: the engaged axis wins, the pilot's other axes stay.
        let pilot = encode_mode(&LawSelection { yaw: Law::Sas, ..session });
        assert_eq!(laws(overlay(pilot, att_pitch)), LawSelection { pitch: Law::Att, yaw: Law::Sas, ..session });
        let pilot_att = encode_mode(&LawSelection { pitch: Law::Att, ..session });
        let acah = LAW_MODE_FLAG | law_code(Law::Acah);
        assert_eq!(laws(overlay(pilot_att, acah)), session);
    }
}
