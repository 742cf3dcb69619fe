//! `zerog.Model`: a serial arm loaded from a URDF, its names, limits, gravity and parameters,
//! and every dynamics algorithm over one state or a batch of states.

use std::path::PathBuf;
use std::sync::Arc;

use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::{PyFileNotFoundError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyFloat};
use zerog_dynamics::{
    ChainSelection, DEFAULT_ROBOT_URDF, JointKind, JointLimits, LoadError, PARAMETER_NAMES,
    PARAMETERS_PER_LINK, RobotDescription, read_urdf_file,
};
use zerog_record::urdf_sha256;

use crate::algorithms::Algorithm;
use crate::arrays::{
    Input, States, input, new_output, output, owned_copy, shape_str, states, values_mut,
};
use crate::dispatch::{AnyModel, MAX_DOF, compile};
use crate::errors::{ModelInUseError, UrdfError, dynamics_error, guard, load_error, model_error};

/// What a model knows about its chain besides the numbers the algorithms use.
pub(crate) struct ChainInfo {
    pub name: String,
    pub base: String,
    pub tip: String,
    pub joint_names: Vec<String>,
    pub link_names: Vec<String>,
    pub joint_types: Vec<&'static str>,
    pub limits: Vec<JointLimits<f64>>,
    pub warnings: Vec<String>,
    pub urdf_sha256: Option<String>,
}

/// A serial arm: an immutable chain with settable gravity and parameters.
///
/// Threads may share a model. A batch (arguments of shape `(T, dof)`) runs without the GIL on
/// a copy of the model taken when it starts, so setting `gravity` or `parameters` from another
/// thread meanwhile works and applies to later calls. A setter raises `ModelInUseError` only
/// while another thread is inside a call that keeps the model itself (building a controller or
/// an identification from it): set it after that call, or change a copy.
#[pyclass(module = "zerog", name = "Model")]
pub struct PyModel {
    pub(crate) inner: Box<dyn AnyModel>,
    pub(crate) info: Arc<ChainInfo>,
}

/// A path given as `str`, `bytes` or `os.PathLike`, as Python's own file functions take it:
/// `os.fsdecode` gives the `str` (bytes decoded as the file system does, undecodable bytes kept
/// as surrogate escapes), from which pyo3 recovers the exact bytes.
fn fs_path(path: &Bound<'_, PyAny>) -> PyResult<PathBuf> {
    let decoded = path.py().import("os")?.call_method1("fsdecode", (path,))?;
    decoded.extract()
}

impl PyModel {
    fn from_description(description: RobotDescription, urdf_text: Option<&str>) -> PyResult<Self> {
        let inner = compile(&description).map_err(UrdfError::new_err)?;
        let joints = &description.joints;
        let info = ChainInfo {
            joint_types: joints
                .iter()
                .map(|j| match (j.kind, j.continuous) {
                    (JointKind::Prismatic, _) => "prismatic",
                    (JointKind::Revolute, true) => "continuous",
                    (JointKind::Revolute, false) => "revolute",
                })
                .collect(),
            limits: joints.iter().map(|j| j.limits).collect(),
            warnings: description.warnings.iter().map(|w| w.to_string()).collect(),
            urdf_sha256: urdf_text.map(urdf_sha256),
            name: description.name,
            base: description.base,
            tip: description.tip,
            joint_names: description.joint_names,
            link_names: description.link_names,
        };
        Ok(Self {
            inner,
            info: Arc::new(info),
        })
    }

    fn load(text: &str, base: Option<&str>, tip: Option<&str>) -> PyResult<Self> {
        let selection = ChainSelection { base, tip };
        let description = RobotDescription::from_urdf_str(text, &selection).map_err(load_error)?;
        Self::from_description(description, Some(text))
    }

