//! Properties of the rigid-body dynamics that hold for any arm, on random states of the KR210
//! and the UR5 (with random armature and friction added).

mod common;

use common::{Rng, fixture_robot, norm, relative_error, with_random_drive};
use zerog_dynamics::nalgebra::{SMatrix, SVector};
use zerog_dynamics::simulate::{Integrator, State, step};
use zerog_dynamics::{
    Model, Regressor, Workspace, coriolis_matrix, forward_dynamics, gravity_torque,
    inverse_dynamics, kinetic_energy, mass_matrix, potential_energy, regressor, rnea,
};

const STATES: usize = 200;

fn robots() -> Vec<(&'static str, Model<f64, 6>)> {
    let mut rng = Rng::new(7);
    let kr210 = Model::default_robot();
    let ur5 = fixture_robot::<6>("ur5", None, None);
    vec![
        ("kr210", with_random_drive(&kr210, &mut rng)),
        ("ur5", with_random_drive(&ur5, &mut rng)),
    ]
}

fn random_state(rng: &mut Rng) -> (SVector<f64, 6>, SVector<f64, 6>, SVector<f64, 6>) {
    (
        rng.vector(-3.0, 3.0),
        rng.vector(-2.0, 2.0),
        rng.vector(-5.0, 5.0),
    )
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    let mut rng = Rng::new(1);
    for (name, model) in robots() {
        for _ in 0..STATES {
            let (q, _, _) = random_state(&mut rng);
            let m = mass_matrix(&model, &q);
            assert_eq!(m, m.transpose(), "{name}: M must be exactly symmetric");
            let eig = m.symmetric_eigenvalues();
            assert!(
                eig.min() > 0.0,
                "{name}: M not positive definite at {q:?}: {eig:?}"
            );
        }
    }
}

#[test]
fn mdot_minus_2c_is_skew_symmetric_and_c_qd_matches_rnea() {
    // Ṁ by central differences along q̇ with step h: truncation O(h²‖M'''‖‖q̇‖³) and round-off
    // O(ε‖M‖/h); h = 1e-5 makes both ≈1e-10·‖M‖, so 1e-7 of the scale ‖M‖‖q̇‖ + ‖C‖ is a safe
    // yet sharp bound (a wrong C violates it by order 1).
    let h = 1e-5;
    let mut rng = Rng::new(2);
    for (name, model) in robots() {
        let mut ws = Workspace::new();
        for _ in 0..STATES {
            let (q, qd, _) = random_state(&mut rng);
            let plus = mass_matrix(&model, &(q + qd * h));
            let minus = mass_matrix(&model, &(q - qd * h));
            let m_dot = (plus - minus) / (2.0 * h);
            let c = coriolis_matrix(&model, &mut ws, &q, &qd);
            let n: SMatrix<f64, 6, 6> = m_dot - c * 2.0;
            let scale =
                norm(mass_matrix(&model, &q).as_slice()) * norm(qd.as_slice()) + norm(c.as_slice());
            let asym = norm((n + n.transpose()).as_slice());
            assert!(
                asym <= 1e-7 * scale,
                "{name}: |N + Nᵀ| = {asym:e}, scale {scale:e}"
            );
            // C q̇ is exactly the velocity part of Newton–Euler.
            let velocity_terms = rnea(&model, &mut ws, &q, &qd, &SVector::zeros())
                - gravity_torque(&model, &mut ws, &q);
            let e = relative_error((c * qd).as_slice(), velocity_terms.as_slice());
            assert!(e < 1e-12, "{name}: C q̇ vs RNEA relative error {e:e}");
        }
    }
}

#[test]
fn regressor_times_parameters_is_inverse_dynamics() {
    let mut rng = Rng::new(3);
    for (name, model) in robots() {
        let mut ws = Workspace::new();
        let mut y = Regressor::default();
        let p = model.parameters();
        for k in 0..STATES {
            let (q, mut qd, qdd) = random_state(&mut rng);
            if k % 10 == 0 {
                qd[k % 6] = 0.0; // sign(0) = 0 in both
            }
            regressor(&model, &mut ws, &q, &qd, &qdd, &mut y);
            let tau = inverse_dynamics(&model, &mut ws, &q, &qd, &qdd);
            // Both sum the same ~10² terms in different orders: a few ulps of the largest term.
            let e = relative_error(y.apply(&p).as_slice(), tau.as_slice());
            assert!(e < 1e-12, "{name}: |Yp − τ|/|τ| = {e:e}");
        }
    }
}

