//! Closed loop at 1 kHz for 30 s (see `common` for the plant, the wrong model, the trajectory
//! and the gains): every controller stays stable, and its maximum tracking error per joint is
//! asserted against a bound derived from the design, not against its own measured value.
//!
//! The bound for the PD-type controllers is quasi-static: with stiffness `K_P` a model error
//! `σ̄` (eq. 24) holds the arm off by `e ≈ σ̄ / K_P`, so `max|e_i| ≲ max|σ̄_i| / K_P,i`,
//! evaluated on the desired motion by `switching_gain_bound`. The +10 % covers the dynamic
//! part of the response (the disturbance moves at up to 2.5 rad/s against a 30 rad/s loop,
//! ≈ 8 % amplitude change) and σ̄'s change from `q_d` to the measured `q`.

mod common;

use common::*;
use zerog_controllers::*;
use zerog_dynamics::Model;
use zerog_dynamics::nalgebra::SVector;

struct Bench {
    truth: Model<f64, 6>,
    estimated: Model<f64, 6>,
    trajectory: Trajectory,
    inertia: V6,
    designs: Designs,
    /// `max|σ̄_i|` on the desired motion.
    sigma: V6,
}

fn bench() -> Bench {
    let truth = true_plant();
    let estimated = estimated_model(0.2);
    let trajectory = test_trajectory();
    let inertia = design_inertia(&estimated, &trajectory);
    let sigma = switching_gain_bound(
        &estimated,
        GravityMode::Ground,
        &truth,
        &trajectory,
        0.0,
        DURATION,
        3001,
    )
    .unwrap()
    .per_joint;
    Bench {
        designs: designs(&inertia),
        truth,
        estimated,
        trajectory,
        inertia,
        sigma,
    }
}

impl Bench {
    fn run<L: ControlLaw<f64, 6>>(&self, law: L) -> Run {
        let controller = Controller::new(
            &self.estimated,
            GravityMode::Ground,
            self.trajectory,
            law,
            &safety(),
        )
        .unwrap();
        run(controller, &self.truth, 1)
    }
}

fn assert_each(name: &str, what: &str, ok: impl Fn(usize) -> bool) {
    for i in 0..6 {
        assert!(ok(i), "{name}: joint {}: {what}", i + 1);
    }
}

