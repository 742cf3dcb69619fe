//! The orientation of a body in its parent at the current `q`, `E = R₀ · Rot(axis, q)`, kept in
//! factored form: for an axis-aligned joint on an un-rotated origin (nearly every joint of a
//! real arm) `E v` and `Eᵀ v` cost 6 operations instead of 15, which is most of what Pinocchio
//! gains by specialising joint types at compile time. When `R₀` is itself a turn about the
//! joint's axis by `φ`, the model folds it into the angle: the sine and cosine are of `q + φ`
//! and `R₀` is skipped.
//!
//! Two types, because the part that varies with `q` is what the [`Workspace`](crate::Workspace)
//! stores (a few words per joint, which the C header's storage sizes count), while the fixed
//! rotation and the axis stay in the model: [`JointAngle`] is that stored part, and
//! [`JointRotation`] is the whole rotation, the angle together with the joint it belongs to, so
//! that no caller has to pass the joint's fixed rotation and axis alongside. The module is
//! private: the types are `pub` only because the crate's traits name them.

use core::ops::Range;

use nalgebra::{Matrix3, Vector3};

use crate::Real;
use crate::model::Joint;
use crate::spatial::{
    AxisKind, CoordinatePlane, cross, dot, rotate, rotate_symmetric, turn_in_plane, unrotate,
};

/// The part of a joint's rotation that changes with `q`: which kind of turn, whether the fixed
/// rotation `R₀` is skipped, and the sine and cosine of the (offset) angle.
#[derive(Clone, Copy, Debug)]
pub struct JointAngle<T: Real> {
    turn: Turn,
    fixed_is_identity: bool,
    sin: T,
    cos: T,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Turn {
    X,
    Y,
    Z,
    General,
    /// A prismatic joint: no rotation beyond `R₀`.
    None,
}

impl<T: Real> JointAngle<T> {
    /// The identity (before the first evaluation).
    pub fn identity() -> Self {
        Self {
            turn: Turn::None,
            fixed_is_identity: true,
            sin: T::zero(),
            cos: T::one(),
        }
    }

    /// `R₀ · Rot(axis, θ)` from `sin θ`, `cos θ`, for an axis of kind `kind`.
    #[inline(always)]
    pub fn revolute(fixed_is_identity: bool, kind: AxisKind, sin: T, cos: T) -> Self {
        let turn = match kind {
            AxisKind::X => Turn::X,
            AxisKind::Y => Turn::Y,
            AxisKind::Z => Turn::Z,
            AxisKind::General => Turn::General,
        };
        Self {
            turn,
            fixed_is_identity,
            sin,
            cos,
        }
    }

    /// `R₀` alone (a prismatic joint).
    #[inline(always)]
    pub fn prismatic(fixed_is_identity: bool) -> Self {
        Self {
            turn: Turn::None,
            fixed_is_identity,
            sin: T::zero(),
            cos: T::one(),
        }
    }

    /// The rotation of `joint` (the joint this angle was computed for) at this angle.
    #[inline(always)]
    pub fn of(self, joint: &Joint<T>) -> JointRotation<'_, T> {
        JointRotation {
            angle: self,
            fixed: &joint.rotation,
            axis: &joint.axis,
        }
    }
}

/// `E = R₀ · Rot(axis, θ)` of one joint: its [`JointAngle`] and the joint's fixed rotation
/// `R₀` and unit axis.
#[derive(Clone, Copy, Debug)]
pub struct JointRotation<'a, T: Real> {
    angle: JointAngle<T>,
    fixed: &'a Matrix3<T>,
    axis: &'a Vector3<T>,
}

