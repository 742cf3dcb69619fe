//! Small pieces of 3-D algebra the algorithms share: rotations about a joint axis, skew
//! matrices, and moving a rigid body's inertia from one frame to another. Everything works on
//! 3-vectors and 3×3 rotations rather than 6×6 spatial matrices, which is where the speed of a
//! serial-chain recursion comes from.

use core::ops::{Add, Mul, Range, Sub};

use nalgebra::{Matrix3, Vector3};

use crate::Real;

/// The cross-product matrix: `skew(a) * b == a × b`.
#[inline(always)]
pub fn skew<T: Real>(a: &Vector3<T>) -> Matrix3<T> {
    let z = T::zero();
    Matrix3::new(z, -a.z, a.y, a.z, z, -a.x, -a.y, a.x, z)
}

/// Which coordinate axis a joint turns or slides along. Axis-aligned joints (nearly all real
/// arms) get a rotation with four non-trivial entries instead of a full Rodrigues formula.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AxisKind {
    /// `+x`
    X,
    /// `+y`
    Y,
    /// `+z`
    Z,
    /// Any other unit vector.
    General,
}

impl AxisKind {
    /// Classifies a unit axis; only exact `+x`, `+y`, `+z` are specialised.
    pub fn of<T: Real>(axis: &Vector3<T>) -> Self {
        let (o, z) = (T::one(), T::zero());
        if axis.x == o && axis.y == z && axis.z == z {
            AxisKind::X
        } else if axis.x == z && axis.y == o && axis.z == z {
            AxisKind::Y
        } else if axis.x == z && axis.y == z && axis.z == o {
            AxisKind::Z
        } else {
            AxisKind::General
        }
    }
}

impl AxisKind {
    /// `m · axis` for this `axis` of this kind: a column of `m` for a coordinate axis.
    #[inline(always)]
    pub(crate) fn matrix_times<T: Real>(self, m: &Matrix3<T>, axis: &Vector3<T>) -> Vector3<T> {
        match self {
            AxisKind::X => m.column(0).into_owned(),
            AxisKind::Y => m.column(1).into_owned(),
            AxisKind::Z => m.column(2).into_owned(),
            AxisKind::General => rotate(m, axis),
        }
    }

    /// `axis · vₖ` into `out[k]` for the vectors `k ≥ first` of `N` stored by component (as in
    /// [`JointRotation::apply_columns`]): one component for a coordinate axis.
    #[inline(always)]
    pub(crate) fn dot_columns<T: Real, const N: usize>(
        self,
        axis: &Vector3<T>,
        v: &[[T; N]; 3],
        first: usize,
        out: &mut [T; N],
    ) {
        let pick = |a: usize, out: &mut [T; N]| out[first..].copy_from_slice(&v[a][first..]);
        match self {
            AxisKind::X => pick(0, out),
            AxisKind::Y => pick(1, out),
            AxisKind::Z => pick(2, out),
            AxisKind::General => {
                for k in first..N {
                    out[k] = axis.x * v[0][k] + axis.y * v[1][k] + axis.z * v[2][k];
                }
            }
        }
    }
}

/// `(c a − s b, s a + c b)`: components `(a, b)` of a vector turned by `θ` in their plane
/// (`c = cos θ`, `s = ± sin θ`). Every turn about a coordinate axis goes through here, on
/// scalars or on pairs of lanes (`pair::F64x2`), so all of them round alike.
#[inline(always)]
pub(crate) fn turn_in_plane<V>(c: V, s: V, a: V, b: V) -> (V, V)
where
    V: Copy + Add<Output = V> + Sub<Output = V> + Mul<Output = V>,
{
    (c * a - s * b, s * a + c * b)
}

/// The plane a turn about a coordinate axis moves, as the components `(a, b)` that
/// [`turn_in_plane`] takes: `(y, z)` about x, `(z, x)` about y, `(x, y)` about z.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum CoordinatePlane {
    Yz,
    Zx,
    Xy,
}

