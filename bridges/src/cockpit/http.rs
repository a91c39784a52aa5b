//! The cockpit's HTTP side: a small HTTP/1.1 server on std's `TcpListener`, one thread per
//! connection and at most `max_connections` of them (more are answered 503 at once), that
//! never touches the bus: it reads the bridge's [`Shared`] values under a short lock and
//! queues key presses for the bus loop.
//!
//! Routes: `GET /` (the page), `/cockpit.js`, `/cockpit.css` (embedded with `include_str!`:
//! nothing is fetched from elsewhere, and the Content-Security-Policy says so to the
//! browser), `GET /events` (Server-Sent Events, one JSON [`Frame`] per `1/rate_hz` s),
//! `GET /frame` (one frame), `POST /key` (`{"key": "ArrowUp", "ctrl": false}`).
//!
//! The page can fly the aircraft, so a key is taken only as `application/json` (a form or a
//! `text/plain` post from another site's page is refused without the browser's CORS
//! preflight, which this server never answers), and, on a loopback address, only with a
//! `Host` header naming a loopback host (a DNS-rebinding page names its own).

use std::io::{self, BufRead, BufReader, Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use super::frame::{Frame, Snapshot, View};
use super::keys;
use crate::pilot::keyboard::KeyAction;

/// The page, its script and its style, in the binary.
const INDEX_HTML: &str = include_str!("page/index.html");
const COCKPIT_JS: &str = include_str!("page/cockpit.js");
const COCKPIT_CSS: &str = include_str!("page/cockpit.css");

/// Longest request head read, bytes.
const MAX_HEAD: usize = 8 * 1024;
/// Longest request body taken (a key), bytes.
const MAX_BODY: usize = 256;
/// Most key presses queued between two turns of the bus loop (more are dropped, counted).
pub const MAX_QUEUED_KEYS: usize = 256;
/// How long a connection may take to send its request.
const READ_TIMEOUT: Duration = Duration::from_secs(5);
/// How long a write may block (a page that stopped reading is dropped).
const WRITE_TIMEOUT: Duration = Duration::from_secs(2);
/// How often the accept loop looks at the stop flag.
const ACCEPT_POLL: Duration = Duration::from_millis(20);

const SECURITY_HEADERS: &str = "X-Content-Type-Options: nosniff\r\nContent-Security-Policy: default-src 'self'; \
                                img-src 'self' data:\r\nCache-Control: no-store\r\n";

/// What the bus loop and the connections share.
pub struct Shared {
    /// What does not change.
    pub view: View,
    /// The latest values.
    pub snapshot: Mutex<Snapshot>,
    /// Key presses for the bus loop.
    pub keys: Mutex<Vec<KeyAction>>,
    /// Counters of the server.
    pub stats: Stats,
}

/// What the server did.
#[derive(Debug, Default)]
pub struct Stats {
    /// Connections accepted (served or refused).
    pub connections: AtomicUsize,
    /// Refused: too many at once.
    pub refused: AtomicUsize,
    /// Frames sent on event streams.
    pub frames: AtomicUsize,
    /// Key presses taken (mapped to a pilot action).
    pub keys: AtomicUsize,
    /// Key presses dropped (queue full).
    pub keys_dropped: AtomicUsize,
}

impl Shared {
    /// The frame of the latest values now.
    pub fn frame(&self) -> Frame {
        let snap = self.snapshot.lock().unwrap_or_else(|e| e.into_inner()).clone();
        Frame::build(&self.view, &snap, Instant::now())
    }

    /// The queued key presses, oldest first.
    pub fn take_keys(&self) -> Vec<KeyAction> {
        std::mem::take(&mut *self.keys.lock().unwrap_or_else(|e| e.into_inner()))
    }
}

/// How the server serves.
#[derive(Clone, Copy, Debug)]
pub struct ServeOptions {
    /// Frames per second on each event stream.
    pub rate_hz: f64,
    /// Most connections at once.
    pub max_connections: usize,
}

/// The running server: stopped and joined by [`Server::stop`].
pub struct Server {
    /// The address it serves on.
    pub address: SocketAddr,
    quit: Arc<AtomicBool>,
    accept: Option<JoinHandle<()>>,
}

impl Server {
    /// Serves `shared` on `listener` from a thread of its own.
    pub fn start(listener: TcpListener, shared: Arc<Shared>, options: ServeOptions) -> io::Result<Server> {
        let address = listener.local_addr()?;
        listener.set_nonblocking(true)?;
        let quit = Arc::new(AtomicBool::new(false));
        let q = quit.clone();
        let accept = std::thread::Builder::new().name("cockpit-http".into()).spawn(move || accept_loop(listener, shared, options, q))?;
        Ok(Server { address, quit, accept: Some(accept) })
    }

    /// Stops accepting, ends every connection (an event stream within one frame period)
    /// and joins their threads.
    pub fn stop(mut self) {
        self.quit.store(true, Ordering::SeqCst);
        if let Some(h) = self.accept.take() {
            let _ = h.join();
        }
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        self.quit.store(true, Ordering::SeqCst);
    }
}

fn accept_loop(listener: TcpListener, shared: Arc<Shared>, options: ServeOptions, quit: Arc<AtomicBool>) {
    let active = Arc::new(AtomicUsize::new(0));
    let mut threads: Vec<JoinHandle<()>> = Vec::new();
    let local = listener.local_addr().ok();
    while !quit.load(Ordering::SeqCst) {
        threads.retain(|h| !h.is_finished());
        match listener.accept() {
            Ok((stream, _)) => {
                shared.stats.connections.fetch_add(1, Ordering::Relaxed);
                if active.load(Ordering::SeqCst) >= options.max_connections {
                    shared.stats.refused.fetch_add(1, Ordering::Relaxed);
                    let _ = refuse_busy(stream);
                    continue;
                }
                active.fetch_add(1, Ordering::SeqCst);
                let (shared, quit, active2) = (shared.clone(), quit.clone(), active.clone());
                let spawned = std::thread::Builder::new().name("cockpit-conn".into()).spawn(move || {
                    let _ = Connection { shared: &shared, quit: &quit, options, local }.serve(stream);
                    active2.fetch_sub(1, Ordering::SeqCst);
                });
                match spawned {
                    Ok(h) => threads.push(h),
                    Err(_) => drop(active.fetch_sub(1, Ordering::SeqCst)),
                }
            }
            Err(e) if e.kind() == io::ErrorKind::WouldBlock => std::thread::sleep(ACCEPT_POLL),
            Err(_) => std::thread::sleep(ACCEPT_POLL),
        }
    }
    for h in threads {
        let _ = h.join();
    }
}

fn refuse_busy(mut stream: TcpStream) -> io::Result<()> {
    stream.set_write_timeout(Some(WRITE_TIMEOUT))?;
    respond(&mut stream, "503 Service Unavailable", "text/plain", b"cockpit: too many connections\n")
}

/// One request's head: method, path and the headers the server reads.
#[derive(Debug, Default, PartialEq)]
pub struct Request {
    /// `GET`, `POST`, ...
    pub method: String,
    /// The path, without a query.
    pub path: String,
    /// `Host`.
    pub host: Option<String>,
    /// `Content-Type`.
    pub content_type: Option<String>,
    /// `Content-Length`.
    pub content_length: usize,
}

/// Reads a request head (at most [`MAX_HEAD`] bytes); `None` on a malformed one.
fn read_head(reader: &mut impl BufRead) -> io::Result<Option<Request>> {
    let mut head = Vec::new();
    let mut limited = reader.take(MAX_HEAD as u64);
    loop {
        let before = head.len();
        let n = limited.read_until(b'\n', &mut head)?;
        if n == 0 {
            return Ok(None);
        }
        let line = &head[before..];
        if line == b"\r\n" || line == b"\n" {
            break;
        }
    }
    Ok(parse_head(&String::from_utf8_lossy(&head)))
}

/// Parses a request head.
pub fn parse_head(text: &str) -> Option<Request> {
    let mut lines = text.lines();
    let mut first = lines.next()?.split_whitespace();
    let (method, target) = (first.next()?, first.next()?);
    let mut r = Request { method: method.to_string(), path: target.split('?').next().unwrap_or(target).to_string(), ..Default::default() };
    for line in lines {
        let Some((name, value)) = line.split_once(':') else { continue };
        let value = value.trim();
        match name.trim().to_ascii_lowercase().as_str() {
            "host" => r.host = Some(value.to_string()),
            "content-type" => r.content_type = Some(value.to_ascii_lowercase()),
            "content-length" => r.content_length = value.parse().ok()?,
            _ => {}
        }
    }
    Some(r)
}

/// True when `host` (a `Host` header) names a loopback host: `localhost`, `127.x.y.z` or
/// `[::1]`, with or without a port.
pub fn loopback_host(host: &str) -> bool {
    let name = if let Some(rest) = host.strip_prefix('[') {
        rest.split(']').next().unwrap_or("")
    } else {
        host.rsplit_once(':').map_or(host, |(h, _)| h)
    };
    name.eq_ignore_ascii_case("localhost") || name.parse::<std::net::IpAddr>().is_ok_and(|ip| ip.is_loopback())
}

fn respond(stream: &mut TcpStream, status: &str, content_type: &str, body: &[u8]) -> io::Result<()> {
    let head = format!(
        "HTTP/1.1 {status}\r\nContent-Type: {content_type}\r\nContent-Length: {}\r\n{SECURITY_HEADERS}Connection: close\r\n\r\n",
        body.len()
    );
    stream.write_all(head.as_bytes())?;
    stream.write_all(body)?;
    stream.flush()
}

/// The key a page posts.
#[derive(serde::Deserialize)]
struct KeyPost {
    key: String,
    #[serde(default)]
    ctrl: bool,
}

struct Connection<'a> {
    shared: &'a Shared,
    quit: &'a AtomicBool,
    options: ServeOptions,
    local: Option<SocketAddr>,
}

