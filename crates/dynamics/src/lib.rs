//! # zerog-dynamics
//!
//! Rigid-body dynamics of serial robot arms for identification, control and firmware: RNEA,
//! gravity, the mass matrix (CRBA), the Christoffel-consistent Coriolis matrix, forward
//! dynamics, equation (1) with armature and friction, and the 13-parameter-per-link regressor.
//!
//! - `no_std`, and no algorithm allocates: every call writes into a [`Workspace`] made once.
//! - Generic over the scalar ([`Real`]: `f64`, `f32`) and the number of joints `N`.
//! - The `std` feature (default) adds URDF loading ([`RobotDescription`]), the embedded default
//!   robot ([`Model::default_robot`]) and load errors and warnings.
//!
//! Conventions (docs/ARCHITECTURE.md, "Conventions"): SI units, angles in radians, gravity a vector of the model (zero is
//! space mode), parameters per link `m, mx, my, mz, Ixx, Ixy, Ixz, Iyy, Iyz, Izz, Ia, fc, fv`
//! with the inertia about the joint frame's origin.
#![no_std]
#![warn(missing_docs)]

mod coriolis;
mod energy;
mod force_columns;
mod forward_dynamics;
mod gravity;
mod inertia;
mod inverse_dynamics;
mod joint_rotation;
mod kinematics;
mod mass_matrix;
mod model;
#[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
mod pair;
mod parameters;
mod regressor;
mod rnea;
mod scalar;
pub mod simulate;
pub mod spatial;
mod trig;
mod unroll;
mod workspace;

#[cfg(feature = "std")]
mod default_robot;
#[cfg(feature = "std")]
mod load_error;
#[cfg(feature = "std")]
mod urdf;
#[cfg(feature = "std")]
mod urdf_scan;

pub use coriolis::coriolis_matrix;
pub use energy::{kinetic_energy, potential_energy};
pub use forward_dynamics::{DynamicsError, forward_dynamics};
pub use gravity::gravity_torque;
pub use inertia::BodyInertia;
pub use inverse_dynamics::{friction_torque, inverse_dynamics};
pub use kinematics::body_poses;
pub use mass_matrix::mass_matrix;
pub use model::{
    Drive, Joint, JointKind, JointLimits, MAX_GRAVITY, MAX_OFFSET, MAX_PARAMETER, Model, ModelError,
};
pub use parameters::{PARAMETER_NAMES, PARAMETERS_PER_LINK, Parameters, index as parameter_index};
pub use regressor::{Regressor, regressor};
pub use rnea::rnea;
pub use scalar::Real;
pub use workspace::Workspace;

#[cfg(feature = "std")]
pub use default_robot::{DEFAULT_ROBOT_NAME, DEFAULT_ROBOT_URDF, default_robot_description};
#[cfg(feature = "std")]
pub use load_error::{DocumentLimit, LoadError, LoadWarning};
#[cfg(feature = "std")]
pub use urdf::{
    ChainSelection, MAX_URDF_ANGLE, MAX_URDF_FRICTION, MAX_URDF_INERTIA, MAX_URDF_MASS,
    MAX_URDF_OFFSET, RobotDescription, STANDARD_GRAVITY, read_urdf_file,
};
#[cfg(feature = "std")]
pub use urdf_scan::{
    MAX_URDF_ATTRIBUTES, MAX_URDF_BYTES, MAX_URDF_DEPTH, MAX_URDF_ELEMENTS, MAX_URDF_JOINTS,
    MAX_URDF_LINKS,
};

/// Re-exported so users name the same vector and matrix types.
pub use nalgebra;
