//! The joint controllers from Python: `PdPlus`, `VariableStructure`, `CascadedPdPlus`,
//! `ComputedTorque`, each a subclass of `Controller`, whose `step(t, q, qd)` returns the torque
//! of the Rust servo step (and `step_into` writes it into an array); `last_parts` splits the
//! last step's torque into its feedforward, feedback and switching parts.
//!
//! Python gives the time `t` of each step; the servo step takes the measured period, so the
//! binding passes `t − t_previous` (the first step after construction or `reset` starts the
//! controller's clock at `t` and passes `servo_period`, which only the checks see). A time
//! that does not increase is a `NonPositivePeriod` fault, as on the firmware.

use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use zerog_controllers::{
    CascadeGains, CascadeLaw, ComputedTorqueGains, ComputedTorqueLaw, ControlLaw, Controller,
    Fault, FaultTorque, GravityMode, ModelFeedforward, PdGains, PdPlusLaw, ReferenceSample,
    SafetyConfig, Status, SwitchingGains, TorqueParts, VariableStructureLaw, VelocityFeedforward,
};
use zerog_dynamics::Model;
use zerog_dynamics::nalgebra::SVector;

use crate::arrays::{input, output, shape_str};
use crate::dispatch::{MAX_DOF, with_dof};
use crate::errors::{ConfigError, guard};
use crate::law_classes::control_laws;
use crate::model::PyModel;
use crate::references::{AnyReference, PyReference, config_error};

/// Declares [`AnyLaw`], the laws as one type (so one controller type per joint count serves
/// them all), and its [`ControlLaw`] dispatch, from one list of the laws.
macro_rules! any_law {
    ($($variant:ident($law:ident)),+ $(,)?) => {
        /// The laws as one type, so one controller type per joint count serves them all.
        #[derive(Clone, Debug)]
        enum AnyLaw<const N: usize> {
            $($variant($law<f64, N>),)+
        }

        impl<const N: usize> ControlLaw<f64, N> for AnyLaw<N> {
            #[inline]
            fn torque(
                &mut self,
                model: &mut ModelFeedforward<f64, N>,
                desired: &ReferenceSample<f64, N>,
                q: &SVector<f64, N>,
                qd: &SVector<f64, N>,
                period: f64,
            ) -> SVector<f64, N> {
                match self {
                    $(AnyLaw::$variant(l) => l.torque(model, desired, q, qd, period),)+
                }
            }

            fn parts(
                &self,
                model: &mut ModelFeedforward<f64, N>,
                desired: &ReferenceSample<f64, N>,
                q: &SVector<f64, N>,
                qd: &SVector<f64, N>,
            ) -> TorqueParts<f64, N> {
                match self {
                    $(AnyLaw::$variant(l) => l.parts(model, desired, q, qd),)+
                }
            }

            #[inline]
            fn torque_with_parts(
                &mut self,
                model: &mut ModelFeedforward<f64, N>,
                desired: &ReferenceSample<f64, N>,
                q: &SVector<f64, N>,
                qd: &SVector<f64, N>,
                period: f64,
            ) -> (SVector<f64, N>, TorqueParts<f64, N>) {
                match self {
                    $(AnyLaw::$variant(l) => l.torque_with_parts(model, desired, q, qd, period),)+
                }
            }

            fn reset(&mut self) {
                match self {
                    $(AnyLaw::$variant(l) => l.reset(),)+
                }
            }
        }
    };
}

