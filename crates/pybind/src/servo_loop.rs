//! The bench's closed loop in native code: per servo period the plant's measurement model
//! (encoder noise, quantisation, the drive's velocity low-pass), the controller step and its
//! torque parts, the torque delay line and limits, the record's rows, and MuJoCo's `mj_step`,
//! with no Python in between. `python/zerog/bench/closed_loop.py` is the readable reference
//! (the same arithmetic in the same order, so the records agree bit for bit) and
//! `python/zerog/bench/native_loop.py` sets this up from a `zerog.mujoco.Plant`.
//!
//! How MuJoCo is reached: this module calls `mj_step` itself, resolved with `dlsym` in the
//! very `libmujoco` the `mujoco` Python package has loaded (`dlopen` with `RTLD_NOLOAD`
//! refuses any library that is not already loaded), on the `mjModel*`/`mjData*` of the
//! plant's own `MjModel`/`MjData` objects (their `_address`). Two other ways were possible:
//! - MuJoCo's control callback (`mjcb_control`) called from `mj_step(nstep=K)`: that callback
//!   is one pointer for the whole process, so two plants stepping in two threads would have
//!   to share it (and every other plant's step in the process would call it);
//! - linking MuJoCo's C library from Rust at build time: the wheel would carry its own MuJoCo
//!   next to the Python package's, and the `mjData` of one is not guaranteed to be the
//!   layout of the other.
//!
//! Calling the loaded library's `mj_step` has neither problem: no process-global state (any
//! number of plants may step at once, each in its own thread), one MuJoCo. The only layout
//! this code relies on is the arrays MuJoCo's Python bindings expose as numpy views
//! (`qpos`, `qvel`, `ctrl`, `warning.number`), whose addresses are taken once at set-up.
//!
//! A plant whose state goes bad (MuJoCo's warnings for a non-finite or huge `qpos`, `qvel`
//! or `qacc`, after which MuJoCo resets the state, or for a command it refuses) stops the run: the record ends at the
//! sample whose step went bad, and [`PyServoLoop::stopped`] says why.

use std::ffi::{CString, c_void};
use std::time::Instant;

