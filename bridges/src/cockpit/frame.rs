//! What the cockpit page is sent: the latest values the bridge holds ([`Snapshot`]) turned
//! into one JSON frame ([`Frame`]), in the units a pilot reads (degrees, the aircraft file's
//! effector units) at the edge only (DESIGN.md: radians inside, degrees named so at the edges).
//! Pure: a test builds a frame from messages without a bus or a socket.

use std::collections::BTreeMap;
use std::time::Instant;

use serde::Serialize;
use vtol_control::laws::{Axis, LawSelection};
use vtol_dynamics::model::Aircraft;
use vtol_messages::{
    AircraftState, ControlDemand, EffectorCommand, EffectorDemand, EffectorHealth, EffectorStatus, FailsafeMode, Health, PilotInput,
    ProcessState,
};

/// How an effector is shown: its name, the file's unit and scale, its limits (SI).
#[derive(Clone, Debug, PartialEq)]
pub struct EffectorView {
    /// Name.
    pub name: String,
    /// The aircraft file's unit (`rpm`, `deg`).
    pub unit: String,
    /// SI = scale × file value.
    pub scale: f64,
    /// Lower limit, SI.
    pub min: f64,
    /// Upper limit, SI.
    pub max: f64,
}

/// What does not change during a session: the effectors, the laws, who publishes Health.
#[derive(Clone, Debug)]
pub struct View {
    /// The aircraft's effectors, in `[[effectors]]` order.
    pub effectors: Vec<EffectorView>,
    /// The law of each axis.
    pub laws: LawSelection,
    /// Publisher id → process name (the session's processes and the launcher's monitor).
    pub processes: BTreeMap<u64, String>,
    /// The page's keys pilot the session.
    pub pilots: bool,
}

impl View {
    /// The view of `aircraft` flown with `laws`; `processes` are the session's process names.
    pub fn new(aircraft: &Aircraft, laws: LawSelection, processes: &[String], pilots: bool) -> View {
        let effectors = aircraft
            .effectors
            .iter()
            .map(|e| EffectorView { name: e.name.clone(), unit: e.unit.clone(), scale: e.scale, min: e.min, max: e.max })
            .collect();
        let processes = processes
            .iter()
            .map(String::as_str)
            .chain(["monitor"])
            .map(|n| (vtol_messages::topics::publisher_id(n), n.to_string()))
            .collect();
        View { effectors, laws, processes, pilots }
    }
}

/// The latest message of each kind the bridge received (and when, for Health).
#[derive(Clone, Debug, Default)]
pub struct Snapshot {
    /// Aircraft state.
    pub state: Option<AircraftState>,
    /// Achieved effector values (actuators → node).
    pub command: Option<EffectorCommand>,
    /// Demanded effector values (allocation → actuators).
    pub demand: Option<EffectorDemand>,
    /// Effector health.
    pub status: Option<EffectorStatus>,
    /// The FCS's wrench demand.
    pub control: Option<ControlDemand>,
    /// The pilot input on the bus (the cockpit's own when it pilots).
    pub pilot: Option<PilotInput>,
    /// The last Health of each publisher, and when it came.
    pub health: BTreeMap<u64, (Health, Instant)>,
}

/// Attitude and flight path, as the primary flight display shows them.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Flight {
    /// Bank, deg (right wing down positive).
    pub roll_deg: f64,
    /// Pitch, deg (nose up positive).
    pub pitch_deg: f64,
    /// Heading (yaw of the ZYX Euler angles), deg in [0, 360).
    pub heading_deg: f64,
    /// True airspeed, m/s.
    pub airspeed_m_s: f64,
    /// Altitude, m.
    pub altitude_m: f64,
    /// Vertical speed, m/s (climb positive: −v_down).
    pub vertical_speed_m_s: f64,
    /// Angle of attack, deg.
    pub alpha_deg: f64,
    /// Sideslip, deg.
    pub beta_deg: f64,
}

/// A yaw angle as a heading in [0, 360) deg: a yaw a hair below 0 is 0, not 360.
pub fn heading_deg(yaw_rad: f64) -> f64 {
    let h = yaw_rad.to_degrees().rem_euclid(360.0);
    if h >= 360.0 - 1e-9 {
        0.0
    } else {
        h
    }
}

