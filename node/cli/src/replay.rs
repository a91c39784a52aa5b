//! `vtol replay FILE`: republishes a recording on the bus (`vtol_bridges::recorder::replay`
//! does it; docs/recording.md, "Replay"). Paced by the recorder's wall-clock receive times
//! (`--pace wall`, the default), by simulated time (`--pace sim`: a lockstep session replays
//! at its simulated speed, not at the speed its loop ran), or as fast as the consumers
//! acknowledge (`--pace fast`, or `--as-fast-as-possible`). While it waits for subscribers
//! it says so on stderr.

use std::path::PathBuf;
use std::time::Duration;

use anyhow::{anyhow, Context, Result};
use vtol_bridges::launch::signal_flag;
use vtol_bridges::recorder::reader::Recording;
use vtol_bridges::recorder::replay::{Pace, Replay, ReplayError, ReplayOptions, WaitEvent};
use vtol_bridges::viewer::replayed::LiveView;
use vtol_bus::launcher::ViewerOptions;
use vtol_bus::{self as bus, TransportConfig, TransportKind};
use vtol_messages::Session;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The MCAP recording.
    pub file: PathBuf,
    /// Pacing: wall (the recorder's receive times), sim (simulated time) or fast (as fast as
    /// the consumers acknowledge, without loss: see --window).
    #[arg(long, value_enum, default_value_t = Pace::Wall)]
    pub pace: Pace,
    /// Speed factor of wall and sim pacing (2 = twice as fast).
    #[arg(long, default_value_t = 1.0)]
    pub speed: f64,
    /// The same as --pace fast.
    #[arg(long, conflicts_with_all = ["speed", "pace"])]
    pub as_fast_as_possible: bool,
    /// Only these topics: suffixes or full names, `*` as a wildcard, comma-separated.
    #[arg(long, value_delimiter = ',')]
    pub topics: Vec<String>,
    /// Start again after the last message, until SIGINT/SIGTERM.
    #[arg(long = "loop")]
    pub repeat: bool,
    /// Start this many seconds (of log time) after the first message.
    #[arg(long, default_value_t = 0.0)]
    pub seek_s: f64,
    /// Publish under this session's topics (default: the recorded session).
    #[arg(long)]
    pub session_name: Option<String>,
    /// Transport.
    #[arg(long, value_enum, default_value_t = TransportKind::Iceoryx2)]
    pub transport: TransportKind,
    /// zenoh: endpoint to listen on (repeatable).
    #[arg(long)]
    pub listen: Vec<String>,
    /// zenoh: endpoint to connect to (repeatable).
    #[arg(long)]
    pub connect: Vec<String>,
    /// Receive-queue depth (iceoryx2: the service's, every process must agree; zenoh and
    /// in-process: of the replay's own acknowledgement subscriber).
    #[arg(long)]
    pub queue_depth: Option<usize>,
    /// Process name on the bus (and of its credentials, `replay`: docs/security.md).
    #[arg(long, default_value = vtol_bus::auth::REPLAY)]
    pub process: String,
    /// Wait at most this long for subscribers before the first message, s (fast pacing:
    /// every replayed topic must have one).
    #[arg(long, default_value_t = 10.0)]
    pub wait_subscribers_s: f64,
    /// Fast pacing: most messages published and not yet acknowledged (0: no
    /// acknowledgements); at most the consumers' receive-queue depth.
    #[arg(long, default_value_t = bus::DEFAULT_QUEUE_DEPTH)]
    pub window: usize,
    /// Fast pacing: how many consumers acknowledge.
    #[arg(long, default_value_t = 1)]
    pub consumers: usize,
    /// Fast pacing: give up when no acknowledgement comes for this long, s.
    #[arg(long, default_value_t = 10.0)]
    pub ack_timeout_s: f64,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
    /// Serve the replayed messages to Foxglove on this loopback `IP:PORT` as a live view
    /// (the viewer bridge in this process, with the recording's aircraft; e.g.
    /// 127.0.0.1:8765). Layout: recordings/foxglove_layout_live.json.
    #[arg(long, value_name = "ADDR")]
    pub view: Option<String>,
    /// The live view's rate, Hz of wall-clock time.
    #[arg(long, default_value_t = 30.0, requires = "view")]
    pub view_rate_hz: f64,
}

fn seconds(flag: &str, v: f64) -> Result<Duration> {
    Duration::try_from_secs_f64(v.clamp(0.0, vtol_dynamics::limits::DAY_S)).map_err(|e| anyhow!("{flag} {v}: {e}"))
}

pub fn run(a: &Args) -> Result<()> {
    let stop = signal_flag()?;
    let rec = Recording::load(&a.file)?;
    let file = a.file.display().to_string();
    let name = rec
        .session_name_or(a.session_name.as_deref())
        .ok_or_else(|| anyhow!("{file}: no session name in the recording; give --session-name"))?;
    let session = Session::new(&name).map_err(|e| anyhow!("--session-name: {e}"))?;
    let transport = TransportConfig::new(a.transport, &a.listen, &a.connect, None, a.queue_depth);
    let bus = bus::connect(&transport, &session, &a.process).with_context(|| format!("connecting to session {name}"))?;
    let opts = ReplayOptions {
        pace: if a.as_fast_as_possible { Pace::Fast } else { a.pace },
        speed: a.speed,
        topics: a.topics.clone(),
        seek_s: a.seek_s,
        repeat: a.repeat,
        window: a.window,
        consumers: a.consumers,
        ack_timeout: seconds("--ack-timeout-s", a.ack_timeout_s.max(0.001))?,
    };
    let mut replay = Replay::new(&rec, &file, &bus, opts).with_context(|| file.clone())?;
    let viewer = match &a.view {
        Some(addr) => {
            let options = ViewerOptions { enabled: true, address: addr.clone(), rate_hz: a.view_rate_hz, ..Default::default() };
            let view = LiveView::start(&rec, &file, &session, &transport, options).context("--view")?;
            eprintln!("vtol replay: live view on ws://{}: in Foxglove, Open connection, Foxglove WebSocket", view.address);
            Some(view)
        }
        None => None,
    };
    match replay.wait_for_subscribers(seconds("--wait-subscribers-s", a.wait_subscribers_s)?, &stop, &mut |e: &WaitEvent| {
        eprintln!("vtol replay: {e}")
    }) {
        Err(e @ ReplayError::NoSubscriber { .. }) => return Err(anyhow!("{e} (restrict with --topics)")),
        r => r?,
    }
    let report = replay.run(&stop);
    if let Some(view) = viewer {
        eprintln!("vtol replay: {}", view.finish());
    }
    let report = report?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!("{report}");
    }
    Ok(())
}
