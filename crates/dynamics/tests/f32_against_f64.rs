//! The f32 build (what a Cortex-M4F runs) against the f64 reference on the KR210.
//!
//! Tolerance: the inputs are rounded to f32 (relative 6e-8) and each algorithm is a recursion of
//! a few hundred operations over 6 links, so its norm-wise relative error is of the order
//! κ·ε₃₂ with ε₃₂ = 1.2e-7 and κ the problem's sensitivity: small for RNEA, gravity, M and the
//! regressor (we allow 2e-5, ~170 ε₃₂), but cond(M) for forward dynamics, where the solve
//! amplifies the error; there we allow cond(M)·2e-6 (cond(M) is computed per state in f64).

mod common;

use common::{Rng, relative_error};
use zerog_dynamics::nalgebra::SVector;
use zerog_dynamics::{
    Model, Regressor, Workspace, coriolis_matrix, forward_dynamics, gravity_torque, mass_matrix,
    regressor, rnea,
};

fn down(x: &SVector<f64, 6>) -> SVector<f32, 6> {
    x.map(|v| v as f32)
}

fn up(x: &[f32]) -> Vec<f64> {
    x.iter().map(|&v| v as f64).collect()
}

#[test]
fn f32_tracks_f64_on_the_kr210() {
    let m64 = Model::<f64, 6>::default_robot();
    let m32: Model<f32, 6> = m64.cast();
    let (mut w64, mut w32) = (Workspace::new(), Workspace::new());
    let (mut y64, mut y32) = (
        Regressor::<f64, 6>::default(),
        Regressor::<f32, 6>::default(),
    );
    let mut rng = Rng::new(11);
    let mut worst = [0.0f64; 6];
    for _ in 0..500 {
        // Evaluate f64 at the f32-rounded state so that only the arithmetic differs.
        let q = down(&rng.vector(-3.0, 3.0)).map(|v| v as f64);
        let qd = down(&rng.vector(-2.0, 2.0)).map(|v| v as f64);
        let qdd = down(&rng.vector(-5.0, 5.0)).map(|v| v as f64);
        let tau = down(&rng.vector(-5000.0, 5000.0)).map(|v| v as f64);
        let (q3, qd3, qdd3, tau3) = (down(&q), down(&qd), down(&qdd), down(&tau));

        let mut record = |k: usize, got: Vec<f64>, want: &[f64], bound: f64, what: &str| {
            let e = relative_error(&got, want);
            worst[k] = worst[k].max(e / bound);
            assert!(e <= bound, "{what}: f32 relative error {e:e} > {bound:e}");
        };
        record(
            0,
            up(rnea(&m32, &mut w32, &q3, &qd3, &qdd3).as_slice()),
            rnea(&m64, &mut w64, &q, &qd, &qdd).as_slice(),
            2e-5,
            "rnea",
        );
        record(
            1,
            up(gravity_torque(&m32, &mut w32, &q3).as_slice()),
            gravity_torque(&m64, &mut w64, &q).as_slice(),
            2e-5,
            "gravity",
        );
        let m = mass_matrix(&m64, &q);
        record(
            2,
            up(mass_matrix(&m32, &q3).as_slice()),
            m.as_slice(),
            2e-5,
            "mass matrix",
        );
        record(
            3,
            up(coriolis_matrix(&m32, &mut w32, &q3, &qd3).as_slice()),
            coriolis_matrix(&m64, &mut w64, &q, &qd).as_slice(),
            2e-5,
            "coriolis",
        );
        let eig = m.symmetric_eigenvalues();
        let cond = eig.max() / eig.min();
        record(
            4,
            up(forward_dynamics(&m32, &mut w32, &q3, &qd3, &tau3)
                .unwrap()
                .as_slice()),
            forward_dynamics(&m64, &mut w64, &q, &qd, &tau)
                .unwrap()
                .as_slice(),
            cond * 2e-6,
            "forward dynamics",
        );
        regressor(&m32, &mut w32, &q3, &qd3, &qdd3, &mut y32);
        regressor(&m64, &mut w64, &q, &qd, &qdd, &mut y64);
        record(
            5,
            up(y32.as_row_major()),
            y64.as_row_major(),
            2e-5,
            "regressor",
        );
    }
    println!(
        "worst error as a fraction of its bound: rnea {:.2}, gravity {:.2}, M {:.2}, C {:.2}, FD {:.2}, Y {:.2}",
        worst[0], worst[1], worst[2], worst[3], worst[4], worst[5]
    );
}
