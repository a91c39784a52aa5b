//! The pilot bridge: scripted stick profiles (deterministic functions of simulation time),
//! keyboard input (realtime only) and a game controller (feature `gamepad`).
//! Publishes `PilotInput` stamped with the step.

use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use vtol_control::laws::{CommandScaling, LawSelection};
use vtol_control::pilot::script::{self, EventSchedule, PilotScript};
use vtol_control::pilot::{PilotOptions, PilotSource};
use vtol_control::plan::PilotPlan;
use vtol_dynamics::model::Aircraft;
use vtol_messages::{topics, AircraftState, MessageKind, Pacing, PilotInput, ProcessState, SimControl, TrimPoint};

use crate::bridge_loop::{self, Bridge, LoopOptions, Port, Turn};
use crate::context::BridgeContext;
use crate::convert;
use crate::error::BridgeError;
use crate::io::{Input, Output, Published};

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
    /// What it published, by topic (Health included).
    pub published: Published,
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

/// The pilot's bridge: its inputs, outputs and source on the shared loop.
struct PilotBridge {
    state_in: Input<AircraftState>,
    trim_in: Input<TrimPoint>,
    pilot_out: Output<PilotInput>,
    control_out: Output<SimControl>,
    source: Source,
    dt: f64,
    trim: Option<TrimPoint>,
    report: PilotReport,
    quit: bool,
}

impl Bridge for PilotBridge {
    type Primary = AircraftState;
    const INPUTS: &'static [MessageKind] = &INPUT_KINDS;

    fn ports(&self) -> Vec<&dyn Port> {
        vec![&self.state_in, &self.trim_in]
    }

    fn primary(&mut self) -> &mut Input<AircraftState> {
        &mut self.state_in
    }

    fn poll(&mut self, turn: &mut Turn) -> Result<(), BridgeError> {
        if let Some(tp) = self.trim_in.latest(&mut turn.counters)? {
            let new = self.trim.as_ref().is_some_and(|t| {
                t.header.step != tp.header.step
                    || t.source_publisher_id != tp.source_publisher_id
                    || t.source_sequence != tp.source_sequence
                    || t.reason != tp.reason
            });
            if new {
                // A reset: the node restarts at the trim point's step.
                self.report.resets += 1;
                turn.restart_at(tp.header.step);
                if let Source::Script(_, schedule) = &mut self.source {
                    schedule.rewind_from(tp.header.step);
                }
            }
            self.trim = Some(tp);
        }
        if let Source::Keyboard(term, pilot, t0) = &mut self.source {
            let now = t0.elapsed().as_secs_f64();
            for a in term.poll()? {
                if a == keyboard::KeyAction::Quit {
                    self.quit = true;
                }
                pilot.apply(a, now);
            }
            pilot.advance(now);
        }
        Ok(())
    }

    fn step(&mut self, st: AircraftState, turn: &mut Turn) -> Result<bool, BridgeError> {
        let (k, dt) = (st.header.step, self.dt);
        let t = k as f64 * dt;
        let values = match &mut self.source {
            Source::Script(script, _) => script.input_at(t),
            Source::Keyboard(_, pilot, _) => pilot.values(),
            #[cfg(feature = "gamepad")]
            Source::Gamepad(pad) => pad.poll(),
        };
        let mut m = PilotInput::default();
        convert::write_pilot_input(&values, &mut m);
        // The events first: the pilot input wakes the FCS (one core: what is published
        // after it waits for the FCS's turn).
        if let Source::Script(_, schedule) = &mut self.source {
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
                    self.report.late_events += 1;
                }
                let mut c = convert::sim_control(&due.event, due.apply_at_step);
                self.control_out.publish(&mut c, k, t)?;
                self.report.events += 1;
            }
        }
        self.report.steps += 1;
        turn.last_time = t;
        self.pilot_out.publish(&mut m, k, t)?;
        Ok(true)
    }

    fn quit(&self) -> bool {
        self.quit
    }

    fn count_published(&self, published: &mut Published) {
        self.pilot_out.count_into(published);
        self.control_out.count_into(published);
    }
}

/// Runs the pilot bridge of a session until `stop` is set: on each new AircraftState of
/// step k, publishes PilotInput stamped k (the script's values at k·dt, or the keyboard's or
/// controller's present values) and the scripted events due ([`EventSchedule`]: SimControl
/// at least [`script::EVENT_LEAD_STEPS`] before its step; a late one is warned about on
/// stderr and applied later). Keyboard and controller need realtime pacing (a human
/// cannot keep a lockstep deterministic); the keyboard needs a terminal on stdin.
pub fn run(ctx: &BridgeContext, plan: &PilotPlan, stop: &AtomicBool) -> Result<PilotReport, BridgeError> {
    run_with(ctx, &plan.pilot, &plan.laws, &plan.scaling, stop)
}

