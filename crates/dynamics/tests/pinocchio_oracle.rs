//! zerog against Pinocchio 4.1 (fixtures made by `tools/oracle/make_pinocchio_fixtures.py`
//! with pin 4.1.0 and example-robot-data 6.0.0; the version is also read from each fixture and
//! checked) on every serial arm of example-robot-data and on the KR210: RNEA, gravity, the mass
//! matrix, the Coriolis matrix, forward dynamics and the regressor, at 100 random states each.
//!
//! Tolerance: relative error (2-norm of the difference over the 2-norm of Pinocchio's value)
//! of 1e-9 at most. Both libraries evaluate the same recursions in f64 with different operation
//! orders; the round-off of a 6- or 7-link recursion is a few hundred ulps (≈1e-13), and forward
//! dynamics adds the condition number of M (at most ~1e3 on these arms), so 1e-9 leaves margin
//! without hiding a modelling error, which shows as 1e-3 or worse.

use serde_json::Value;
use zerog_dynamics::nalgebra::{SMatrix, SVector};
use zerog_dynamics::{
    ChainSelection, Model, Parameters, Regressor, RobotDescription, Workspace, coriolis_matrix,
    forward_dynamics, gravity_torque, mass_matrix, regressor, rnea,
};

const TOLERANCE: f64 = 1e-9;
const FIXTURES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures");

/// Pinocchio orders a body's inertial parameters m, mcx, mcy, mcz, Ixx, Ixy, Iyy, Ixz, Iyz,
/// Izz; zerog's k-th inertial parameter is Pinocchio's `TO_PINOCCHIO[k]`.
const TO_PINOCCHIO: [usize; 10] = [0, 1, 2, 3, 4, 5, 7, 6, 8, 9];

