//! Reading a record from an MCAP file, front to back (no index needed), so a file whose end a
//! crash cut off still reads up to its last complete chunk. Chunk CRCs are checked: damage
//! inside the file is an error, not silently wrong numbers.

use std::path::Path;

use mcap::read::{Options, RawMessageStream};
use serde::de::DeserializeOwned;

use crate::channels::{
    Channel, Command, ControllerStatus, FORMAT, JointState, MESSAGE_ENCODING, Reference,
    SCHEMA_ENCODING, Values,
};
use crate::error::RecordError;
use crate::metadata::RunMetadata;
use crate::record::{CommandLog, JointStateLog, Record, ReferenceLog, StatusLog};

/// Reads the record at `path`.
pub fn read_record(path: impl AsRef<Path>) -> Result<Record, RecordError> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(|e| RecordError::io(path, &e))?;
    read_record_bytes(&bytes, &path.display().to_string())
}

/// Reads a record from the bytes of an MCAP file; `name` is used in error messages.
pub fn read_record_bytes(bytes: &[u8], name: &str) -> Result<Record, RecordError> {
    if !bytes.starts_with(mcap::MAGIC) {
        return Err(RecordError::NotMcap { path: name.into() });
    }
    // A complete MCAP file ends with the magic too; without it the file was cut short and the
    // error the stream reports at the cut is the expected end of what can be read.
    let complete = bytes.len() >= 2 * mcap::MAGIC.len() && bytes.ends_with(mcap::MAGIC);
    let corrupt = |e: mcap::McapError| RecordError::Corrupt {
        path: name.into(),
        message: e.to_string(),
    };
    let mut stream = RawMessageStream::new_with_options(bytes, Options::ValidateChunkCrcs.into())
        .map_err(corrupt)?;
    let mut messages = Messages::default();
    let mut truncated = false;
    let mut checked = [false; Channel::ALL.len()];
    loop {
        let message = match stream.next() {
            None => break,
            Some(Ok(m)) => m,
            Some(Err(_)) if !complete => {
                truncated = true;
                break;
            }
            Some(Err(e)) => return Err(corrupt(e)),
        };
        let Some(channel) = stream.get_channel(message.header.channel_id) else {
            return Err(RecordError::Corrupt {
                path: name.into(),
                message: format!(
                    "message on channel {} before its channel record",
                    message.header.channel_id
                ),
            });
        };
        // Other tools' topics may share the file; zerog reads its own.
        let Some(kind) = Channel::from_topic(&channel.topic) else {
            continue;
        };
        if !checked[kind as usize] {
            check_schema(kind, &channel)?;
            checked[kind as usize] = true;
        }
        messages.push(kind, message.header.log_time, message.data.into_owned());
    }
    // A channel record without messages still counts as the channel being there.
    let mut present = checked;
    for id in 0..=u16::MAX {
        if let Some(c) = stream.get_channel(id)
            && let Some(kind) = Channel::from_topic(&c.topic)
        {
            check_schema(kind, &c)?;
            present[kind as usize] = true;
        }
    }
    messages.into_record(&present, truncated)
}

fn check_schema(kind: Channel, channel: &mcap::Channel<'_>) -> Result<(), RecordError> {
    let (name, encoding) = channel
        .schema
        .as_ref()
        .map(|s| (s.name.as_str(), s.encoding.as_str()))
        .unwrap_or(("(none)", "(none)"));
    if name == kind.schema_name()
        && encoding == SCHEMA_ENCODING
        && channel.message_encoding == MESSAGE_ENCODING
    {
        Ok(())
    } else {
        Err(RecordError::UnknownSchema {
            topic: kind.topic().into(),
            found: format!(
                "{name:?} ({encoding} schema, {} messages)",
                channel.message_encoding
            ),
            expected: format!(
                "{:?} ({SCHEMA_ENCODING} schema, {MESSAGE_ENCODING} messages)",
                kind.schema_name()
            ),
        })
    }
}

/// The raw messages of each zerog channel, in file order: (log time, JSON).
#[derive(Default)]
struct Messages {
    by_channel: [Vec<(u64, Vec<u8>)>; Channel::ALL.len()],
}

impl Messages {
    fn push(&mut self, channel: Channel, log_time: u64, data: Vec<u8>) {
        self.by_channel[channel as usize].push((log_time, data));
    }

    fn into_record(
        self,
        present: &[bool; Channel::ALL.len()],
        truncated: bool,
    ) -> Result<Record, RecordError> {
        let [metadata, joint_state, reference, command, status] = self.by_channel;
        let missing = |c: Channel| RecordError::MissingChannel {
            topic: c.topic().into(),
        };
        let (_, first) = metadata.first().ok_or(missing(Channel::Metadata))?;
        let metadata: RunMetadata = parse(Channel::Metadata, 0, first)?;
        if metadata.format != FORMAT {
            return Err(RecordError::UnsupportedFormat {
                found: metadata.format,
                expected: FORMAT,
            });
        }
        if metadata.joint_names.len() != metadata.dof || metadata.dof == 0 {
            return Err(RecordError::BadMessage {
                topic: Channel::Metadata.topic().into(),
                index: 0,
                message: format!(
                    "dof {} with {} joint names",
                    metadata.dof,
                    metadata.joint_names.len()
                ),
            });
        }
        if !present[Channel::JointState as usize] {
            return Err(missing(Channel::JointState));
        }
        let dof = metadata.dof;
        let start_ns = metadata.start_time_ns;
        let mut record = Record::new(metadata);
        record.truncated = truncated;
        record.joint_state = decode(&joint_state, dof, start_ns)?;
        // An optional channel is there if anything was logged on it.
        let some_if_logged = |m: &[(u64, Vec<u8>)]| !m.is_empty();
        if some_if_logged(&reference) {
            record.reference = Some(decode(&reference, dof, start_ns)?);
        }
        if some_if_logged(&command) {
            record.command = Some(decode(&command, dof, start_ns)?);
        }
        if some_if_logged(&status) {
            record.status = Some(decode(&status, dof, start_ns)?);
        }
        Ok(record)
    }
}

