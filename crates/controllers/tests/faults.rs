//! The safety stage on the servo path: non-finite measurements and bad periods fault (and
//! latch) with a defined safe torque, never a NaN; saturation and the rate limit act and say
//! so; constructors refuse bad numbers with a typed error.

use zerog_controllers::*;
use zerog_dynamics::Model;
use zerog_dynamics::nalgebra::SVector;

type V6 = SVector<f64, 6>;

const LIMIT: [f64; 6] = [20e3, 25e3, 12e3, 2e3, 2e3, 1.2e3];

fn gains() -> PdGains<f64, 6> {
    PdGains::for_bandwidth(&V6::from([2e3, 3e3, 650.0, 15.0, 13.0, 3.0]), 30.0, 1.0).unwrap()
}

fn controller(config: SafetyConfig<f64, 6>) -> PdPlus<f64, 6, QuinticMove<f64, 6>> {
    let model = Model::<f64, 6>::default_robot();
    let goal = V6::from([0.5, 0.3, -0.4, 1.0, 0.6, -1.0]);
    let reference = QuinticMove::new(V6::zeros(), goal, 0.0, 2.0).unwrap();
    Controller::new(
        &model,
        GravityMode::Ground,
        reference,
        PdPlusLaw::new(gains()).unwrap(),
        &config,
    )
    .unwrap()
}

fn limited(fault_torque: FaultTorque) -> SafetyConfig<f64, 6> {
    SafetyConfig {
        fault_torque,
        ..SafetyConfig::with_torque_limit(V6::from(LIMIT))
    }
}

/// A few healthy steps along the move, so that there is a last torque to hold.
fn warmed_up(config: SafetyConfig<f64, 6>) -> (PdPlus<f64, 6, QuinticMove<f64, 6>>, V6) {
    let mut c = controller(config);
    let mut last = V6::zeros();
    for k in 0..10 {
        let q = c.reference().sample(k as f64 * 1e-3).q;
        let command = c.step(1e-3, &q, &V6::zeros());
        assert!(command.status.is_nominal());
        last = command.torque;
    }
    assert!(last.norm() > 1e3, "the gravity hold is a large torque");
    (c, last)
}

#[test]
fn every_non_finite_measurement_faults_with_the_safe_torque() {
    let bad_values = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
    for fault_torque in [FaultTorque::Zero, FaultTorque::HoldLast] {
        for input in ["q", "qd"] {
            for joint in 0..6 {
                for bad in bad_values {
                    let (mut c, last) = warmed_up(limited(fault_torque));
                    let (mut q, mut qd) = (V6::zeros(), V6::zeros());
                    if input == "q" {
                        q[joint] = bad;
                    } else {
                        qd[joint] = bad;
                    }
                    let command = c.step(1e-3, &q, &qd);
                    let expected_fault = if input == "q" {
                        Fault::NonFinitePosition { joint }
                    } else {
                        Fault::NonFiniteVelocity { joint }
                    };
                    assert_eq!(command.status.fault, Some(expected_fault));
                    let expected = match fault_torque {
                        FaultTorque::Zero => V6::zeros(),
                        FaultTorque::HoldLast => last,
                    };
                    assert_eq!(command.torque, expected, "{input}[{joint}] = {bad}");
                }
            }
        }
    }
}

#[test]
fn a_bad_period_faults() {
    for (period, fault) in [
        (f64::NAN, Fault::NonFinitePeriod),
        (f64::INFINITY, Fault::NonFinitePeriod),
        (f64::NEG_INFINITY, Fault::NonFinitePeriod),
        (0.0, Fault::NonPositivePeriod),
        (-0.0, Fault::NonPositivePeriod),
        (-1e-3, Fault::NonPositivePeriod),
    ] {
        let (mut c, _) = warmed_up(limited(FaultTorque::Zero));
        let time = c.time();
        let command = c.step(period, &V6::zeros(), &V6::zeros());
        assert_eq!(command.status.fault, Some(fault), "period {period}");
        assert_eq!(command.torque, V6::zeros());
        assert_eq!(c.time(), time, "a faulted step must not move the clock");
    }
    // On the very first step too (where the period is not yet used for the clock).
    let mut c = controller(limited(FaultTorque::HoldLast));
    let command = c.step(0.0, &V6::zeros(), &V6::zeros());
    assert_eq!(command.status.fault, Some(Fault::NonPositivePeriod));
    assert_eq!(command.torque, V6::zeros(), "nothing to hold yet: zero");
}