impl<T: Real> JointRotation<'_, T> {
    /// `Rot(axis, ±θ) v`, `s` being `±sin θ` (negative for the inverse).
    #[inline(always)]
    fn turn(&self, v: &Vector3<T>, s: T) -> Vector3<T> {
        let c = self.angle.cos;
        match self.angle.turn {
            Turn::X => {
                let (y, z) = turn_in_plane(c, s, v.y, v.z);
                Vector3::new(v.x, y, z)
            }
            Turn::Y => {
                let (z, x) = turn_in_plane(c, s, v.z, v.x);
                Vector3::new(x, v.y, z)
            }
            Turn::Z => {
                let (x, y) = turn_in_plane(c, s, v.x, v.y);
                Vector3::new(x, y, v.z)
            }
            // Rodrigues: v c + (a × v) s + a (a·v)(1 − c).
            Turn::General => {
                let axis = self.axis;
                v * c + cross(axis, v) * s + axis * (dot(axis, v) * (T::one() - c))
            }
            Turn::None => *v,
        }
    }

    /// For a turn about a coordinate axis on an un-rotated origin (`E = Rot(axis, θ)`, only a
    /// revolute joint's), the plane it turns in and `(cos θ, sin θ)`: `E v` is
    /// [`turn_in_plane`] of the plane's two components. `None` for any other rotation.
    #[inline(always)]
    pub(crate) fn coordinate_plane(&self) -> Option<(CoordinatePlane, T, T)> {
        let plane = match (self.angle.turn, self.angle.fixed_is_identity) {
            (Turn::X, true) => CoordinatePlane::Yz,
            (Turn::Y, true) => CoordinatePlane::Zx,
            (Turn::Z, true) => CoordinatePlane::Xy,
            _ => return None,
        };
        Some((plane, self.angle.cos, self.angle.sin))
    }

    /// `E v`: a child-frame vector in the parent frame.
    #[inline(always)]
    pub fn apply(&self, v: &Vector3<T>) -> Vector3<T> {
        let t = self.turn(v, self.angle.sin);
        if self.angle.fixed_is_identity {
            t
        } else {
            rotate(self.fixed, &t)
        }
    }

    /// `Eᵀ v`: a parent-frame vector in the child frame.
    #[inline(always)]
    pub fn apply_transpose(&self, v: &Vector3<T>) -> Vector3<T> {
        let u = if self.angle.fixed_is_identity {
            *v
        } else {
            unrotate(self.fixed, v)
        };
        self.turn(&u, -self.angle.sin)
    }

    /// `E v` for the vectors `k ∈ active` of `N` stored by component (`v[0][k]`, `v[1][k]`,
    /// `v[2][k]` is vector `k`): the joint's kind is dispatched once for all of them and the
    /// loop over vectors is branch-free, so independent vectors interleave. Same rounding as
    /// [`JointRotation::apply`]. The others (the mass matrix's columns that have not started)
    /// are left alone.
    #[inline(always)]
    pub fn apply_columns<const N: usize>(&self, v: &mut [[T; N]; 3], active: Range<usize>) {
        self.turn_columns(v, active.clone(), self.angle.sin);
        if !self.angle.fixed_is_identity {
            for_each_column(v, active, |u| rotate(self.fixed, u));
        }
    }

    /// `Eᵀ v` for the vectors `k ∈ active`, as [`JointRotation::apply_columns`]; same rounding
    /// as [`JointRotation::apply_transpose`].
    #[inline(always)]
    pub fn apply_transpose_columns<const N: usize>(
        &self,
        v: &mut [[T; N]; 3],
        active: Range<usize>,
    ) {
        if !self.angle.fixed_is_identity {
            for_each_column(v, active.clone(), |u| unrotate(self.fixed, u));
        }
        self.turn_columns(v, active, -self.angle.sin);
    }

    /// `Rot(axis, ±θ) v` for the vectors `k ∈ active` (`s` is `±sin θ`).
    #[inline(always)]
    fn turn_columns<const N: usize>(&self, v: &mut [[T; N]; 3], active: Range<usize>, s: T) {
        let c = self.angle.cos;
        let [x, y, z] = v;
        match self.angle.turn {
            Turn::X => {
                for k in active {
                    (y[k], z[k]) = turn_in_plane(c, s, y[k], z[k]);
                }
            }
            Turn::Y => {
                for k in active {
                    (z[k], x[k]) = turn_in_plane(c, s, z[k], x[k]);
                }
            }
            Turn::Z => {
                for k in active {
                    (x[k], y[k]) = turn_in_plane(c, s, x[k], y[k]);
                }
            }
            Turn::General => for_each_column(v, active, |u| self.turn(u, s)),
            Turn::None => {}
        }
    }

    /// `E S Eᵀ` for a symmetric `S` (an inertia moved to the parent's axes).
    #[inline(always)]
    pub fn apply_symmetric(&self, s: &Matrix3<T>) -> Matrix3<T> {
        let turned = match self.angle.turn {
            Turn::X => self.turn_symmetric_in_plane(s, 1, 2),
            Turn::Y => self.turn_symmetric_in_plane(s, 2, 0),
            Turn::Z => self.turn_symmetric_in_plane(s, 0, 1),
            Turn::General => sandwich(s, |v| self.turn(v, self.angle.sin)),
            Turn::None => *s,
        };
        if self.angle.fixed_is_identity {
            turned
        } else {
            rotate_symmetric(self.fixed, &turned)
        }
    }

    /// `Rot S Rotᵀ` for a turn in the coordinate plane `(i, j)` (`vᵢ ← c vᵢ − s vⱼ`,
    /// `vⱼ ← s vᵢ + c vⱼ`): the entries off the plane rotate as a pair, the one on the axis
    /// stays, and the in-plane block turns by the double angle. 23 operations instead of the 36
    /// of turning the columns and then the rows.
    #[inline(always)]
    fn turn_symmetric_in_plane(&self, m: &Matrix3<T>, i: usize, j: usize) -> Matrix3<T> {
        let k = 3 - i - j;
        let (c, s) = (self.angle.cos, self.angle.sin);
        let (cos2, sin2) = (c * c - s * s, (c + c) * s);
        let half = T::lit(0.5);
        let mean = (m[(i, i)] + m[(j, j)]) * half;
        let deviation = (m[(i, i)] - m[(j, j)]) * half;
        let d = deviation * cos2 - m[(i, j)] * sin2;
        let ij = deviation * sin2 + m[(i, j)] * cos2;
        let ik = c * m[(i, k)] - s * m[(j, k)];
        let jk = s * m[(i, k)] + c * m[(j, k)];
        let mut out = Matrix3::zeros();
        out[(i, i)] = mean + d;
        out[(j, j)] = mean - d;
        out[(k, k)] = m[(k, k)];
        (out[(i, j)], out[(j, i)]) = (ij, ij);
        (out[(i, k)], out[(k, i)]) = (ik, ik);
        (out[(j, k)], out[(k, j)]) = (jk, jk);
        out
    }

    /// The full matrix `E`.
    #[inline(always)]
    pub fn matrix(&self) -> Matrix3<T> {
        let o = T::one();
        let z = T::zero();
        Matrix3::from_columns(&[
            self.apply(&Vector3::new(o, z, z)),
            self.apply(&Vector3::new(z, o, z)),
            self.apply(&Vector3::new(z, z, o)),
        ])
    }
}

