//! One session across two network namespaces, as across two machines: the node in one, the
//! bridges and the launcher in the other, joined by a veth pair with addresses that exist
//! only inside them, over zenoh (`[processes.node] host` and `wrap`, `[transport] host` and
//! `zenoh_config`, docs/sessions.md "Across machines"). Lockstep must give the state stream
//! of the same session on loopback, bit for bit, also with 1 ms of delay and 1 % loss on
//! both ends (`tc netem`: TCP retransmits what is lost). A realtime run over the same link
//! reports its deadline misses, lateness and command age (figures, not assertions).
//!
//! Needs root (network namespaces); without it the test says why and returns. By hand, with
//! more figures: `bench/netns.sh`.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use common::{root, VTOL};
use serde_json::Value;

/// Both ends of the veth pair (a /30 of its own; nothing is routed off it).
const NODE_ADDR: &str = "10.77.0.1";
const BRIDGES_ADDR: &str = "10.77.0.2";
/// Ports of this test (22000-22999), one range per run.
const PORTS: [u16; 4] = [22100, 22200, 22300, 22400];
const LOCKSTEP_S: f64 = 2.0;
const REALTIME_S: f64 = 2.0;

fn ip(args: &[&str]) -> Result<Output, String> {
    let o = Command::new("ip").args(args).output().map_err(|e| format!("cannot run `ip`: {e}"))?;
    if o.status.success() {
        Ok(o)
    } else {
        Err(format!("`ip {}` failed: {}", args.join(" "), String::from_utf8_lossy(&o.stderr).trim()))
    }
}

/// Two namespaces and the veth pair between them; all deleted on drop, also after a failed
/// assertion (deleting a namespace deletes its end of the pair, the pair, and its qdiscs).
struct Namespaces {
    node: String,
    bridges: String,
    node_if: String,
    bridges_if: String,
    /// The user-space link (bench/netns_link.py), when the kernel has no netem.
    link: Option<Child>,
}

impl Namespaces {
    /// Err: why namespaces cannot be made here (the reason to skip).
    fn create() -> Result<Self, String> {
        let pid = std::process::id();
        let ns = Namespaces {
            node: format!("vtol-netns-{pid}-node"),
            bridges: format!("vtol-netns-{pid}-bridges"),
            node_if: format!("vn{pid}n"),
            bridges_if: format!("vn{pid}b"),
            link: None,
        };
        ip(&["netns", "add", &ns.node])?;
        // From here on, `ns` is dropped (and deletes what exists) on every error.
        ip(&["netns", "add", &ns.bridges])?;
        ip(&["link", "add", &ns.node_if, "netns", &ns.node, "type", "veth", "peer", "name", &ns.bridges_if, "netns", &ns.bridges])?;
        for (n, dev, addr) in [(&ns.node, &ns.node_if, NODE_ADDR), (&ns.bridges, &ns.bridges_if, BRIDGES_ADDR)] {
            ip(&["-n", n, "addr", "add", &format!("{addr}/30"), "dev", dev])?;
            ip(&["-n", n, "link", "set", dev, "up"])?;
            ip(&["-n", n, "link", "set", "lo", "up"])?;
        }
        Ok(ns)
    }

