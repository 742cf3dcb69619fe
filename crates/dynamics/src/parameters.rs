//! The parameter vector `p` of equation (1): 13 numbers per link, in the order of DESIGN.md,
//! `m, mx, my, mz, Ixx, Ixy, Ixz, Iyy, Iyz, Izz, Ia, fc, fv`, with the first moment
//! `(mx, my, mz) = m·c` and the inertia about the joint (link-frame) origin, so that the
//! torque is linear in `p`: `τ = Y(q, q̇, q̈) p`.

use nalgebra::{Matrix3, Vector3};

use crate::Real;
use crate::inertia::BodyInertia;
use crate::model::{Drive, Model};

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
    /// First inertia entry `Ixx` (then Ixy, Ixz, Iyy, Iyz, Izz).
    pub const IXX: usize = 4;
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
        let p = &self.links[i];
        let body = BodyInertia {
            mass: p[0],
            first_moment: Vector3::new(p[1], p[2], p[3]),
            inertia: Matrix3::new(p[4], p[5], p[6], p[5], p[7], p[8], p[6], p[8], p[9]),
        };
        let drive = Drive {
            armature: p[10],
            coulomb: p[11],
            viscous: p[12],
        };
        (body, drive)
    }
}