#[test]
fn forward_dynamics_inverts_rnea() {
    let mut rng = Rng::new(4);
    for (name, model) in robots() {
        let mut ws = Workspace::new();
        for _ in 0..STATES {
            let (q, qd, qdd) = random_state(&mut rng);
            let tau = rnea(&model, &mut ws, &q, &qd, &qdd);
            let back = forward_dynamics(&model, &mut ws, &q, &qd, &tau).unwrap();
            // The solve loses up to cond(M)·ε; cond(M) of these arms stays below 1e5.
            let e = relative_error(back.as_slice(), qdd.as_slice());
            assert!(e < 1e-9, "{name}: FD(RNEA(q̈)) vs q̈ relative error {e:e}");
        }
    }
}

#[test]
fn gravity_torque_is_zero_without_gravity() {
    let mut rng = Rng::new(5);
    for (name, model) in robots() {
        let space = model.without_gravity();
        let mut ws = Workspace::new();
        for _ in 0..STATES {
            let (q, _, _) = random_state(&mut rng);
            let g = gravity_torque(&space, &mut ws, &q);
            assert_eq!(
                g,
                SVector::<f64, 6>::zeros(),
                "{name}: gravity torque in space mode"
            );
            assert!(norm(gravity_torque(&model, &mut ws, &q).as_slice()) > 0.0);
        }
    }
}

