//! The identification pipeline from Python (`zerog-identify`): experiments, least-squares and
//! physically consistent estimates, validation on held-out data, and optimised excitation.
//!
//! Every long computation runs without the GIL. Results are small frozen objects whose
//! attributes are numpy arrays, lists and floats, with a `repr` that says what they hold.

use std::path::PathBuf;

use numpy::{PyArray1, PyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::{PyFileNotFoundError, PyMemoryError, PyOSError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use zerog_dynamics::Model;
use zerog_identify::{
    BaseParameterOptions, ConditionObjective, ConsistentOptions, CsvColumns, DriveTerms,
    ExcitationLimits, ExcitationOptions, ExperimentRecord, Identification, IdentificationOptions,
    IdentifyError as RustIdentifyError, IdentifyLimits, IdentifyWarning, LeastSquaresEstimate,
    ParameterLayout, Processing, SolverStatus, SplitMix64, design_excitation_with_control,
    physical_consistency, physically_consistent_estimate, predict_torques,
    random_feasible_coefficients, structural_base_parameters, validate_experiments,
};

use crate::arrays::{input, shape_str};
use crate::dispatch::{AnyModel, with_dof};
use crate::errors::{IdentifyError, guard};
use crate::experiment_inputs::{
    ColumnArg, PyClockReport, PyDrives, column, columns, experiment_options,
};
use crate::model::PyModel;
use crate::references::{MAX_HARMONICS, PyFourierTrajectory, fourier};

/// The Python exception for an identification error.
fn identify_error(e: RustIdentifyError) -> PyErr {
    // A missing file is refused before reading (FileNotFoundError); any other I/O failure
    // is an OSError, everything else a bad experiment or option.
    // Memory that could not be allocated is a MemoryError with the size, as Python's own.
    match &e {
        RustIdentifyError::Io { .. } => PyOSError::new_err(e.to_string()),
        RustIdentifyError::OutOfMemory { .. } => PyMemoryError::new_err(e.to_string()),
        _ => IdentifyError::new_err(e.to_string()),
    }
}

/// A named warning on an identification or a validation: `code` is stable (e.g.
/// `"ill_conditioned"`), `joint` the 0-based joint or `None`, `value` and `limit` the number
/// found and the limit it crossed (NaN where there is none), `message` in words.
#[pyclass(module = "zerog", name = "IdentifyWarning", frozen, get_all)]
#[derive(Clone)]
pub struct PyIdentifyWarning {
    code: &'static str,
    joint: Option<usize>,
    value: f64,
    limit: f64,
    message: String,
}

impl From<&IdentifyWarning> for PyIdentifyWarning {
    fn from(w: &IdentifyWarning) -> Self {
        Self {
            code: w.code.as_str(),
            joint: w.joint,
            value: w.value,
            limit: w.limit,
            message: w.message.clone(),
        }
    }
}

fn warnings(list: &[IdentifyWarning]) -> Vec<PyIdentifyWarning> {
    list.iter().map(PyIdentifyWarning::from).collect()
}

#[pymethods]
impl PyIdentifyWarning {
    fn __str__(&self) -> String {
        format!("{}: {}", self.code, self.message)
    }

    fn __repr__(&self) -> String {
        format!(
            "IdentifyWarning({:?}, joint={:?}, value={}, limit={})",
            self.code, self.joint, self.value, self.limit
        )
    }
}

/// A count argument: Python gives an `int`, which may be negative (`ValueError`, not the
/// `OverflowError` an unsigned conversion raises).
fn count(value: i64, name: &str) -> PyResult<usize> {
    usize::try_from(value).map_err(|_| {
        PyValueError::new_err(format!("{name}: expected an integer >= 0, got {value}"))
    })
}

/// The compiled `Model<f64, N>` inside a Python model (`N` is its joint count).
fn compiled<const N: usize>(model: &dyn AnyModel) -> &Model<f64, N> {
    model
        .as_any()
        .downcast_ref::<Model<f64, N>>()
        .expect("the dispatch picked N = dof")
}

/// Runs `$body` with `$m` the compiled `Model<f64, N>` of `$model` (a Python model, so of a
/// supported joint count).
macro_rules! with_compiled {
    ($model:expr, $m:ident => $body:expr) => {{
        let model: &dyn AnyModel = $model;
        with_dof!(model.dof(), N => { let $m = compiled::<N>(model); $body },
        _ => unreachable!("a Python model has a supported joint count"))
    }};
}

/// `other`, which must have `own`'s joint count (`what` names it in the error), or `own`.
fn same_joints<'a>(
    own: &'a dyn AnyModel,
    other: Option<&'a dyn AnyModel>,
    what: &str,
) -> PyResult<&'a dyn AnyModel> {
    match other {
        Some(o) if o.dof() != own.dof() => Err(PyValueError::new_err(format!(
            "{what}: a model of {} joints, expected {}",
            o.dof(),
            own.dof()
        ))),
        Some(o) => Ok(o),
        None => Ok(own),
    }
}

/// A `(T, dof)` signal argument, returned joint by joint (`[j][k]`).
fn signal(obj: &Bound<'_, PyAny>, name: &'static str, rows: usize) -> PyResult<Vec<Vec<f64>>> {
    let a = input(obj, name)?;
    match *a.shape() {
        [t, n] if t == rows && n >= 1 => {
            let v = a.values();
            Ok((0..n)
                .map(|j| (0..t).map(|k| v[k * n + j]).collect())
                .collect())
        }
        _ => Err(PyValueError::new_err(format!(
            "{name}: expected shape ({rows}, dof) like time, got {}",
            shape_str(a.shape())
        ))),
    }
}

/// Joint-by-joint signals as a `(T, dof)` array.
fn by_sample<'py>(py: Python<'py>, joints: &[Vec<f64>]) -> Bound<'py, PyArray2<f64>> {
    let t = joints.first().map_or(0, Vec::len);
    let rows: Vec<Vec<f64>> = (0..t)
        .map(|k| joints.iter().map(|j| j[k]).collect())
        .collect();
    PyArray2::from_vec2(py, &rows).expect("rows of equal length")
}

fn array<'py>(py: Python<'py>, v: &[f64]) -> Py<PyArray1<f64>> {
    PyArray1::from_slice(py, v).unbind()
}

/// An identification experiment: sample times and joint positions, and where measured the
/// velocities, accelerations and torques; checked once when built (finite values, increasing
/// time, every signal as long as `time`). When built, the signals are made joint-side by the
/// `drives`, if given, and put on a uniform clock: by default (`clock="resample"`) a jittered
/// or gappy clock is resampled (`Experiment.clock` says what was done, and a warning too).
/// Measured `qd` and `qdd` are used by `identify` wherever given (filtered like `q` when a
/// position filter is set); a missing `qd` is the central difference of `q`, a missing `qdd`
/// that of the measured `qd` (or of `q`).
#[pyclass(module = "zerog", name = "Experiment", frozen)]
pub struct PyExperiment {
    record: ExperimentRecord,
    clock: zerog_identify::ClockReport,
}

