//! A record in memory, channel by channel: times and signals as flat row-major arrays (sample
//! `k`, joint `j` at `k·dof + j`), the layout numpy and the identification take without copying
//! twice.

use crate::channels::{ControllerStatus, Fault};
use crate::damage::DamagedSpan;
use crate::error::RecordError;
use crate::metadata::RunMetadata;

/// The measured joint state, one row per sample.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct JointStateLog {
    /// Time of each sample since `t = 0` [ns].
    pub time_ns: Vec<u64>,
    /// Positions, `time_ns.len() × dof`.
    pub q: Vec<f64>,
    /// Velocities.
    pub qd: Vec<f64>,
    /// Measured torques (NaN where not measured).
    pub tau: Vec<f64>,
}

impl JointStateLog {
    /// Sample times [s] (for identification, which works in seconds).
    pub fn time_seconds(&self) -> Vec<f64> {
        self.time_ns.iter().map(|&t| t as f64 * 1e-9).collect()
    }
}

/// A row-major signal (`values[k·dof + j]`) joint by joint (`out[j][k]`): the layout of the
/// identification's experiment record, e.g.
/// `ExperimentRecord::new(js.time_seconds(), by_joint(&js.q, dof))`.
pub fn by_joint(values: &[f64], dof: usize) -> Vec<Vec<f64>> {
    (0..dof)
        .map(|j| values.iter().skip(j).step_by(dof).copied().collect())
        .collect()
}

/// The reference, one row per sample.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ReferenceLog {
    /// Time of each sample since `t = 0` [ns].
    pub time_ns: Vec<u64>,
    /// Desired positions.
    pub q: Vec<f64>,
    /// Desired velocities.
    pub qd: Vec<f64>,
    /// Desired accelerations.
    pub qdd: Vec<f64>,
}

/// The command, one row per sample.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CommandLog {
    /// Time of each sample since `t = 0` [ns].
    pub time_ns: Vec<u64>,
    /// Torque sent.
    pub tau: Vec<f64>,
    /// Feedforward part (NaN where not recorded).
    pub feedforward: Vec<f64>,
    /// Feedback part.
    pub feedback: Vec<f64>,
    /// Switching part.
    pub switching: Vec<f64>,
    /// Saturation flags.
    pub saturated: Vec<bool>,
    /// Rate-limit flags.
    pub rate_limited: Vec<bool>,
}

/// The controller status, one entry per sample.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StatusLog {
    /// Time of each sample since `t = 0` [ns].
    pub time_ns: Vec<u64>,
    /// The statuses.
    pub status: Vec<ControllerStatus<String>>,
}

/// One run: metadata and the channels it has. The joint state is always there; the other
/// channels are there when the run had a controller.
#[derive(Clone, Debug, PartialEq)]
pub struct Record {
    /// What was run.
    pub metadata: RunMetadata,
    /// The measured joint state.
    pub joint_state: JointStateLog,
    /// The reference, if recorded.
    pub reference: Option<ReferenceLog>,
    /// The command, if recorded.
    pub command: Option<CommandLog>,
    /// The controller status, if recorded.
    pub status: Option<StatusLog>,
    /// `true` if the file ended before its MCAP end (a run that crashed): what is here is the
    /// complete part.
    pub truncated: bool,
    /// The damaged or skipped parts of the file, in file order: empty for an intact file. Only
    /// a read that accepts gaps returns a record with damage; by default it is an error.
    pub damage: Vec<DamagedSpan>,
}

impl Record {
    /// An empty record of a run described by `metadata`.
    pub fn new(metadata: RunMetadata) -> Self {
        Self {
            metadata,
            joint_state: JointStateLog::default(),
            reference: None,
            command: None,
            status: None,
            truncated: false,
            damage: Vec::new(),
        }
    }

    /// `true` if part of the file was damaged or skipped (see [`damage`](Self::damage)).
    pub fn is_damaged(&self) -> bool {
        !self.damage.is_empty()
    }

    /// `true` if data may be missing: the file was cut short or damaged.
    pub fn data_lost(&self) -> bool {
        self.truncated || self.is_damaged()
    }

    /// The number of joints.
    pub fn dof(&self) -> usize {
        self.metadata.dof
    }

    /// Checks that every signal has `dof` values per sample and that metadata and joint names
    /// agree: what the writer and the CSV writer rely on.
    pub fn validate(&self) -> Result<(), RecordError> {
        let dof = self.dof();
        if dof == 0 {
            return Err(RecordError::InvalidArgument {
                what: "metadata dof".into(),
                expected: "at least one joint".into(),
            });
        }
        if self.metadata.joint_names.len() != dof {
            return Err(RecordError::WrongLength {
                what: "metadata joint_names".into(),
                expected: dof,
                found: self.metadata.joint_names.len(),
            });
        }
        let rows = |what: &str, n: usize, values: usize| {
            if values == n * dof {
                Ok(())
            } else {
                Err(RecordError::InvalidArgument {
                    what: what.into(),
                    expected: format!(
                        "{n} samples × {dof} joints = {} values, found {values}",
                        n * dof
                    ),
                })
            }
        };
        let js = &self.joint_state;
        let n = js.time_ns.len();
        rows("joint_state q", n, js.q.len())?;
        rows("joint_state qd", n, js.qd.len())?;
        rows("joint_state tau", n, js.tau.len())?;
        if let Some(r) = &self.reference {
            let n = r.time_ns.len();
            rows("reference q", n, r.q.len())?;
            rows("reference qd", n, r.qd.len())?;
            rows("reference qdd", n, r.qdd.len())?;
        }
        if let Some(c) = &self.command {
            let n = c.time_ns.len();
            rows("command tau", n, c.tau.len())?;
            rows("command feedforward", n, c.feedforward.len())?;
            rows("command feedback", n, c.feedback.len())?;
            rows("command switching", n, c.switching.len())?;
            rows("command saturated", n, c.saturated.len())?;
            rows("command rate_limited", n, c.rate_limited.len())?;
        }
        if let Some(s) = &self.status
            && s.status.len() != s.time_ns.len()
        {
            return Err(RecordError::InvalidArgument {
                what: "controller_status".into(),
                expected: format!(
                    "{} statuses (one per time), found {}",
                    s.time_ns.len(),
                    s.status.len()
                ),
            });
        }
        Ok(())
    }
}

impl ControllerStatus<String> {
    /// The borrowed form the writer takes.
    pub fn as_borrowed(&self) -> ControllerStatus<&str> {
        ControllerStatus {
            fault: self.fault.as_ref().map(|f| Fault {
                kind: f.kind.as_str(),
                joint: f.joint,
                message: f.message.as_str(),
            }),
            step_duration_ns: self.step_duration_ns,
            period_ns: self.period_ns,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn by_joint_transposes_rows_into_joint_columns() {
        let rows = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]; // 3 samples of 2 joints
        assert_eq!(
            by_joint(&rows, 2),
            vec![vec![1.0, 3.0, 5.0], vec![2.0, 4.0, 6.0]]
        );
        let js = JointStateLog {
            time_ns: vec![0, 1_500_000_000],
            ..Default::default()
        };
        assert_eq!(js.time_seconds(), vec![0.0, 1.5]);
    }
}
