//! dynibo 0.5.3 adapter for zerog's side-by-side benchmark (`benches/peers.rs`).
//!
//! dynibo API used:
//! * setup: `Robot::from_urdf`, `Robot::link_id`, `Robot::link_count`, `Robot::link_id_at`,
//!   `Robot::joint_count`, `Robot::joint_name`, and `Robot::jacobian` (only to find the
//!   moving joints on the root->tip path and their order; see `chain_order`).
//! * timed, allocation-free (one `Robot`, which owns its workspace, plus output buffers
//!   allocated once, as dynibo's README and docs/user-guide/workspaces-and-allocation.md advise):
//!   `Robot::inverse_dynamics(q, qd, qdd, &[], out)` (RNEA, no external loads),
//!   `Robot::mass_matrix(q, out)` (n x n, column-major),
//!   `Robot::forward_dynamics(q, qd, tau, &[], out)` (ABA, no external loads).
//!
//! Gravity. dynibo hard-codes g = 9.80665 m/s^2 along -z of the root link
//! (`const GRAVITY` in src/robot/dynamics/{inverse,forward}_dynamics.rs) and has no setter;
//! the root pose only turns the direction. zerog and Pinocchio use 9.81. The adapter gets
//! g = 9.81 exactly, with no extra call, by rescaling time: with s = 9.80665 / 9.81, dynibo's
//!   tau0(q, sqrt(s) qd, s qdd) = s (M qdd + C(q, qd) qd + 9.81 G1(q)) = s tau_9.81(q, qd, qdd)
//!   FD0(q, sqrt(s) qd, s tau)   = s FD_9.81(q, qd, tau)
//! (the velocity term is quadratic in qd, the gravity term independent of it). So the inputs are
//! scaled once, outside the timed loops, the timed calls are plain dynibo calls doing the same
//! arithmetic as with any g, and the returned check values are divided by s. The mass matrix
//! does not depend on g.
//!
//! Coordinates. dynibo's joint vectors hold the non-fixed URDF joints in its breadth-first tree
//! order (src/model/tree.rs), which for a single chain is root->tip. `chain_order` does not rely
//! on that: it derives the path order from Jacobian sparsity and the states are permuted if
//! needed (outside the timed loops).
//!
//! Chains. dynibo always models the whole URDF tree: fixed leaves (the KR210's `Link1`, `tool0`,
//! a UR5's `ee_link`/`base`) are fine, their inertia is merged like Pinocchio does, but it cannot
//! restrict the model to the root->tip path nor lock joints. A URDF with a moving joint off that
//! path (fingers, an auxiliary axis) is therefore refused with an error.

// The signature of `run` is fixed by benches/peers.rs; index loops mirror the maths.
#![allow(clippy::type_complexity, clippy::needless_range_loop)]

use std::hint::black_box;
use std::path::Path;

use dynibo::Robot;

/// One robot state in zerog's coordinates (one angle per revolute/continuous joint).
pub struct PeerState {
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub qdd: Vec<f64>,
    pub tau: Vec<f64>,
}

/// What a peer computed at one state, to check it computes the same thing as zerog.
pub struct PeerCheck {
    pub rnea: Vec<f64>,
    pub mass_matrix_row_major: Vec<f64>,
    pub forward_dynamics: Vec<f64>,
}

/// dynibo's built-in gravity magnitude (not configurable in 0.5.3).
const DYNIBO_G: f64 = 9.80665;
/// The benchmark's gravity magnitude, along -z: (0, 0, -9.81).
const TARGET_G: f64 = 9.81;

