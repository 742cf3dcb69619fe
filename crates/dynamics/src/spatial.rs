//! Small pieces of 3-D algebra the algorithms share: rotations about a joint axis, skew
//! matrices, and moving a rigid body's inertia from one frame to another. Everything works on
//! 3-vectors and 3×3 rotations rather than 6×6 spatial matrices, which is where the speed of a
//! serial-chain recursion comes from.

use core::ops::{Add, Mul, Sub};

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

    /// `axis · vₖ` into `out[k]` for the vectors `k ≥ first` of `N` stored by component
    /// (`v[a][k]` is component `a` of vector `k`): one component for a coordinate axis.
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
