//! An experiment from a zerog run record (`crates/record`, MCAP or CSV): the measured joint
//! state channel becomes the identification's input, so a run on the bench or on the robot
//! is identified without an export step.

use std::path::Path;

use zerog_record::{Record, by_joint, read_csv, read_record};

use crate::error::IdentifyError;
use crate::record::ExperimentRecord;

impl ExperimentRecord {
    /// The measured joint state of `record`: time, q, and q̇ and τ where they were measured
    /// (a channel that is NaN throughout, as an unmeasured torque is, is left out; a channel
    /// with some NaN samples is an error naming the first one, as for any other input).
    pub fn from_run_record(record: &Record) -> Result<Self, IdentifyError> {
        let js = &record.joint_state;
        let dof = record.metadata.dof;
        let mut experiment = ExperimentRecord::new(js.time_seconds(), by_joint(&js.q, dof))?;
        let measured = |v: &[f64]| !v.is_empty() && v.iter().any(|x| !x.is_nan());
        if measured(&js.qd) {
            experiment = experiment.with_velocities(by_joint(&js.qd, dof))?;
        }
        if measured(&js.tau) {
            experiment = experiment.with_torques(by_joint(&js.tau, dof))?;
        }
        Ok(experiment)
    }

    /// Reads a run record file: MCAP, or CSV for a `.csv` path.
    pub fn from_run_file(path: impl AsRef<Path>) -> Result<Self, IdentifyError> {
        let path = path.as_ref();
        let is_csv = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
        let record = if is_csv {
            read_csv(path)
        } else {
            read_record(path)
        };
        let record = record.map_err(|e| IdentifyError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_run_record(&record)
    }
}