/// Times dynibo's RNEA, mass matrix and forward dynamics on `states`.
/// `time(f)` is the shared timer: it calls `f(i)` for state indices i repeatedly and returns the
/// median ns per call. Returns [("rnea", ns), ("mass_matrix", ns), ("forward_dynamics", ns)] and
/// the outputs at states[0]. `tip` is the chain's tip link (the robot's URDF may have extra fixed
/// leaves such as the KR210's `Link1`; if dynibo cannot choose a chain, say so in the error).
pub fn run(
    urdf: &Path,
    tip: &str,
    states: &[PeerState],
    time: &mut dyn FnMut(&mut dyn FnMut(usize)) -> f64,
) -> Result<(Vec<(&'static str, f64)>, PeerCheck), String> {
    let err = |what: &str, e: dynibo::Error| format!("dynibo: {what}: {e}");
    let mut robot =
        Robot::from_urdf(urdf).map_err(|e| err(&format!("loading {}", urdf.display()), e))?;
    let n = robot.joint_count();
    // perm[k] = dynibo's index of the k-th moving joint on the path, root first.
    let perm = chain_order(&mut robot, tip)?;

    if states.is_empty() {
        return Err("dynibo: no states given".to_owned());
    }
    for (k, s) in states.iter().enumerate() {
        for (name, v) in [("q", &s.q), ("qd", &s.qd), ("qdd", &s.qdd), ("tau", &s.tau)] {
            if v.len() != n {
                return Err(format!(
                    "dynibo: state {k}: {name} has {} entries but the root->{tip} chain has {n} moving joints",
                    v.len()
                ));
            }
        }
    }

    // Inputs in dynibo's order, time-rescaled for g = 9.81 (see the module comment), flat.
    let s = DYNIBO_G / TARGET_G;
    let rs = s.sqrt();
    let m = states.len();
    let (mut q, mut qd, mut qdd, mut tau) = (
        vec![0.0; n * m],
        vec![0.0; n * m],
        vec![0.0; n * m],
        vec![0.0; n * m],
    );
    for (i, st) in states.iter().enumerate() {
        for k in 0..n {
            let d = i * n + perm[k];
            q[d] = st.q[k];
            qd[d] = rs * st.qd[k];
            qdd[d] = s * st.qdd[k];
            tau[d] = s * st.tau[k];
        }
    }
    let mut out_v = vec![0.0; n];
    let mut out_m = vec![0.0; n * n];

    // Untimed pass over every state: dynibo validates inputs and may refuse a singular
    // articulated inertia; report that here rather than time an error path. Also keeps the
    // outputs at states[0] for the check.
    let mut check = PeerCheck {
        rnea: vec![0.0; n],
        mass_matrix_row_major: vec![0.0; n * n],
        forward_dynamics: vec![0.0; n],
    };
    for i in 0..m {
        let r = i * n..(i + 1) * n;
        robot
            .inverse_dynamics(
                &q[r.clone()],
                &qd[r.clone()],
                &qdd[r.clone()],
                &[],
                &mut out_v,
            )
            .map_err(|e| err(&format!("inverse_dynamics at state {i}"), e))?;
        if i == 0 {
            for k in 0..n {
                check.rnea[k] = out_v[perm[k]] / s;
            }
        }
        robot
            .mass_matrix(&q[r.clone()], &mut out_m)
            .map_err(|e| err(&format!("mass_matrix at state {i}"), e))?;
        if i == 0 {
            // dynibo: column-major, entry (row a, col b) at b * n + a.
            for a in 0..n {
                for b in 0..n {
                    check.mass_matrix_row_major[a * n + b] = out_m[perm[b] * n + perm[a]];
                }
            }
        }
        robot
            .forward_dynamics(&q[r.clone()], &qd[r.clone()], &tau[r], &[], &mut out_v)
            .map_err(|e| err(&format!("forward_dynamics at state {i}"), e))?;
        if i == 0 {
            for k in 0..n {
                check.forward_dynamics[k] = out_v[perm[k]] / s;
            }
        }
    }

    let mut failed = false;
    let ns_rnea = time(&mut |i: usize| {
        let r = i * n..(i + 1) * n;
        let res = robot.inverse_dynamics(&q[r.clone()], &qd[r.clone()], &qdd[r], &[], &mut out_v);
        failed |= res.is_err();
        black_box(&out_v);
    });
    let ns_mass = time(&mut |i: usize| {
        let res = robot.mass_matrix(&q[i * n..(i + 1) * n], &mut out_m);
        failed |= res.is_err();
        black_box(&out_m);
    });
    let ns_fd = time(&mut |i: usize| {
        let r = i * n..(i + 1) * n;
        let res = robot.forward_dynamics(&q[r.clone()], &qd[r.clone()], &tau[r], &[], &mut out_v);
        failed |= res.is_err();
        black_box(&out_v);
    });
    if failed {
        return Err(
            "dynibo: a call failed inside a timed loop (it had succeeded untimed)".to_owned(),
        );
    }
    Ok((
        vec![
            ("rnea", ns_rnea),
            ("mass_matrix", ns_mass),
            ("forward_dynamics", ns_fd),
        ],
        check,
    ))
}

/// Checks that every moving joint of the URDF lies on the root->`tip` path and returns, for the
/// path's k-th moving joint counted from the root, its index in dynibo's joint vectors.
///
/// A joint is an ancestor of a link iff its column in that link's Jacobian is nonzero (a revolute
/// column holds the unit axis, a prismatic one the unit axis in its linear part). The joint whose
/// child link has the fewest moving ancestors among the links it moves is at that depth.
fn chain_order(robot: &mut Robot, tip: &str) -> Result<Vec<usize>, String> {
    let n = robot.joint_count();
    let link_names = || {
        (0..robot.link_count())
            .filter_map(|i| {
                robot
                    .link_id_at(i)
                    .ok()
                    .and_then(|id| robot.link_name(id).ok().map(str::to_owned))
            })
            .collect::<Vec<_>>()
            .join(", ")
    };
    let tip_id = robot
        .link_id(tip)
        .map_err(|e| format!("dynibo: tip {tip:?}: {e} (links: {})", link_names()))?;
    let q0 = vec![0.0; n];
    let mut jac = vec![0.0; 6 * n];
    let mut moves = |robot: &mut Robot, link| -> Result<Vec<bool>, String> {
        robot
            .jacobian(&q0, link, &mut jac)
            .map_err(|e| format!("dynibo: jacobian: {e}"))?;
        Ok((0..n)
            .map(|j| jac[6 * j..6 * j + 6].iter().any(|&x| x != 0.0))
            .collect())
    };

    let on_path = moves(robot, tip_id)?;
    let off: Vec<String> = (0..n)
        .filter(|&j| !on_path[j])
        .map(|j| robot.joint_name(j).unwrap_or("?").to_owned())
        .collect();
    if !off.is_empty() {
        return Err(format!(
            "dynibo cannot choose a chain: it always models the whole URDF tree and cannot \
             restrict it to the root->{tip} path or lock joints, and moving joint(s) {} are off \
             that path",
            off.join(", ")
        ));
    }

    // depth[j] = number of moving joints moving joint j's child link (including j).
    let mut depth = vec![usize::MAX; n];
    for li in 0..robot.link_count() {
        let id = robot
            .link_id_at(li)
            .map_err(|e| format!("dynibo: link {li}: {e}"))?;
        let mask = moves(robot, id)?;
        let c = mask.iter().filter(|&&b| b).count();
        for j in 0..n {
            if mask[j] {
                depth[j] = depth[j].min(c);
            }
        }
    }
    let mut perm = vec![usize::MAX; n];
    for j in 0..n {
        let d = depth[j];
        if d == 0 || d > n || perm[d - 1] != usize::MAX {
            return Err(format!(
                "dynibo: could not order the moving joints along the root->{tip} path (joint {})",
                robot.joint_name(j).unwrap_or("?")
            ));
        }
        perm[d - 1] = j;
    }
    Ok(perm)
}
