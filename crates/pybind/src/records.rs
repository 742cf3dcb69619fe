//! Experiment records from Python: reading an MCAP (or CSV) record into numpy arrays, writing
//! one from arrays, and a step-by-step `RecordWriter` for loops that run in Python.
//!
//! A record crosses the boundary as a plain dict (`metadata`, `truncated`, `damaged`, `damage`,
//! and per channel a dict of arrays, or None); the pure-Python `zerog.Record` wraps it.

use std::path::{Path, PathBuf};

use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use zerog_record::{
    CommandLog, ControllerStatus, Fault, JointState, JointStateLog, ReadOptions, Record,
    RecordWriter, Reference, ReferenceLog, RunMetadata, StatusLog, WriterOptions,
};

use crate::arrays::{input, shape_str};
use crate::errors::{guard, record_error};

/// Seconds (finite, ≥ 0) to whole nanoseconds.
fn nanoseconds(t: f64, what: &str) -> PyResult<u64> {
    if (0.0..1.8e10).contains(&t) {
        Ok((t * 1e9).round() as u64)
    } else {
        Err(PyValueError::new_err(format!(
            "{what}: expected a finite time >= 0 [s], got {t}"
        )))
    }
}

/// A path as Python's convention has it: `str`, `bytes` or an `os.PathLike` of either.
pub(crate) fn record_path(path: &Bound<'_, PyAny>) -> PyResult<PathBuf> {
    let py = path.py();
    let fspath = py
        .import("os")?
        .call_method1("fspath", (path,))
        .map_err(|_| {
            PyTypeError::new_err(format!(
                "path: expected a str, bytes or os.PathLike, got {}",
                path.get_type()
                    .name()
                    .map(|n| n.to_string())
                    .unwrap_or_default()
            ))
        })?;
    if let Ok(bytes) = fspath.cast::<pyo3::types::PyBytes>() {
        #[cfg(unix)]
        {
            use std::os::unix::ffi::OsStrExt;
            return Ok(Path::new(std::ffi::OsStr::from_bytes(bytes.as_bytes())).to_path_buf());
        }
        #[cfg(not(unix))]
        {
            let text = std::str::from_utf8(bytes.as_bytes())
                .map_err(|_| PyValueError::new_err("path: bytes that are not UTF-8"))?;
            return Ok(PathBuf::from(text));
        }
    }
    fspath.extract::<PathBuf>()
}

/// Reads a run record (MCAP, or CSV for a `.csv` path) without holding the GIL, keeping the
/// damage of a damaged MCAP file in the record when `accept_gaps`.
pub(crate) fn read_run_file(py: Python<'_>, path: &Path, accept_gaps: bool) -> PyResult<Record> {
    let is_csv = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
    py.detach(|| {
        if is_csv {
            zerog_record::read_csv(path)
        } else {
            zerog_record::read_record_with(path, &ReadOptions { accept_gaps })
        }
    })
    .map_err(record_error)
}

/// What `Experiment.from_record` does with a record that lost data: refuses a damaged one
/// unless `accept_gaps` (then warns what was lost), and warns that a truncated one is its
/// complete part only.
pub(crate) fn check_gaps(
    py: Python<'_>,
    path: &Path,
    record: &Record,
    accept_gaps: bool,
) -> PyResult<()> {
    let name = path.display().to_string();
    let js = &record.joint_state;
    let read = match (js.time_ns.first(), js.time_ns.last()) {
        (Some(a), Some(b)) => format!(
            "{} samples, t = {:.6} .. {:.6} s",
            js.time_ns.len(),
            *a as f64 * 1e-9,
            *b as f64 * 1e-9
        ),
        _ => "no samples".into(),
    };
    let warn = |message: String| {
        let message =
            std::ffi::CString::new(message.replace('\0', " ")).expect("no NUL left in the message");
        PyErr::warn(
            py,
            &py.get_type::<pyo3::exceptions::PyUserWarning>(),
            &message,
            2,
        )
    };
    if record.is_damaged() {
        let damage = zerog_record::describe_damage(&record.damage);
        if !accept_gaps {
            return Err(crate::errors::RecordError::new_err(format!(
                "{name:?} is a damaged record, refused: {damage}. What could be read ({read}) is \
                 used with Experiment.from_record(path, accept_gaps=True)"
            )));
        }
        warn(format!(
            "{name:?} is a damaged record; identifying from what could be read ({read}): {damage}"
        ))?;
    }
    if record.truncated {
        warn(format!(
            "{name:?} was cut short (truncated): identifying from its complete part ({read})"
        ))?;
    }
    Ok(())
}