/// A controller of any supported joint count.
trait AnyController: Send + Sync {
    fn step(&mut self, period: f64, q: &[f64], qd: &[f64], out: &mut [f64]) -> Status;
    fn reset(&mut self);
    fn set_time(&mut self, t: f64) -> Result<(), zerog_controllers::ConfigError>;
    fn time(&self) -> f64;
    /// `[q_d, q̇_d, q̈_d]` of the last step, concatenated.
    fn desired(&self) -> Vec<f64>;
    fn last_torque(&self) -> Vec<f64>;
    /// `[feedforward, feedback, switching]` of the last step, concatenated; `None` when the
    /// law did not run (no step yet, or faulted).
    fn last_parts(&mut self) -> Option<Vec<f64>>;
    /// `step`, and `[feedforward, feedback, switching]` of it written into `parts` (`3 N`
    /// long, left as it is when the law did not run: then `false`), from the step's own
    /// evaluation of the law.
    fn step_with_parts(
        &mut self,
        period: f64,
        q: &[f64],
        qd: &[f64],
        out: &mut [f64],
        parts: &mut [f64],
    ) -> (Status, bool);
}

impl<const N: usize> AnyController for Controller<f64, N, AnyReference<N>, AnyLaw<N>> {
    #[inline]
    fn step(&mut self, period: f64, q: &[f64], qd: &[f64], out: &mut [f64]) -> Status {
        let command = Controller::step(
            self,
            period,
            &SVector::from_column_slice(q),
            &SVector::from_column_slice(qd),
        );
        out.copy_from_slice(command.torque.as_slice());
        command.status
    }

    fn reset(&mut self) {
        Controller::reset(self)
    }

    fn set_time(&mut self, t: f64) -> Result<(), zerog_controllers::ConfigError> {
        Controller::set_time(self, t)
    }

    fn time(&self) -> f64 {
        Controller::time(self)
    }

    fn desired(&self) -> Vec<f64> {
        let d = Controller::desired(self);
        [d.q.as_slice(), d.qd.as_slice(), d.qdd.as_slice()].concat()
    }

    fn last_torque(&self) -> Vec<f64> {
        Controller::last_torque(self).as_slice().to_vec()
    }

    fn step_with_parts(
        &mut self,
        period: f64,
        q: &[f64],
        qd: &[f64],
        out: &mut [f64],
        parts: &mut [f64],
    ) -> (Status, bool) {
        let (command, p) = Controller::step_with_parts(
            self,
            period,
            &SVector::from_column_slice(q),
            &SVector::from_column_slice(qd),
        );
        out.copy_from_slice(command.torque.as_slice());
        if let Some(p) = &p {
            let (feedforward, rest) = parts.split_at_mut(N);
            let (feedback, switching) = rest.split_at_mut(N);
            feedforward.copy_from_slice(p.feedforward.as_slice());
            feedback.copy_from_slice(p.feedback.as_slice());
            switching.copy_from_slice(p.switching.as_slice());
        }
        (command.status, p.is_some())
    }

    fn last_parts(&mut self) -> Option<Vec<f64>> {
        let p = Controller::last_parts(self)?;
        Some(
            [
                p.feedforward.as_slice(),
                p.feedback.as_slice(),
                p.switching.as_slice(),
            ]
            .concat(),
        )
    }
}

fn fault_kind(f: &Fault) -> (&'static str, Option<usize>) {
    match *f {
        Fault::NonFinitePosition { joint } => ("NonFinitePosition", Some(joint)),
        Fault::NonFiniteVelocity { joint } => ("NonFiniteVelocity", Some(joint)),
        Fault::NonFinitePeriod => ("NonFinitePeriod", None),
        Fault::NonPositivePeriod => ("NonPositivePeriod", None),
        Fault::NonFiniteTorque { joint } => ("NonFiniteTorque", Some(joint)),
    }
}

/// What one step did besides the torque.
#[pyclass(module = "zerog", name = "Status", frozen)]
pub struct PyStatus {
    status: Status,
    dof: usize,
}

#[pymethods]
impl PyStatus {
    /// Per joint: the torque was clipped to its limit.
    #[getter]
    fn saturated(&self) -> Vec<bool> {
        (0..self.dof)
            .map(|j| self.status.saturated.contains(j))
            .collect()
    }

    /// Per joint: the torque change was clipped by the rate limit.
    #[getter]
    fn rate_limited(&self) -> Vec<bool> {
        (0..self.dof)
            .map(|j| self.status.rate_limited.contains(j))
            .collect()
    }