    /// Delay and loss on the link, each way: `tc netem` on both ends of the veth pair; on a
    /// kernel without netem (sch_netem), the same addresses move to a TUN device in each
    /// namespace joined by the user-space link of bench/netns_link.py. Returns which.
    fn impair(&mut self, delay_ms: f64, loss: f64) -> Result<&'static str, String> {
        let (delay, loss_pct) = (format!("{delay_ms}ms"), format!("{}%", loss * 100.0));
        let ends = [
            (self.node.clone(), self.node_if.clone(), NODE_ADDR, BRIDGES_ADDR),
            (self.bridges.clone(), self.bridges_if.clone(), BRIDGES_ADDR, NODE_ADDR),
        ];
        let netem = |(n, dev, ..): &(String, String, &str, &str)| {
            ip(&["netns", "exec", n, "tc", "qdisc", "replace", "dev", dev, "root", "netem", "delay", &delay, "loss", &loss_pct])
        };
        match netem(&ends[0]) {
            Ok(_) => return netem(&ends[1]).map(|_| "tc netem"),
            Err(e) if !e.contains("qdisc kind is unknown") => return Err(e),
            Err(_) => {}
        }
        for (n, dev, addr, peer) in &ends {
            let tun = format!("{dev}t");
            ip(&["-n", n, "addr", "del", &format!("{addr}/30"), "dev", dev])?;
            ip(&["-n", n, "tuntap", "add", "dev", &tun, "mode", "tun"])?;
            ip(&["-n", n, "addr", "add", addr, "peer", peer, "dev", &tun])?;
            ip(&["-n", n, "link", "set", &tun, "up"])?;
        }
        let script = root().join("bench/netns_link.py");
        let (a, b) = (&ends[0], &ends[1]);
        let mut child = Command::new("python3")
            .arg(&script)
            .args([&a.0, &format!("{}t", a.1), &b.0, &format!("{}t", b.1)])
            .args(["--delay-ms", &delay_ms.to_string(), "--loss", &loss.to_string()])
            .stdout(Stdio::piped())
            .spawn()
            .map_err(|e| format!("no netem in this kernel, and cannot run python3 {}: {e}", script.display()))?;
        let mut line = String::new();
        use std::io::BufRead;
        let _ = std::io::BufReader::new(child.stdout.take().unwrap()).read_line(&mut line);
        self.link = Some(child);
        if line.trim() != "ready" {
            return Err(format!("{} did not start: {line:?}", script.display()));
        }
        Ok("the user-space link bench/netns_link.py (this kernel has no netem)")
    }

    /// The namespace of a running process (`ip netns identify`), empty when it is the root one.
    fn of(pid: &str) -> String {
        ip(&["netns", "identify", pid]).map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string()).unwrap_or_default()
    }
}

impl Drop for Namespaces {
    fn drop(&mut self) {
        if let Some(mut link) = self.link.take() {
            let _ = Command::new("kill").args(["-TERM", &link.id().to_string()]).status();
            let _ = link.wait();
        }
        for n in [&self.node, &self.bridges] {
            let _ = ip(&["netns", "del", n]);
        }
    }
}

/// The default session over zenoh, shortened; `split`: the node in one namespace at its
/// address, the launcher and the bridges in the other.
fn session_file(dir: &Path, name: &str, port: u16, split: Option<&Namespaces>, command_timeout_s: f64) -> PathBuf {
    let r = root();
    let mut text = std::fs::read_to_string(r.join("sessions/default.toml")).expect("sessions/default.toml");
    let mut edit = |from: &str, to: String| {
        assert!(text.contains(from), "sessions/default.toml no longer has `{from}`");
        text = text.replacen(from, &to, 1);
    };
    edit("name = \"default\"", format!("name = \"{name}\""));
    edit("\"../aircraft/lift_cruise.toml\"", format!("{:?}", r.join("aircraft/lift_cruise.toml")));
    edit("\"default_pilot.toml\"", format!("{:?}", r.join("sessions/default_pilot.toml")));
    edit("kind = \"iceoryx2\"", "kind = \"zenoh\"".into());
    edit("command_timeout_s = 0.5", format!("command_timeout_s = {command_timeout_s:?}"));
    if let Some(ns) = split {
        let config = r.join("sessions/zenoh_across_hosts.json5");
        edit("base_port = 7600", format!("base_port = {port}\nhost = \"{BRIDGES_ADDR}\"\nzenoh_config = {config:?}"));
        edit(
            "[processes.pilot]",
            format!("[processes.node]\nhost = \"{NODE_ADDR}\"\nwrap = [\"ip\", \"netns\", \"exec\", \"{}\"]\n\n[processes.pilot]", ns.node),
        );
    } else {
        edit("base_port = 7600", format!("base_port = {port}"));
    }
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).expect("write the session file");
    path
}

struct Run {
    summary: Value,
    /// The node's own end-of-run report (the last JSON line of its log).
    node: Value,
    /// Namespace of the node and of the FCS while they ran.
    placed: (String, String),
}

