//! Reading recordings back, complete or not: a linear scan of the data section record by
//! record, chunks decompressed, up to the first damaged or truncated record (what a recorder
//! killed mid-chunk leaves: the chunk it was filling has a placeholder length), then
//! [`summarize`] (`vtol recording info`) and [`repair`] (`vtol recording repair`: rewrite
//! what was recovered as a complete, indexed file).

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use mcap::read::{LinearReader, Options};
use mcap::records::{self, Record};
use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader as SansIoReader, LinearReaderOptions};
use serde::Serialize;
use vtol_dynamics::guard::parse_without_panics;

use crate::error::BridgeError;

/// One record of interest met by [`scan`].
pub enum Item<'a> {
    /// A schema.
    Schema {
        /// Id, name, encoding.
        header: records::SchemaHeader,
        /// Schema text.
        data: &'a [u8],
    },
    /// A channel.
    Channel(records::Channel),
    /// A message.
    Message {
        /// Channel, sequence, times.
        header: records::MessageHeader,
        /// Payload.
        data: &'a [u8],
    },
    /// A metadata record.
    Metadata(records::Metadata),
    /// An attachment.
    Attachment {
        /// Name, media type, times.
        header: records::AttachmentHeader,
        /// Content.
        data: &'a [u8],
    },
}

/// How a [`scan`] ended.
#[derive(Clone, Debug, Default, Serialize)]
pub struct ScanEnd {
    /// The data section ended with its DataEnd record (not truncated).
    pub data_end: bool,
    /// The error that stopped the scan early (truncation, damage), if any.
    pub stopped_by: Option<String>,
}

fn read_err(path: &Path, source: std::io::Error) -> BridgeError {
    BridgeError::Io { path: path.display().to_string(), source }
}

fn write_err(path: &Path, e: impl Into<crate::error::WriteError>) -> BridgeError {
    BridgeError::Write { path: path.display().to_string(), source: e.into() }
}

