//! Which control law flies each pilot axis, and what a stick deflection commands under it.
//!
//! Shared by the pilot (scripts written in command units are turned into stick), the FCS
//! (stick into references) and the session monitor (commands against responses), so the
//! three can never disagree. The laws are those of the paper's section 8 (ESSENCE) and of
//! ADS-33E-PRF response types:
//! - `acah` attitude command, attitude hold (pitch, roll): stick → attitude;
//! - `att` attitude hold (pitch, roll): stick → attitude rate, attitude held when centred;
//! - `sas` stability augmentation (pitch, roll, yaw): stick → body rate, rate damping only;
//! - `trc` translational rate command (pitch, roll): stick → ground speed in heading axes
//!   (push → forward, right → right), position-free velocity hold when centred;
//! - `acvh` attitude command, velocity hold (pitch, roll): stick → attitude, ground speed
//!   held when the stick is centred;
//! - `rchh` rate command, heading hold (yaw): pedal → yaw rate, heading held when centred;
//! - `vrc` vertical rate command (vertical): lever → climb rate, height held when centred.
//!
//! Wing-borne laws (`crate::fcs::wingborne`), for the transition and cruise:
//! - `pac` pitch attitude command about the scheduled trim pitch (pitch): flown as ACAH,
//!   whose attitude is held about the trim attitude of the schedule; the monitor measures
//!   the pitch about that trim (centred stick: the trim pitch of the current airspeed);
//! - `ct` coordinated turn, heading hold (yaw): the heading rate of a coordinated turn at
//!   the bank flown (g·tan φ / V), the sideslip fed back to zero, plus the pedal's rate as
//!   under `rchh`; the heading held when level with the pedals centred;
//! - `ash` airspeed command and hold on the speed axis (the transition lever, 0 … 1 →
//!   0 … `airspeed_m_s`): a body-x force demand about the scheduled trim force.
//!
//! Stick conventions are those of `PilotInput`: roll −1 left … 1 right; pitch −1 push (nose
//! down) … 1 pull; yaw −1 left … 1 right; throttle 0 … 1 with 0.5 the centre of `vrc`.
//! Command units: SI inside (rad, rad/s, m/s); degrees only in the named fields here and in
//! pilot scripts. ACAH and ACVH command the attitude about the trim attitude
//! ([`crate::schedule::datum`]). The laws of a session are `[fcs.laws]`; a pilot may engage
//! others in flight ([`crate::fcs::engage`], `[[law]]` events of a pilot script).

use serde::{Deserialize, Serialize};

/// A control law (see the module doc).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Law {
    /// Attitude command, attitude hold.
    Acah,
    /// Attitude hold (rate command when the stick is out).
    Att,
    /// Stability augmentation: rate command, rate damping.
    Sas,
    /// Translational rate command.
    Trc,
    /// Attitude command, velocity hold.
    Acvh,
    /// Rate command, heading hold.
    Rchh,
    /// Vertical rate command.
    Vrc,
    /// Pitch attitude command about the scheduled trim pitch.
    Pac,
    /// Coordinated turn, heading hold.
    Ct,
    /// Airspeed command and hold.
    Ash,
}

impl Law {
    /// The law's name as written in session files.
    pub fn name(self) -> &'static str {
        match self {
            Law::Acah => "acah",
            Law::Att => "att",
            Law::Sas => "sas",
            Law::Trc => "trc",
            Law::Acvh => "acvh",
            Law::Rchh => "rchh",
            Law::Vrc => "vrc",
            Law::Pac => "pac",
            Law::Ct => "ct",
            Law::Ash => "ash",
        }
    }
}

/// A pilot axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    /// Longitudinal stick.
    Pitch,
    /// Lateral stick.
    Roll,
    /// Pedals.
    Yaw,
    /// Collective / throttle lever.
    Vertical,
    /// Transition lever, under a speed law ([`LawSelection::speed`]); not in
    /// [`Axis::ALL`], the four stick axes every session flies.
    Speed,
}