/// The rotation by angle `θ` (given as `sin θ`, `cos θ`) about the unit `axis`.
#[inline(always)]
pub fn axis_rotation<T: Real>(kind: AxisKind, axis: &Vector3<T>, s: T, c: T) -> Matrix3<T> {
    let (o, z) = (T::one(), T::zero());
    match kind {
        AxisKind::X => Matrix3::new(o, z, z, z, c, -s, z, s, c),
        AxisKind::Y => Matrix3::new(c, z, s, z, o, z, -s, z, c),
        AxisKind::Z => Matrix3::new(c, -s, z, s, c, z, z, z, o),
        AxisKind::General => {
            // Rodrigues: c·1 + s·[a×] + (1 − c)·a aᵀ.
            let t = o - c;
            let (x, y, w) = (axis.x, axis.y, axis.z);
            Matrix3::new(
                c + t * x * x,
                t * x * y - s * w,
                t * x * w + s * y,
                t * x * y + s * w,
                c + t * y * y,
                t * y * w - s * x,
                t * x * w - s * y,
                t * y * w + s * x,
                c + t * w * w,
            )
        }
    }
}

/// The URDF `rpy` convention: fixed-axis roll about x, then pitch about y, then yaw about z,
/// i.e. `R = Rz(yaw) · Ry(pitch) · Rx(roll)`.
pub fn rpy_to_rotation<T: Real>(roll: T, pitch: T, yaw: T) -> Matrix3<T> {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    Matrix3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    )
}

/// `R v`, written out: nalgebra's generic product keeps loop bookkeeping that the recursions
/// pay for at every joint.
#[inline(always)]
pub fn rotate<T: Real>(r: &Matrix3<T>, v: &Vector3<T>) -> Vector3<T> {
    Vector3::new(
        r[(0, 0)] * v.x + r[(0, 1)] * v.y + r[(0, 2)] * v.z,
        r[(1, 0)] * v.x + r[(1, 1)] * v.y + r[(1, 2)] * v.z,
        r[(2, 0)] * v.x + r[(2, 1)] * v.y + r[(2, 2)] * v.z,
    )
}

/// `Rᵀ v`, written out.
#[inline(always)]
pub fn unrotate<T: Real>(r: &Matrix3<T>, v: &Vector3<T>) -> Vector3<T> {
    Vector3::new(
        r[(0, 0)] * v.x + r[(1, 0)] * v.y + r[(2, 0)] * v.z,
        r[(0, 1)] * v.x + r[(1, 1)] * v.y + r[(2, 1)] * v.z,
        r[(0, 2)] * v.x + r[(1, 2)] * v.y + r[(2, 2)] * v.z,
    )
}

/// `A B`, written out column by column.
#[inline(always)]
pub fn compose<T: Real>(a: &Matrix3<T>, b: &Matrix3<T>) -> Matrix3<T> {
    let c0 = rotate(a, &Vector3::new(b[(0, 0)], b[(1, 0)], b[(2, 0)]));
    let c1 = rotate(a, &Vector3::new(b[(0, 1)], b[(1, 1)], b[(2, 1)]));
    let c2 = rotate(a, &Vector3::new(b[(0, 2)], b[(1, 2)], b[(2, 2)]));
    Matrix3::from_columns(&[c0, c1, c2])
}

/// `R S Rᵀ` for a symmetric `S`: `A = R S` in full, then only the six distinct entries of
/// `A Rᵀ` (75 operations where two products take 90), exactly symmetric.
#[inline(always)]
pub fn rotate_symmetric<T: Real>(r: &Matrix3<T>, s: &Matrix3<T>) -> Matrix3<T> {
    let a = compose(r, s);
    symmetric(|i, j| a[(i, 0)] * r[(j, 0)] + a[(i, 1)] * r[(j, 1)] + a[(i, 2)] * r[(j, 2)])
}

