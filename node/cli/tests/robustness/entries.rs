//! The readers of untrusted input, each behind one `fn(&[u8]) -> Result<(), String>`: bus
//! payloads (CDR decode of every message kind; a receiver's decode + validate + origin +
//! sequence gate), aircraft, session, pilot-script and node-config files (parse + validate),
//! and MCAP recordings (the recorder's scan, summary and repair, which `vtol replay`,
//! `vtol resim` and `vtol recording` read files with). `Err` is a clean refusal; a panic
//! is the bug. Shared by `node/cli/tests/robustness_fuzz.rs` (stable, bounded, run by CI)
//! and the cargo-fuzz targets in `fuzz/` (run by hand), so both exercise the same code.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use vtol_bridges::recorder::file;
use vtol_control::pilot::script::PilotScript;
use vtol_dynamics::description;
use vtol_dynamics::model::{ActuatorMode, Aircraft};
use vtol_messages::types::*;
use vtol_messages::{Message, MessageHeader, MessageKind, SequenceGate};
use vtol_node::session::Session;

/// The repository root: the first directory above the crate's that holds the sessions
/// (node/cli for the tests, fuzz/ for the cargo-fuzz targets).
pub fn repo() -> PathBuf {
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    here.ancestors().find(|d| d.join("sessions/default.toml").is_file()).unwrap_or(here).to_path_buf()
}

/// The name under which fuzzed aircraft, session and pilot texts are parsed: every error
/// about them must name it.
pub const AIRCRAFT_NAME: &str = "fuzzed-aircraft.toml";
pub const SESSION_NAME: &str = "fuzzed-session.toml";
pub const PILOT_NAME: &str = "fuzzed-pilot.toml";

fn text(data: &[u8]) -> String {
    String::from_utf8_lossy(data).into_owned()
}

/// Decodes `payload` as an `M`, validates it, and checks that encoding what was decoded and
/// decoding that again gives the same bytes (the codec is a bijection on what it accepts).
fn decode_one<M: Message>(payload: &[u8]) -> Result<M, String> {
    let m = M::decode_cdr(payload).map_err(|e| format!("{}: {e}", M::KIND.ros_name()))?;
    let bytes = m.encode_cdr();
    let again = M::decode_cdr(&bytes).unwrap_or_else(|e| panic!("{}: re-decoding its own encoding: {e}", M::KIND.ros_name()));
    assert_eq!(again.encode_cdr(), bytes, "{}: encode(decode(encode(m))) != encode(m)", M::KIND.ros_name());
    m.validate().map_err(|r| format!("{}: rejected: {r:?}", M::KIND.ros_name()))?;
    Ok(m)
}

macro_rules! by_kind {
    ($kind:expr, $f:ident, $($arg:expr),*) => {
        match $kind {
            MessageKind::EffectorCommand => $f::<EffectorCommand>($($arg),*),
            MessageKind::EffectorStatus => $f::<EffectorStatus>($($arg),*),
            MessageKind::PilotInput => $f::<PilotInput>($($arg),*),
            MessageKind::ControlDemand => $f::<ControlDemand>($($arg),*),
            MessageKind::EffectorDemand => $f::<EffectorDemand>($($arg),*),
            MessageKind::AircraftState => $f::<AircraftState>($($arg),*),
            MessageKind::TrimPoint => $f::<TrimPoint>($($arg),*),
            MessageKind::Loads => $f::<Loads>($($arg),*),
            MessageKind::Health => $f::<Health>($($arg),*),
            MessageKind::SimControl => $f::<SimControl>($($arg),*),
        }
    };
}

fn decode_header<M: Message>(payload: &[u8]) -> Result<MessageHeader, String> {
    decode_one::<M>(payload).map(|m| *m.header())
}

/// One payload decoded as every message kind.
pub fn cdr_decode(data: &[u8]) -> Result<(), String> {
    let mut errors = Vec::new();
    for &k in MessageKind::ALL {
        if let Err(e) = by_kind!(k, decode_header, data) {
            errors.push(e);
        }
    }
    if errors.len() == MessageKind::ALL.len() {
        Err(errors.join("; "))
    } else {
        Ok(())
    }
}

/// A receiver's path for a stream of payloads (each `[kind code, len lo, len hi, payload..]`):
/// decode as the kind, validate, check the origin against the session and aircraft of the
/// first accepted message, and pass the sequence gate, as `vtol_bridges::io::Input` does.
pub fn bus_receive(mut data: &[u8]) -> Result<(), String> {
    let mut gate = SequenceGate::new();
    let mut origin: Option<(u64, u64)> = None;
    let (mut accepted, mut refused) = (0u32, Vec::new());
    while data.len() >= 3 {
        let kind = MessageKind::ALL[data[0] as usize % MessageKind::ALL.len()];
        let len = (u16::from_le_bytes([data[1], data[2]]) as usize).min(data.len() - 3);
        let payload = &data[3..3 + len];
        data = &data[3 + len..];
        let header = match by_kind!(kind, decode_header, payload) {
            Ok(h) => h,
            Err(e) => {
                refused.push(e);
                continue;
            }
        };
        let (session, hash) = *origin.get_or_insert((header.session_id, header.aircraft_hash));
        match header.check_origin(kind, session, hash).and_then(|()| gate.accept(&header)) {
            Ok(()) => accepted += 1,
            Err(r) => refused.push(format!("{}: {r:?}", kind.ros_name())),
        }
    }
    if accepted == 0 && !refused.is_empty() {
        Err(refused.join("; "))
    } else {
        Ok(())
    }
}