    /// The latched fault as `{"kind", "joint", "message"}`, or None.
    #[getter]
    fn fault<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(f) = &self.status.fault else {
            return Ok(None);
        };
        let (kind, joint) = fault_kind(f);
        let d = PyDict::new(py);
        d.set_item("kind", kind)?;
        d.set_item("joint", joint)?;
        d.set_item("message", f.to_string())?;
        Ok(Some(d))
    }

    /// No fault and no clipping.
    #[getter]
    fn is_nominal(&self) -> bool {
        self.status.is_nominal()
    }

    /// A fault is latched.
    #[getter]
    fn is_faulted(&self) -> bool {
        self.status.is_faulted()
    }

    fn __repr__(&self) -> String {
        match &self.status.fault {
            Some(f) => format!("Status(fault={:?})", f.to_string()),
            None if self.status.is_nominal() => "Status(nominal)".into(),
            None => {
                let joints = |m: zerog_controllers::JointMask| {
                    (0..self.dof).filter(|&j| m.contains(j)).collect::<Vec<_>>()
                };
                format!(
                    "Status(saturated joints {:?}, rate-limited joints {:?})",
                    joints(self.status.saturated),
                    joints(self.status.rate_limited)
                )
            }
        }
    }
}

/// A joint controller: estimated model, reference, control law and safety stage.
#[pyclass(module = "zerog", name = "Controller", subclass)]
pub struct PyController {
    inner: Box<dyn AnyController>,
    dof: usize,
    mode: GravityMode,
    servo_period: f64,
    previous_time: Option<f64>,
    status: Status,
}

/// Per-joint gains: a scalar for every joint or a (dof,) array.
fn gains(obj: &Bound<'_, PyAny>, name: &'static str, dof: usize) -> PyResult<Vec<f64>> {
    let a = input(obj, name)?;
    match a.shape() {
        [] => Ok(vec![a.values()[0]; dof]),
        [n] if *n == dof => Ok(a.values().to_vec()),
        s => Err(PyValueError::new_err(format!(
            "{name}: expected a number or shape ({dof},), got {}",
            shape_str(s)
        ))),
    }
}

/// What every controller constructor takes besides the law.
struct Common<'a, 'py> {
    model: &'a PyModel,
    reference: &'a PyReference,
    mode: &'a str,
    torque_limit: Option<&'a Bound<'py, PyAny>>,
    torque_rate_limit: Option<&'a Bound<'py, PyAny>>,
    fault_torque: &'a str,
    servo_period: f64,
}

impl Common<'_, '_> {
    /// The Python object of a controller subclass `S` with `law`, checked.
    fn subclass<S: pyo3::PyClass<BaseType = PyController>>(
        &self,
        law: LawSpec,
        subclass: S,
    ) -> PyResult<PyClassInitializer<S>> {
        Ok(PyClassInitializer::from(self.build(law)?).add_subclass(subclass))
    }

