//! An experiment record: sample times, joint positions and, when measured, velocities,
//! accelerations and torques. Checked once when built (lengths, finite values, increasing time)
//! so every later stage can rely on it.

use crate::csv_table::{CsvColumn, CsvTable};
use crate::error::IdentifyError;

/// One identification experiment. Signals are stored joint by joint: `q()[j][k]` is joint `j`
/// at sample `k`.
#[derive(Clone, Debug, PartialEq)]
pub struct ExperimentRecord {
    time: Vec<f64>,
    q: Vec<Vec<f64>>,
    qd: Option<Vec<Vec<f64>>>,
    qdd: Option<Vec<Vec<f64>>>,
    tau: Option<Vec<Vec<f64>>>,
}

/// Which CSV columns hold which signal (see [`ExperimentRecord::from_csv`]): each by its
/// header name or, in any file and the only way in a file without a header, by its 0-based
/// index (`"q1".into()`, `0.into()`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CsvColumns {
    /// `true` for a file without a header row (every line is a sample; columns by index).
    pub headerless: bool,
    /// The time column (s); `None` with `sample_period` for a log without one.
    pub time: Option<CsvColumn>,
    /// Sample period (s) when there is no time column.
    pub sample_period: Option<f64>,
    /// Joint positions, one column per joint.
    pub q: Vec<CsvColumn>,
    /// Joint velocities, if logged.
    pub qd: Vec<CsvColumn>,
    /// Joint accelerations, if logged.
    pub qdd: Vec<CsvColumn>,
    /// Joint torques (or motor currents, see `Transmission::with_torque_constants`), if logged.
    pub tau: Vec<CsvColumn>,
}

/// The stamps of a record against the uniform grid of its mean period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClockDeviation {
    /// The mean sample period `T` (s).
    pub period: f64,
    /// The largest `|t_k − t₀ − k·T|` (s).
    pub largest: f64,
    /// The sample where it is.
    pub index: usize,
    /// What float rounding of stamps this large can account for (s).
    pub resolution: f64,
}

/// Sample times `0, period, 2·period, …` for `count` samples.
pub fn uniform_time(count: usize, period: f64) -> Vec<f64> {
    (0..count).map(|k| k as f64 * period).collect()
}

impl ExperimentRecord {
    /// A record of positions only, checked: at least two samples, every joint as long as
    /// `time`, all values finite, time strictly increasing.
    pub fn new(time: Vec<f64>, q: Vec<Vec<f64>>) -> Result<Self, IdentifyError> {
        if time.len() < 2 {
            return Err(IdentifyError::TooFewSamples {
                what: "experiment record".into(),
                needed: 2,
                found: time.len(),
            });
        }
        if q.is_empty() {
            return Err(IdentifyError::LengthMismatch {
                what: "q (number of joints)".into(),
                expected: 1,
                found: 0,
            });
        }
        check_finite(&time, "time")?;
        for k in 1..time.len() {
            if time[k] <= time[k - 1] {
                return Err(IdentifyError::TimeNotIncreasing {
                    index: k,
                    previous: time[k - 1],
                    value: time[k],
                });
            }
        }
        let record = Self {
            time,
            q: Vec::new(),
            qd: None,
            qdd: None,
            tau: None,
        };
        let q = record.checked("q", q)?;
        Ok(Self { q, ..record })
    }

    /// Adds measured joint velocities.
    pub fn with_velocities(mut self, qd: Vec<Vec<f64>>) -> Result<Self, IdentifyError> {
        self.qd = Some(self.checked("qd", qd)?);
        Ok(self)
    }

    /// Adds measured joint accelerations.
    pub fn with_accelerations(mut self, qdd: Vec<Vec<f64>>) -> Result<Self, IdentifyError> {
        self.qdd = Some(self.checked("qdd", qdd)?);
        Ok(self)
    }

    /// Adds measured joint torques.
    pub fn with_torques(mut self, tau: Vec<Vec<f64>>) -> Result<Self, IdentifyError> {
        self.tau = Some(self.checked("tau", tau)?);
        Ok(self)
    }

    /// Reads a record from one CSV file, the columns picked by `columns`.
    pub fn from_csv(
        path: impl AsRef<std::path::Path>,
        columns: &CsvColumns,
    ) -> Result<Self, IdentifyError> {
        Self::from_table(&CsvTable::read_with(path, !columns.headerless)?, columns)
    }