/// The record with the keyword options applied, and a `UserWarning` when it was resampled.
fn prepared(
    py: Python<'_>,
    record: ExperimentRecord,
    drives: Option<PyRef<'_, PyDrives>>,
    clock: &str,
    resample_period: Option<f64>,
    max_gap_periods: f64,
) -> PyResult<PyExperiment> {
    let options = experiment_options(drives.as_deref(), clock, resample_period, max_gap_periods)?;
    let (record, clock) = record.with_options(&options).map_err(identify_error)?;
    if clock.resampled {
        let message =
            std::ffi::CString::new(format!("Experiment: {clock}")).expect("a report has no NUL");
        PyErr::warn(
            py,
            &py.get_type::<pyo3::exceptions::PyUserWarning>(),
            &message,
            2,
        )?;
    }
    Ok(PyExperiment { record, clock })
}

#[pymethods]
impl PyExperiment {
    /// `time` of shape (T,) [s]; `q`, and `tau`, `qd`, `qdd` where given, of shape (T, dof).
    /// `drives`: a `Drives` when the log is motor-side or `tau` holds currents. `clock`:
    /// `"resample"` (default: a non-uniform clock is resampled onto the grid of
    /// `resample_period`, default its median interval, by a natural cubic spline; a gap over
    /// `max_gap_periods` periods is an error) or `"as_logged"`.
    #[new]
    #[pyo3(signature = (time, q, tau=None, qd=None, qdd=None, *, drives=None, clock="resample", resample_period=None, max_gap_periods=5.0))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        time: &Bound<'_, PyAny>,
        q: &Bound<'_, PyAny>,
        tau: Option<&Bound<'_, PyAny>>,
        qd: Option<&Bound<'_, PyAny>>,
        qdd: Option<&Bound<'_, PyAny>>,
        drives: Option<PyRef<'_, PyDrives>>,
        clock: &str,
        resample_period: Option<f64>,
        max_gap_periods: f64,
    ) -> PyResult<Self> {
        guard(|| {
            let t = input(time, "time")?;
            if t.shape().len() != 1 {
                return Err(PyValueError::new_err(format!(
                    "time: expected shape (T,), got {}",
                    shape_str(t.shape())
                )));
            }
            let rows = t.shape()[0];
            let q = signal(q, "q", rows)?;
            let dof = q.len();
            let mut record =
                ExperimentRecord::new(t.values().to_vec(), q).map_err(identify_error)?;
            let placeholder = || {
                ExperimentRecord::new(vec![0.0, 1.0], vec![vec![0.0; 2]]).map_err(identify_error)
            };
            let mut add = |obj: Option<&Bound<'_, PyAny>>,
                           name: &'static str,
                           with: fn(
                ExperimentRecord,
                Vec<Vec<f64>>,
            ) -> Result<ExperimentRecord, RustIdentifyError>|
             -> PyResult<()> {
                if let Some(obj) = obj {
                    let s = signal(obj, name, rows)?;
                    if s.len() != dof {
                        return Err(PyValueError::new_err(format!(
                            "{name}: expected shape ({rows}, {dof}) like q, got ({rows}, {})",
                            s.len()
                        )));
                    }
                    // Moved, not cloned: a clone would hold the record twice at its peak.
                    let taken = std::mem::replace(&mut record, placeholder()?);
                    record = with(taken, s).map_err(identify_error)?;
                }
                Ok(())
            };
            add(tau, "tau", ExperimentRecord::with_torques)?;
            add(qd, "qd", ExperimentRecord::with_velocities)?;
            add(qdd, "qdd", ExperimentRecord::with_accelerations)?;
            prepared(py, record, drives, clock, resample_period, max_gap_periods)
        })
    }

    /// The measured joint state of a zerog run record (MCAP, or CSV for a `.csv` path). A
    /// damaged record is refused (RecordError naming the damage) unless `accept_gaps`, when a
    /// warning says what was lost; a truncated one is read with a warning. `drives`, `clock`,
    /// `resample_period`, `max_gap_periods` as for `Experiment(...)`, except that `clock`
    /// defaults to `"as_logged"` for a damaged record read with `accept_gaps`: resampling
    /// would interpolate across the lost spans (or refuse them as gaps).
    #[staticmethod]
    #[pyo3(signature = (path, *, accept_gaps=false, drives=None, clock=None, resample_period=None, max_gap_periods=5.0))]
    fn from_record(
        py: Python<'_>,
        path: &Bound<'_, PyAny>,
        accept_gaps: bool,
        drives: Option<PyRef<'_, PyDrives>>,
        clock: Option<&str>,
        resample_period: Option<f64>,
        max_gap_periods: f64,
    ) -> PyResult<Self> {
        guard(|| {
            let path = crate::records::record_path(path)?;
            if !path.exists() {
                return Err(PyFileNotFoundError::new_err(format!(
                    "record file {:?} does not exist",
                    path.display().to_string()
                )));
            }
            let record = crate::records::read_run_file(py, &path, true)?;
            crate::records::check_gaps(py, &path, &record, accept_gaps)?;
            let clock = clock.unwrap_or(if record.is_damaged() {
                "as_logged"
            } else {
                "resample"
            });
            let record = ExperimentRecord::from_run_record(&record).map_err(identify_error)?;
            prepared(py, record, drives, clock, resample_period, max_gap_periods)
        })
    }

    /// A CSV log: the columns of each signal, by header name or by 0-based index (the only
    /// way when `header=False`), and either a time column or a sample period. `drives`,
    /// `clock`, `resample_period`, `max_gap_periods` as for `Experiment(...)`.
    #[staticmethod]
    #[pyo3(signature = (path, q, tau=Vec::new(), qd=Vec::new(), qdd=Vec::new(), time=None, sample_period=None, *, header=true, drives=None, clock="resample", resample_period=None, max_gap_periods=5.0))]
    #[allow(clippy::too_many_arguments)]
    fn from_csv(
        py: Python<'_>,
        path: PathBuf,
        q: Vec<ColumnArg>,
        tau: Vec<ColumnArg>,
        qd: Vec<ColumnArg>,
        qdd: Vec<ColumnArg>,
        time: Option<ColumnArg>,
        sample_period: Option<f64>,
        header: bool,
        drives: Option<PyRef<'_, PyDrives>>,
        clock: &str,
        resample_period: Option<f64>,
        max_gap_periods: f64,
    ) -> PyResult<Self> {
        guard(|| {
            if !path.exists() {
                return Err(PyFileNotFoundError::new_err(format!(
                    "CSV file {:?} does not exist",
                    path.display().to_string()
                )));
            }
            let columns = CsvColumns {
                headerless: !header,
                time: time.map(|t| column(t, "time")).transpose()?,
                sample_period,
                q: columns(q, "q")?,
                qd: columns(qd, "qd")?,
                qdd: columns(qdd, "qdd")?,
                tau: columns(tau, "tau")?,
            };
            let record = ExperimentRecord::from_csv(&path, &columns).map_err(identify_error)?;
            prepared(py, record, drives, clock, resample_period, max_gap_periods)
        })
    }

    /// Samples `start..stop` (Python slice semantics without steps or negative indices).
    fn slice(&self, start: i64, stop: i64) -> PyResult<Self> {
        guard(|| {
            let (start, stop) = (count(start, "start")?, count(stop, "stop")?);
            if start >= stop || stop > self.record.len() {
                return Err(PyValueError::new_err(format!(
                    "slice: expected 0 <= start < stop <= {}, got {start}..{stop}",
                    self.record.len()
                )));
            }
            let record = self.record.slice(start..stop).map_err(identify_error)?;
            Ok(Self {
                record,
                clock: self.clock.clone(),
            })
        })
    }

    #[getter]
    fn dof(&self) -> usize {
        self.record.dof()
    }

    /// What was done to the clock when the experiment was built (a slice keeps its parent's).
    #[getter]
    fn clock(&self) -> PyClockReport {
        PyClockReport::from(&self.clock)
    }

    #[getter]
    fn time<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.record.time())
    }

    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        by_sample(py, self.record.q())
    }

    #[getter]
    fn qd<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        self.record.qd().map(|s| by_sample(py, s))
    }

    #[getter]
    fn qdd<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        self.record.qdd().map(|s| by_sample(py, s))
    }

    #[getter]
    fn tau<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        self.record.tau().map(|s| by_sample(py, s))
    }

    fn __len__(&self) -> usize {
        self.record.len()
    }

    fn __repr__(&self) -> String {
        let t = self.record.time();
        let measured: Vec<&str> = [
            ("qd", self.record.qd().is_some()),
            ("qdd", self.record.qdd().is_some()),
            ("tau", self.record.tau().is_some()),
        ]
        .iter()
        .filter(|(_, m)| *m)
        .map(|(n, _)| *n)
        .collect();
        format!(
            "Experiment({} samples of {} joints over {:.3} s, q{})",
            t.len(),
            self.record.dof(),
            t[t.len() - 1] - t[0],
            measured
                .iter()
                .map(|n| format!(", {n}"))
                .collect::<String>()
        )
    }
}

