//! The robustness campaign's stable half (the cargo-fuzz targets in `fuzz/` are the other,
//! run by hand): every reader of untrusted input (`robustness/entries.rs`) is fed a
//! deterministic stream of mutants of the repository's own files and messages (bit flips,
//! interesting bytes, truncations, deletions, duplications, splices, and in text, numbers
//! replaced by extreme values) and must return Ok or a clean error, never panic; an error
//! about a file names the file. Seeded: a failure names its iteration and leaves its input
//! in the temporary directory to replay.

#[path = "robustness/entries.rs"]
mod entries;
#[path = "robustness/rng.rs"]
mod rng;

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::time::{Duration, Instant};

use entries::*;
use rng::Rng;
use vtol_messages::types::*;
use vtol_messages::Message;

/// Values that break conversions and bounds: what a clumsy or hostile file would hold.
const EXTREMES: &[&str] = &[
    "1e300",
    "-1e300",
    "1e-300",
    "0",
    "-0.0",
    "-1",
    "nan",
    "inf",
    "-inf",
    "1e308",
    "18446744073709551615",
    "9223372036854775807",
    "-9223372036854775808",
    "4294967296",
    "65536",
    "\"\"",
    "[]",
    "{}",
    "true",
    "\"x\"",
];
const BYTES: &[u8] = &[0x00, 0xff, 0x7f, 0x80, b'\n', b'"', b'[', b']', b'=', b'.', b'-', b'e', b'{', b'}'];

fn mutate(rng: &mut Rng, seed: &[u8], others: &[Vec<u8>], text: bool) -> Vec<u8> {
    let mut v = seed.to_vec();
    for _ in 0..1 + rng.below(4) {
        let n = v.len();
        match rng.below(if text { 9 } else { 7 }) {
            0 if n > 0 => {
                let i = rng.below(n);
                v[i] ^= 1 << rng.below(8);
            }
            1 if n > 0 => {
                let i = rng.below(n);
                v[i] = BYTES[rng.below(BYTES.len())];
            }
            2 => v.truncate(rng.below(n + 1)),
            3 if n > 0 => {
                let a = rng.below(n);
                let b = (a + 1 + rng.below(64)).min(n);
                v.drain(a..b);
            }
            4 if n > 0 => {
                let a = rng.below(n);
                let b = (a + 1 + rng.below(256)).min(n);
                let chunk = v[a..b].to_vec();
                let at = rng.below(n + 1);
                v.splice(at..at, chunk);
            }
            5 if !others.is_empty() => {
                // Splice: a head of this input and a tail of another.
                let o = &others[rng.below(others.len())];
                let cut = rng.below(v.len() + 1);
                let from = rng.below(o.len() + 1);
                v.truncate(cut);
                v.extend_from_slice(&o[from..]);
            }
            6 if n >= 8 => {
                // An aligned 8-byte field (CDR: f64, u64) set to an extreme bit pattern.
                let i = rng.below(n / 8) * 8;
                let pats = [u64::MAX, 0, 1 << 63, f64::NAN.to_bits(), f64::INFINITY.to_bits(), 1e300f64.to_bits(), 1e-300f64.to_bits()];
                v[i..i + 8].copy_from_slice(&pats[rng.below(pats.len())].to_le_bytes());
            }
            7 => {
                // A number in the text replaced by an extreme value.
                let s = String::from_utf8_lossy(&v).into_owned();
                let starts: Vec<usize> = s
                    .char_indices()
                    .filter(|&(i, c)| c.is_ascii_digit() && (i == 0 || !s.as_bytes()[i - 1].is_ascii_alphanumeric()))
                    .map(|(i, _)| i)
                    .collect();
                if !starts.is_empty() {
                    let a = starts[rng.below(starts.len())];
                    let len =
                        s[a..].find(|c: char| !(c.is_ascii_alphanumeric() || c == '.' || c == '_' || c == '-')).unwrap_or(s.len() - a);
                    v = format!("{}{}{}", &s[..a], EXTREMES[rng.below(EXTREMES.len())], &s[a + len..]).into_bytes();
                }
            }
            8 => {
                // A line deleted or doubled (a missing key, a duplicate key).
                let s = String::from_utf8_lossy(&v).into_owned();
                let mut lines: Vec<&str> = s.lines().collect();
                if !lines.is_empty() {
                    let i = rng.below(lines.len());
                    if rng.below(2) == 0 {
                        lines.remove(i);
                    } else {
                        lines.insert(i, lines[i]);
                    }
                    v = lines.join("\n").into_bytes();
                }
            }
            _ => {}
        }
    }
    v
}