    /// The checks and the loop shared by every algorithm method: `K` arguments of shape
    /// `(dof,)` or `(T, dof)`, finite; the result in `out` or a new array, every value finite
    /// (an overflow is a DynamicsError). One state runs with the GIL held (it takes less time
    /// than releasing it); a batch runs without it, on a copy of the model, so that another
    /// thread may set gravity or parameters meanwhile (the batch uses the model as it was when
    /// it started).
    ///
    /// The model is borrowed only while Rust code runs with the GIL held, never while Python
    /// code (a conversion) may run, so a setter on another thread never finds it borrowed.
    fn run<'py, const K: usize>(
        slf: &Bound<'py, Self>,
        algorithm: Algorithm,
        args: [(&Bound<'py, PyAny>, &'static str); K],
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let py = slf.py();
        let dof = borrow(slf, algorithm.name())?.inner.dof();
        let mut converted: [Option<Input<'py>>; K] = [const { None }; K];
        for (slot, (obj, name)) in converted.iter_mut().zip(args) {
            *slot = Some(input(obj, name)?);
        }
        let inputs = converted.map(|i| i.expect("every argument converted"));
        let states = states(&inputs, dof)?;
        for i in &inputs {
            i.check_finite()?;
        }
        let shape = states.output_shape(&algorithm.output_shape(dof));
        let result = match out {
            Some(o) => output(o, &shape)?,
            None => new_output(py, algorithm.name(), &shape)?,
        };
        let evaluated = match states {
            States::One => {
                // Copied first, so an `out` that is also an input is read before it is written.
                let mut copies = [[0.0; MAX_DOF]; K];
                for (copy, i) in copies.iter_mut().zip(&inputs) {
                    copy[..dof].copy_from_slice(i.values());
                }
                let slices: [&[f64]; K] = std::array::from_fn(|k| &copies[k][..dof]);
                let model = borrow(slf, algorithm.name())?;
                // SAFETY: the inputs were copied above; `result` is float64 and C-contiguous.
                model
                    .inner
                    .evaluate(algorithm, &slices, unsafe { values_mut(&result) })
            }
            States::Batch(_) => {
                // Owned copies: without the GIL, other Python threads may touch the arrays.
                let mut copies: [Vec<f64>; K] = [const { Vec::new() }; K];
                for (copy, i) in copies.iter_mut().zip(&inputs) {
                    *copy = owned_copy(i)?;
                }
                let model = borrow(slf, algorithm.name())?.inner.clone_box();
                // SAFETY: the inputs were copied above; `result` is float64 and C-contiguous.
                let target = unsafe { values_mut(&result) };
                py.detach(|| {
                    let slices: [&[f64]; K] = std::array::from_fn(|k| copies[k].as_slice());
                    model.evaluate(algorithm, &slices, target)
                })
            }
        };
        evaluated.map_err(|e| {
            let state = matches!(states, States::Batch(_)).then_some(e.state);
            dynamics_error(algorithm.name(), state, e.error)
        })?;
        if shape.is_empty() && out.is_none() {
            // A scalar per state and one state: a Python float.
            // SAFETY: as above, and nothing else refers to `result` now.
            let value = unsafe { values_mut(&result) }[0];
            return Ok(PyFloat::new(py, value).into_any());
        }
        Ok(result.into_any())
    }

    fn limit_vector<'py>(
        &self,
        py: Python<'py>,
        pick: impl Fn(&JointLimits<f64>) -> Option<f64>,
    ) -> Bound<'py, PyArray1<f64>> {
        let v: Vec<f64> = self
            .info
            .limits
            .iter()
            .map(|l| pick(l).unwrap_or(f64::INFINITY))
            .collect();
        PyArray1::from_vec(py, v)
    }
}

/// The model for reading; `ModelInUseError` if another thread is changing it (only possible
/// without the GIL: the setters hold it).
fn borrow<'py>(slf: &Bound<'py, PyModel>, what: &str) -> PyResult<PyRef<'py, PyModel>> {
    slf.try_borrow().map_err(|_| {
        ModelInUseError::new_err(format!(
            "Model.{what}: the model is being changed by another thread; call it when the change is done"
        ))
    })
}

/// The model for changing; `ModelInUseError` if another thread holds it (a controller or an
/// identification being built from it), instead of pyo3's bare "Already borrowed".
fn borrow_mut<'py>(slf: &Bound<'py, PyModel>, what: &str) -> PyResult<PyRefMut<'py, PyModel>> {
    slf.try_borrow_mut().map_err(|_| {
        ModelInUseError::new_err(format!(
            "Model.{what}: the model is in use by another thread (a call that holds it is running); set it when that call is done, or set it on a copy (Model.copy()) and use the copy"
        ))
    })
}