    /// Builds a record from the columns of a parsed table.
    pub fn from_table(table: &CsvTable, columns: &CsvColumns) -> Result<Self, IdentifyError> {
        let time = match (&columns.time, columns.sample_period) {
            (Some(column), _) => table.get(column)?.to_vec(),
            (None, Some(period)) if period > 0.0 && period.is_finite() => {
                uniform_time(table.len(), period)
            }
            (None, period) => {
                return Err(IdentifyError::InvalidArgument {
                    what: "CSV time".into(),
                    value: format!("no time column and sample period {period:?}"),
                    expected: "a time column or a positive sample period".into(),
                });
            }
        };
        let mut record = Self::new(time, table.select_columns(&columns.q)?)?;
        if !columns.qd.is_empty() {
            record = record.with_velocities(table.select_columns(&columns.qd)?)?;
        }
        if !columns.qdd.is_empty() {
            record = record.with_accelerations(table.select_columns(&columns.qdd)?)?;
        }
        if !columns.tau.is_empty() {
            record = record.with_torques(table.select_columns(&columns.tau)?)?;
        }
        Ok(record)
    }

    fn checked(&self, name: &str, signal: Vec<Vec<f64>>) -> Result<Vec<Vec<f64>>, IdentifyError> {
        let joints = if self.q.is_empty() {
            signal.len()
        } else {
            self.q.len()
        };
        if signal.len() != joints {
            return Err(IdentifyError::LengthMismatch {
                what: format!("{name} (number of joints)"),
                expected: joints,
                found: signal.len(),
            });
        }
        for (j, column) in signal.iter().enumerate() {
            let what = format!("{name} of joint {}", j + 1);
            if column.len() != self.time.len() {
                return Err(IdentifyError::LengthMismatch {
                    what,
                    expected: self.time.len(),
                    found: column.len(),
                });
            }
            check_finite(column, &what)?;
        }
        Ok(signal)
    }

    /// The number of samples.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// Always `false`: a record has at least two samples.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The number of joints.
    pub fn dof(&self) -> usize {
        self.q.len()
    }

    /// Sample times (s).
    pub fn time(&self) -> &[f64] {
        &self.time
    }

    /// Joint positions, `q()[j][k]`.
    pub fn q(&self) -> &[Vec<f64>] {
        &self.q
    }

    /// Measured velocities, if any.
    pub fn qd(&self) -> Option<&[Vec<f64>]> {
        self.qd.as_deref()
    }

    /// Measured accelerations, if any.
    pub fn qdd(&self) -> Option<&[Vec<f64>]> {
        self.qdd.as_deref()
    }

    /// Measured torques, if any.
    pub fn tau(&self) -> Option<&[Vec<f64>]> {
        self.tau.as_deref()
    }

    /// The torques, or an error naming `what` needs them.
    pub fn require_tau(&self, what: &str) -> Result<&[Vec<f64>], IdentifyError> {
        self.tau().ok_or_else(|| IdentifyError::InvalidArgument {
            what: format!("{what}: the experiment record"),
            value: "without torques".into(),
            expected: "a record with measured joint torques".into(),
        })
    }

    /// The mean sample period, and whether every stamp is within `relative` periods of the
    /// uniform grid (see [`Self::clock_deviation`]).
    pub fn sample_period(&self, relative: f64) -> (f64, bool) {
        let d = self.clock_deviation();
        (d.period, d.largest <= relative * d.period + d.resolution)
    }

    /// How far the stamps stray from the uniform grid `t₀ + k·T` (`T` the mean period).
    /// Judged on `t − t₀` against the grid rather than on the differences of neighbours:
    /// stamps in Unix epoch seconds (~1.7e9 s) are stored to ~2.4e-7 s, which rounding makes
    /// differences differ by that much although the clock is uniform; that resolution is
    /// reported so a tolerance can allow for it.
    pub fn clock_deviation(&self) -> ClockDeviation {
        let n = self.time.len();
        let t0 = self.time[0];
        let period = (self.time[n - 1] - t0) / (n - 1) as f64;
        let (mut largest, mut index) = (0.0, 0);
        for (k, t) in self.time.iter().enumerate() {
            let d = ((t - t0) - k as f64 * period).abs();
            if d > largest {
                (largest, index) = (d, k);
            }
        }
        let magnitude = self.time.iter().fold(0.0_f64, |m, t| m.max(t.abs()));
        ClockDeviation {
            period,
            largest,
            index,
            // Two stamps' rounding (half an ulp each) and the grid's: 4 ulps of the largest.
            resolution: 4.0 * f64::EPSILON * magnitude,
        }
    }

