//! Writing a record to an MCAP file, one message per channel and step, each JSON with a
//! `jsonschema` schema. Not for the servo step itself: the step pushes into a
//! [`StepBuffer`](crate::StepBuffer) and this writer drains it elsewhere.
//!
//! Crash safety: every `flush_interval` of record time the current chunk is closed and written
//! to the file, so a process that dies loses at most that much; the reader recovers the rest.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::channels::{
    Channel, Command, ControllerStatus, JointState, MESSAGE_ENCODING, Reference, SCHEMA_ENCODING,
};
use crate::error::RecordError;
use crate::mcap_scan::MAX_CHUNK_BYTES;
use crate::metadata::RunMetadata;
use crate::reader::user_file_error;
use crate::record::Record;

/// How the writer lays out the file.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WriterOptions {
    /// Record time between chunk flushes [ns]: what a crash can lose at most. Default 1 s.
    pub flush_interval_ns: u64,
    /// Compress chunks with zstd (default `true`; JSON shrinks about tenfold).
    pub compress: bool,
    /// Target uncompressed chunk size [bytes] (default 1 MiB).
    pub chunk_size: u64,
}

impl Default for WriterOptions {
    fn default() -> Self {
        Self {
            flush_interval_ns: 1_000_000_000,
            compress: true,
            chunk_size: 1 << 20,
        }
    }
}

/// An MCAP record being written. Call [`finish`](Self::finish) at the end; dropping it also
/// completes the file, without reporting errors.
pub struct RecordWriter {
    mcap: mcap::Writer<BufWriter<File>>,
    path: PathBuf,
    dof: usize,
    start_time_ns: u64,
    channel_ids: [u16; Channel::ALL.len()],
    sequences: [u32; Channel::ALL.len()],
    json: Vec<u8>,
    flush_interval_ns: u64,
    last_flush_ns: u64,
}

