//! The cockpit page in a real browser: Debian's Chromium, headless, driven by Playwright
//! (`tests/browser/cockpit.mjs`, run by the machine's Node.js), opens the page of a running
//! realtime session (`sessions/cockpit.toml`: the page's keys pilot), reads the attitude and
//! altitude it shows, presses the vertical lever key, and saves a screenshot
//! (`target/cockpit-browser/cockpit.png`; a copy is `docs/cockpit.png`).
//!
//! The session is recorded, and the checks hold the page against the bus: every number read
//! on the page equals the recorded AircraftState of the step the page shows beside it, to the
//! page's rounding (3 decimals); the key press is in the recorded PilotInput (the vertical
//! lever from 0.5 to 0.7, between the samples before and after it) and the aircraft climbs.
//!
//! Needs `/usr/bin/chromium` (`apt-get install -y chromium`), `/usr/bin/node` and
//! `tests/browser/node_modules` (`npm ci` in tests/browser); `tests/run` sets both up. The
//! test fails, saying the command, when one is missing.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use common::{root, VTOL};
use serde_json::Value;
use vtol_bridges::recorder::reader::Recording;
use vtol_messages::{AircraftState, Message, MessageKind, PilotInput};

const CHROMIUM: &str = "/usr/bin/chromium";
const NODE: &str = "/usr/bin/node";

/// What the page prints its numbers with: 3 decimals, so half of 1e-3 plus the float noise.
const PAGE_ROUNDING: f64 = 5.001e-4;

/// The browser, Node.js and Playwright are there, or the test fails with the command that
/// installs what is missing.
fn prerequisites() -> PathBuf {
    let browser = root().join("tests/browser");
    assert!(
        Path::new(CHROMIUM).exists(),
        "{CHROMIUM} is missing: install Debian's Chromium with `apt-get install -y chromium` (tests/run does it when root)"
    );
    assert!(Path::new(NODE).exists(), "{NODE} is missing: install Node.js with `apt-get install -y nodejs npm`");
    assert!(
        browser.join("node_modules/playwright-core/package.json").exists(),
        "tests/browser/node_modules is missing: install the pinned Playwright with `cd {} && npm ci` (tests/run does it)",
        browser.display()
    );
    browser
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0").and_then(|l| l.local_addr()).map(|a| a.port()).expect("a free loopback port")
}