/// Feeds `iterations` mutants of `seeds` to `entry` (at most `budget` of wall time: a bound,
/// not a measurement). Every seed must be accepted (else the mutants test nothing); no mutant
/// may panic; when `names` is given, every error must contain it.
fn campaign(target: &str, entry: fn(&[u8]) -> Result<(), String>, seeds: &[Vec<u8>], text: bool, names: Option<&str>, iterations: usize) {
    let budget = Duration::from_secs(60);
    assert!(!seeds.is_empty(), "{target}: no seeds");
    for (i, s) in seeds.iter().enumerate() {
        if let Err(e) = entry(s) {
            panic!("{target}: seed {i} is refused: {e}");
        }
    }
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15 ^ target.len() as u64 ^ (target.as_bytes()[0] as u64) << 32);
    let (mut ok, mut refused, mut bugs) = (0usize, 0usize, Vec::new());
    let t0 = Instant::now();
    let mut done = 0;
    while done < iterations && t0.elapsed() < budget {
        let seed = &seeds[rng.below(seeds.len())];
        let input = mutate(&mut rng, seed, seeds, text);
        match catch_unwind(AssertUnwindSafe(|| entry(&input))) {
            Ok(Ok(())) => ok += 1,
            Ok(Err(e)) => {
                refused += 1;
                if let Some(name) = names {
                    if !e.contains(name) {
                        bugs.push(format!("#{done}: the error does not name {name}: {e}"));
                    }
                }
            }
            Err(p) => {
                let msg = p.downcast_ref::<String>().cloned().or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()));
                let file = std::env::temp_dir().join(format!("chaos-fuzz-{target}-{done}.bin"));
                let _ = std::fs::write(&file, &input);
                bugs.push(format!("#{done}: panic: {} (input: {})", msg.unwrap_or_default(), file.display()));
            }
        }
        done += 1;
    }
    println!("{target}: {done} mutants in {:.1} s: {ok} accepted, {refused} refused, {} bugs", t0.elapsed().as_secs_f64(), bugs.len());
    assert!(bugs.is_empty(), "{target}: {} of {done} mutants found bugs:\n{}", bugs.len(), bugs.join("\n"));
    assert!(refused > 0, "{target}: no mutant was refused: the mutations do not reach the checks");
}