#[test]
fn faults_latch_until_reset_and_keep_the_root_cause() {
    let (mut c, last) = warmed_up(limited(FaultTorque::HoldLast));
    let mut q = V6::zeros();
    q[2] = f64::NAN;
    assert_eq!(
        c.step(1e-3, &q, &V6::zeros()).status.fault,
        Some(Fault::NonFinitePosition { joint: 2 })
    );
    // Healthy inputs do not clear it, a second fault does not overwrite it.
    for period in [1e-3, -1.0, 1e-3] {
        let command = c.step(period, &V6::zeros(), &V6::zeros());
        assert_eq!(
            command.status.fault,
            Some(Fault::NonFinitePosition { joint: 2 })
        );
        assert_eq!(command.torque, last);
    }
    assert_eq!(c.fault(), Some(Fault::NonFinitePosition { joint: 2 }));
    c.reset();
    assert_eq!(c.fault(), None);
    let command = c.step(1e-3, &V6::zeros(), &V6::zeros());
    assert_eq!(command.status.fault, None);
    assert!(command.torque.iter().all(|x| x.is_finite()));
}

#[test]
fn an_overflowing_torque_faults_instead_of_going_out() {
    let mut c = controller(limited(FaultTorque::Zero));
    let mut q = V6::zeros();
    q[1] = -1e305; // finite, but K_P e overflows to ∞
    let command = c.step(1e-3, &q, &V6::zeros());
    assert_eq!(
        command.status.fault,
        Some(Fault::NonFiniteTorque { joint: 1 })
    );
    assert_eq!(command.torque, V6::zeros());
}

#[test]
fn saturation_clips_and_reports_each_joint() {
    let limit = V6::from([100.0, 100.0, 100.0, 1e9, 1e9, 1e9]);
    let mut c = controller(SafetyConfig::with_torque_limit(limit));
    let mut q = V6::zeros();
    q[0] = 0.1; // K_P e = −1.9e5 on joint 1
    let command = c.step(1e-3, &q, &V6::zeros());
    // Joint 1 by the error, joints 2 and 3 by gravity (−4.8 and −4.6 kN m at q = 0).
    assert_eq!(command.status.saturated, JointMask(0b000111));
    assert_eq!(command.torque[0], -100.0);
    assert_eq!(command.torque[1], -100.0);
    assert_eq!(command.torque[2], -100.0);
    assert!(command.torque[3].abs() < 1e9);
    assert_eq!(command.status.fault, None, "saturation is not a fault");
}

#[test]
fn the_rate_limit_ramps_and_reports_and_spares_the_first_step() {
    let rate = 1e5; // N m/s: 100 N m per 1 ms step
    let config = SafetyConfig {
        torque_rate_limit: Some(V6::repeat(rate)),
        ..SafetyConfig::with_torque_limit(V6::from(LIMIT))
    };
    let mut c = controller(config);
    // The first command (the gravity hold, kN m) goes out unramped.
    let first = c.step(1e-3, &V6::zeros(), &V6::zeros());
    assert!(first.status.rate_limited.is_empty());
    assert!(first.torque[1].abs() > 4e3);
    // A 0.05 rad error on joint 2 asks for a 1.4e5 N m jump: ramped by 100 N m per step.
    let mut q = V6::zeros();
    q[1] = 0.05;
    let mut previous = first.torque;
    for _ in 0..5 {
        let command = c.step(1e-3, &q, &V6::zeros());
        assert!(command.status.rate_limited.contains(1));
        let change = (command.torque - previous).abs();
        assert!(change[1] <= rate * 1e-3 * (1.0 + 1e-12), "{change}");
        assert!(change[1] >= rate * 1e-3 * (1.0 - 1e-12));
        previous = command.torque;
    }
    // After reset the rate limiter has no memory: the next command is not ramped.
    c.reset();
    let command = c.step(1e-3, &q, &V6::zeros());
    assert!(command.status.rate_limited.is_empty());
}