fn json<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyModule>> {
    py.import("json")
}

/// Metadata from a dict: the keys of `RunMetadata` (robot and joint_names required; the
/// rest default: no URDF hash, no controller, zerog's version, start time now).
fn metadata_from_dict(dict: &Bound<'_, PyAny>) -> PyResult<RunMetadata> {
    let py = dict.py();
    // A zerog.RunMetadata converts itself.
    let converted;
    let dict = if dict.hasattr("to_dict")? && !dict.is_instance_of::<PyDict>() {
        converted = dict.call_method0("to_dict")?;
        &converted
    } else {
        dict
    };
    let dict = dict
        .cast::<PyDict>()
        .map_err(|_| PyTypeError::new_err("metadata: expected a dict or a zerog.RunMetadata"))?;
    let robot: String = dict
        .get_item("robot")?
        .ok_or_else(|| PyValueError::new_err("metadata: 'robot' is required"))?
        .extract()
        .map_err(|_| PyTypeError::new_err("metadata['robot']: expected a str"))?;
    let joint_names: Vec<String> = dict
        .get_item("joint_names")?
        .ok_or_else(|| PyValueError::new_err("metadata: 'joint_names' is required"))?
        .extract()
        .map_err(|_| PyTypeError::new_err("metadata['joint_names']: expected a list of str"))?;
    let defaults = RunMetadata::new(robot, joint_names);
    let mut value = serde_json::to_value(&defaults).expect("metadata serialises");
    let text: String = json(py)?.call_method1("dumps", (dict,))?.extract()?;
    let given: serde_json::Map<String, serde_json::Value> =
        serde_json::from_str(&text).map_err(|e| PyValueError::new_err(format!("metadata: {e}")))?;
    let known = value.as_object_mut().expect("an object");
    // Optional keys the defaults leave out when serialised.
    known.entry("drives").or_insert(serde_json::Value::Null);
    for (k, v) in given {
        if !known.contains_key(&k) {
            return Err(PyValueError::new_err(format!(
                "metadata: unknown key {k:?}; expected one of {:?}",
                known.keys().collect::<Vec<_>>()
            )));
        }
        if !v.is_null() || k == "urdf_sha256" {
            known.insert(k, v);
        }
    }
    let metadata: RunMetadata = serde_json::from_value(value)
        .map_err(|e| PyValueError::new_err(format!("metadata: {e}")))?;
    if metadata.dof != metadata.joint_names.len() {
        return Err(PyValueError::new_err(format!(
            "metadata: dof {} but {} joint names",
            metadata.dof,
            metadata.joint_names.len()
        )));
    }
    Ok(metadata)
}

fn metadata_to_dict<'py>(py: Python<'py>, m: &RunMetadata) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(m).expect("metadata serialises");
    json(py)?.call_method1("loads", (text,))
}

/// Flat row-major values as a (T, dof) array.
fn matrix<'py>(py: Python<'py>, values: Vec<f64>, dof: usize) -> PyResult<Bound<'py, PyAny>> {
    let rows = values.len() / dof;
    Ok(PyArray1::from_vec(py, values)
        .reshape([rows, dof])?
        .into_any())
}

fn flags<'py>(py: Python<'py>, values: Vec<bool>, dof: usize) -> PyResult<Bound<'py, PyAny>> {
    let rows = values.len() / dof;
    Ok(PyArray1::from_vec(py, values)
        .reshape([rows, dof])?
        .into_any())
}

fn times<'py>(py: Python<'py>, t: Vec<u64>) -> Bound<'py, PyAny> {
    let ns: Vec<i64> = t.into_iter().map(|t| t as i64).collect();
    PyArray1::from_vec(py, ns).into_any()
}

