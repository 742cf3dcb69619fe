//! An experiment from a zerog run record (`crates/record`, MCAP or CSV): the measured joint
//! state channel becomes the identification's input, so a run on the bench or on the robot
//! is identified without an export step.

use std::path::Path;

use zerog_record::{Record, by_joint, read_csv, read_record};

use crate::error::IdentifyError;
use crate::record::ExperimentRecord;
use crate::transmission::{PositionSide, Transmission};

impl ExperimentRecord {
    /// The measured joint state of `record`: time, q, and q̇ and τ where they were measured
    /// (a channel that is NaN throughout, as an unmeasured torque is, is left out; a channel
    /// with some NaN samples is an error naming the first one, as for any other input), made
    /// joint-side by the drives of its metadata, if it has them.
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
        match &record.metadata.drives {
            Some(drives) => Transmission::from_record_drives(drives)?.to_joint_side(experiment),
            None => Ok(experiment),
        }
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

impl Transmission {
    /// The drives a record's metadata carries.
    pub fn from_record_drives(drives: &zerog_record::Drives) -> Result<Self, IdentifyError> {
        let side = match drives.positions.as_str() {
            "motor" => PositionSide::Motor,
            "joint" => PositionSide::Joint,
            other => {
                return Err(IdentifyError::InvalidArgument {
                    what: "record metadata drives.positions".into(),
                    value: format!("{other:?}"),
                    expected: "\"motor\" or \"joint\"".into(),
                });
            }
        };
        let mut t = Transmission::from_matrix(&drives.matrix)?.with_positions_on(side);
        if let Some(k) = &drives.torque_constants {
            t = t.with_torque_constants(k)?;
        }
        Ok(t)
    }

    /// These drives as a record's metadata carries them.
    pub fn to_record_drives(&self) -> zerog_record::Drives {
        let r = self.matrix();
        zerog_record::Drives {
            matrix: (0..r.nrows())
                .map(|i| (0..r.ncols()).map(|j| r[(i, j)]).collect())
                .collect(),
            torque_constants: self.torque_constants().map(<[f64]>::to_vec),
            positions: match self.positions() {
                PositionSide::Motor => "motor".into(),
                PositionSide::Joint => "joint".into(),
            },
        }
    }
}
