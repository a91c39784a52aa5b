//! A recording loaded for replay ([`super::replay`]) and re-simulation (`vtol_node::resim`,
//! through the `vtol` command): the bus channels (topic, message kind from the channel
//! metadata `vtol.kind`), every message of them in file order (= log time order: the
//! recorder makes log times strictly increasing), and the metadata records. Read with the
//! recorder's linear scan ([`super::file::scan`]), so a truncated file (a killed recorder)
//! is usable up to its last complete chunk.
//!
//! It lives beside the writer because it reads what the writer writes (channel metadata,
//! metadata names), and here, in `vtol-bridges`, because both of its callers can reach it:
//! the replay (a bus tool, in this crate) and the `vtol` command, which hands the decoded
//! messages to `vtol-node`'s re-simulation (DESIGN.md's dependency rule: the runtime does
//! not depend on the bridges, so it takes decoded messages, not files).

use std::collections::BTreeMap;
use std::path::Path;

use vtol_messages::{topics, MessageKind};

use super::file::{self, Item};
use super::writer::KIND_KEY;
use crate::error::BridgeError;

/// One bus channel of the file.
#[derive(Clone, Debug)]
pub struct Channel {
    /// Full topic, `vtol/<session>/<suffix>`.
    pub topic: String,
    /// The part after `vtol/<session>/`.
    pub suffix: String,
    /// Message kind.
    pub kind: MessageKind,
}

/// One message of a bus channel.
#[derive(Clone, Debug)]
pub struct Recorded {
    /// Channel id (key of [`Recording::channels`]).
    pub channel: u16,
    /// MCAP log time (receive wall-clock time, ns since the Unix epoch).
    pub log_time: u64,
    /// MCAP publish time (simulation time of the message's step, ns).
    pub publish_time: u64,
    /// CDR payload.
    pub data: Vec<u8>,
}

/// A loaded recording.
#[derive(Clone, Debug, Default)]
pub struct Recording {
    /// Bus channels (cdr, with a known kind), by id. Other channels (Foxglove JSON) are left out.
    pub channels: BTreeMap<u16, Channel>,
    /// Messages of those channels, in file order.
    pub messages: Vec<Recorded>,
    /// Metadata records by name.
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// Why the scan stopped before the end of the data, if it did (a truncated file).
    pub truncated: Option<String>,
}

/// The message kind of a ros name (`AircraftState`).
pub fn kind_of(name: &str) -> Option<MessageKind> {
    MessageKind::ALL.iter().copied().find(|k| k.ros_name() == name)
}

fn suffix_of(topic: &str) -> String {
    // vtol/<session>/<suffix>
    let rest = topic.strip_prefix(topics::ROOT).and_then(|r| r.strip_prefix('/')).unwrap_or(topic);
    match rest.split_once('/') {
        Some((_, suffix)) => suffix.to_string(),
        None => rest.to_string(),
    }
}

impl Recording {
    /// Reads `path`.
    pub fn load(path: &Path) -> Result<Recording, BridgeError> {
        let buf = file::read_file(path)?;
        let mut r = Recording::default();
        let end = file::scan(&buf, &mut |item| {
            match item {
                Item::Channel(c) => {
                    let kind = c.metadata.get(KIND_KEY).and_then(|k| kind_of(k));
                    if let (Some(kind), "cdr") = (kind, c.message_encoding.as_str()) {
                        r.channels.insert(c.id, Channel { suffix: suffix_of(&c.topic), topic: c.topic.clone(), kind });
                    }
                }
                Item::Message { header, data } => {
                    if r.channels.contains_key(&header.channel_id) {
                        r.messages.push(Recorded {
                            channel: header.channel_id,
                            log_time: header.log_time,
                            publish_time: header.publish_time,
                            data: data.to_vec(),
                        });
                    }
                }
                Item::Metadata(m) => {
                    r.metadata.insert(m.name, m.metadata);
                }
                Item::Schema { .. } | Item::Attachment { .. } => {}
            }
            Ok(())
        })
        .map_err(|e| BridgeError::Recording { path: path.display().to_string(), source: Box::new(e) })?;
        r.truncated = end.stopped_by;
        Ok(r)
    }

    /// The channel of a message.
    pub fn channel(&self, m: &Recorded) -> &Channel {
        // Messages are only kept for known channels.
        &self.channels[&m.channel]
    }

    /// A value of the `session` metadata record.
    pub fn session_meta(&self, key: &str) -> Option<&str> {
        self.metadata.get(super::SESSION_METADATA).and_then(|m| m.get(key)).map(String::as_str)
    }

    /// The session to republish under: `name` when given, else the recorded session's.
    pub fn session_name_or(&self, name: Option<&str>) -> Option<String> {
        name.or_else(|| self.session_meta("session_name")).map(String::from)
    }

    /// What a re-simulation of this file by `version` must say: another version recorded
    /// it, or the file is truncated.
    pub fn resim_notes(&self, version: &str) -> Vec<String> {
        let mut notes = Vec::new();
        if let Some(v) = self.session_meta("version").filter(|v| *v != version) {
            notes.push(format!("recorded by version {v}, re-simulated by {version}"));
        }
        if let Some(why) = &self.truncated {
            notes.push(format!("the file is truncated ({why}): compared up to its last complete chunk"));
        }
        notes
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suffixes_and_kinds() {
        assert_eq!(suffix_of("vtol/default/aircraft/state"), "aircraft/state");
        assert_eq!(suffix_of("vtol/s/health"), "health");
        assert_eq!(kind_of("EffectorCommand"), Some(MessageKind::EffectorCommand));
        assert_eq!(kind_of("Nope"), None);
    }
}