#[test]
fn constructors_refuse_bad_numbers() {
    let model = Model::<f64, 6>::default_robot();
    let hold = Hold::new(V6::zeros()).unwrap();
    let law = PdPlusLaw::new(gains()).unwrap();
    let build = |config: &SafetyConfig<f64, 6>| {
        Controller::new(&model, GravityMode::Ground, hold, law, config).map(|_| ())
    };
    let mut limit = V6::from(LIMIT);
    limit[3] = 0.0;
    assert_eq!(
        build(&SafetyConfig::with_torque_limit(limit)),
        Err(ConfigError::NotPositive {
            what: "torque limit",
            joint: Some(3)
        })
    );
    limit[3] = f64::NAN;
    assert!(build(&SafetyConfig::with_torque_limit(limit)).is_err());
    limit[3] = f64::INFINITY; // saturation off on that joint: allowed
    assert_eq!(build(&SafetyConfig::with_torque_limit(limit)), Ok(()));
    let mut rate = V6::repeat(1e5);
    rate[5] = -1.0;
    let config = SafetyConfig {
        torque_rate_limit: Some(rate),
        ..SafetyConfig::with_torque_limit(V6::from(LIMIT))
    };
    assert_eq!(
        build(&config),
        Err(ConfigError::NotPositive {
            what: "torque rate limit",
            joint: Some(5)
        })
    );

    let mut g = gains();
    g.kd[4] = -1.0;
    assert_eq!(
        PdPlusLaw::new(g).map(|_| ()),
        Err(ConfigError::Negative {
            what: "K_D",
            joint: Some(4)
        })
    );
    g.kd[4] = f64::NAN;
    assert_eq!(
        PdPlusLaw::new(g).map(|_| ()),
        Err(ConfigError::NotFinite {
            what: "K_D",
            joint: Some(4)
        })
    );
    let switching = SwitchingGains {
        upsilon: V6::repeat(f64::INFINITY),
        boundary_layer: V6::zeros(),
    };
    assert!(VariableStructureLaw::new(gains(), switching).is_err());
    let mut cascade = CascadeGains::for_bandwidth(&V6::repeat(1.0), 30.0, 1.0, 0.1, 2e-3).unwrap();
    cascade.derivative_filter_time = -1e-3;
    assert!(CascadeLaw::new(&cascade).is_err());
    cascade.derivative_filter_time = 2e-3;
    cascade.position_kp[0] = f64::NAN;
    assert!(CascadeLaw::new(&cascade).is_err());
    let mut ct = ComputedTorqueGains::<f64, 6>::for_bandwidth(30.0, 1.0).unwrap();
    ct.kp[2] = -900.0;
    assert!(ComputedTorqueLaw::new(ct).is_err());
    assert!(PdGains::for_bandwidth(&V6::repeat(-1.0), 30.0, 1.0).is_err());
    assert!(PdGains::for_bandwidth(&V6::repeat(1.0), 0.0, 1.0).is_err());
    assert!(QuinticMove::new(V6::zeros(), V6::zeros(), 0.0, 0.0).is_err());
    assert!(Hold::new(V6::repeat(f64::NAN)).is_err());
    let fourier =
        FourierTrajectory::<f64, 6, 5>::new(-0.5, V6::zeros(), [[0.0; 5]; 6], [[0.0; 5]; 6]);
    assert!(fourier.is_err());
    let mut a = [[0.0; 5]; 6];
    a[4][2] = f64::INFINITY;
    assert_eq!(
        FourierTrajectory::<f64, 6, 5>::new(0.5, V6::zeros(), a, [[0.0; 5]; 6]).map(|_| ()),
        Err(ConfigError::NotFinite {
            what: "Fourier coefficient a",
            joint: Some(4)
        })
    );
    let mut c = controller(limited(FaultTorque::Zero));
    assert!(c.set_time(f64::NAN).is_err());
    // Messages name the thing and what was expected.
    let message = ConfigError::Negative {
        what: "K_D",
        joint: Some(4),
    }
    .to_string();
    assert_eq!(message, "K_D of joint 4 must be >= 0");
}

/// A step the controller refuses (it faults on a non-finite measurement or a bad period) does
/// not move the clock or the reference sample: after `reset`, the controller steps exactly as
/// one that never saw the refused step (the Python binding's refusals, which raise before the
/// step, rely on the same: nothing is changed before the inputs are judged).
#[test]
fn a_refused_step_leaves_the_clock_and_the_reference_sample_as_they_were() {
    let bad_steps: [(f64, V6, V6); 5] = [
        (1e-3, V6::repeat(f64::NAN), V6::zeros()),
        (1e-3, V6::zeros(), V6::repeat(f64::INFINITY)),
        (f64::NAN, V6::zeros(), V6::zeros()),
        (-1e-3, V6::zeros(), V6::zeros()),
        (0.0, V6::zeros(), V6::zeros()),
    ];
    for (period, q, qd) in bad_steps {
        let (mut refused, _) = warmed_up(limited(FaultTorque::HoldLast));
        let mut clean = refused.clone();
        let command = refused.step(period, &q, &qd);
        assert!(command.status.is_faulted(), "period {period}, q {q:?}");
        assert_eq!(refused.time().to_bits(), clean.time().to_bits());
        assert_eq!(refused.desired(), clean.desired());
        refused.reset();
        clean.reset();
        for k in 0..20 {
            let t = 0.02 + k as f64 * 1e-3;
            let q = clean.reference().sample(t).q * 0.99;
            let qd = V6::repeat(0.01);
            let a = refused.step(1e-3, &q, &qd);
            let b = clean.step(1e-3, &q, &qd);
            assert_eq!(a.status, b.status);
            for j in 0..6 {
                assert_eq!(a.torque[j].to_bits(), b.torque[j].to_bits(), "step {k}");
            }
            assert_eq!(refused.time().to_bits(), clean.time().to_bits());
        }
    }
}