    fn build(&self, law: LawSpec) -> PyResult<PyController> {
        let dof = self.model.inner.dof();
        if self.reference.spec.dof() != dof {
            return Err(PyValueError::new_err(format!(
                "reference: expected {dof} joints like the model, got {}",
                self.reference.spec.dof()
            )));
        }
        let mode = match self.mode {
            "ground" => GravityMode::Ground,
            "space" => GravityMode::Space,
            other => {
                return Err(PyValueError::new_err(format!(
                    "mode: expected 'ground' or 'space', got {other:?}"
                )));
            }
        };
        let fault_torque = match self.fault_torque {
            "zero" => FaultTorque::Zero,
            "hold_last" => FaultTorque::HoldLast,
            other => {
                return Err(PyValueError::new_err(format!(
                    "fault_torque: expected 'zero' or 'hold_last', got {other:?}"
                )));
            }
        };
        if !(self.servo_period.is_finite() && self.servo_period > 0.0) {
            return Err(PyValueError::new_err(format!(
                "servo_period: expected a finite period > 0 [s], got {}",
                self.servo_period
            )));
        }
        // Default torque limit: the URDF's effort limits (inf where unknown).
        let torque_limit = match self.torque_limit {
            Some(t) => gains(t, "torque_limit", dof)?,
            None => self
                .model
                .info
                .limits
                .iter()
                .map(|l| l.effort.unwrap_or(f64::INFINITY))
                .collect(),
        };
        let torque_rate_limit = self
            .torque_rate_limit
            .map(|t| gains(t, "torque_rate_limit", dof))
            .transpose()?;
        let inner: Box<dyn AnyController> = with_dof!(dof, N => {
            let model = self
                .model
                .inner
                .as_any()
                .downcast_ref::<Model<f64, N>>()
                .expect("a model of N joints is a Model<f64, N>");
            let v = |x: &[f64]| SVector::<f64, N>::from_column_slice(x);
            let safety = SafetyConfig {
                torque_limit: v(&torque_limit),
                torque_rate_limit: torque_rate_limit.as_deref().map(v),
                fault_torque,
            };
            let reference = self.reference.spec.compile::<N>().map_err(config_error)?;
            let law = law.compile::<N>().map_err(config_error)?;
            Box::new(Controller::new(model, mode, reference, law, &safety).map_err(config_error)?)
        }, _ => return Err(ConfigError::new_err(format!("{dof} joints: expected 1 to {MAX_DOF}"))));
        Ok(PyController {
            inner,
            dof,
            mode,
            servo_period: self.servo_period,
            previous_time: None,
            status: Status::default(),
        })
    }
}

impl PyStatus {
    /// The status of a step of a controller of `dof` joints (the native closed loop's
    /// record: crate::servo_loop).
    pub(crate) fn new(status: Status, dof: usize) -> Self {
        PyStatus { status, dof }
    }
}

impl PyController {
    /// `step` for the native closed loop (crate::servo_loop): the step at time `t` on
    /// measurements of length `dof` the caller has taken, the status kept as `step` keeps it;
    /// the step's `[feedforward, feedback, switching]` written into `parts` (`3 dof` long)
    /// from the step's own evaluation of the law (no second one, no allocation), and whether
    /// the law ran (if not, `parts` is left as it is).
    pub(crate) fn step_at_with_parts(
        &mut self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        out: &mut [f64],
        parts: &mut [f64],
    ) -> (Status, bool) {
        let period = self.period_to(t);
        let (status, ran) = self.inner.step_with_parts(period, q, qd, out, parts);
        self.status = status;
        (status, ran)
    }

    /// The number of joints.
    pub(crate) fn joints(&self) -> usize {
        self.dof
    }

    /// The period to pass for a step at time `t`, starting the clock on the first step.
    fn period_to(&mut self, t: f64) -> f64 {
        let period = match self.previous_time {
            Some(previous) => t - previous,
            None => {
                // A non-finite start time is left to the step, which reports it as a fault.
                if t.is_finite() {
                    let _ = self.inner.set_time(t);
                    self.servo_period
                } else {
                    t
                }
            }
        };
        self.previous_time = Some(t);
        period
    }

    /// `q` and `qd` checked (shape `(dof,)`, real numbers) and copied, before the step
    /// changes anything: a refused step leaves the controller, its clock included, exactly as
    /// it was.
    fn measurements(
        &self,
        q: &Bound<'_, PyAny>,
        qd: &Bound<'_, PyAny>,
    ) -> PyResult<[[f64; MAX_DOF]; 2]> {
        let dof = self.dof;
        let (q, qd) = (input(q, "q")?, input(qd, "qd")?);
        for x in [&q, &qd] {
            if x.shape() != [dof] {
                return Err(PyValueError::new_err(format!(
                    "{}: expected shape ({dof},), got {}",
                    x.name,
                    shape_str(x.shape())
                )));
            }
        }
        // NaN and inf are not refused here: the step reports them as a fault, as on the arm.
        let mut copies = [[0.0; MAX_DOF]; 2];
        copies[0][..dof].copy_from_slice(q.values());
        copies[1][..dof].copy_from_slice(qd.values());
        Ok(copies)
    }

