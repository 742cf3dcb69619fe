//! No algorithm allocates: a counting global allocator around every call, with a positive
//! control that proves the counter sees allocations.

mod common;

use common::Rng;
use zerog_dynamics::simulate::{Integrator, State, step};
use zerog_dynamics::{
    Model, Regressor, Workspace, coriolis_matrix, forward_dynamics, friction_torque,
    gravity_torque, inverse_dynamics, kinetic_energy, mass_matrix, potential_energy, regressor,
    rnea,
};

#[path = "../../../tests/support/counting_allocator.rs"]
mod counting_allocator;

use counting_allocator::allocations_during;

#[test]
fn no_algorithm_allocates() {
    // Everything that may allocate happens here, before the measured calls.
    let model = Model::<f64, 6>::default_robot();
    let model32: Model<f32, 6> = model.cast();
    let mut ws = Workspace::new();
    let mut ws32 = Workspace::new();
    let mut y = Regressor::default();
    let mut y32 = Regressor::default();
    let mut rng = Rng::new(9);
    let (q, qd, qdd) = (
        rng.vector::<6>(-2.0, 2.0),
        rng.vector::<6>(-2.0, 2.0),
        rng.vector::<6>(-2.0, 2.0),
    );
    let tau = rng.vector::<6>(-100.0, 100.0);
    let mut state = State { q, qd };
    let (q3, qd3, qdd3) = (q.cast::<f32>(), qd.cast::<f32>(), qdd.cast::<f32>());

    // Positive control: the counter must see a heap allocation.
    let control = allocations_during(|| {
        let v: Vec<f64> = Vec::with_capacity(std::hint::black_box(16));
        std::hint::black_box(v);
    });
    assert_eq!(
        control, 1,
        "the counting allocator must see a Vec allocation"
    );

    let count = allocations_during(|| {
        std::hint::black_box(rnea(&model, &mut ws, &q, &qd, &qdd));
        std::hint::black_box(inverse_dynamics(&model, &mut ws, &q, &qd, &qdd));
        std::hint::black_box(friction_torque(&model, &qd));
        std::hint::black_box(gravity_torque(&model, &mut ws, &q));
        std::hint::black_box(mass_matrix(&model, &q));
        std::hint::black_box(coriolis_matrix(&model, &mut ws, &q, &qd));
        std::hint::black_box(forward_dynamics(&model, &mut ws, &q, &qd, &tau).unwrap());
        regressor(&model, &mut ws, &q, &qd, &qdd, &mut y);
        std::hint::black_box(y.apply(&model.parameters()));
        std::hint::black_box(kinetic_energy(&model, &q, &qd));
        std::hint::black_box(potential_energy(&model, &mut ws, &q));
        step(
            &model,
            &mut ws,
            &mut state,
            &tau,
            1e-3,
            Integrator::RungeKutta4,
        )
        .unwrap();
        step(
            &model,
            &mut ws,
            &mut state,
            &tau,
            1e-3,
            Integrator::SemiImplicitEuler,
        )
        .unwrap();
        std::hint::black_box(rnea(&model32, &mut ws32, &q3, &qd3, &qdd3));
        std::hint::black_box(mass_matrix(&model32, &q3));
        std::hint::black_box(coriolis_matrix(&model32, &mut ws32, &q3, &qd3));
        regressor(&model32, &mut ws32, &q3, &qd3, &qdd3, &mut y32);
        std::hint::black_box(model.without_gravity());
        std::hint::black_box(model.cast::<f32>());
    });
    assert_eq!(count, 0, "dynamics algorithms allocated {count} times");
}
