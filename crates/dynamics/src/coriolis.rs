//! The Coriolis matrix `C(q, q̇)` built from the Christoffel symbols of the mass matrix, so that
//! `Ṁ − 2C` is skew-symmetric (property P2 of the paper, which the stability proof of the VS
//! controller needs) and `C(q, q̇) q̇` equals the velocity terms of RNEA.
//!
//! Method: with body Jacobians `J_b` in base-frame Plücker coordinates, the Christoffel-
//! consistent factorisation is `C = Σ_b J_bᵀ (I_b J̇_b + B_b J_b)` with
//! `B(I, v) = ½ [(v×*) I − I (v×) + (I v)×̄*]` (Echeandia & Wensing, 2021). For a serial
//! chain the sum over bodies collapses onto composite quantities: column `k` of `J̇` is
//! `v_k × S_k`, and every entry `C_jk` only needs the composite `I` and `B` of the bodies
//! beyond `max(j, k)`, accumulated once from the tip.

use nalgebra::{Matrix3, Matrix6, SMatrix, SVector, Vector3, Vector6};

use crate::kinematics::{joint_placements, world_placements};
use crate::model::{JointKind, Model};
use crate::spatial::{cross, skew};
use crate::{Real, Workspace};

/// `C(q, q̇)`, Christoffel-consistent.
pub fn coriolis_matrix<T: Real, const N: usize>(
    model: &Model<T, N>,
    ws: &mut Workspace<T, N>,
    q: &SVector<T, N>,
    qd: &SVector<T, N>,
) -> SMatrix<T, N, N> {
    joint_placements(model, ws, q);
    world_placements(model, ws);

    // Joint motion axes S_k, body velocities v_k and J̇ columns v_k × S_k, in the base frame,
    // as (linear part at the base origin, angular part).
    let mut axes = [Vector6::<T>::zeros(); N];
    let mut axes_dot = [Vector6::<T>::zeros(); N];
    let mut velocity = Vector6::<T>::zeros();
    let mut velocities = [Vector6::<T>::zeros(); N];
    for k in 0..N {
        let joint = model.joint(k);
        let u = ws.world_rotation[k] * joint.axis;
        let s = match joint.kind {
            JointKind::Revolute => join(&cross(&ws.world_translation[k], &u), &u),
            JointKind::Prismatic => join(&u, &Vector3::zeros()),
        };
        velocity += s * qd[k];
        axes[k] = s;
        velocities[k] = velocity;
        axes_dot[k] = motion_cross(&velocity, &s);
    }

    let mut composite_inertia = Matrix6::<T>::zeros();
    let mut composite_b = Matrix6::<T>::zeros();
    let mut c = SMatrix::<T, N, N>::zeros();
    let half = T::lit(0.5);
    for m in (0..N).rev() {
        let body = &model.joint(m).body;
        let inertia =
            spatial_inertia(&body.transformed(&ws.world_rotation[m], &ws.world_translation[m]));
        let v = &velocities[m];
        let momentum = inertia * v;
        composite_b += (force_cross(v) * inertia - inertia * motion_cross_matrix(v)
            + force_cross_bar(&momentum))
            * half;
        composite_inertia += inertia;

        let s = &axes[m];
        // Column m, rows j ≤ m.
        let f1 = composite_inertia * axes_dot[m] + composite_b * s;
        for j in 0..=m {
            c[(j, m)] = axes[j].dot(&f1);
        }
        // Row m, columns k < m.
        let f2 = composite_inertia * s;
        let f3 = composite_b.tr_mul(s);
        for k in 0..m {
            c[(m, k)] = f2.dot(&axes_dot[k]) + f3.dot(&axes[k]);
        }
    }
    c
}

#[inline(always)]
fn join<T: Real>(top: &Vector3<T>, bottom: &Vector3<T>) -> Vector6<T> {
    Vector6::new(top.x, top.y, top.z, bottom.x, bottom.y, bottom.z)
}

#[inline(always)]
fn parts<T: Real>(x: &Vector6<T>) -> (Vector3<T>, Vector3<T>) {
    (
        Vector3::new(x[0], x[1], x[2]),
        Vector3::new(x[3], x[4], x[5]),
    )
}

/// Motion cross product `a × b` for motions (linear, angular).
#[inline(always)]
fn motion_cross<T: Real>(a: &Vector6<T>, b: &Vector6<T>) -> Vector6<T> {
    let (av, aw) = parts(a);
    let (bv, bw) = parts(b);
    join(&(cross(&aw, &bv) + cross(&av, &bw)), &cross(&aw, &bw))
}

fn blocks<T: Real>(
    tl: &Matrix3<T>,
    tr: &Matrix3<T>,
    bl: &Matrix3<T>,
    br: &Matrix3<T>,
) -> Matrix6<T> {
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(tl);
    m.fixed_view_mut::<3, 3>(0, 3).copy_from(tr);
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(bl);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(br);
    m
}

/// The matrix of `x ↦ v × x` on motions.
fn motion_cross_matrix<T: Real>(v: &Vector6<T>) -> Matrix6<T> {
    let (lin, ang) = parts(v);
    let (w, l) = (skew(&ang), skew(&lin));
    blocks(&w, &l, &Matrix3::zeros(), &w)
}

/// The matrix of `f ↦ v ×* f` on forces (force, moment).
fn force_cross<T: Real>(v: &Vector6<T>) -> Matrix6<T> {
    let (lin, ang) = parts(v);
    let (w, l) = (skew(&ang), skew(&lin));
    blocks(&w, &Matrix3::zeros(), &l, &w)
}

/// The matrix of `x ↦ x ×* f` for a fixed force `f` (the "×̄*" operator).
fn force_cross_bar<T: Real>(f: &Vector6<T>) -> Matrix6<T> {
    let (force, moment) = parts(f);
    let sf = -skew(&force);
    blocks(&Matrix3::zeros(), &sf, &sf, &(-skew(&moment)))
}

/// The 6×6 spatial inertia `[[m 1, −[h×]], [[h×], I]]` at the frame origin.
fn spatial_inertia<T: Real>(b: &crate::BodyInertia<T>) -> Matrix6<T> {
    let sh = skew(&b.first_moment);
    blocks(&(Matrix3::identity() * b.mass), &(-sh), &sh, &b.inertia)
}