use numpy::{PyArray1, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyList;
use zerog_controllers::Status;

use crate::arrays::{input, shape_str};
use crate::controllers::{PyController, PyStatus};

/// `void mj_step(const mjModel*, mjData*)`.
type StepFn = unsafe extern "C" fn(*const c_void, *mut c_void);
/// `int mj_version(void)`.
type VersionFn = unsafe extern "C" fn() -> i32;

/// The `libmujoco` the `mujoco` package loaded, held open (a reference count) while a loop
/// may call into it.
struct Library {
    handle: usize,
    step: StepFn,
}

impl Library {
    /// Resolves `mj_step` in the already-loaded library at `path`, checking that its
    /// version is `version` (the Python package's `mujoco.mj_version()`).
    fn open(path: &str, version: i32) -> PyResult<Self> {
        let c_path = CString::new(path).map_err(|_| {
            PyValueError::new_err(format!("library: a path without NUL bytes, got {path:?}"))
        })?;
        // SAFETY: dlopen with RTLD_NOLOAD only returns a library the process already has.
        let handle = unsafe { libc::dlopen(c_path.as_ptr(), libc::RTLD_NOW | libc::RTLD_NOLOAD) };
        if handle.is_null() {
            return Err(PyValueError::new_err(format!(
                "library: expected the MuJoCo library the mujoco package has loaded, {path:?} is not loaded"
            )));
        }
        let library = |name: &str| {
            let c_name = CString::new(name).expect("a symbol name has no NUL");
            // SAFETY: a valid handle and a NUL-terminated name.
            unsafe { libc::dlsym(handle, c_name.as_ptr()) }
        };
        let (step, version_fn) = (library("mj_step"), library("mj_version"));
        let close = || {
            // SAFETY: the handle dlopen returned, closed once.
            unsafe { libc::dlclose(handle) };
        };
        if step.is_null() || version_fn.is_null() {
            close();
            return Err(PyValueError::new_err(format!(
                "library: {path:?} has no mj_step or mj_version: not a MuJoCo library"
            )));
        }
        // SAFETY: MuJoCo's `int mj_version(void)`, found by its name in a MuJoCo library.
        let found = unsafe { std::mem::transmute::<*mut c_void, VersionFn>(version_fn)() };
        if found != version {
            close();
            return Err(PyValueError::new_err(format!(
                "library: {path:?} is MuJoCo {found}, the mujoco package is {version}"
            )));
        }
        Ok(Library {
            handle: handle as usize,
            // SAFETY: MuJoCo's `mj_step`, of this signature in every MuJoCo version.
            step: unsafe { std::mem::transmute::<*mut c_void, StepFn>(step) },
        })
    }
}

impl Drop for Library {
    fn drop(&mut self) {
        // SAFETY: the handle dlopen returned, closed once.
        unsafe { libc::dlclose(self.handle as *mut c_void) };
    }
}

/// Where MuJoCo's arrays are, and the Python objects that own them (kept alive).
struct MujocoArrays {
    model: usize,
    data: usize,
    qpos: usize,
    qpos_len: usize,
    qvel: usize,
    qvel_len: usize,
    ctrl: usize,
    ctrl_len: usize,
    /// `warning.number`: one int per warning, `warnings_stride` bytes apart (a field of
    /// MuJoCo's array of `mjWarningStat` structs).
    warnings: usize,
    warnings_len: usize,
    warnings_stride: usize,
    _owners: Vec<Py<PyAny>>,
}

fn address_of(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<usize> {
    let a: usize = obj.getattr("_address")?.extract()?;
    if a == 0 {
        return Err(PyValueError::new_err(format!(
            "{what}: a null MuJoCo object"
        )));
    }
    Ok(a)
}

/// The data pointer, length and stride [bytes] of a 1-D numpy view of element `T` (a
/// positive stride, a multiple of the element's alignment).
fn view<T: numpy::Element>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<(usize, usize, usize)> {
    let a = obj.cast::<PyArray1<T>>().map_err(|_| {
        PyValueError::new_err(format!(
            "data.{name}: expected a 1-D numpy view of {}",
            std::any::type_name::<T>()
        ))
    })?;
    let stride = a.strides()[0];
    let size = std::mem::size_of::<T>();
    if stride < size as isize || !(stride as usize).is_multiple_of(std::mem::align_of::<T>()) {
        return Err(PyValueError::new_err(format!(
            "data.{name}: expected a forward view of whole elements, got a stride of {stride} bytes"
        )));
    }
    Ok((a.data() as usize, a.len(), stride as usize))
}

/// A contiguous view's pointer and length.
fn contiguous<T: numpy::Element>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<(usize, usize)> {
    let (p, n, stride) = view::<T>(obj, name)?;
    if stride != std::mem::size_of::<T>() {
        return Err(PyValueError::new_err(format!(
            "data.{name}: expected a contiguous view, got a stride of {stride} bytes"
        )));
    }
    Ok((p, n))
}

impl MujocoArrays {
    /// The warnings `indices` of `data.warning` with their counts now, to tell later whether
    /// one was counted up; an index outside `data.warning` is an error.
    fn watch(&self, indices: &[usize]) -> PyResult<Vec<(usize, i32)>> {
        if let Some(&bad) = indices.iter().find(|&&i| i >= self.warnings_len) {
            return Err(PyValueError::new_err(format!(
                "watched_warnings: {bad} is outside data.warning (length {})",
                self.warnings_len
            )));
        }
        Ok(indices
            .iter()
            .map(|&i| (i, self.warning_count(i)))
            .collect())
    }

    /// The count of warning `i` (checked to be below `warnings_len`).
    fn warning_count(&self, i: usize) -> i32 {
        // SAFETY: `i` is within the view (checked at set-up), whose element `i` is
        // `i * stride` bytes from its start, in MuJoCo's live mjData.
        unsafe { *((self.warnings + i * self.warnings_stride) as *const i32) }
    }

    fn of(model: &Bound<'_, PyAny>, data: &Bound<'_, PyAny>) -> PyResult<Self> {
        let py = model.py();
        let mujoco = py.import("mujoco")?;
        if !model.is_instance(&mujoco.getattr("MjModel")?)? {
            return Err(PyValueError::new_err("model: expected a mujoco.MjModel"));
        }
        if !data.is_instance(&mujoco.getattr("MjData")?)? {
            return Err(PyValueError::new_err("data: expected a mujoco.MjData"));
        }
        let model_address = address_of(model, "model")?;
        if address_of(&data.getattr("model")?, "data.model")? != model_address {
            return Err(PyValueError::new_err(
                "data: expected the MjData of this MjModel, it belongs to another",
            ));
        }
        let (qpos, qvel, ctrl) = (
            data.getattr("qpos")?,
            data.getattr("qvel")?,
            data.getattr("ctrl")?,
        );
        let warnings = data.getattr("warning")?.getattr("number")?;
        let ((qpos_p, qpos_len), (qvel_p, qvel_len), (ctrl_p, ctrl_len)) = (
            contiguous::<f64>(&qpos, "qpos")?,
            contiguous::<f64>(&qvel, "qvel")?,
            contiguous::<f64>(&ctrl, "ctrl")?,
        );
        let (warn_p, warn_len, warn_stride) = view::<i32>(&warnings, "warning.number")?;
        Ok(MujocoArrays {
            model: model_address,
            data: address_of(data, "data")?,
            qpos: qpos_p,
            qpos_len,
            qvel: qvel_p,
            qvel_len,
            ctrl: ctrl_p,
            ctrl_len,
            warnings: warn_p,
            warnings_len: warn_len,
            warnings_stride: warn_stride,
            _owners: vec![
                model.clone().unbind(),
                data.clone().unbind(),
                qpos.unbind(),
                qvel.unbind(),
                ctrl.unbind(),
                warnings.unbind(),
            ],
        })
    }
}

/// The encoder and drive: what the plant measures from MuJoCo's true position.
struct Measurement {
    /// `2π / counts`, 0 for no quantisation.
    quantum: f64,
    /// The low-pass: `q̇ ← keep q̇ + gain (q − q_previous)`.
    keep: f64,
    gain: f64,
    q: Vec<f64>,
    q_previous: Vec<f64>,
    qd: Vec<f64>,
    /// Position noise, one row per step (drawn by numpy in Python: the reference loop's
    /// generator in the same order), or `None` for none.
    noise: Option<Vec<f64>>,
}

/// The rows of the record, preallocated for the run.
struct Rows {
    q: Vec<f64>,
    qd: Vec<f64>,
    applied: Vec<f64>,
    command: Vec<f64>,
    feedforward: Vec<f64>,
    feedback: Vec<f64>,
    switching: Vec<f64>,
    saturated: Vec<bool>,
    step_seconds: Vec<f64>,
    /// `(sample, status)` of the steps whose status was not nominal.
    statuses: Vec<(usize, Status)>,
}

impl Rows {
    fn with_capacity(samples: usize, dof: usize) -> Self {
        let v = || Vec::with_capacity(samples * dof);
        Rows {
            q: v(),
            qd: v(),
            applied: v(),
            command: v(),
            feedforward: v(),
            feedback: v(),
            switching: v(),
            saturated: Vec::with_capacity(samples * dof),
            step_seconds: Vec::with_capacity(samples),
            statuses: Vec::new(),
        }
    }
}

/// One closed-loop run on one MuJoCo plant; see the module documentation. Built by
/// `zerog.bench.native_loop` from a `zerog.mujoco.Plant`.
#[pyclass(module = "zerog", name = "ServoLoop")]
pub struct PyServoLoop {
    library: Library,
    mj: MujocoArrays,
    dof: usize,
    timestep: f64,
    samples: usize,
    /// Next sample to run.
    next: usize,
    qpos_index: Vec<usize>,
    torque_limit: Vec<f64>,
    measurement: Measurement,
    /// The delay line: a ring of `len / dof` torques, read at `head`.
    queue: Vec<f64>,
    head: usize,
    /// Warning counters watched for a bad state, with their counts at set-up.
    watched: Vec<(usize, i32)>,
    stopped: Option<String>,
    rows: Rows,
}

/// A float64 vector of length `n` named `name`.
fn vector(obj: &Bound<'_, PyAny>, name: &'static str, n: usize) -> PyResult<Vec<f64>> {
    let a = input(obj, name)?;
    if a.shape() != [n] {
        return Err(PyValueError::new_err(format!(
            "{name}: expected shape ({n},), got {}",
            shape_str(a.shape())
        )));
    }
    Ok(a.values().to_vec())
}

/// A float64 matrix of `columns` columns named `name`, flattened by rows, and its rows.
fn matrix(
    obj: &Bound<'_, PyAny>,
    name: &'static str,
    columns: usize,
) -> PyResult<(Vec<f64>, usize)> {
    let a = input(obj, name)?;
    match a.shape() {
        [rows, c] if *c == columns => Ok((a.values().to_vec(), *rows)),
        s => Err(PyValueError::new_err(format!(
            "{name}: expected shape (n, {columns}), got {}",
            shape_str(s)
        ))),
    }
}

#[pymethods]
impl PyServoLoop {
    /// A run of `samples` servo periods of `timestep` [s] on MuJoCo's `model`/`data`
    /// (`mj_step` from `library`, the `libmujoco` the mujoco package loaded, of version
    /// `mujoco_version`), the plant's chain at `qpos_index`, its motors `data.ctrl`. The
    /// plant's state at the start: the measurement (`q_measured`, `q_previous`,
    /// `qd_measured`), the delay line `queue` (rows of torques) read at `head`. `noise`:
    /// `samples` rows of position noise, or None. `watched_warnings`: the indices of the
    /// entries of `data.warning` that mean a bad state or command.
    #[new]
    #[pyo3(signature = (model, data, library, mujoco_version, qpos_index, timestep, samples, torque_limit, quantum, keep, gain, q_measured, q_previous, qd_measured, queue, head, noise, watched_warnings))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        model: &Bound<'_, PyAny>,
        data: &Bound<'_, PyAny>,
        library: &str,
        mujoco_version: i32,
        qpos_index: Vec<usize>,
        timestep: f64,
        samples: usize,
        torque_limit: &Bound<'_, PyAny>,
        quantum: f64,
        keep: f64,
        gain: f64,
        q_measured: &Bound<'_, PyAny>,
        q_previous: &Bound<'_, PyAny>,
        qd_measured: &Bound<'_, PyAny>,
        queue: &Bound<'_, PyAny>,
        head: usize,
        noise: Option<&Bound<'_, PyAny>>,
        watched_warnings: Vec<usize>,
    ) -> PyResult<Self> {
        let mj = MujocoArrays::of(model, data)?;
        let dof = qpos_index.len();
        if dof == 0 {
            return Err(PyValueError::new_err(
                "qpos_index: expected at least one joint",
            ));
        }
        if let Some(&bad) = qpos_index.iter().find(|&&i| i >= mj.qpos_len) {
            return Err(PyValueError::new_err(format!(
                "qpos_index: {bad} is outside qpos (length {})",
                mj.qpos_len
            )));
        }
        let nu = mj.ctrl_len;
        if nu != dof {
            return Err(PyValueError::new_err(format!(
                "model: expected one motor per joint ({dof}), it has {nu}"
            )));
        }
        if !(timestep.is_finite() && timestep > 0.0) {
            return Err(PyValueError::new_err(format!(
                "timestep: expected a finite number > 0 s, got {timestep}"
            )));
        }
        if samples < 2 {
            return Err(PyValueError::new_err(format!(
                "samples: expected at least 2, got {samples}"
            )));
        }
        for (name, value) in [("quantum", quantum), ("keep", keep), ("gain", gain)] {
            if !value.is_finite() || value < 0.0 {
                return Err(PyValueError::new_err(format!(
                    "{name}: expected a finite number >= 0, got {value}"
                )));
            }
        }
        let (queue, size) = matrix(queue, "queue", dof)?;
        if size == 0 || head >= size {
            return Err(PyValueError::new_err(format!(
                "queue/head: expected a delay line of at least one row read at a row of it, got {size} rows, head {head}"
            )));
        }
        let noise = match noise {
            None => None,
            Some(n) => {
                let (values, rows) = matrix(n, "noise", dof)?;
                if rows != samples {
                    return Err(PyValueError::new_err(format!(
                        "noise: expected one row per sample ({samples}), got {rows}"
                    )));
                }
                Some(values)
            }
        };
        let watched = mj.watch(&watched_warnings)?;
        let library = Library::open(library, mujoco_version)?;
        Ok(PyServoLoop {
            library,
            dof,
            timestep,
            samples,
            next: 0,
            torque_limit: vector(torque_limit, "torque_limit", dof)?,
            measurement: Measurement {
                quantum,
                keep,
                gain,
                q: vector(q_measured, "q_measured", dof)?,
                q_previous: vector(q_previous, "q_previous", dof)?,
                qd: vector(qd_measured, "qd_measured", dof)?,
                noise,
            },
            queue,
            head,
            watched,
            stopped: None,
            rows: Rows::with_capacity(samples, dof),
            qpos_index,
            mj,
        })
    }

    /// Runs up to `steps` more servo periods of the run with `controller` (a zerog
    /// controller, held for the call: another thread's use of it waits or is refused);
    /// returns the samples run so far. `release_gil`: let other Python threads run
    /// meanwhile (only when no MuJoCo callback written in Python is installed, as those
    /// need the interpreter inside `mj_step`).
    #[pyo3(signature = (controller, steps, release_gil=true))]
    fn run(
        &mut self,
        py: Python<'_>,
        controller: &Bound<'_, PyController>,
        steps: usize,
        release_gil: bool,
    ) -> PyResult<usize> {
        let mut guard = controller
            .try_borrow_mut()
            .map_err(|_| PyRuntimeError::new_err("controller: in use by another run or thread"))?;
        let c: &mut PyController = &mut guard;
        if c.joints() != self.dof {
            return Err(PyValueError::new_err(format!(
                "controller: expected {} joints like the plant, got {}",
                self.dof,
                c.joints()
            )));
        }
        if release_gil {
            py.detach(|| self.advance(c, steps));
        } else {
            self.advance(c, steps);
        }
        Ok(self.next)
    }

    /// The samples run so far.
    #[getter]
    fn done(&self) -> usize {
        self.next
    }

    /// The run has all its samples, or stopped.
    #[getter]
    fn finished(&self) -> bool {
        self.next == self.samples || self.stopped.is_some()
    }

    /// Why the run stopped before its end (a bad plant state), or None.
    #[getter]
    fn stopped(&self) -> Option<String> {
        self.stopped.clone()
    }

    /// The plant's measurement and delay line now: `(q_measured, q_previous, qd_measured,
    /// queue, head)`, to hand back to the Python plant.
    #[allow(clippy::type_complexity)]
    fn plant_state(&self) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<Vec<f64>>, usize) {
        let m = &self.measurement;
        (
            m.q.clone(),
            m.q_previous.clone(),
            m.qd.clone(),
            self.queue.chunks(self.dof).map(<[f64]>::to_vec).collect(),
            self.head,
        )
    }

    /// The record's rows so far, as flat float64 arrays of `done × dof` (`q`, `qd`,
    /// `applied`, `command`, `feedforward`, `feedback`, `switching`), `saturated` (bool),
    /// `step_seconds` (`done`) and `statuses`, the `(sample, Status)` of the steps whose
    /// status was not nominal. Copies: the loop keeps its own.
    fn record<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        let d = pyo3::types::PyDict::new(py);
        let r = &self.rows;
        for (name, v) in [
            ("q", &r.q),
            ("qd", &r.qd),
            ("applied", &r.applied),
            ("command", &r.command),
            ("feedforward", &r.feedforward),
            ("feedback", &r.feedback),
            ("switching", &r.switching),
            ("step_seconds", &r.step_seconds),
        ] {
            d.set_item(name, PyArray1::from_slice(py, v))?;
        }
        d.set_item("saturated", PyArray1::from_slice(py, &r.saturated))?;
        let statuses = PyList::empty(py);
        for &(k, s) in &r.statuses {
            statuses.append((k, PyStatus::new(s, self.dof)))?;
        }
        d.set_item("statuses", statuses)?;
        Ok(d)
    }

    /// The number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.dof
    }

    /// The samples of the whole run.
    #[getter]
    fn samples(&self) -> usize {
        self.samples
    }
}

