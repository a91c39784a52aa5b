//! Recorder benchmark (BENCHMARKS.md "Recorder"), ignored by default:
//!
//! ```text
//! cargo test --release -p vtol-bridges --test recorder_throughput -- --ignored --nocapture --test-threads 1
//! ```
//!
//! The message mix of a full session at 1 kHz: per step AircraftState, PilotInput,
//! ControlDemand, EffectorDemand, EffectorCommand, EffectorStatus (17 effectors), Loads every
//! 10 steps, Health at 10 Hz from each of 6 processes. Smooth, changing values (sines of the
//! step) so that compression sees something like flight data, not constants.
//! 1. Throughput: in-process, the publisher as fast as it can, receive queues deep enough to
//!    hold the whole run, timed until the file is finished (messages/s, MB/s of payload).
//! 2. Real time: iceoryx2, paced at 1 kHz for 10 s, the recorder as its own process, with the
//!    default queue depth (64) and with 1024: gaps (0 required with 1024) and its CPU use.

mod recorder_common;

use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use recorder_common::*;
use vtol_bridges::io::Output;
use vtol_bridges::recorder::{self, file};
use vtol_bus::launcher::{ProcessPlan, RecorderPlan};
use vtol_bus::Bus;
use vtol_messages::*;

const EFFECTORS: usize = 17;

struct Full {
    state: Output<AircraftState>,
    pilot: Output<PilotInput>,
    demand: Output<ControlDemand>,
    edemand: Output<EffectorDemand>,
    command: Output<EffectorCommand>,
    status: Output<EffectorStatus>,
    loads: Output<Loads>,
    health: Vec<Output<Health>>,
    published: u64,
}

fn w(step: u64, i: usize) -> f64 {
    let t = step as f64 * 1e-3;
    (t * (0.3 + 0.1 * i as f64)).sin() * (1.0 + i as f64)
}

impl Full {
    fn new(bus: &Bus, health_buses: &[Bus]) -> Self {
        let s = bus.session();
        Full {
            state: Output::new(bus, &topics::aircraft_state(s), HASH).unwrap(),
            pilot: Output::new(bus, &topics::pilot_input(s), 0).unwrap(),
            demand: Output::new(bus, &topics::control_demand(s), 0).unwrap(),
            edemand: Output::new(bus, &topics::effector_demand(s), HASH).unwrap(),
            command: Output::new(bus, &topics::effector_command(s), HASH).unwrap(),
            status: Output::new(bus, &topics::effector_status(s), HASH).unwrap(),
            loads: Output::new(bus, &topics::loads(s), HASH).unwrap(),
            health: health_buses.iter().map(|b| Output::new(b, &topics::health(s), 0).unwrap()).collect(),
            published: 0,
        }
    }

    fn connected(&self) -> bool {
        self.state.has_subscribers() && self.loads.has_subscribers() && self.status.has_subscribers()
    }

