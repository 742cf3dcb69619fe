//! Reference trajectories from Python: `FourierTrajectory`, `QuinticMove`, `Hold`. Each is
//! kept as its numbers (any joint count) and compiled for the controller's joint count when a
//! controller is built; `sample(t)` evaluates it the way the controller will.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use zerog_controllers::{
    ConfigError as RustConfigError, FourierTrajectory, Hold, QuinticMove, Reference,
    ReferenceSample,
};
use zerog_dynamics::nalgebra::SVector;

use crate::arrays::{input, new_output, shape_str, values_mut};
use crate::dispatch::{MAX_DOF, with_dof};
use crate::errors::{ConfigError, guard};

/// The most harmonics a Fourier trajectory may have here: shorter ones are padded with zero
/// coefficients, which add exactly nothing (so one compiled type serves every count).
pub(crate) const MAX_HARMONICS: usize = 10;

/// A reference's numbers, independent of the compiled joint count.
#[derive(Clone, Debug)]
pub(crate) enum ReferenceSpec {
    Fourier {
        fundamental: f64,
        offset: Vec<f64>,
        /// `a[i][l]`, joint `i`, harmonic `l + 1`.
        a: Vec<Vec<f64>>,
        b: Vec<Vec<f64>>,
        starting_at: bool,
    },
    Quintic {
        start: Vec<f64>,
        goal: Vec<f64>,
        start_time: f64,
        duration: f64,
    },
    Hold {
        position: Vec<f64>,
    },
}

/// A reference compiled for `N` joints: one type for every kind, so a controller type does not
/// multiply by the reference kinds.
#[derive(Clone, Debug)]
pub(crate) enum AnyReference<const N: usize> {
    Fourier(FourierTrajectory<f64, N, MAX_HARMONICS>),
    Quintic(QuinticMove<f64, N>),
    Hold(Hold<f64, N>),
}

impl<const N: usize> Reference<f64, N> for AnyReference<N> {
    #[inline]
    fn sample(&self, t: f64) -> ReferenceSample<f64, N> {
        match self {
            AnyReference::Fourier(r) => r.sample(t),
            AnyReference::Quintic(r) => r.sample(t),
            AnyReference::Hold(r) => r.sample(t),
        }
    }
}

impl ReferenceSpec {
    pub fn dof(&self) -> usize {
        match self {
            ReferenceSpec::Fourier { offset, .. } => offset.len(),
            ReferenceSpec::Quintic { start, .. } => start.len(),
            ReferenceSpec::Hold { position } => position.len(),
        }
    }

    /// The reference for `N` joints (`N == self.dof()`, checked by the caller).
    pub fn compile<const N: usize>(&self) -> Result<AnyReference<N>, RustConfigError> {
        let v = |x: &[f64]| SVector::<f64, N>::from_column_slice(x);
        Ok(match self {
            ReferenceSpec::Fourier {
                fundamental,
                offset,
                a,
                b,
                starting_at,
            } => {
                let pad = |c: &[Vec<f64>]| -> [[f64; MAX_HARMONICS]; N] {
                    std::array::from_fn(|i| {
                        std::array::from_fn(|l| c[i].get(l).copied().unwrap_or(0.0))
                    })
                };
                let (a, b) = (pad(a), pad(b));
                AnyReference::Fourier(if *starting_at {
                    FourierTrajectory::starting_at(*fundamental, v(offset), a, b)?
                } else {
                    FourierTrajectory::new(*fundamental, v(offset), a, b)?
                })
            }
            ReferenceSpec::Quintic {
                start,
                goal,
                start_time,
                duration,
            } => {
                AnyReference::Quintic(QuinticMove::new(v(start), v(goal), *start_time, *duration)?)
            }
            ReferenceSpec::Hold { position } => AnyReference::Hold(Hold::new(v(position))?),
        })
    }

    /// Checks the numbers by compiling once.
    fn validated(self) -> PyResult<Self> {
        let dof = self.dof();
        let checked = with_dof!(dof, N => self.compile::<N>().map(|_| ()).map_err(config_error),
        _ => Err(PyValueError::new_err(format!(
            "a reference of {dof} joints: expected 1 to {MAX_DOF}"
        ))));
        checked.map(|_| self)
    }
}