/// One `Experiment` or a sequence of them (`what` names the argument), each of `dof` joints.
fn experiment_list<'py>(
    obj: &Bound<'py, PyAny>,
    what: &str,
    dof: usize,
) -> PyResult<Vec<PyRef<'py, PyExperiment>>> {
    let single = obj.cast::<PyExperiment>().is_ok();
    let list: Vec<PyRef<'py, PyExperiment>> = if let Ok(one) = obj.cast::<PyExperiment>() {
        vec![one.borrow()]
    } else {
        let items = obj.try_iter().map_err(|_| {
            PyTypeError::new_err(format!(
                "{what}: expected an Experiment or a list of Experiments, got {}",
                obj.get_type()
                    .name()
                    .map_or_else(|_| "?".into(), |n| n.to_string())
            ))
        })?;
        let mut list = Vec::new();
        for (i, item) in items.enumerate() {
            let item = item?;
            let e = item.cast::<PyExperiment>().map_err(|_| {
                PyTypeError::new_err(format!(
                    "{what}[{i}]: expected an Experiment, got {}",
                    item.get_type()
                        .name()
                        .map_or_else(|_| "?".into(), |n| n.to_string())
                ))
            })?;
            list.push(e.borrow());
        }
        list
    };
    if list.is_empty() {
        return Err(PyValueError::new_err(format!(
            "{what}: expected at least one Experiment, got an empty list"
        )));
    }
    for (i, e) in list.iter().enumerate() {
        if e.record.dof() != dof {
            let name = if single {
                what.to_string()
            } else {
                format!("{what}[{i}]")
            };
            return Err(PyValueError::new_err(format!(
                "{name}: {} joints, expected {dof} like the model",
                e.record.dof()
            )));
        }
    }
    Ok(list)
}

/// A least-squares estimate of the base parameters.
#[pyclass(module = "zerog", name = "Estimate", frozen, get_all)]
pub struct PyEstimate {
    /// The base parameter values, in the order of `Identification.expressions`.
    values: Py<PyArray1<f64>>,
    /// Their standard deviations.
    standard_deviation: Py<PyArray1<f64>>,
    /// `%σ`: 100 σ / |value|.
    relative_std_percent: Py<PyArray1<f64>>,
    /// The full parameter vector (13 per link, then drive terms) with these base values and
    /// the dependent parameters zero: it predicts the same torques.
    full_vector: Py<PyArray1<f64>>,
    /// Per joint, the weight its equations had (1 for OLS).
    joint_weights: Py<PyArray1<f64>>,
    /// Per joint, the RMS residual [N m].
    joint_residual_rms: Py<PyArray1<f64>>,
    /// `‖τ − W1 π̂‖ / ‖τ‖`.
    relative_residual: f64,
    /// The condition number of the (weighted) base regressor.
    condition_number: f64,
    kind: &'static str,
}

impl PyEstimate {
    fn new(
        py: Python<'_>,
        kind: &'static str,
        e: &LeastSquaresEstimate,
        id: &Identification,
    ) -> Self {
        Self {
            values: array(py, &e.values),
            standard_deviation: array(py, &e.standard_deviation),
            relative_std_percent: array(py, &e.relative_std_percent),
            full_vector: array(py, &e.full_vector(&id.base)),
            joint_weights: array(py, &e.joint_weights),
            joint_residual_rms: array(py, &e.joint_residual_rms),
            relative_residual: e.relative_residual,
            condition_number: e.condition_number,
            kind,
        }
    }
}

#[pymethods]
impl PyEstimate {
    fn __repr__(&self, py: Python<'_>) -> String {
        format!(
            "Estimate({}: {} base parameters, relative residual {:.4}, cond {:.1})",
            self.kind,
            self.values.bind(py).len(),
            self.relative_residual,
            self.condition_number
        )
    }
}

/// A physically consistent estimate: a complete model the controllers take directly.
#[pyclass(module = "zerog", name = "ConsistentEstimate", frozen, get_all)]
pub struct PyConsistentEstimate {
    /// The prior model with the estimated inertias, armatures, friction and torque offsets:
    /// it predicts the torques of `parameters` (unless `not_in_model` names some).
    model: Py<PyModel>,
    /// Every estimated parameter (13 per link, then drive terms).
    parameters: Py<PyArray1<f64>>,
    /// Names of the estimated parameters `model` cannot hold (coupled drives); empty for
    /// the layouts `identify` builds.
    not_in_model: Vec<String>,
    /// Per link, the smallest eigenvalue of its pseudo-inertia (>= 0).
    smallest_pseudo_inertia_eigenvalue: Py<PyArray1<f64>>,
    /// `‖τ − W x‖ / ‖τ‖`.
    relative_residual: f64,
    /// `‖τ − W x‖ / ‖τ‖` of the same fit without the constraints (OLS with the prior's
    /// pull): what the constraints are measured against.
    unconstrained_relative_residual: f64,
    /// How the solver ended: `"converged"`, `"iteration_limit"` or `"stalled"` (the model is
    /// physically consistent in every case; only `"converged"` certifies the gap, and the
    /// others warn).
    status: &'static str,
    /// Iterations of the interior-point solver (one Newton system each).
    newton_steps: usize,
    /// The duality gap reached (objective minus a proven lower bound on the optimum),
    /// relative to the unconstrained fit's objective (floored at 1e-8 ‖τ‖²).
    relative_gap: f64,
}