fn record_to_dict<'py>(py: Python<'py>, r: Record) -> PyResult<Bound<'py, PyDict>> {
    let dof = r.dof();
    let d = PyDict::new(py);
    d.set_item("metadata", metadata_to_dict(py, &r.metadata)?)?;
    d.set_item("truncated", r.truncated)?;
    d.set_item("damaged", r.is_damaged())?;
    let damage = PyList::empty(py);
    for span in &r.damage {
        let s = PyDict::new(py);
        s.set_item("reason", &span.reason)?;
        s.set_item("bytes", span.bytes)?;
        s.set_item("start_ns", span.start_ns)?;
        s.set_item("end_ns", span.end_ns)?;
        damage.append(s)?;
    }
    d.set_item("damage", damage)?;
    let js = PyDict::new(py);
    js.set_item("time_ns", times(py, r.joint_state.time_ns))?;
    js.set_item("q", matrix(py, r.joint_state.q, dof)?)?;
    js.set_item("qd", matrix(py, r.joint_state.qd, dof)?)?;
    js.set_item("tau", matrix(py, r.joint_state.tau, dof)?)?;
    d.set_item("joint_state", js)?;
    let reference = match r.reference {
        Some(x) => {
            let c = PyDict::new(py);
            c.set_item("time_ns", times(py, x.time_ns))?;
            c.set_item("q", matrix(py, x.q, dof)?)?;
            c.set_item("qd", matrix(py, x.qd, dof)?)?;
            c.set_item("qdd", matrix(py, x.qdd, dof)?)?;
            Some(c)
        }
        None => None,
    };
    d.set_item("reference", reference)?;
    let command = match r.command {
        Some(x) => {
            let c = PyDict::new(py);
            c.set_item("time_ns", times(py, x.time_ns))?;
            c.set_item("tau", matrix(py, x.tau, dof)?)?;
            c.set_item("feedforward", matrix(py, x.feedforward, dof)?)?;
            c.set_item("feedback", matrix(py, x.feedback, dof)?)?;
            c.set_item("switching", matrix(py, x.switching, dof)?)?;
            c.set_item("saturated", flags(py, x.saturated, dof)?)?;
            c.set_item("rate_limited", flags(py, x.rate_limited, dof)?)?;
            Some(c)
        }
        None => None,
    };
    d.set_item("command", command)?;
    let status = match r.status {
        Some(x) => {
            let c = PyDict::new(py);
            c.set_item("time_ns", times(py, x.time_ns))?;
            let faults = PyList::empty(py);
            let (mut duration, mut period) = (Vec::new(), Vec::new());
            for s in &x.status {
                match &s.fault {
                    Some(f) => {
                        let fd = PyDict::new(py);
                        fd.set_item("kind", &f.kind)?;
                        fd.set_item("joint", f.joint)?;
                        fd.set_item("message", &f.message)?;
                        faults.append(fd)?;
                    }
                    None => faults.append(py.None())?,
                }
                // Seconds, NaN where not measured.
                duration.push(s.step_duration_ns.map_or(f64::NAN, |ns| ns as f64 * 1e-9));
                period.push(s.period_ns.map_or(f64::NAN, |ns| ns as f64 * 1e-9));
            }
            c.set_item("fault", faults)?;
            c.set_item("step_duration", PyArray1::from_vec(py, duration))?;
            c.set_item("period", PyArray1::from_vec(py, period))?;
            Some(c)
        }
        None => None,
    };
    d.set_item("status", status)?;
    Ok(d)
}

/// The channel dict `channel` of `d`, or None.
fn channel<'py>(d: &Bound<'py, PyDict>, key: &str) -> PyResult<Option<Bound<'py, PyDict>>> {
    match d.get_item(key)? {
        None => Ok(None),
        Some(v) if v.is_none() => Ok(None),
        Some(v) => Ok(Some(v.cast_into::<PyDict>().map_err(|_| {
            PyTypeError::new_err(format!(
                "record['{key}']: expected a dict of arrays or None"
            ))
        })?)),
    }
}