/// `vₖ ← map(vₖ)` for the vectors `k ∈ active` of `N` stored by component.
#[inline(always)]
fn for_each_column<T: Real, const N: usize>(
    v: &mut [[T; N]; 3],
    active: Range<usize>,
    map: impl Fn(&Vector3<T>) -> Vector3<T>,
) {
    let [x, y, z] = v;
    for k in active {
        let t = map(&Vector3::new(x[k], y[k], z[k]));
        (x[k], y[k], z[k]) = (t.x, t.y, t.z);
    }
}

/// `R S Rᵀ` for a symmetric `S`, with `rotate(v) = R v`: `R S Rᵀ = R (R S)ᵀ`, so the columns
/// of `S` are rotated, then the columns of the transpose (the rows of `R S`).
#[inline(always)]
fn sandwich<T: Real>(m: &Matrix3<T>, rotate: impl Fn(&Vector3<T>) -> Vector3<T>) -> Matrix3<T> {
    let rs = Matrix3::from_columns(&[
        rotate(&m.column(0).into_owned()),
        rotate(&m.column(1).into_owned()),
        rotate(&m.column(2).into_owned()),
    ]);
    let t = rs.transpose();
    Matrix3::from_columns(&[
        rotate(&t.column(0).into_owned()),
        rotate(&t.column(1).into_owned()),
        rotate(&t.column(2).into_owned()),
    ])
}