impl Axis {
    /// Every axis.
    pub const ALL: [Axis; 4] = [Axis::Pitch, Axis::Roll, Axis::Yaw, Axis::Vertical];

    /// The axis's name as written in session and pilot files.
    pub fn name(self) -> &'static str {
        match self {
            Axis::Pitch => "pitch",
            Axis::Roll => "roll",
            Axis::Yaw => "yaw",
            Axis::Vertical => "vertical",
            Axis::Speed => "speed",
        }
    }

    /// The laws this axis can fly.
    pub fn allowed(self) -> &'static [Law] {
        match self {
            Axis::Pitch => &[Law::Acah, Law::Att, Law::Sas, Law::Trc, Law::Acvh, Law::Pac],
            Axis::Roll => &[Law::Acah, Law::Att, Law::Sas, Law::Trc, Law::Acvh],
            Axis::Yaw => &[Law::Rchh, Law::Sas, Law::Ct],
            Axis::Vertical => &[Law::Vrc],
            Axis::Speed => &[Law::Ash],
        }
    }
}

/// The law of each axis (`[fcs.laws]` of a session file).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct LawSelection {
    /// Longitudinal axis.
    pub pitch: Law,
    /// Lateral axis.
    pub roll: Law,
    /// Directional axis.
    pub yaw: Law,
    /// Vertical axis.
    pub vertical: Law,
    /// Speed axis (the transition lever): none, the body-x force is the trim force.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed: Option<Law>,
}

impl Default for LawSelection {
    /// The paper's hover set: ACAH in pitch and roll, RCHH in yaw, VRC in heave.
    fn default() -> Self {
        LawSelection { pitch: Law::Acah, roll: Law::Acah, yaw: Law::Rchh, vertical: Law::Vrc, speed: None }
    }
}

impl LawSelection {
    /// The law of `axis` (the speed axis without a law: [`Law::Ash`], never flown; see
    /// [`LawSelection::speed`]).
    pub fn of(&self, axis: Axis) -> Law {
        match axis {
            Axis::Pitch => self.pitch,
            Axis::Roll => self.roll,
            Axis::Yaw => self.yaw,
            Axis::Vertical => self.vertical,
            Axis::Speed => self.speed.unwrap_or(Law::Ash),
        }
    }

    /// Selects `law` on `axis` (the speed axis: [`LawSelection::speed`]).
    pub fn set(&mut self, axis: Axis, law: Law) {
        match axis {
            Axis::Pitch => self.pitch = law,
            Axis::Roll => self.roll = law,
            Axis::Yaw => self.yaw = law,
            Axis::Vertical => self.vertical = law,
            Axis::Speed => self.speed = Some(law),
        }
    }

    /// Refuses a law on an axis it cannot fly, and TRC on one horizontal axis only; the
    /// error names the axis.
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        for axis in Axis::ALL.into_iter().chain([Axis::Speed]) {
            let law = self.of(axis);
            if !axis.allowed().contains(&law) {
                let allowed: Vec<&str> = axis.allowed().iter().map(|l| l.name()).collect();
                return Err((
                    axis.name(),
                    format!("law `{}` cannot fly the {} axis (allowed: {})", law.name(), axis.name(), allowed.join(", ")),
                ));
            }
        }
        if (self.pitch == Law::Trc) != (self.roll == Law::Trc) {
            return Err(("pitch", "trc must fly both pitch and roll (it commands the horizontal velocity vector)".into()));
        }
        Ok(())
    }
}

/// Full-stick authority of each command type (`[fcs.scaling]` of a session file).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct CommandScaling {
    /// `acah`, `acvh`: attitude at full stick, deg.
    pub attitude_deg: f64,
    /// `att`: attitude rate at full stick, deg/s.
    pub attitude_rate_deg_s: f64,
    /// `sas`: body rate at full stick, deg/s.
    pub rate_deg_s: f64,
    /// `trc`: ground speed at full stick, m/s.
    pub velocity_m_s: f64,
    /// `rchh`: yaw rate at full pedal, deg/s.
    pub yaw_rate_deg_s: f64,
    /// `vrc`: climb rate at full lever (0.5 from centre), m/s.
    pub vertical_speed_m_s: f64,
    /// `ash`: airspeed at the transition lever's full travel (1; 0 is hover), m/s.
    pub airspeed_m_s: f64,
}