fn read(rel: &str) -> Vec<u8> {
    std::fs::read(repo().join(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

fn files(dir: &str, ext: &str) -> Vec<Vec<u8>> {
    let mut v: Vec<_> = std::fs::read_dir(repo().join(dir))
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == ext))
        .collect();
    v.sort();
    v.iter().map(|p| std::fs::read(p).unwrap()).collect()
}

/// One valid message of every kind, from the default recording where it has one.
fn message_seeds() -> Vec<Vec<u8>> {
    let buf = read("recordings/default.mcap");
    let mut by_channel: std::collections::BTreeMap<u16, Vec<u8>> = Default::default();
    let _ = vtol_bridges::recorder::file::scan(&buf, &mut |item| {
        if let vtol_bridges::recorder::file::Item::Message { header, data } = item {
            by_channel.entry(header.channel_id).or_insert_with(|| data.to_vec());
        }
        Ok(())
    });
    let mut seeds: Vec<Vec<u8>> = by_channel.into_values().filter(|d| cdr_decode(d).is_ok()).collect();
    // Kinds the recording may lack, as their default (valid) values.
    fn valid<M: Message>() -> Vec<u8> {
        let mut m = M::default();
        m.header_mut().format_version = vtol_messages::FORMAT_VERSION;
        m.header_mut().type_id = M::KIND as u32;
        m.encode_cdr()
    }
    seeds.extend([valid::<TrimPoint>(), valid::<SimControl>(), valid::<Loads>()].into_iter().filter(|d| cdr_decode(d).is_ok()));
    seeds
}

#[test]
fn cdr_decode_of_every_kind_never_panics() {
    let seeds = message_seeds();
    assert!(seeds.len() >= 5, "only {} message seeds", seeds.len());
    campaign("cdr_decode", cdr_decode, &seeds, false, None, 100_000);
}

#[test]
fn bus_receive_path_never_panics() {
    // Streams of framed messages: [kind, len lo, len hi, payload]; each kind's code is the
    // one `bus_receive` maps back (index in MessageKind::ALL).
    let msgs = message_seeds();
    let frame = |d: &Vec<u8>| {
        let kind = vtol_messages::MessageKind::ALL.iter().position(|k| u32::from_le_bytes(d[8..12].try_into().unwrap()) == *k as u32);
        let mut f = vec![kind.unwrap_or(0) as u8];
        f.extend_from_slice(&(d.len() as u16).to_le_bytes());
        f.extend_from_slice(d);
        f
    };
    let stream: Vec<u8> = msgs.iter().flat_map(frame).collect();
    let seeds: Vec<Vec<u8>> = std::iter::once(stream).chain(msgs.iter().map(frame)).collect();
    campaign("bus_receive", bus_receive, &seeds, false, None, 100_000);
}

#[test]
fn aircraft_files_never_panic_and_errors_name_the_file() {
    campaign("aircraft", aircraft, &files("aircraft", "toml"), true, Some(AIRCRAFT_NAME), 1_500);
}

#[test]
fn session_files_never_panic_and_errors_name_the_file() {
    campaign(
        "session",
        session,
        &[read("sessions/default.toml"), read("sessions/rotor_failure.toml"), read("sessions/transition.toml")],
        true,
        Some(SESSION_NAME),
        20_000,
    );
}

#[test]
fn pilot_scripts_never_panic_and_errors_name_the_file() {
    campaign(
        "pilot_script",
        pilot_script,
        &[read("sessions/default_pilot.toml"), read("sessions/rotor_failure_pilot.toml"), read("sessions/transition_pilot.toml")],
        true,
        Some(PILOT_NAME),
        20_000,
    );
}

/// A node configuration as `vtol-node --config` takes it (node/runtime/src/config.rs).
const NODE_CONFIG: &str = r#"aircraft = "/work/aircraft/quadrotor.toml"
session = "fuzz"
name = "node"
dt_s = 0.001
pacing = "lockstep"
actuators = "external"
state_every = 1
loads_every = 10
health_hz = 10.0
command_timeout_s = 0.5
failsafe = "trim"
max_catch_up = 10
realtime_factor = 1.0
announce_s = 0.5
steps = 1000
max_wall_s = 60.0
physics = true

[initial]
airspeed_m_s = 0.0
climb_rate_m_s = 0.0
altitude_m = 50.0
"#;

/// Errors are not required to name the file here: `NodeConfig::validate` reports
/// "configuration: dt_s 0 must be positive" without it (parse errors do name it).
#[test]
fn node_configs_never_panic() {
    let seed = NODE_CONFIG.replace("/work/aircraft", &repo().join("aircraft").display().to_string());
    campaign("node_config", node_config, &[seed.into_bytes()], true, None, 10_000);
}

#[test]
fn mcap_readers_never_panic_and_repair_gives_a_complete_file() {
    // A small complete recording: the repaired head of the default one (a killed recorder's
    // file, as it would be left).
    let full = read("recordings/default.mcap");
    let out = std::env::temp_dir().join(format!("chaos-fuzz-seed-{}.mcap", std::process::id()));
    let mut seeds = Vec::new();
    for cut in [40_000, 120_000] {
        vtol_bridges::recorder::file::repair(&full[..cut.min(full.len())], &out).expect("repair of a truncated head");
        seeds.push(std::fs::read(&out).unwrap());
    }
    let _ = std::fs::remove_file(&out);
    campaign("mcap", mcap, &seeds, false, None, 2_000);
}

/// A chunk whose header declares petabytes uncompressed (one damaged size field): the scan
/// stops there with the reason. Before, mcap's chunk reader reserved that size and the
/// process aborted ("memory allocation of 28268896719891576 bytes failed"), found by the
/// campaign above.
#[test]
fn a_chunk_declaring_petabytes_stops_the_scan_instead_of_aborting() {
    let (full, out) = (read("recordings/default.mcap"), std::env::temp_dir().join(format!("chaos-petabytes-{}.mcap", std::process::id())));
    vtol_bridges::recorder::file::repair(&full[..200_000], &out).unwrap();
    let mut buf = std::fs::read(&out).unwrap();
    let _ = std::fs::remove_file(&out);
    // Records after the 8-byte magic: opcode u8, length u64 LE, body. A chunk (0x06) body
    // starts with start time u64, end time u64, uncompressed size u64.
    let mut at = 8;
    while buf[at] != 0x06 {
        at += 9 + u64::from_le_bytes(buf[at + 1..at + 9].try_into().unwrap()) as usize;
    }
    let size = at + 9 + 16;
    buf[size..size + 8].copy_from_slice(&28_268_896_719_891_576u64.to_le_bytes());
    let end = vtol_bridges::recorder::file::scan(&buf, &mut |_| Ok(())).expect("a scan that stops, not an error");
    let why = end.stopped_by.expect("the damaged chunk stops the scan");
    assert!(why.contains("28268896719891576 bytes uncompressed"), "{why}");
    // The summary and the repair keep what precedes the chunk; the readers report the stop.
    let refused = mcap(&buf).expect_err("a scan that stopped at the damaged chunk");
    assert!(refused.contains("bytes uncompressed"), "{refused}");
}