impl Flight {
    /// From a state.
    pub fn of(s: &AircraftState) -> Flight {
        Flight {
            roll_deg: s.euler[0].to_degrees(),
            pitch_deg: s.euler[1].to_degrees(),
            heading_deg: heading_deg(s.euler[2]),
            airspeed_m_s: s.airspeed,
            altitude_m: s.altitude,
            vertical_speed_m_s: -s.velocity_ned[2],
            alpha_deg: s.alpha.to_degrees(),
            beta_deg: s.beta.to_degrees(),
        }
    }
}

/// The pilot's sticks and levers (normalized).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Sticks {
    /// Lateral stick, −1 to 1.
    pub roll: f64,
    /// Longitudinal stick, −1 (push) to 1 (pull).
    pub pitch: f64,
    /// Pedals, −1 to 1.
    pub yaw: f64,
    /// Vertical lever, 0 to 1.
    pub throttle: f64,
    /// Transition lever, 0 (hover) to 1 (cruise).
    pub transition: f64,
}

/// One effector's bar.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EffectorFrame {
    /// Name.
    pub name: String,
    /// Unit of the values below (the aircraft file's).
    pub unit: String,
    /// Achieved value (EffectorCommand), if one came.
    pub value: Option<f64>,
    /// Demanded value (EffectorDemand), if one came.
    pub demand: Option<f64>,
    /// Lower limit.
    pub min: f64,
    /// Upper limit.
    pub max: f64,
    /// The demand lies beyond a limit, or the achieved value sits on one.
    pub saturated: bool,
    /// `healthy`, `failed` or `stuck`.
    pub health: &'static str,
}

/// One process's Health.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ProcessFrame {
    /// Name (or the publisher id in hex when it is no process of the session).
    pub name: String,
    /// State (`Running`, `Failsafe`, ...).
    pub state: String,
    /// Active failsafe (`None` when none).
    pub failsafe: String,
    /// Step of its last report.
    pub step: u64,
    /// Wall-clock age of its last report, s.
    pub age_s: f64,
    /// Realtime deadline misses so far.
    pub overruns: u64,
}

/// The FCS's wrench demand, body axes FRD.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Wrench {
    /// Force, N.
    pub force_n: [f64; 3],
    /// Moment, N·m.
    pub moment_n_m: [f64; 3],
}

/// One frame of the page's event stream.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Frame {
    /// Step of the state shown (none before the first state).
    pub step: Option<u64>,
    /// Its simulation time, s.
    pub time_s: Option<f64>,
    /// Attitude and flight path.
    pub flight: Option<Flight>,
    /// The law of each axis.
    pub laws: BTreeMap<&'static str, &'static str>,
    /// The pilot input on the bus.
    pub pilot: Option<Sticks>,
    /// The page's keys pilot the session.
    pub page_pilots: bool,
    /// The FCS's demand.
    pub demand: Option<Wrench>,
    /// Every effector.
    pub effectors: Vec<EffectorFrame>,
    /// Failed or stuck effectors, one line each.
    pub failures: Vec<String>,
    /// Every process heard from.
    pub processes: Vec<ProcessFrame>,
}

/// Relative margin within which an achieved value counts as sitting on its limit.
const ON_LIMIT: f64 = 1e-3;