impl PyServoLoop {
    /// Up to `steps` servo periods; stops at the end of the run or at a bad plant state.
    fn advance(&mut self, controller: &mut PyController, steps: usize) {
        let dof = self.dof;
        let mut tau = vec![0.0; dof];
        let mut parts = vec![0.0; 3 * dof];
        let end = self.samples.min(self.next.saturating_add(steps));
        while self.next < end && self.stopped.is_none() {
            let k = self.next;
            let t = k as f64 * self.timestep;
            let m = &self.measurement;
            self.rows.q.extend_from_slice(&m.q);
            self.rows.qd.extend_from_slice(&m.qd);
            let before = Instant::now();
            let (status, ran) = controller.step_at_with_parts(t, &m.q, &m.qd, &mut tau, &mut parts);
            self.rows.step_seconds.push(before.elapsed().as_secs_f64());
            self.rows.command.extend_from_slice(&tau);
            if ran {
                self.rows.feedforward.extend_from_slice(&parts[..dof]);
                self.rows.feedback.extend_from_slice(&parts[dof..2 * dof]);
                self.rows.switching.extend_from_slice(&parts[2 * dof..]);
            } else {
                for part in [
                    &mut self.rows.feedforward,
                    &mut self.rows.feedback,
                    &mut self.rows.switching,
                ] {
                    part.extend(std::iter::repeat_n(f64::NAN, dof));
                }
            }
            if status.is_nominal() {
                self.rows.saturated.extend(std::iter::repeat_n(false, dof));
            } else {
                self.rows
                    .saturated
                    .extend((0..dof).map(|j| status.saturated.contains(j)));
                self.rows.statuses.push((k, status));
            }
            self.plant_step(&tau, k);
            self.next = k + 1;
        }
    }