/// [`run`] with the pilot's options (and the FCS laws and scaling its script is read with).
pub fn run_with(
    ctx: &BridgeContext,
    options: &PilotOptions,
    laws: &LawSelection,
    scaling: &CommandScaling,
    stop: &AtomicBool,
) -> Result<PilotReport, BridgeError> {
    let loaded = ctx.load_aircraft()?;
    let dt = ctx.dt_s;
    let interactive = matches!(options.input, PilotSource::Keyboard | PilotSource::Gamepad);
    if interactive && ctx.pacing != Pacing::Realtime {
        return Err(refuse(&format!(
            "input = \"{}\" needs pacing = \"realtime\" (this session is {}): interactive input cannot be lockstep or free-running",
            match options.input {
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
    let source = match options.input {
        PilotSource::Script => {
            let script = script_of(options, laws, scaling, &loaded.aircraft)?;
            let schedule = script.schedule(dt);
            Source::Script(Box::new(script), schedule)
        }
        PilotSource::Keyboard => Source::Keyboard(keyboard::Terminal::open()?, keyboard::KeyboardPilot::with_laws(*laws), Instant::now()),
        #[cfg(feature = "gamepad")]
        PilotSource::Gamepad => Source::Gamepad(gamepad::GamepadPilot::open(*laws)?),
        PilotSource::Cockpit => {
            return Err(refuse("input = \"cockpit\": the cockpit bridge publishes the pilot input (the pilot bridge does not run)"))
        }
        #[cfg(not(feature = "gamepad"))]
        PilotSource::Gamepad => {
            return Err(refuse("input = \"gamepad\" needs vtol-bridges built with `--features gamepad` (and libudev-dev)"))
        }
    };
    let hash = loaded.hash;
    let bus = ctx.connect()?;
    let s = &ctx.session;
    let mut bridge = PilotBridge {
        state_in: Input::new(&bus, &topics::aircraft_state(s), hash)?,
        trim_in: Input::new(&bus, &topics::trim_point(s), hash)?,
        pilot_out: Output::new(&bus, &topics::pilot_input(s), hash)?,
        control_out: Output::new(&bus, &topics::sim_control(s), hash)?,
        source,
        dt,
        trim: None,
        report: PilotReport::default(),
        quit: false,
    };
    let options = LoopOptions { pacing: ctx.pacing, companion: None, initial_state: ProcessState::Running, outside: &ctx.outside };
    let end = bridge_loop::run(&mut bridge, &bus, options, stop);
    let mut report = bridge.report;
    drop(bridge.source);
    let end = end?;
    report.stale = end.stale;
    report.resyncs = end.resyncs;
    report.rejected = end.rejected;
    report.published = end.published;
    Ok(report)
}

/// Reads and checks the script of a session: its `[pilot] script`, with the session's laws
/// and scaling and the aircraft's effector names.
pub fn script_for_session(plan: &PilotPlan, aircraft: &Aircraft) -> Result<PilotScript, BridgeError> {
    script_of(&plan.pilot, &plan.laws, &plan.scaling, aircraft)
}

/// The script of a scripted pilot's options (its `script`, required).
fn script_of(
    options: &PilotOptions,
    laws: &LawSelection,
    scaling: &CommandScaling,
    aircraft: &Aircraft,
) -> Result<PilotScript, BridgeError> {
    let path = options.script.as_deref().ok_or_else(|| BridgeError::File {
        path: "session".into(),
        line: 0,
        why: "[pilot] script is required for a scripted pilot".into(),
    })?;
    load_script(path, laws, scaling, aircraft)
}

/// Reads (the contract's guarded reader) and checks a pilot script
/// ([`PilotScript::parse`]): every problem is reported as `file:line: reason`.
pub fn load_script(path: &Path, laws: &LawSelection, scaling: &CommandScaling, aircraft: &Aircraft) -> Result<PilotScript, BridgeError> {
    let text = vtol_messages::files::read_text(path).map_err(|source| BridgeError::Io { path: path.display().to_string(), source })?;
    Ok(PilotScript::parse(&text, path, laws, scaling, aircraft)?)
}
