//! No step allocates: a counting global allocator around every controller's step (healthy,
//! saturated, rate-limited, faulted, after reset), its `last_parts`, `step_with_parts` and the
//! reference samplers, with a positive control that the counter sees an allocation. Counting is per thread, so the test harness's
//! own threads cannot disturb it.

use zerog_controllers::*;
use zerog_dynamics::Model;
use zerog_dynamics::nalgebra::SVector;

type V6 = SVector<f64, 6>;

#[path = "../../../tests/support/counting_allocator.rs"]
mod counting_allocator;

use counting_allocator::allocations_during;

fn exercise<R: Reference<f64, 6>, L: ControlLaw<f64, 6>>(mut c: Controller<f64, 6, R, L>) -> usize {
    allocations_during(|| {
        for k in 0..200 {
            let x = k as f64 * 1e-3;
            let q = V6::repeat(0.1 * x.sin());
            let qd = V6::repeat(0.2 * x.cos());
            std::hint::black_box(c.step(1e-3, &q, &qd));
            std::hint::black_box(c.last_parts());
            std::hint::black_box(c.step_with_parts(1e-3, &q, &qd));
        }
        let mut q = V6::zeros();
        q[3] = f64::NAN;
        std::hint::black_box(c.step(1e-3, &q, &V6::zeros()));
        std::hint::black_box(c.step(-1.0, &V6::zeros(), &V6::zeros()));
        c.reset();
        std::hint::black_box(c.step(1e-3, &V6::repeat(3.0), &V6::zeros()));
    })
}

#[test]
fn no_step_allocates() {
    // Positive control: the counter works.
    assert!(allocations_during(|| drop(std::hint::black_box(vec![1u8; 16]))) >= 1);

    let model = Model::<f64, 6>::default_robot();
    let inertia = V6::from([2e3, 3e3, 650.0, 15.0, 13.0, 3.0]);
    let pd = PdGains::for_bandwidth(&inertia, 30.0, 1.0).unwrap();
    let cascade = CascadeGains::for_bandwidth(&inertia, 30.0, 1.0, 0.1, 2e-3).unwrap();
    let ct = ComputedTorqueGains::for_bandwidth(30.0, 1.0).unwrap();
    let switching =
        SwitchingGains::for_bound(&V6::repeat(100.0), 1.2, &inertia, 1e-3, 0.0).unwrap();
    // Tight limits so saturation and the rate limit act too.
    let safety = SafetyConfig {
        torque_limit: V6::repeat(3e3),
        torque_rate_limit: Some(V6::repeat(1e5)),
        fault_torque: FaultTorque::HoldLast,
    };
    let fourier = FourierTrajectory::<f64, 6, 5>::new(
        0.5,
        V6::zeros(),
        [[0.1, -0.1, 0.05, 0.0, -0.05]; 6],
        [[0.0, 0.1, -0.05, 0.0, 0.0]; 6],
    )
    .unwrap();
    let g = GravityMode::Ground;
    let counts = [
        exercise(
            Controller::new(&model, g, fourier, PdPlusLaw::new(pd).unwrap(), &safety).unwrap(),
        ),
        exercise(
            Controller::new(
                &model,
                GravityMode::Space,
                fourier,
                VariableStructureLaw::new(pd, switching).unwrap(),
                &safety,
            )
            .unwrap(),
        ),
        exercise(
            Controller::new(
                &model,
                g,
                fourier,
                CascadeLaw::new(&cascade).unwrap(),
                &safety,
            )
            .unwrap(),
        ),
        exercise(
            Controller::new(
                &model,
                g,
                fourier,
                ComputedTorqueLaw::new(ct).unwrap(),
                &safety,
            )
            .unwrap(),
        ),
    ];
    assert_eq!(
        counts, [0; 4],
        "allocations in PD+, VS, cascade, computed torque"
    );

    let quintic = QuinticMove::new(V6::zeros(), V6::repeat(1.0), 0.0, 2.0).unwrap();
    let samples = allocations_during(|| {
        for k in 0..100 {
            std::hint::black_box(fourier.sample(k as f64 * 0.1));
            std::hint::black_box(quintic.sample(k as f64 * 0.1));
        }
    });
    assert_eq!(samples, 0, "allocations in the references");
}
