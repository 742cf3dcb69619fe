//! `Controller::last_parts`: for every law, in both gravity modes, the parts sum to the
//! torque the law commanded before the safety stage (bit for bit; computed torque within the
//! one-ulp rounding its documentation derives), the saturated parts' total is the command,
//! each part is what the law's formula says, and there are no parts when the law did not run.

use zerog_controllers::*;
use zerog_dynamics::nalgebra::SVector;
use zerog_dynamics::{Model, Workspace, friction_torque, inverse_dynamics, mass_matrix, rnea};

type V6 = SVector<f64, 6>;

mod common;
use common::model_with_drives;

fn trajectory() -> FourierTrajectory<f64, 6, 3> {
    let a = core::array::from_fn(|i| [0.2, -0.1, 0.05].map(|x| x * (1.0 + 0.1 * i as f64)));
    let b = core::array::from_fn(|i| [-0.1, 0.15, 0.02].map(|x| x * (1.0 - 0.1 * i as f64)));
    FourierTrajectory::new(0.7, V6::from([0.1, -0.8, 0.6, 0.2, 0.4, -0.3]), a, b).unwrap()
}

fn pd() -> PdGains<f64, 6> {
    PdGains::for_bandwidth(&V6::from([2e3, 3e3, 650.0, 15.0, 13.0, 3.0]), 30.0, 1.0).unwrap()
}

fn switching(layer: f64) -> SwitchingGains<f64, 6> {
    SwitchingGains {
        upsilon: V6::from([800.0, 450.0, 300.0, 70.0, 60.0, 40.0]),
        boundary_layer: V6::repeat(layer),
    }
}

fn cascade_gains(feedforward: VelocityFeedforward) -> CascadeGains<f64, 6> {
    let inertia = V6::from([2e3, 3e3, 650.0, 15.0, 13.0, 3.0]);
    let mut gains = CascadeGains::for_bandwidth(&inertia, 30.0, 1.0, 0.1, 2e-3).unwrap();
    gains.position_kd = V6::repeat(0.05);
    gains.velocity_feedforward = feedforward;
    gains
}

fn cascade(feedforward: VelocityFeedforward) -> CascadeLaw<f64, 6> {
    CascadeLaw::new(&cascade_gains(feedforward)).unwrap()
}

fn computed_torque() -> ComputedTorqueLaw<f64, 6> {
    ComputedTorqueLaw::new(ComputedTorqueGains::for_bandwidth(30.0, 1.0).unwrap()).unwrap()
}

/// Step `k` of a run: the controller's clock is set to `k` ms, so its reference sample is
/// known here, and the measured state is off it by up to 0.02 rad and 0.3 rad/s, with joint
/// `k mod 6`'s velocity error exactly zero every fifth step (VS's `sign(0)`). Returns `q, q̇`.
fn step_at<L: ControlLaw<f64, 6>>(
    c: &mut Controller<f64, 6, FourierTrajectory<f64, 6, 3>, L>,
    k: usize,
) -> (V6, V6, Command<f64, 6>) {
    let t = k as f64 * 1e-3;
    let reference = c.reference().sample(t);
    let x = k as f64;
    let q = reference.q + V6::from_fn(|i, _| 0.02 * (0.7 * x + i as f64).sin());
    let mut qd = reference.qd + V6::from_fn(|i, _| 0.3 * (1.3 * x - i as f64).cos());
    if k.is_multiple_of(5) {
        qd[k % 6] = reference.qd[k % 6];
    }
    c.set_time(t).unwrap();
    let command = c.step(1e-3, &q, &qd);
    assert_eq!(*c.desired(), reference);
    (q, qd, command)
}

