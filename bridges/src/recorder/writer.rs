//! The MCAP file of a recording: one `ros2msg` schema per message type, one `cdr` channel
//! per topic, zstd chunks closed at least every `flush_s`, the `session` metadata and the
//! aircraft file as an attachment at the start, the `counts` metadata at the end.

use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use vtol_messages::schema::ROS_PACKAGE;
use vtol_messages::MessageKind;

use crate::error::BridgeError;

/// MCAP profile of our files: ROS 2 message definitions, CDR payloads (the MCAP registry's
/// `ros2` profile).
pub const PROFILE: &str = "ros2";
/// Name of the metadata record that describes the session.
pub const SESSION_METADATA: &str = "session";
/// Name of the metadata record with the per-stream counts, written at the end.
pub const COUNTS_METADATA: &str = "counts";
/// Channel metadata key holding the message kind (`AircraftState`, ...).
pub const KIND_KEY: &str = "vtol.kind";

/// MCAP schema name of a message kind: `vtol_msgs/msg/AircraftState`.
pub fn schema_name(kind: MessageKind) -> String {
    format!("{ROS_PACKAGE}/msg/{}", kind.ros_name())
}

/// How the file is written.
#[derive(Clone, Debug)]
pub struct WriterOptions {
    /// Longest wall-clock time between two flushes.
    pub flush_every: Duration,
    /// zstd level (0: zstd's default).
    pub zstd_level: u32,
    /// Target uncompressed chunk size, bytes (a chunk is also closed at every flush).
    pub chunk_size: u64,
}

impl Default for WriterOptions {
    fn default() -> Self {
        WriterOptions { flush_every: Duration::from_millis(500), zstd_level: 1, chunk_size: 4 << 20 }
    }
}

/// A file being recorded.
pub struct RecordingWriter {
    writer: mcap::Writer<BufWriter<File>>,
    path: PathBuf,
    flush_every: Duration,
    last_flush: Instant,
    /// Messages written.
    pub messages: u64,
    /// Payload bytes written (before compression).
    pub payload_bytes: u64,
    /// Flushes done.
    pub flushes: u64,
    schemas: HashMap<String, u16>,
}

fn mcap_err(path: &Path, e: impl Into<crate::error::WriteError>) -> BridgeError {
    BridgeError::Write { path: path.display().to_string(), source: e.into() }
}

impl RecordingWriter {
    /// Creates (truncates) `path` and writes the MCAP header.
    pub fn create(path: &Path, opts: &WriterOptions) -> Result<Self, BridgeError> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| mcap_err(dir, e))?;
        }
        let file = File::create(path).map_err(|e| mcap_err(path, e))?;
        let writer = mcap::WriteOptions::new()
            .profile(PROFILE)
            .library(concat!("vtol-bridges ", env!("CARGO_PKG_VERSION")))
            .compression(Some(mcap::Compression::Zstd))
            .compression_level(opts.zstd_level)
            // One compression thread: the recorder shares two cores with the loop.
            .compression_threads(0)
            .chunk_size(Some(opts.chunk_size))
            .create(BufWriter::with_capacity(1 << 20, file))
            .map_err(|e| mcap_err(path, e))?;
        Ok(RecordingWriter {
            writer,
            path: path.to_path_buf(),
            flush_every: opts.flush_every,
            last_flush: Instant::now(),
            messages: 0,
            payload_bytes: 0,
            flushes: 0,
            schemas: HashMap::new(),
        })
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    fn err(&self, e: impl Into<crate::error::WriteError>) -> BridgeError {
        mcap_err(&self.path, e)
    }

    fn schema(&mut self, name: &str, encoding: &str, text: &str) -> Result<u16, BridgeError> {
        if let Some(&id) = self.schemas.get(name) {
            return Ok(id);
        }
        let id = self.writer.add_schema(name, encoding, text.as_bytes()).map_err(|e| self.err(e))?;
        self.schemas.insert(name.to_string(), id);
        Ok(id)
    }

    /// A `cdr` channel on `topic` carrying `kind` (schema `ros2msg`, shared by every channel
    /// of that kind); returns the channel id.
    pub fn add_bus_channel(&mut self, topic: &str, kind: MessageKind) -> Result<u16, BridgeError> {
        let schema = self.schema(&schema_name(kind), "ros2msg", &kind.mcap_schema_text())?;
        let meta =
            BTreeMap::from([(KIND_KEY.to_string(), kind.ros_name().to_string()), ("vtol.type_id".to_string(), (kind as u32).to_string())]);
        self.writer.add_channel(schema, topic, "cdr", &meta).map_err(|e| self.err(e))
    }

    /// A `json` channel on `topic` with a `jsonschema` schema `name`.
    pub fn add_json_channel(&mut self, topic: &str, name: &str, schema: &str) -> Result<u16, BridgeError> {
        let schema = self.schema(name, "jsonschema", schema)?;
        self.writer.add_channel(schema, topic, "json", &BTreeMap::new()).map_err(|e| self.err(e))
    }

    /// Writes a metadata record (closes the current chunk first).
    pub fn metadata(&mut self, name: &str, entries: BTreeMap<String, String>) -> Result<(), BridgeError> {
        let m = mcap::records::Metadata { name: name.to_string(), metadata: entries };
        self.writer.write_metadata(&m).map_err(|e| self.err(e))
    }

    /// Writes an attachment.
    pub fn attach(&mut self, name: &str, media_type: &str, time_ns: u64, data: &[u8]) -> Result<(), BridgeError> {
        let a = mcap::Attachment {
            log_time: time_ns,
            create_time: time_ns,
            name: name.to_string(),
            media_type: media_type.to_string(),
            data: std::borrow::Cow::Borrowed(data),
        };
        self.writer.attach(&a).map_err(|e| self.err(e))
    }

    /// Writes one message, then flushes if `flush_every` has passed since the last flush.
    pub fn write(&mut self, channel: u16, sequence: u32, log_time: u64, publish_time: u64, data: &[u8]) -> Result<(), BridgeError> {
        let header = mcap::records::MessageHeader { channel_id: channel, sequence, log_time, publish_time };
        self.writer.write_to_known_channel(&header, data).map_err(|e| self.err(e))?;
        self.messages += 1;
        self.payload_bytes += data.len() as u64;
        self.flush_if_due()
    }

    /// Flushes if `flush_every` has passed since the last flush.
    pub fn flush_if_due(&mut self) -> Result<(), BridgeError> {
        if self.last_flush.elapsed() >= self.flush_every {
            self.flush()?;
        }
        Ok(())
    }

    /// Time until the next flush is due.
    pub fn flush_due_in(&self) -> Duration {
        self.flush_every.saturating_sub(self.last_flush.elapsed())
    }

    /// Closes the current chunk and writes everything out to the operating system: a reader
    /// recovers every message written so far even if this process is killed right after.
    pub fn flush(&mut self) -> Result<(), BridgeError> {
        self.writer.flush().map_err(|e| self.err(e))?;
        self.flushes += 1;
        self.last_flush = Instant::now();
        Ok(())
    }

    /// Writes the summary section and the footer: the file is complete and indexed.
    pub fn finish(mut self) -> Result<(), BridgeError> {
        self.writer.finish().map_err(|e| self.err(e))?;
        let path = self.path.clone();
        let mut out = self.writer.into_inner();
        std::io::Write::flush(&mut out).map_err(|e| mcap_err(&path, e))?;
        out.get_ref().sync_all().map_err(|e| mcap_err(&path, e))?;
        Ok(())
    }
}