#[pymethods]
impl PyConsistentEstimate {
    fn __repr__(&self) -> String {
        format!(
            "ConsistentEstimate({}: relative residual {:.4} (unconstrained {:.4}), {} Newton steps, gap {:.1e})",
            self.status,
            self.relative_residual,
            self.unconstrained_relative_residual,
            self.newton_steps,
            self.relative_gap
        )
    }
}

/// Torque prediction errors on an experiment.
#[pyclass(module = "zerog", name = "PredictionErrors", frozen, get_all)]
pub struct PyPredictionErrors {
    /// Per joint, the RMS of `τ − W x` [N m].
    joint_rms: Py<PyArray1<f64>>,
    /// Per joint, `‖e_j‖ / ‖τ_j‖`.
    joint_relative: Py<PyArray1<f64>>,
    /// `‖e‖ / ‖τ‖` over all joints.
    global_relative: f64,
    /// Named warnings (`IdentifyWarning`): NaN entries (a zero or absent reference) and a
    /// global relative error beyond the limit.
    warnings: Vec<PyIdentifyWarning>,
}

#[pymethods]
impl PyPredictionErrors {
    fn __repr__(&self) -> String {
        let codes: Vec<&str> = self.warnings.iter().map(|w| w.code).collect();
        format!(
            "PredictionErrors(global relative error {:.4}, warnings {codes:?})",
            self.global_relative
        )
    }
}

/// What `Identification.consistent` takes out of the compiled estimate.
struct ConsistentParts {
    model: Box<dyn AnyModel>,
    parameters: Vec<f64>,
    not_in_model: Vec<String>,
    eigen: Vec<f64>,
    relative_residual: f64,
    unconstrained_relative_residual: f64,
    status: SolverStatus,
    newton_steps: usize,
    relative_gap: f64,
}

/// `(R, r)` of the compressed equations.
type CompressedPair<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<f64>>);

/// One joint's `(measured, predicted)` torques.
type TorquePair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// The processing options shared by `identify` and `Identification.validate`.
fn processing(
    position_filter: Option<(usize, f64)>,
    border: usize,
    decimation: usize,
    decimation_filter_order: usize,
    velocity_threshold: Option<Vec<f64>>,
) -> Processing {
    Processing {
        position_filter,
        border,
        decimation,
        decimation_filter_order,
        velocity_threshold,
        ..Processing::default()
    }
}

/// The base parameters and least-squares estimates of one experiment, and what can be done
/// with them: a physically consistent estimate, validation on held-out experiments.
#[pyclass(module = "zerog", name = "Identification", frozen)]
pub struct PyIdentification {
    model: Box<dyn AnyModel>,
    info: std::sync::Arc<crate::model::ChainInfo>,
    layout: ParameterLayout,
    processing: Processing,
    limits: IdentifyLimits,
    result: Identification,
}

impl PyIdentification {
    /// `parameters` as a full parameter vector of this identification's layout: a model's own
    /// (drive terms zero), an array, `"ols"` / `"wls"`, or by default WLS (OLS when WLS was
    /// not computed).
    fn full_vector(&self, parameters: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<f64>> {
        let n = self.layout.count();
        let Some(parameters) = parameters else {
            let best = self.result.wls.as_ref().unwrap_or(&self.result.ols);
            return Ok(best.full_vector(&self.result.base));
        };
        if let Ok(kind) = parameters.extract::<String>() {
            let estimate = match kind.as_str() {
                "ols" => &self.result.ols,
                "wls" => self.result.wls.as_ref().ok_or_else(|| {
                    PyValueError::new_err("parameters: 'wls' was not computed (a zero residual)")
                })?,
                _ => {
                    return Err(PyValueError::new_err(format!(
                        "parameters: expected 'ols', 'wls', a Model or an array, got {kind:?}"
                    )));
                }
            };
            return Ok(estimate.full_vector(&self.result.base));
        }
        if let Ok(model) = parameters.cast::<PyModel>() {
            let model = model.borrow();
            let inner = same_joints(&*self.model, Some(&*model.inner), "parameters")?;
            let mut x = inner.parameters();
            // The drive columns a model holds (its torque offsets), the others zero.
            x.resize(n, 0.0);
            if self.layout.drive().torque_offsets {
                let standard = self.layout.standard_count();
                x[standard..standard + inner.dof()].copy_from_slice(&inner.torque_offsets());
            }
            return Ok(x);
        }
        let a = input(parameters, "parameters")?;
        if a.shape() != [n] {
            return Err(PyValueError::new_err(format!(
                "parameters: expected shape ({n},), got {}",
                shape_str(a.shape())
            )));
        }
        a.check_finite()?;
        Ok(a.values().to_vec())
    }

    /// The errors of `parameters` on `experiments` processed by `processing`, streamed.
    fn validate_with(
        &self,
        py: Python<'_>,
        experiments: &Bound<'_, PyAny>,
        parameters: Option<&Bound<'_, PyAny>>,
        max_relative_error: Option<f64>,
        processing: &Processing,
    ) -> PyResult<PyPredictionErrors> {
        let limits = IdentifyLimits {
            max_validation_error: max_relative_error.unwrap_or(self.limits.max_validation_error),
            ..self.limits
        };
        limits.check().map_err(identify_error)?;
        let x = self.full_vector(parameters)?;
        let held_out = experiment_list(experiments, "experiments", self.model.dof())?;
        let records: Vec<&ExperimentRecord> = held_out.iter().map(|e| &e.record).collect();
        let (model, layout) = (&*self.model, &self.layout);
        let e = py
            .detach(|| {
                with_compiled!(model, m => validate_experiments(m, layout, &records, processing, &x, &limits))
            })
            .map_err(identify_error)?;
        Ok(PyPredictionErrors {
            joint_rms: array(py, &e.joint_rms),
            joint_relative: array(py, &e.joint_relative),
            global_relative: e.global_relative,
            warnings: warnings(&e.warnings),
        })
    }

    /// `experiment` processed like the identification experiment.
    /// Per joint, the processed measured torques of `experiment` and those `x` predicts,
    /// streamed (no `W` in memory).
    fn predicted(
        &self,
        py: Python<'_>,
        experiment: &PyExperiment,
        x: &[f64],
    ) -> PyResult<Vec<zerog_identify::JointPrediction>> {
        let dof = self.model.dof();
        if experiment.record.dof() != dof {
            return Err(PyValueError::new_err(format!(
                "experiment: {} joints, expected {dof}",
                experiment.record.dof()
            )));
        }
        let (model, layout, processing) = (&*self.model, &self.layout, &self.processing);
        let record = &experiment.record;
        py.detach(|| with_compiled!(model, m => predict_torques(m, layout, record, processing, x)))
            .map_err(identify_error)
    }
}

#[pymethods]
impl PyIdentification {
    /// The numeric rank: the number of base parameters.
    #[getter]
    fn rank(&self) -> usize {
        self.result.base.rank()
    }