/// Steps a law unlimited and with a torque limit that clips some joints, side by side, and
/// checks the parts against the unlimited torque and the limited command. `ulps` is how far
/// the total may be from the torque, in units of `EPSILON · max(|torque|, |feedforward|)`.
fn check_sum_and_saturation<L: ControlLaw<f64, 6> + Clone>(law: L, ulps: f64) {
    let limit = V6::from([3e3, 5e3, 2e3, 100.0, 60.0, 20.0]);
    let mut saturated_steps = 0;
    for mode in [GravityMode::Ground, GravityMode::Space] {
        let reference = trajectory();
        let free = SafetyConfig::with_torque_limit(V6::repeat(f64::INFINITY));
        let mut unlimited =
            Controller::new(&model_with_drives(), mode, reference, law.clone(), &free).unwrap();
        let limits = SafetyConfig::with_torque_limit(limit);
        let mut limited =
            Controller::new(&model_with_drives(), mode, reference, law.clone(), &limits).unwrap();
        for k in 0..60 {
            let torque = step_at(&mut unlimited, k).2.torque;
            let command = step_at(&mut limited, k).2;
            let parts = unlimited.last_parts().expect("the law ran");
            let total = parts.total();
            for i in 0..6 {
                let scale = torque[i].abs().max(parts.feedforward[i].abs());
                assert!(
                    (total[i] - torque[i]).abs() <= ulps * f64::EPSILON * scale,
                    "{mode:?} step {k} joint {i}: parts total {} for torque {}",
                    total[i],
                    torque[i]
                );
            }
            // Same law, same inputs, same state: the safety stage does not touch the parts.
            assert_eq!(limited.last_parts(), Some(parts));
            // The command is the parts' total clipped (clipping moves the total's rounding
            // error, if any, by no more than itself).
            for i in 0..6 {
                let clipped = total[i].clamp(-limit[i], limit[i]);
                assert!((command.torque[i] - clipped).abs() <= (total[i] - torque[i]).abs());
                assert_eq!(
                    command.status.saturated.contains(i),
                    torque[i].abs() > limit[i]
                );
            }
            saturated_steps += usize::from(!command.status.saturated.is_empty());
        }
    }
    assert!(
        saturated_steps > 0,
        "the limits clipped no step: saturation untested"
    );
}

#[test]
fn parts_sum_to_the_torque_and_clip_to_the_command() {
    // PD+, VS and the cascade sum their parts in the law's own order: bit for bit.
    check_sum_and_saturation(PdPlusLaw::new(pd()).unwrap(), 0.0);
    check_sum_and_saturation(
        VariableStructureLaw::new(pd(), switching(0.0)).unwrap(),
        0.0,
    );
    check_sum_and_saturation(
        VariableStructureLaw::new(pd(), switching(0.2)).unwrap(),
        0.0,
    );
    check_sum_and_saturation(cascade(VelocityFeedforward::Desired), 0.0);
    check_sum_and_saturation(cascade(VelocityFeedforward::Off), 0.0);
    // Computed torque: feedforward = torque − feedback, then the sum: two roundings of half
    // an ulp each (ComputedTorqueLaw's documentation).
    check_sum_and_saturation(computed_torque(), 1.0);
}

/// A controller of `law` in `mode` on the test model and trajectory, without torque limits.
fn unlimited<L: ControlLaw<f64, 6>>(
    law: L,
    mode: GravityMode,
) -> Controller<f64, 6, FourierTrajectory<f64, 6, 3>, L> {
    let free = SafetyConfig::with_torque_limit(V6::repeat(f64::INFINITY));
    Controller::new(&model_with_drives(), mode, trajectory(), law, &free).unwrap()
}

/// Runs `law` unlimited in `mode` for steps 0 to 5 (joint 5's velocity error is zero on the
/// last) and returns the last step's parts, reference sample and measured state.
fn last_step<L: ControlLaw<f64, 6>>(
    law: L,
    mode: GravityMode,
) -> (TorqueParts<f64, 6>, ReferenceSample<f64, 6>, V6, V6) {
    let mut c = unlimited(law, mode);
    let mut last = (V6::zeros(), V6::zeros());
    for k in 0..=5 {
        let (q, qd, _) = step_at(&mut c, k);
        last = (q, qd);
    }
    (c.last_parts().unwrap(), *c.desired(), last.0, last.1)
}

fn model_in(mode: GravityMode) -> Model<f64, 6> {
    ModelFeedforward::new(&model_with_drives(), mode)
        .model()
        .clone()
}