/// Reads the `(T, dof)` signal `key` of a channel dict, T fixed by `rows`.
fn signal(
    c: &Bound<'_, PyDict>,
    channel: &'static str,
    key: &'static str,
    rows: usize,
    dof: usize,
) -> PyResult<Vec<f64>> {
    let item = c
        .get_item(key)?
        .ok_or_else(|| PyValueError::new_err(format!("record['{channel}']: '{key}' is missing")))?;
    let a = input(&item, format!("record['{channel}']['{key}']"))?;
    let name = &a.name;
    if a.shape() != [rows, dof] {
        return Err(PyValueError::new_err(format!(
            "{name}: expected shape ({rows}, {dof}), got {}",
            shape_str(a.shape())
        )));
    }
    Ok(a.values().to_vec())
}

fn time_column(c: &Bound<'_, PyDict>, channel: &str) -> PyResult<Vec<u64>> {
    let item = c.get_item("time_ns")?.ok_or_else(|| {
        PyValueError::new_err(format!("record['{channel}']: 'time_ns' is missing"))
    })?;
    let t: Vec<i64> = item.extract().map_err(|_| {
        PyTypeError::new_err(format!(
            "record['{channel}']['time_ns']: expected integers (nanoseconds)"
        ))
    })?;
    t.into_iter()
        .map(|t| {
            u64::try_from(t).map_err(|_| {
                PyValueError::new_err(format!("record['{channel}']['time_ns']: {t} is negative"))
            })
        })
        .collect()
}

fn flag_signal(
    c: &Bound<'_, PyDict>,
    channel: &str,
    key: &str,
    rows: usize,
    dof: usize,
) -> PyResult<Vec<bool>> {
    let item = c
        .get_item(key)?
        .ok_or_else(|| PyValueError::new_err(format!("record['{channel}']: '{key}' is missing")))?;
    let np = item.py().import("numpy")?;
    let a = np.call_method1("asarray", (item, "bool"))?;
    let shape: Vec<usize> = a.getattr("shape")?.extract()?;
    if shape != [rows, dof] {
        return Err(PyValueError::new_err(format!(
            "record['{channel}']['{key}']: expected shape ({rows}, {dof}), got {shape:?}"
        )));
    }
    a.call_method0("ravel")?.extract()
}