    /// Named warnings (`IdentifyWarning`, each with a stable `code`) about the data or the
    /// estimate; empty when nothing is doubtful.
    #[getter]
    fn warnings(&self) -> Vec<PyIdentifyWarning> {
        warnings(&self.result.warnings)
    }

    /// The limits behind the warnings: `max_condition`, `min_rows_per_parameter`,
    /// `max_relative_residual`, `max_validation_error`.
    #[getter]
    fn limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("max_condition", self.limits.max_condition)?;
        d.set_item("min_rows_per_parameter", self.limits.min_rows_per_parameter)?;
        d.set_item("max_relative_residual", self.limits.max_relative_residual)?;
        d.set_item("max_validation_error", self.limits.max_validation_error)?;
        Ok(d)
    }

    /// Each base parameter as an expression in the standard ones, e.g.
    /// `"Izz1 + 1.0*Ia1 + 1.0*Iyy2"`.
    #[getter]
    fn expressions(&self) -> Vec<String> {
        self.result.base.expressions()
    }

    /// The names of the full parameter vector's entries (`m1, mx1, …, fv6`, drive terms).
    #[getter]
    fn parameter_names(&self) -> Vec<String> {
        self.layout.names()
    }

    /// Columns (0-based, full vector) chosen as independent.
    #[getter]
    fn independent(&self) -> Vec<usize> {
        self.result.base.independent().to_vec()
    }

    /// Columns that are combinations of the independent ones.
    #[getter]
    fn dependent(&self) -> Vec<usize> {
        self.result.base.dependent().to_vec()
    }

    /// Columns the experiment does not excite at all.
    #[getter]
    fn unexcited(&self) -> Vec<usize> {
        self.result.base.unexcited().to_vec()
    }

    /// Equations (rows of W) after processing.
    #[getter]
    fn rows(&self) -> usize {
        self.result.equations.rows()
    }

    /// The equations compressed by QR: `(R, r)` with `‖W x − τ‖² = ‖R x − r‖² + c` for every
    /// full parameter vector `x` (`c` the part of `τ` no `x` reaches), `R` of shape
    /// `(k, n)`, `k <= n + 1`: the data term of every estimate, whatever the number of samples.
    fn compressed<'py>(&self, py: Python<'py>) -> PyResult<CompressedPair<'py>> {
        let c = self.result.equations.combined(None);
        let n = self.layout.count();
        let rows: Vec<Vec<f64>> = (0..c.nrows())
            .map(|i| (0..n).map(|j| c[(i, j)]).collect())
            .collect();
        let rhs: Vec<f64> = (0..c.nrows()).map(|i| c[(i, n)]).collect();
        Ok((PyArray2::from_vec2(py, &rows)?, PyArray1::from_vec(py, rhs)))
    }

    /// Ordinary least squares (through QR).
    #[getter]
    fn ols(&self, py: Python<'_>) -> PyEstimate {
        PyEstimate::new(py, "ols", &self.result.ols, &self.result)
    }

    /// Weighted least squares with per-joint weights from the OLS residual variance; `None`
    /// when a joint's residual is zero.
    #[getter]
    fn wls(&self, py: Python<'_>) -> Option<PyEstimate> {
        self.result
            .wls
            .as_ref()
            .map(|e| PyEstimate::new(py, "wls", e, &self.result))
    }

    /// The physically consistent estimate: every link's pseudo-inertia PSD, armature and
    /// friction >= 0, pulled toward `prior`'s parameters by `prior_weight` (default: the model
    /// this identification was made with). The solver stops when its duality gap is below
    /// `relative_gap` times the unconstrained fit's objective, or after `max_newton_steps`
    /// iterations; short of the gap it still returns its (consistent) iterate, with `status`
    /// saying why and a `RuntimeWarning`.
    #[pyo3(signature = (prior=None, *, prior_weight=1e-6, relative_gap=1e-6, max_newton_steps=100))]
    fn consistent(
        &self,
        py: Python<'_>,
        prior: Option<PyRef<'_, PyModel>>,
        prior_weight: f64,
        relative_gap: f64,
        max_newton_steps: i64,
    ) -> PyResult<PyConsistentEstimate> {
        guard(|| {
            let prior_model =
                same_joints(&*self.model, prior.as_ref().map(|p| &*p.inner), "prior")?;
            let info = prior.as_ref().map_or(&self.info, |p| &p.info).clone();
            let options = ConsistentOptions {
                prior_weight,
                relative_gap,
                max_newton_steps: count(max_newton_steps, "max_newton_steps")?,
            };
            let equations = &self.result.equations;
            let estimated = py
                .detach(|| {
                    with_compiled!(prior_model, m => physically_consistent_estimate(m, equations, &options)
                        .map(|e| ConsistentParts {
                            model: Box::new(e.model),
                            parameters: e.parameters,
                            not_in_model: e.not_in_model,
                            eigen: e.smallest_pseudo_inertia_eigenvalue,
                            relative_residual: e.relative_residual,
                            unconstrained_relative_residual: e.unconstrained_relative_residual,
                            status: e.status,
                            newton_steps: e.newton_steps,
                            relative_gap: e.relative_gap,
                        }))
                })
                .map_err(identify_error)?;
            if estimated.status != SolverStatus::Converged {
                PyErr::warn(
                    py,
                    &py.get_type::<pyo3::exceptions::PyRuntimeWarning>(),
                    &std::ffi::CString::new(format!(
                        "physically consistent estimate: {} after {} Newton steps with the gap at {:.2e} of the unconstrained objective (tolerance {relative_gap:.1e}); the model is physically consistent but not certified optimal",
                        estimated.status.name(),
                        estimated.newton_steps,
                        estimated.relative_gap
                    ))?,
                    1,
                )?;
            }
            Ok(PyConsistentEstimate {
                model: Py::new(
                    py,
                    PyModel {
                        inner: estimated.model,
                        info,
                    },
                )?,
                parameters: array(py, &estimated.parameters),
                not_in_model: estimated.not_in_model,
                smallest_pseudo_inertia_eigenvalue: array(py, &estimated.eigen),
                relative_residual: estimated.relative_residual,
                unconstrained_relative_residual: estimated.unconstrained_relative_residual,
                status: estimated.status.name(),
                newton_steps: estimated.newton_steps,
                relative_gap: estimated.relative_gap,
            })
        })
    }

    /// A model with the least-squares estimate written into `prior` (default: the model this
    /// identification was made with): the base values on the independent parameters, the
    /// dependent ones zero. It predicts the estimate's torques exactly, but it need not be
    /// physically consistent (use `consistent` for that).
    #[pyo3(signature = (estimate=None, prior=None))]
    fn model(
        &self,
        estimate: Option<&Bound<'_, PyAny>>,
        prior: Option<PyRef<'_, PyModel>>,
    ) -> PyResult<PyModel> {
        guard(|| {
            let x = self.full_vector(estimate)?;
            let standard = self.layout.standard_count();
            let mut inner =
                same_joints(&*self.model, prior.as_ref().map(|p| &*p.inner), "prior")?.clone_box();
            let info = prior.as_ref().map_or(&self.info, |p| &p.info).clone();
            inner
                .set_parameters(&x[..standard])
                .map_err(|e| crate::errors::model_error("Identification.model", e))?;
            if self.layout.drive().torque_offsets {
                let dof = inner.dof();
                inner
                    .set_torque_offsets(&x[standard..standard + dof])
                    .map_err(|e| crate::errors::model_error("Identification.model", e))?;
            }
            Ok(PyModel { inner, info })
        })
    }

    /// Prediction errors of `parameters` ("ols", "wls", a Model, or a full parameter vector)
    /// on `experiments` (held-out data: one Experiment or a list, their errors pooled per
    /// joint), against the measured torque at every sample whatever the training's
    /// decimation and velocity threshold: the position filter (and its border) is applied
    /// only where derivatives need it; `validate_processed` gives the errors on equations
    /// processed exactly like the training ones. A relative error against an all-zero torque
    /// is NaN (undefined) with a warning; a global relative error above `max_relative_error`
    /// (default: this identification's `limits["max_validation_error"]`) carries the warning
    /// `"validation_error_high"`.
    #[pyo3(signature = (experiments, parameters=None, *, max_relative_error=None))]
    fn validate(
        &self,
        py: Python<'_>,
        experiments: &Bound<'_, PyAny>,
        parameters: Option<&Bound<'_, PyAny>>,
        max_relative_error: Option<f64>,
    ) -> PyResult<PyPredictionErrors> {
        guard(|| {
            let processing = self.processing.for_validation();
            self.validate_with(py, experiments, parameters, max_relative_error, &processing)
        })
    }

    /// As `validate`, with the held-out experiments processed exactly like the training ones
    /// (its decimation and velocity-threshold row removal too): the errors on the kind of
    /// equations the estimate was fitted to, which move with those options.
    #[pyo3(signature = (experiments, parameters=None, *, max_relative_error=None))]
    fn validate_processed(
        &self,
        py: Python<'_>,
        experiments: &Bound<'_, PyAny>,
        parameters: Option<&Bound<'_, PyAny>>,
        max_relative_error: Option<f64>,
    ) -> PyResult<PyPredictionErrors> {
        guard(|| {
            let processing = self.processing.clone();
            self.validate_with(py, experiments, parameters, max_relative_error, &processing)
        })
    }

    /// The processed torques of `experiment` and those `parameters` predict, per joint:
    /// a list of `(measured, predicted)` arrays (a joint's rows may be fewer than the
    /// samples where slow rows were removed).
    #[pyo3(signature = (experiment, parameters=None))]
    fn predict<'py>(
        &self,
        py: Python<'py>,
        experiment: PyRef<'_, PyExperiment>,
        parameters: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Vec<TorquePair<'py>>> {
        guard(|| {
            let x = self.full_vector(parameters)?;
            Ok(self
                .predicted(py, &experiment, &x)?
                .into_iter()
                .map(|joint| {
                    (
                        PyArray1::from_vec(py, joint.measured),
                        PyArray1::from_vec(py, joint.predicted),
                    )
                })
                .collect())
        })
    }

    fn __repr__(&self) -> String {
        let wls = self.result.wls.as_ref().map_or(String::new(), |w| {
            format!(", WLS residual {:.4}", w.relative_residual)
        });
        let codes: Vec<&str> = self
            .result
            .warnings
            .iter()
            .map(|w| w.code.as_str())
            .collect();
        format!(
            "Identification({} base parameters of {}, {} equations, OLS residual {:.4}{wls}, warnings {codes:?})",
            self.result.base.rank(),
            self.layout.count(),
            self.result.equations.rows(),
            self.result.ols.relative_residual
        )
    }
}

