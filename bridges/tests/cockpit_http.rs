//! The cockpit's HTTP side without a bus or a browser: the embedded page, the event stream
//! at its rate, the refusals that keep another site's page from flying the aircraft, and the
//! bound on connections.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use vtol_bridges::cockpit::frame::{Snapshot, View};
use vtol_bridges::cockpit::http::{ServeOptions, Server, Shared};
use vtol_control::laws::LawSelection;
use vtol_messages::AircraftState;

fn server(pilots: bool, max_connections: usize) -> (Server, Arc<Shared>) {
    let view = View { effectors: Vec::new(), laws: LawSelection::default(), processes: Default::default(), pilots };
    let mut snap = Snapshot::default();
    let mut st = AircraftState::default();
    st.header.step = 7;
    st.altitude = 50.0;
    snap.state = Some(st);
    let shared = Arc::new(Shared { view, snapshot: Mutex::new(snap), keys: Mutex::new(Vec::new()), stats: Default::default() });
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let s = Server::start(listener, shared.clone(), ServeOptions { rate_hz: 50.0, max_connections }).unwrap();
    (s, shared)
}

/// One request, the whole response (status line first).
fn request(server: &Server, text: &str) -> String {
    let mut c = TcpStream::connect(server.address).unwrap();
    c.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
    c.write_all(text.as_bytes()).unwrap();
    let mut out = String::new();
    let _ = c.read_to_string(&mut out);
    out
}

fn get(server: &Server, path: &str) -> String {
    request(server, &format!("GET {path} HTTP/1.1\r\nHost: {}\r\n\r\n", server.address))
}

fn post_key(server: &Server, content_type: &str, body: &str) -> String {
    request(
        server,
        &format!(
            "POST /key HTTP/1.1\r\nHost: localhost:{}\r\nContent-Type: {content_type}\r\nContent-Length: {}\r\n\r\n{body}",
            server.address.port(),
            body.len()
        ),
    )
}

#[test]
fn the_page_its_files_and_one_frame_are_served_from_the_binary() {
    let (s, _) = server(false, 4);
    let page = get(&s, "/");
    assert!(page.starts_with("HTTP/1.1 200 OK") && page.contains("text/html") && page.contains("id=\"pitch-deg\""), "{page}");
    assert!(page.contains("Content-Security-Policy: default-src 'self'"), "{page}");
    assert!(!page.contains("http://") && !page.contains("https://"), "nothing fetched from elsewhere");
    assert!(get(&s, "/cockpit.js").contains("new EventSource('/events')"));
    assert!(get(&s, "/cockpit.css").contains("text/css"));
    let frame = get(&s, "/frame");
    assert!(frame.contains("\"step\":7") && frame.contains("\"altitude_m\":50.0"), "{frame}");
    assert!(get(&s, "/nothing").starts_with("HTTP/1.1 404"));
    assert!(request(&s, &format!("DELETE /frame HTTP/1.1\r\nHost: {}\r\n\r\n", s.address)).starts_with("HTTP/1.1 405"));
    s.stop();
}

#[test]
fn the_event_stream_sends_frames_at_its_rate() {
    let (s, shared) = server(false, 4);
    let mut c = TcpStream::connect(s.address).unwrap();
    c.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
    write!(c, "GET /events HTTP/1.1\r\nHost: {}\r\n\r\n", s.address).unwrap();
    let mut r = BufReader::new(c);
    let mut line = String::new();
    r.read_line(&mut line).unwrap();
    assert!(line.starts_with("HTTP/1.1 200 OK"), "{line}");
    let t0 = Instant::now();
    let mut frames = 0;
    while frames < 26 {
        line.clear();
        r.read_line(&mut line).unwrap();
        if line.starts_with("data: {") {
            frames += 1;
        }
    }
    // 25 periods of 20 ms after the first frame: 0.5 s, give or take a loaded machine.
    let dt = t0.elapsed().as_secs_f64();
    assert!((0.4..2.0).contains(&dt), "26 frames at 50 Hz in {dt} s");
    drop(r);
    s.stop();
    assert!(shared.stats.frames.load(std::sync::atomic::Ordering::Relaxed) >= 26);
}

#[test]
fn keys_are_taken_as_json_from_this_machine_only_and_only_when_the_page_pilots() {
    let (s, shared) = server(true, 4);
    assert!(post_key(&s, "application/json", r#"{"key":"r"}"#).contains("{\"mapped\":true}"));
    assert!(post_key(&s, "application/json", r#"{"key":"x"}"#).contains("{\"mapped\":false}"));
    assert!(post_key(&s, "application/json", r#"{"key":"Escape"}"#).contains("{\"mapped\":false}"), "a page does not quit");
    // A form or text post (no CORS preflight from another site's page) is refused.
    assert!(post_key(&s, "text/plain", r#"{"key":"r"}"#).starts_with("HTTP/1.1 415"));
    assert!(post_key(&s, "application/json", "nonsense").starts_with("HTTP/1.1 400"));
    // A DNS-rebinding page names its own host.
    let rebound = request(
        &s,
        "POST /key HTTP/1.1\r\nHost: evil.example\r\nContent-Type: application/json\r\nContent-Length: 11\r\n\r\n{\"key\":\"r\"}",
    );
    assert!(rebound.starts_with("HTTP/1.1 421"), "{rebound}");
    assert_eq!(shared.take_keys().len(), 1, "only the one mapped key from this machine");
    s.stop();
    let (s, shared) = server(false, 4);
    assert!(post_key(&s, "application/json", r#"{"key":"r"}"#).starts_with("HTTP/1.1 409"));
    assert!(shared.take_keys().is_empty());
    s.stop();
}

#[test]
fn connections_beyond_the_bound_are_refused_at_once() {
    let (s, shared) = server(false, 2);
    let open = |s: &Server| {
        let mut c = TcpStream::connect(s.address).unwrap();
        write!(c, "GET /events HTTP/1.1\r\nHost: {}\r\n\r\n", s.address).unwrap();
        let mut r = BufReader::new(c);
        let mut line = String::new();
        r.read_line(&mut line).unwrap();
        (r, line)
    };
    let (a, la) = open(&s);
    let (b, lb) = open(&s);
    assert!(la.contains("200") && lb.contains("200"), "{la}{lb}");
    let third = get(&s, "/frame");
    assert!(third.starts_with("HTTP/1.1 503"), "{third}");
    assert_eq!(shared.stats.refused.load(std::sync::atomic::Ordering::Relaxed), 1);
    drop((a, b));
    // The streams end when their page goes (a write fails), and the bound frees up.
    let deadline = Instant::now() + Duration::from_secs(10);
    while !get(&s, "/frame").starts_with("HTTP/1.1 200") {
        assert!(Instant::now() < deadline, "the closed streams never freed their places");
        std::thread::sleep(Duration::from_millis(50));
    }
    s.stop();
}
