//! The pilot bridge: scripted stick profiles (deterministic functions of simulation time),
//! keyboard input (realtime only) and a game controller (feature `gamepad`).
//! Publishes `PilotInput` stamped with the step.

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use vtol_control::laws::{CommandScaling, LawSelection};
use vtol_control::pilot::script::{self, EventSchedule, PilotScript};
use vtol_control::pilot::PilotSource;
use vtol_control::plan::PilotPlan;
use vtol_dynamics::model::Aircraft;
use vtol_messages::{topics, AircraftState, MessageKind, Pacing, PilotInput, ProcessState, SimControl, TrimPoint};

use crate::context::BridgeContext;
use crate::convert;
use crate::error::BridgeError;
use crate::io::{self, HealthReporter, Input, InputCounters, Output};

#[cfg(feature = "gamepad")]
pub mod gamepad;
pub mod keyboard;

/// What the pilot bridge did, printed when it stops.
#[derive(Clone, Debug, Default)]
pub struct PilotReport {
    /// Steps handled (PilotInput published).
    pub steps: u64,
    /// States for a step already handled (skipped).
    pub stale: u64,
    /// Jumps forward to a later step than expected.
    pub resyncs: u64,
    /// Resets seen (new TrimPoint).
    pub resets: u64,
    /// Scripted events published.
    pub events: u64,
    /// Of which published less than the lead before their step (applied late).
    pub late_events: u64,
    /// Messages refused at the inputs.
    pub rejected: u64,
}

impl std::fmt::Display for PilotReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "pilot: {} steps, {} stale, {} resyncs, {} resets, {} events ({} late), {} messages rejected",
            self.steps, self.stale, self.resyncs, self.resets, self.events, self.late_events, self.rejected
        )
    }
}

/// Where the values of each step come from.
enum Source {
    Script(Box<PilotScript>, EventSchedule),
    Keyboard(keyboard::Terminal, keyboard::KeyboardPilot, Instant),
    #[cfg(feature = "gamepad")]
    Gamepad(gamepad::GamepadPilot),
}

/// Message kinds this bridge reads (Health.input_kind order).
pub const INPUT_KINDS: [MessageKind; 2] = [MessageKind::AircraftState, MessageKind::TrimPoint];

fn refuse(why: &str) -> BridgeError {
    BridgeError::Design { what: "pilot".into(), why: why.into() }
}