    /// Adds a constant to each joint's position (e.g. the MDH zero offsets of a URDF).
    pub fn offset_positions(&mut self, offsets: &[f64]) -> Result<(), IdentifyError> {
        if offsets.len() != self.dof() {
            return Err(IdentifyError::LengthMismatch {
                what: "position offsets".into(),
                expected: self.dof(),
                found: offsets.len(),
            });
        }
        for (column, offset) in self.q.iter_mut().zip(offsets) {
            column.iter_mut().for_each(|x| *x += offset);
        }
        Ok(())
    }

    /// The samples `range` of every signal, as a new record (e.g. a held-out part).
    pub fn slice(&self, range: std::ops::Range<usize>) -> Result<Self, IdentifyError> {
        if range.end > self.len() || range.len() < 2 {
            return Err(IdentifyError::InvalidArgument {
                what: "record slice".into(),
                value: format!("{range:?}"),
                expected: format!("at least 2 samples within 0..{}", self.len()),
            });
        }
        let cut = |s: &Vec<Vec<f64>>| s.iter().map(|c| c[range.clone()].to_vec()).collect();
        Ok(Self {
            time: self.time[range.clone()].to_vec(),
            q: cut(&self.q),
            qd: self.qd.as_ref().map(cut),
            qdd: self.qdd.as_ref().map(cut),
            tau: self.tau.as_ref().map(cut),
        })
    }
}

fn check_finite(values: &[f64], what: &str) -> Result<(), IdentifyError> {
    match values.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(IdentifyError::NonFinite {
            what: what.to_string(),
            index,
            value: values[index],
        }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp() -> Vec<Vec<f64>> {
        vec![vec![0.0, 0.1, 0.2], vec![1.0, 1.0, 1.0]]
    }

    #[test]
    fn bad_inputs_name_what_and_where() {
        let t = vec![0.0, 0.1, 0.2];
        let e = ExperimentRecord::new(t.clone(), vec![vec![0.0, 1.0], vec![0.0; 3]]).unwrap_err();
        assert_eq!(
            e,
            IdentifyError::LengthMismatch {
                what: "q of joint 1".into(),
                expected: 3,
                found: 2
            }
        );
        let mut q = ramp();
        q[1][2] = f64::NAN;
        let e = ExperimentRecord::new(t.clone(), q).unwrap_err();
        assert!(
            matches!(e, IdentifyError::NonFinite { ref what, index: 2, .. } if what == "q of joint 2")
        );
        let e = ExperimentRecord::new(vec![0.0, 0.2, 0.1], ramp()).unwrap_err();
        assert!(matches!(
            e,
            IdentifyError::TimeNotIncreasing { index: 2, .. }
        ));
        let r = ExperimentRecord::new(t, ramp()).unwrap();
        let e = r.clone().with_torques(vec![vec![0.0; 3]]).unwrap_err();
        assert!(
            e.to_string()
                .contains("tau (number of joints): length 1, expected 2"),
            "{e}"
        );
        let e = r
            .with_torques(vec![vec![0.0, f64::INFINITY, 0.0], vec![0.0; 3]])
            .unwrap_err();
        assert!(
            e.to_string().contains("tau of joint 1: sample 1 is inf"),
            "{e}"
        );
    }

    #[test]
    fn reads_csv_with_a_sample_period() {
        let table = CsvTable::parse("a,b,ta,tb\n0,1,5,6\n0.1,1.1,5,6\n0.2,1.2,5,6\n", "x").unwrap();
        let columns = CsvColumns {
            sample_period: Some(0.01),
            q: vec!["a".into(), "b".into()],
            tau: vec!["ta".into(), "tb".into()],
            ..Default::default()
        };
        let r = ExperimentRecord::from_table(&table, &columns).unwrap();
        assert_eq!(r.dof(), 2);
        assert_eq!(r.time(), [0.0, 0.01, 0.02]);
        assert_eq!(r.tau().unwrap()[1], [6.0, 6.0, 6.0]);
        assert!(r.sample_period(1e-9).1);
    }
}
