//! Fixture of the bridges' bus-loop tests (the unit tests of `fcs` and `allocation`, and
//! `tests/actuators_loop.rs`): the repository's quadrotor in a lockstep session over the
//! in-process transport, the context of the bridge under test, its aircraft and hover trim,
//! and a bus on which the test plays the bridge's neighbours. Not for production use.

use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use vtol_bus::launcher::PlanContext;
use vtol_bus::TransportKind;
use vtol_bus::{self as bus, Bus, InProcessConfig, TransportConfig};
use vtol_control::MeasuredState;
use vtol_dynamics::dynamics::Environment;
use vtol_dynamics::trim::{trim, FlightCondition, TrimOptions, TrimResult};
use vtol_messages::{Pacing, TrimPoint};

use vtol_control::LoadedAircraft;

use serde::Deserialize;
use vtol_control::actuators::ActuatorOptions;
use vtol_control::allocation::AllocationOptions;
use vtol_control::fcs::FcsOptions;
use vtol_control::pilot::PilotOptions;
use vtol_control::plan::{ActuatorsPlan, AllocationPlan, FcsPlan, PilotPlan};

use crate::context::BridgeContext;

/// The bridges' own tables of a test session (`[pilot]`, `[fcs]`, `[allocation]`,
/// `[actuators]`), as the launcher would put them in their plans.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(default)]
pub struct Tables {
    /// `[pilot]`.
    pub pilot: PilotOptions,
    /// `[fcs]`.
    pub fcs: FcsOptions,
    /// `[allocation]`.
    pub allocation: AllocationOptions,
    /// `[actuators]`.
    pub actuators: ActuatorOptions,
    /// `[schedule]`.
    pub schedule: Option<vtol_control::schedule::ScheduleOptions>,
}

/// A bridge's own options, taken from a fixture's tables (every neighbour runs).
pub trait FixturePlan: Clone + Send + 'static {
    /// The plan of this bridge in `tables`.
    fn from_tables(tables: &Tables) -> Self;
}

impl FixturePlan for PilotPlan {
    fn from_tables(t: &Tables) -> Self {
        PilotPlan { pilot: t.pilot.clone(), laws: t.fcs.laws, scaling: t.fcs.scaling }
    }
}

impl FixturePlan for FcsPlan {
    fn from_tables(t: &Tables) -> Self {
        FcsPlan { fcs: t.fcs.clone(), pilot_enabled: true, schedule: t.schedule.clone() }
    }
}

impl FixturePlan for AllocationPlan {
    fn from_tables(t: &Tables) -> Self {
        AllocationPlan { allocation: t.allocation.clone(), actuators_enabled: true, schedule: t.schedule.clone() }
    }
}

impl FixturePlan for ActuatorsPlan {
    fn from_tables(t: &Tables) -> Self {
        ActuatorsPlan { actuators: t.actuators.clone() }
    }
}

/// A bridge's context in a test session, and the test's own bus.
pub struct LoopFixture {
    /// The bridges' tables of the session (`extra`).
    pub tables: Tables,
    /// The context of the bridge under test.
    pub ctx: BridgeContext,
    /// Its aircraft (external actuators, as the bridge loads it).
    pub loaded: LoadedAircraft,
    /// The aircraft trimmed in hover.
    pub hover: TrimResult,
    /// The test's bus (process `test-node`).
    pub bus: Bus,
}

impl LoopFixture {
    /// The fixture for bridge `bridge` in session `name` (the quadrotor, lockstep, in-process);
    /// `extra` holds the bridges' tables (e.g. `"[allocation]\nstatus_wait_s = 0.3\n"`).
    pub fn new(bridge: &str, name: &str, extra: &str) -> Self {
        let aircraft = Path::new(env!("CARGO_MANIFEST_DIR")).join("../aircraft/quadrotor.toml");
        let tables: Tables = toml::from_str(extra).expect("test tables");
        let ctx = context(name, bridge, &aircraft, TransportKind::InProcess);
        let loaded = ctx.load_aircraft().expect("quadrotor");
        let hover =
            trim(&loaded.aircraft, &FlightCondition::level(0.0), &Environment::default(), &TrimOptions::default()).expect("hover trim");
        let bus = bus::connect(&TransportConfig::InProcess(InProcessConfig::default()), &ctx.session, "test-node").expect("in-process bus");
        LoopFixture { tables, ctx, loaded, hover, bus }
    }

    /// The aircraft hash every message of the session carries.
    pub fn hash(&self) -> u64 {
        self.loaded.hash
    }

    /// Runs the bridge's loop `run` on a thread until the returned flag is set.
    pub fn spawn<P: FixturePlan, R: Send + 'static>(
        &self,
        run: fn(&BridgeContext, &P, &AtomicBool) -> R,
    ) -> (Arc<AtomicBool>, JoinHandle<R>) {
        let stop = Arc::new(AtomicBool::new(false));
        let (ctx, plan, flag) = (self.ctx.clone(), P::from_tables(&self.tables), stop.clone());
        (stop, std::thread::spawn(move || run(&ctx, &plan, &flag)))
    }
}

/// The `TrimPoint` the node would announce for a trim (state and effector values; header
/// and requested condition left at zero).
pub fn trim_point(t: &TrimResult) -> TrimPoint {
    let s = MeasuredState::from_state(&t.state);
    let mut m = TrimPoint::default();
    m.converged = 1;
    m.position_ned = s.position_ned;
    m.velocity_body = s.velocity_body;
    m.quaternion = s.quaternion;
    m.body_rates = s.body_rates;
    m.velocity_ned = s.velocity_ned;
    m.euler = s.euler;
    m.effector_count = t.effectors.len() as u32;
    m.effector_value[..t.effectors.len()].copy_from_slice(&t.effectors);
    m
}

/// The context of process `process` in a lockstep test session `session` of `aircraft`
/// (1 ms step) over `transport`, as a launcher's plan would give it.
pub fn context(session: &str, process: &str, aircraft: &Path, transport: TransportKind) -> BridgeContext {
    crate::launch::context(&plan_context(session, aircraft, transport), process).expect("bridge context")
}

/// The plan context of a lockstep test session `session` of `aircraft` (1 ms step).
pub fn plan_context(session: &str, aircraft: &Path, transport: TransportKind) -> PlanContext {
    PlanContext {
        session: session.to_string(),
        transport,
        listen: Vec::new(),
        connect: Vec::new(),
        queue_depth: None,
        zenoh_config: None,
        pacing: Pacing::Lockstep,
        dt_s: 1e-3,
        aircraft: aircraft.to_path_buf(),
        set: Vec::new(),
        outside: Vec::new(),
    }
}

/// `s` seconds from now.
pub fn until(s: f64) -> Instant {
    Instant::now() + Duration::from_secs_f64(s)
}