/// Identifies the base parameters of `model`'s arm from `experiment`, one Experiment or a
/// list of them (several files of one arm: each processed on its own, filters and
/// differences never running across the boundary between two, then their equations
/// stacked): processing (optional zero-phase position filter on `q` and on the measured `qd`,
/// `qdd`, which are used wherever given, the missing ones central differences; border
/// trimming; decimation with parallel filtering of `W` and `tau`; per-joint removal of rows
/// slower than `velocity_threshold`), streamed in chunks so `W` is never held in memory,
/// base parameters by column-pivoted QR, OLS and WLS. With `check_excitation` the experiment must excite every structural base
/// parameter. Torques all zero or all constant are refused; the limits (`None`: the
/// documented defaults) set when `Identification.warnings` flags the result.
#[pyfunction]
#[pyo3(signature = (model, experiment, *, position_filter=None, border=0, decimation=1,
    decimation_filter_order=8, velocity_threshold=None, rank_tolerance=None,
    torque_offsets=false, check_excitation=true, max_condition=None,
    min_rows_per_parameter=None, max_relative_residual=None, max_validation_error=None))]
#[allow(clippy::too_many_arguments)] // the keyword options of one Python function
pub(crate) fn identify(
    py: Python<'_>,
    model: PyRef<'_, PyModel>,
    experiment: &Bound<'_, PyAny>,
    position_filter: Option<(i64, f64)>,
    border: i64,
    decimation: i64,
    decimation_filter_order: i64,
    velocity_threshold: Option<Vec<f64>>,
    rank_tolerance: Option<f64>,
    torque_offsets: bool,
    check_excitation: bool,
    max_condition: Option<f64>,
    min_rows_per_parameter: Option<f64>,
    max_relative_residual: Option<f64>,
    max_validation_error: Option<f64>,
) -> PyResult<PyIdentification> {
    guard(|| {
        let default = IdentifyLimits::default();
        let limits = IdentifyLimits {
            max_condition: max_condition.unwrap_or(default.max_condition),
            min_rows_per_parameter: min_rows_per_parameter
                .unwrap_or(default.min_rows_per_parameter),
            max_relative_residual: max_relative_residual.unwrap_or(default.max_relative_residual),
            max_validation_error: max_validation_error.unwrap_or(default.max_validation_error),
        };
        limits.check().map_err(identify_error)?;
        let dof = model.inner.dof();
        let experiments = experiment_list(experiment, "experiment", dof)?;
        let drive = DriveTerms {
            torque_offsets,
            ..DriveTerms::none()
        };
        let layout = ParameterLayout::new(dof, drive).map_err(identify_error)?;
        let mut base = BaseParameterOptions::default();
        if let Some(t) = rank_tolerance {
            base.relative_tolerance = t;
        }
        let position_filter = match position_filter {
            Some((order, cutoff)) => Some((count(order, "position_filter order")?, cutoff)),
            None => None,
        };
        let options = IdentificationOptions {
            processing: processing(
                position_filter,
                count(border, "border")?,
                count(decimation, "decimation")?,
                count(decimation_filter_order, "decimation_filter_order")?,
                velocity_threshold,
            ),
            base,
            check_excitation,
            limits,
        };
        let inner = &*model.inner;
        let records: Vec<&ExperimentRecord> = experiments.iter().map(|e| &e.record).collect();
        let result = py
            .detach(|| {
                with_compiled!(inner, m => zerog_identify::identify_experiments(m, &layout, &records, &options))
            })
            .map_err(identify_error)?;
        Ok(PyIdentification {
            model: model.inner.clone_box(),
            info: model.info.clone(),
            layout,
            processing: options.processing,
            limits,
            result,
        })
    })
}