fn record_from_dict(d: &Bound<'_, PyAny>) -> PyResult<Record> {
    let d = d
        .cast::<PyDict>()
        .map_err(|_| PyTypeError::new_err("record: expected a dict (zerog.Record.to_dict())"))?;
    let metadata = metadata_from_dict(
        &d.get_item("metadata")?
            .ok_or_else(|| PyValueError::new_err("record: 'metadata' is missing"))?,
    )?;
    let dof = metadata.dof;
    let mut record = Record::new(metadata);
    let js = channel(d, "joint_state")?
        .ok_or_else(|| PyValueError::new_err("record: 'joint_state' is missing"))?;
    let t = time_column(&js, "joint_state")?;
    let n = t.len();
    record.joint_state = JointStateLog {
        q: signal(&js, "joint_state", "q", n, dof)?,
        qd: signal(&js, "joint_state", "qd", n, dof)?,
        tau: signal(&js, "joint_state", "tau", n, dof)?,
        time_ns: t,
    };
    if let Some(c) = channel(d, "reference")? {
        let t = time_column(&c, "reference")?;
        let n = t.len();
        record.reference = Some(ReferenceLog {
            q: signal(&c, "reference", "q", n, dof)?,
            qd: signal(&c, "reference", "qd", n, dof)?,
            qdd: signal(&c, "reference", "qdd", n, dof)?,
            time_ns: t,
        });
    }
    if let Some(c) = channel(d, "command")? {
        let t = time_column(&c, "command")?;
        let n = t.len();
        record.command = Some(CommandLog {
            tau: signal(&c, "command", "tau", n, dof)?,
            feedforward: signal(&c, "command", "feedforward", n, dof)?,
            feedback: signal(&c, "command", "feedback", n, dof)?,
            switching: signal(&c, "command", "switching", n, dof)?,
            saturated: flag_signal(&c, "command", "saturated", n, dof)?,
            rate_limited: flag_signal(&c, "command", "rate_limited", n, dof)?,
            time_ns: t,
        });
    }
    if let Some(c) = channel(d, "status")? {
        let t = time_column(&c, "status")?;
        let faults: Vec<Option<Bound<'_, PyAny>>> = c
            .get_item("fault")?
            .ok_or_else(|| PyValueError::new_err("record['status']: 'fault' is missing"))?
            .extract()?;
        let seconds = |key: &str| -> PyResult<Vec<f64>> {
            c.get_item(key)?
                .ok_or_else(|| {
                    PyValueError::new_err(format!("record['status']: '{key}' is missing"))
                })?
                .extract()
        };
        let (duration, period) = (seconds("step_duration")?, seconds("period")?);
        if faults.len() != t.len() || duration.len() != t.len() || period.len() != t.len() {
            return Err(PyValueError::new_err(format!(
                "record['status']: fault, step_duration and period need {} entries (one per time)",
                t.len()
            )));
        }
        let optional_ns = |s: f64, what: &str| {
            if s.is_nan() {
                Ok(None)
            } else {
                nanoseconds(s, what).map(Some)
            }
        };
        let mut status = Vec::with_capacity(t.len());
        for k in 0..t.len() {
            let fault = match &faults[k] {
                None => None,
                Some(f) => Some(Fault {
                    kind: f.get_item("kind")?.extract()?,
                    joint: f.get_item("joint")?.extract()?,
                    message: f.get_item("message")?.extract()?,
                }),
            };
            status.push(ControllerStatus {
                fault,
                step_duration_ns: optional_ns(duration[k], "record['status']['step_duration']")?,
                period_ns: optional_ns(period[k], "record['status']['period']")?,
            });
        }
        record.status = Some(StatusLog { time_ns: t, status });
    }
    Ok(record)
}

fn writer_options(flush_interval: f64, compress: bool) -> PyResult<WriterOptions> {
    let flush_interval_ns = nanoseconds(flush_interval, "flush_interval")?;
    if flush_interval_ns == 0 {
        return Err(PyValueError::new_err(
            "flush_interval: expected a time > 0 [s]",
        ));
    }
    Ok(WriterOptions {
        flush_interval_ns,
        compress,
        ..WriterOptions::default()
    })
}

/// Reads an MCAP record into a dict of numpy arrays. A damaged file is a RecordError naming
/// every damaged part, unless `accept_gaps`: then the record has them in `damage`.
#[pyfunction]
#[pyo3(signature = (path, *, accept_gaps=false))]
pub fn read_record<'py>(
    py: Python<'py>,
    path: &Bound<'py, PyAny>,
    accept_gaps: bool,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let path = record_path(path)?;
        let options = ReadOptions { accept_gaps };
        let record = py
            .detach(|| zerog_record::read_record_with(&path, &options))
            .map_err(record_error)?;
        record_to_dict(py, record)
    })
}

/// Writes a record dict to an MCAP file. The record is copied out of its arrays with the GIL
/// held, then encoded and written without it, so other Python threads (the next closed-loop
/// run, say) go on while the file is written.
#[pyfunction]
#[pyo3(signature = (path, record, *, flush_interval=1.0, compress=true))]
pub fn write_record(
    path: &Bound<'_, PyAny>,
    record: &Bound<'_, PyAny>,
    flush_interval: f64,
    compress: bool,
) -> PyResult<()> {
    let py = path.py();
    guard(|| {
        let path = record_path(path)?;
        let record = record_from_dict(record)?;
        let options = writer_options(flush_interval, compress)?;
        py.detach(|| {
            record
                .validate()
                .and_then(|_| zerog_record::write_record(&path, &record, &options))
        })
        .map_err(record_error)
    })
}

/// Reads a CSV record table into a dict of numpy arrays.
#[pyfunction]
pub fn read_csv<'py>(py: Python<'py>, path: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let path = record_path(path)?;
        let record = zerog_record::read_csv(&path).map_err(record_error)?;
        record_to_dict(py, record)
    })
}