pub(crate) fn config_error(e: RustConfigError) -> PyErr {
    ConfigError::new_err(e.to_string())
}

/// A `(dof,)` vector argument.
pub(crate) fn vector(obj: &Bound<'_, PyAny>, name: &'static str) -> PyResult<Vec<f64>> {
    let a = input(obj, name)?;
    if a.shape().len() != 1 || !(1..=MAX_DOF).contains(&a.shape()[0]) {
        return Err(PyValueError::new_err(format!(
            "{name}: expected shape (dof,) with 1 <= dof <= {MAX_DOF}, got {}",
            shape_str(a.shape())
        )));
    }
    Ok(a.values().to_vec())
}

/// A `(dof, H)` coefficient argument, `1 <= H <= MAX_HARMONICS`.
fn coefficients(obj: &Bound<'_, PyAny>, name: &'static str, dof: usize) -> PyResult<Vec<Vec<f64>>> {
    let a = input(obj, name)?;
    match *a.shape() {
        [n, h] if n == dof && (1..=MAX_HARMONICS).contains(&h) => {
            Ok(a.values().chunks(h).map(<[f64]>::to_vec).collect())
        }
        _ => Err(PyValueError::new_err(format!(
            "{name}: expected shape ({dof}, H) with 1 <= H <= {MAX_HARMONICS} harmonics, got {}",
            shape_str(a.shape())
        ))),
    }
}

fn same_length(name: &str, v: &[f64], dof: usize) -> PyResult<()> {
    if v.len() == dof {
        Ok(())
    } else {
        Err(PyValueError::new_err(format!(
            "{name}: expected shape ({dof},), got ({},)",
            v.len()
        )))
    }
}

/// A desired joint trajectory: `sample(t)` gives `(q_d, q̇_d, q̈_d)`.
#[pyclass(module = "zerog", name = "Reference", subclass, frozen)]
pub struct PyReference {
    pub(crate) spec: ReferenceSpec,
}

#[pymethods]
impl PyReference {
    /// The number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.spec.dof()
    }

    /// `(q_d, q̇_d, q̈_d)` at time `t` [s]: arrays of shape (dof,), or (T, dof) for `t` of
    /// shape (T,).
    fn sample<'py>(&self, py: Python<'py>, t: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyTuple>> {
        guard(|| {
            let times = input(t, "t")?;
            times.check_finite()?;
            match times.shape() {
                [] | [_] => {}
                s => {
                    return Err(PyValueError::new_err(format!(
                        "t: expected a time or shape (T,), got {}",
                        shape_str(s)
                    )));
                }
            }
            let dof = self.spec.dof();
            let shape = match times.shape() {
                [t] => vec![*t, dof],
                _ => vec![dof],
            };
            let arrays = [
                new_output(py, "sample (q_d)", &shape)?,
                new_output(py, "sample (qd_d)", &shape)?,
                new_output(py, "sample (qdd_d)", &shape)?,
            ];
            {
                // SAFETY: three new float64 C-contiguous arrays, no other view of them alive;
                // `times` is another array, read before any Python code can run.
                let [q, qd, qdd] = arrays.each_ref().map(|a| unsafe { values_mut(a) });
                with_dof!(dof, N => {
                    let r = self.spec.compile::<N>().map_err(config_error)?;
                    for (k, &t) in times.values().iter().enumerate() {
                        let s = r.sample(t);
                        // The constructors bound every sample; only the phase `w_f t` of a
                        // time near the largest float can still overflow.
                        if !s.q.iter().chain(&s.qd).chain(&s.qdd).all(|x| x.is_finite()) {
                            return Err(PyValueError::new_err(format!(
                                "t{} is {t}: the reference is not finite there (the phase overflows): expected a time within the float range divided by the frequency",
                                if shape.len() == 2 { format!("[{k}]") } else { String::new() }
                            )));
                        }
                        let at = k * dof..(k + 1) * dof;
                        q[at.clone()].copy_from_slice(s.q.as_slice());
                        qd[at.clone()].copy_from_slice(s.qd.as_slice());
                        qdd[at].copy_from_slice(s.qdd.as_slice());
                    }
                }, _ => unreachable!("validated at construction"));
            }
            PyTuple::new(py, arrays)
        })
    }

    fn __repr__(&self) -> String {
        match &self.spec {
            ReferenceSpec::Fourier { fundamental, a, .. } => format!(
                "FourierTrajectory(dof={}, harmonics={}, fundamental={fundamental} rad/s)",
                self.spec.dof(),
                a[0].len()
            ),
            ReferenceSpec::Quintic {
                start_time,
                duration,
                ..
            } => format!(
                "QuinticMove(dof={}, start_time={start_time} s, duration={duration} s)",
                self.spec.dof()
            ),
            ReferenceSpec::Hold { .. } => format!("Hold(dof={})", self.spec.dof()),
        }
    }
}