#[test]
fn every_controller_is_stable_and_within_its_bound() {
    let b = bench();
    let d = &b.designs;
    let quasi_static = b.sigma.component_div(&d.pd.kp) * 1.1;

    let pd_plus = b.run(PdPlusLaw::new(d.pd).unwrap());
    let vs_gains = switching(
        &b.estimated,
        GravityMode::Ground,
        &b.truth,
        &b.trajectory,
        &b.inertia,
        0.0,
    );
    let vs = b.run(VariableStructureLaw::new(d.pd, vs_gains).unwrap());
    let layer_gains = switching(
        &b.estimated,
        GravityMode::Ground,
        &b.truth,
        &b.trajectory,
        &b.inertia,
        3.0,
    );
    let vs_layer = b.run(VariableStructureLaw::new(d.pd, layer_gains).unwrap());
    let cascade = b.run(CascadeLaw::new(&d.cascade).unwrap());
    let printed = CascadeGains {
        velocity_feedforward: VelocityFeedforward::Off,
        ..d.cascade
    };
    let cascade_printed = b.run(CascadeLaw::new(&printed).unwrap());
    let computed_torque = b.run(ComputedTorqueLaw::new(d.computed_torque).unwrap());

    println!("quasi-static bound 1.1 max|σ̄|/K_P: {}", fmt(&quasi_static));
    for (name, r) in [
        ("PD+", &pd_plus),
        ("VS (sign)", &vs),
        ("VS (layer 3)", &vs_layer),
        ("cascade", &cascade),
        ("cascade, eq. 36", &cascade_printed),
        ("computed torque", &computed_torque),
    ] {
        println!(
            "{name:16} max|e| {}   max|τ| {}",
            fmt(&r.max_error),
            fmt(&r.max_torque)
        );
        assert_eq!(
            r.abnormal_steps, 0,
            "{name}: saturated, rate-limited or faulted"
        );
        assert!(
            r.max_error.iter().all(|e| e.is_finite()),
            "{name}: diverged"
        );
    }

    assert_each("PD+", "above the quasi-static bound", |i| {
        pd_plus.max_error[i] <= quasi_static[i]
    });
    // With q̇_d fed forward and K_d = 0 the cascade is PD+ with K_P = K_P* K_p, K_D = K_P*,
    // plus an acceleration feedback that only adds virtual inertia: same quasi-static error.
    assert_each("cascade", "differs from PD+ by more than 2 %", |i| {
        (cascade.max_error[i] - pd_plus.max_error[i]).abs() <= 0.02 * pd_plus.max_error[i]
    });
    // The switching term can only help where Υ > |σ̄|: never worse than PD+, and on joint 3
    // (the paper's Figure 6) clearly better.
    assert_each("VS", "worse than PD+", |i| {
        vs.max_error[i] <= pd_plus.max_error[i]
    });
    assert_each("VS with boundary layer", "worse than PD+", |i| {
        vs_layer.max_error[i] <= pd_plus.max_error[i]
    });
    assert!(
        vs.max_error[2] <= 0.9 * pd_plus.max_error[2],
        "VS not better on joint 3"
    );

    // Eq. (36) as printed: the inner loop brakes the motion until K_p e = q̇_d, a lag of
    // max|q̇_d| / K_p (plus the same model error, which is two orders smaller).
    let mut max_speed = V6::zeros();
    for k in 0..=30_000 {
        max_speed = max_speed.sup(&b.trajectory.sample(k as f64 * PERIOD).qd.abs());
    }
    let lag = max_speed.component_div(&d.cascade.position_kp);
    println!("velocity lag max|q̇_d|/K_p:   {}", fmt(&lag));
    assert_each("cascade, eq. 36", "not the predicted velocity lag", |i| {
        cascade_printed.max_error[i] >= 0.8 * lag[i] && cascade_printed.max_error[i] <= 1.2 * lag[i]
    });

    // Computed torque scales its gains by M̂(q), which lacks the armature: on the wrist, where
    // the armature is ~100× the link inertia, its stiffness is ~100× lower than PD+'s. It
    // stays stable (bounded, no saturation) but is the least accurate there.
    assert!(
        computed_torque.max_error.iter().all(|e| *e < 1.0),
        "computed torque: > 1 rad"
    );
    assert!(computed_torque.max_error[5] > 10.0 * pd_plus.max_error[5]);
}

/// The paper's ranking (cascade best) needs a cascade that is stiffer, not a cascade: with the
/// outer loop four times faster (K_p = 2ω, static stiffness 4Jω², the inner loop unchanged)
/// the cascade beats PD+ and VS, and a PD+ given the same stiffness and damping matches it.
#[test]
fn a_stiffer_cascade_wins_and_equals_an_equally_stiff_pd_plus() {
    let b = bench();
    let d = &b.designs;
    let stiff = CascadeGains {
        position_kp: d.cascade.position_kp * 4.0,
        ..d.cascade
    };
    let stiff_pd = PdGains {
        kp: d.pd.kp * 4.0,
        kd: d.pd.kd,
    };
    let base = b.run(PdPlusLaw::new(d.pd).unwrap());
    let cascade = b.run(CascadeLaw::new(&stiff).unwrap());
    let pd_plus = b.run(PdPlusLaw::new(stiff_pd).unwrap());
    let vs_gains = switching(
        &b.estimated,
        GravityMode::Ground,
        &b.truth,
        &b.trajectory,
        &b.inertia,
        0.0,
    );
    let vs = b.run(VariableStructureLaw::new(d.pd, vs_gains).unwrap());
    println!("PD+ (design)       {}", fmt(&base.max_error));
    println!("VS (design)        {}", fmt(&vs.max_error));
    println!("stiff cascade      {}", fmt(&cascade.max_error));
    println!("equally stiff PD+  {}", fmt(&pd_plus.max_error));
    assert_each("stiff cascade", "not better than VS", |i| {
        cascade.max_error[i] < vs.max_error[i]
    });
    assert_each("stiff cascade", "not ~4x better than PD+", |i| {
        cascade.max_error[i] < 0.3 * base.max_error[i]
    });
    assert_each(
        "stiff cascade",
        "differs from the equally stiff PD+ by > 3 %",
        |i| (cascade.max_error[i] - pd_plus.max_error[i]).abs() <= 0.03 * pd_plus.max_error[i],
    );
}

