//! What the recorder got, per (channel, publisher id, publisher epoch): messages written,
//! first and last sequence numbers, sequence gaps (messages the recorder never saw),
//! re-announced duplicates skipped, and out-of-order arrivals. Stored in the file as the
//! metadata record `counts` and printed at the end.

use std::collections::BTreeMap;
use std::fmt;

use vtol_messages::MessageHeader;

/// Counts of one publisher epoch on one channel.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StreamCounts {
    /// Messages written to the file.
    pub messages: u64,
    /// Sequence number of the first one.
    pub first_sequence: u64,
    /// Highest sequence number seen.
    pub last_sequence: u64,
    /// Sequence numbers skipped between the first and the last (never received).
    pub gaps: u64,
    /// Exact re-sends of the last message (same sequence; the node re-announces its state
    /// while it waits in lockstep): not written again.
    pub duplicates: u64,
    /// Messages with a sequence number below the highest seen (written, in arrival order).
    pub out_of_order: u64,
}

/// What to do with a received message.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// Write it.
    Write,
    /// A re-send of the message just written: skip.
    Duplicate,
}

/// Key of a stream: (channel topic, publisher id, publisher epoch).
pub type StreamKey = (String, u64, u64);

/// Counts of every stream seen.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Counts {
    /// Per stream.
    pub streams: BTreeMap<StreamKey, StreamCounts>,
    /// Messages that arrived but could not be decoded, per channel.
    pub undecodable: BTreeMap<String, u64>,
    /// Messages the transport reported dropped from a full receive queue, per channel.
    pub transport_dropped: BTreeMap<String, u64>,
}

impl Counts {
    /// Accounts for a message of `topic` with `header`; says whether to write it.
    pub fn observe(&mut self, topic: &str, header: &MessageHeader) -> Verdict {
        let key = (topic.to_string(), header.publisher_id, header.publisher_epoch);
        let seq = header.sequence;
        match self.streams.get_mut(&key) {
            None => {
                self.streams.insert(key, StreamCounts { messages: 1, first_sequence: seq, last_sequence: seq, ..Default::default() });
                Verdict::Write
            }
            Some(c) => {
                if seq == c.last_sequence {
                    c.duplicates += 1;
                    return Verdict::Duplicate;
                }
                c.messages += 1;
                if seq > c.last_sequence {
                    c.gaps += seq - c.last_sequence - 1;
                    c.last_sequence = seq;
                } else {
                    c.out_of_order += 1;
                    // A late message fills a gap counted before.
                    c.gaps = c.gaps.saturating_sub(1);
                }
                Verdict::Write
            }
        }
    }

    /// Messages written, all streams.
    pub fn messages(&self) -> u64 {
        self.streams.values().map(|c| c.messages).sum()
    }

    /// Gaps, all streams.
    pub fn gaps(&self) -> u64 {
        self.streams.values().map(|c| c.gaps).sum()
    }

    /// Messages written per channel.
    pub fn per_channel(&self) -> BTreeMap<String, u64> {
        let mut out = BTreeMap::new();
        for ((topic, _, _), c) in &self.streams {
            *out.entry(topic.clone()).or_insert(0) += c.messages;
        }
        out
    }

    /// The metadata record `counts`: one entry per stream,
    /// `"<topic> <publisher id hex> <epoch>"` = `"messages=.. first=.. last=.. gaps=..
    /// duplicates=.. out_of_order=.."`, plus `undecodable <topic>` and `dropped <topic>`,
    /// and the totals `total_messages`, `total_gaps`.
    pub fn to_metadata(&self) -> BTreeMap<String, String> {
        let mut m = BTreeMap::new();
        for ((topic, publisher, epoch), c) in &self.streams {
            m.insert(
                format!("{topic} {publisher:016x} {epoch}"),
                format!(
                    "messages={} first={} last={} gaps={} duplicates={} out_of_order={}",
                    c.messages, c.first_sequence, c.last_sequence, c.gaps, c.duplicates, c.out_of_order
                ),
            );
        }
        for (topic, n) in &self.undecodable {
            m.insert(format!("undecodable {topic}"), n.to_string());
        }
        for (topic, n) in &self.transport_dropped {
            m.insert(format!("dropped {topic}"), n.to_string());
        }
        m.insert("total_messages".into(), self.messages().to_string());
        m.insert("total_gaps".into(), self.gaps().to_string());
        m
    }
}

impl fmt::Display for Counts {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "{:<40} {:>16} {:>20} {:>9} {:>6} {:>6} {:>5}", "channel", "publisher", "epoch", "messages", "seq0", "gaps", "dup")?;
        for ((topic, publisher, epoch), c) in &self.streams {
            writeln!(
                f,
                "{topic:<40} {publisher:016x} {epoch:>20} {:>9} {:>6} {:>6} {:>5}",
                c.messages, c.first_sequence, c.gaps, c.duplicates
            )?;
        }
        for (topic, n) in &self.undecodable {
            writeln!(f, "{topic}: {n} undecodable")?;
        }
        for (topic, n) in &self.transport_dropped {
            writeln!(f, "{topic}: {n} dropped by the transport")?;
        }
        write!(f, "total: {} messages, {} gaps", self.messages(), self.gaps())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn h(publisher: u64, epoch: u64, seq: u64) -> MessageHeader {
        MessageHeader { publisher_id: publisher, publisher_epoch: epoch, sequence: seq, ..Default::default() }
    }

    #[test]
    fn gaps_duplicates_epochs_and_late_arrivals() {
        let mut c = Counts::default();
        for s in [0, 1, 1, 2, 5, 3, 6] {
            c.observe("a", &h(1, 10, s));
        }
        c.observe("a", &h(1, 11, 0)); // restart: new epoch, new stream
        c.observe("b", &h(1, 10, 7)); // another channel, started late
        let a = c.streams[&("a".to_string(), 1, 10)];
        assert_eq!(a.messages, 6);
        assert_eq!(a.duplicates, 1);
        assert_eq!(a.gaps, 1, "4 missing (3 arrived late)");
        assert_eq!(a.out_of_order, 1);
        assert_eq!(a.last_sequence, 6);
        assert_eq!(c.streams[&("b".to_string(), 1, 10)].first_sequence, 7);
        assert_eq!(c.messages(), 8);
        assert_eq!(c.per_channel()["a"], 7);
        assert_eq!(c.to_metadata()["total_gaps"], "1");
    }
}