#[pymethods]
impl PyModel {
    /// Loads the chain of a URDF file from `base` to `tip` (default: the root link, and the
    /// end of the only moving chain). `path` is a `str`, `bytes` or `os.PathLike`; what is not
    /// a regular file, or is larger than the loader's limit, is refused before it is read.
    #[staticmethod]
    #[pyo3(signature = (path, base=None, tip=None))]
    fn from_urdf(path: &Bound<'_, PyAny>, base: Option<&str>, tip: Option<&str>) -> PyResult<Self> {
        let path = fs_path(path)?;
        guard(|| {
            let text = read_urdf_file(&path).map_err(|e| match &e {
                LoadError::Io {
                    kind: std::io::ErrorKind::NotFound,
                    ..
                } => PyFileNotFoundError::new_err(e.to_string()),
                _ => load_error(e),
            })?;
            Self::load(&text, base, tip)
        })
    }

    /// Loads the chain of a URDF text.
    #[staticmethod]
    #[pyo3(signature = (text, base=None, tip=None))]
    fn from_urdf_string(text: &str, base: Option<&str>, tip: Option<&str>) -> PyResult<Self> {
        guard(|| Self::load(text, base, tip))
    }

    /// The embedded default robot, a KUKA KR 210 L150.
    #[staticmethod]
    fn default_robot() -> PyResult<Self> {
        guard(|| Self::load(DEFAULT_ROBOT_URDF, None, None))
    }

    /// The number of movable joints.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }

    /// The `<robot name>` of the URDF.
    #[getter]
    fn name(&self) -> &str {
        &self.info.name
    }

    /// The base link of the chain.
    #[getter]
    fn base(&self) -> &str {
        &self.info.base
    }

    /// The tip link of the chain.
    #[getter]
    fn tip(&self) -> &str {
        &self.info.tip
    }

