//! Pilot scripts (TOML): stick and lever profiles as functions of simulation time, and
//! scripted events (effector failures, wind), so that lockstep runs are deterministic.
//!
//! ```toml
//! units = "command"      # command (the active law's units: deg, deg/s, m/s) | stick
//!
//! [[pitch]]              # pitch, roll, yaw, vertical: lists of segments
//! kind = "step"          # step | ramp | doublet | hold
//! at_s = 1.0
//! value = -5.0           # deg under ACAH
//!
//! [[roll]]
//! kind = "ramp"
//! from_s = 2.0
//! to_s = 4.0
//! to = 10.0
//!
//! [[yaw]]
//! kind = "doublet"
//! at_s = 5.0
//! width_s = 0.5
//! amplitude = 5.0
//!
//! [[vertical]]
//! kind = "hold"
//! from_s = 6.0
//! to_s = 8.0
//! value = 1.0
//!
//! [[transition]]         # transition lever, stick units 0..1 (same segments); m/s of
//!                        # airspeed in command units when the session flies a speed law
//! kind = "step"
//! at_s = 9.0
//! value = 0.2
//!
//! [[buttons]]            # bit field from at_s on (also [[mode]])
//! at_s = 1.0
//! value = 1
//!
//! [[law]]              # engage a law in flight (pilot/law_events.rs)
//! at_s = 12.0
//! axis = "pitch"
//! law = "att"
//!
//! [[event]]
//! at_s = 10.0
//! action = "fail"        # fail | stuck | clear | wind | engage
//! effector = "lift_3"    # name from the aircraft file's [[effectors]]
//! value = 0.0            # fail/stuck: the held value in the effector's file unit
//! # wind_ned_m_s = [0.0, 3.0, 0.0]   (action = "wind")
//! # axis = "pitch", law = "att"      (action = "engage": a SimControl EngageLaw, the
//! #                                   law engaged by the FCS from at_s on, over the pilot's)
//! ```
//!
//! ## Semantics of an axis
//! Each axis has a *level*, starting at its centre (0; the vertical lever's centre is 0.5 in
//! stick units, 0 m/s in command units). The segments are taken in time order; each takes
//! over at its start time, and they may not overlap (a segment must start at or after the
//! end of the previous one; a step ends where it starts):
//! - `step` (at_s, value): the level is `value` from `at_s` on;
//! - `ramp` (from_s, to_s, to): linear from the level at `from_s` to `to` at `to_s`, then
//!   stays at `to`;
//! - `hold` (from_s, to_s, value): `value` during [from_s, to_s), then back to the level it
//!   interrupted;
//! - `doublet` (at_s, width_s, amplitude): level + amplitude during [at_s, at_s + width_s),
//!   level − amplitude during the next `width_s`, then back to the level (a doublet is
//!   added to the level, a hold replaces it).
//!
//! A time t belongs to a segment from its start on: t ≥ start − 1 ns (so that t = k·dt hits
//! a start written in decimal at the intended step despite rounding).
//!
//! ## Units
//! `units = "command"`: values in the command units at the edge of the law that flies the
//! axis ([`CommandScaling::edge_unit`]: deg for ACAH, deg/s for RCHH, m/s for VRC and TRC),
//! turned into stick by [`CommandScaling::command_to_stick`] with the session's laws and
//! full-stick authorities; with `[[law]]` events, in the units of the law in force at each
//! time ([`super::law_events`]). `units = "stick"`: raw stick, −1..1 (vertical lever 0..1). Any
//! value beyond full stick is an error (it would be clamped silently otherwise).
//!
//! ## Events
//! Applied at step round(at_s/dt) by the actuators bridge (failures) or the node (wind);
//! [`EventSchedule`] says when to publish them (at least [`EVENT_LEAD_STEPS`] early).

use std::ops::Range;
use std::path::Path;

use serde::Deserialize;
use toml::Spanned;
use vtol_dynamics::description::EffectorKind;
use vtol_dynamics::model::Aircraft;

use super::law_events::{LawEvents, RawLaw};
use crate::error::{line_of_offset, ControlError};
use crate::laws::{Axis, CommandScaling, LawSelection};

/// Tolerance on segment start times, s (module doc).
pub const TIME_TOLERANCE_S: f64 = 1e-9;

/// Events are published at least this many steps before they apply (the lockstep ring must
/// carry them to the actuators and the node before that step).
pub const EVENT_LEAD_STEPS: u64 = 200;

/// Units of a script's axis values.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ScriptUnits {
    /// The active law's command units at the edge (deg, deg/s, m/s).
    Command,
    /// Raw stick.
    Stick,
}

/// One segment of an axis profile (module doc), in the script's units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Segment {
    /// `value` from `at_s` on.
    Step {
        /// Start, s.
        at_s: f64,
        /// New level.
        value: f64,
    },
    /// Linear from the level at `from_s` to `to` at `to_s`.
    Ramp {
        /// Start, s.
        from_s: f64,
        /// End, s.
        to_s: f64,
        /// Level at the end.
        to: f64,
    },
    /// Level + amplitude for `width_s`, − amplitude for `width_s`, then back.
    Doublet {
        /// Start, s.
        at_s: f64,
        /// Half-period, s.
        width_s: f64,
        /// Amplitude.
        amplitude: f64,
    },
    /// `value` during [from_s, to_s), then back.
    Hold {
        /// Start, s.
        from_s: f64,
        /// End, s.
        to_s: f64,
        /// Level while held.
        value: f64,
    },
}

impl Segment {
    /// Start time, s.
    pub fn start(&self) -> f64 {
        match *self {
            Segment::Step { at_s, .. } | Segment::Doublet { at_s, .. } => at_s,
            Segment::Ramp { from_s, .. } | Segment::Hold { from_s, .. } => from_s,
        }
    }