    fn step(&mut self, k: u64) {
        let t = k as f64 * 1e-3;
        let mut s = AircraftState::default();
        s.position_ned = [w(k, 0), w(k, 1), -50.0 + w(k, 2)];
        s.velocity_ned = [w(k, 3), w(k, 4), w(k, 5)];
        s.velocity_body = [w(k, 6), w(k, 7), w(k, 8)];
        let a = w(k, 9) * 0.1;
        s.quaternion = [(a / 2.0).cos(), 0.0, 0.0, (a / 2.0).sin()];
        s.euler = [w(k, 10), w(k, 11), a];
        s.body_rates = [w(k, 12), w(k, 13), w(k, 14)];
        s.acceleration_ned = [w(k, 15), w(k, 16), w(k, 17)];
        s.specific_force_body = [w(k, 18), w(k, 19), -9.81 + w(k, 20)];
        s.altitude = 50.0 - w(k, 2);
        self.state.publish(&mut s, k, t).unwrap();
        let mut p = PilotInput::default();
        p.pitch = w(k, 21);
        p.roll = w(k, 22);
        p.throttle = 0.5;
        self.pilot.publish(&mut p, k, t).unwrap();
        let mut d = ControlDemand::default();
        d.force_body = [0.0, 0.0, -1500.0 + w(k, 23)];
        d.moment_body = [w(k, 24), w(k, 25), w(k, 26)];
        self.demand.publish(&mut d, k, t).unwrap();
        let mut e = EffectorDemand::default();
        e.effector_count = EFFECTORS as u32;
        for i in 0..EFFECTORS {
            e.value[i] = 300.0 + w(k, 27 + i);
        }
        self.edemand.publish(&mut e, k, t).unwrap();
        let mut c = EffectorCommand::default();
        c.effector_count = EFFECTORS as u32;
        c.value = e.value;
        self.command.publish(&mut c, k, t).unwrap();
        let mut st = EffectorStatus::default();
        st.effector_count = EFFECTORS as u32;
        self.status.publish(&mut st, k, t).unwrap();
        self.published += 6;
        if k.is_multiple_of(10) {
            let mut l = Loads::default();
            l.element_count = 30;
            l.rotor_count = 13;
            for i in 0..30 {
                l.element_force_z[i] = w(k, 50 + i);
                l.element_moment_y[i] = w(k, 80 + i);
            }
            for i in 0..13 {
                l.rotor_thrust[i] = 100.0 + w(k, 110 + i);
                l.rotor_speed[i] = 300.0 + w(k, 130 + i);
                l.rotor_power[i] = 5000.0 + w(k, 150 + i);
            }
            self.loads.publish(&mut l, k, t).unwrap();
            self.published += 1;
        }
        if k.is_multiple_of(100) {
            for h in &mut self.health {
                let mut m = Health::default();
                m.step = k;
                h.publish(&mut m, k, t).unwrap();
                self.published += 1;
            }
        }
    }
}

fn health_buses(plan: &ProcessPlan<RecorderPlan>) -> Vec<Bus> {
    ["node", "pilot", "fcs", "allocation", "actuators"].iter().map(|p| context_of(plan, &format!("bench_{p}")).connect().unwrap()).collect()
}