    /// The movable joints, base to tip.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.info.joint_names.clone()
    }

    /// The link each joint moves.
    #[getter]
    fn link_names(&self) -> Vec<String> {
        self.info.link_names.clone()
    }

    /// `"revolute"`, `"continuous"` or `"prismatic"` for each joint.
    #[getter]
    fn joint_types(&self) -> Vec<&'static str> {
        self.info.joint_types.clone()
    }

    /// What was suspect in the URDF but still usable, one message each, naming the link or
    /// joint and the line: an element read once that appears twice (the first is used, as
    /// ROS's urdfdom reads it), a negative `<dynamics>` coefficient (not used: 0 in the
    /// model), an unknown effort or velocity limit, a locked off-chain joint, and the like.
    /// Loading never raises for these: read this list.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.info.warnings.clone()
    }

    /// SHA-256 of the URDF text (hex), for experiment records.
    #[getter]
    fn urdf_sha256(&self) -> Option<String> {
        self.info.urdf_sha256.clone()
    }

    /// Gravity in the base frame [m/s²], shape (3,); settable (zero is space mode).
    #[getter]
    fn gravity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.gravity())
    }

    /// Setting it checks the value (finite, |g| ≤ 1e3 m/s², ModelError otherwise); a batch
    /// running on another thread keeps the gravity it started with.
    #[setter]
    fn set_gravity(slf: &Bound<'_, Self>, value: &Bound<'_, PyAny>) -> PyResult<()> {
        guard(|| {
            let g = input(value, "gravity")?;
            if g.shape() != [3] {
                return Err(PyValueError::new_err(format!(
                    "gravity: expected shape (3,), got {}",
                    shape_str(g.shape())
                )));
            }
            g.check_finite()?;
            let v = g.values();
            let v = [v[0], v[1], v[2]];
            borrow_mut(slf, "gravity")?
                .inner
                .set_gravity(v)
                .map_err(|e| model_error("gravity", e))
        })
    }

    /// The 13 parameters of each link, `m, mx, my, mz, Ixx, Ixy, Ixz, Iyy, Iyz, Izz, Ia, fc,
    /// fv`, link after link: shape (13·dof,). Settable with that shape or (dof, 13).
    #[getter]
    fn parameters<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.parameters())
    }

    /// Setting it checks the values (finite, |value| ≤ 1e9 in SI units, masses, armatures
    /// and friction ≥ 0; ModelError naming the joint and value otherwise) and leaves the model
    /// unchanged on an error.
    #[setter]
    fn set_parameters(slf: &Bound<'_, Self>, value: &Bound<'_, PyAny>) -> PyResult<()> {
        guard(|| {
            let dof = borrow(slf, "parameters")?.inner.dof();
            let n = PARAMETERS_PER_LINK * dof;
            let p = input(value, "parameters")?;
            let shape = p.shape();
            if shape != [n] && shape != [dof, PARAMETERS_PER_LINK] {
                return Err(PyValueError::new_err(format!(
                    "parameters: expected shape ({n},) or ({dof}, {PARAMETERS_PER_LINK}) (13 per link), got {}",
                    shape_str(shape)
                )));
            }
            p.check_finite()?;
            let values = p.values().to_vec();
            borrow_mut(slf, "parameters")?
                .inner
                .set_parameters(&values)
                .map_err(|e| model_error("parameters", e))
        })
    }

    /// Per joint, the drive's constant torque offset [N m], shape (dof,): zero unless set
    /// (an identification with `torque_offsets=True` sets it). Inverse dynamics, the
    /// simulator and the controllers' feedforward add it, with the friction
    /// (`friction_torque` includes it); `gravity_torque` does not.
    #[getter]
    fn torque_offsets<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.torque_offsets())
    }

    /// Setting it checks the values (finite, |value| ≤ 1e9 N m) and leaves the model
    /// unchanged on an error.
    #[setter]
    fn set_torque_offsets(slf: &Bound<'_, Self>, value: &Bound<'_, PyAny>) -> PyResult<()> {
        guard(|| {
            let dof = borrow(slf, "torque_offsets")?.inner.dof();
            let p = input(value, "torque_offsets")?;
            if p.shape() != [dof] {
                return Err(PyValueError::new_err(format!(
                    "torque_offsets: expected shape ({dof},), got {}",
                    shape_str(p.shape())
                )));
            }
            p.check_finite()?;
            let values = p.values().to_vec();
            borrow_mut(slf, "torque_offsets")?
                .inner
                .set_torque_offsets(&values)
                .map_err(|e| model_error("torque_offsets", e))
        })
    }

    /// The name of each entry of `parameters`: `m_1, mx_1, …, fv_<dof>`.
    #[getter]
    fn parameter_names(&self) -> Vec<String> {
        (1..=self.inner.dof())
            .flat_map(|link| PARAMETER_NAMES.iter().map(move |p| format!("{p}_{link}")))
            .collect()
    }

    /// Lower and upper position limits, shape (dof, 2); ±inf where the URDF gives none.
    #[getter]
    fn position_limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let rows: Vec<Vec<f64>> = self
            .info
            .limits
            .iter()
            .map(|l| vec![l.lower, l.upper])
            .collect();
        PyArray2::from_vec2(py, &rows).map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// Velocity limits, shape (dof,); inf where unknown.
    #[getter]
    fn velocity_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.limit_vector(py, |l| l.velocity)
    }

    /// Effort (torque or force) limits, shape (dof,); inf where unknown.
    #[getter]
    fn effort_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.limit_vector(py, |l| l.effort)
    }

    /// `M(q) q̈ + C(q, q̇) q̇ + G(q)` (armature in M, no friction).
    #[pyo3(signature = (q, qd, qdd, *, out=None))]
    fn rnea<'py>(
        slf: &Bound<'py, Self>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        guard(|| {
            Self::run(
                slf,
                Algorithm::Rnea,
                [(q, "q"), (qd, "qd"), (qdd, "qdd")],
                out,
            )
        })
    }

    /// Equation (1): `rnea` plus friction `fc sign(q̇) + fv q̇`.
    #[pyo3(signature = (q, qd, qdd, *, out=None))]
    fn inverse_dynamics<'py>(
        slf: &Bound<'py, Self>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let args = [(q, "q"), (qd, "qd"), (qdd, "qdd")];
        guard(|| Self::run(slf, Algorithm::InverseDynamics, args, out))
    }

    /// `G(q)`.
    #[pyo3(signature = (q, *, out=None))]
    fn gravity_torque<'py>(
        slf: &Bound<'py, Self>,
        q: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        guard(|| Self::run(slf, Algorithm::GravityTorque, [(q, "q")], out))
    }

    /// `M(q)`, armature on the diagonal: shape (dof, dof).
    #[pyo3(signature = (q, *, out=None))]
    fn mass_matrix<'py>(
        slf: &Bound<'py, Self>,
        q: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        guard(|| Self::run(slf, Algorithm::MassMatrix, [(q, "q")], out))
    }

    /// The Christoffel-consistent `C(q, q̇)` (`Ṁ − 2C` skew): shape (dof, dof).
    #[pyo3(signature = (q, qd, *, out=None))]
    fn coriolis_matrix<'py>(
        slf: &Bound<'py, Self>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        guard(|| Self::run(slf, Algorithm::CoriolisMatrix, [(q, "q"), (qd, "qd")], out))
    }

    /// `q̈ = M⁻¹ (τ − C q̇ − G)` (no friction); DynamicsError where M is not positive definite.
    #[pyo3(signature = (q, qd, tau, *, out=None))]
    fn forward_dynamics<'py>(
        slf: &Bound<'py, Self>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let args = [(q, "q"), (qd, "qd"), (tau, "tau")];
        guard(|| Self::run(slf, Algorithm::ForwardDynamics, args, out))
    }

    /// `Y(q, q̇, q̈)` with `Y @ parameters == inverse_dynamics(q, q̇, q̈)`: shape (dof, 13·dof).
    #[pyo3(signature = (q, qd, qdd, *, out=None))]
    fn regressor<'py>(
        slf: &Bound<'py, Self>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let args = [(q, "q"), (qd, "qd"), (qdd, "qdd")];
        guard(|| Self::run(slf, Algorithm::Regressor, args, out))
    }

    /// `fc sign(q̇) + fv q̇` with `sign(0) = 0`.
    #[pyo3(signature = (qd, *, out=None))]
    fn friction_torque<'py>(
        slf: &Bound<'py, Self>,
        qd: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        guard(|| Self::run(slf, Algorithm::FrictionTorque, [(qd, "qd")], out))
    }

    /// `½ q̇ᵀ M(q) q̇` [J]: a float for one state, shape (T,) for a batch.
    #[pyo3(signature = (q, qd, *, out=None))]
    fn kinetic_energy<'py>(
        slf: &Bound<'py, Self>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        guard(|| Self::run(slf, Algorithm::KineticEnergy, [(q, "q"), (qd, "qd")], out))
    }

    /// Potential energy in the model's gravity [J], zero at the base origin.
    #[pyo3(signature = (q, *, out=None))]
    fn potential_energy<'py>(
        slf: &Bound<'py, Self>,
        q: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        guard(|| Self::run(slf, Algorithm::PotentialEnergy, [(q, "q")], out))
    }

    /// A copy with gravity zero (the space-mode model).
    fn without_gravity(&self) -> PyResult<Self> {
        guard(|| {
            let mut copy = self.copy();
            copy.inner
                .set_gravity([0.0; 3])
                .map_err(|e| model_error("gravity", e))?;
            Ok(copy)
        })
    }

    /// An independent copy.
    fn copy(&self) -> Self {
        Self {
            inner: self.inner.clone_box(),
            info: self.info.clone(),
        }
    }

    fn __copy__(&self) -> Self {
        self.copy()
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyDict>) -> Self {
        self.copy()
    }

    fn __repr__(&self) -> String {
        let g = self.inner.gravity();
        format!(
            "Model({:?}, dof={}, base={:?}, tip={:?}, gravity=[{}, {}, {}])",
            self.info.name,
            self.inner.dof(),
            self.info.base,
            self.info.tip,
            g[0],
            g[1],
            g[2]
        )
    }

    fn __str__(&self) -> String {
        format!("{:?}: {}", self.info.name, self.inner.display())
    }
}