    /// End time, s (a step ends where it starts).
    pub fn end(&self) -> f64 {
        match *self {
            Segment::Step { at_s, .. } => at_s,
            Segment::Doublet { at_s, width_s, .. } => at_s + 2.0 * width_s,
            Segment::Ramp { to_s, .. } | Segment::Hold { to_s, .. } => to_s,
        }
    }

    /// The level after the segment, given the level `before` it.
    fn level_after(&self, before: f64) -> f64 {
        match *self {
            Segment::Step { value, .. } => value,
            Segment::Ramp { to, .. } => to,
            Segment::Doublet { .. } | Segment::Hold { .. } => before,
        }
    }

    /// The value at `t` (start ≤ t < end, up to the tolerance) given the level `before`.
    fn value_during(&self, before: f64, t: f64) -> f64 {
        match *self {
            Segment::Step { value, .. } => value,
            Segment::Ramp { from_s, to_s, to } => before + (to - before) * ((t - from_s) / (to_s - from_s)).clamp(0.0, 1.0),
            Segment::Doublet { at_s, width_s, amplitude } => {
                if t < at_s + width_s - TIME_TOLERANCE_S {
                    before + amplitude
                } else {
                    before - amplitude
                }
            }
            Segment::Hold { value, .. } => value,
        }
    }

    /// The extreme values the segment reaches, given the level before it.
    fn extremes(&self, before: f64) -> [f64; 2] {
        match *self {
            Segment::Step { value, .. } | Segment::Hold { value, .. } => [value, value],
            Segment::Ramp { to, .. } => [before, to],
            Segment::Doublet { amplitude, .. } => [before + amplitude, before - amplitude],
        }
    }
}

/// One axis: its centre and its segments in time order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Profile {
    /// Level before the first segment.
    pub centre: f64,
    /// Segments, sorted by start, not overlapping.
    pub segments: Vec<Segment>,
}

impl Profile {
    /// The axis value at time `t`, s (module doc).
    pub fn value_at(&self, t: f64) -> f64 {
        let mut level = self.centre;
        for s in &self.segments {
            if t < s.start() - TIME_TOLERANCE_S {
                break;
            }
            if t < s.end() - TIME_TOLERANCE_S {
                return s.value_during(level, t);
            }
            level = s.level_after(level);
        }
        level
    }
}

/// What a scripted event does.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EventAction {
    /// Effector `effector` fails: held at `value` (SI), reached with its lag.
    Fail {
        /// Effector index (aircraft file order).
        effector: usize,
        /// Failed value, SI.
        value: f64,
    },
    /// Effector `effector` sticks at `value` (SI).
    Stuck {
        /// Effector index.
        effector: usize,
        /// Stuck value, SI.
        value: f64,
    },
    /// Effector `effector` is healthy again.
    Clear {
        /// Effector index.
        effector: usize,
    },
    /// The steady wind becomes `wind_ned` (m/s, NED).
    Wind {
        /// Wind, NED, m/s.
        wind_ned: [f64; 3],
    },
    /// The FCS engages `law` on `axis` (a SimControl `EngageLaw`, [`crate::law_mode::latch`]):
    /// from then on the axis flies it whatever the pilot's input asks. The script's values
    /// stay in the units of the laws the script itself selects.
    Engage {
        /// The axis (not the speed axis).
        axis: Axis,
        /// The law.
        law: crate::laws::Law,
    },
}

/// A scripted event.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScriptEvent {
    /// When, s.
    pub at_s: f64,
    /// What.
    pub action: EventAction,
    /// Its line in the script (for warnings).
    pub line: usize,
}

impl ScriptEvent {
    /// The step it applies at with step `dt_s`.
    pub fn step(&self, dt_s: f64) -> u64 {
        (self.at_s / dt_s).round().max(0.0) as u64
    }
}

/// Pilot controls at one instant (the values a `PilotInput` carries): what a script, the
/// keyboard or a game controller gives and what the FCS reads.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PilotValues {
    /// Lateral stick, −1..1.
    pub roll: f64,
    /// Longitudinal stick, −1..1.
    pub pitch: f64,
    /// Pedals, −1..1.
    pub yaw: f64,
    /// Lever, 0..1.
    pub throttle: f64,
    /// Transition lever, 0..1.
    pub transition: f64,
    /// Button bit field.
    pub buttons: u32,
    /// Flight mode (0: the FCS default).
    pub mode: u32,
}

impl Default for PilotValues {
    /// Centred sticks, lever at its centre (0.5: zero climb rate under VRC).
    fn default() -> Self {
        PilotValues { roll: 0.0, pitch: 0.0, yaw: 0.0, throttle: 0.5, transition: 0.0, buttons: 0, mode: 0 }
    }
}

/// A loaded pilot script.
#[derive(Clone, Debug)]
pub struct PilotScript {
    /// Units of the axis values.
    pub units: ScriptUnits,
    /// Pitch, roll, yaw, vertical ([`Axis::ALL`] order), in the script's units.
    pub axes: [Profile; 4],
    /// Transition lever (stick units).
    pub transition: Profile,
    /// (time, value) steps of the button field, sorted.
    pub buttons: Vec<(f64, u32)>,
    /// (time, value) steps of the mode, sorted.
    pub mode: Vec<(f64, u32)>,
    /// Events, sorted by time.
    pub events: Vec<ScriptEvent>,
    /// Laws engaged in flight (`[[law]]`).
    pub law_events: LawEvents,
    laws: LawSelection,
    scaling: CommandScaling,
}