    /// The servo step on measurements already checked; it cannot be refused.
    fn step_measured(&mut self, period: f64, measured: &[[f64; MAX_DOF]; 2], out: &mut [f64]) {
        let dof = self.dof;
        self.status = self
            .inner
            .step(period, &measured[0][..dof], &measured[1][..dof], out);
    }
}

#[pymethods]
impl PyController {
    /// One servo step at time `t` [s] with measured `q`, `qd`: the torque, shape (dof,).
    /// Never raises for NaN or a time that goes back: that is a fault in `status`. A step
    /// refused with an exception (a wrong shape, not numbers, a bad `out`) changes nothing:
    /// the controller, its clock included, is as before the call.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(|| {
            let measured = self.measurements(q, qd)?;
            let mut tau = [0.0; MAX_DOF];
            let period = self.period_to(t);
            self.step_measured(period, &measured, &mut tau[..self.dof]);
            Ok(PyArray1::from_slice(py, &tau[..self.dof]))
        })
    }

    /// `step`, writing the torque into `out` (float64, shape (dof,)) and returning it.
    fn step_into<'py>(
        &mut self,
        t: f64,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        out: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        guard(|| {
            let target = output(out, &[self.dof])?;
            let measured = self.measurements(q, qd)?;
            let mut tau = [0.0; MAX_DOF];
            let period = self.period_to(t);
            self.step_measured(period, &measured, &mut tau[..self.dof]);
            // SAFETY: float64, C-contiguous, checked by `output`; q and qd were copied.
            unsafe { crate::arrays::values_mut(&target) }.copy_from_slice(&tau[..self.dof]);
            Ok(target.into_any())
        })
    }

    /// One servo step given the measured `period` [s] since the previous one (the firmware's
    /// form of `step`).
    fn step_period<'py>(
        &mut self,
        py: Python<'py>,
        period: f64,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(|| {
            let measured = self.measurements(q, qd)?;
            let mut tau = [0.0; MAX_DOF];
            self.previous_time = Some(self.inner.time() + period);
            self.step_measured(period, &measured, &mut tau[..self.dof]);
            Ok(PyArray1::from_slice(py, &tau[..self.dof]))
        })
    }

    /// Clears a latched fault and the law's filters; the next `step` restarts the clock at
    /// its `t`.
    fn reset(&mut self) {
        self.inner.reset();
        self.previous_time = None;
        self.status = Status::default();
    }

    /// The status of the last step.
    #[getter]
    fn status(&self) -> PyStatus {
        PyStatus {
            status: self.status,
            dof: self.dof,
        }
    }

    /// The reference time of the last step [s].
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }

    /// `(q_d, q̇_d, q̈_d)` sampled by the last step.
    #[getter]
    fn desired<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let d = self.inner.desired();
        let n = self.dof;
        PyTuple::new(
            py,
            [0, 1, 2].map(|k| PyArray1::from_slice(py, &d[k * n..(k + 1) * n])),
        )
    }

    /// The last torque commanded.
    #[getter]
    fn last_torque<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.last_torque())
    }

    /// The parts of the last step's torque before saturation, `{"feedforward", "feedback",
    /// "switching"}` of shape (dof,) each, summing to that torque (exactly; computed torque to
    /// within an ulp), named as the keyword arguments of `RecordWriter.write_command`. NaN when the last step did not run the control law
    /// (none since construction or `reset`, or a fault latched): a record's mark for "not
    /// recorded". Recomputed on each access, at about the cost of a step.
    #[getter]
    fn last_parts<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let n = self.dof;
        let parts = self
            .inner
            .last_parts()
            .unwrap_or_else(|| vec![f64::NAN; 3 * n]);
        let d = PyDict::new(py);
        for (k, name) in ["feedforward", "feedback", "switching"].iter().enumerate() {
            d.set_item(*name, PyArray1::from_slice(py, &parts[k * n..(k + 1) * n]))?;
        }
        Ok(d)
    }

    /// The number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.dof
    }

    /// `"ground"` (gravity compensated) or `"space"` (gravity term removed).
    #[getter]
    fn mode(&self) -> &'static str {
        match self.mode {
            GravityMode::Ground => "ground",
            GravityMode::Space => "space",
        }
    }
}

