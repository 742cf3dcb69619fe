//! # zerog-record
//!
//! Experiment records of zerog runs: one MCAP file per run, with a JSON channel (and its JSON
//! schema) for the measured joint state, the reference, the command and its parts, the
//! controller status and step timing, and the run's metadata, so Foxglove can open and plot
//! them. Times in nanoseconds. CSV in and out for tools that want a table.
//!
//! The servo step never writes: it pushes a [`StepSample`] into a preallocated
//! [`StepBuffer`], and a [`RecordWriter`] drains it on another thread or between steps.
//! A run that crashes leaves a file whose complete chunks [`read_record`] still reads; a
//! damaged file is refused, or with [`ReadOptions::accept_gaps`] read with every damaged part
//! listed in [`Record::damage`].
#![warn(missing_docs)]

mod channels;
mod csv;
mod csv_reader;
mod damage;
mod error;
mod mcap_scan;
mod metadata;
mod reader;
mod record;
mod step_buffer;
mod writer;

pub use crate::csv::{read_csv, write_csv};
pub use channels::{
    Channel, Command, ControllerStatus, FORMAT, Fault, JointState, MESSAGE_ENCODING, Reference,
    SCHEMA_ENCODING, Values,
};
pub use csv_reader::{MAX_CSV_BYTES, NumericCsv};
pub use damage::{DamagedSpan, describe as describe_damage};
pub use error::RecordError;
pub use mcap_scan::MAX_CHUNK_BYTES;
pub use metadata::{Drives, RunMetadata, urdf_sha256};
pub use reader::{
    ReadOptions, read_record, read_record_bytes, read_record_bytes_with, read_record_with,
};
pub use record::{CommandLog, JointStateLog, Record, ReferenceLog, StatusLog, by_joint};
pub use step_buffer::{SampleFault, StepBuffer, StepDrain, StepSample, step_buffer};
pub use writer::{RecordWriter, WriterOptions};

/// Writes a record held in memory to an MCAP file at `path`.
pub fn write_record(
    path: impl AsRef<std::path::Path>,
    record: &Record,
    options: &WriterOptions,
) -> Result<(), RecordError> {
    record.validate()?;
    let mut writer = RecordWriter::create(path, &record.metadata, options)?;
    writer.write_record(record)?;
    writer.finish()
}