/// Writes a record dict as a CSV table.
#[pyfunction]
pub fn write_csv(path: &Bound<'_, PyAny>, record: &Bound<'_, PyAny>) -> PyResult<()> {
    guard(|| {
        let path = record_path(path)?;
        let record = record_from_dict(record)?;
        zerog_record::write_csv(&path, &record).map_err(record_error)
    })
}

/// SHA-256 of a URDF text, hex.
#[pyfunction]
pub fn urdf_sha256(text: &str) -> String {
    zerog_record::urdf_sha256(text)
}

/// An MCAP record written step by step from Python.
#[pyclass(module = "zerog", name = "RecordWriter")]
pub struct PyRecordWriter {
    writer: Option<RecordWriter>,
    dof: usize,
}

impl PyRecordWriter {
    fn writer(&mut self) -> PyResult<&mut RecordWriter> {
        self.writer
            .as_mut()
            .ok_or_else(|| PyValueError::new_err("the record writer is closed"))
    }

    /// A (dof,) signal; `None` gives NaN (not recorded).
    fn vector(&self, value: Option<&Bound<'_, PyAny>>, name: &'static str) -> PyResult<Vec<f64>> {
        let Some(value) = value else {
            return Ok(vec![f64::NAN; self.dof]);
        };
        let a = input(value, name)?;
        if a.shape() != [self.dof] {
            return Err(PyValueError::new_err(format!(
                "{name}: expected shape ({},), got {}",
                self.dof,
                shape_str(a.shape())
            )));
        }
        Ok(a.values().to_vec())
    }

    fn flags(&self, value: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<Vec<bool>> {
        let Some(value) = value else {
            return Ok(vec![false; self.dof]);
        };
        let flags: Vec<bool> = value
            .extract()
            .map_err(|_| PyTypeError::new_err(format!("{name}: expected a sequence of bool")))?;
        if flags.len() != self.dof {
            return Err(PyValueError::new_err(format!(
                "{name}: expected {} flags, got {}",
                self.dof,
                flags.len()
            )));
        }
        Ok(flags)
    }
}

#[pymethods]
impl PyRecordWriter {
    /// Creates the file and writes `metadata` (a dict with at least `robot` and `joint_names`).
    /// Every `flush_interval` seconds of record time the data reaches the disk.
    #[new]
    #[pyo3(signature = (path, metadata, *, flush_interval=1.0, compress=true))]
    fn new(
        path: &Bound<'_, PyAny>,
        metadata: &Bound<'_, PyAny>,
        flush_interval: f64,
        compress: bool,
    ) -> PyResult<Self> {
        guard(|| {
            let path = record_path(path)?;
            let metadata = metadata_from_dict(metadata)?;
            let options = writer_options(flush_interval, compress)?;
            let writer = RecordWriter::create(&path, &metadata, &options).map_err(record_error)?;
            Ok(Self {
                dof: metadata.dof,
                writer: Some(writer),
            })
        })
    }

    /// The number of joints of every signal.
    #[getter]
    fn dof(&self) -> usize {
        self.dof
    }

    /// The measured joint state at time `t` [s]; `tau` None if not measured.
    #[pyo3(signature = (t, q, qd, tau=None))]
    fn write_joint_state(
        &mut self,
        t: f64,
        q: &Bound<'_, PyAny>,
        qd: &Bound<'_, PyAny>,
        tau: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        guard(|| {
            let t = nanoseconds(t, "t")?;
            let (q, qd, tau) = (
                self.vector(Some(q), "q")?,
                self.vector(Some(qd), "qd")?,
                self.vector(tau, "tau")?,
            );
            let state = JointState {
                q: &q[..],
                qd: &qd[..],
                tau: &tau[..],
            };
            self.writer()?
                .write_joint_state(t, &state)
                .map_err(record_error)
        })
    }