/// An aircraft file: parse, validate, build the model.
pub fn aircraft(data: &[u8]) -> Result<(), String> {
    let loaded = description::parse(&text(data), AIRCRAFT_NAME, &[]).map_err(|e| e.to_string())?;
    Aircraft::build(&loaded, ActuatorMode::External).map_err(|e| format!("{AIRCRAFT_NAME}: {e}"))?;
    Ok(())
}

/// A session file: parse and validate.
pub fn session(data: &[u8]) -> Result<(), String> {
    Session::parse(&text(data), &repo().join("sessions").join(SESSION_NAME)).map_err(|e| e.to_string())?;
    Ok(())
}

/// The sessions whose laws and scaling a pilot script may be written for: the default one
/// (the hover laws) and the transition one (a speed law: `[[transition]]` in m/s).
fn script_sessions() -> &'static [(Session, Aircraft); 2] {
    static S: OnceLock<[(Session, Aircraft); 2]> = OnceLock::new();
    S.get_or_init(|| {
        ["sessions/default.toml", "sessions/transition.toml"].map(|f| {
            let s = Session::load(&repo().join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
            let a = vtol_bridges::context::load_aircraft(&s.file.aircraft, &[], ActuatorMode::External).expect("its aircraft");
            (s, a.aircraft)
        })
    })
}

/// A pilot script of the default or the transition session (their laws, scaling and
/// aircraft; accepted when either session takes it, else the default session's error):
/// parse, check, then what the pilot bridge computes from it (the event schedule, inputs
/// along the script).
pub fn pilot_script(data: &[u8]) -> Result<(), String> {
    let path = repo().join("sessions").join(PILOT_NAME);
    let parse =
        |(s, aircraft): &(Session, Aircraft)| PilotScript::parse(&text(data), &path, &s.file.fcs.laws, &s.file.fcs.scaling, aircraft);
    let [default, transition] = script_sessions();
    let (script, dt) = match parse(default) {
        Ok(script) => (script, default.0.file.dt_s),
        Err(e) => (parse(transition).map_err(|_| e.to_string())?, transition.0.file.dt_s),
    };
    let mut schedule = script.schedule(dt);
    for k in [0, 1, 1000, 1_000_000, u64::MAX] {
        schedule.due(k);
    }
    for t in [-1.0, 0.0, 2.5, 1e3, 1e300, f64::MAX] {
        let _ = script.input_at(t);
    }
    Ok(())
}

/// A node configuration file (`vtol-node --config`): read, parse, validate.
pub fn node_config(data: &[u8]) -> Result<(), String> {
    let path = std::env::temp_dir().join(format!("chaos-fuzz-node-{}.toml", std::process::id()));
    std::fs::write(&path, data).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    let r = vtol_node::NodeConfig::from_file(&path).and_then(|c| c.validate());
    let _ = std::fs::remove_file(&path);
    r.map_err(|e| e.to_string())
}

/// An MCAP file as the recording readers take it: scan (every record visited), summary,
/// completeness; then repair, whose output must scan to its end. `Err` when the scan
/// stopped before the end of the data (damage, truncation).
pub fn mcap(data: &[u8]) -> Result<(), String> {
    let mut items = 0u64;
    let end = file::scan(data, &mut |_| {
        items += 1;
        Ok(())
    });
    let _ = file::is_complete(data);
    let summary = file::summarize(data);
    let out = std::env::temp_dir().join(format!("chaos-fuzz-repaired-{}.mcap", std::process::id()));
    let repaired = file::repair(data, &out);
    let rescan = std::fs::read(&out).ok().map(|b| (file::scan(&b, &mut |_| Ok(())), file::is_complete(&b)));
    let _ = std::fs::remove_file(&out);
    if let Ok(report) = &repaired {
        let (rescan, complete) = rescan.expect("repair reported Ok but wrote no file");
        let rescan = rescan.unwrap_or_else(|e| panic!("the repaired file does not scan: {e}"));
        assert!(rescan.data_end && rescan.stopped_by.is_none(), "the repaired file is truncated: {rescan:?} ({report:?})");
        assert!(complete, "the repaired file is not complete ({report:?})");
    }
    summary.map_err(|e| e.to_string())?;
    repaired.map_err(|e| e.to_string())?;
    // A scan that stopped early is the readers' refusal of the rest (what they report).
    match end.map_err(|e| e.to_string())?.stopped_by {
        Some(why) => Err(format!("read up to: {why}")),
        None => Ok(()),
    }
}
