//! What an experiment's log is, from Python: its drives (`Drives`: torque constants, gear
//! ratios, a coupling matrix) and how its clock is taken (`clock=`, resampling options), and
//! the report of what was done to the clock (`ClockReport`).

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use zerog_identify::{
    ClockHandling, ClockReport, CsvColumn, ExperimentOptions, PositionSide, ResampleOptions,
    Transmission,
};

/// The drives between a log's signals and the joints: `q_m = R q` with `R` the gear ratios on
/// its diagonal (or a full `matrix`, e.g. a coupled wrist), plus `couplings` entries
/// `(motor, joint, ratio)` (0-based); `torque_constants` (N·m/A, one per motor) when the torque
/// columns are motor currents; `positions` `"motor"` (motor encoders, the default) or
/// `"joint"` (joint encoders: only the torques are converted).
#[pyclass(module = "zerog", name = "Drives", frozen)]
#[derive(Clone)]
pub struct PyDrives {
    pub(crate) transmission: Transmission,
}

fn identify_error(e: zerog_identify::IdentifyError) -> PyErr {
    crate::errors::IdentifyError::new_err(e.to_string())
}

#[pymethods]
impl PyDrives {
    #[new]
    #[pyo3(signature = (gear_ratios=None, *, matrix=None, couplings=Vec::new(), torque_constants=None, positions="motor"))]
    fn new(
        gear_ratios: Option<Vec<f64>>,
        matrix: Option<Vec<Vec<f64>>>,
        couplings: Vec<(usize, usize, f64)>,
        torque_constants: Option<Vec<f64>>,
        positions: &str,
    ) -> PyResult<Self> {
        crate::errors::guard(|| {
            let side = match positions {
                "motor" => PositionSide::Motor,
                "joint" => PositionSide::Joint,
                other => {
                    return Err(PyValueError::new_err(format!(
                        "positions: expected \"motor\" or \"joint\", got {other:?}"
                    )));
                }
            };
            let mut t = match (gear_ratios, matrix, &torque_constants) {
                (Some(r), None, _) => Transmission::from_ratios(&r),
                (None, Some(m), _) => Transmission::from_matrix(&m),
                // Direct drives with currents: the ratios are 1.
                (None, None, Some(k)) => Transmission::from_ratios(&vec![1.0; k.len()]),
                (Some(_), Some(_), _) => {
                    return Err(PyValueError::new_err(
                        "Drives: give gear_ratios or matrix, not both",
                    ));
                }
                (None, None, None) => {
                    return Err(PyValueError::new_err(
                        "Drives: expected gear_ratios, matrix or torque_constants",
                    ));
                }
            }
            .map_err(identify_error)?;
            for (motor, joint, ratio) in couplings {
                t = t
                    .with_coupling(motor, joint, ratio)
                    .map_err(identify_error)?;
            }
            if let Some(k) = torque_constants {
                t = t.with_torque_constants(&k).map_err(identify_error)?;
            }
            Ok(Self {
                transmission: t.with_positions_on(side),
            })
        })
    }

    /// `R` as rows (`q_m = R q`).
    #[getter]
    fn matrix(&self) -> Vec<Vec<f64>> {
        let r = self.transmission.matrix();
        (0..r.nrows())
            .map(|i| (0..r.ncols()).map(|j| r[(i, j)]).collect())
            .collect()
    }

    #[getter]
    fn torque_constants(&self) -> Option<Vec<f64>> {
        self.transmission.torque_constants().map(<[f64]>::to_vec)
    }

    #[getter]
    fn positions(&self) -> &'static str {
        match self.transmission.positions() {
            PositionSide::Motor => "motor",
            PositionSide::Joint => "joint",
        }
    }

    #[getter]
    fn dof(&self) -> usize {
        self.transmission.dof()
    }

    fn __repr__(&self) -> String {
        format!(
            "Drives({} joints, positions on the {} side{})",
            self.transmission.dof(),
            self.positions(),
            if self.transmission.torque_constants().is_some() {
                ", torques from currents"
            } else {
                ""
            }
        )
    }
}

/// What was done to an experiment's clock when it was built.
#[pyclass(module = "zerog", name = "ClockReport", frozen)]
#[derive(Clone)]
pub struct PyClockReport {
    /// `True` when the samples were interpolated onto a uniform grid.
    #[pyo3(get)]
    resampled: bool,
    /// Samples in the log.
    #[pyo3(get)]
    samples_in: usize,
    /// Samples after.
    #[pyo3(get)]
    samples_out: usize,
    /// The log's mean interval [s].
    #[pyo3(get)]
    mean_period: f64,
    /// The log's median interval [s].
    #[pyo3(get)]
    median_period: f64,
    /// The period of the samples after [s].
    #[pyo3(get)]
    period: f64,
    /// The log's longest interval [s].
    #[pyo3(get)]
    largest_gap: f64,
    /// The sample that ends it.
    #[pyo3(get)]
    largest_gap_index: usize,
    /// The log's largest distance from the uniform grid of its mean period [s].
    #[pyo3(get)]
    largest_deviation: f64,
    text: String,
}

impl From<&ClockReport> for PyClockReport {
    fn from(r: &ClockReport) -> Self {
        Self {
            resampled: r.resampled,
            samples_in: r.samples_in,
            samples_out: r.samples_out,
            mean_period: r.mean_period,
            median_period: r.median_period,
            period: r.period,
            largest_gap: r.largest_gap,
            largest_gap_index: r.largest_gap_index,
            largest_deviation: r.largest_deviation,
            text: r.to_string(),
        }
    }
}

#[pymethods]
impl PyClockReport {
    fn __repr__(&self) -> String {
        format!("ClockReport({})", self.text)
    }

    fn __str__(&self) -> String {
        self.text.clone()
    }
}

/// The experiment options from the keyword arguments shared by `Experiment(...)`,
/// `Experiment.from_csv` and `Experiment.from_record`.
pub(crate) fn experiment_options(
    drives: Option<&PyDrives>,
    clock: &str,
    resample_period: Option<f64>,
    max_gap_periods: f64,
) -> PyResult<ExperimentOptions> {
    let clock = match clock {
        "resample" => ClockHandling::Resample(ResampleOptions {
            period: resample_period,
            max_gap_periods,
            ..ResampleOptions::default()
        }),
        "as_logged" if resample_period.is_none() => ClockHandling::AsLogged,
        "as_logged" => {
            return Err(PyValueError::new_err(
                "resample_period: only with clock=\"resample\"",
            ));
        }
        other => {
            return Err(PyValueError::new_err(format!(
                "clock: expected \"resample\" or \"as_logged\", got {other:?}"
            )));
        }
    };
    Ok(ExperimentOptions {
        drives: drives.map(|d| d.transmission.clone()),
        clock,
    })
}

/// A CSV column from Python: a header name or a 0-based index.
#[derive(FromPyObject)]
pub(crate) enum ColumnArg {
    Index(i64),
    Name(String),
}

/// The columns as the CSV reader takes them (a negative index is a `ValueError`).
pub(crate) fn columns(args: Vec<ColumnArg>, what: &str) -> PyResult<Vec<CsvColumn>> {
    args.into_iter().map(|a| column(a, what)).collect()
}

pub(crate) fn column(arg: ColumnArg, what: &str) -> PyResult<CsvColumn> {
    match arg {
        ColumnArg::Name(n) => Ok(CsvColumn::Name(n)),
        ColumnArg::Index(i) => usize::try_from(i).map(CsvColumn::Index).map_err(|_| {
            PyValueError::new_err(format!(
                "{what}: column index {i}, expected a 0-based index >= 0"
            ))
        }),
    }
}