impl Connection<'_> {
    fn serve(&self, mut stream: TcpStream) -> io::Result<()> {
        stream.set_read_timeout(Some(READ_TIMEOUT))?;
        stream.set_write_timeout(Some(WRITE_TIMEOUT))?;
        let _ = stream.set_nodelay(true);
        let mut reader = BufReader::new(stream.try_clone()?);
        let Some(req) = read_head(&mut reader)? else {
            return respond(&mut stream, "400 Bad Request", "text/plain", b"malformed request\n");
        };
        let on_loopback = self.local.is_some_and(|a| a.ip().is_loopback());
        if on_loopback && !req.host.as_deref().is_some_and(loopback_host) {
            return respond(&mut stream, "421 Misdirected Request", "text/plain", b"cockpit: the Host header must name this machine\n");
        }
        match (req.method.as_str(), req.path.as_str()) {
            ("GET", "/" | "/index.html") => respond(&mut stream, "200 OK", "text/html; charset=utf-8", INDEX_HTML.as_bytes()),
            ("GET", "/cockpit.js") => respond(&mut stream, "200 OK", "text/javascript; charset=utf-8", COCKPIT_JS.as_bytes()),
            ("GET", "/cockpit.css") => respond(&mut stream, "200 OK", "text/css; charset=utf-8", COCKPIT_CSS.as_bytes()),
            ("GET", "/frame") => {
                let json = serde_json::to_vec(&self.shared.frame()).unwrap_or_default();
                respond(&mut stream, "200 OK", "application/json", &json)
            }
            ("GET", "/events") => self.events(stream),
            ("POST", "/key") => self.key(&mut stream, &mut reader, &req),
            (_, "/" | "/index.html" | "/cockpit.js" | "/cockpit.css" | "/frame" | "/events" | "/key") => {
                respond(&mut stream, "405 Method Not Allowed", "text/plain", b"method not allowed\n")
            }
            _ => respond(&mut stream, "404 Not Found", "text/plain", b"not found\n"),
        }
    }

    /// The event stream: a frame every `1/rate_hz` s on absolute deadlines, until the page
    /// goes or the server stops.
    fn events(&self, mut stream: TcpStream) -> io::Result<()> {
        let head = format!(
            "HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\n{SECURITY_HEADERS}Connection: keep-alive\r\n\r\nretry: 1000\n\n"
        );
        stream.write_all(head.as_bytes())?;
        let period = Duration::from_secs_f64(1.0 / self.options.rate_hz);
        let mut next = Instant::now();
        while !self.quit.load(Ordering::SeqCst) {
            let json = serde_json::to_string(&self.shared.frame()).unwrap_or_default();
            stream.write_all(format!("data: {json}\n\n").as_bytes())?;
            stream.flush()?;
            self.shared.stats.frames.fetch_add(1, Ordering::Relaxed);
            next += period;
            let now = Instant::now();
            if next > now {
                std::thread::sleep(next - now);
            } else {
                // Late (a stalled VM): the next frame now, no burst to catch up.
                next = now;
            }
        }
        Ok(())
    }

    fn key(&self, stream: &mut TcpStream, reader: &mut impl Read, req: &Request) -> io::Result<()> {
        if !req.content_type.as_deref().is_some_and(|t| t.starts_with("application/json")) {
            return respond(stream, "415 Unsupported Media Type", "text/plain", b"a key is posted as application/json\n");
        }
        if req.content_length > MAX_BODY {
            return respond(stream, "413 Content Too Large", "text/plain", b"a key is a short JSON object\n");
        }
        let mut body = vec![0; req.content_length];
        reader.read_exact(&mut body)?;
        let Ok(post) = serde_json::from_slice::<KeyPost>(&body) else {
            return respond(stream, "400 Bad Request", "text/plain", b"expected {\"key\": NAME}\n");
        };
        if !self.shared.view.pilots {
            return respond(stream, "409 Conflict", "text/plain", b"this session's pilot is not the cockpit ([pilot] input)\n");
        }
        let action = (post.key.len() <= keys::MAX_KEY_NAME).then(|| keys::page_action(&post.key, post.ctrl)).flatten();
        if let Some(a) = action {
            let mut q = self.shared.keys.lock().unwrap_or_else(|e| e.into_inner());
            if q.len() < MAX_QUEUED_KEYS {
                q.push(a);
                self.shared.stats.keys.fetch_add(1, Ordering::Relaxed);
            } else {
                self.shared.stats.keys_dropped.fetch_add(1, Ordering::Relaxed);
            }
        }
        let body = format!("{{\"mapped\":{}}}", action.is_some());
        respond(stream, "200 OK", "application/json", body.as_bytes())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn heads_parse_and_only_loopback_hosts_pass() {
        let r =
            parse_head("POST /key?x=1 HTTP/1.1\r\nHost: 127.0.0.1:8780\r\nContent-Type: Application/JSON\r\nContent-Length: 13\r\n\r\n")
                .unwrap();
        assert_eq!(r.method, "POST");
        assert_eq!(r.path, "/key");
        assert_eq!(r.content_type.as_deref(), Some("application/json"));
        assert_eq!(r.content_length, 13);
        assert!(parse_head("GET / HTTP/1.1\r\nContent-Length: x\r\n\r\n").is_none());
        for host in ["127.0.0.1:8780", "localhost:80", "LOCALHOST", "[::1]:8780", "127.0.0.2"] {
            assert!(loopback_host(host), "{host}");
        }
        for host in ["evil.example:8780", "10.0.0.1:8780", "[2001:db8::1]:80", ""] {
            assert!(!loopback_host(host), "{host}");
        }
    }
}
