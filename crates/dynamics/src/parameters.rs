//! The parameter vector `p` of equation (1): 13 numbers per link, in the order of
//! docs/ARCHITECTURE.md ("Conventions"), `m, mx, my, mz, Ixx, Ixy, Ixz, Iyy, Iyz, Izz, Ia, fc,
//! fv`, with the first moment `(mx, my, mz) = m·c` and the inertia about the joint (link-frame)
//! origin, so that the torque is linear in `p`: `τ = Y(q, q̇, q̈) p`.
//!
//! The conversions between a [`Model`] and its parameters live here, not in `model.rs`: the
//! model does not depend on this module, only this module on the model.

use nalgebra::{Matrix3, Vector3};

use crate::Real;
use crate::inertia::BodyInertia;
use crate::model::{Drive, Model, ModelError};

/// Parameters per link.
pub const PARAMETERS_PER_LINK: usize = 13;

/// The names of the 13 per-link parameters, in vector order.
pub const PARAMETER_NAMES: [&str; PARAMETERS_PER_LINK] = [
    "m", "mx", "my", "mz", "Ixx", "Ixy", "Ixz", "Iyy", "Iyz", "Izz", "Ia", "fc", "fv",
];

/// Index of each parameter inside a link's block of 13.
pub mod index {
    /// Mass.
    pub const M: usize = 0;
    /// First moment, x (then y = 2, z = 3).
    pub const MX: usize = 1;
    /// First moment, y.
    pub const MY: usize = 2;
    /// First moment, z.
    pub const MZ: usize = 3;
    /// First inertia entry `Ixx` (then Ixy, Ixz, Iyy, Iyz, Izz).
    pub const IXX: usize = 4;
    /// Inertia entry `Ixy`.
    pub const IXY: usize = 5;
    /// Inertia entry `Ixz`.
    pub const IXZ: usize = 6;
    /// Inertia entry `Iyy`.
    pub const IYY: usize = 7;
    /// Inertia entry `Iyz`.
    pub const IYZ: usize = 8;
    /// Inertia entry `Izz`.
    pub const IZZ: usize = 9;
    /// Armature.
    pub const IA: usize = 10;
    /// Coulomb friction.
    pub const FC: usize = 11;
    /// Viscous friction.
    pub const FV: usize = 12;
}

/// `13·N` parameters, stored link by link.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Parameters<T: Real, const N: usize> {
    /// `links[i]` is the block of link `i` (the body moved by joint `i`).
    pub links: [[T; PARAMETERS_PER_LINK]; N],
}

impl<T: Real, const N: usize> Default for Parameters<T, N> {
    fn default() -> Self {
        Self {
            links: [[T::zero(); PARAMETERS_PER_LINK]; N],
        }
    }
}

impl<T: Real, const N: usize> Parameters<T, N> {
    /// Reads the parameters of every body and drive of a model.
    pub fn from_model(model: &Model<T, N>) -> Self {
        let mut p = Self::default();
        for (i, j) in model.joints().iter().enumerate() {
            let b = &j.body;
            let inertia = &b.inertia;
            p.links[i] = [
                b.mass,
                b.first_moment.x,
                b.first_moment.y,
                b.first_moment.z,
                inertia[(0, 0)],
                inertia[(0, 1)],
                inertia[(0, 2)],
                inertia[(1, 1)],
                inertia[(1, 2)],
                inertia[(2, 2)],
                j.drive.armature,
                j.drive.coulomb,
                j.drive.viscous,
            ];
        }
        p
    }

    /// Builds from a flat slice of length `13·N` (link by link); `None` if the length is wrong.
    pub fn from_slice(values: &[T]) -> Option<Self> {
        if values.len() != PARAMETERS_PER_LINK * N {
            return None;
        }
        let mut p = Self::default();
        for (i, block) in values.chunks_exact(PARAMETERS_PER_LINK).enumerate() {
            p.links[i].copy_from_slice(block);
        }
        Some(p)
    }

    /// The flat view, link by link (`13·N` values).
    pub fn as_slice(&self) -> &[T] {
        self.links.as_flattened()
    }

    /// The flat mutable view, link by link.
    pub fn as_mut_slice(&mut self) -> &mut [T] {
        self.links.as_flattened_mut()
    }

    /// The body inertia and drive of link `i`.
    pub fn link(&self, i: usize) -> (BodyInertia<T>, Drive<T>) {
        use index::*;
        let p = &self.links[i];
        let (xy, xz, yz) = (p[IXY], p[IXZ], p[IYZ]);
        let body = BodyInertia {
            mass: p[M],
            first_moment: Vector3::new(p[MX], p[MY], p[MZ]),
            inertia: Matrix3::new(p[IXX], xy, xz, xy, p[IYY], yz, xz, yz, p[IZZ]),
        };
        let drive = Drive {
            armature: p[IA],
            coulomb: p[FC],
            viscous: p[FV],
        };
        (body, drive)
    }
}

impl<T: Real, const N: usize> Model<T, N> {
    /// The 13-per-link parameter vector `m, mx, my, mz, Ixx, Ixy, Ixz, Iyy, Iyz, Izz, Ia, fc,
    /// fv` of every body.
    pub fn parameters(&self) -> Parameters<T, N> {
        Parameters::from_model(self)
    }

    /// Writes a parameter vector back into the model. Any real parameter vector is accepted,
    /// physically consistent or not (identification needs both), but it must be finite,
    /// within [`MAX_PARAMETER`](crate::MAX_PARAMETER), and its masses, armatures and friction
    /// coefficients must not be negative. On an error the model is unchanged.
    pub fn set_parameters(&mut self, p: &Parameters<T, N>) -> Result<(), ModelError> {
        let mut joints = *self.joints();
        for (i, j) in joints.iter_mut().enumerate() {
            let (body, drive) = p.link(i);
            j.body = body;
            j.drive = drive;
        }
        let offsets = *self.torque_offsets();
        *self = Self::new(joints, *self.gravity())?;
        self.set_torque_offsets(&offsets)
    }
}
