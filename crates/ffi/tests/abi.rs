//! The C ABI called from Rust, so `cargo test` covers the boundary too (the host C test in
//! tests/ffi covers it from C, bit for bit, on the stored sequence): refusals, and a step
//! through the ABI equal to the same controller called directly.

use core::mem::MaybeUninit;
use core::ptr::{null, null_mut};

use zerog_controllers::{
    Controller, FaultTorque, GravityMode, Hold, PdGains, SafetyConfig, SwitchingGains,
    VariableStructureLaw,
};
use zerog_dynamics::nalgebra::SVector;
use zerog_ffi::*;

fn boxed<T>() -> Box<MaybeUninit<T>> {
    // Zeroed, as a C `static` is: the tag check must refuse it until init.
    Box::new(MaybeUninit::zeroed())
}

fn gains() -> ZerogVsGains<f64> {
    ZerogVsGains {
        kp: [1.8e6, 2.8e6, 5.8e5, 1.3e4, 1.2e4, 2.7e3],
        kd: [1.2e5, 1.8e5, 3.9e4, 880.0, 780.0, 180.0],
        upsilon: [900.0, 470.0, 330.0, 80.0, 66.0, 43.0],
        boundary_layer: [1.3e-3, 4.5e-4, 1.5e-3, 1.6e-2, 1.5e-2, 4.3e-2],
    }
}

fn safety() -> ZerogSafety<f64> {
    ZerogSafety {
        torque_limit: [2e4; ZEROG_DOF],
        torque_rate_limit: [f64::INFINITY; ZEROG_DOF],
        fault_torque: ZerogFaultTorque::HoldLast as u32,
    }
}

fn hold(position: [f64; ZEROG_DOF]) -> ZerogReference<f64> {
    ZerogReference {
        kind: ZerogReferenceKind::Hold as u32,
        position,
        goal: [0.0; ZEROG_DOF],
        start_time: 0.0,
        duration: 0.0,
        fundamental: 0.0,
        a: [[0.0; ZEROG_FOURIER_HARMONICS]; ZEROG_DOF],
        b: [[0.0; ZEROG_FOURIER_HARMONICS]; ZEROG_DOF],
    }
}

#[test]
fn a_step_through_the_abi_is_the_direct_controller_step() {
    let position = [0.1, -0.6, 0.4, 0.2, -0.3, 0.5];
    let mut model = boxed::<ZerogModelF64>();
    let mut vs = boxed::<ZerogVsF64>();
    unsafe {
        assert_eq!(zerog_model_f64_init(model.as_mut_ptr()), ZerogStatus::Ok);
        assert_eq!(
            zerog_vs_f64_init(
                vs.as_mut_ptr(),
                model.as_ptr(),
                ZerogGravityMode::Ground as u32,
                &hold(position),
                &gains(),
                &safety(),
            ),
            ZerogStatus::Ok
        );
    }
    let g = gains();
    let law = VariableStructureLaw::new(
        PdGains {
            kp: g.kp.into(),
            kd: g.kd.into(),
        },
        SwitchingGains {
            upsilon: g.upsilon.into(),
            boundary_layer: g.boundary_layer.into(),
        },
    )
    .unwrap();
    let config = SafetyConfig {
        torque_limit: SVector::repeat(2e4),
        torque_rate_limit: Some(SVector::repeat(f64::INFINITY)),
        fault_torque: FaultTorque::HoldLast,
    };
    let reference = Hold::new(position.into()).unwrap();
    let urdf = generated_model::<f64>().unwrap();
    let mut direct = Controller::new(&urdf, GravityMode::Ground, reference, law, &config).unwrap();
    for k in 0..50 {
        let q: [f64; ZEROG_DOF] =
            core::array::from_fn(|i| position[i] + 0.01 * ((k + i) as f64).sin());
        let qd: [f64; ZEROG_DOF] = core::array::from_fn(|i| 0.1 * ((k * i) as f64).cos());
        let mut torque = [0.0; ZEROG_DOF];
        let mut report = ZerogStepReport::default();
        let status = unsafe {
            zerog_vs_f64_step(
                vs.as_mut_ptr(),
                1e-3,
                q.as_ptr(),
                qd.as_ptr(),
                torque.as_mut_ptr(),
                &mut report,
            )
        };
        let expected = direct.step(1e-3, &q.into(), &qd.into());
        assert_eq!(status, ZerogStatus::of_step(&expected.status));
        assert_eq!(
            torque.map(f64::to_bits),
            expected.torque.data.0[0].map(f64::to_bits),
            "step {k}"
        );
    }
}

#[test]
fn refusals() {
    let mut model = boxed::<ZerogModelF32>();
    let mut vs = boxed::<ZerogVsF32>();
    let q = [0.0f32; ZEROG_DOF];
    let mut torque = [0.0f32; ZEROG_DOF];
    unsafe {
        assert_eq!(zerog_model_f32_init(null_mut()), ZerogStatus::NullPointer);
        // Zeroed storage is not a model or a controller.
        assert_eq!(
            zerog_model_f32_gravity_torque(model.as_mut_ptr(), q.as_ptr(), torque.as_mut_ptr()),
            ZerogStatus::NotInitialised
        );
        assert_eq!(
            zerog_vs_f32_step(
                vs.as_mut_ptr(),
                1e-3,
                q.as_ptr(),
                q.as_ptr(),
                torque.as_mut_ptr(),
                null_mut()
            ),
            ZerogStatus::NotInitialised
        );
        assert_eq!(zerog_model_f32_init(model.as_mut_ptr()), ZerogStatus::Ok);
        assert_eq!(
            zerog_model_f32_gravity_torque(model.as_mut_ptr(), null(), torque.as_mut_ptr()),
            ZerogStatus::NullPointer
        );
        let misaligned = (q.as_ptr() as *const u8).add(1) as *const f32;
        assert_eq!(
            zerog_model_f32_gravity_torque(model.as_mut_ptr(), misaligned, torque.as_mut_ptr()),
            ZerogStatus::Misaligned
        );
        assert_eq!(
            zerog_model_f32_gravity_torque(model.as_mut_ptr(), q.as_ptr(), torque.as_mut_ptr()),
            ZerogStatus::Ok
        );
    }
    assert!(
        torque.iter().any(|t| t.abs() > 1.0),
        "the KR210 feels gravity at q = 0"
    );
}

#[test]
fn every_status_has_its_own_message() {
    let mut messages = std::collections::HashSet::new();
    for code in 0..32 {
        let text = unsafe { core::ffi::CStr::from_ptr(zerog_status_message(code)) };
        messages.insert(text.to_str().unwrap().to_owned());
    }
    // 14 statuses and "unknown status" for the 18 unused codes below 32.
    assert_eq!(messages.len(), 15);
    assert!(messages.contains("unknown status"));
}