// ---- raw form: every field optional and spanned, so each error has its line ----

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScript {
    units: Option<Spanned<String>>,
    pitch: Option<Vec<Spanned<RawSegment>>>,
    roll: Option<Vec<Spanned<RawSegment>>>,
    yaw: Option<Vec<Spanned<RawSegment>>>,
    vertical: Option<Vec<Spanned<RawSegment>>>,
    transition: Option<Vec<Spanned<RawSegment>>>,
    buttons: Option<Vec<Spanned<RawSwitch>>>,
    mode: Option<Vec<Spanned<RawSwitch>>>,
    event: Option<Vec<Spanned<RawEvent>>>,
    law: Option<Vec<Spanned<RawLaw>>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSegment {
    kind: Spanned<String>,
    at_s: Option<Spanned<f64>>,
    from_s: Option<Spanned<f64>>,
    to_s: Option<Spanned<f64>>,
    value: Option<Spanned<f64>>,
    to: Option<Spanned<f64>>,
    width_s: Option<Spanned<f64>>,
    amplitude: Option<Spanned<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSwitch {
    at_s: Spanned<f64>,
    value: Spanned<u32>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawEvent {
    at_s: Spanned<f64>,
    action: Spanned<String>,
    effector: Option<Spanned<String>>,
    value: Option<Spanned<f64>>,
    wind_ned_m_s: Option<Spanned<[f64; 3]>>,
    axis: Option<Spanned<Axis>>,
    law: Option<Spanned<crate::laws::Law>>,
}

/// Error builder: file name and text, to turn spans into lines.
struct Where<'a> {
    path: &'a str,
    text: &'a str,
}

impl Where<'_> {
    fn at(&self, span: Range<usize>, why: impl Into<String>) -> ControlError {
        // Messages quote the file's values: a 10 MB string must not come back whole.
        let why = vtol_dynamics::limits::shorten_quoted_values(&why.into());
        ControlError::File { path: self.path.to_string(), line: line_of_offset(self.text, span.start), why }
    }

    /// A required field: its value, or an error at `owner`'s line.
    fn need(&self, f: &Option<Spanned<f64>>, name: &str, owner: &Spanned<String>, ctx: &str) -> Result<Spanned<f64>, ControlError> {
        let v = f.clone().ok_or_else(|| self.at(owner.span(), format!("{ctx}: missing field `{name}`")))?;
        if !v.get_ref().is_finite() {
            return Err(self.at(v.span(), format!("{ctx}: {name} = {} must be finite", v.get_ref())));
        }
        Ok(v)
    }

    fn finite(&self, v: &Spanned<f64>, what: &str) -> Result<f64, ControlError> {
        if !v.get_ref().is_finite() {
            return Err(self.at(v.span(), format!("{what} = {} must be finite", v.get_ref())));
        }
        Ok(*v.get_ref())
    }
}

impl PilotScript {
    /// Checks a pilot script (module doc) from its text (`path` names it in errors):
    /// every problem is reported as `file:line: reason`.
    pub fn parse(
        text: &str,
        path: &Path,
        laws: &LawSelection,
        scaling: &CommandScaling,
        aircraft: &Aircraft,
    ) -> Result<PilotScript, ControlError> {
        let name = path.display().to_string();
        let w = Where { path: &name, text };
        let raw: RawScript = vtol_dynamics::toml_located::from_str(text).map_err(|e| {
            let mut why = e.describe();
            if e.message.starts_with("unknown field") {
                why = format!("{why} (an axis is one of pitch, roll, yaw, vertical, transition)");
            }
            ControlError::File { path: name.clone(), line: e.line(text).unwrap_or(0), why }
        })?;
        let units = match &raw.units {
            None => ScriptUnits::Command,
            Some(u) => match u.get_ref().as_str() {
                "command" => ScriptUnits::Command,
                "stick" => ScriptUnits::Stick,
                other => return Err(w.at(u.span(), format!("unknown units `{other}` (command or stick)"))),
            },
        };
        let mut script = PilotScript {
            units,
            axes: Default::default(),
            transition: Profile::default(),
            buttons: Vec::new(),
            mode: Vec::new(),
            events: Vec::new(),
            law_events: LawEvents::parse(raw.law.as_deref().unwrap_or(&[]), &name, text, laws)?,
            laws: *laws,
            scaling: *scaling,
        };
        if let (false, Some(first)) = (script.law_events.is_empty(), raw.mode.as_deref().and_then(|m| m.first())) {
            let why = "a script with [[law]] events cannot also set [[mode]]: both are the pilot input's mode";
            return Err(w.at(first.get_ref().at_s.span(), why));
        }
        let lists = [&raw.pitch, &raw.roll, &raw.yaw, &raw.vertical];
        for (i, axis) in Axis::ALL.into_iter().enumerate() {
            let centre = if axis == Axis::Vertical && units == ScriptUnits::Stick { 0.5 } else { 0.0 };
            let range = |t: f64, v: f64| script.stick_of(axis, v, t);
            let limits = if axis == Axis::Vertical { (0.0, 1.0) } else { (-1.0, 1.0) };
            script.axes[i] = profile(&w, lists[i].as_deref().unwrap_or(&[]), axis.name(), centre, &range, limits)?;
        }
        let lever = |_, v: f64| script.lever_of(v);
        script.transition = profile(&w, raw.transition.as_deref().unwrap_or(&[]), "transition", 0.0, &lever, (0.0, 1.0))?;
        script.buttons = switches(&w, raw.buttons.as_deref().unwrap_or(&[]), "buttons")?;
        script.mode = switches(&w, raw.mode.as_deref().unwrap_or(&[]), "mode")?;
        for ev in raw.event.as_deref().unwrap_or(&[]) {
            script.events.push(event(&w, ev, aircraft)?);
        }
        script.events.sort_by(|a, b| a.at_s.total_cmp(&b.at_s));
        Ok(script)
    }

    /// The laws in force at `t`, s: the session's, and those `[[law]]` events engaged.
    pub fn laws_at(&self, t: f64) -> LawSelection {
        self.law_events.at(&self.laws, t)
    }

    /// Transition-lever position of a value in the script's units: in command units under a
    /// speed law, an airspeed (m/s) over the full-lever airspeed; else the lever itself.
    fn lever_of(&self, value: f64) -> f64 {
        match (self.units, self.laws.speed) {
            (ScriptUnits::Command, Some(law)) => value / self.scaling.stick_to_command(Axis::Speed, law, 1.0),
            _ => value,
        }
    }

    /// Stick position of a value of `axis` at `t` in the script's units (not clamped).
    fn stick_of(&self, axis: Axis, value: f64, t: f64) -> f64 {
        match self.units {
            ScriptUnits::Stick => value,
            ScriptUnits::Command => {
                let law = self.laws_at(t).of(axis);
                let si = CommandScaling::edge_to_si(law, value);
                // Unclamped: one unit of stick commands stick_to_command(1) − stick_to_command(0).
                let centre = if axis == Axis::Vertical { 0.5 } else { 0.0 };
                let per_stick = self.scaling.stick_to_command(axis, law, centre + 1.0) - self.scaling.stick_to_command(axis, law, centre);
                centre + si / per_stick
            }
        }
    }

    /// The stick value of `axis` at time `t`, s.
    pub fn axis_at(&self, axis: Axis, t: f64) -> f64 {
        let i = Axis::ALL.iter().position(|a| *a == axis).unwrap_or(0);
        let v = self.axes[i].value_at(t);
        match self.units {
            ScriptUnits::Stick => v,
            ScriptUnits::Command => {
                let law = self.laws_at(t).of(axis);
                self.scaling.command_to_stick(axis, law, CommandScaling::edge_to_si(law, v))
            }
        }
    }

    /// The command at the edge (deg, deg/s, m/s of the axis's law) of `axis` at `t`.
    pub fn command_at(&self, axis: Axis, t: f64) -> f64 {
        let law = self.laws_at(t).of(axis);
        CommandScaling::si_to_edge(law, self.scaling.stick_to_command(axis, law, self.axis_at(axis, t)))
    }

    /// Every pilot control at simulation time `t`, s.
    pub fn input_at(&self, t: f64) -> PilotValues {
        let switch = |list: &[(f64, u32)]| list.iter().take_while(|(at, _)| t >= at - TIME_TOLERANCE_S).last().map_or(0, |(_, v)| *v);
        PilotValues {
            pitch: self.axis_at(Axis::Pitch, t),
            roll: self.axis_at(Axis::Roll, t),
            yaw: self.axis_at(Axis::Yaw, t),
            throttle: self.axis_at(Axis::Vertical, t),
            transition: self.lever_of(self.transition.value_at(t)).clamp(0.0, 1.0),
            buttons: switch(&self.buttons),
            mode: if self.law_events.is_empty() { switch(&self.mode) } else { self.law_events.mode_at(&self.laws, t) },
        }
    }

    /// A schedule of this script's events for a session of step `dt_s`.
    pub fn schedule(&self, dt_s: f64) -> EventSchedule {
        EventSchedule::new(&self.events, dt_s)
    }
}

fn profile(
    w: &Where,
    raw: &[Spanned<RawSegment>],
    axis: &str,
    centre: f64,
    stick: &dyn Fn(f64, f64) -> f64,
    (lo, hi): (f64, f64),
) -> Result<Profile, ControlError> {
    let mut segs: Vec<(Segment, Range<usize>)> = Vec::new();
    for s in raw {
        let r = s.get_ref();
        let kind = &r.kind;
        let ctx = format!("{axis} {}", kind.get_ref());
        let need = |f: &Option<Spanned<f64>>, n: &str| w.need(f, n, kind, &ctx);
        let allowed: &[&str] = match kind.get_ref().as_str() {
            "step" => &["at_s", "value"],
            "ramp" => &["from_s", "to_s", "to"],
            "doublet" => &["at_s", "width_s", "amplitude"],
            "hold" => &["from_s", "to_s", "value"],
            other => return Err(w.at(kind.span(), format!("{axis}: unknown segment kind `{other}` (step, ramp, doublet or hold)"))),
        };
        let given = [
            ("at_s", &r.at_s),
            ("from_s", &r.from_s),
            ("to_s", &r.to_s),
            ("value", &r.value),
            ("to", &r.to),
            ("width_s", &r.width_s),
            ("amplitude", &r.amplitude),
        ];
        if let Some((n, Some(f))) = given.iter().find(|(n, f)| f.is_some() && !allowed.contains(n)) {
            return Err(
                w.at(f.span(), format!("{ctx}: field `{n}` does not belong to a {} (fields: {})", kind.get_ref(), allowed.join(", ")))
            );
        }
        let seg = match kind.get_ref().as_str() {
            "step" => Segment::Step { at_s: *need(&r.at_s, "at_s")?.get_ref(), value: *need(&r.value, "value")?.get_ref() },
            "ramp" | "hold" => {
                let from = need(&r.from_s, "from_s")?;
                let to_s = need(&r.to_s, "to_s")?;
                if *to_s.get_ref() <= *from.get_ref() {
                    return Err(w.at(to_s.span(), format!("{ctx}: to_s = {} must be after from_s = {}", to_s.get_ref(), from.get_ref())));
                }
                if kind.get_ref() == "ramp" {
                    Segment::Ramp { from_s: *from.get_ref(), to_s: *to_s.get_ref(), to: *need(&r.to, "to")?.get_ref() }
                } else {
                    Segment::Hold { from_s: *from.get_ref(), to_s: *to_s.get_ref(), value: *need(&r.value, "value")?.get_ref() }
                }
            }
            _ => {
                let width = need(&r.width_s, "width_s")?;
                if *width.get_ref() <= 0.0 {
                    return Err(w.at(width.span(), format!("{ctx}: width_s = {} must be positive", width.get_ref())));
                }
                Segment::Doublet {
                    at_s: *need(&r.at_s, "at_s")?.get_ref(),
                    width_s: *width.get_ref(),
                    amplitude: *need(&r.amplitude, "amplitude")?.get_ref(),
                }
            }
        };
        if seg.start() < 0.0 {
            return Err(w.at(kind.span(), format!("{ctx}: starts at {} s, before the session starts (0 s)", seg.start())));
        }
        segs.push((seg, kind.span()));
    }
    segs.sort_by(|a, b| a.0.start().total_cmp(&b.0.start()));
    let mut level = centre;
    let mut prev: Option<Segment> = None;
    for (seg, span) in &segs {
        if let Some(p) = prev {
            let overlap = seg.start() < p.end() - TIME_TOLERANCE_S || (seg.start() - p.start()).abs() <= TIME_TOLERANCE_S;
            if overlap {
                return Err(w.at(
                    span.clone(),
                    format!(
                    "{axis}: segment starting at {} s overlaps the one from {} s to {} s (segments take over in turn and may not overlap)",
                    seg.start(), p.start(), p.end()
                ),
                ));
            }
        }
        // Under the laws in force at its start and at its end (a law may be engaged between).
        for v in seg.extremes(level) {
            for t in [seg.start(), seg.end()] {
                let s = stick(t, v);
                if !(s >= lo - 1e-12 && s <= hi + 1e-12) {
                    return Err(w.at(span.clone(), format!("{axis}: value {v} is beyond full stick (stick {s:.4}, range {lo}..{hi})")));
                }
            }
        }
        level = seg.level_after(level);
        prev = Some(*seg);
    }
    Ok(Profile { centre, segments: segs.into_iter().map(|(s, _)| s).collect() })
}

fn switches(w: &Where, raw: &[Spanned<RawSwitch>], what: &str) -> Result<Vec<(f64, u32)>, ControlError> {
    let mut out = Vec::new();
    for s in raw {
        let at = w.finite(&s.get_ref().at_s, &format!("{what} at_s"))?;
        if at < 0.0 {
            return Err(w.at(s.get_ref().at_s.span(), format!("{what}: at_s = {at} must not be negative")));
        }
        out.push((at, *s.get_ref().value.get_ref()));
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(out)
}

fn event(w: &Where, ev: &Spanned<RawEvent>, aircraft: &Aircraft) -> Result<ScriptEvent, ControlError> {
    let r = ev.get_ref();
    let at_s = w.finite(&r.at_s, "event at_s")?;
    if at_s < 0.0 {
        return Err(w.at(r.at_s.span(), format!("event: at_s = {at_s} must not be negative")));
    }
    let line = line_of_offset(w.text, r.action.span().start);
    let action = r.action.get_ref().as_str();
    let effector = |what: &str| -> Result<usize, ControlError> {
        let name = r.effector.as_ref().ok_or_else(|| w.at(r.action.span(), format!("event {what}: missing field `effector`")))?;
        aircraft.effectors.iter().position(|e| &e.name == name.get_ref()).ok_or_else(|| {
            let names: Vec<&str> = aircraft.effectors.iter().map(|e| e.name.as_str()).collect();
            w.at(name.span(), format!("event {what}: unknown effector `{}` (the aircraft has: {})", name.get_ref(), names.join(", ")))
        })
    };
    let value_si = |i: usize, what: &str, default: Option<f64>| -> Result<f64, ControlError> {
        let e = &aircraft.effectors[i];
        match &r.value {
            None => {
                default.ok_or_else(|| w.at(r.action.span(), format!("event {what}: missing field `value` (in {} for {})", e.unit, e.name)))
            }
            Some(v) => {
                let file = w.finite(v, "event value")?;
                let (lo, hi) = (e.from_si(e.min), e.from_si(e.max));
                if !(file >= lo.min(hi) && file <= hi.max(lo)) {
                    return Err(
                        w.at(v.span(), format!("event {what}: value {file} {} outside the range of {} [{lo}, {hi}]", e.unit, e.name))
                    );
                }
                Ok(e.to_si(file).clamp(e.min, e.max))
            }
        }
    };
    let no_wind = |what: &str| match &r.wind_ned_m_s {
        Some(wv) => Err(w.at(wv.span(), format!("event {what}: wind_ned_m_s belongs to action = \"wind\""))),
        None => Ok(()),
    };
    if action != "engage" {
        if let Some(span) = r.axis.as_ref().map(|a| a.span()).or_else(|| r.law.as_ref().map(|l| l.span())) {
            return Err(w.at(span, format!("event {action}: axis and law belong to action = \"engage\"")));
        }
    }
    let action = match action {
        "engage" => return engage_event(w, r, at_s, line),
        "fail" => {
            no_wind("fail")?;
            let i = effector("fail")?;
            let e = &aircraft.effectors[i];
            let default = matches!(e.kind, EffectorKind::RotorSpeed | EffectorKind::Thrust).then(|| e.clamp(0.0));
            EventAction::Fail { effector: i, value: value_si(i, "fail", default)? }
        }
        "stuck" => {
            no_wind("stuck")?;
            let i = effector("stuck")?;
            EventAction::Stuck { effector: i, value: value_si(i, "stuck", None)? }
        }
        "clear" => {
            no_wind("clear")?;
            if let Some(v) = &r.value {
                return Err(w.at(v.span(), "event clear: takes no value"));
            }
            EventAction::Clear { effector: effector("clear")? }
        }
        "wind" => {
            if let Some(e) = &r.effector {
                return Err(w.at(e.span(), "event wind: takes no effector"));
            }
            let wv = r.wind_ned_m_s.as_ref().ok_or_else(|| w.at(r.action.span(), "event wind: missing field `wind_ned_m_s`"))?;
            if wv.get_ref().iter().any(|v| !v.is_finite()) {
                return Err(w.at(wv.span(), "event wind: wind_ned_m_s must be finite"));
            }
            EventAction::Wind { wind_ned: *wv.get_ref() }
        }
        other => return Err(w.at(r.action.span(), format!("event: unknown action `{other}` (fail, stuck, clear, wind or engage)"))),
    };
    Ok(ScriptEvent { at_s, action, line })
}

/// An `engage` event: an axis (not speed) and a law it can fly, nothing else.
fn engage_event(w: &Where, r: &RawEvent, at_s: f64, line: usize) -> Result<ScriptEvent, ControlError> {
    let other = r.effector.as_ref().map(|e| e.span()).or_else(|| r.value.as_ref().map(|v| v.span()));
    if let Some(span) = other.or_else(|| r.wind_ned_m_s.as_ref().map(|v| v.span())) {
        return Err(w.at(span, "event engage: takes an axis and a law only"));
    }
    let missing = |field: &str| w.at(r.action.span(), format!("event engage: missing field `{field}`"));
    let axis = r.axis.as_ref().ok_or_else(|| missing("axis"))?;
    let law = r.law.as_ref().ok_or_else(|| missing("law"))?;
    let (a, l) = (*axis.get_ref(), *law.get_ref());
    if a == Axis::Speed {
        return Err(w.at(axis.span(), "event engage: the speed axis flies the session's law throughout"));
    }
    if !a.allowed().contains(&l) {
        let allowed: Vec<&str> = a.allowed().iter().map(|l| l.name()).collect();
        return Err(w.at(
            law.span(),
            format!("event engage: law `{}` cannot fly the {} axis (allowed: {})", l.name(), a.name(), allowed.join(", ")),
        ));
    }
    Ok(ScriptEvent { at_s, action: EventAction::Engage { axis: a, law: l }, line })
}

/// When to publish each event: at least [`EVENT_LEAD_STEPS`] before its step.
#[derive(Clone, Debug)]
pub struct EventSchedule {
    events: Vec<ScriptEvent>,
    sent: Vec<bool>,
    dt_s: f64,
}

/// An event to publish now.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DueEvent {
    /// The event.
    pub event: ScriptEvent,
    /// The step it applies at.
    pub apply_at_step: u64,
    /// True when it is published less than the lead before its own step (the session was
    /// already past that point): it then applies later than the script says.
    pub late: bool,
}

impl EventSchedule {
    /// A schedule of `events` for step `dt_s`.
    pub fn new(events: &[ScriptEvent], dt_s: f64) -> EventSchedule {
        EventSchedule { events: events.to_vec(), sent: vec![false; events.len()], dt_s }
    }

    /// The events to publish at step `k`, each once: those with step − lead ≤ k, applied at
    /// their step, or at k + lead when that is later (`late`).
    pub fn due(&mut self, k: u64) -> Vec<DueEvent> {
        let mut out = Vec::new();
        for (e, sent) in self.events.iter().zip(self.sent.iter_mut()) {
            let at = e.step(self.dt_s);
            if *sent || k + EVENT_LEAD_STEPS < at {
                continue;
            }
            *sent = true;
            let earliest = k + EVENT_LEAD_STEPS;
            out.push(DueEvent { event: *e, apply_at_step: at.max(earliest), late: at < earliest });
        }
        out
    }

    /// Marks every event unsent (after a reset of the session).
    pub fn rewind(&mut self) {
        self.sent.fill(false);
    }

    /// Marks unsent again every event applying at or after step `from` (a reset restarts
    /// the session at `from`; earlier events stay done).
    pub fn rewind_from(&mut self, from: u64) {
        for (e, sent) in self.events.iter().zip(self.sent.iter_mut()) {
            if e.step(self.dt_s) >= from {
                *sent = false;
            }
        }
    }

    /// Events not yet published.
    pub fn pending(&self) -> usize {
        self.sent.iter().filter(|s| !**s).count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::laws::Law;
    use vtol_dynamics::model::ActuatorMode;

    fn aircraft() -> Aircraft {
        crate::aircraft::example("lift_cruise.toml", ActuatorMode::External).aircraft
    }

    fn parse(text: &str) -> Result<PilotScript, ControlError> {
        PilotScript::parse(text, Path::new("p.toml"), &LawSelection::default(), &CommandScaling::default(), &aircraft())
    }

    #[test]
    fn segments_at_sample_times() {
        let s = parse(
            "units = \"stick\"\n\
             [[pitch]]\nkind = \"step\"\nat_s = 1.0\nvalue = 0.5\n\
             [[pitch]]\nkind = \"hold\"\nfrom_s = 2.0\nto_s = 3.0\nvalue = -0.2\n\
             [[pitch]]\nkind = \"doublet\"\nat_s = 4.0\nwidth_s = 0.5\namplitude = 0.25\n\
             [[pitch]]\nkind = \"ramp\"\nfrom_s = 6.0\nto_s = 8.0\nto = -0.5\n\
             [[vertical]]\nkind = \"step\"\nat_s = 1.0\nvalue = 0.75\n",
        )
        .unwrap();
        let cases = [
            (0.0, 0.0),
            (0.999, 0.0),
            (1.0, 0.5),
            (1.9, 0.5),
            (2.0, -0.2),
            (2.999, -0.2),
            (3.0, 0.5), // the hold ends: back to the level it interrupted
            (4.0, 0.75),
            (4.499, 0.75),
            (4.5, 0.25),
            (4.999, 0.25),
            (5.0, 0.5),
            (6.0, 0.5),
            (7.0, 0.0), // half-way down the ramp from 0.5 to −0.5
            (8.0, -0.5),
            (100.0, -0.5),
        ];
        for (t, want) in cases {
            let got = s.input_at(t).pitch;
            assert!((got - want).abs() < 1e-12, "t = {t}: {got} vs {want}");
        }
        assert_eq!(s.input_at(0.5).throttle, 0.5);
        assert_eq!(s.input_at(1.0).throttle, 0.75);
        assert_eq!(s.input_at(1.0).roll, 0.0);
        // Step k·dt hits a start written in decimal: 1000 · 0.001 and 3 · 0.1 round off.
        assert_eq!(s.input_at(1000.0 * 0.001).pitch, 0.5);
        assert_eq!(s.input_at(30.0 * 0.1 - 3.0 + 1.0).pitch, 0.5);
    }

    #[test]
    fn command_units_go_through_the_session_laws() {
        let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../sessions/default_pilot.toml")).unwrap();
        let s = parse(&text).unwrap();
        // −5° pitch under ACAH with 20° authority: a quarter push.
        assert!((s.input_at(1.0).pitch + 0.25).abs() < 1e-12);
        assert!((s.command_at(Axis::Pitch, 3.0) + 5.0).abs() < 1e-12);
        assert_eq!(s.input_at(6.0).pitch, 0.0);
        assert!((s.input_at(6.0).roll - 0.5).abs() < 1e-12);
        // 15°/s under RCHH with 30°/s authority: half pedal.
        assert!((s.input_at(11.0).yaw - 0.5).abs() < 1e-12);
        // ±1 m/s under VRC with 3 m/s at full lever (0.5 from centre).
        assert!((s.input_at(16.0).throttle - (0.5 + 1.0 / 6.0)).abs() < 1e-12);
        assert!((s.input_at(21.0).throttle - (0.5 - 1.0 / 6.0)).abs() < 1e-12);
        assert_eq!(s.input_at(26.0).throttle, 0.5);
        assert_eq!(s.input_at(0.0), PilotValues::default());
        // Another law, another unit: pitch under SAS (60°/s authority).
        let laws = LawSelection { pitch: Law::Sas, roll: Law::Sas, ..Default::default() };
        let s = PilotScript::parse(&text, Path::new("p.toml"), &laws, &CommandScaling::default(), &aircraft()).unwrap();
        assert!((s.input_at(1.0).pitch + 5.0 / 60.0).abs() < 1e-12);
    }

    #[test]
    fn the_transition_lever_is_an_airspeed_in_command_units_under_a_speed_law() {
        let text = "units = \"command\"\n[[transition]]\nkind = \"ramp\"\nfrom_s = 0.0\nto_s = 10.0\nto = 30.0\n";
        let laws = LawSelection { speed: Some(Law::Ash), ..Default::default() };
        let scaling = CommandScaling { airspeed_m_s: 40.0, ..Default::default() };
        let s = PilotScript::parse(text, Path::new("t.toml"), &laws, &scaling, &aircraft()).unwrap();
        assert!((s.input_at(10.0).transition - 0.75).abs() < 1e-12);
        assert!((s.input_at(5.0).transition - 0.375).abs() < 1e-12);
        // Beyond the full-lever airspeed: refused, as every value beyond full stick.
        let fast = text.replace("to = 30.0", "to = 50.0");
        assert!(PilotScript::parse(&fast, Path::new("t.toml"), &laws, &scaling, &aircraft()).is_err());
        // Without a speed law the lever stays in stick units.
        let stick = text.replace("to = 30.0", "to = 0.5");
        let s = PilotScript::parse(&stick, Path::new("t.toml"), &LawSelection::default(), &scaling, &aircraft()).unwrap();
        assert_eq!(s.input_at(10.0).transition, 0.5);
    }

    #[test]
    fn events_carry_effector_index_and_si_value() {
        let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../sessions/rotor_failure_pilot.toml")).unwrap();
        let s = parse(&text).unwrap();
        assert_eq!(s.events.len(), 1);
        assert_eq!(s.events[0].action, EventAction::Fail { effector: 2, value: 0.0 });
        assert_eq!(s.input_at(7.0), PilotValues::default());
        // Stuck in rpm → rad/s; wind.
        let s = parse(
            "[[event]]\nat_s = 1.0\naction = \"stuck\"\neffector = \"lift_1\"\nvalue = 600.0\n\
             [[event]]\nat_s = 0.5\naction = \"wind\"\nwind_ned_m_s = [1.0, 2.0, 0.0]\n\
             [[event]]\nat_s = 2.0\naction = \"clear\"\neffector = \"lift_1\"\n",
        )
        .unwrap();
        assert_eq!(s.events[0].action, EventAction::Wind { wind_ned: [1.0, 2.0, 0.0] });
        let EventAction::Stuck { effector: 0, value } = s.events[1].action else { panic!("{:?}", s.events[1]) };
        assert!((value - 600.0 * std::f64::consts::PI / 30.0).abs() < 1e-9);
        assert_eq!(s.events[2].action, EventAction::Clear { effector: 0 });
        let s = parse("[[event]]\nat_s = 6.0\naction = \"engage\"\naxis = \"pitch\"\nlaw = \"att\"\n").unwrap();
        assert_eq!(s.events[0].action, EventAction::Engage { axis: Axis::Pitch, law: Law::Att });
    }

    #[test]
    fn schedule_publishes_early_or_late_with_warning() {
        let ev = |at_s| ScriptEvent { at_s, action: EventAction::Clear { effector: 0 }, line: 1 };
        let mut s = EventSchedule::new(&[ev(5.0), ev(0.1)], 1e-3);
        // Step 0: the 0.1 s event (step 100) is already within the lead: late, at step 200.
        let d = s.due(0);
        assert_eq!(d.len(), 1);
        assert_eq!((d[0].apply_at_step, d[0].late), (200, true));
        assert!(s.due(4799).is_empty());
        let d = s.due(4800);
        assert_eq!((d[0].apply_at_step, d[0].late), (5000, false));
        assert!(s.due(4801).is_empty());
        assert_eq!(s.pending(), 0);
        // Joining past the point: published at once, applied 200 steps on.
        let mut s = EventSchedule::new(&[ev(5.0)], 1e-3);
        let d = s.due(4900);
        assert_eq!((d[0].apply_at_step, d[0].late), (5100, true));
        s.rewind();
        assert_eq!(s.pending(), 1);
    }

    #[test]
    fn every_malformed_case_names_file_and_line() {
        let seg = |body: &str| format!("units = \"stick\"\n[[pitch]]\n{body}");
        let cases: Vec<(String, usize, &str)> = vec![
            ("[[pich]]\nkind = \"step\"\n".into(), 1, "pich"),
            (seg("kind = \"sine\"\nat_s = 1.0\n"), 3, "unknown segment kind `sine`"),
            (seg("kind = \"step\"\nat_s = 1.0\n"), 3, "missing field `value`"),
            (seg("kind = \"doublet\"\nat_s = 1.0\nwidth_s = -0.5\namplitude = 0.1\n"), 5, "width_s = -0.5 must be positive"),
            (seg("kind = \"ramp\"\nfrom_s = 2.0\nto_s = 1.0\nto = 0.1\n"), 5, "must be after from_s"),
            (seg("kind = \"step\"\nat_s = 1.0\nvalue = nan\n"), 5, "must be finite"),
            (seg("kind = \"step\"\nat_s = inf\nvalue = 0.1\n"), 4, "must be finite"),
            ("[[event]]\nat_s = 5.0\naction = \"fail\"\neffector = \"lift_99\"\n".into(), 4, "unknown effector `lift_99`"),
            ("units = \"furlongs\"\n".into(), 1, "unknown units `furlongs`"),
            (seg("kind = \"step\"\nat_s = 1.0\nvalue = 1.5\n"), 3, "beyond full stick"),
            ("[[pitch]]\nkind = \"step\"\nat_s = 1.0\nvalue = -25.0\n".into(), 2, "beyond full stick"),
            (
                seg(
                    "kind = \"doublet\"\nat_s = 1.0\nwidth_s = 0.5\namplitude = 0.7\n[[pitch]]\nkind = \"step\"\nat_s = 0.5\nvalue = 0.5\n",
                ),
                3,
                "beyond full stick",
            ),
            ("units = \"stick\"\n[[vertical]]\nkind = \"step\"\nat_s = 1.0\nvalue = -0.1\n".into(), 3, "range 0..1"),
            (
                seg("kind = \"hold\"\nfrom_s = 1.0\nto_s = 3.0\nvalue = 0.1\n[[pitch]]\nkind = \"step\"\nat_s = 2.0\nvalue = 0.2\n"),
                8,
                "overlaps",
            ),
            (seg("kind = \"step\"\nat_s = 1.0\nvalue = 0.1\nwidth_s = 2.0\n"), 6, "does not belong"),
            (seg("kind = \"step\"\nat_s = 1.0\nvalue = 0.1\nbogus = 2\n"), 6, "bogus"),
            ("[[event]]\nat_s = 5.0\naction = \"explode\"\neffector = \"lift_1\"\n".into(), 3, "unknown action"),
            ("[[event]]\nat_s = 5.0\naction = \"engage\"\naxis = \"yaw\"\nlaw = \"acah\"\n".into(), 5, "cannot fly the yaw axis"),
            ("[[event]]\nat_s = 5.0\naction = \"engage\"\naxis = \"pitch\"\n".into(), 3, "missing field `law`"),
            ("[[event]]\nat_s = 5.0\naction = \"wind\"\nwind_ned_m_s = [0.0, 0.0, 0.0]\naxis = \"pitch\"\n".into(), 5, "belong to action"),
            ("[[event]]\nat_s = 5.0\naction = \"stuck\"\neffector = \"lift_1\"\n".into(), 3, "missing field `value`"),
            ("[[event]]\nat_s = 5.0\naction = \"stuck\"\neffector = \"lift_1\"\nvalue = 9000.0\n".into(), 5, "outside the range"),
            ("[[event]]\nat_s = 5.0\naction = \"fail\"\neffector = \"elevator\"\n".into(), 3, "missing field `value`"),
            ("[[event]]\nat_s = 5.0\naction = \"wind\"\n".into(), 3, "wind_ned_m_s"),
            ("[[event]]\nat_s = -1.0\naction = \"clear\"\neffector = \"lift_1\"\n".into(), 2, "negative"),
            ("[[pitch]\n".into(), 1, ""),
        ];
        for (text, line, needle) in cases {
            let e = match parse(&text) {
                Ok(_) => panic!("accepted:\n{text}"),
                Err(e) => e.to_string(),
            };
            assert!(e.starts_with(&format!("p.toml:{line}:")), "want line {line}: {e}\n{text}");
            assert!(e.contains(needle), "want {needle:?}: {e}");
        }
    }
}