/// Scans `buf` (a whole MCAP file, perhaps truncated) from the start and calls `visit` for
/// every schema, channel, message, metadata and attachment record, in file order, until the
/// DataEnd record or the first record that cannot be read.
pub fn scan(buf: &[u8], visit: &mut dyn FnMut(Item<'_>) -> Result<(), BridgeError>) -> Result<ScanEnd, BridgeError> {
    let mut reader = LinearReader::new_with_options(buf, Options::IgnoreEndMagic.into()).map_err(BridgeError::NotMcap)?;
    let mut end = ScanEnd::default();
    loop {
        // mcap's record parser asserts on some damaged records (vtol_dynamics::guard).
        let record = match parse_without_panics(|| reader.next()) {
            Ok(Some(r)) => r,
            Ok(None) => break,
            Err(panic) => {
                end.stopped_by = Some(format!("a record the MCAP parser could not read ({panic})"));
                break;
            }
        };
        let record = match record {
            Ok(r) => r,
            Err(e) => {
                end.stopped_by = Some(e.to_string());
                break;
            }
        };
        match record {
            Record::Chunk { header, data } => {
                // Decode the whole chunk before handing any of it out: a chunk is written
                // out whole, so a damaged one is dropped whole.
                // Every record inside is bounded by the chunk's declared size (chunk_records),
                // so that size must be plausible: a damaged one could claim petabytes.
                if let Some(why) = implausible_chunk(&header, data.len()) {
                    end.stopped_by = Some(format!("chunk: {why}"));
                    break;
                }
                let inner = match chunk_records(&header, &data) {
                    Ok(records) => records,
                    Err(e) => {
                        end.stopped_by = Some(format!("chunk: {e}"));
                        break;
                    }
                };
                for r in inner {
                    visit_record(r, visit)?;
                }
            }
            Record::DataEnd(_) => {
                end.data_end = true;
                break;
            }
            other => visit_record(other, visit)?,
        }
    }
    Ok(end)
}

/// Largest uncompressed chunk [`scan`] decodes, bytes: far above what any writer makes (the
/// recorder closes chunks at 4 MiB), far below what a reader could not allocate.
pub const MAX_CHUNK_BYTES: u64 = 256 << 20;

/// Why a chunk's header cannot be right, if it cannot: an uncompressed size above
/// [`MAX_CHUNK_BYTES`], or unequal to the data's size when the chunk is not compressed.
fn implausible_chunk(header: &records::ChunkHeader, data_len: usize) -> Option<String> {
    let size = header.uncompressed_size;
    if size > MAX_CHUNK_BYTES {
        return Some(format!("declares {size} bytes uncompressed, above the {MAX_CHUNK_BYTES} a recording holds"));
    }
    if header.compression.is_empty() && size != data_len as u64 {
        return Some(format!("uncompressed, but declares {size} bytes for {data_len} bytes of data"));
    }
    None
}

/// The records of one chunk, decompressed, every one or none. Not with `mcap::read::
/// ChunkReader`: it reserves what a record inside the chunk declares, unbounded, so one
/// damaged length (found by the robustness campaign) aborted the process on allocation.
/// mcap's sans-io reader bounds every record by a limit, here the chunk's declared size; it
/// reads a stream, so the chunk is given as one: its record, then a DataEnd record.
fn chunk_records(header: &records::ChunkHeader, data: &[u8]) -> Result<Vec<Record<'static>>, mcap::McapError> {
    let mut body = Vec::with_capacity(data.len() + 48 + header.compression.len());
    for v in [header.message_start_time, header.message_end_time, header.uncompressed_size] {
        body.extend_from_slice(&v.to_le_bytes());
    }
    body.extend_from_slice(&header.uncompressed_crc.to_le_bytes());
    body.extend_from_slice(&(header.compression.len() as u32).to_le_bytes());
    body.extend_from_slice(header.compression.as_bytes());
    body.extend_from_slice(&(data.len() as u64).to_le_bytes());
    body.extend_from_slice(data);
    let mut stream = vec![records::op::CHUNK];
    stream.extend_from_slice(&(body.len() as u64).to_le_bytes());
    stream.extend_from_slice(&body);
    stream.push(records::op::DATA_END);
    stream.extend_from_slice(&4u64.to_le_bytes());
    stream.extend_from_slice(&0u32.to_le_bytes());
    let mut reader = SansIoReader::new_with_options(
        LinearReaderOptions::default()
            .with_skip_start_magic(true)
            .with_skip_end_magic(true)
            .with_validate_chunk_crcs(true)
            // The limit bounds the chunk's own header too (40 bytes and the compression's
            // name): a chunk holding less than that uncompressed is still a chunk. Both
            // bounds are small: the declared size is checked by `implausible_chunk`, the
            // stream is data in hand.
            .with_record_length_limit((header.uncompressed_size as usize).max(stream.len())),
    );
    let (mut rest, mut out) = (&stream[..], Vec::new());
    while let Some(event) = reader.next_event() {
        match event? {
            LinearReadEvent::ReadRequest(need) => {
                let n = need.min(rest.len());
                reader.insert(n).copy_from_slice(&rest[..n]);
                reader.notify_read(n);
                rest = &rest[n..];
            }
            LinearReadEvent::Record { opcode: records::op::DATA_END, .. } => return Ok(out),
            LinearReadEvent::Record { opcode, data } => {
                // A record shorter than its own fields (mcap's parser asserts on some): what
                // mcap calls a chunk ending in the middle of a record.
                let record = parse_without_panics(|| mcap::parse_record(opcode, data).map(Record::into_owned))
                    .map_err(|_| mcap::McapError::UnexpectedEoc)??;
                out.push(record);
            }
        }
    }
    Err(mcap::McapError::UnexpectedEof)
}

fn visit_record(r: Record<'_>, visit: &mut dyn FnMut(Item<'_>) -> Result<(), BridgeError>) -> Result<(), BridgeError> {
    match r {
        Record::Schema { header, data } => visit(Item::Schema { header, data: &data }),
        Record::Channel(c) => visit(Item::Channel(c)),
        Record::Message { header, data } => visit(Item::Message { header, data: &data }),
        Record::Metadata(m) => visit(Item::Metadata(m)),
        Record::Attachment { header, data, .. } => visit(Item::Attachment { header, data: &data }),
        _ => Ok(()),
    }
}

/// Reads a whole file.
pub fn read_file(path: &Path) -> Result<Vec<u8>, BridgeError> {
    std::fs::read(path).map_err(|e| read_err(path, e))
}