impl Frame {
    /// The frame of `snap` seen through `view`, at wall-clock `now` (Health ages).
    pub fn build(view: &View, snap: &Snapshot, now: Instant) -> Frame {
        let laws = Axis::ALL.iter().map(|&a| (a.name(), view.laws.of(a).name())).collect();
        let count = |n: u32| n as usize;
        let effectors = view
            .effectors
            .iter()
            .enumerate()
            .map(|(i, e)| {
                let value = snap.command.as_ref().filter(|c| i < count(c.effector_count)).map(|c| c.value[i]);
                let demand = snap.demand.as_ref().filter(|d| i < count(d.effector_count)).map(|d| d.value[i]);
                let margin = ON_LIMIT * (e.max - e.min).abs();
                let saturated = demand.is_some_and(|d| d < e.min || d > e.max)
                    || (e.max > e.min && value.is_some_and(|v| v <= e.min + margin || v >= e.max - margin));
                let health = snap
                    .status
                    .as_ref()
                    .filter(|s| i < count(s.effector_count))
                    .and_then(|s| EffectorHealth::from_code(s.health[i]))
                    .unwrap_or(EffectorHealth::Healthy);
                let to_file = |si: f64| si / e.scale;
                EffectorFrame {
                    name: e.name.clone(),
                    unit: e.unit.clone(),
                    value: value.map(to_file),
                    demand: demand.map(to_file),
                    min: to_file(e.min).min(to_file(e.max)),
                    max: to_file(e.max).max(to_file(e.min)),
                    saturated,
                    health: match health {
                        EffectorHealth::Healthy => "healthy",
                        EffectorHealth::Failed => "failed",
                        EffectorHealth::Stuck => "stuck",
                    },
                }
            })
            .collect::<Vec<_>>();
        let failures = effectors.iter().filter(|e| e.health != "healthy").map(|e| format!("{}: {}", e.name, e.health)).collect();
        let processes = snap
            .health
            .iter()
            .map(|(id, (h, at))| ProcessFrame {
                name: view.processes.get(id).cloned().unwrap_or_else(|| format!("{id:016x}")),
                state: ProcessState::from_code(h.state).map_or_else(|| format!("state {}", h.state), |s| format!("{s:?}")),
                failsafe: FailsafeMode::from_code(h.failsafe).map_or_else(|| format!("failsafe {}", h.failsafe), |f| format!("{f:?}")),
                step: h.step,
                age_s: now.saturating_duration_since(*at).as_secs_f64(),
                overruns: h.overruns,
            })
            .collect();
        Frame {
            step: snap.state.as_ref().map(|s| s.header.step),
            time_s: snap.state.as_ref().map(|s| s.header.time),
            flight: snap.state.as_ref().map(Flight::of),
            laws,
            pilot: snap.pilot.as_ref().map(|p| Sticks {
                roll: p.roll,
                pitch: p.pitch,
                yaw: p.yaw,
                throttle: p.throttle,
                transition: p.transition,
            }),
            page_pilots: view.pilots,
            demand: snap.control.as_ref().map(|c| Wrench { force_n: c.force_body, moment_n_m: c.moment_body }),
            effectors,
            failures,
            processes,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn view() -> View {
        View {
            effectors: vec![
                EffectorView { name: "rotor1".into(), unit: "rpm".into(), scale: std::f64::consts::PI / 30.0, min: 0.0, max: 500.0 },
                EffectorView { name: "flap".into(), unit: "deg".into(), scale: 1f64.to_radians(), min: -0.3, max: 0.3 },
            ],
            laws: LawSelection::default(),
            processes: [(vtol_messages::topics::publisher_id("node"), "node".to_string())].into(),
            pilots: true,
        }
    }

    #[test]
    fn a_frame_shows_degrees_file_units_saturation_failures_and_health() {
        let mut snap = Snapshot::default();
        let mut s = AircraftState::default();
        s.header.step = 42;
        s.euler = [0.1, -0.2, -0.5];
        s.velocity_ned = [0.0, 0.0, -1.5];
        s.altitude = 51.0;
        snap.state = Some(s);
        let mut c = EffectorCommand::default();
        c.effector_count = 2;
        c.value[0] = 500.0;
        c.value[1] = 0.1;
        snap.command = Some(c);
        let mut d = EffectorDemand::default();
        d.effector_count = 2;
        d.value[1] = 0.1;
        snap.demand = Some(d);
        let mut st = EffectorStatus::default();
        st.effector_count = 2;
        st.health[1] = EffectorHealth::Stuck.code();
        snap.status = Some(st);
        let now = Instant::now();
        let mut h = Health::default();
        h.state = ProcessState::Running.code();
        h.step = 40;
        snap.health.insert(vtol_messages::topics::publisher_id("node"), (h, now));
        let f = Frame::build(&view(), &snap, now);
        let fl = f.flight.as_ref().unwrap();
        assert_eq!(f.step, Some(42));
        assert!((fl.roll_deg - 0.1f64.to_degrees()).abs() < 1e-12);
        assert!((fl.heading_deg - (360.0 - 0.5f64.to_degrees())).abs() < 1e-9);
        assert_eq!(fl.vertical_speed_m_s, 1.5);
        assert_eq!(heading_deg(-1e-16), 0.0);
        assert_eq!(f.laws["pitch"], "acah");
        let rotor = &f.effectors[0];
        assert!(rotor.saturated, "at its upper limit");
        assert!((rotor.max - 500.0 * 30.0 / std::f64::consts::PI).abs() < 1e-9);
        assert!(!f.effectors[1].saturated);
        assert!((f.effectors[1].value.unwrap() - 0.1f64.to_degrees()).abs() < 1e-12);
        assert_eq!(f.failures, ["flap: stuck"]);
        assert_eq!(f.processes[0].name, "node");
        assert_eq!(f.processes[0].state, "Running");
        let json = serde_json::to_string(&f).unwrap();
        assert!(json.contains("\"pitch_deg\"") && json.contains("\"page_pilots\":true"), "{json}");
    }
}
