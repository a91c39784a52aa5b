//! Fixture of the bridges' bus-loop tests (the unit tests of `fcs` and `allocation`, and
//! `tests/actuators_loop.rs`): the repository's quadrotor in a lockstep session over the
//! in-process transport, the context of the bridge under test, its aircraft and hover trim,
//! and a bus on which the test plays the bridge's neighbours. Not for production use.

use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use vtol_bus::{self as bus, Bus, InProcessConfig, TransportConfig};
use vtol_control::MeasuredState;
use vtol_dynamics::dynamics::Environment;
use vtol_dynamics::trim::{trim, FlightCondition, TrimOptions, TrimResult};
use vtol_messages::TrimPoint;

use vtol_control::LoadedAircraft;

use crate::context::BridgeContext;
use crate::session::{Session, SessionFile};

/// A bridge's context in a test session, and the test's own bus.
pub struct LoopFixture {
    /// The session (`aircraft/quadrotor.toml`, in-process, 1 s).
    pub session: Session,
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
    /// The fixture for bridge `bridge` in session `name`; `extra` is appended to the session
    /// file (e.g. `"[allocation]\nstatus_wait_s = 0.3\n"`).
    pub fn new(bridge: &str, name: &str, extra: &str) -> Self {
        let aircraft = Path::new(env!("CARGO_MANIFEST_DIR")).join("../aircraft/quadrotor.toml");
        let text = format!(
            "name = \"{name}\"\naircraft = {:?}\nduration_s = 1.0\n[transport]\nkind = \"in_process\"\n\
             [pilot]\nscript = \"unused.toml\"\n{extra}",
            aircraft.display().to_string()
        );
        let session = Session::parse(&text, &std::env::temp_dir().join(format!("{name}.toml"))).expect("test session");
        let ctx = crate::launch::context(&session, bridge, &[], &[]).expect("bridge context");
        let loaded = ctx.load_aircraft().expect("quadrotor");
        let hover =
            trim(&loaded.aircraft, &FlightCondition::level(0.0), &Environment::default(), &TrimOptions::default()).expect("hover trim");
        let bus = bus::connect(&TransportConfig::InProcess(InProcessConfig::default()), &ctx.session, "test-node").expect("in-process bus");
        LoopFixture { session, ctx, loaded, hover, bus }
    }

    /// The aircraft hash every message of the session carries.
    pub fn hash(&self) -> u64 {
        self.loaded.hash
    }

    /// Runs the bridge's loop `run` on a thread until the returned flag is set.
    pub fn spawn<R: Send + 'static>(&self, run: fn(&BridgeContext, &SessionFile, &AtomicBool) -> R) -> (Arc<AtomicBool>, JoinHandle<R>) {
        let stop = Arc::new(AtomicBool::new(false));
        let (ctx, file, flag) = (self.ctx.clone(), self.session.file.clone(), stop.clone());
        (stop, std::thread::spawn(move || run(&ctx, &file, &flag)))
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

/// `s` seconds from now.
pub fn until(s: f64) -> Instant {
    Instant::now() + Duration::from_secs_f64(s)
}
