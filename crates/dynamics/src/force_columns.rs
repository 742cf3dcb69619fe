//! The force columns of the composite-rigid-body sweep (`mass_matrix`): for every joint `k`
//! already reached, the spatial force `Ic_k S_k` that a unit rate of joint `k` needs, carried
//! towards the base one body at a time so that each joint on the way can project it on its
//! own axis (one entry of `M`).
//!
//! Two stores of the same columns, chosen by the scalar ([`crate::Real::ForceColumns`]):
//! - [`ComponentColumns`] keeps them as arrays by component and lets the compiler vectorise
//!   (`f32`, the firmware's scalar, and `f64` without SSE2);
//! - `PairedColumns` (x86_64 with SSE2 only) keeps two `f64` columns per vector register
//!   (`F64x2`) and only ever moves a pair whole; with the joint rotations kept in registers
//!   too, that took a fifth off the mass matrix's time on the host (see `pair`). Elsewhere it
//!   is not measured, so not used.
//!
//! For joints that turn about a coordinate axis on an un-rotated origin (every joint of the
//! KR210 and the UR arms) both round every entry identically, so `M` is the same bit for bit
//! whichever store holds the columns (tested in `mass_matrix`); for any other joint the pairs
//! apply the joint's rotation as one matrix, equal to the component store's turn and fixed
//! rotation but rounded otherwise (within 1e-13 of M's largest entry, tested).

use nalgebra::Vector3;

use crate::Real;
use crate::joint_rotation::JointRotation;
use crate::model::JointKind;
#[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
use crate::pair::F64x2;
use crate::spatial::AxisKind;
#[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
use crate::spatial::{CoordinatePlane, turn_in_plane};

/// The columns of one sweep over a chain of `N` joints. Column `k` is started at body `k`,
/// then moved inward with the sweep; at body `i` the started columns are `i..N`.
pub trait ForceColumns<T: Real, const N: usize> {
    /// No column started (all zero).
    fn none_started() -> Self;

    /// Starts column `i` with the force `f` and the moment `n` about body `i`'s origin, in
    /// body `i`'s axes.
    fn start(&mut self, i: usize, f: &Vector3<T>, n: &Vector3<T>);

    /// `out[k] = Sᵢ · column k` for every started column `k ≥ i`, `Sᵢ` the unit motion of joint
    /// `i` (`kind`, `axis` of kind `axis_kind`): the axis against the moment for a revolute
    /// joint, against the force for a prismatic one. `out[..i]` is left alone.
    fn project(
        &self,
        i: usize,
        kind: JointKind,
        axis_kind: AxisKind,
        axis: &Vector3<T>,
        out: &mut [T; N],
    );

    /// Moves the columns `k ≥ i` from body `i`'s frame to its parent's, in which body `i` has
    /// orientation `e` (joint `i`'s rotation) and origin `r`: `f ← E f`, `n ← E n + r × E f`.
    fn move_to_parent(&mut self, i: usize, e: &JointRotation<'_, T>, r: &Vector3<T>);
}

/// `n + r × f` by components, as [`crate::spatial::cross`] writes the product, on scalars or
/// on pairs of lanes.
#[inline(always)]
fn moment_moved<V>(n: [V; 3], r: [V; 3], f: [V; 3]) -> [V; 3]
where
    V: Copy + core::ops::Add<Output = V> + core::ops::Sub<Output = V> + core::ops::Mul<Output = V>,
{
    [
        n[0] + (r[1] * f[2] - r[2] * f[1]),
        n[1] + (r[2] * f[0] - r[0] * f[2]),
        n[2] + (r[0] * f[1] - r[1] * f[0]),
    ]
}

/// What a joint's unit motion is projected on: the moments for a revolute joint, the forces
/// for a prismatic one (`Sᵢ · (f, n)` has no other part for a pure rotation or translation).
#[inline(always)]
fn projected<'a, C>(kind: JointKind, f: &'a C, n: &'a C) -> &'a C {
    match kind {
        JointKind::Revolute => n,
        JointKind::Prismatic => f,
    }
}

/// Both stores' layout: the columns' forces and moments by component, in slots of type `L`
/// (one column, or a pair of them): `f[a][j]` is component `a` of slot `j`'s force.
pub struct ColumnSlots<L, const N: usize> {
    f: [[L; N]; 3],
    n: [[L; N]; 3],
}

impl<L: Copy, const N: usize> ColumnSlots<L, N> {
    /// Every slot `zero`.
    #[inline(always)]
    fn filled(zero: L) -> Self {
        Self {
            f: [[zero; N]; 3],
            n: [[zero; N]; 3],
        }
    }

    /// Slot `j`'s force and moment.
    #[inline(always)]
    fn get(&self, j: usize) -> ([L; 3], [L; 3]) {
        (
            [self.f[0][j], self.f[1][j], self.f[2][j]],
            [self.n[0][j], self.n[1][j], self.n[2][j]],
        )
    }

    #[inline(always)]
    fn set(&mut self, j: usize, f: [L; 3], n: [L; 3]) {
        for a in 0..3 {
            self.f[a][j] = f[a];
            self.n[a][j] = n[a];
        }
    }
}

/// The columns as arrays by component: `f[a][k]` is component `a` of column `k`'s force.
pub type ComponentColumns<T, const N: usize> = ColumnSlots<T, N>;

impl<T: Real, const N: usize> ForceColumns<T, N> for ComponentColumns<T, N> {
    #[inline(always)]
    fn none_started() -> Self {
        Self::filled(T::zero())
    }

    #[inline(always)]
    fn start(&mut self, i: usize, f: &Vector3<T>, n: &Vector3<T>) {
        self.set(i, [f.x, f.y, f.z], [n.x, n.y, n.z]);
    }

