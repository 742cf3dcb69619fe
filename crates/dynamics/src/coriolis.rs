//! The Coriolis matrix `C(q, q̇)` built from the Christoffel symbols of the mass matrix, so that
//! `Ṁ − 2C` is skew-symmetric (property P2 of the paper, which the stability proof of the VS
//! controller needs) and `C(q, q̇) q̇` equals the velocity terms of RNEA.
//!
//! Method: with body Jacobians `J_b` in base-frame Plücker coordinates, the Christoffel-
//! consistent factorisation is `C = Σ_b J_bᵀ (I_b J̇_b + B_b J_b)` with
//! `B(I, v) = ½ [(v×*) I − I (v×) + (I v)×̄*]` (Echeandia & Wensing, 2021). For a serial chain
//! every entry `C_jk` needs only the composite `I` and `B` of the bodies beyond `max(j, k)`,
//! accumulated once from the tip. `B` is never formed as a 6×6 matrix: its first two terms are
//! `[[0, −[a×]], [[a×], Σ]]` with `a = m v_lin + ω×h` and a symmetric 3×3 `Σ`, and its last term
//! is a cross product with the momentum `I v`; all three add up over bodies, so each composite
//! `B` is a 3-vector, a symmetric matrix and a momentum.

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

use crate::inertia::BodyInertia;
use crate::kinematics::{joint_placements, world_placements};
use crate::model::{JointKind, Model};
use crate::spatial::{cross, dot, rotate, symmetric};
use crate::{Real, Workspace};

/// A spatial vector as (linear part at the base origin, angular part), or a wrench as
/// (force, moment about the base origin).
#[derive(Clone, Copy)]
struct Spatial<T: Real> {
    lin: Vector3<T>,
    ang: Vector3<T>,
}

impl<T: Real> Spatial<T> {
    fn zero() -> Self {
        Self {
            lin: Vector3::zeros(),
            ang: Vector3::zeros(),
        }
    }

    /// Motion · force.
    #[inline(always)]
    fn pair(&self, force: &Spatial<T>) -> T {
        dot(&self.lin, &force.lin) + dot(&self.ang, &force.ang)
    }

    /// Motion cross motion, `self × x`.
    #[inline(always)]
    fn cross_motion(&self, x: &Spatial<T>) -> Spatial<T> {
        Spatial {
            lin: cross(&self.ang, &x.lin) + cross(&self.lin, &x.ang),
            ang: cross(&self.ang, &x.ang),
        }
    }

    /// Motion cross force, `self ×* f`.
    #[inline(always)]
    fn cross_force(&self, f: &Spatial<T>) -> Spatial<T> {
        Spatial {
            lin: cross(&self.ang, &f.lin),
            ang: cross(&self.ang, &f.ang) + cross(&self.lin, &f.lin),
        }
    }
}

/// Spatial inertia times motion: force `m v − h×ω`, moment `I ω + h×v`.
#[inline(always)]
fn inertia_times<T: Real>(b: &BodyInertia<T>, x: &Spatial<T>) -> Spatial<T> {
    Spatial {
        lin: x.lin * b.mass - cross(&b.first_moment, &x.ang),
        ang: rotate(&b.inertia, &x.ang) + cross(&b.first_moment, &x.lin),
    }
}

/// The composite of `(v×*) I − I (v×)` over bodies: `[[0, −[a×]], [[a×], Σ]]`.
#[derive(Clone, Copy)]
struct Variation<T: Real> {
    a: Vector3<T>,
    sigma: Matrix3<T>,
}

