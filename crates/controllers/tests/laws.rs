//! Each control law's pieces on their own: the cascade's outer and inner loops, the filtered
//! derivative, the switching term (`sign(0) = 0`, boundary layer), the feedforward's ground
//! and space forms, computed torque at zero error, and the σ̄ tool.

use zerog_controllers::*;
use zerog_dynamics::nalgebra::SVector;
use zerog_dynamics::{Model, Workspace, gravity_torque, inverse_dynamics};

type V6 = SVector<f64, 6>;

mod common;
use common::model_with_drives;

fn sample() -> ReferenceSample<f64, 6> {
    ReferenceSample {
        q: V6::from([0.3, -0.2, 0.4, 1.0, -0.5, 0.7]),
        qd: V6::from([0.5, -0.3, 0.2, 1.1, -0.7, 0.9]),
        qdd: V6::from([1.0, 0.5, -0.8, 2.0, 1.5, -2.5]),
    }
}

#[test]
fn outer_loop_makes_the_velocity_reference() {
    let kp = V6::repeat(15.0);
    let kd = V6::repeat(0.1);
    let error = TrackingError {
        position: V6::from([0.01, -0.02, 0.0, 0.0, 0.03, 0.0]),
        velocity: V6::from([0.1, 0.0, -0.1, 0.0, 0.0, 0.2]),
    };
    let qd_desired = V6::from([1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
    let with = PositionLoop::new(kp, kd, VelocityFeedforward::Desired).unwrap();
    let without = PositionLoop::new(kp, kd, VelocityFeedforward::Off).unwrap();
    let pd = kp.component_mul(&error.position) + kd.component_mul(&error.velocity);
    assert_eq!(without.velocity_reference(&error, &qd_desired), pd);
    assert_eq!(
        with.velocity_reference(&error, &qd_desired),
        pd + qd_desired
    );
}

#[test]
fn inner_loop_is_a_pd_on_the_velocity_error_with_a_filtered_derivative() {
    let (kp, kd, tau, h) = (V6::repeat(200.0), V6::repeat(3.0), 2e-3, 1e-3);
    let mut inner = VelocityLoop::new(kp, kd, tau).unwrap();
    // First call: the derivative starts at zero (no kick from an unknown past).
    let v_ref = V6::repeat(1.0);
    assert_eq!(inner.torque(&v_ref, &V6::zeros(), h), kp * 1.0);
    // A velocity error ramping at 10 (rad/s)/s: backward Euler moves the filtered derivative
    // from 0 towards 10 by the factor τ_f/(τ_f + h) = 2/3 per step, 10 (1 − (2/3)^k) after k.
    let mut torque = V6::zeros();
    for k in 1..=40 {
        let x = 1.0 + 10.0 * k as f64 * h;
        torque = inner.torque(&V6::repeat(x), &V6::zeros(), h);
    }
    let x = 1.0 + 10.0 * 40.0 * h;
    let derivative = 10.0 * (1.0 - (2.0f64 / 3.0).powi(40));
    assert!((torque - (kp * x + kd * derivative)).amax() < 1e-9);
    // Reset forgets the filter: again no derivative on the first call.
    inner.reset();
    assert_eq!(inner.torque(&v_ref, &V6::zeros(), h), kp * 1.0);
}

#[test]
fn filtered_derivative_is_backward_euler() {
    let mut d = FilteredDerivative::<f64, 1>::new(0.0).unwrap();
    assert_eq!(d.update(&SVector::from([5.0]), 0.1)[0], 0.0);
    assert!((d.update(&SVector::from([6.0]), 0.1)[0] - 10.0).abs() < 1e-12);
    // τ_f > 0: a unit step gives 1/(τ+h), then decays by τ/(τ+h) per step.
    let mut f = FilteredDerivative::<f64, 1>::new(0.3).unwrap();
    f.update(&SVector::from([0.0]), 0.1);
    let first = f.update(&SVector::from([1.0]), 0.1)[0];
    let second = f.update(&SVector::from([1.0]), 0.1)[0];
    assert!((first - 1.0 / 0.4).abs() < 1e-12);
    assert!((second - first * 0.3 / 0.4).abs() < 1e-12);
}

/// With q̇_d fed forward and no derivative terms the cascade is PD+ with `K_P = K_P* K_p`,
/// `K_D = K_P* (1 + K_d)` (`K_d` here 0.2 to check its place); the torques agree to round-off.
#[test]
fn the_cascade_without_derivative_is_pd_plus() {
    let model = model_with_drives();
    let mut gains = CascadeGains::for_bandwidth(&V6::repeat(100.0), 30.0, 1.0, 0.0, 0.0).unwrap();
    gains.position_kd = V6::repeat(0.2);
    let pd = PdGains {
        kp: gains.velocity_kp.component_mul(&gains.position_kp),
        kd: gains.velocity_kp * 1.2,
    };
    let hold = Hold::new(sample().q).unwrap();
    let config = SafetyConfig::with_torque_limit(V6::repeat(f64::INFINITY));
    let mut cascade = Controller::new(
        &model,
        GravityMode::Ground,
        hold,
        CascadeLaw::new(&gains).unwrap(),
        &config,
    )
    .unwrap();
    let mut pd_plus = Controller::new(
        &model,
        GravityMode::Ground,
        hold,
        PdPlusLaw::new(pd).unwrap(),
        &config,
    )
    .unwrap();
    for k in 0..50 {
        let q = sample().q + V6::repeat(0.01 * (k as f64).sin());
        let qd = V6::repeat(0.1 * (k as f64 * 0.3).cos());
        let (a, b) = (
            cascade.step(1e-3, &q, &qd).torque,
            pd_plus.step(1e-3, &q, &qd).torque,
        );
        assert!((a - b).amax() <= 1e-9 * b.amax(), "{a} vs {b}");
    }
}

#[test]
fn switching_term_has_sign_zero_and_a_boundary_layer() {
    let upsilon = V6::repeat(100.0);
    let sign = SwitchingGains {
        upsilon,
        boundary_layer: V6::zeros(),
    };
    let layer = SwitchingGains {
        upsilon,
        boundary_layer: V6::repeat(0.01),
    };
    let e = V6::from([0.0, -0.0, 1e-300, -1e-300, 0.005, -0.5]);
    assert_eq!(
        sign.torque(&e),
        V6::from([0.0, 0.0, 100.0, -100.0, 100.0, -100.0])
    );
    let t = layer.torque(&e);
    assert_eq!(t[0], 0.0);
    assert!((t[4] - 50.0).abs() < 1e-12, "inside the layer: linear");
    assert_eq!(t[5], -100.0, "outside: saturated");
    // for_bound: Υ = margin × bound and φ = layer · Υ · h / J.
    let g = SwitchingGains::for_bound(&V6::repeat(50.0), 1.2, &V6::repeat(3.0), 1e-3, 3.0).unwrap();
    assert!((g.upsilon[0] - 60.0).abs() < 1e-12);
    assert!((g.boundary_layer[0] - 3.0 * 60.0 * 1e-3 / 3.0).abs() < 1e-15);
}

#[test]
fn vs_at_zero_velocity_error_is_pd_plus() {
    let model = model_with_drives();
    let pd = PdGains::for_bandwidth(&V6::repeat(100.0), 30.0, 1.0).unwrap();
    let switching = SwitchingGains {
        upsilon: V6::repeat(500.0),
        boundary_layer: V6::zeros(),
    };
    let s = sample();
    let hold = Hold::new(s.q).unwrap();
    let config = SafetyConfig::with_torque_limit(V6::repeat(f64::INFINITY));
    let mut vs = Controller::new(
        &model,
        GravityMode::Ground,
        hold,
        VariableStructureLaw::new(pd, switching).unwrap(),
        &config,
    )
    .unwrap();
    let mut pd_plus = Controller::new(
        &model,
        GravityMode::Ground,
        hold,
        PdPlusLaw::new(pd).unwrap(),
        &config,
    )
    .unwrap();
    let q = s.q + V6::repeat(0.01);
    // ė = 0 exactly (Hold: q̇_d = 0): sign(0) = 0, no switching torque.
    assert_eq!(
        vs.step(1e-3, &q, &V6::zeros()).torque,
        pd_plus.step(1e-3, &q, &V6::zeros()).torque
    );
    // ė > 0 on every joint: +Υ.
    let qd = V6::repeat(-1e-6);
    let difference = vs.step(1e-3, &q, &qd).torque - pd_plus.step(1e-3, &q, &qd).torque;
    assert!((difference - V6::repeat(500.0)).amax() < 1e-9);
}

#[test]
fn feedforward_is_inverse_dynamics_on_the_desired_motion_and_space_drops_gravity() {
    let model = model_with_drives();
    let s = sample();
    let mut ws = Workspace::new();
    let mut ground = ModelFeedforward::new(&model, GravityMode::Ground);
    let mut space = ModelFeedforward::new(&model, GravityMode::Space);
    let full = inverse_dynamics(&model, &mut ws, &s.q, &s.qd, &s.qdd);
    let g = gravity_torque(&model, &mut ws, &s.q);
    let scale = full.amax();
    assert!((ground.feedforward(&s) - full).amax() <= 1e-12 * scale);
    assert!(
        (space.feedforward(&s) - (full - g)).amax() <= 1e-12 * scale,
        "eq. 37"
    );
    // Computed torque at zero error is the feedforward.
    let law = ComputedTorqueGains::<f64, 6>::for_bandwidth(30.0, 1.0).unwrap();
    let hold = Hold::new(s.q).unwrap();
    let config = SafetyConfig::with_torque_limit(V6::repeat(f64::INFINITY));
    let mut ct = Controller::new(
        &model,
        GravityMode::Ground,
        hold,
        ComputedTorqueLaw::new(law).unwrap(),
        &config,
    )
    .unwrap();
    let torque = ct.step(1e-3, &s.q, &V6::zeros()).torque;
    let at_rest = ReferenceSample::at_rest(s.q);
    assert!((torque - ground.feedforward(&at_rest)).amax() <= 1e-12 * scale);
}

#[test]
fn computed_torque_is_the_model_inverse_at_the_measured_state() {
    let model = model_with_drives();
    let mut ws = Workspace::new();
    let s = sample();
    let (q, qd) = (s.q + V6::repeat(0.02), s.qd - V6::repeat(0.05));
    let gains = ComputedTorqueGains::<f64, 6>::for_bandwidth(30.0, 1.0).unwrap();
    let mut law = ComputedTorqueLaw::new(gains).unwrap();
    let mut ff = ModelFeedforward::new(&model, GravityMode::Ground);
    let torque = law.torque(&mut ff, &s, &q, &qd, 1e-3);
    let a = s.qdd + gains.kd.component_mul(&(s.qd - qd)) + gains.kp.component_mul(&(s.q - q));
    let friction_desired = zerog_dynamics::friction_torque(&model, &s.qd);
    let expected = zerog_dynamics::rnea(&model, &mut ws, &q, &qd, &a) + friction_desired;
    assert!((torque - expected).amax() <= 1e-12 * expected.amax());
}

#[test]
fn switching_bound_is_zero_for_an_exact_model_and_the_friction_error_otherwise() {
    let model = model_with_drives();
    let reference = QuinticMove::new(V6::zeros(), V6::repeat(0.5), 0.0, 2.0).unwrap();
    let exact = switching_gain_bound(
        &model,
        GravityMode::Ground,
        &model,
        &reference,
        0.0,
        2.0,
        201,
    )
    .unwrap();
    assert_eq!(exact.per_joint, V6::zeros());
    assert_eq!(exact.norm, 0.0);
    // Only the Coulomb friction halved: σ̄ = −fc/2 sign(q̇_d), so max|σ̄_i| = 25 N m and
    // ‖σ̄‖ = 25 √6 while all joints move.
    let mut halved = model.clone();
    let mut p = halved.parameters();
    for i in 0..6 {
        p.links[i][11] *= 0.5;
    }
    halved.set_parameters(&p).unwrap();
    let b = switching_gain_bound(
        &halved,
        GravityMode::Ground,
        &model,
        &reference,
        0.0,
        2.0,
        201,
    )
    .unwrap();
    assert!((b.per_joint - V6::repeat(25.0)).amax() < 1e-9);
    assert!((b.norm - 25.0 * 6f64.sqrt()).abs() < 1e-9);
    // A space controller on a ground plant misses G entirely: σ̄ = −G.
    let s = switching_gain_bound(
        &model,
        GravityMode::Space,
        &model,
        &reference,
        0.0,
        2.0,
        201,
    )
    .unwrap();
    let mut ws = Workspace::new();
    let g0 = gravity_torque(&model, &mut ws, &V6::zeros());
    assert!(s.per_joint[1] >= g0[1].abs());
}

#[test]
fn gain_designs_share_the_error_dynamics() {
    let inertia = V6::from([2e3, 3e3, 650.0, 15.0, 13.0, 3.0]);
    let (w, z) = (30.0, 0.8);
    let pd = PdGains::for_bandwidth(&inertia, w, z).unwrap();
    let cascade = CascadeGains::for_bandwidth(&inertia, w, z, 0.0, 0.0).unwrap();
    for i in 0..6 {
        assert!((pd.kp[i] - inertia[i] * w * w).abs() <= 1e-12 * pd.kp[i]);
        assert!((pd.kd[i] - 2.0 * z * w * inertia[i]).abs() <= 1e-12 * pd.kd[i]);
        let stiffness = cascade.velocity_kp[i] * cascade.position_kp[i];
        assert!((stiffness - pd.kp[i]).abs() <= 1e-12 * pd.kp[i]);
        assert!((cascade.velocity_kp[i] - pd.kd[i]).abs() <= 1e-12 * pd.kd[i]);
    }
    let model = Model::<f64, 6>::default_robot();
    let hold = Hold::new(V6::zeros()).unwrap();
    let envelope = joint_inertia_envelope(&model, &hold, 0.0, 1.0, 2).unwrap();
    let m = zerog_dynamics::mass_matrix(&model, &V6::zeros());
    assert_eq!(envelope, m.diagonal());
    assert!(joint_inertia_envelope(&model, &hold, 1.0, 1.0, 2).is_err());
}