impl Default for CommandScaling {
    fn default() -> Self {
        CommandScaling {
            attitude_deg: 20.0,
            attitude_rate_deg_s: 30.0,
            rate_deg_s: 60.0,
            velocity_m_s: 5.0,
            yaw_rate_deg_s: 30.0,
            vertical_speed_m_s: 3.0,
            airspeed_m_s: 40.0,
        }
    }
}

impl CommandScaling {
    /// Refuses non-positive or non-finite authorities, and a full-stick attitude beyond 90°
    /// (ACAH/ACVH, and the tilt limit of TRC; an absurd one like 1e300° also overflows the
    /// FCS's control weights), naming the field.
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        let a = self.attitude_deg;
        if a.is_finite() && a > 90.0 {
            let shown = if a < 1e6 { format!("{a}") } else { format!("{a:e}") };
            return Err(("attitude_deg", format!("{shown} must be at most 90 (degrees at full stick)")));
        }
        let fields = [
            ("attitude_deg", self.attitude_deg),
            ("attitude_rate_deg_s", self.attitude_rate_deg_s),
            ("rate_deg_s", self.rate_deg_s),
            ("velocity_m_s", self.velocity_m_s),
            ("yaw_rate_deg_s", self.yaw_rate_deg_s),
            ("vertical_speed_m_s", self.vertical_speed_m_s),
            ("airspeed_m_s", self.airspeed_m_s),
        ];
        for (name, v) in fields {
            if !(v.is_finite() && v > 0.0) {
                return Err((name, format!("{v} must be a positive number")));
            }
        }
        Ok(())
    }

    /// The command (SI: rad, rad/s or m/s) of one unit of stick under `law` on `axis`;
    /// the sign maps the stick convention onto the physical one (pitch stick pulled = nose
    /// up = positive pitch; in `trc`, pitch stick pushed = forward).
    fn gain(&self, axis: Axis, law: Law) -> f64 {
        let deg = f64::to_radians;
        match (axis, law) {
            (_, Law::Acah | Law::Acvh) => deg(self.attitude_deg),
            (_, Law::Att) => deg(self.attitude_rate_deg_s),
            (_, Law::Sas) => deg(self.rate_deg_s),
            (Axis::Pitch, Law::Trc) => -self.velocity_m_s,
            (_, Law::Trc) => self.velocity_m_s,
            (_, Law::Rchh | Law::Ct) => deg(self.yaw_rate_deg_s),
            (_, Law::Vrc) => 2.0 * self.vertical_speed_m_s,
            (_, Law::Pac) => deg(self.attitude_deg),
            (_, Law::Ash) => self.airspeed_m_s,
        }
    }

    /// Stick position (−1…1; throttle 0…1, transition lever 0…1 from hover) → command in SI.
    pub fn stick_to_command(&self, axis: Axis, law: Law, stick: f64) -> f64 {
        let centred = if axis == Axis::Vertical { stick - 0.5 } else { stick };
        centred * self.gain(axis, law)
    }

    /// Command in SI → stick position, clamped to the stick's range.
    pub fn command_to_stick(&self, axis: Axis, law: Law, command: f64) -> f64 {
        let s = command / self.gain(axis, law);
        match axis {
            Axis::Vertical => (s + 0.5).clamp(0.0, 1.0),
            Axis::Speed => s.clamp(0.0, 1.0),
            _ => s.clamp(-1.0, 1.0),
        }
    }

    /// The unit of a command at the edge (pilot scripts, summaries): "deg", "deg/s", "m/s".
    pub fn edge_unit(law: Law) -> &'static str {
        match law {
            Law::Acah | Law::Acvh | Law::Pac => "deg",
            Law::Att | Law::Sas | Law::Rchh | Law::Ct => "deg/s",
            Law::Trc | Law::Vrc | Law::Ash => "m/s",
        }
    }

    /// Edge value (deg, deg/s or m/s as [`CommandScaling::edge_unit`]) → SI.
    pub fn edge_to_si(law: Law, value: f64) -> f64 {
        match CommandScaling::edge_unit(law) {
            "m/s" => value,
            _ => value.to_radians(),
        }
    }

    /// SI → edge value.
    pub fn si_to_edge(law: Law, value: f64) -> f64 {
        match CommandScaling::edge_unit(law) {
            "m/s" => value,
            _ => value.to_degrees(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stick_and_command_are_inverse_within_range() {
        let s = CommandScaling::default();
        for axis in Axis::ALL.into_iter().chain([Axis::Speed]) {
            for &law in axis.allowed() {
                for stick in [-0.8, -0.25, 0.0, 0.3, 0.9] {
                    let stick = if axis == Axis::Vertical { 0.5 + stick / 2.0 } else { stick };
                    let stick = if axis == Axis::Speed { f64::abs(stick) } else { stick };
                    let c = s.stick_to_command(axis, law, stick);
                    assert!((s.command_to_stick(axis, law, c) - stick).abs() < 1e-12, "{axis:?} {law:?}");
                }
            }
        }
        // The default session's commands: −5° pitch is a quarter push, +1 m/s a sixth of the lever.
        assert!((s.command_to_stick(Axis::Pitch, Law::Acah, (-5f64).to_radians()) + 0.25).abs() < 1e-12);
        assert!((s.command_to_stick(Axis::Vertical, Law::Vrc, 1.0) - (0.5 + 1.0 / 6.0)).abs() < 1e-12);
        // TRC: a push is forward.
        assert!(s.stick_to_command(Axis::Pitch, Law::Trc, -1.0) > 0.0);
        assert_eq!(s.command_to_stick(Axis::Roll, Law::Acah, 10.0), 1.0);
        // The transition lever: 0 hover, 1 the full airspeed.
        assert_eq!(s.stick_to_command(Axis::Speed, Law::Ash, 0.75), 30.0);
        assert_eq!(s.command_to_stick(Axis::Speed, Law::Ash, -3.0), 0.0);
    }

    #[test]
    fn law_selection_checks() {
        assert!(LawSelection::default().check().is_ok());
        let bad = LawSelection { yaw: Law::Acah, ..Default::default() };
        assert_eq!(bad.check().unwrap_err().0, "yaw");
        let half_trc = LawSelection { pitch: Law::Trc, ..Default::default() };
        assert!(half_trc.check().is_err());
        let wing = LawSelection { pitch: Law::Pac, yaw: Law::Ct, speed: Some(Law::Ash), ..Default::default() };
        assert!(wing.check().is_ok());
        assert_eq!(LawSelection { roll: Law::Pac, ..Default::default() }.check().unwrap_err().0, "roll");
        assert_eq!(LawSelection { speed: Some(Law::Vrc), ..Default::default() }.check().unwrap_err().0, "speed");
        let parsed: LawSelection =
            toml::from_str("pitch = \"pac\"\nroll = \"acah\"\nyaw = \"ct\"\nvertical = \"vrc\"\nspeed = \"ash\"\n").unwrap();
        assert_eq!(parsed, wing);
        assert!(CommandScaling { velocity_m_s: 0.0, ..Default::default() }.check().is_err());
        assert!(CommandScaling { attitude_deg: 90.0, ..Default::default() }.check().is_ok());
        for bad in [90.5, 1e300, f64::NAN, 0.0] {
            assert_eq!(CommandScaling { attitude_deg: bad, ..Default::default() }.check().unwrap_err().0, "attitude_deg", "{bad}");
        }
    }
}
