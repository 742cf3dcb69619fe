//! From the runtime joint count of a URDF to the compiled models: one monomorphised
//! `Model<f64, N>` per supported `N`, behind an object-safe trait, so each Python call costs one
//! virtual call and then runs fixed-size code.

use std::any::Any;

use zerog_dynamics::nalgebra::Vector3;
use zerog_dynamics::{LoadError, Model, ModelError, Parameters, RobotDescription};

use crate::algorithms::{Algorithm, StateError, evaluate};

/// The joint counts the Python front is compiled for.
pub(crate) const MAX_DOF: usize = 12;

/// A model of any supported joint count.
pub(crate) trait AnyModel: Send + Sync {
    fn dof(&self) -> usize;
    fn evaluate(
        &self,
        algorithm: Algorithm,
        inputs: &[&[f64]],
        out: &mut [f64],
    ) -> Result<(), StateError>;
    fn gravity(&self) -> [f64; 3];
    fn set_gravity(&mut self, g: [f64; 3]) -> Result<(), ModelError>;
    fn parameters(&self) -> Vec<f64>;
    /// `values` has `13·dof` entries (checked by the caller).
    fn set_parameters(&mut self, values: &[f64]) -> Result<(), ModelError>;
    /// Per joint, the drive's constant torque offset [N m].
    fn torque_offsets(&self) -> Vec<f64>;
    /// `values` has `dof` entries (checked by the caller).
    fn set_torque_offsets(&mut self, values: &[f64]) -> Result<(), ModelError>;
    fn clone_box(&self) -> Box<dyn AnyModel>;
    /// The `Model<f64, N>` inside, for bindings that need the compiled joint count (the
    /// controllers).
    fn as_any(&self) -> &dyn Any;
    fn display(&self) -> String;
}

impl<const N: usize> AnyModel for Model<f64, N> {
    fn dof(&self) -> usize {
        N
    }

    fn evaluate(
        &self,
        algorithm: Algorithm,
        inputs: &[&[f64]],
        out: &mut [f64],
    ) -> Result<(), StateError> {
        evaluate(self, algorithm, inputs, out)
    }

    fn gravity(&self) -> [f64; 3] {
        let g = Model::gravity(self);
        [g.x, g.y, g.z]
    }

    fn set_gravity(&mut self, g: [f64; 3]) -> Result<(), ModelError> {
        Model::set_gravity(self, Vector3::from(g))
    }

    fn parameters(&self) -> Vec<f64> {
        Model::parameters(self).as_slice().to_vec()
    }

    fn set_parameters(&mut self, values: &[f64]) -> Result<(), ModelError> {
        let p = Parameters::<f64, N>::from_slice(values).expect("length checked by the caller");
        Model::set_parameters(self, &p)
    }

    fn torque_offsets(&self) -> Vec<f64> {
        Model::torque_offsets(self).to_vec()
    }

    fn set_torque_offsets(&mut self, values: &[f64]) -> Result<(), ModelError> {
        let offsets: [f64; N] = values.try_into().expect("length checked by the caller");
        Model::set_torque_offsets(self, &offsets)
    }

    fn clone_box(&self) -> Box<dyn AnyModel> {
        Box::new(self.clone())
    }

    fn as_any(&self) -> &dyn Any {
        self
    }

    fn display(&self) -> String {
        self.to_string()
    }
}

/// Runs `$body` with `$n` bound as a `const` of the value of `$dof`, for every supported joint
/// count; `$otherwise` for the rest.
macro_rules! with_dof {
    ($dof:expr, $n:ident => $body:expr, _ => $otherwise:expr) => {
        with_dof!(@arms $dof, $n, $body, $otherwise, 1 2 3 4 5 6 7 8 9 10 11 12)
    };
    (@arms $dof:expr, $n:ident, $body:expr, $otherwise:expr, $($k:literal)*) => {
        match $dof {
            $( $k => { const $n: usize = $k; $body } )*
            _ => $otherwise,
        }
    };
}
pub(crate) use with_dof;

/// The compiled model of a chain.
pub(crate) fn compile(description: &RobotDescription) -> Result<Box<dyn AnyModel>, String> {
    let dof = description.dof();
    let to_box = |r: Result<Box<dyn AnyModel>, LoadError>| r.map_err(|e| e.to_string());
    with_dof!(dof, N => to_box(description.to_model::<f64, N>().map(|m| Box::new(m) as Box<dyn AnyModel>)),
    _ => Err(format!(
        "the chain from {:?} to {:?} has {dof} movable joints; the Python package is compiled for 1 to {MAX_DOF}",
        description.base, description.tip
    )))
}