fn parse<M: DeserializeOwned>(
    channel: Channel,
    index: usize,
    data: &[u8],
) -> Result<M, RecordError> {
    serde_json::from_slice(data).map_err(|e| RecordError::BadMessage {
        topic: channel.topic().into(),
        index,
        message: format!("does not match schema {}: {e}", channel.schema_name()),
    })
}

/// The log of one channel, built message by message.
trait ChannelLog: Default {
    const CHANNEL: Channel;
    type Message: DeserializeOwned;
    /// Appends a message taken at `t` [ns since t = 0]; `Err` names a signal whose length is
    /// not `dof`.
    fn append(&mut self, t: u64, message: Self::Message, dof: usize) -> Result<(), String>;
}

/// Checks that every named signal has `dof` values.
fn lengths(dof: usize, signals: &[(&str, usize)]) -> Result<(), String> {
    match signals.iter().find(|(_, n)| *n != dof) {
        Some((what, n)) => Err(format!(
            "{what} has {n} values, expected {dof} (one per joint)"
        )),
        None => Ok(()),
    }
}

fn decode<L: ChannelLog>(
    messages: &[(u64, Vec<u8>)],
    dof: usize,
    start_ns: u64,
) -> Result<L, RecordError> {
    let mut log = L::default();
    for (index, (log_time, data)) in messages.iter().enumerate() {
        let bad = |message: String| RecordError::BadMessage {
            topic: L::CHANNEL.topic().into(),
            index,
            message,
        };
        let t = log_time.checked_sub(start_ns).ok_or_else(|| {
            bad(format!(
                "log time {log_time} ns is before the run's start {start_ns} ns"
            ))
        })?;
        let message = parse(L::CHANNEL, index, data)?;
        log.append(t, message, dof).map_err(bad)?;
    }
    Ok(log)
}

impl ChannelLog for JointStateLog {
    const CHANNEL: Channel = Channel::JointState;
    type Message = JointState<Values>;
    fn append(&mut self, t: u64, m: Self::Message, dof: usize) -> Result<(), String> {
        lengths(
            dof,
            &[
                ("q", m.q.0.len()),
                ("qd", m.qd.0.len()),
                ("tau", m.tau.0.len()),
            ],
        )?;
        self.time_ns.push(t);
        self.q.extend(m.q.0);
        self.qd.extend(m.qd.0);
        self.tau.extend(m.tau.0);
        Ok(())
    }
}

impl ChannelLog for ReferenceLog {
    const CHANNEL: Channel = Channel::Reference;
    type Message = Reference<Values>;
    fn append(&mut self, t: u64, m: Self::Message, dof: usize) -> Result<(), String> {
        lengths(
            dof,
            &[
                ("q", m.q.0.len()),
                ("qd", m.qd.0.len()),
                ("qdd", m.qdd.0.len()),
            ],
        )?;
        self.time_ns.push(t);
        self.q.extend(m.q.0);
        self.qd.extend(m.qd.0);
        self.qdd.extend(m.qdd.0);
        Ok(())
    }
}

impl ChannelLog for CommandLog {
    const CHANNEL: Channel = Channel::Command;
    type Message = Command<Values, Vec<bool>>;
    fn append(&mut self, t: u64, m: Self::Message, dof: usize) -> Result<(), String> {
        lengths(
            dof,
            &[
                ("tau", m.tau.0.len()),
                ("feedforward", m.feedforward.0.len()),
                ("feedback", m.feedback.0.len()),
                ("switching", m.switching.0.len()),
                ("saturated", m.saturated.len()),
                ("rate_limited", m.rate_limited.len()),
            ],
        )?;
        self.time_ns.push(t);
        self.tau.extend(m.tau.0);
        self.feedforward.extend(m.feedforward.0);
        self.feedback.extend(m.feedback.0);
        self.switching.extend(m.switching.0);
        self.saturated.extend(m.saturated);
        self.rate_limited.extend(m.rate_limited);
        Ok(())
    }
}

impl ChannelLog for StatusLog {
    const CHANNEL: Channel = Channel::ControllerStatus;
    type Message = ControllerStatus<String>;
    fn append(&mut self, t: u64, m: Self::Message, dof: usize) -> Result<(), String> {
        if let Some(joint) = m.fault.as_ref().and_then(|f| f.joint)
            && joint as usize >= dof
        {
            return Err(format!(
                "fault joint {joint} is not one of the {dof} joints"
            ));
        }
        self.time_ns.push(t);
        self.status.push(m);
        Ok(())
    }
}