#[test]
fn pd_plus_and_vs_parts_are_feedforward_pd_and_switching() {
    let mut ws = Workspace::new();
    for mode in [GravityMode::Ground, GravityMode::Space] {
        let (pd_parts, s, q, qd) = last_step(PdPlusLaw::new(pd()).unwrap(), mode);
        let dynamics = inverse_dynamics(&model_in(mode), &mut ws, &s.q, &s.qd, &s.qdd);
        assert!((pd_parts.feedforward - dynamics).amax() <= 1e-12 * dynamics.amax());
        let error = TrackingError::new(&s, &q, &qd);
        assert_eq!(pd_parts.feedback, pd().torque(&error));
        assert_eq!(pd_parts.switching, V6::zeros());

        let gains = switching(0.0);
        let (vs_parts, ..) = last_step(VariableStructureLaw::new(pd(), gains).unwrap(), mode);
        assert_eq!(vs_parts.feedforward, pd_parts.feedforward);
        assert_eq!(vs_parts.feedback, pd_parts.feedback);
        let sign = error
            .velocity
            .map(|e| f64::from(i8::from(e > 0.0) - i8::from(e < 0.0)));
        assert_eq!(vs_parts.switching, gains.upsilon.component_mul(&sign));
        assert_eq!(error.velocity[5], 0.0);
        assert!(vs_parts.switching.iter().take(5).all(|&x| x != 0.0));
    }
}

#[test]
fn pd_plus_at_the_reference_in_space_mode_has_no_feedback() {
    // Hold: q̇_d = q̈_d = 0, no gravity: nothing to feed forward but zero, no error to feed back.
    let q = V6::from([0.1, -0.8, 0.6, 0.2, 0.4, -0.3]);
    let free = SafetyConfig::with_torque_limit(V6::repeat(f64::INFINITY));
    let law = PdPlusLaw::new(pd()).unwrap();
    let hold = Hold::new(q).unwrap();
    let mut c =
        Controller::new(&model_with_drives(), GravityMode::Space, hold, law, &free).unwrap();
    c.step(1e-3, &q, &V6::zeros());
    let parts = c.last_parts().unwrap();
    assert_eq!(parts.feedback, V6::zeros());
    assert_eq!(parts.feedforward, V6::zeros());
    // Off the reference: the feedback is K_P e exactly.
    let off = q + V6::repeat(0.01);
    c.step(1e-3, &off, &V6::zeros());
    assert_eq!(
        c.last_parts().unwrap().feedback,
        pd().kp.component_mul(&(q - off))
    );
}

#[test]
fn cascade_feedback_is_the_inner_loop_on_the_outer_loops_reference() {
    for feedforward in [VelocityFeedforward::Desired, VelocityFeedforward::Off] {
        let gains = cascade_gains(feedforward);
        let law = CascadeLaw::new(&gains).unwrap();
        let mut c = unlimited(law, GravityMode::Ground);
        let mut pd_plus = unlimited(PdPlusLaw::new(pd()).unwrap(), GravityMode::Ground);
        // The cascade by hand: outer loop, x = v_ref − q̇, filtered ẋ, K_P* x + K_D* ẋ.
        let mut derivative = FilteredDerivative::new(gains.derivative_filter_time).unwrap();
        for k in 0..20 {
            let (q, qd, _) = step_at(&mut c, k);
            step_at(&mut pd_plus, k);
            let error = TrackingError::new(c.desired(), &q, &qd);
            let x = law.outer().velocity_reference(&error, &c.desired().qd) - qd;
            let dx = derivative.update(&x, 1e-3);
            let parts = c.last_parts().unwrap();
            let inner = gains.velocity_kp.component_mul(&x) + gains.velocity_kd.component_mul(&dx);
            assert_eq!(parts.feedback, inner, "{feedforward:?} step {k}");
            let pd_parts = pd_plus.last_parts().unwrap();
            assert_eq!(parts.feedforward, pd_parts.feedforward, "the same as PD+'s");
            assert_eq!(parts.switching, V6::zeros());
        }
    }
}