fn load(robot: &str) -> (Value, RobotDescription) {
    let path = format!("{FIXTURES}/{robot}.json");
    let fixture: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(
        fixture["pinocchio_version"], "4.1.0",
        "{path}: regenerate with pin 4.1.0"
    );
    let urdf = format!("{FIXTURES}/{}", fixture["urdf"].as_str().unwrap());
    let selection = ChainSelection {
        base: fixture["base"].as_str(),
        tip: fixture["tip"].as_str(),
    };
    let description = RobotDescription::from_urdf_file(&urdf, &selection).unwrap();
    let names: Vec<String> = fixture["joint_names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap().to_string())
        .collect();
    assert_eq!(
        description.joint_names, names,
        "{robot}: same chain as Pinocchio"
    );
    (fixture, description)
}

fn vector<const N: usize>(v: &Value) -> SVector<f64, N> {
    let a = v.as_array().unwrap();
    assert_eq!(a.len(), N);
    SVector::from_fn(|i, _| a[i].as_f64().unwrap())
}

fn matrix<const R: usize, const C: usize>(v: &Value) -> SMatrix<f64, R, C> {
    let rows = v.as_array().unwrap();
    assert_eq!(rows.len(), R);
    SMatrix::from_fn(|i, j| rows[i][j].as_f64().unwrap())
}

fn relative_error(got: &[f64], want: &[f64]) -> f64 {
    let diff: f64 = got
        .iter()
        .zip(want)
        .map(|(a, b)| (a - b) * (a - b))
        .sum::<f64>()
        .sqrt();
    let norm: f64 = want.iter().map(|b| b * b).sum::<f64>().sqrt();
    diff / norm.max(1e-300)
}

fn check(robot: &str, what: &str, state: usize, got: &[f64], want: &[f64], worst: &mut f64) {
    let e = relative_error(got, want);
    *worst = worst.max(e);
    assert!(
        e <= TOLERANCE,
        "{robot} state {state}: {what} relative error {e:e} > {TOLERANCE:e}\n zerog {got:?}\n pinocchio {want:?}"
    );
}

fn compare<const N: usize>(robot: &str) {
    let (fixture, description) = load(robot);
    let mut model: Model<f64, N> = description.to_model().unwrap();
    model.set_gravity(vector::<3>(&fixture["gravity"])).unwrap();
    // The fixture's armature, and a check that the parameters zerog reads from the URDF are
    // Pinocchio's (after the permutation of the inertia entries).
    let armature = vector::<N>(&fixture["armature"]);
    let mut p: Parameters<f64, N> = model.parameters();
    for (b, block) in fixture["parameters_pinocchio_order"]
        .as_array()
        .unwrap()
        .iter()
        .enumerate()
    {
        for k in 0..10 {
            let want = block[TO_PINOCCHIO[k]].as_f64().unwrap();
            let got = p.links[b][k];
            assert!(
                (got - want).abs() <= 1e-12 * want.abs().max(1.0),
                "{robot} link {b} parameter {k}: zerog {got} pinocchio {want}"
            );
        }
        p.links[b][10] = armature[b];
    }
    model.set_parameters(&p).unwrap();

    let mut ws = Workspace::new();
    let mut y = Regressor::default();
    let mut worst = [0.0f64; 6];
    let states = fixture["states"].as_array().unwrap();
    assert!(states.len() >= 100);
    for (s, st) in states.iter().enumerate() {
        let q = vector::<N>(&st["q"]);
        let qd = vector::<N>(&st["qd"]);
        let qdd = vector::<N>(&st["qdd"]);
        let tau = vector::<N>(&st["tau"]);
        let tau_rnea = rnea(&model, &mut ws, &q, &qd, &qdd);
        check(
            robot,
            "rnea",
            s,
            tau_rnea.as_slice(),
            vector::<N>(&st["rnea"]).as_slice(),
            &mut worst[0],
        );
        let g = gravity_torque(&model, &mut ws, &q);
        check(
            robot,
            "gravity",
            s,
            g.as_slice(),
            vector::<N>(&st["gravity_torque"]).as_slice(),
            &mut worst[1],
        );
        let m = mass_matrix(&model, &q);
        check(
            robot,
            "mass matrix",
            s,
            m.as_slice(),
            matrix::<N, N>(&st["mass_matrix"]).as_slice(),
            &mut worst[2],
        );
        let c = coriolis_matrix(&model, &mut ws, &q, &qd);
        check(
            robot,
            "coriolis",
            s,
            c.as_slice(),
            matrix::<N, N>(&st["coriolis"]).as_slice(),
            &mut worst[3],
        );
        let a = forward_dynamics(&model, &mut ws, &q, &qd, &tau).unwrap();
        check(
            robot,
            "forward dynamics",
            s,
            a.as_slice(),
            vector::<N>(&st["aba"]).as_slice(),
            &mut worst[4],
        );
        regressor(&model, &mut ws, &q, &qd, &qdd, &mut y);
        let rows = st["regressor"].as_array().unwrap();
        let mut got = Vec::new();
        let mut want = Vec::new();
        for j in 0..N {
            for b in 0..N {
                for k in 0..10 {
                    got.push(y.rows[j][b][k]);
                    want.push(rows[j][10 * b + TO_PINOCCHIO[k]].as_f64().unwrap());
                }
            }
        }
        check(robot, "regressor", s, &got, &want, &mut worst[5]);
    }
    println!(
        "{robot}: worst relative error rnea {:.1e}, gravity {:.1e}, M {:.1e}, C {:.1e}, FD {:.1e}, Y {:.1e}",
        worst[0], worst[1], worst[2], worst[3], worst[4], worst[5]
    );
}

#[test]
fn kr210() {
    compare::<6>("kr210");
}
#[test]
fn ur3() {
    compare::<6>("ur3");
}
#[test]
fn ur5() {
    compare::<6>("ur5");
}
#[test]
fn ur10() {
    compare::<6>("ur10");
}
#[test]
fn panda() {
    compare::<7>("panda");
}
#[test]
fn kinova() {
    compare::<6>("kinova");
}
#[test]
fn xarm7() {
    compare::<7>("xarm7");
}
#[test]
fn z1() {
    compare::<6>("z1");
}
#[test]
fn so100() {
    compare::<5>("so100");
}
#[test]
fn synthetic7() {
    // Hand-written: prismatic joints, unaligned axes, rpy everywhere, fixed links between
    // movable joints, a fixed side branch and a locked off-chain joint.
    compare::<7>("synthetic7");
}