/// True if the file ends with a footer and its summary section can be read: a stock indexed
/// reader opens it.
pub fn is_complete(buf: &[u8]) -> bool {
    matches!(parse_without_panics(|| mcap::Summary::read(buf)), Ok(Ok(Some(s))) if !s.chunk_indexes.is_empty() || s.stats.as_ref().is_some_and(|st| st.message_count == 0))
}

/// One channel of a recording.
#[derive(Clone, Debug, Default, Serialize)]
pub struct ChannelSummary {
    /// Channel id.
    pub id: u16,
    /// Topic.
    pub topic: String,
    /// Schema name.
    pub schema: String,
    /// Message encoding.
    pub encoding: String,
    /// Messages.
    pub messages: u64,
    /// First and last log time, ns.
    pub log_time_ns: Option<(u64, u64)>,
    /// First and last publish time, ns.
    pub publish_time_ns: Option<(u64, u64)>,
}

/// What `vtol recording info` shows.
#[derive(Clone, Debug, Default, Serialize)]
pub struct RecordingSummary {
    /// The file has its summary section and footer (an indexed reader opens it).
    pub complete: bool,
    /// How the linear scan ended.
    pub scan: ScanEnd,
    /// Channels, by id.
    pub channels: Vec<ChannelSummary>,
    /// Messages, all channels.
    pub messages: u64,
    /// Wall-clock span (last − first log time), s.
    pub wall_duration_s: f64,
    /// Simulated span (last − first publish time of the bus channels), s.
    pub sim_duration_s: f64,
    /// Metadata records, by name (a name met twice keeps the last).
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// Attachments: (name, media type, bytes).
    pub attachments: Vec<(String, String, usize)>,
    /// File size, bytes.
    pub file_bytes: u64,
}

fn span(r: &mut Option<(u64, u64)>, t: u64) {
    *r = Some(match *r {
        None => (t, t),
        Some((a, b)) => (a.min(t), b.max(t)),
    });
}

/// Summarises a recording (complete or truncated).
pub fn summarize(buf: &[u8]) -> Result<RecordingSummary, BridgeError> {
    let mut s = RecordingSummary { complete: is_complete(buf), file_bytes: buf.len() as u64, ..Default::default() };
    let mut schemas: BTreeMap<u16, String> = BTreeMap::new();
    let mut channels: BTreeMap<u16, ChannelSummary> = BTreeMap::new();
    s.scan = scan(buf, &mut |item| {
        match item {
            Item::Schema { header, .. } => {
                schemas.insert(header.id, header.name);
            }
            Item::Channel(c) => {
                channels.entry(c.id).or_insert_with(|| ChannelSummary {
                    id: c.id,
                    topic: c.topic.clone(),
                    schema: schemas.get(&c.schema_id).cloned().unwrap_or_default(),
                    encoding: c.message_encoding.clone(),
                    ..Default::default()
                });
            }
            Item::Message { header, .. } => {
                if let Some(c) = channels.get_mut(&header.channel_id) {
                    c.messages += 1;
                    span(&mut c.log_time_ns, header.log_time);
                    span(&mut c.publish_time_ns, header.publish_time);
                }
            }
            Item::Metadata(m) => {
                s.metadata.insert(m.name, m.metadata);
            }
            Item::Attachment { header, data } => s.attachments.push((header.name, header.media_type, data.len())),
        }
        Ok(())
    })?;
    let mut log = None;
    let mut publish = None;
    for c in channels.values() {
        if let Some((a, b)) = c.log_time_ns {
            span(&mut log, a);
            span(&mut log, b);
        }
        if let (Some((a, b)), "cdr") = (c.publish_time_ns, c.encoding.as_str()) {
            span(&mut publish, a);
            span(&mut publish, b);
        }
    }
    let secs = |r: Option<(u64, u64)>| r.map(|(a, b)| (b - a) as f64 * 1e-9).unwrap_or(0.0);
    s.wall_duration_s = secs(log);
    s.sim_duration_s = secs(publish);
    s.messages = channels.values().map(|c| c.messages).sum();
    s.channels = channels.into_values().collect();
    Ok(s)
}

/// What [`repair`] did.
#[derive(Clone, Debug, Default, Serialize)]
pub struct RepairReport {
    /// Messages recovered and written.
    pub messages: u64,
    /// Channels written.
    pub channels: usize,
    /// Metadata records written (plus the `repair` record).
    pub metadata: usize,
    /// Attachments written.
    pub attachments: usize,
    /// How the scan of the input ended.
    pub scan: ScanEnd,
}