    /// `Plant.step`: queues `tau`, applies the torque out of the delay line (limited),
    /// advances MuJoCo one step and measures; records the applied torque.
    fn plant_step(&mut self, tau: &[f64], k: usize) {
        let dof = self.dof;
        let size = self.queue.len() / dof;
        let write = (self.head + size - 1) % size;
        self.queue[write * dof..(write + 1) * dof].copy_from_slice(tau);
        let read = &self.queue[self.head * dof..(self.head + 1) * dof];
        // SAFETY: MuJoCo's ctrl of nu == dof elements (checked at set-up), alive while the
        // loop holds its MjData.
        let ctrl = unsafe { std::slice::from_raw_parts_mut(self.mj.ctrl as *mut f64, dof) };
        for ((c, &torque), &limit) in ctrl.iter_mut().zip(read).zip(&self.torque_limit) {
            *c = maximum(minimum(torque, limit), -limit);
        }
        self.rows.applied.extend_from_slice(ctrl);
        self.head = (self.head + 1) % size;
        // SAFETY: the mjModel/mjData of live MuJoCo objects of the library's version.
        unsafe { (self.library.step)(self.mj.model as *const c_void, self.mj.data as *mut c_void) };
        if let Some(why) = self.bad_state(k) {
            self.stopped = Some(why);
        }
        // SAFETY: MuJoCo's qpos, indices checked at set-up.
        let qpos =
            unsafe { std::slice::from_raw_parts(self.mj.qpos as *const f64, self.mj.qpos_len) };
        let m = &mut self.measurement;
        std::mem::swap(&mut m.q, &mut m.q_previous);
        for (q, &i) in m.q.iter_mut().zip(&self.qpos_index) {
            *q = qpos[i];
        }
        if let Some(noise) = &m.noise {
            for (q, n) in m.q.iter_mut().zip(&noise[k * dof..(k + 1) * dof]) {
                *q += n;
            }
        }
        if m.quantum != 0.0 {
            // The reference multiplies by the reciprocal (numpy in place), so does this.
            let inverse = 1.0 / m.quantum;
            for q in &mut m.q {
                *q = (*q * inverse).round_ties_even() * m.quantum;
            }
        }
        for ((qd, &q), &q_previous) in m.qd.iter_mut().zip(&m.q).zip(&m.q_previous) {
            *qd = *qd * m.keep + (q - q_previous) * m.gain;
        }
    }

