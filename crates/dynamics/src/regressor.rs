//! The joint-torque regressor `Y(q, q̇, q̈)` of equation (2): `τ = Y p` with 13 columns per link
//! (the order of docs/ARCHITECTURE.md, "Conventions"), friction and armature included, so `Y p` equals equation (1) exactly.
//!
//! Cost: each body's 10 inertial columns are formed once in its own frame (the wrench a unit
//! parameter produces, from the Newton–Euler accelerations). Entry `(j, b)` is joint `j`'s unit
//! motion, seen in body `b`, paired with those wrenches; the unit motions of joints `0..=b` are
//! carried outward one body at a time, all together (a motion transform per joint and body),
//! so the work is O(n) wrench computations plus O(n²) motion transforms and six-term dot
//! products for the (block upper-triangular) output itself, instead of carrying ten wrenches
//! through every ancestor frame.

use nalgebra::{SVector, Vector3};

use crate::kinematics::{body_motion, joint_placements};
use crate::model::{JointKind, Model};
use crate::parameters::{PARAMETERS_PER_LINK, index};
use crate::spatial::{cross, dot};
use crate::unroll::for_each_body_base_to_tip;
use crate::{Real, Workspace};

/// `Y`, an `N × 13N` matrix, stored row by row: `rows[j][b][k]` is the torque at joint `j`
/// per unit of parameter `k` of link `b`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Regressor<T: Real, const N: usize> {
    /// `rows[j][b][k]`.
    pub rows: [[[T; PARAMETERS_PER_LINK]; N]; N],
}

impl<T: Real, const N: usize> Default for Regressor<T, N> {
    fn default() -> Self {
        Self {
            rows: [[[T::zero(); PARAMETERS_PER_LINK]; N]; N],
        }
    }
}

impl<T: Real, const N: usize> Regressor<T, N> {
    /// Entry (row `j`, column `c`), with `c = 13·b + k`.
    pub fn get(&self, j: usize, c: usize) -> T {
        self.rows[j][c / PARAMETERS_PER_LINK][c % PARAMETERS_PER_LINK]
    }

    /// Row-major view of all `N·13N` entries.
    pub fn as_row_major(&self) -> &[T] {
        self.rows.as_flattened().as_flattened()
    }

    /// `Y p`.
    pub fn apply(&self, p: &crate::Parameters<T, N>) -> SVector<T, N> {
        let flat = p.as_slice();
        SVector::from_fn(|j, _| {
            self.rows[j]
                .as_flattened()
                .iter()
                .zip(flat)
                .fold(T::zero(), |acc, (y, p)| acc + *y * *p)
        })
    }
}

/// Unit-parameter wrenches of one body in its own frame: `(force, moment)` for the mass, the
/// three first moments and the six inertia entries.
struct BodyColumns<T: Real> {
    force: [Vector3<T>; 4],
    moment: [Vector3<T>; 10],
}

/// Fills `out` with `Y(q, q̇, q̈)`.
pub fn regressor<T: Real, const N: usize>(
    model: &Model<T, N>,
    ws: &mut Workspace<T, N>,
    q: &SVector<T, N>,
    qd: &SVector<T, N>,
    qdd: &SVector<T, N>,
    out: &mut Regressor<T, N>,
) {
    joint_placements(model, ws, q);
    body_motion(model, ws, qd, qdd);
    let zero = T::zero();
    // The unit motion of every joint j ≤ b (angular, and linear at body b's origin), in body
    // b's axes, stored by component: `ang[a][j]`, `lin[a][j]`.
    let mut ang = [[zero; N]; 3];
    let mut lin = [[zero; N]; 3];
    for_each_body_base_to_tip!(N, b => {
        let joint = model.joint(b);
        // Joints before b, from body b − 1 to body b: the linear part moves to the new origin
        // (v + ω × r), then both turn into b's axes.
        let e = ws.rotation[b].of(joint);
        let r = &ws.translation[b];
        for j in 0..b {
            lin[0][j] += ang[1][j] * r.z - ang[2][j] * r.y;
            lin[1][j] += ang[2][j] * r.x - ang[0][j] * r.z;
            lin[2][j] += ang[0][j] * r.y - ang[1][j] * r.x;
        }
        e.apply_transpose_columns(&mut ang, 0..b);
        e.apply_transpose_columns(&mut lin, 0..b);
        // Joint b itself, at its own origin.
        let (own_ang, own_lin) = match joint.kind {
            JointKind::Revolute => (joint.axis, Vector3::zeros()),
            JointKind::Prismatic => (Vector3::zeros(), joint.axis),
        };
        for a in 0..3 {
            ang[a][b] = own_ang[a];
            lin[a][b] = own_lin[a];
        }
        let columns = body_columns(&ws.omega[b], &ws.omega_dot[b], &ws.accel[b]);
        for j in 0..=b {
            let ang = Vector3::new(ang[0][j], ang[1][j], ang[2][j]);
            let lin = Vector3::new(lin[0][j], lin[1][j], lin[2][j]);
            let row = &mut out.rows[j][b];
            row[index::M] = dot(&lin, &columns.force[0]);
            for k in 1..4 {
                row[k] = dot(&lin, &columns.force[k]) + dot(&ang, &columns.moment[k]);
            }
            for k in 4..10 {
                row[k] = dot(&ang, &columns.moment[k]);
            }
            row[index::IA] = zero;
            row[index::FC] = zero;
            row[index::FV] = zero;
        }
        for j in b + 1..N {
            out.rows[j][b] = [zero; PARAMETERS_PER_LINK];
        }
        let own = &mut out.rows[b][b];
        own[index::IA] = qdd[b];
        own[index::FC] = qd[b].sign_or_zero();
        own[index::FV] = qd[b];
    });
}

#[inline(always)]
fn body_columns<T: Real>(w: &Vector3<T>, dw: &Vector3<T>, a: &Vector3<T>) -> BodyColumns<T> {
    let z = T::zero();
    let e = [
        Vector3::new(T::one(), z, z),
        Vector3::new(z, T::one(), z),
        Vector3::new(z, z, T::one()),
    ];
    let mut force = [*a; 4];
    let mut moment = [Vector3::zeros(); 10];
    for k in 0..3 {
        // h = e_k: f = ω̇×h + ω×(ω×h), n = h×a.
        force[k + 1] = cross(dw, &e[k]) + cross(w, &cross(w, &e[k]));
        moment[k + 1] = e[k].cross(a);
    }
    // n = B ω̇ + ω×(B ω) for the symmetric basis B of Ixx, Ixy, Ixz, Iyy, Iyz, Izz.
    let basis = |x: &Vector3<T>| {
        [
            Vector3::new(x.x, z, z),
            Vector3::new(x.y, x.x, z),
            Vector3::new(x.z, z, x.x),
            Vector3::new(z, x.y, z),
            Vector3::new(z, x.z, x.y),
            Vector3::new(z, z, x.z),
        ]
    };
    let bdw = basis(dw);
    let bw = basis(w);
    for k in 0..6 {
        moment[4 + k] = bdw[k] + cross(w, &bw[k]);
    }
    BodyColumns { force, moment }
}