control_laws! {
    /// PD+: `τ = τ_model(q_d, q̇_d, q̈_d) + K_P e + K_D ė` (eq. 20–22 with Υ = 0).
    PyPdPlus as "PdPlus": PdPlus(PdPlusLaw) {
        /// `K_P` [N m/rad], finite, `>= 0`.
        kp: gain,
        /// `K_D` [N m s/rad], finite, `>= 0`.
        kd: gain,
    } => PdPlusLaw::new(PdGains { kp, kd });

    /// Variable structure: PD+ plus `Υ sign(ė)` (eq. 22, `sign(0) = 0`), or `Υ sat(ė/φ)` with a
    /// boundary layer `φ` (per joint, rad/s; 0 is the pure sign).
    PyVariableStructure as "VariableStructure": VariableStructure(VariableStructureLaw) {
        /// `K_P` [N m/rad], finite, `>= 0`.
        kp: gain,
        /// `K_D` [N m s/rad], finite, `>= 0`.
        kd: gain,
        /// The switching gain `Υ` [N m], finite, `>= 0`.
        upsilon: gain,
        /// The boundary layer `φ` [rad/s], finite, `>= 0`; None is 0, the pure sign.
        boundary_layer: gain_or_zero = None,
    } => VariableStructureLaw::new(PdGains { kp, kd }, SwitchingGains { upsilon, boundary_layer });

    /// Cascaded PD+ (eq. 36): an outer position PD making a velocity reference, an inner
    /// velocity PD with a filtered derivative, plus the model feedforward.
    PyCascadedPdPlus as "CascadedPdPlus": Cascade(CascadeLaw) {
        /// Outer `K_p` [1/s], finite, `>= 0`.
        position_kp: gain,
        /// Outer `K_d` (on ė), finite, `>= 0`.
        position_kd: gain,
        /// Inner `K_P*` [N m s/rad], finite, `>= 0`.
        velocity_kp: gain,
        /// Inner `K_D*` [N m s²/rad], finite, `>= 0`.
        velocity_kd: gain,
        /// Time constant of the inner derivative's filter [s], finite, `>= 0`.
        derivative_filter_time: float = 0.0,
        /// `"desired"`: `q̇_d` added to the velocity reference; `"off"`: eq. 36 as printed.
        velocity_feedforward: (choice VelocityFeedforward {
            "desired" => Desired,
            "off" => Off,
        }) = "desired",
    } => CascadeLaw::new(&CascadeGains {
        position_kp,
        position_kd,
        velocity_kp,
        velocity_kd,
        derivative_filter_time,
        velocity_feedforward,
    });

    /// Computed torque: `M̂(q)(q̈_d + K_D ė + K_P e) + Ĉ q̇ + Ĝ + friction` (gains in 1/s², 1/s).
    PyComputedTorque as "ComputedTorque": ComputedTorque(ComputedTorqueLaw) {
        /// `K_P` [1/s²], finite, `>= 0`.
        kp: gain,
        /// `K_D` [1/s], finite, `>= 0`.
        kd: gain,
    } => ComputedTorqueLaw::new(ComputedTorqueGains { kp, kd });
}

/// The laws' part of the stubs (`python/zerog/_native.pyi`) as the law descriptions give it,
/// for the test that keeps the committed stubs in step with them.
#[pyfunction]
#[pyo3(name = "_law_stubs")]
pub(crate) fn law_stubs_text() -> String {
    law_stubs()
}