    /// The reason to stop after step `k`: a watched MuJoCo warning counted up (MuJoCo then
    /// resets the state), or a position or velocity that is not finite.
    fn bad_state(&self, k: usize) -> Option<String> {
        let t = (k + 1) as f64 * self.timestep;
        for &(i, count) in &self.watched {
            if self.mj.warning_count(i) != count {
                return Some(format!(
                    "the plant's state went bad in the step to t = {t} s (MuJoCo warning {i}; MuJoCo reset its state)"
                ));
            }
        }
        // SAFETY: MuJoCo's qpos and qvel, of the lengths taken at set-up.
        let (qpos, qvel) = unsafe {
            (
                std::slice::from_raw_parts(self.mj.qpos as *const f64, self.mj.qpos_len),
                std::slice::from_raw_parts(self.mj.qvel as *const f64, self.mj.qvel_len),
            )
        };
        if !qpos.iter().chain(qvel).all(|x| x.is_finite()) {
            return Some(format!(
                "the plant's state is not finite after the step to t = {t} s"
            ));
        }
        None
    }
}

/// MuJoCo's `mj_step` on `model`/`data` once per row of `controls` (`(steps, nu)`, written
/// into `data.ctrl` before its step), in native code, as [`PyServoLoop`] calls it: the
/// native loop's ceiling on a run's own motion, for `tools/bench/closed_loop_speed.py` (the
/// solver's work depends on the motion, so `mj_step(nstep=N)` at rest is not that ceiling).
/// `library` and `mujoco_version` as for `ServoLoop`. Stops at a bad plant state (a warning
/// of `watched_warnings` counted up); returns the steps run.
#[pyfunction]
#[pyo3(signature = (model, data, library, mujoco_version, controls, watched_warnings))]
pub fn mj_step_controls(
    model: &Bound<'_, PyAny>,
    data: &Bound<'_, PyAny>,
    library: &str,
    mujoco_version: i32,
    controls: &Bound<'_, PyAny>,
    watched_warnings: Vec<usize>,
) -> PyResult<usize> {
    let mj = MujocoArrays::of(model, data)?;
    let nu = mj.ctrl_len;
    if nu == 0 {
        return Err(PyValueError::new_err(
            "model: expected at least one actuator, it has none",
        ));
    }
    let (controls, steps) = matrix(controls, "controls", nu)?;
    let watched = mj.watch(&watched_warnings)?;
    let library = Library::open(library, mujoco_version)?;
    for (k, row) in controls.chunks_exact(nu).enumerate() {
        // SAFETY: MuJoCo's ctrl of nu elements, alive while `mj` holds its MjData.
        let ctrl = unsafe { std::slice::from_raw_parts_mut(mj.ctrl as *mut f64, nu) };
        ctrl.copy_from_slice(row);
        // SAFETY: the mjModel/mjData of live MuJoCo objects of the library's version.
        unsafe { (library.step)(mj.model as *const c_void, mj.data as *mut c_void) };
        if watched
            .iter()
            .any(|&(i, count)| mj.warning_count(i) != count)
        {
            return Ok(k + 1);
        }
    }
    Ok(steps)
}

/// numpy's `minimum`: NaN if either is NaN (`f64::min` would drop it).
fn minimum(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else if b < a {
        b
    } else {
        a
    }
}

/// numpy's `maximum`: NaN if either is NaN.
fn maximum(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else if b > a {
        b
    } else {
        a
    }
}