/// The physical consistency of `model`: per body the pseudo-inertia eigenvalues (ascending),
/// joints with a negative drive parameter, and the smallest eigenvalue of M(q) over random
/// configurations within the limits.
#[pyfunction]
#[pyo3(name = "physical_consistency", signature = (model, configurations=1000, seed=0, tolerance=1e-9))]
pub(crate) fn physical_consistency_report<'py>(
    py: Python<'py>,
    model: PyRef<'_, PyModel>,
    configurations: i64,
    seed: i64,
    tolerance: f64,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let configurations = count(configurations, "configurations")?;
        let seed = count(seed, "seed")? as u64;
        let inner = &*model.inner;
        let report =
            py.detach(|| with_compiled!(inner, m => physical_consistency(m, configurations, seed)));
        let d = PyDict::new(py);
        let eigen: Vec<Vec<f64>> = report
            .pseudo_inertia_eigenvalues
            .iter()
            .map(|e| e.to_vec())
            .collect();
        d.set_item(
            "pseudo_inertia_eigenvalues",
            PyArray2::from_vec2(py, &eigen)?,
        )?;
        d.set_item("negative_drive", report.negative_drive.clone())?;
        d.set_item(
            "smallest_mass_matrix_eigenvalue",
            report.smallest_mass_matrix_eigenvalue,
        )?;
        d.set_item("configurations", report.configurations)?;
        d.set_item("consistent", report.is_consistent(tolerance))?;
        Ok(d)
    })
}

/// An excitation trajectory (eq. 10, corrected) and how well it conditions the base
/// regressor.
#[pyclass(module = "zerog", name = "ExcitationDesign", frozen, get_all)]
pub struct PyExcitationDesign {
    /// `w_f` [rad/s]; the trajectory repeats every `2π/w_f`.
    fundamental: f64,
    /// `(dof, H)` cosine velocity amplitudes [rad/s].
    a: Py<PyArray2<f64>>,
    /// `(dof, H)` sine velocity amplitudes [rad/s].
    b: Py<PyArray2<f64>>,
    /// `q_i0` [rad].
    offset: Py<PyArray1<f64>>,
    /// `cond(W1)` at the result.
    condition: f64,
    /// The same with unit-norm columns.
    normalised_condition: f64,
    /// `(raw, normalised)` at the start.
    start_condition: (f64, f64),
    /// Per iteration: `iteration, condition, normalised_condition, violation, step,
    /// accepted, seconds`, each an array.
    history: Py<PyDict>,
    /// Largest limit violation on a grid ten times finer than the optimiser's, relative to
    /// the limit (<= 0: feasible).
    fine_grid_violation: f64,
    /// Wall time [s].
    seconds: f64,
}

#[pymethods]
impl PyExcitationDesign {
    /// The trajectory as a reference for the controllers.
    fn reference(&self, py: Python<'_>) -> PyResult<Py<PyFourierTrajectory>> {
        guard(|| {
            let init = fourier(
                self.fundamental,
                self.offset.bind(py).as_any(),
                self.a.bind(py).as_any(),
                self.b.bind(py).as_any(),
                false,
            )?;
            Py::new(py, init)
        })
    }

    /// One period `2π/w_f` [s].
    #[getter]
    fn period(&self) -> f64 {
        std::f64::consts::TAU / self.fundamental
    }

    fn __repr__(&self) -> String {
        format!(
            "ExcitationDesign(w_f {} rad/s, cond {:.1} (normalised {:.1}) from {:.1}, fine-grid violation {:.2e}, {:.1} s)",
            self.fundamental,
            self.condition,
            self.normalised_condition,
            self.start_condition.0,
            self.fine_grid_violation,
            self.seconds
        )
    }
}

/// Limits from Python: "paper" (6 joints), "model" (the URDF's position and velocity limits
/// with the paper's accelerations), or a dict with `position` (dof, 2), `velocity`,
/// `acceleration` and optionally `start` (dof,).
fn limits_from_python(
    limits: Option<&Bound<'_, PyAny>>,
    model: &dyn AnyModel,
) -> PyResult<ExcitationLimits> {
    let dof = model.dof();
    let paper = ExcitationLimits::paper();
    let from_model = || {
        if dof > paper.acceleration.len() {
            return Err(PyValueError::new_err(format!(
                "limits: 'model' takes the paper's 6 acceleration limits; give a dict with 'acceleration' for {dof} joints"
            )));
        }
        with_compiled!(model, m => ExcitationLimits::from_model(m, &paper.acceleration[..dof]))
            .map_err(identify_error)
    };
    let Some(limits) = limits else {
        return if dof == 6 { Ok(paper) } else { from_model() };
    };
    if let Ok(name) = limits.extract::<String>() {
        return match name.as_str() {
            "paper" if dof == 6 => Ok(paper),
            "paper" => Err(PyValueError::new_err(format!(
                "limits: 'paper' is for 6 joints, the model has {dof}"
            ))),
            "model" => from_model(),
            _ => Err(PyValueError::new_err(format!(
                "limits: expected 'paper', 'model' or a dict, got {name:?}"
            ))),
        };
    }
    let dict = limits.cast::<PyDict>().map_err(|_| {
        PyTypeError::new_err("limits: expected 'paper', 'model' or a dict of arrays")
    })?;
    let get = |key: &'static str, required: bool| -> PyResult<Option<Vec<f64>>> {
        let Some(v) = dict.get_item(key)? else {
            return if required {
                Err(PyValueError::new_err(format!(
                    "limits: missing key '{key}'"
                )))
            } else {
                Ok(None)
            };
        };
        let a = input(&v, key)?;
        let expected: &[usize] = if key == "position" { &[dof, 2] } else { &[dof] };
        if a.shape() != expected {
            return Err(PyValueError::new_err(format!(
                "limits[{key:?}]: expected shape {}, got {}",
                shape_str(expected),
                shape_str(a.shape())
            )));
        }
        Ok(Some(a.values().to_vec()))
    };
    for key in dict.keys() {
        let key: String = key.extract()?;
        if !["position", "velocity", "acceleration", "start"].contains(&key.as_str()) {
            return Err(PyValueError::new_err(format!(
                "limits: unknown key '{key}' (expected position, velocity, acceleration, start)"
            )));
        }
    }
    let position = get("position", true)?.expect("required");
    let position: Vec<(f64, f64)> = position.chunks(2).map(|p| (p[0], p[1])).collect();
    let start = get("start", false)?.unwrap_or_else(|| {
        position
            .iter()
            .map(|(low, high)| 0.5 * (low + high))
            .collect()
    });
    Ok(ExcitationLimits {
        position,
        velocity: get("velocity", true)?.expect("required"),
        acceleration: get("acceleration", true)?.expect("required"),
        start,
    })
}