impl<T: Real> Variation<T> {
    /// Of one body with (base-frame) inertia `b` moving with velocity `v`.
    #[inline(always)]
    fn of(b: &BodyInertia<T>, v: &Spatial<T>) -> Self {
        let (vl, w, h) = (&v.lin, &v.ang, &b.first_moment);
        let a = vl * b.mass + cross(w, h);
        // Σ = 2(v·h)1 − h vᵀ − v hᵀ + ([ω×] I − I [ω×]); the commutator of a skew and a
        // symmetric matrix is symmetric, and [ω×] I has columns ω × I_k.
        let wi = Matrix3::from_columns(&[
            cross(w, &b.inertia.column(0).into_owned()),
            cross(w, &b.inertia.column(1).into_owned()),
            cross(w, &b.inertia.column(2).into_owned()),
        ]);
        let two_vh = dot(vl, h) + dot(vl, h);
        let entry = |i: usize, j: usize| {
            let diagonal = if i == j { two_vh } else { T::zero() };
            diagonal - h[i] * vl[j] - vl[i] * h[j] + wi[(i, j)] + wi[(j, i)]
        };
        Self {
            a,
            sigma: symmetric(entry),
        }
    }

    #[inline(always)]
    fn add(&mut self, other: &Self) {
        self.a += other.a;
        self.sigma += other.sigma;
    }

    #[inline(always)]
    fn times(&self, x: &Spatial<T>) -> Spatial<T> {
        Spatial {
            lin: cross(&x.ang, &self.a),
            ang: cross(&self.a, &x.lin) + rotate(&self.sigma, &x.ang),
        }
    }
}

/// `C(q, q̇)`, Christoffel-consistent.
pub fn coriolis_matrix<T: Real, const N: usize>(
    model: &Model<T, N>,
    ws: &mut Workspace<T, N>,
    q: &SVector<T, N>,
    qd: &SVector<T, N>,
) -> SMatrix<T, N, N> {
    joint_placements(model, ws, q);
    world_placements(model, ws);

    // Joint axes S_k, body velocities v_k and J̇ columns v_k × S_k, in the base frame.
    let mut axes = [Spatial::zero(); N];
    let mut axes_dot = [Spatial::zero(); N];
    let mut velocities = [Spatial::zero(); N];
    let mut velocity = Spatial::zero();
    for k in 0..N {
        let joint = model.joint(k);
        let u = rotate(&ws.world_rotation[k], &joint.axis);
        let s = match joint.kind {
            JointKind::Revolute => Spatial {
                lin: cross(&ws.world_translation[k], &u),
                ang: u,
            },
            JointKind::Prismatic => Spatial {
                lin: u,
                ang: Vector3::zeros(),
            },
        };
        velocity.lin += s.lin * qd[k];
        velocity.ang += s.ang * qd[k];
        axes[k] = s;
        velocities[k] = velocity;
        axes_dot[k] = velocity.cross_motion(&s);
    }

    let half = T::lit(0.5);
    let mut inertia = BodyInertia::zero();
    let mut variation = Variation {
        a: Vector3::zeros(),
        sigma: Matrix3::zeros(),
    };
    let mut momentum = Spatial::zero();
    let mut c = SMatrix::<T, N, N>::zeros();
    for m in (0..N).rev() {
        let body = model
            .joint(m)
            .body
            .transformed(&ws.world_rotation[m], &ws.world_translation[m]);
        let v = &velocities[m];
        let p = inertia_times(&body, v);
        momentum.lin += p.lin;
        momentum.ang += p.ang;
        variation.add(&Variation::of(&body, v));
        inertia = inertia.added(&body);

        // B_c S = ½ (D_c S + S ×* h_c) and B_cᵀ S = ½ (D_c S − S ×* h_c), D_c symmetric.
        let s = &axes[m];
        let ds = variation.times(s);
        let xs = s.cross_force(&momentum);
        let ics_dot = inertia_times(&inertia, &axes_dot[m]);
        let f1 = Spatial {
            lin: ics_dot.lin + (ds.lin + xs.lin) * half,
            ang: ics_dot.ang + (ds.ang + xs.ang) * half,
        };
        let f2 = inertia_times(&inertia, s);
        let f3 = Spatial {
            lin: (ds.lin - xs.lin) * half,
            ang: (ds.ang - xs.ang) * half,
        };
        // Column m, rows j ≤ m; row m, columns k < m.
        for j in 0..=m {
            c[(j, m)] = axes[j].pair(&f1);
        }
        for k in 0..m {
            c[(m, k)] = axes_dot[k].pair(&f2) + axes[k].pair(&f3);
        }
    }
    c
}