/// The symmetric matrix whose entries `(i, j)`, `i ≤ j`, are `entry(i, j)` (each evaluated
/// once; the lower triangle mirrors them).
#[inline(always)]
pub(crate) fn symmetric<T: Real>(entry: impl Fn(usize, usize) -> T) -> Matrix3<T> {
    let (xy, xz, yz) = (entry(0, 1), entry(0, 2), entry(1, 2));
    Matrix3::new(
        entry(0, 0),
        xy,
        xz,
        xy,
        entry(1, 1),
        yz,
        xz,
        yz,
        entry(2, 2),
    )
}

/// `a × b`, written out.
#[inline(always)]
pub fn cross<T: Real>(a: &Vector3<T>, b: &Vector3<T>) -> Vector3<T> {
    Vector3::new(
        a.y * b.z - a.z * b.y,
        a.z * b.x - a.x * b.z,
        a.x * b.y - a.y * b.x,
    )
}

/// `a · b`, written out.
#[inline(always)]
pub fn dot<T: Real>(a: &Vector3<T>, b: &Vector3<T>) -> T {
    a.x * b.x + a.y * b.y + a.z * b.z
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

/// The orientation of a body in its parent at the current `q`, `E = R₀ · Rot(axis, q)`, kept in
/// factored form (just `sin q`, `cos q` and what kind of joint it is; `R₀` and the axis stay in
/// the model): for an axis-aligned joint on an un-rotated origin (nearly every joint of a real
/// arm) `E v` and `Eᵀ v` cost 6 operations instead of 15, which is most of what Pinocchio gains
/// by specialising joint types at compile time. When `R₀` is itself a turn about the joint's
/// axis by `φ`, the model folds it into the angle: the sine and cosine are of `q + φ` and `R₀`
/// is skipped (`fixed_is_identity`).
#[derive(Clone, Copy, Debug)]
pub struct JointRotation<T: Real> {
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

impl<T: Real> JointRotation<T> {
    /// The identity (before the first evaluation).
    pub fn identity() -> Self {
        Self {
            turn: Turn::None,
            fixed_is_identity: true,
            sin: T::zero(),
            cos: T::one(),
        }
    }

    /// `R₀ · Rot(axis, θ)` from `sin θ`, `cos θ`.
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

    /// `Rot(axis, ±θ) v` (`sign` −1 for the inverse).
    #[inline(always)]
    fn turn(&self, axis: &Vector3<T>, v: &Vector3<T>, s: T) -> Vector3<T> {
        let c = self.cos;
        match self.turn {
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
            Turn::General => v * c + cross(axis, v) * s + axis * (dot(axis, v) * (T::one() - c)),
            Turn::None => *v,
        }
    }

    /// For a turn about a coordinate axis on an un-rotated origin (`E = Rot(axis, θ)`, only a
    /// revolute joint's), the plane it turns in and `(cos θ, sin θ)`: `E v` is
    /// [`turn_in_plane`] of the plane's two components. `None` for any other rotation.
    #[inline(always)]
    pub(crate) fn coordinate_plane(&self) -> Option<(CoordinatePlane, T, T)> {
        let plane = match (self.turn, self.fixed_is_identity) {
            (Turn::X, true) => CoordinatePlane::Yz,
            (Turn::Y, true) => CoordinatePlane::Zx,
            (Turn::Z, true) => CoordinatePlane::Xy,
            _ => return None,
        };
        Some((plane, self.cos, self.sin))
    }

    /// `E v`: a child-frame vector in the parent frame; `joint` is the joint this rotation was
    /// made for (its fixed rotation and axis).
    #[inline(always)]
    pub fn apply(&self, fixed: &Matrix3<T>, axis: &Vector3<T>, v: &Vector3<T>) -> Vector3<T> {
        let t = self.turn(axis, v, self.sin);
        if self.fixed_is_identity {
            t
        } else {
            rotate(fixed, &t)
        }
    }

    /// `Eᵀ v`: a parent-frame vector in the child frame.
    #[inline(always)]
    pub fn apply_transpose(
        &self,
        fixed: &Matrix3<T>,
        axis: &Vector3<T>,
        v: &Vector3<T>,
    ) -> Vector3<T> {
        let u = if self.fixed_is_identity {
            *v
        } else {
            unrotate(fixed, v)
        };
        self.turn(axis, &u, -self.sin)
    }

    /// `E v` for the vectors `k ∈ active` of `N` stored by component (`v[0][k]`, `v[1][k]`,
    /// `v[2][k]` is vector `k`): the joint's kind is dispatched once for all of them and the
    /// loop over vectors is branch-free, so independent vectors interleave. Same rounding as
    /// [`JointRotation::apply`]. The others (the mass matrix's columns that have not started)
    /// are left alone.
    #[inline(always)]
    pub fn apply_columns<const N: usize>(
        &self,
        fixed: &Matrix3<T>,
        axis: &Vector3<T>,
        v: &mut [[T; N]; 3],
        active: Range<usize>,
    ) {
        self.turn_columns(axis, v, active.clone(), self.sin);
        if !self.fixed_is_identity {
            for_each_column(v, active, |u| rotate(fixed, u));
        }
    }

    /// `Eᵀ v` for the vectors `k ∈ active`, as [`JointRotation::apply_columns`]; same rounding
    /// as [`JointRotation::apply_transpose`].
    #[inline(always)]
    pub fn apply_transpose_columns<const N: usize>(
        &self,
        fixed: &Matrix3<T>,
        axis: &Vector3<T>,
        v: &mut [[T; N]; 3],
        active: Range<usize>,
    ) {
        if !self.fixed_is_identity {
            for_each_column(v, active.clone(), |u| unrotate(fixed, u));
        }
        self.turn_columns(axis, v, active, -self.sin);
    }

    /// `Rot(axis, ±θ) v` for the vectors `k ∈ active` (`s` is `±sin θ`).
    #[inline(always)]
    fn turn_columns<const N: usize>(
        &self,
        axis: &Vector3<T>,
        v: &mut [[T; N]; 3],
        active: Range<usize>,
        s: T,
    ) {
        let c = self.cos;
        let [x, y, z] = v;
        match self.turn {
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
            Turn::General => for_each_column(v, active, |u| self.turn(axis, u, s)),
            Turn::None => {}
        }
    }

    /// `E S Eᵀ` for a symmetric `S` (an inertia moved to the parent's axes).
    #[inline(always)]
    pub fn apply_symmetric(
        &self,
        fixed: &Matrix3<T>,
        axis: &Vector3<T>,
        s: &Matrix3<T>,
    ) -> Matrix3<T> {
        let turned = match self.turn {
            Turn::X => self.turn_symmetric_in_plane(s, 1, 2),
            Turn::Y => self.turn_symmetric_in_plane(s, 2, 0),
            Turn::Z => self.turn_symmetric_in_plane(s, 0, 1),
            Turn::General => sandwich(s, |v| self.turn(axis, v, self.sin)),
            Turn::None => *s,
        };
        if self.fixed_is_identity {
            turned
        } else {
            rotate_symmetric(fixed, &turned)
        }
    }

    /// `Rot S Rotᵀ` for a turn in the coordinate plane `(i, j)` (`vᵢ ← c vᵢ − s vⱼ`,
    /// `vⱼ ← s vᵢ + c vⱼ`): the entries off the plane rotate as a pair, the one on the axis
    /// stays, and the in-plane block turns by the double angle. 23 operations instead of the 36
    /// of turning the columns and then the rows.
    #[inline(always)]
    fn turn_symmetric_in_plane(&self, m: &Matrix3<T>, i: usize, j: usize) -> Matrix3<T> {
        let k = 3 - i - j;
        let (c, s) = (self.cos, self.sin);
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
    pub fn matrix(&self, fixed: &Matrix3<T>, axis: &Vector3<T>) -> Matrix3<T> {
        let o = T::one();
        let z = T::zero();
        Matrix3::from_columns(&[
            self.apply(fixed, axis, &Vector3::new(o, z, z)),
            self.apply(fixed, axis, &Vector3::new(z, o, z)),
            self.apply(fixed, axis, &Vector3::new(z, z, o)),
        ])
    }
}