impl RecordWriter {
    /// Creates (or replaces) the file at `path` and writes the metadata.
    pub fn create(
        path: impl AsRef<Path>,
        metadata: &RunMetadata,
        options: &WriterOptions,
    ) -> Result<Self, RecordError> {
        let path = path.as_ref().to_path_buf();
        let dof = metadata.dof;
        if dof == 0 || metadata.joint_names.len() != dof {
            return Err(RecordError::InvalidArgument {
                what: "metadata".into(),
                expected: format!(
                    "dof >= 1 and one joint name per joint (dof {dof}, {} names)",
                    metadata.joint_names.len()
                ),
            });
        }
        if options.flush_interval_ns == 0 || options.chunk_size == 0 {
            return Err(RecordError::InvalidArgument {
                what: "writer options".into(),
                expected: "a positive flush interval and chunk size".into(),
            });
        }
        // A chunk closes after the message that passes the target: half the reader's limit
        // leaves room for it, so the writer never writes a chunk the reader refuses.
        if options.chunk_size > MAX_CHUNK_BYTES / 2 {
            return Err(RecordError::InvalidArgument {
                what: "writer options chunk_size".into(),
                expected: format!(
                    "at most {} bytes (the reader refuses chunks above {} MiB), got {}",
                    MAX_CHUNK_BYTES / 2,
                    MAX_CHUNK_BYTES >> 20,
                    options.chunk_size
                ),
            });
        }
        // A FIFO opened for writing would wait for a reader forever; a device is no record.
        zerog_user_file::refuse_non_regular(&path).map_err(|e| user_file_error(&path, e))?;
        let file = File::create(&path).map_err(|e| RecordError::io(&path, &e))?;
        let write_options = mcap::WriteOptions::new()
            .compression(options.compress.then_some(mcap::Compression::Zstd))
            // Compress on the writer's own thread: zstd's worker pool would compete with the
            // servo loop for cores.
            .compression_threads(0)
            .chunk_size(Some(options.chunk_size))
            .library(concat!("zerog-record/", env!("CARGO_PKG_VERSION")))
            .profile("");
        let mcap_error = |e: mcap::McapError| RecordError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        };
        let mut mcap =
            mcap::Writer::with_options(BufWriter::new(file), write_options).map_err(mcap_error)?;
        let mut channel_ids = [0u16; Channel::ALL.len()];
        for (id, channel) in channel_ids.iter_mut().zip(Channel::ALL) {
            let schema = serde_json::to_vec(&channel.schema(dof)).expect("a JSON value");
            let schema_id = mcap
                .add_schema(channel.schema_name(), SCHEMA_ENCODING, &schema)
                .map_err(mcap_error)?;
            *id = mcap
                .add_channel(
                    schema_id,
                    channel.topic(),
                    MESSAGE_ENCODING,
                    &BTreeMap::new(),
                )
                .map_err(mcap_error)?;
        }
        let mut writer = Self {
            mcap,
            path,
            dof,
            start_time_ns: metadata.start_time_ns,
            channel_ids,
            sequences: [0; Channel::ALL.len()],
            json: Vec::with_capacity(4096),
            flush_interval_ns: options.flush_interval_ns,
            last_flush_ns: 0,
        };
        writer.write_message(Channel::Metadata, 0, metadata)?;
        writer
            .mcap
            .write_metadata(&mcap::records::Metadata {
                name: "zerog".into(),
                metadata: metadata.as_string_map(),
            })
            .map_err(|e| writer.mcap_error(e))?;
        // The metadata and channel definitions reach the disk before any step.
        writer.flush()?;
        Ok(writer)
    }

    /// The number of joints every signal must have.
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// Writes the measured joint state at `t_ns` [ns since `t = 0`].
    pub fn write_joint_state(
        &mut self,
        t_ns: u64,
        state: &JointState<&[f64]>,
    ) -> Result<(), RecordError> {
        self.check("joint_state q", state.q.len())?;
        self.check("joint_state qd", state.qd.len())?;
        self.check("joint_state tau", state.tau.len())?;
        self.write_message(Channel::JointState, t_ns, state)
    }

    /// Writes the reference at `t_ns`.
    pub fn write_reference(
        &mut self,
        t_ns: u64,
        reference: &Reference<&[f64]>,
    ) -> Result<(), RecordError> {
        self.check("reference q", reference.q.len())?;
        self.check("reference qd", reference.qd.len())?;
        self.check("reference qdd", reference.qdd.len())?;
        self.write_message(Channel::Reference, t_ns, reference)
    }

    /// Writes the command at `t_ns`.
    pub fn write_command(
        &mut self,
        t_ns: u64,
        command: &Command<&[f64], &[bool]>,
    ) -> Result<(), RecordError> {
        self.check("command tau", command.tau.len())?;
        self.check("command feedforward", command.feedforward.len())?;
        self.check("command feedback", command.feedback.len())?;
        self.check("command switching", command.switching.len())?;
        self.check("command saturated", command.saturated.len())?;
        self.check("command rate_limited", command.rate_limited.len())?;
        self.write_message(Channel::Command, t_ns, command)
    }

    /// Writes the controller status at `t_ns`.
    pub fn write_status(
        &mut self,
        t_ns: u64,
        status: &ControllerStatus<&str>,
    ) -> Result<(), RecordError> {
        self.write_message(Channel::ControllerStatus, t_ns, status)
    }

    /// Writes every channel of a record held in memory.
    pub fn write_record(&mut self, record: &Record) -> Result<(), RecordError> {
        record.validate()?;
        let n = self.dof;
        fn rows<T>(v: &[T], k: usize, n: usize) -> &[T] {
            &v[k * n..(k + 1) * n]
        }
        let js = &record.joint_state;
        for (k, &t) in js.time_ns.iter().enumerate() {
            self.write_joint_state(
                t,
                &JointState {
                    q: rows(&js.q, k, n),
                    qd: rows(&js.qd, k, n),
                    tau: rows(&js.tau, k, n),
                },
            )?;
        }
        if let Some(r) = &record.reference {
            for (k, &t) in r.time_ns.iter().enumerate() {
                self.write_reference(
                    t,
                    &Reference {
                        q: rows(&r.q, k, n),
                        qd: rows(&r.qd, k, n),
                        qdd: rows(&r.qdd, k, n),
                    },
                )?;
            }
        }
        if let Some(c) = &record.command {
            for (k, &t) in c.time_ns.iter().enumerate() {
                self.write_command(
                    t,
                    &Command {
                        tau: rows(&c.tau, k, n),
                        feedforward: rows(&c.feedforward, k, n),
                        feedback: rows(&c.feedback, k, n),
                        switching: rows(&c.switching, k, n),
                        saturated: rows(&c.saturated, k, n),
                        rate_limited: rows(&c.rate_limited, k, n),
                    },
                )?;
            }
        }
        if let Some(s) = &record.status {
            for (&t, status) in s.time_ns.iter().zip(&s.status) {
                self.write_status(t, &status.as_borrowed())?;
            }
        }
        Ok(())
    }

    /// Closes the current chunk and pushes everything written so far to the file.
    pub fn flush(&mut self) -> Result<(), RecordError> {
        self.mcap.flush().map_err(|e| self.mcap_error(e))
    }

    /// Writes the summary and the end of the file.
    pub fn finish(mut self) -> Result<(), RecordError> {
        self.mcap.finish().map_err(|e| self.mcap_error(e))?;
        Ok(())
    }

    fn check(&self, what: &str, found: usize) -> Result<(), RecordError> {
        if found == self.dof {
            Ok(())
        } else {
            Err(RecordError::WrongLength {
                what: what.into(),
                expected: self.dof,
                found,
            })
        }
    }

    fn mcap_error(&self, e: mcap::McapError) -> RecordError {
        RecordError::Io {
            path: self.path.display().to_string(),
            message: e.to_string(),
        }
    }

    fn write_message<M: Serialize>(
        &mut self,
        channel: Channel,
        t_ns: u64,
        message: &M,
    ) -> Result<(), RecordError> {
        let index = channel as usize;
        self.json.clear();
        serde_json::to_writer(&mut self.json, message).expect("record messages serialise");
        let log_time =
            self.start_time_ns
                .checked_add(t_ns)
                .ok_or_else(|| RecordError::InvalidArgument {
                    what: format!("{} time", channel.topic()),
                    expected: "start time + t below 2^64 ns".into(),
                })?;
        let header = mcap::records::MessageHeader {
            channel_id: self.channel_ids[index],
            sequence: self.sequences[index],
            log_time,
            publish_time: log_time,
        };
        self.sequences[index] = self.sequences[index].wrapping_add(1);
        // Flush before the first message of a later time, so that a chunk holds whole steps
        // (all channels of a step share its time) and a cut file loses no half step.
        if t_ns >= self.last_flush_ns.saturating_add(self.flush_interval_ns) {
            self.flush()?;
            self.last_flush_ns = t_ns;
        }
        self.mcap
            .write_to_known_channel(&header, &self.json)
            .map_err(|e| self.mcap_error(e))
    }
}
