//! Joins a running session as a silent observer and prints the node's Health counters as
//! CSV, one line per `--every-s` (the realtime soak, `bench/soak.py`, samples these beside
//! every process's memory and file descriptors). It publishes nothing, keeps only the last
//! Health it received (a soak lasts hours) and stops by itself when `--for-s` is over or
//! on SIGINT/SIGTERM.
//!
//!     cargo run --release --example soak_probe -- runs/NAME/plans/pilot.toml
//!
//! The plan is any process's plan of the running session (`vtol run` writes them into its
//! output directory): the probe takes the session's name, transport and aircraft from it.
//!
//! Columns: wall_s (since the probe started), step, sim_time_s, state, overruns,
//! skipped_steps, lateness_last_s, lateness_max_s, step_duration_max_s, dropped,
//! healths (Health messages received from the node so far).

use std::path::PathBuf;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

use clap::Parser;
use vtol_bridges::io::{Input, InputCounters};
use vtol_bridges::launch;
use vtol_bus::launcher::ProcessPlan;
use vtol_messages::topics::{self, publisher_id};
use vtol_messages::types::Health;
use vtol_messages::types::ProcessState;

#[derive(Parser)]
struct Args {
    /// A plan file of the running session (`<output dir>/plans/<process>.toml`).
    plan: PathBuf,
    /// Transport instead of the file's (iceoryx2 or zenoh).
    #[arg(long)]
    transport: Option<String>,
    /// zenoh: an endpoint of the session to connect to (e.g. the node's tcp/127.0.0.1:PORT).
    #[arg(long)]
    connect: Vec<String>,
    /// Seconds between two lines.
    #[arg(long, default_value_t = 10.0)]
    every_s: f64,
    /// Stop after this many seconds (0: until a signal).
    #[arg(long, default_value_t = 0.0)]
    for_s: f64,
}

fn main() {
    if let Err(e) = run(&Args::parse()) {
        eprintln!("soak_probe: {e}");
        std::process::exit(1);
    }
}

fn run(a: &Args) -> Result<(), String> {
    if !(a.every_s.is_finite() && (0.01..=3600.0).contains(&a.every_s)) {
        return Err(format!("--every-s {}: must be between 0.01 and 3600", a.every_s));
    }
    if !(a.for_s.is_finite() && (0.0..=1e6).contains(&a.for_s)) {
        return Err(format!("--for-s {}: must be between 0 and 1e6", a.for_s));
    }
    let plan: ProcessPlan<toml::Value> = ProcessPlan::read(&a.plan).map_err(|e| e.to_string())?;
    let mut context = plan.context;
    if let Some(t) = &a.transport {
        context.transport = launch::transport_name(t).map_err(|e| format!("--transport: {e}"))?;
    }
    (context.listen, context.connect) = (Vec::new(), a.connect.clone());
    let ctx = launch::context(&context, "soak_probe").map_err(|e| e.to_string())?;
    let aircraft = ctx.load_aircraft().map_err(|e| e.to_string())?;
    let bus = ctx.connect().map_err(|e| e.to_string())?;
    let mut health: Input<Health> = Input::new(&bus, &topics::health(bus.session()), aircraft.hash).map_err(|e| e.to_string())?;
    let stop = launch::signal_flag().map_err(|e| e.to_string())?;
    let node = publisher_id("node");
    let mut counters = InputCounters::default();
    let (mut last, mut healths): (Option<Health>, u64) = (None, 0);
    let t0 = Instant::now();
    let every = Duration::from_secs_f64(a.every_s);
    let mut next = t0 + every;
    println!("wall_s,step,sim_time_s,state,overruns,skipped_steps,lateness_last_s,lateness_max_s,step_duration_max_s,dropped,healths");
    while !stop.load(Ordering::Relaxed) && (a.for_s == 0.0 || t0.elapsed().as_secs_f64() < a.for_s) {
        let wait_until = (Instant::now() + Duration::from_millis(100)).min(next);
        while let Some(h) = health.wait_next_until(wait_until, &mut counters).map_err(|e| e.to_string())? {
            if h.header.publisher_id == node {
                healths += 1;
                last = Some(h);
            }
        }
        if Instant::now() >= next {
            next += every;
            let wall = t0.elapsed().as_secs_f64();
            match &last {
                Some(h) => println!(
                    "{wall:.1},{},{:.3},{},{},{},{:.6},{:.6},{:.6},{},{healths}",
                    h.header.step,
                    h.header.time,
                    ProcessState::from_code(h.state).map_or("unknown".to_string(), |s| format!("{s:?}")),
                    h.overruns,
                    h.skipped_steps,
                    h.lateness_last,
                    h.lateness_max,
                    h.step_duration_max,
                    h.dropped,
                ),
                None => println!("{wall:.1},,,,,,,,,,0"),
            }
        }
    }
    Ok(())
}