/// Runs the pilot bridge of a session until `stop` is set: on each new AircraftState of
/// step k, publishes PilotInput stamped k (the script's values at k·dt, or the keyboard's or
/// controller's present values) and the scripted events due ([`EventSchedule`]: SimControl
/// at least [`script::EVENT_LEAD_STEPS`] before its step; a late one is warned about on
/// stderr and applied later). Keyboard and controller need realtime pacing (a human
/// cannot keep a lockstep deterministic); the keyboard needs a terminal on stdin.
pub fn run(ctx: &BridgeContext, plan: &PilotPlan, stop: &AtomicBool) -> Result<PilotReport, BridgeError> {
    let loaded = ctx.load_aircraft()?;
    let dt = ctx.dt_s;
    let interactive = plan.pilot.input != PilotSource::Script;
    if interactive && ctx.pacing != Pacing::Realtime {
        return Err(refuse(&format!(
            "input = \"{}\" needs pacing = \"realtime\" (this session is {}): interactive input cannot be lockstep or free-running",
            match plan.pilot.input {
                PilotSource::Keyboard => "keyboard",
                _ => "gamepad",
            },
            match ctx.pacing {
                Pacing::Lockstep => "lockstep",
                Pacing::Free => "free",
                Pacing::Realtime => "realtime",
            }
        )));
    }
    let mut source = match plan.pilot.input {
        PilotSource::Script => {
            let script = script_for_session(plan, &loaded.aircraft)?;
            let schedule = script.schedule(dt);
            Source::Script(Box::new(script), schedule)
        }
        PilotSource::Keyboard => Source::Keyboard(keyboard::Terminal::open()?, keyboard::KeyboardPilot::default(), Instant::now()),
        #[cfg(feature = "gamepad")]
        PilotSource::Gamepad => Source::Gamepad(gamepad::GamepadPilot::open()?),
        #[cfg(not(feature = "gamepad"))]
        PilotSource::Gamepad => {
            return Err(refuse("input = \"gamepad\" needs vtol-bridges built with `--features gamepad` (and libudev-dev)"))
        }
    };
    let hash = loaded.hash;
    let bus = ctx.connect()?;
    let s = &ctx.session;
    let mut state_in: Input<AircraftState> = Input::new(&bus, &topics::aircraft_state(s), hash)?;
    let mut trim_in: Input<TrimPoint> = Input::new(&bus, &topics::trim_point(s), hash)?;
    let mut pilot_out: Output<PilotInput> = Output::new(&bus, &topics::pilot_input(s), hash)?;
    let mut control_out: Output<SimControl> = Output::new(&bus, &topics::sim_control(s), hash)?;
    let mut health = HealthReporter::new(&bus, ctx.pacing, &INPUT_KINDS)?;
    health.set_state(ProcessState::Running);
    let lockstep = ctx.pacing == Pacing::Lockstep;

    let mut counters = InputCounters::default();
    let mut report = PilotReport::default();
    let mut trim: Option<TrimPoint> = None;
    let mut last_step: Option<u64> = None;
    let mut quit = false;

    let result = (|| -> Result<(), BridgeError> {
        while !stop.load(Ordering::Relaxed) && !quit {
            if let Some(tp) = trim_in.latest(&mut counters)? {
                let new = trim.as_ref().is_some_and(|t| {
                    t.header.step != tp.header.step
                        || t.source_publisher_id != tp.source_publisher_id
                        || t.source_sequence != tp.source_sequence
                        || t.reason != tp.reason
                });
                if new {
                    // A reset: the node restarts at the trim point's step.
                    report.resets += 1;
                    last_step = tp.header.step.checked_sub(1);
                    if let Source::Script(_, schedule) = &mut source {
                        schedule.rewind_from(tp.header.step);
                    }
                }
                trim = Some(tp);
            }
            if let Source::Keyboard(term, pilot, t0) = &mut source {
                let now = t0.elapsed().as_secs_f64();
                for a in term.poll()? {
                    if a == keyboard::KeyAction::Quit {
                        quit = true;
                    }
                    pilot.apply(a, now);
                }
                pilot.advance(now);
            }
            let next = state_in.next_primary(lockstep, io::next_deadline(&health), &mut counters)?;
            if let Some(st) = next {
                let k = st.header.step;
                let handle = match last_step {
                    Some(l) if k <= l => {
                        report.stale += 1;
                        false
                    }
                    Some(l) if k > l + 1 => {
                        report.resyncs += 1;
                        true
                    }
                    _ => true,
                };
                if handle {
                    let t = k as f64 * dt;
                    let values = match &mut source {
                        Source::Script(script, _) => script.input_at(t),
                        Source::Keyboard(_, pilot, _) => pilot.values(),
                        #[cfg(feature = "gamepad")]
                        Source::Gamepad(pad) => pad.poll(),
                    };
                    let mut m = PilotInput::default();
                    convert::write_pilot_input(&values, &mut m);
                    pilot_out.publish(&mut m, k, t)?;
                    if let Source::Script(_, schedule) = &mut source {
                        for due in schedule.due(k) {
                            if due.late {
                                eprintln!(
                                    "pilot: warning: event of line {} (at {} s, step {}) published at step {}, less than {} steps ahead: applied at step {} instead",
                                    due.event.line,
                                    due.event.at_s,
                                    due.event.step(dt),
                                    k,
                                    script::EVENT_LEAD_STEPS,
                                    due.apply_at_step
                                );
                                report.late_events += 1;
                            }
                            let mut c = convert::sim_control(&due.event, due.apply_at_step);
                            control_out.publish(&mut c, k, t)?;
                            report.events += 1;
                        }
                    }
                    report.steps += 1;
                    last_step = Some(k);
                }
            }
            health.update_counters(&counters);
            let now = Instant::now();
            for (i, at) in [state_in.last_at, trim_in.last_at].iter().enumerate() {
                health.health.input_age[i] = at.map_or(-1.0, |t| now.duration_since(t).as_secs_f64());
            }
            health.tick(last_step.unwrap_or(0), last_step.unwrap_or(0) as f64 * dt)?;
        }
        Ok(())
    })();
    report.rejected = counters.rejected_total();
    let dropped = state_in.dropped() + trim_in.dropped();
    let finished = health.finish(result, &counters, dropped, last_step.unwrap_or(0), last_step.unwrap_or(0) as f64 * dt);
    drop(source);
    finished?;
    Ok(report)
}

/// Reads and checks the script of a session: its `[pilot] script`, with the session's laws
/// and scaling and the aircraft's effector names.
pub fn script_for_session(plan: &PilotPlan, aircraft: &Aircraft) -> Result<PilotScript, BridgeError> {
    let path = plan.pilot.script.as_deref().ok_or_else(|| BridgeError::File {
        path: "session".into(),
        line: 0,
        why: "[pilot] script is required for a scripted pilot".into(),
    })?;
    load_script(path, &plan.laws, &plan.scaling, aircraft)
}

/// Reads (the contract's guarded reader) and checks a pilot script
/// ([`PilotScript::parse`]): every problem is reported as `file:line: reason`.
pub fn load_script(path: &Path, laws: &LawSelection, scaling: &CommandScaling, aircraft: &Aircraft) -> Result<PilotScript, BridgeError> {
    let text =
        vtol_messages::files::read_text(path).map_err(|e| BridgeError::Io { path: path.display().to_string(), why: e.to_string() })?;
    Ok(PilotScript::parse(&text, path, laws, scaling, aircraft)?)
}