impl std::fmt::Display for RepairReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "recovered {} messages on {} channels, {} metadata records, {} attachments",
            self.messages, self.channels, self.metadata, self.attachments
        )?;
        match (&self.scan.stopped_by, self.scan.data_end) {
            (Some(why), _) => write!(f, "; the input is truncated or damaged after that ({why})"),
            (None, false) => write!(f, "; the input ends there, without its data-end record (truncated)"),
            (None, true) => write!(f, "; the input was read to its data-end record"),
        }
    }
}

/// [`repair`] of the file `input` into `output` (default: `input` with `.repaired.mcap` in
/// place of `.mcap`), which must not be the input.
pub fn repair_file(input: &Path, output: Option<&Path>) -> Result<(std::path::PathBuf, RepairReport), BridgeError> {
    let out = output.map(Path::to_path_buf).unwrap_or_else(|| {
        let stem = input.file_stem().map_or_else(|| "recording".into(), |s| s.to_string_lossy().into_owned());
        input.with_file_name(format!("{stem}.repaired.mcap"))
    });
    if out == input || (out.exists() && std::fs::canonicalize(&out).ok() == std::fs::canonicalize(input).ok()) {
        let why = "is the input: give another output file".to_string();
        return Err(BridgeError::File { path: out.display().to_string(), line: 0, why });
    }
    let report = repair(&read_file(input)?, &out)?;
    Ok((out, report))
}

/// Rewrites what [`scan`] recovers from `input` as a complete, indexed MCAP file at `output`
/// (same schema and channel ids, same message times and order, metadata and attachments), with
/// a metadata record `repair` saying what was recovered.
pub fn repair(input: &[u8], output: &Path) -> Result<RepairReport, BridgeError> {
    let err = |e: mcap::McapError| write_err(output, e);
    let profile = header_profile(input).unwrap_or_default();
    let file = File::create(output).map_err(|e| write_err(output, e))?;
    let mut w = mcap::WriteOptions::new()
        .profile(profile)
        .library(concat!("vtol-bridges ", env!("CARGO_PKG_VERSION"), " (repair)"))
        .compression(Some(mcap::Compression::Zstd))
        .compression_threads(0)
        .create(BufWriter::new(file))
        .map_err(err)?;
    let mut report = RepairReport::default();
    report.scan = scan(input, &mut |item| {
        match item {
            Item::Schema { header, data } => {
                w.add_schema_with_id(header.id, &header.name, &header.encoding, data).map_err(err)?;
            }
            Item::Channel(c) => {
                w.add_channel_with_id(c.id, c.schema_id, &c.topic, &c.message_encoding, &c.metadata).map_err(err)?;
                report.channels += 1;
            }
            Item::Message { header, data } => {
                w.write_to_known_channel(&header, data).map_err(err)?;
                report.messages += 1;
            }
            Item::Metadata(m) => {
                w.write_metadata(&m).map_err(err)?;
                report.metadata += 1;
            }
            Item::Attachment { header, data } => {
                let a = mcap::Attachment {
                    log_time: header.log_time,
                    create_time: header.create_time,
                    name: header.name,
                    media_type: header.media_type,
                    data: std::borrow::Cow::Borrowed(data),
                };
                w.attach(&a).map_err(err)?;
                report.attachments += 1;
            }
        }
        Ok(())
    })?;
    let mut note = BTreeMap::from([
        ("recovered_messages".to_string(), report.messages.to_string()),
        ("input_complete".to_string(), report.scan.data_end.to_string()),
    ]);
    if let Some(why) = &report.scan.stopped_by {
        note.insert("stopped_by".into(), why.clone());
    }
    w.write_metadata(&records::Metadata { name: "repair".into(), metadata: note }).map_err(err)?;
    w.finish().map_err(err)?;
    let mut out = w.into_inner();
    std::io::Write::flush(&mut out).map_err(|e| write_err(output, e))?;
    Ok(report)
}

fn header_profile(buf: &[u8]) -> Option<String> {
    let mut reader = LinearReader::new_with_options(buf, Options::IgnoreEndMagic.into()).ok()?;
    match parse_without_panics(|| reader.next()).ok()?? {
        Ok(Record::Header(h)) => Some(h.profile),
        _ => None,
    }
}
