//! The lockstep session against its floor (BENCHMARKS.md, "Lockstep ring"): the default
//! session's loop (node + pilot + FCS + allocation + actuators, five processes, five hops
//! per step, all on one core over iceoryx2, beside the launcher's monitor) beside raw rings
//! of the same processes and hops:
//!
//! - `load`: raw iceoryx2 carrying the session's transport load ([`load`]): its six
//!   processes, its ports, its six signed messages a step at their sizes, each verified by
//!   every subscriber, the monitor's batched reads; none of the bridges' own work. The
//!   session's ratio is read against this ring;
//! - `raw`: iceoryx2 directly, five processes passing one unsigned `AircraftState` on, one
//!   publish-subscribe and one event service per hop, each process blocked in its listener
//!   until its message comes (DESIGN.md, Transports): lighter than the session's transport;
//! - `bus`: the same ring through `vtol-bus` (iceoryx2 transport, open bus): our message
//!   validation, stamping and wait on top of the raw ring;
//! - `session`: `vtol run sessions/default.toml`, its node's own loop rate (steps over the
//!   node's wall time, from its result file: start-up and the designs are not counted).
//!
//! Rounds of the three alternate so that the load of the shared machine falls on all alike;
//! the ratios are what to read.
//!
//! ```text
//! cargo build --workspace --release --locked
//! target/release/examples/ring_bench [ROUNDS=3] [STEPS=20000] [CORE=0]
//! ```
//!
//! CORE other than the session file's 0 runs everything on that core instead (the session
//! from a copy of its file that says so), away from other loops pinned to core 0 on a
//! shared machine.
//!
//! ```text
//! ```

mod load;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use iceoryx2::prelude::*;
use vtol_bus::{self as bus, TransportConfig};
use vtol_messages::topics::{publisher_id, Topic};
use vtol_messages::{new_epoch, AircraftState, Session, Stamper};

/// Processes and hops of the default session's lockstep step.
const HOPS: usize = 5;
/// Steps before the timed ones (page faults, first wake-ups).
const WARMUP: u64 = 500;
/// The step number that tells every hop to stop.
const STOP: u64 = u64::MAX;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn sibling(name: &str) -> PathBuf {
    let me = std::env::current_exe().expect("current exe");
    me.parent().and_then(Path::parent).expect("target/release").join(name)
}

fn pin(core: usize) {
    if let Err(e) = vtol_node::supervisor::pin(std::process::id(), core) {
        eprintln!("ring_bench: cannot pin to core {core}: {e}");
    }
}