#[test]
fn computed_torque_feedback_is_the_inertia_times_the_feedback_acceleration() {
    let gains = ComputedTorqueGains::<f64, 6>::for_bandwidth(30.0, 1.0).unwrap();
    let mut ws = Workspace::new();
    for mode in [GravityMode::Ground, GravityMode::Space] {
        let (parts, s, q, qd) = last_step(computed_torque(), mode);
        let m = model_in(mode);
        let error = TrackingError::new(&s, &q, &qd);
        let v = gains.kd.component_mul(&error.velocity) + gains.kp.component_mul(&error.position);
        assert_eq!(parts.feedback, mass_matrix(&m, &q) * v);
        // The rest is the model at the measured state with the desired acceleration, friction
        // on the desired velocity; it differs from `torque − feedback` by RNEA's round-off.
        let rest = rnea(&m, &mut ws, &q, &qd, &s.qdd) + friction_torque(&m, &s.qd);
        assert!((parts.feedforward - rest).amax() <= 1e-12 * rest.amax());
        assert_eq!(parts.switching, V6::zeros());
    }
}

#[test]
fn no_parts_before_a_step_while_faulted_and_after_reset() {
    let law = VariableStructureLaw::new(pd(), switching(0.0)).unwrap();
    let mut c = unlimited(law, GravityMode::Ground);
    assert_eq!(c.last_parts(), None, "no step yet");
    let (q, qd, _) = step_at(&mut c, 1);
    assert!(c.last_parts().is_some());
    c.step(1e-3, &q, &V6::repeat(f64::NAN));
    assert_eq!(
        c.last_parts(),
        None,
        "faulted: the command is the fault torque"
    );
    c.step(1e-3, &q, &qd);
    assert_eq!(c.last_parts(), None, "the fault latches");
    c.reset();
    assert_eq!(c.last_parts(), None, "reset: no step since");
    let torque = c.step(1e-3, &q, &qd).torque;
    assert_eq!(c.last_parts().map(|p| p.total()), Some(torque));
}

/// `step_with_parts` against `step` then `last_parts` on a twin controller: the same command
/// and status bit for bit, the same parts, `None` exactly where `last_parts` is `None` (a
/// faulted step, the latched fault), and after a reset the same again; with a torque limit
/// that clips, so the saturated path is covered.
fn check_step_with_parts<L: ControlLaw<f64, 6> + Clone>(law: L) {
    let limits = SafetyConfig::with_torque_limit(V6::from([3e3, 5e3, 2e3, 100.0, 60.0, 20.0]));
    for mode in [GravityMode::Ground, GravityMode::Space] {
        let reference = trajectory();
        let mut twin =
            Controller::new(&model_with_drives(), mode, reference, law.clone(), &limits).unwrap();
        let mut c =
            Controller::new(&model_with_drives(), mode, reference, law.clone(), &limits).unwrap();
        let mut saturated_steps = 0;
        for k in 0..60 {
            let (q, qd, command) = step_at(&mut twin, k);
            c.set_time(k as f64 * 1e-3).unwrap();
            let (with_parts, parts) = c.step_with_parts(1e-3, &q, &qd);
            assert_eq!(with_parts, command, "{mode:?} step {k}");
            assert_eq!(parts, twin.last_parts(), "{mode:?} step {k}");
            assert!(parts.is_some(), "{mode:?} step {k}: the law ran");
            saturated_steps += usize::from(!command.status.saturated.is_empty());
        }
        assert!(saturated_steps > 0, "{mode:?}: the limit clipped no step");
        let (q, qd, _) = step_at(&mut twin, 60);
        c.set_time(60e-3).unwrap();
        let nan = V6::repeat(f64::NAN);
        for (q, qd, what) in [(q, nan, "faulted"), (q, qd, "latched")] {
            let command = twin.step(1e-3, &q, &qd);
            assert_eq!(c.step_with_parts(1e-3, &q, &qd), (command, None), "{what}");
        }
        twin.reset();
        c.reset();
        let command = twin.step(1e-3, &q, &qd);
        assert_eq!(
            c.step_with_parts(1e-3, &q, &qd),
            (command, twin.last_parts()),
            "after reset"
        );
        assert!(twin.last_parts().is_some());
    }
}

#[test]
fn step_with_parts_is_step_then_last_parts_for_every_law() {
    check_step_with_parts(PdPlusLaw::new(pd()).unwrap());
    check_step_with_parts(VariableStructureLaw::new(pd(), switching(0.0)).unwrap());
    check_step_with_parts(VariableStructureLaw::new(pd(), switching(0.2)).unwrap());
    check_step_with_parts(cascade(VelocityFeedforward::Desired));
    check_step_with_parts(cascade(VelocityFeedforward::Off));
    check_step_with_parts(computed_torque());
}
