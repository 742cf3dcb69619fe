//! Reading a record from an MCAP file, front to back (no index needed), so a file whose end a
//! crash cut off still reads up to its last complete chunk. Every CRC the file carries is
//! checked and every damaged or skipped part is reported: by default as an error, or, when the
//! caller accepts gaps, as the record's [`damage`](Record::damage) list.

use std::path::Path;

use serde::de::DeserializeOwned;
use zerog_user_file::UserFileError;

use crate::channels::{
    Channel, Command, ControllerStatus, FORMAT, JointState, MESSAGE_ENCODING, Reference,
    SCHEMA_ENCODING, Values,
};
use crate::damage::{DamagedSpan, describe};
use crate::error::{RecordError, snippet};
use crate::mcap_scan::{ChannelDef, scan};
use crate::metadata::RunMetadata;
use crate::record::{CommandLog, JointStateLog, Record, ReferenceLog, StatusLog};

/// How a read treats a damaged file.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ReadOptions {
    /// Return a damaged record with its damage listed in [`Record::damage`] instead of
    /// refusing it with [`RecordError::Corrupt`]. A file cut short is read either way (its
    /// [`truncated`](Record::truncated) flag set).
    pub accept_gaps: bool,
}

/// Reads the record at `path`, refusing a damaged one ([`RecordError::Corrupt`] names every
/// damaged part).
pub fn read_record(path: impl AsRef<Path>) -> Result<Record, RecordError> {
    read_record_with(path, &ReadOptions::default())
}

/// Reads the record at `path` as `options` say.
pub fn read_record_with(
    path: impl AsRef<Path>,
    options: &ReadOptions,
) -> Result<Record, RecordError> {
    let path = path.as_ref();
    let bytes = read_regular_file(path)?;
    read_record_bytes_with(&bytes, &path.display().to_string(), options)
}

/// Reads a record from the bytes of an MCAP file, refusing a damaged one; `name` is used in
/// error messages.
pub fn read_record_bytes(bytes: &[u8], name: &str) -> Result<Record, RecordError> {
    read_record_bytes_with(bytes, name, &ReadOptions::default())
}

/// The user-file error as a record error naming `path`.
pub(crate) fn user_file_error(path: &Path, e: UserFileError) -> RecordError {
    match e {
        UserFileError::NotAFile { kind } => RecordError::NotAFile {
            path: path.display().to_string(),
            kind,
        },
        // No bound is set on a record's size (minutes of samples are hundreds of megabytes).
        UserFileError::TooLarge { found, max } => RecordError::Io {
            path: path.display().to_string(),
            message: format!("a file of {} bytes, more than {max}", found.unwrap_or(max)),
        },
        UserFileError::Io(e) => RecordError::io(path, &e),
    }
}

/// The bytes of the regular file at `path` (a FIFO, a device or a directory is refused before
/// it is read: a FIFO would block, `/dev/zero` never end).
fn read_regular_file(path: &Path) -> Result<Vec<u8>, RecordError> {
    zerog_user_file::read_regular_file(path, u64::MAX).map_err(|e| user_file_error(path, e))
}

/// Reads a record from the bytes of an MCAP file as `options` say; `name` is used in error
/// messages.
pub fn read_record_bytes_with(
    bytes: &[u8],
    name: &str,
    options: &ReadOptions,
) -> Result<Record, RecordError> {
    if !bytes.starts_with(mcap::MAGIC) {
        return Err(RecordError::NotMcap { path: name.into() });
    }
    let scan = scan(bytes);
    let corrupt = |message: String| RecordError::Corrupt {
        path: name.into(),
        message,
    };
    let mut messages = Messages::default();
    let mut present = [false; Channel::ALL.len()];
    for channel in scan.channels.values() {
        if let Some(kind) = Channel::from_topic(&channel.topic) {
            check_schema(kind, channel)?;
            present[kind as usize] = true;
        }
    }
    for m in &scan.messages {
        // Other tools' topics may share the file; zerog reads its own.
        let Some(kind) = scan
            .channels
            .get(&m.channel_id)
            .and_then(|c| Channel::from_topic(&c.topic))
        else {
            continue;
        };
        messages.push(kind, m.log_time, &m.data);
    }
    let damaged = !scan.gaps.is_empty();
    let record = messages.into_record(&present, scan.truncated);
    // Without the metadata nothing can be said in record time: a damaged file whose record
    // cannot be built names its damage, not only the missing piece.
    let mut record = match record {
        Ok(r) => r,
        Err(e) if damaged => {
            // No run start to put times in record time: the spans say where, not when.
            let spans: Vec<DamagedSpan> = scan
                .gaps
                .into_iter()
                .map(|g| DamagedSpan {
                    start_ns: None,
                    end_ns: None,
                    ..DamagedSpan::from_gap(g, &scan.messages, 0)
                })
                .collect();
            return Err(corrupt(format!("{e}, and it has {}", describe(&spans))));
        }
        Err(e) => return Err(e),
    };
    let start = record.metadata.start_time_ns;
    record.damage = scan
        .gaps
        .into_iter()
        .map(|g| DamagedSpan::from_gap(g, &scan.messages, start))
        .collect();
    if damaged && !options.accept_gaps {
        return Err(corrupt(describe(&record.damage)));
    }
    Ok(record)
}

fn check_schema(kind: Channel, channel: &ChannelDef) -> Result<(), RecordError> {
    let (name, encoding) = channel
        .schema
        .as_ref()
        .map(|(n, e)| (n.as_str(), e.as_str()))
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
                "{} ({} schema, {} messages)",
                snippet(name),
                snippet(encoding),
                snippet(&channel.message_encoding)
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
struct Messages<'a> {
    by_channel: [Vec<(u64, &'a [u8])>; Channel::ALL.len()],
}

impl<'a> Messages<'a> {
    fn push(&mut self, channel: Channel, log_time: u64, data: &'a [u8]) {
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
        // The writer writes one: another is a damaged record read as a metadata message.
        if metadata.len() > 1 {
            return Err(RecordError::BadMessage {
                topic: Channel::Metadata.topic().into(),
                index: 1,
                message: format!("{} metadata messages, expected one", metadata.len()),
            });
        }
        let metadata: RunMetadata = parse(Channel::Metadata, 0, first)?;
        if metadata.format != FORMAT {
            return Err(RecordError::UnsupportedFormat {
                found: snippet(&metadata.format),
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
        let some_if_logged = |m: &[(u64, &[u8])]| !m.is_empty();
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
    // serde_json's message may quote the offending value: only a short escaped snippet of it.
    serde_json::from_slice(data).map_err(|e| RecordError::BadMessage {
        topic: channel.topic().into(),
        index,
        message: format!(
            "does not match schema {}: {}",
            channel.schema_name(),
            snippet(&e.to_string())
        ),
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
    messages: &[(u64, &[u8])],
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