/// One hop of a raw iceoryx2 ring: waits for the message on `ring/<i-1>`, sends it on
/// `ring/<i>`. Hop 0 starts the ring, times `steps` round trips and prints steps/s.
fn raw_hop(ring: &str, i: usize, steps: u64) -> Result<(), Box<dyn std::error::Error>> {
    // iceoryx2's built-in defaults, as the bus uses them (no search for config files).
    let config = Config::default();
    let node = NodeBuilder::new().config(&config).signal_handling_mode(SignalHandlingMode::Disabled).create::<ipc::Service>()?;
    let name = |k: usize| ServiceName::new(&format!("{ring}/{k}"));
    let input = name((i + HOPS - 1) % HOPS)?;
    let output = name(i)?;
    let in_ps = node.service_builder(&input).publish_subscribe::<AircraftState>().open_or_create()?;
    let out_ps = node.service_builder(&output).publish_subscribe::<AircraftState>().open_or_create()?;
    let listener = node.service_builder(&input).event().open_or_create()?.listener_builder().create()?;
    let subscriber = in_ps.subscriber_builder().create()?;
    let publisher = out_ps.publisher_builder().create()?;
    let notifier = node.service_builder(&output).event().open_or_create()?.notifier_builder().create()?;
    // A message sent before the next hop subscribed would be lost: wait for it.
    let deadline = Instant::now() + Duration::from_secs(20);
    while out_ps.dynamic_config().number_of_subscribers() == 0 {
        if Instant::now() > deadline {
            return Err(format!("hop {i}: nobody subscribed to {ring}/{i} within 20 s").into());
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let send = |step: u64| -> Hop<()> {
        let mut m = AircraftState::default();
        m.header.step = step;
        publisher.loan_uninit()?.write_payload(m).send()?;
        notifier.notify()?;
        Ok(())
    };
    let receive = || -> Hop<u64> {
        loop {
            if let Some(s) = subscriber.receive()? {
                return Ok(s.payload().header.step);
            }
            listener.timed_wait(|_| {}, Duration::from_secs(20))?;
        }
    };
    pass_on(i, steps, send, receive)
}

/// One hop of the ring through `vtol-bus`: the same as [`raw_hop`] with our ports (each
/// message stamped by its publisher and validated by its subscriber).
fn bus_hop(ring: &str, i: usize, steps: u64) -> Result<(), Box<dyn std::error::Error>> {
    let session = Session::new(ring)?;
    let process = format!("hop{i}");
    let transport = TransportConfig::Iceoryx2(bus::Iceoryx2Config::default());
    let b = bus::connect(&transport, &session, &process)?;
    let topic = |k: usize| Topic::<AircraftState>::custom(&session, &format!("ring/{k}"));
    let subscriber = b.subscriber(&topic((i + HOPS - 1) % HOPS)?)?;
    let publisher = b.publisher(&topic(i)?)?;
    let deadline = Instant::now() + Duration::from_secs(20);
    while !publisher.has_subscribers() {
        if Instant::now() > deadline {
            return Err(format!("hop {i}: nobody subscribed within 20 s").into());
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let mut stamper = Stamper::new(session.id(), publisher_id(&process), new_epoch(), 0);
    let mut m = AircraftState::default();
    m.quaternion = [1.0, 0.0, 0.0, 0.0];
    let send = |step: u64| -> Hop<()> {
        stamper.stamp(&mut m, step, 0.0);
        publisher.publish(&m)?;
        Ok(())
    };
    let receive = || -> Hop<u64> {
        match subscriber.wait_next_until(Instant::now() + Duration::from_secs(20))? {
            Some(s) => Ok(s.header.step),
            None => Err(format!("hop {i}: nothing came within 20 s").into()),
        }
    };
    pass_on(i, steps, send, receive)
}

type Hop<T> = Result<T, Box<dyn std::error::Error>>;

/// What every hop does, whatever carries the message: hop 0 starts the ring, times `steps`
/// round trips after a warm-up, prints steps/s and sends the stop; the others pass each
/// step on until the stop.
fn pass_on(i: usize, steps: u64, mut send: impl FnMut(u64) -> Hop<()>, receive: impl Fn() -> Hop<u64>) -> Hop<()> {
    if i == 0 {
        let mut t0 = Instant::now();
        for k in 0..WARMUP + steps {
            if k == WARMUP {
                t0 = Instant::now();
            }
            send(k)?;
            let back = receive()?;
            if back != k {
                return Err(format!("hop 0: step {k} came back as {back}").into());
            }
        }
        let rate = steps as f64 / t0.elapsed().as_secs_f64();
        send(STOP)?;
        println!("{rate:.0}");
    } else {
        loop {
            let step = receive()?;
            send(step)?;
            if step == STOP {
                break;
            }
        }
    }
    Ok(())
}

/// A ring of processes of this example ([`HOPS`], or the session's six for `load`), each
/// pinned to `core`: steps/s of hop 0.
fn ring(layer: &str, steps: u64, core: usize, round: usize) -> Result<f64, String> {
    let name = format!("ring-bench-{layer}-{}-{round}", std::process::id());
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    // The session's credentials (as `vtol run` draws them), for the ring that signs.
    let credentials = std::env::temp_dir().join(format!("{name}-credentials"));
    let processes = if layer == "load" {
        let session = Session::new(&name).map_err(|e| e.to_string())?;
        bus::auth::SessionKeys::generate(&session)
            .and_then(|k| k.write_files(&credentials, &load::PROCESSES))
            .map_err(|e| format!("cannot write the ring's credentials: {e}"))?;
        load::PROCESSES.len()
    } else {
        HOPS
    };
    let args =
        |i: usize| [layer.to_string(), name.clone(), i.to_string(), steps.to_string(), core.to_string(), credentials.display().to_string()];
    // The others first, so that hop 0 finds them subscribed.
    let mut others = Vec::new();
    for i in (1..processes).rev() {
        let child = Command::new(&exe)
            .arg("--hop")
            .args(args(i))
            .stdout(Stdio::null())
            .spawn()
            .map_err(|e| format!("cannot start hop {i}: {e}"))?;
        others.push(child);
    }
    let first = Command::new(&exe).arg("--hop").args(args(0)).output().map_err(|e| format!("cannot start hop 0: {e}"))?;
    for mut c in others {
        let deadline = Instant::now() + Duration::from_secs(10);
        while c.try_wait().ok().flatten().is_none() && Instant::now() < deadline {
            std::thread::sleep(Duration::from_millis(10));
        }
        let _ = c.kill();
        let _ = c.wait();
    }
    let _ = std::fs::remove_dir_all(&credentials);
    let text = String::from_utf8_lossy(&first.stdout);
    text.trim().parse().map_err(|_| format!("{layer} ring: {}{}", text, String::from_utf8_lossy(&first.stderr)))
}

/// The default session in lockstep (all on `core`) for `steps` steps: the node's own steps/s.
fn session(steps: u64, round: usize, core: usize) -> Result<f64, String> {
    let name = format!("ring-bench-session-{}-{round}", std::process::id());
    let out = std::env::temp_dir().join(&name);
    let duration = format!("{}", steps as f64 * 1e-3);
    let sessions = repo().join("sessions");
    let mut file = sessions.join("default.toml");
    if core != 0 {
        // The same session on another core: its relative paths made absolute.
        let text = std::fs::read_to_string(&file).map_err(|e| e.to_string())?;
        let text = text
            .replace("\"../aircraft/", &format!("\"{}/../aircraft/", sessions.display()))
            .replace("script = \"", &format!("script = \"{}/", sessions.display()))
            .replace("\ncore = 0", &format!("\ncore = {core}"));
        file = std::env::temp_dir().join(format!("{name}.toml"));
        std::fs::write(&file, text).map_err(|e| e.to_string())?;
    }
    let run = Command::new(sibling("vtol"))
        .arg("run")
        .arg(&file)
        .args(["--session-name", &name, "--duration", &duration, "--pacing", "lockstep", "--cpu", "one_core", "--quiet", "--output-dir"])
        .arg(&out)
        .output()
        .map_err(|e| format!("cannot run vtol: {e}"))?;
    let result = std::fs::read_to_string(out.join("results/node.json"));
    let _ = std::fs::remove_dir_all(&out);
    if core != 0 {
        let _ = std::fs::remove_file(&file);
    }
    if !run.status.success() {
        return Err(format!("vtol run failed: {}{}", String::from_utf8_lossy(&run.stdout), String::from_utf8_lossy(&run.stderr)));
    }
    let v: serde_json::Value = serde_json::from_str(&result.map_err(|e| format!("no node result: {e}"))?).map_err(|e| e.to_string())?;
    let steps = v["node"]["steps"].as_f64().ok_or("no node.steps in the node's result")?;
    // The node's report: "... after N steps (S s simulated, W s wall) ...".
    let report = v["report"].as_str().unwrap_or_default();
    let wall = report.split(" s wall").next().and_then(|head| head.rsplit(' ').next()).and_then(|w| w.parse::<f64>().ok());
    Ok(steps / wall.ok_or(format!("no wall time in the node's report: {report}"))?)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().map(String::as_str) == Some("--hop") {
        let [_, layer, ring, i, steps, core, credentials] = &args[..] else {
            eprintln!("usage: ring_bench --hop load|raw|bus RING INDEX STEPS CORE CREDENTIALS_DIR");
            std::process::exit(2);
        };
        let (i, steps, core) = (i.parse().unwrap_or(0), steps.parse().unwrap_or(1), core.parse().unwrap_or(0));
        pin(core);
        let r = match layer.as_str() {
            "load" => load::hop(ring, i, steps, credentials),
            "raw" => raw_hop(ring, i, steps),
            _ => bus_hop(ring, i, steps),
        };
        if let Err(e) = r {
            eprintln!("ring_bench hop {i} ({layer}): {e}");
            std::process::exit(1);
        }
        return;
    }
    let number = |k: usize, default: u64| args.get(k).and_then(|a| a.parse().ok()).unwrap_or(default);
    // The default session's placement: every process on one core (its file's: 0).
    let (rounds, steps, core) = (number(0, 3) as usize, number(1, 20_000), number(2, 0) as usize);
    println!("{HOPS} hops per step, all on core {core}; {steps} steps per run, {rounds} rounds");
    println!("| round | raw ring with the session's load, steps/s | raw ring of one message, steps/s | vtol-bus ring, steps/s | session loop, steps/s | session / raw with its load | session / raw of one message |");
    println!("|---|---|---|---|---|---|---|");
    let mut all: [Vec<f64>; 4] = Default::default();
    for round in 0..rounds {
        let l = ring("load", steps, core, round);
        let r = ring("raw", steps, core, round);
        let b = ring("bus", steps, core, round);
        let s = session(steps, round, core);
        match (l, r, b, s) {
            (Ok(l), Ok(r), Ok(b), Ok(s)) => {
                println!("| {} | {l:.0} | {r:.0} | {b:.0} | {s:.0} | {:.2} | {:.2} |", round + 1, s / l, s / r);
                for (v, x) in all.iter_mut().zip([l, r, b, s]) {
                    v.push(x);
                }
            }
            (l, r, b, s) => eprintln!("round {}: load {l:?}, raw {r:?}, bus {b:?}, session {s:?}", round + 1),
        }
    }
    if !all[0].is_empty() {
        let [l, r, b, s] = all.map(median);
        println!("| median | {l:.0} | {r:.0} | {b:.0} | {s:.0} | {:.2} | {:.2} |", s / l, s / r);
    }
    let _ = vtol_bus::cleanup_dead_iceoryx2_nodes();
}