/// One RK4 step per 1 ms period against four: the tracking errors agree to 0.1 %, so the
/// integration error is far below what the tests measure.
#[test]
fn one_rk4_step_per_period_is_converged() {
    let b = bench();
    let make = || {
        Controller::new(
            &b.estimated,
            GravityMode::Ground,
            b.trajectory,
            CascadeLaw::new(&b.designs.cascade).unwrap(),
            &safety(),
        )
        .unwrap()
    };
    let one = run(make(), &b.truth, 1);
    let four = run(make(), &b.truth, 4);
    println!(
        "1 sub-step  {}\n4 sub-steps {}",
        fmt(&one.max_error),
        fmt(&four.max_error)
    );
    assert_each("sub-steps", "changed the error by > 0.1 %", |i| {
        (one.max_error[i] - four.max_error[i]).abs() <= 1e-3 * four.max_error[i]
    });
}

/// The f32 controller (a Cortex-M4F's) against the same f64 plant tracks like the f64 one:
/// its round-off (~1e-7 rad on q, 1e-7 relative on the torque) is far below the errors.
#[test]
fn f32_controller_tracks_like_f64() {
    let b = bench();
    let d = &b.designs;
    let f64_run = b.run(PdPlusLaw::new(d.pd).unwrap());
    let cast = |v: &V6| -> SVector<f32, 6> { v.map(|x| x as f32) };
    let trajectory32 = b.trajectory.cast::<f32>();
    let law = PdPlusLaw::new(PdGains {
        kp: cast(&d.pd.kp),
        kd: cast(&d.pd.kd),
    })
    .unwrap();
    let safety32 = SafetyConfig::with_torque_limit(cast(&V6::from(TORQUE_LIMIT)));
    let mut controller = Controller::new(
        &b.estimated.cast::<f32>(),
        GravityMode::Ground,
        trajectory32,
        law,
        &safety32,
    )
    .unwrap();
    let mut state = zerog_dynamics::simulate::State {
        q: V6::zeros(),
        qd: V6::zeros(),
    };
    let mut workspace = zerog_dynamics::Workspace::new();
    let mut max_error = V6::zeros();
    for _ in 0..30_000 {
        let command = controller.step(PERIOD as f32, &cast(&state.q), &cast(&state.qd));
        let desired = controller.desired().q.map(|x| x as f64);
        max_error = max_error.sup(&(desired - state.q).abs());
        let torque = command.torque.map(|x| x as f64);
        zerog_dynamics::simulate::step(
            &b.truth,
            &mut workspace,
            &mut state,
            &torque,
            PERIOD,
            zerog_dynamics::simulate::Integrator::RungeKutta4,
        )
        .unwrap();
    }
    println!("f64 {}\nf32 {}", fmt(&f64_run.max_error), fmt(&max_error));
    assert_each("f32", "differs from f64 by > 2 % + 1e-6 rad", |i| {
        (max_error[i] - f64_run.max_error[i]).abs() <= 0.02 * f64_run.max_error[i] + 1e-6
    });
}

/// The test trajectory starts at rest at q = 0 and stays inside the paper's limits
/// (eq. 12–14) and the KR210's own, sampled at the servo rate.
#[test]
fn the_test_trajectory_is_inside_the_paper_limits() {
    let trajectory = test_trajectory();
    let (q_max, v_max, a_max) = paper_limits();
    let robot = Model::<f64, 6>::default_robot();
    let start = trajectory.sample(0.0);
    assert!(start.q.amax() < 1e-12 && start.qd.amax() < 1e-12 && start.qdd.amax() < 1e-12);
    let (mut q, mut v, mut a) = (V6::zeros(), V6::zeros(), V6::zeros());
    for k in 0..=30_000 {
        let s = trajectory.sample(k as f64 * PERIOD);
        for i in 0..6 {
            let limits = robot.joint(i).limits;
            assert!(s.q[i] >= limits.lower && s.q[i] <= limits.upper);
            assert!(s.qd[i].abs() <= limits.velocity.unwrap());
        }
        q = q.sup(&s.q.abs());
        v = v.sup(&s.qd.abs());
        a = a.sup(&s.qdd.abs());
    }
    println!("max|q|/q_max  {}", fmt(&q.component_div(&q_max)));
    println!("max|q̇|/v_max  {}", fmt(&v.component_div(&v_max)));
    println!("max|q̈|/a_max  {}", fmt(&a.component_div(&a_max)));
    assert_each("trajectory", "outside q_max", |i| q[i] <= q_max[i]);
    assert_each("trajectory", "outside v_max", |i| v[i] <= v_max[i]);
    assert_each("trajectory", "outside a_max", |i| a[i] <= a_max[i]);
}