    /// The reference at time `t` [s].
    fn write_reference(
        &mut self,
        t: f64,
        q: &Bound<'_, PyAny>,
        qd: &Bound<'_, PyAny>,
        qdd: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        guard(|| {
            let t = nanoseconds(t, "t")?;
            let (q, qd, qdd) = (
                self.vector(Some(q), "q")?,
                self.vector(Some(qd), "qd")?,
                self.vector(Some(qdd), "qdd")?,
            );
            let reference = Reference {
                q: &q[..],
                qd: &qd[..],
                qdd: &qdd[..],
            };
            self.writer()?
                .write_reference(t, &reference)
                .map_err(record_error)
        })
    }

    /// The command at time `t` [s]; parts not given are recorded as NaN, flags as False.
    #[pyo3(signature = (t, tau, *, feedforward=None, feedback=None, switching=None, saturated=None, rate_limited=None))]
    #[allow(clippy::too_many_arguments)]
    fn write_command(
        &mut self,
        t: f64,
        tau: &Bound<'_, PyAny>,
        feedforward: Option<&Bound<'_, PyAny>>,
        feedback: Option<&Bound<'_, PyAny>>,
        switching: Option<&Bound<'_, PyAny>>,
        saturated: Option<&Bound<'_, PyAny>>,
        rate_limited: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        guard(|| {
            let t = nanoseconds(t, "t")?;
            let tau = self.vector(Some(tau), "tau")?;
            let feedforward = self.vector(feedforward, "feedforward")?;
            let feedback = self.vector(feedback, "feedback")?;
            let switching = self.vector(switching, "switching")?;
            let saturated = self.flags(saturated, "saturated")?;
            let rate_limited = self.flags(rate_limited, "rate_limited")?;
            let command = zerog_record::Command {
                tau: &tau[..],
                feedforward: &feedforward[..],
                feedback: &feedback[..],
                switching: &switching[..],
                saturated: &saturated[..],
                rate_limited: &rate_limited[..],
            };
            self.writer()?
                .write_command(t, &command)
                .map_err(record_error)
        })
    }

    /// The controller status at time `t` [s]: `fault` None or a dict with `kind`, `joint`
    /// and `message`; `step_duration` and `period` in seconds.
    #[pyo3(signature = (t, *, fault=None, step_duration=None, period=None))]
    fn write_status(
        &mut self,
        t: f64,
        fault: Option<&Bound<'_, PyDict>>,
        step_duration: Option<f64>,
        period: Option<f64>,
    ) -> PyResult<()> {
        guard(|| {
            let t = nanoseconds(t, "t")?;
            let fault = match fault {
                None => None,
                Some(f) => {
                    let get = |k: &str| {
                        f.get_item(k)?.ok_or_else(|| {
                            PyValueError::new_err(format!("fault: '{k}' is missing"))
                        })
                    };
                    Some((
                        get("kind")?.extract::<String>()?,
                        get("joint")?.extract::<Option<u32>>()?,
                        get("message")?.extract::<String>()?,
                    ))
                }
            };
            let status = ControllerStatus {
                fault: fault.as_ref().map(|(kind, joint, message)| Fault {
                    kind: kind.as_str(),
                    joint: *joint,
                    message: message.as_str(),
                }),
                step_duration_ns: step_duration
                    .map(|s| nanoseconds(s, "step_duration"))
                    .transpose()?,
                period_ns: period.map(|s| nanoseconds(s, "period")).transpose()?,
            };
            self.writer()?
                .write_status(t, &status)
                .map_err(record_error)
        })
    }

    /// Pushes everything written so far to the file.
    fn flush(&mut self) -> PyResult<()> {
        guard(|| self.writer()?.flush().map_err(record_error))
    }

    /// Completes the file (idempotent).
    fn close(&mut self) -> PyResult<()> {
        guard(|| match self.writer.take() {
            Some(w) => w.finish().map_err(record_error),
            None => Ok(()),
        })
    }

    fn __enter__(slf: Py<Self>) -> Py<Self> {
        slf
    }

    #[pyo3(signature = (*_args))]
    fn __exit__(&mut self, _args: &Bound<'_, pyo3::types::PyTuple>) -> PyResult<bool> {
        self.close()?;
        Ok(false)
    }
}
