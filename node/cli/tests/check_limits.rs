//! `vtol check` applies the node's limits: a file it says ok to, a session runs. It prints
//! warnings for legal but suspicious values, and refuses a FIFO instead of blocking on it.

mod common;

use std::process::Command;
use std::time::{Duration, Instant};

use common::{aircraft, Scratch, VTOL};

fn quadrotor() -> String {
    std::fs::read_to_string(aircraft("quadrotor.toml")).unwrap()
}

fn check(path: &std::path::Path) -> (Option<i32>, String) {
    let out = Command::new(VTOL).arg("check").arg(path).output().unwrap();
    (out.status.code(), format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr)))
}

#[test]
fn check_refuses_what_the_messages_cannot_carry_and_prints_warnings() {
    let scratch = Scratch::new("check-capacity");
    let dir = &scratch.0;
    let mut text = quadrotor();
    for i in 0..70 {
        text.push_str(&format!("\n[elements.ballast_{i}]\ntype = \"hinge\"\nposition_m = [0.0, 0.0, 0.0]\nmass_kg = 0.001\n"));
    }
    let f = dir.join("many.toml");
    std::fs::write(&f, text).unwrap();
    let (code, out) = check(&f);
    assert_eq!(code, Some(1), "{out}");
    assert!(out.contains("elements; the messages carry at most"), "{out}");

    let spare = "\n[[effectors]]\nname = \"spare\"\nkind = \"deflection\"\nunit = \"deg\"\nmin = -10.0\nmax = 10.0\nactuator = { model = \"first_order\", time_constant_s = 0.05 }\n";
    let f = dir.join("spare.toml");
    std::fs::write(&f, format!("{}{spare}", quadrotor())).unwrap();
    let (code, out) = check(&f);
    assert_eq!(code, Some(0), "{out}");
    assert!(out.contains("warning: ") && out.contains("effector `spare` drives nothing"), "{out}");
    assert!(out.contains(": ok ("), "{out}");
}

#[test]
fn check_refuses_a_fifo_at_once() {
    let scratch = Scratch::new("check-fifo");
    let dir = &scratch.0;
    let fifo = dir.join("aircraft.toml");
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let mut child = Command::new(VTOL)
        .arg("check")
        .arg(&fifo)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(20);
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            panic!("vtol check still blocked on a FIFO after 20 s");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let out = child.wait_with_output().unwrap();
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert_eq!(status.code(), Some(1), "{text}");
    assert!(text.contains("not a regular file (a FIFO)"), "{text}");
}