/// Waits for `child` at most `limit`, then kills it; its (success, stdout, stderr).
fn wait_bounded(mut child: Child, limit: Duration) -> (bool, String, String) {
    let deadline = Instant::now() + limit;
    while child.try_wait().expect("wait").is_none() {
        if Instant::now() >= deadline {
            let _ = Command::new("kill").args(["-TERM", &child.id().to_string()]).status();
            std::thread::sleep(Duration::from_secs(5));
            let _ = child.kill();
            break;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let o = child.wait_with_output().expect("output");
    (o.status.success(), String::from_utf8_lossy(&o.stdout).into(), String::from_utf8_lossy(&o.stderr).into())
}

fn num(sample: &Value, id: &str) -> f64 {
    sample[id].as_str().and_then(|s| s.parse().ok()).unwrap_or_else(|| panic!("#{id} holds no number: {sample}"))
}

#[test]
fn the_cockpit_page_in_chromium_follows_the_bus_and_its_keys_fly_the_aircraft() {
    let browser = prerequisites();
    let out = std::env::temp_dir().join(format!("vtol-cockpit-browser-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let recording = out.join("cockpit.mcap");
    let port = free_port();
    let address = format!("127.0.0.1:{port}");
    let session = root().join("sessions/cockpit.toml");
    let args = [
        "run".to_string(),
        session.display().to_string(),
        "--session-name".into(),
        format!("e2e-cockpit-{}", std::process::id()),
        "--cockpit".into(),
        address.clone(),
        "--duration".into(),
        "16".into(),
        "--output-dir".into(),
        out.display().to_string(),
        "--record".into(),
        recording.display().to_string(),
        "--quiet".into(),
    ];
    let mut run = Command::new(VTOL).args(&args).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("start vtol run");

    // The page is up once the cockpit accepts connections.
    let deadline = Instant::now() + Duration::from_secs(60);
    while std::net::TcpStream::connect(&address).is_err() {
        if run.try_wait().expect("wait").is_some() || Instant::now() >= deadline {
            let (_, stdout, stderr) = wait_bounded(run, Duration::from_secs(1));
            panic!("the cockpit never served on {address}\n{stdout}\n{stderr}");
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    let shots = root().join("target/cockpit-browser");
    std::fs::create_dir_all(&shots).expect("target/cockpit-browser");
    let shot = shots.join("cockpit.png");
    let _ = std::fs::remove_file(&shot);
    let driver = Command::new(NODE)
        .arg(browser.join("cockpit.mjs"))
        .arg(format!("http://{address}/"))
        .arg(&shot)
        .current_dir(&browser)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start node");
    let (driven, page_out, page_err) = wait_bounded(driver, Duration::from_secs(90));
    let (ran, stdout, stderr) = wait_bounded(run, Duration::from_secs(90));
    assert!(driven, "the browser driver failed:\n{page_out}\n{page_err}");
    assert!(ran, "vtol run failed:\n{stdout}\n{stderr}");
    let page: Value = serde_json::from_str(page_out.trim()).unwrap_or_else(|e| panic!("driver output: {e}\n{page_out}"));

    // The page itself: no script error, nothing fetched from elsewhere, every panel filled.
    assert_eq!(page["errors"].as_array().map(Vec::len), Some(0), "{}", page["errors"]);
    assert_eq!(page["foreign_requests"].as_array().map(Vec::len), Some(0), "{}", page["foreign_requests"]);
    let samples = page["samples"].as_array().expect("samples");
    let first = &samples[0];
    assert_eq!(first["link"], "live");
    assert_eq!(first["effectors"], 17, "the Lift+Cruise's 17 effectors");
    assert!(first["processes"].as_u64().unwrap() >= 5, "{first}");
    assert!(first["laws"].as_str().unwrap().contains("ACAH"), "{first}");

    // The bus, as recorded: the states by step, the pilot inputs in order.
    let rec = Recording::load(&recording).expect("the recording");
    let mut states: BTreeMap<u64, AircraftState> = BTreeMap::new();
    let mut pilot: Vec<PilotInput> = Vec::new();
    for m in &rec.messages {
        match rec.channel(m).kind {
            MessageKind::AircraftState => {
                let s = AircraftState::decode_cdr(&m.data).expect("state");
                states.insert(s.header.step, s);
            }
            MessageKind::PilotInput => pilot.push(PilotInput::decode_cdr(&m.data).expect("pilot input")),
            _ => {}
        }
    }
    assert!(!states.is_empty() && !pilot.is_empty(), "{} states, {} pilot inputs", states.len(), pilot.len());

    // Every number shown equals the state of the step shown beside it.
    let mut steps = Vec::new();
    for s in samples {
        let step = num(s, "step") as u64;
        let st = states.get(&step).unwrap_or_else(|| panic!("the page shows step {step}, which the node never published"));
        let heading = st.euler[2].to_degrees().rem_euclid(360.0);
        let shown_heading = num(s, "heading-deg");
        let checks = [
            ("roll-deg", num(s, "roll-deg") - st.euler[0].to_degrees()),
            ("pitch-deg", num(s, "pitch-deg") - st.euler[1].to_degrees()),
            // Circular: 359.9995 and 0.000 are one heading.
            ("heading-deg", ((shown_heading - heading + 180.0).rem_euclid(360.0)) - 180.0),
            ("altitude-m", num(s, "altitude-m") - st.altitude),
            ("airspeed-m-s", num(s, "airspeed-m-s") - st.airspeed),
            ("vertical-speed-m-s", num(s, "vertical-speed-m-s") + st.velocity_ned[2]),
        ];
        for (id, diff) in checks {
            assert!(diff.abs() <= PAGE_ROUNDING, "#{id} at step {step} is off the bus by {diff}: {s}");
        }
        steps.push(step);
    }
    assert!(steps.windows(2).all(|w| w[0] <= w[1]) && steps.last() > steps.first(), "the page's steps move on: {steps:?}");

    // The key press: in the recorded PilotInput between the samples before and after it,
    // and the aircraft climbs under VRC.
    let (before, after): (Vec<&Value>, Vec<&Value>) = samples.iter().partition(|s| s["tag"] == "before");
    let last_before = num(before.last().unwrap(), "step") as u64;
    let first_after = num(after[0], "step") as u64;
    let moved = pilot.iter().find(|p| p.throttle > 0.5 + 1e-9).expect("a PilotInput with the lever moved");
    assert!(
        (last_before..first_after).contains(&moved.header.step),
        "the lever moved at step {}, not between {last_before} and {first_after}",
        moved.header.step
    );
    assert!(pilot.iter().filter(|p| p.header.step < last_before).all(|p| p.throttle == 0.5 && p.pitch == 0.0));
    let top = pilot.iter().map(|p| p.throttle).fold(0.0, f64::max);
    assert!((top - 0.7).abs() < 1e-9, "four presses of R: lever 0.5 + 4 × 0.05, got {top}");
    assert!(num(after.last().unwrap(), "pilot-throttle") > 0.65);
    let climbed = num(after.last().unwrap(), "altitude-m") - num(before[0], "altitude-m");
    assert!(climbed > 1.0, "climbed {climbed} m after the lever went up");

    // The screenshot, a PNG.
    let png = std::fs::read(&shot).expect("the screenshot");
    assert!(png.starts_with(b"\x89PNG") && png.len() > 10_000, "{} bytes", png.len());
    let _ = std::fs::remove_dir_all(&out);
}

/// The page's keys need realtime pacing, and the page a loopback address: both refused
/// before any process starts, naming what to change.
#[test]
fn a_cockpit_pilot_under_lockstep_or_off_loopback_is_refused_before_anything_starts() {
    let session = root().join("sessions/cockpit.toml").display().to_string();
    let out = std::env::temp_dir().join(format!("vtol-cockpit-refused-{}", std::process::id()));
    let run = |extra: &[&str]| {
        let o =
            Command::new(VTOL).args(["run", &session, "--output-dir", &out.display().to_string()]).args(extra).output().expect("vtol run");
        assert!(!o.status.success());
        assert!(!out.join("logs").exists(), "nothing started");
        String::from_utf8_lossy(&o.stderr).to_string()
    };
    let e = run(&["--pacing", "lockstep"]);
    assert!(e.contains("pacing = \"lockstep\" cannot be flown with pilot.input = \"cockpit\""), "{e}");
    let e = run(&["--cockpit", "0.0.0.0:8780"]);
    assert!(e.contains("--cockpit: cockpit.address: 0.0.0.0:8780 is not loopback") && e.contains("allow_remote = true"), "{e}");
    let _ = std::fs::remove_dir_all(&out);
}