#[test]
#[ignore = "benchmark: run with --ignored --nocapture"]
fn recorder_throughput_in_process() {
    let steps = 30_000u64;
    for level in [1u32, 3] {
        let dir = temp_dir(&format!("rec-bench-{level}"));
        let name = format!("rec_bench_{level}_{}", std::process::id());
        let path = write_session(&dir, &name, "in_process", &format!("queue_depth = 32768\nzstd_level = {level}\n"));
        let plan = recorder_plan(&path);
        let ctx = context_of(&plan, "recorder");
        let stop = AtomicBool::new(false);
        let (report, published, secs) = std::thread::scope(|scope| {
            let rec = scope.spawn(|| recorder::run(&ctx, &plan.options, &stop));
            let bus = context_of(&plan, "bench").connect().unwrap();
            let hb = health_buses(&plan);
            let mut full = Full::new(&bus, &hb);
            let deadline = Instant::now() + Duration::from_secs(20);
            while !full.connected() {
                assert!(Instant::now() < deadline);
                std::thread::sleep(Duration::from_millis(5));
            }
            std::thread::sleep(Duration::from_millis(50));
            let t0 = Instant::now();
            for k in 0..steps {
                full.step(k);
            }
            let pub_s = t0.elapsed().as_secs_f64();
            stop.store(true, Ordering::SeqCst);
            let report = rec.join().unwrap().unwrap();
            let secs = t0.elapsed().as_secs_f64();
            println!("publisher: {pub_s:.3} s for {steps} steps");
            (report, full.published, secs)
        });
        assert_eq!(report.counts.gaps(), 0);
        let bus_messages: u64 = report.counts.per_channel().values().sum();
        assert!(bus_messages >= published, "{bus_messages} recorded, {published} published");
        let sim_s = steps as f64 * 1e-3;
        println!(
            "zstd {level}: {} messages ({published} published + pose + recorder health) in {secs:.3} s: {:.0} messages/s, {:.1} MB/s payload; \
             file {:.2} MB for {sim_s} s simulated = {:.1} MB per simulated minute (payload {:.1} MB/min, ratio {:.1}); full session at 1 kHz = {:.0} messages/s, {:.2} MB/s",
            report.messages_written,
            report.messages_written as f64 / secs,
            report.payload_bytes as f64 / secs * 1e-6,
            report.file_bytes as f64 * 1e-6,
            report.file_bytes as f64 * 1e-6 / sim_s * 60.0,
            report.payload_bytes as f64 * 1e-6 / sim_s * 60.0,
            report.payload_bytes as f64 / report.file_bytes as f64,
            report.messages_written as f64 / sim_s,
            report.payload_bytes as f64 / sim_s * 1e-6,
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}

fn cpu_ticks(pid: u32) -> Option<u64> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    Some(f.get(11)?.parse::<u64>().ok()? + f.get(12)?.parse::<u64>().ok()?)
}

/// Records 10 s at 1 kHz over iceoryx2 with `[transport] queue_depth = depth` (None: the
/// default, 64); returns the gaps.
fn iceoryx2_at_1khz(depth: Option<usize>) -> u64 {
    let tag = depth.map(|d| d.to_string()).unwrap_or_else(|| "default".into());
    let dir = temp_dir(&format!("rec-bench-iox-{tag}"));
    let name = format!("rec_bench_iox_{tag}_{}", std::process::id());
    let path = write_session(&dir, &name, "iceoryx2", "");
    let line = depth.map(|d| format!("queue_depth = {d}\n")).unwrap_or_default();
    let text = std::fs::read_to_string(&path).unwrap().replace("queue_depth = 1024\n", &line);
    std::fs::write(&path, text).unwrap();
    let plan = recorder_plan(&path);
    let plan_path = write_recorder_plan(&path);
    let log = std::fs::File::create(dir.join("recorder.log")).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_vtol-bridge"))
        .args(["recorder", "--plan"])
        .arg(&plan_path)
        .stdout(Stdio::from(log.try_clone().unwrap()))
        .stderr(Stdio::from(log))
        .spawn()
        .unwrap();
    let bus = context_of(&plan, "bench").connect().unwrap();
    let hb = health_buses(&plan);
    let mut full = Full::new(&bus, &hb);
    let deadline = Instant::now() + Duration::from_secs(30);
    while !full.connected() {
        assert!(Instant::now() < deadline && child.try_wait().unwrap().is_none());
        std::thread::sleep(Duration::from_millis(5));
    }
    std::thread::sleep(Duration::from_millis(100));
    let steps = 10_000u64;
    let cpu0 = cpu_ticks(child.id()).unwrap_or(0);
    let t0 = Instant::now();
    for k in 0..steps {
        let due = t0 + Duration::from_millis(k);
        if let Some(d) = due.checked_duration_since(Instant::now()) {
            std::thread::sleep(d);
        }
        full.step(k);
    }
    let wall = t0.elapsed().as_secs_f64();
    let cpu = cpu_ticks(child.id()).unwrap_or(0) - cpu0;
    let _ = Command::new("kill").arg("-TERM").arg(child.id().to_string()).status();
    let _ = child.wait();
    let buf = std::fs::read(dir.join("rec.mcap")).unwrap();
    let s = file::summarize(&buf).unwrap();
    let gaps = &s.metadata[recorder::COUNTS_METADATA]["total_gaps"];
    println!(
        "iceoryx2, queue depth {tag}, paced 1 kHz: {steps} steps in {wall:.2} s, {} published, file complete {}, gaps {gaps}, recorder CPU {:.1} % of one core",
        full.published,
        s.complete,
        cpu as f64 / 100.0 / wall * 100.0
    );
    assert!(s.complete);
    let _ = std::fs::remove_dir_all(&dir);
    gaps.parse().unwrap()
}

/// With a 1024-deep queue (1 s at 1 kHz) the recorder loses nothing, even with the machine
/// loaded; the default 64 (64 ms) is reported, not asserted: a loaded 2-core VM stalls the
/// recorder for longer than that.
#[test]
#[ignore = "benchmark: run with --ignored --nocapture"]
fn recorder_keeps_up_at_1khz_on_iceoryx2() {
    let default_gaps = iceoryx2_at_1khz(None);
    let deep_gaps = iceoryx2_at_1khz(Some(1024));
    println!(
        "gaps: queue depth 64: {default_gaps}, 1024: {deep_gaps}; load average {}",
        std::fs::read_to_string("/proc/loadavg").unwrap_or_default().trim()
    );
    assert_eq!(deep_gaps, 0);
}
