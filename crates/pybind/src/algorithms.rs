//! The dynamics algorithms the Python `Model` exposes, described once each (its arguments and
//! the shape of its result) and evaluated over any number of states by one generic loop, so
//! every method has the same batching, checking and `out=` handling.

use zerog_dynamics::nalgebra::{SMatrix, SVector};
use zerog_dynamics::{
    DynamicsError, Model, PARAMETERS_PER_LINK, Regressor, Workspace, coriolis_matrix,
    forward_dynamics, friction_torque, gravity_torque, inverse_dynamics, kinetic_energy,
    mass_matrix, potential_energy, regressor, rnea,
};

/// One algorithm of the model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Algorithm {
    Rnea,
    InverseDynamics,
    GravityTorque,
    MassMatrix,
    CoriolisMatrix,
    ForwardDynamics,
    Regressor,
    FrictionTorque,
    KineticEnergy,
    PotentialEnergy,
}

impl Algorithm {
    /// The Python method's name (used in error messages).
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::Rnea => "rnea",
            Algorithm::InverseDynamics => "inverse_dynamics",
            Algorithm::GravityTorque => "gravity_torque",
            Algorithm::MassMatrix => "mass_matrix",
            Algorithm::CoriolisMatrix => "coriolis_matrix",
            Algorithm::ForwardDynamics => "forward_dynamics",
            Algorithm::Regressor => "regressor",
            Algorithm::FrictionTorque => "friction_torque",
            Algorithm::KineticEnergy => "kinetic_energy",
            Algorithm::PotentialEnergy => "potential_energy",
        }
    }

    /// The shape of the result for one state of an arm of `dof` joints.
    pub fn output_shape(self, dof: usize) -> Vec<usize> {
        match self {
            Algorithm::MassMatrix | Algorithm::CoriolisMatrix => vec![dof, dof],
            Algorithm::Regressor => vec![dof, PARAMETERS_PER_LINK * dof],
            Algorithm::KineticEnergy | Algorithm::PotentialEnergy => vec![],
            _ => vec![dof],
        }
    }
}

/// Why a state of a batch has no result.
pub(crate) struct StateError {
    pub state: usize,
    pub error: DynamicsError,
}

/// Copies an N×M matrix into row-major (numpy C order) storage; nalgebra is column-major.
fn write_row_major<const R: usize, const C: usize>(out: &mut [f64], m: &SMatrix<f64, R, C>) {
    for i in 0..R {
        for j in 0..C {
            out[i * C + j] = m[(i, j)];
        }
    }
}

/// Evaluates `algorithm` for every state: `inputs[k]` holds argument `k` of every state,
/// state after state (`N` values each); `out` receives the results state after state. The
/// first state whose result is not finite (finite inputs that overflow) or has none (forward
/// dynamics) is an error; `out` then holds the states before it and garbage from it on.
pub(crate) fn evaluate<const N: usize>(
    model: &Model<f64, N>,
    algorithm: Algorithm,
    inputs: &[&[f64]],
    out: &mut [f64],
) -> Result<(), StateError> {
    let per_state: usize = algorithm.output_shape(N).iter().product();
    let states = inputs.first().map_or(0, |a| a.len() / N);
    debug_assert!(inputs.iter().all(|a| a.len() == states * N));
    debug_assert_eq!(out.len(), states * per_state);
    let mut ws = Workspace::<f64, N>::new();
    // The regressor is N·13N numbers: on the heap only for the algorithm that needs it.
    let mut y =
        (algorithm == Algorithm::Regressor).then(|| Box::new(Regressor::<f64, N>::default()));
    for s in 0..states {
        let arg = |k: usize| SVector::<f64, N>::from_column_slice(&inputs[k][s * N..(s + 1) * N]);
        let o = &mut out[s * per_state..(s + 1) * per_state];
        match algorithm {
            Algorithm::Rnea => {
                o.copy_from_slice(rnea(model, &mut ws, &arg(0), &arg(1), &arg(2)).as_slice())
            }
            Algorithm::InverseDynamics => o.copy_from_slice(
                inverse_dynamics(model, &mut ws, &arg(0), &arg(1), &arg(2)).as_slice(),
            ),
            Algorithm::GravityTorque => {
                o.copy_from_slice(gravity_torque(model, &mut ws, &arg(0)).as_slice())
            }
            Algorithm::MassMatrix => write_row_major(o, &mass_matrix(model, &arg(0))),
            Algorithm::CoriolisMatrix => {
                write_row_major(o, &coriolis_matrix(model, &mut ws, &arg(0), &arg(1)))
            }
            Algorithm::ForwardDynamics => {
                let qdd = forward_dynamics(model, &mut ws, &arg(0), &arg(1), &arg(2))
                    .map_err(|error| StateError { state: s, error })?;
                o.copy_from_slice(qdd.as_slice());
            }
            Algorithm::Regressor => {
                let y = y.as_deref_mut().expect("allocated for the regressor");
                regressor(model, &mut ws, &arg(0), &arg(1), &arg(2), y);
                o.copy_from_slice(y.as_row_major());
            }
            Algorithm::FrictionTorque => {
                o.copy_from_slice(friction_torque(model, &arg(0)).as_slice())
            }
            Algorithm::KineticEnergy => o[0] = kinetic_energy(model, &arg(0), &arg(1)),
            Algorithm::PotentialEnergy => o[0] = potential_energy(model, &mut ws, &arg(0)),
        }
        // The algorithms return plain numbers (they are the servo path, which never branches
        // on its data); finite inputs so large that the arithmetic overflows give NaN or inf,
        // which a caller from outside must not get as an answer.
        if !o.iter().all(|x| x.is_finite()) {
            return Err(StateError {
                state: s,
                error: DynamicsError::NonFiniteResult,
            });
        }
    }
    Ok(())
}