/// `vtol run` (inside namespace `inside` when given), bounded: past `limit` it is stopped
/// with SIGTERM (it stops its processes), 8 s later killed with every process it started.
fn run(file: &Path, out: &Path, inside: Option<&str>, extra: &[&str], limit: Duration) -> Run {
    let _ = std::fs::remove_dir_all(out);
    let mut argv: Vec<String> = inside.map_or(vec![], |n| vec!["netns".into(), "exec".into(), n.into()]);
    argv.extend([VTOL.to_string(), "run".into(), file.display().to_string(), "--quiet".into()]);
    argv.extend(["--output-dir".into(), out.display().to_string()]);
    argv.extend(extra.iter().map(|s| s.to_string()));
    let (program, args) = if inside.is_some() { ("ip", &argv[..]) } else { (VTOL, &argv[1..]) };
    let mut child: Child = Command::new(program).args(args).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("start vtol run");
    let start = Instant::now();
    let pid_of = |name: &str| std::fs::read_to_string(out.join("pids").join(name)).ok().map(|p| p.trim().to_string());
    let mut placed = (None, None);
    let mut stopping: Option<Instant> = None;
    while child.try_wait().expect("wait for vtol run").is_none() {
        if placed.0.is_none() {
            // The node starts last; the FCS is up by then.
            if let (Some(n), Some(f)) = (pid_of("node"), pid_of("fcs")) {
                placed = (Some(Namespaces::of(&n)), Some(Namespaces::of(&f)));
            }
        }
        match stopping {
            None if start.elapsed() > limit => {
                let _ = Command::new("kill").args(["-TERM", &child.id().to_string()]).status();
                stopping = Some(Instant::now());
            }
            Some(t) if t.elapsed() > Duration::from_secs(8) => {
                let _ = child.kill();
                for name in ["node", "pilot", "fcs", "allocation", "actuators"] {
                    if let Some(p) = pid_of(name) {
                        let _ = Command::new("kill").args(["-KILL", &p]).status();
                    }
                }
            }
            _ => {}
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let o = child.wait_with_output().expect("vtol run output");
    let said = format!("stdout:\n{}\nstderr:\n{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert!(o.status.success(), "vtol run {} failed (stopped by the test: {})\n{said}", file.display(), stopping.is_some());
    let summary: Value = std::fs::read_to_string(out.join("summary.json"))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or_else(|| panic!("no summary.json in {}\n{said}", out.display()));
    let node = std::fs::read_to_string(out.join("logs/node.log"))
        .ok()
        .and_then(|t| t.lines().rev().find(|l| l.starts_with('{')).and_then(|l| serde_json::from_str(l).ok()))
        .unwrap_or_else(|| panic!("no end-of-run report in {}/logs/node.log", out.display()));
    assert_eq!(summary["completed"], true, "{said}");
    Run { summary, node, placed: (placed.0.unwrap_or_default(), placed.1.unwrap_or_default()) }
}

fn figures(label: &str, r: &Run) -> String {
    let (s, n) = (&r.summary, &r.node);
    format!(
        "{label}: {:.0} steps/s (the node's loop), deadline misses {}, skipped {}, lateness p50/p99/max {:.3}/{:.3}/{:.3} ms, command age p50/p99/max {:.3}/{:.3}/{:.3} ms, failsafe entries {}, commands accepted {} of {} steps",
        n["steps"].as_f64().unwrap_or(f64::NAN) / n["wall_s"].as_f64().unwrap_or(f64::NAN),
        s["deadline_misses"],
        s["skipped_steps"],
        n["lateness_p50_s"].as_f64().unwrap_or(f64::NAN) * 1e3,
        n["lateness_p99_s"].as_f64().unwrap_or(f64::NAN) * 1e3,
        n["lateness_max_s"].as_f64().unwrap_or(f64::NAN) * 1e3,
        n["command_age_p50_s"].as_f64().unwrap_or(f64::NAN) * 1e3,
        n["command_age_p99_s"].as_f64().unwrap_or(f64::NAN) * 1e3,
        n["command_age_max_s"].as_f64().unwrap_or(f64::NAN) * 1e3,
        n["failsafe_entries"],
        n["commands_accepted"],
        n["steps"],
    )
}

#[test]
fn a_session_split_over_two_namespaces_is_bit_identical_to_loopback_also_with_delay_and_loss() {
    let mut ns = match Namespaces::create() {
        Ok(ns) => ns,
        Err(why) => {
            eprintln!("SKIPPED: network namespaces cannot be created here ({why}); run bench/netns.sh as root instead");
            return;
        }
    };
    let pid = std::process::id();
    let dir = std::env::temp_dir().join(format!("vtol-netns-{pid}"));
    std::fs::create_dir_all(&dir).unwrap();
    let limit = Duration::from_secs(240);
    let name = |what: &str| format!("netns-{pid}-{what}");
    // TCP retransmits a lost segment after 0.2 s at the least, doubling each time: a lockstep
    // run keeps its command timeout above that, so that a retransmission never looks like a
    // dead FCS (the failsafe would change the state stream).
    let lockstep_timeout_s = 2.0;
    let duration = LOCKSTEP_S.to_string();
    let dur = ["--duration-s", duration.as_str()];

    let f = session_file(&dir, &name("loopback"), PORTS[0], None, lockstep_timeout_s);
    let reference = run(&f, &dir.join("loopback"), None, &dur, limit);
    let steps = reference.summary["steps_expected"].as_u64().unwrap();
    assert_eq!(reference.summary["states_received"].as_u64(), Some(steps + 1));
    let hash = reference.summary["state_stream_hash"].as_str().unwrap().to_string();
    let digest = reference.summary["node_state_digest"].clone();
    assert!(digest.is_string(), "the node reported no state digest: {}", reference.summary);

    let in_place = (ns.node.clone(), ns.bridges.clone());
    let same_states = |r: &Run, what: &str| {
        assert_eq!(r.placed, in_place, "{what}: node and FCS not in their namespaces");
        assert_eq!(r.summary["states_received"].as_u64(), Some(steps + 1), "{what}");
        assert_eq!(r.summary["state_stream_hash"].as_str(), Some(hash.as_str()), "{what}: state stream differs from loopback");
        assert_eq!(r.summary["node_state_digest"], digest, "{what}: node digest differs from loopback");
        assert!(
            r.summary["processes"].as_array().unwrap().iter().all(|p| p["failsafes_seen"].as_array().unwrap().is_empty()),
            "{what}: a failsafe ran"
        );
    };
    let f = session_file(&dir, &name("split"), PORTS[1], Some(&ns), lockstep_timeout_s);
    let split = run(&f, &dir.join("split"), Some(&ns.bridges), &dur, limit);
    same_states(&split, "split");

    let how = ns.impair(1.0, 0.01).expect("delay and loss on the link");
    println!("1 ms delay and 1 % loss each way by {how}");
    let f = session_file(&dir, &name("netem"), PORTS[2], Some(&ns), lockstep_timeout_s);
    let lossy = run(&f, &dir.join("netem"), Some(&ns.bridges), &dur, limit);
    same_states(&lossy, "split, 1 ms delay and 1 % loss");

    // Realtime over the lossy link, with the default session's command timeout: figures.
    let f = session_file(&dir, &name("realtime"), PORTS[3], Some(&ns), 0.5);
    let rt_s = REALTIME_S.to_string();
    let realtime = run(&f, &dir.join("realtime"), Some(&ns.bridges), &["--pacing", "realtime", "--duration-s", &rt_s], limit);
    assert_eq!(realtime.placed, in_place);
    assert!(realtime.node["command_age_max_s"].as_f64().is_some_and(f64::is_finite), "{}", realtime.node);
    for (label, r) in [
        ("loopback lockstep", &reference),
        ("split lockstep", &split),
        ("split lockstep netem", &lossy),
        ("split realtime netem", &realtime),
    ] {
        println!("{}", figures(label, r));
    }
    let _ = std::fs::remove_dir_all(&dir);
}