#[test]
fn default_robot_gravity_matches_its_readme() {
    // Reference values printed by Pinocchio 4.1 in ../shared/models/kuka_kr210/README.md, to
    // the digits given there.
    let model = Model::<f64, 6>::default_robot();
    let mut ws = Workspace::new();
    let cases: [([f64; 6], [f64; 6]); 2] = [
        (
            [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            [0.0, -4762.6, -4604.4, 5.91, -41.8, -0.00094],
        ),
        (
            [0.0, 0.5, -0.5, 0.0, 0.5, 0.0],
            [0.0, -12412.3, -4599.3, 5.91, -36.7, -0.00083],
        ),
    ];
    for (q, want) in cases {
        let g = gravity_torque(&model, &mut ws, &SVector::from(q));
        for i in 0..6 {
            // Half a unit in the last printed digit (3 significant digits for the small ones).
            let digits = if want[i].abs() >= 1000.0 {
                0.05
            } else {
                0.005 * want[i].abs().max(1e-3)
            };
            assert!(
                (g[i] - want[i]).abs() <= digits.max(5e-6),
                "joint {i}: {} vs {}",
                g[i],
                want[i]
            );
        }
    }
}

/// Total energy drift of an unactuated, frictionless KR210 over 10 s of RK4 with step `dt`.
fn rk4_energy_drift(dt: f64) -> (f64, f64) {
    let model = Model::<f64, 6>::default_robot();
    let mut ws = Workspace::new();
    let mut state = State {
        q: SVector::from([0.3, -0.2, 0.4, 0.5, -0.6, 0.7]),
        qd: SVector::from([0.4, -0.3, 0.5, 1.0, -0.8, 1.2]),
    };
    let energy = |ws: &mut Workspace<f64, 6>, s: &State<f64, 6>| {
        kinetic_energy(&model, &s.q, &s.qd) + potential_energy(&model, ws, &s.q)
    };
    let e0 = energy(&mut ws, &state);
    let kinetic0 = kinetic_energy(&model, &state.q, &state.qd);
    let steps = (10.0 / dt).round() as usize;
    let mut worst: f64 = 0.0;
    for _ in 0..steps {
        step(
            &model,
            &mut ws,
            &mut state,
            &SVector::zeros(),
            dt,
            Integrator::RungeKutta4,
        )
        .unwrap();
        worst = worst.max((energy(&mut ws, &state) - e0).abs());
    }
    (worst, kinetic0)
}

#[test]
fn rk4_conserves_energy_to_fourth_order() {
    // RK4's global error is C·T·h⁴, so halving h must shrink the drift about 16-fold (we
    // accept 8 to 32 for the pre-asymptotic regime); and at h = 1 ms the drift must be a tiny
    // fraction of the kinetic energy that is exchanged with potential energy.
    let (coarse, kinetic) = rk4_energy_drift(2e-3);
    let (fine, _) = rk4_energy_drift(1e-3);
    let ratio = coarse / fine;
    println!(
        "RK4 energy drift over 10 s: h=2ms {coarse:e} J, h=1ms {fine:e} J, ratio {ratio:.1}, kinetic energy {kinetic:.1} J"
    );
    assert!(
        (8.0..=32.0).contains(&ratio),
        "drift ratio {ratio} is not fourth order"
    );
    assert!(
        fine <= 1e-6 * kinetic,
        "drift {fine:e} J vs kinetic energy {kinetic:e} J"
    );
}

#[test]
fn parameters_round_trip_through_the_model() {
    for (name, model) in robots() {
        let p = model.parameters();
        let mut copy = model.clone();
        copy.set_parameters(&p).unwrap();
        assert_eq!(
            copy, model,
            "{name}: writing back what was read changes nothing"
        );
        let flat = zerog_dynamics::Parameters::<f64, 6>::from_slice(p.as_slice()).unwrap();
        assert_eq!(flat, p);
        assert!(zerog_dynamics::Parameters::<f64, 6>::from_slice(&p.as_slice()[1..]).is_none());
        // A changed parameter changes the dynamics exactly as the regressor says.
        let mut q2 = p;
        q2.links[2][0] += 10.0; // 10 kg more on link 3
        let mut heavier = model.clone();
        heavier.set_parameters(&q2).unwrap();
        let mut ws = Workspace::new();
        let mut y = Regressor::default();
        let (q, qd, qdd) = (
            SVector::from_element(0.3),
            SVector::from_element(0.2),
            SVector::from_element(0.1),
        );
        regressor(&model, &mut ws, &q, &qd, &qdd, &mut y);
        let predicted = inverse_dynamics(&model, &mut ws, &q, &qd, &qdd)
            + SVector::<f64, 6>::from_fn(|j, _| y.rows[j][2][0] * 10.0);
        let e = relative_error(
            inverse_dynamics(&heavier, &mut ws, &q, &qd, &qdd).as_slice(),
            predicted.as_slice(),
        );
        assert!(e < 1e-12, "{name}: {e:e}");
        // Negative masses are refused by name.
        let mut bad = p;
        bad.links[1][0] = -1.0;
        assert_eq!(
            copy.set_parameters(&bad),
            Err(zerog_dynamics::ModelError::NegativeMass { joint: 1 })
        );
    }
}

/// Gravity and parameters beyond the model's bounds are refused by name, and leave the model
/// as it was; the bounds themselves are accepted.
#[test]
fn values_beyond_the_bounds_are_refused_and_change_nothing() {
    use zerog_dynamics::nalgebra::Vector3;
    use zerog_dynamics::{MAX_GRAVITY, MAX_PARAMETER, ModelError};
    let mut model = Model::<f64, 6>::default_robot();
    let original = model.clone();
    assert_eq!(
        model.set_gravity(Vector3::new(0.0, 0.0, 1e308)),
        Err(ModelError::GravityOutOfRange { magnitude: 1e308 })
    );
    assert!(matches!(
        model.set_gravity(Vector3::new(1e200, 1e200, 0.0)),
        Err(ModelError::GravityOutOfRange { .. })
    ));
    assert_eq!(model, original);
    model
        .set_gravity(Vector3::new(0.0, 0.0, -MAX_GRAVITY))
        .unwrap();
    model.set_gravity(*original.gravity()).unwrap();
    for (k, what) in [
        (0, "the body mass"),
        (1, "the body's first moment of mass"),
        (7, "the body's inertia"),
        (10, "the drive's armature or friction"),
        (12, "the drive's armature or friction"),
    ] {
        let mut p = model.parameters();
        p.links[3][k] = 1e300;
        assert_eq!(
            model.set_parameters(&p),
            Err(ModelError::OutOfRange {
                joint: 3,
                what,
                value: 1e300,
                bound: MAX_PARAMETER
            })
        );
        assert_eq!(model, original);
        p.links[3][k] = MAX_PARAMETER;
        let mut at_bound = model.clone();
        at_bound.set_parameters(&p).unwrap();
    }
    let message = ModelError::GravityOutOfRange { magnitude: 1e308 }.to_string();
    assert!(
        message.contains("1e308") && message.contains("1e3"),
        "{message}"
    );
}

/// Forward dynamics says when finite inputs overflow, apart from a mass matrix that is not
/// positive definite.
#[test]
fn forward_dynamics_of_an_overflowing_state_is_a_non_finite_result() {
    let model = Model::<f64, 6>::default_robot();
    let mut ws = Workspace::new();
    let q = SVector::from_element(0.3);
    let huge = SVector::from_element(1e200);
    let zero = SVector::zeros();
    assert_eq!(
        forward_dynamics(&model, &mut ws, &q, &huge, &zero),
        Err(zerog_dynamics::DynamicsError::NonFiniteResult)
    );
    assert!(
        rnea(&model, &mut ws, &q, &huge, &zero)
            .iter()
            .any(|x| !x.is_finite()),
        "the servo-path algorithms return the overflow as it is; the checked callers refuse it"
    );
}
