//! Every servo-path entry point, called from a `no_std` staticlib with no global allocator: if
//! any of them (or anything they pull in) needed `std` or `alloc`, this would not build.
#![no_std]

#[cfg(feature = "positive-control")]
extern crate alloc;

use core::hint::black_box;

use zerog_dynamics::nalgebra::{Matrix3, SVector, Vector3};
use zerog_dynamics::simulate::{Integrator, State, step};
use zerog_dynamics::{
    BodyInertia, Drive, Joint, JointKind, JointLimits, Model, Regressor, Workspace,
    coriolis_matrix, forward_dynamics, gravity_torque, inverse_dynamics, mass_matrix, regressor,
    rnea,
};

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {}
}

fn model() -> Option<Model<f32, 6>> {
    let joint = |axis: Vector3<f32>| Joint {
        kind: JointKind::Revolute,
        continuous: false,
        axis,
        rotation: Matrix3::identity(),
        translation: Vector3::new(0.1, 0.0, 0.3),
        limits: JointLimits::default(),
        drive: Drive { armature: 0.1, coulomb: 0.5, viscous: 0.2 },
        body: BodyInertia::from_com(2.0, Vector3::new(0.05, 0.0, 0.1), Matrix3::identity() * 0.02),
    };
    let joints = core::array::from_fn(|i| joint(if i % 2 == 0 { Vector3::z() } else { Vector3::y() }));
    Model::new(joints, Vector3::new(0.0, 0.0, -9.81)).ok()
}

/// Runs every dynamics algorithm once on `q`; returns a checksum.
#[unsafe(no_mangle)]
pub extern "C" fn zerog_no_std_check(q: f32) -> f32 {
    #[cfg(feature = "positive-control")]
    black_box(alloc::vec![1u8; 4]);
    let Some(model) = model() else { return f32::NAN };
    let mut ws = Workspace::new();
    let q = SVector::<f32, 6>::from_element(black_box(q));
    let mut sum = rnea(&model, &mut ws, &q, &q, &q).sum();
    sum += inverse_dynamics(&model, &mut ws, &q, &q, &q).sum();
    sum += gravity_torque(&model, &mut ws, &q).sum();
    sum += mass_matrix(&model, &mut ws, &q).sum();
    sum += coriolis_matrix(&model, &mut ws, &q, &q).sum();
    sum += forward_dynamics(&model, &mut ws, &q, &q, &q).map(|a| a.sum()).unwrap_or(0.0);
    let mut y = Regressor::default();
    regressor(&model, &mut ws, &q, &q, &q, &mut y);
    sum += y.as_row_major().iter().sum::<f32>();
    let mut state = State { q, qd: q };
    let _ = step(&model, &mut ws, &mut state, &q, 1e-3, Integrator::RungeKutta4);
    sum + state.q.sum() + black_box(zerog_controllers_check(&model))
}

/// The controllers crate's servo path (it grows with that crate).
fn zerog_controllers_check(_model: &Model<f32, 6>) -> f32 {
    0.0
}