pub(crate) fn fourier(
    fundamental: f64,
    offset: &Bound<'_, PyAny>,
    a: &Bound<'_, PyAny>,
    b: &Bound<'_, PyAny>,
    starting_at: bool,
) -> PyResult<PyClassInitializer<PyFourierTrajectory>> {
    let offset = vector(offset, if starting_at { "start" } else { "offset" })?;
    let dof = offset.len();
    let (a, b) = (coefficients(a, "a", dof)?, coefficients(b, "b", dof)?);
    if a[0].len() != b[0].len() {
        return Err(PyValueError::new_err(format!(
            "b: expected as many harmonics as a ({}), got {}",
            a[0].len(),
            b[0].len()
        )));
    }
    let spec = ReferenceSpec::Fourier {
        fundamental,
        offset,
        a,
        b,
        starting_at,
    }
    .validated()?;
    Ok(PyClassInitializer::from(PyReference { spec }).add_subclass(PyFourierTrajectory))
}

/// Eq. (10), corrected: `q_i(t) = q_i0 + Σ_l (a_il/(w_f l)) sin(w_f l t) − (b_il/(w_f l))
/// cos(w_f l t)`; `a`, `b` of shape (dof, H) are velocity amplitudes [rad/s].
#[pyclass(module = "zerog", name = "FourierTrajectory", extends = PyReference, frozen)]
pub struct PyFourierTrajectory;

#[pymethods]
impl PyFourierTrajectory {
    #[new]
    fn new(
        fundamental: f64,
        offset: &Bound<'_, PyAny>,
        a: &Bound<'_, PyAny>,
        b: &Bound<'_, PyAny>,
    ) -> PyResult<PyClassInitializer<Self>> {
        guard(|| fourier(fundamental, offset, a, b, false))
    }

    /// The same trajectory shifted so that `q(0) = start` (eq. 15).
    #[staticmethod]
    fn starting_at(
        py: Python<'_>,
        fundamental: f64,
        start: &Bound<'_, PyAny>,
        a: &Bound<'_, PyAny>,
        b: &Bound<'_, PyAny>,
    ) -> PyResult<Py<Self>> {
        guard(|| Py::new(py, fourier(fundamental, start, a, b, true)?))
    }
}

/// A rest-to-rest quintic move from `start` to `goal` over `duration` [s] from `start_time`.
#[pyclass(module = "zerog", name = "QuinticMove", extends = PyReference, frozen)]
pub struct PyQuinticMove;

#[pymethods]
impl PyQuinticMove {
    #[new]
    fn new(
        start: &Bound<'_, PyAny>,
        goal: &Bound<'_, PyAny>,
        start_time: f64,
        duration: f64,
    ) -> PyResult<PyClassInitializer<Self>> {
        guard(|| {
            let start = vector(start, "start")?;
            let goal = vector(goal, "goal")?;
            same_length("goal", &goal, start.len())?;
            let spec = ReferenceSpec::Quintic {
                start,
                goal,
                start_time,
                duration,
            }
            .validated()?;
            Ok(PyClassInitializer::from(PyReference { spec }).add_subclass(Self))
        })
    }
}

/// Holding still at `position`.
#[pyclass(module = "zerog", name = "Hold", extends = PyReference, frozen)]
pub struct PyHold;

#[pymethods]
impl PyHold {
    #[new]
    fn new(position: &Bound<'_, PyAny>) -> PyResult<PyClassInitializer<Self>> {
        guard(|| {
            let spec = ReferenceSpec::Hold {
                position: vector(position, "position")?,
            }
            .validated()?;
            Ok(PyClassInitializer::from(PyReference { spec }).add_subclass(Self))
        })
    }
}
