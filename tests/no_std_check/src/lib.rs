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
        drive: Drive {
            armature: 0.1,
            coulomb: 0.5,
            viscous: 0.2,
        },
        body: BodyInertia::from_com(
            2.0,
            Vector3::new(0.05, 0.0, 0.1),
            Matrix3::identity() * 0.02,
        ),
    };
    let joints = core::array::from_fn(|i| {
        joint(if i % 2 == 0 {
            Vector3::z()
        } else {
            Vector3::y()
        })
    });
    Model::new(joints, Vector3::new(0.0, 0.0, -9.81)).ok()
}

/// Runs every dynamics algorithm once on `q`; returns a checksum.
#[unsafe(no_mangle)]
pub extern "C" fn zerog_no_std_check(q: f32) -> f32 {
    #[cfg(feature = "positive-control")]
    black_box(alloc::vec![1u8; 4]);
    let Some(model) = model() else {
        return f32::NAN;
    };
    let mut ws = Workspace::new();
    let q = SVector::<f32, 6>::from_element(black_box(q));
    let mut sum = rnea(&model, &mut ws, &q, &q, &q).sum();
    sum += inverse_dynamics(&model, &mut ws, &q, &q, &q).sum();
    sum += gravity_torque(&model, &mut ws, &q).sum();
    sum += mass_matrix(&model, &q).sum();
    sum += coriolis_matrix(&model, &mut ws, &q, &q).sum();
    sum += forward_dynamics(&model, &mut ws, &q, &q, &q)
        .map(|a| a.sum())
        .unwrap_or(0.0);
    let mut y = Regressor::default();
    regressor(&model, &mut ws, &q, &q, &q, &mut y);
    sum += y.as_row_major().iter().sum::<f32>();
    let mut state = State { q, qd: q };
    let _ = step(
        &model,
        &mut ws,
        &mut state,
        &q,
        1e-3,
        Integrator::RungeKutta4,
    );
    sum + state.q.sum() + black_box(zerog_controllers_check(&model))
}

/// The controllers crate's servo path: every controller's constructor and step.
fn zerog_controllers_check(model: &Model<f32, 6>) -> f32 {
    use zerog_controllers::{
        CascadeGains, CascadeLaw, ComputedTorqueGains, ComputedTorqueLaw, Controller, GravityMode,
        Hold, PdGains, PdPlusLaw, SafetyConfig, SwitchingGains, VariableStructureLaw,
        VelocityFeedforward,
    };
    let v = |x: f32| SVector::<f32, 6>::from_element(black_box(x));
    let pd = PdGains {
        kp: v(100.0),
        kd: v(10.0),
    };
    let safety = SafetyConfig::with_torque_limit(v(50.0));
    let Ok(hold) = Hold::new(v(0.1)) else {
        return f32::NAN;
    };
    let q = v(0.05);
    let mut sum = 0.0;
    fn run<L: zerog_controllers::ControlLaw<f32, 6>>(
        c: Result<Controller<f32, 6, Hold<f32, 6>, L>, zerog_controllers::ConfigError>,
        q: &SVector<f32, 6>,
    ) -> f32 {
        match c {
            Ok(mut c) => c.step(1e-3, q, q).torque.sum(),
            Err(_) => f32::NAN,
        }
    }
    sum += run(
        PdPlusLaw::new(pd)
            .and_then(|l| Controller::new(model, GravityMode::Ground, hold, l, &safety)),
        &q,
    );
    let switching = SwitchingGains {
        upsilon: v(5.0),
        boundary_layer: v(0.0),
    };
    sum += run(
        VariableStructureLaw::new(pd, switching)
            .and_then(|l| Controller::new(model, GravityMode::Space, hold, l, &safety)),
        &q,
    );
    let cascade = CascadeGains {
        position_kp: v(15.0),
        position_kd: v(0.0),
        velocity_kp: v(10.0),
        velocity_kd: v(0.1),
        derivative_filter_time: 2e-3,
        velocity_feedforward: VelocityFeedforward::Desired,
    };
    sum += run(
        CascadeLaw::new(&cascade)
            .and_then(|l| Controller::new(model, GravityMode::Ground, hold, l, &safety)),
        &q,
    );
    let ct = ComputedTorqueGains {
        kp: v(900.0),
        kd: v(60.0),
    };
    sum += run(
        ComputedTorqueLaw::new(ct)
            .and_then(|l| Controller::new(model, GravityMode::Ground, hold, l, &safety)),
        &q,
    );
    sum
}
