//! # zerog-record
//!
//! Experiment records of zerog runs: one MCAP file per run, with a JSON channel (and its JSON
//! schema) for the measured joint state, the reference, the command and its parts, the
//! controller status and step timing, and the run's metadata, so Foxglove can open and plot
//! them. Times in nanoseconds. CSV in and out for tools that want a table.
//!
//! The servo step never writes: it pushes a [`StepSample`] into a preallocated
//! [`StepBuffer`], and a [`RecordWriter`] drains it on another thread or between steps.
//! A run that crashes leaves a file whose complete chunks [`read_record`] still reads.
#![warn(missing_docs)]

mod channels;
mod csv;
mod error;
mod metadata;
mod reader;
mod record;
mod step_buffer;
mod writer;

pub use channels::{
    Channel, Command, ControllerStatus, FORMAT, Fault, JointState, MESSAGE_ENCODING, Reference,
    SCHEMA_ENCODING, Values,
};
pub use csv::{read_csv, write_csv};
pub use error::RecordError;
pub use metadata::{RunMetadata, urdf_sha256};
pub use reader::{read_record, read_record_bytes};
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