    #[inline(always)]
    fn project(
        &self,
        i: usize,
        kind: JointKind,
        axis_kind: AxisKind,
        axis: &Vector3<T>,
        out: &mut [T; N],
    ) {
        axis_kind.dot_columns(axis, projected(kind, &self.f, &self.n), i, out);
    }

    #[inline(always)]
    fn move_to_parent(&mut self, i: usize, e: &JointRotation<'_, T>, r: &Vector3<T>) {
        e.apply_columns(&mut self.f, i..N);
        e.apply_columns(&mut self.n, i..N);
        for k in i..N {
            let (f, n) = self.get(k);
            let moved = moment_moved(n, [r.x, r.y, r.z], f);
            for a in 0..3 {
                self.n[a][k] = moved[a];
            }
        }
    }
}

/// The columns two to a register: pair `p` holds columns `2p` (low lane) and `2p + 1` (high
/// lane), `f[a][p]` component `a` of their forces; pairs past `(N + 1) / 2` are unused (an
/// array's length cannot be computed from `N` on stable Rust). A lane whose column has not
/// started holds zero, so a pair is always worked on whole.
#[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
pub type PairedColumns<const N: usize> = ColumnSlots<F64x2, N>;

#[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
impl<const N: usize> PairedColumns<N> {
    const PAIRS: usize = N.div_ceil(2);

    /// [`ForceColumns::move_to_parent`] for a turn by `(c, s)` in the coordinate plane
    /// `(A, B)` ([`JointRotation::coordinate_plane`]).
    #[inline(always)]
    fn turn_and_shift<const A: usize, const B: usize>(
        &mut self,
        i: usize,
        c: f64,
        s: f64,
        r: [F64x2; 3],
    ) {
        let (c, s) = (F64x2::splat(c), F64x2::splat(s));
        for p in i / 2..Self::PAIRS {
            let (mut f, mut n) = self.get(p);
            (f[A], f[B]) = turn_in_plane(c, s, f[A], f[B]);
            (n[A], n[B]) = turn_in_plane(c, s, n[A], n[B]);
            self.set(p, f, moment_moved(n, r, f));
        }
    }
}

#[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
impl<const N: usize> ForceColumns<f64, N> for PairedColumns<N> {
    #[inline(always)]
    fn none_started() -> Self {
        Self::filled(F64x2::zero())
    }

    #[inline(always)]
    fn start(&mut self, i: usize, f: &Vector3<f64>, n: &Vector3<f64>) {
        let p = i / 2;
        // Column i + 1 (the high lane of an even i's pair) is already started; column i − 1
        // (the low lane of an odd i's pair) is not, and stays zero.
        let with = |pair: F64x2, x: f64| {
            if i.is_multiple_of(2) {
                pair.with_low(x)
            } else {
                F64x2::new(0.0, x)
            }
        };
        for a in 0..3 {
            self.f[a][p] = with(self.f[a][p], f[a]);
            self.n[a][p] = with(self.n[a][p], n[a]);
        }
    }

    #[inline(always)]
    fn project(
        &self,
        i: usize,
        kind: JointKind,
        axis_kind: AxisKind,
        axis: &Vector3<f64>,
        out: &mut [f64; N],
    ) {
        let against = projected(kind, &self.f, &self.n);
        let (sx, sy, sz) = (
            F64x2::splat(axis.x),
            F64x2::splat(axis.y),
            F64x2::splat(axis.z),
        );
        for p in i / 2..Self::PAIRS {
            let v = match axis_kind {
                AxisKind::X => against[0][p],
                AxisKind::Y => against[1][p],
                AxisKind::Z => against[2][p],
                // As `AxisKind::dot_columns` sums.
                AxisKind::General => sx * against[0][p] + sy * against[1][p] + sz * against[2][p],
            };
            // Lanes below i (an unstarted column) and past N (padding) are not written; a
            // whole pair goes in one store.
            let whole = if 2 * p >= i {
                out.get_mut(2 * p..)
                    .and_then(|rest| rest.first_chunk_mut::<2>())
            } else {
                None
            };
            match whole {
                Some(both) => v.store(both),
                None if 2 * p >= i => out[2 * p] = v.low(),
                None => out[2 * p + 1] = v.high(),
            }
        }
    }

    #[inline(always)]
    fn move_to_parent(&mut self, i: usize, e: &JointRotation<'_, f64>, r: &Vector3<f64>) {
        let rr = [F64x2::splat(r.x), F64x2::splat(r.y), F64x2::splat(r.z)];
        match e.coordinate_plane() {
            // The plane as constants, so that each pair's components stay in registers.
            Some((CoordinatePlane::Yz, c, s)) => self.turn_and_shift::<1, 2>(i, c, s, rr),
            Some((CoordinatePlane::Zx, c, s)) => self.turn_and_shift::<2, 0>(i, c, s, rr),
            Some((CoordinatePlane::Xy, c, s)) => self.turn_and_shift::<0, 1>(i, c, s, rr),
            // Any other rotation (a general axis, a rotated origin, a prismatic joint) as its
            // matrix: equal to `apply_columns`'s turn then fixed rotation, rounded otherwise.
            None => {
                core::hint::cold_path();
                let e = e.matrix();
                let m: [[F64x2; 3]; 3] =
                    [0, 1, 2].map(|a| [0, 1, 2].map(|b| F64x2::splat(e[(a, b)])));
                for p in i / 2..Self::PAIRS {
                    let rotated = |v: [F64x2; 3]| {
                        [0, 1, 2].map(|a| m[a][0] * v[0] + m[a][1] * v[1] + m[a][2] * v[2])
                    };
                    let (f, n) = self.get(p);
                    let f = rotated(f);
                    self.set(p, f, moment_moved(rotated(n), rr, f));
                }
            }
        }
    }
}