/// The excitation limits `design_excitation` would use for `limits` (same forms): a dict of
/// `position` (dof, 2), `velocity`, `acceleration` and `start` (dof,).
#[pyfunction]
#[pyo3(signature = (model, limits=None))]
pub(crate) fn excitation_limits<'py>(
    py: Python<'py>,
    model: PyRef<'_, PyModel>,
    limits: Option<&Bound<'_, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let l = limits_from_python(limits, &*model.inner)?;
        let d = PyDict::new(py);
        let position: Vec<Vec<f64>> = l.position.iter().map(|(a, b)| vec![*a, *b]).collect();
        d.set_item("position", PyArray2::from_vec2(py, &position)?)?;
        d.set_item("velocity", PyArray1::from_slice(py, &l.velocity))?;
        d.set_item("acceleration", PyArray1::from_slice(py, &l.acceleration))?;
        d.set_item("start", PyArray1::from_slice(py, &l.start))?;
        Ok(d)
    })
}

fn objective(name: &str) -> PyResult<ConditionObjective> {
    match name {
        "raw" => Ok(ConditionObjective::Raw),
        "normalised" | "normalized" => Ok(ConditionObjective::Normalised),
        _ => Err(PyValueError::new_err(format!(
            "objective: expected 'raw' or 'normalised', got {name:?}"
        ))),
    }
}

/// Designs an excitation trajectory for `model`: a random feasible start (from `seed`), then
/// the sequential convex optimiser minimising `cond(W1)` under the position, velocity and
/// acceleration limits on a grid of `grid_points` per period, with the boundary conditions
/// `q(0) = start`, `q̇(0) = q̈(0) = 0`. `verbose` prints one line per iteration to stderr;
/// `max_iterations=0` returns the random feasible start itself (a held-out trajectory).
#[pyfunction]
#[pyo3(name = "design_excitation", signature = (model, *, fundamental=0.5, harmonics=5, limits=None, grid_points=100,
    margin=0.01, max_iterations=150, step_bound=10.0, objective="raw", seed=0, verbose=false))]
#[allow(clippy::too_many_arguments)] // the keyword options of one Python function
pub(crate) fn design_excitation_trajectory(
    py: Python<'_>,
    model: PyRef<'_, PyModel>,
    fundamental: f64,
    harmonics: i64,
    limits: Option<&Bound<'_, PyAny>>,
    grid_points: i64,
    margin: f64,
    max_iterations: i64,
    step_bound: f64,
    objective: &str,
    seed: i64,
    verbose: bool,
) -> PyResult<PyExcitationDesign> {
    guard(|| {
        let (harmonics, grid_points) = (
            count(harmonics, "harmonics")?,
            count(grid_points, "grid_points")?,
        );
        // The controllers' Fourier reference has a fixed number of harmonic slots: a design
        // with more could not be run (`reference()` would refuse it), so it is refused here.
        if !(2..=MAX_HARMONICS).contains(&harmonics) {
            return Err(IdentifyError::new_err(format!(
                "harmonics is {harmonics}, expected 2 to {MAX_HARMONICS}: the controllers' Fourier reference holds at most {MAX_HARMONICS} harmonics (zerog.MAX_HARMONICS)"
            )));
        }
        let max_iterations = count(max_iterations, "max_iterations")?;
        let seed = count(seed, "seed")? as u64;
        let limits = limits_from_python(limits, &*model.inner)?;
        let options = ExcitationOptions {
            fundamental,
            harmonics,
            grid_points,
            margin,
            max_iterations,
            step_bound,
            objective: self::objective(objective)?,
            ..ExcitationOptions::default()
        };
        let inner = &*model.inner;
        let mut interrupt = None;
        let design = py
            .detach(|| {
                with_compiled!(inner, m => design(m, &limits, &options, seed, verbose, &mut interrupt))
            })
            .map_err(identify_error)?;
        // Ctrl-C (or any signal handler's exception) stopped the optimiser: raised as Python
        // would have raised it.
        if let Some(e) = interrupt {
            return Err(e);
        }
        let t = &design.trajectory;
        let history = PyDict::new(py);
        let h = &design.history;
        let column = |f: fn(&zerog_identify::ExcitationProgress) -> f64| -> Vec<f64> {
            h.iter().map(f).collect()
        };
        history.set_item(
            "iteration",
            h.iter().map(|p| p.iteration).collect::<Vec<_>>(),
        )?;
        history.set_item("condition", array(py, &column(|p| p.condition)))?;
        history.set_item(
            "normalised_condition",
            array(py, &column(|p| p.normalised_condition)),
        )?;
        history.set_item("violation", array(py, &column(|p| p.violation)))?;
        history.set_item("step", array(py, &column(|p| p.step)))?;
        history.set_item("accepted", h.iter().map(|p| p.accepted).collect::<Vec<_>>())?;
        history.set_item("seconds", array(py, &column(|p| p.seconds)))?;
        Ok(PyExcitationDesign {
            fundamental: t.fundamental,
            a: PyArray2::from_vec2(py, &t.a)?.unbind(),
            b: PyArray2::from_vec2(py, &t.b)?.unbind(),
            offset: array(py, &t.offset),
            condition: design.condition.0,
            normalised_condition: design.condition.1,
            start_condition: design.start_condition,
            history: history.unbind(),
            fine_grid_violation: design.fine_grid_violation,
            seconds: design.seconds,
        })
    })
}

/// The structural base parameters, a random feasible start, then the optimiser (with no
/// iterations, the start as it is). After every iteration Python's signal handlers run (the
/// design runs without the GIL, so Ctrl-C would otherwise wait for its end); the first
/// exception they raise stops the optimiser and is left in `interrupt`.
fn design<const N: usize>(
    model: &Model<f64, N>,
    limits: &ExcitationLimits,
    options: &ExcitationOptions,
    seed: u64,
    verbose: bool,
    interrupt: &mut Option<PyErr>,
) -> Result<zerog_identify::ExcitationDesign, RustIdentifyError> {
    let layout = ParameterLayout::new(N, DriveTerms::none())?;
    // As in `identify`: twice as many random states as columns excite every combination.
    let samples = 2 * layout.count().div_ceil(N) + 50;
    let base =
        structural_base_parameters(model, &layout, samples, 1, BaseParameterOptions::default())?;
    let start = random_feasible_coefficients(limits, options, &mut SplitMix64::new(seed))?;
    // `verbose` is the Python function's own promise (a line per iteration on stderr); the
    // library reports progress through the callback and prints nothing itself.
    let mut report = |p: &zerog_identify::ExcitationProgress| {
        if verbose {
            eprintln!("{p}");
        }
        match Python::attach(|py| py.check_signals()) {
            Ok(()) => std::ops::ControlFlow::Continue(()),
            Err(e) => {
                *interrupt = Some(e);
                std::ops::ControlFlow::Break(())
            }
        }
    };
    design_excitation_with_control(model, &layout, &base, limits, &start, options, &mut report)
}
