//! The Rust reference: every run of the host C test, computed by calling zerog-controllers
//! directly (not through the C ABI) on the stored sequence, printed in the C test's format.
//!
//! Keep `RUNS` in step with `tests/ffi/ffi_test.c`: a run missing on one side shows as a diff.

use std::fmt::Write as _;

use zerog_controllers::{
    CascadeGains, CascadeLaw, ComputedTorqueGains, ComputedTorqueLaw, ControlLaw, Controller,
    FaultTorque, FourierTrajectory, GravityMode, PdGains, PdPlusLaw, SafetyConfig, SwitchingGains,
    VariableStructureLaw, VelocityFeedforward,
};
use zerog_dynamics::Real;
use zerog_dynamics::nalgebra::SVector;
use zerog_ffi::{ZerogStatus, ZerogStepReport};

use crate::sequence::{DOF, EVENT_NAN_POSITION, EVENT_RESET, H, PARAMETERS, Sequence};

/// The runs, in output order: (name, kind, gravity mode).
pub const RUNS: [(&str, Kind, GravityMode); 6] = [
    ("pd_plus", Kind::PdPlus, GravityMode::Ground),
    ("vs", Kind::Vs, GravityMode::Ground),
    ("vs_sign", Kind::VsSign, GravityMode::Ground),
    ("vs_space", Kind::Vs, GravityMode::Space),
    ("cascade", Kind::Cascade, GravityMode::Ground),
    ("computed_torque", Kind::ComputedTorque, GravityMode::Ground),
];

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    PdPlus,
    /// With the stored boundary layer.
    Vs,
    /// Pure sign (boundary layer zero).
    VsSign,
    Cascade,
    ComputedTorque,
}

/// One step's outcome, as the C test prints it.
#[derive(Clone, Copy, Debug)]
pub struct Line<T> {
    pub status: ZerogStatus,
    pub report: ZerogStepReport,
    pub torque: [T; DOF],
}

fn vector<T: Real>(values: &[f32]) -> SVector<T, DOF> {
    SVector::from_fn(|i, _| T::lit(values[i] as f64))
}

/// Runs `kind` in `mode` over the sequence in scalar `T`.
pub fn run<T: Real>(seq: &Sequence, kind: Kind, mode: GravityMode) -> Result<Vec<Line<T>>, String> {
    let v = |values: &[f32]| vector::<T>(values);
    let pd = PdGains {
        kp: v(&seq.kp),
        kd: v(&seq.kd),
    };
    let switching = |layer: SVector<T, DOF>| SwitchingGains {
        upsilon: v(&seq.upsilon),
        boundary_layer: layer,
    };
    let e = |e: zerog_controllers::ConfigError| e.to_string();
    match kind {
        Kind::PdPlus => drive(seq, mode, PdPlusLaw::new(pd).map_err(e)?),
        Kind::Vs => drive(
            seq,
            mode,
            VariableStructureLaw::new(pd, switching(v(&seq.boundary_layer))).map_err(e)?,
        ),
        Kind::VsSign => drive(
            seq,
            mode,
            VariableStructureLaw::new(pd, switching(SVector::zeros())).map_err(e)?,
        ),
        Kind::Cascade => drive(
            seq,
            mode,
            CascadeLaw::new(&CascadeGains {
                position_kp: v(&seq.position_kp),
                position_kd: v(&seq.position_kd),
                velocity_kp: v(&seq.velocity_kp),
                velocity_kd: v(&seq.velocity_kd),
                derivative_filter_time: T::lit(seq.derivative_filter_time as f64),
                velocity_feedforward: VelocityFeedforward::Desired,
            })
            .map_err(e)?,
        ),
        Kind::ComputedTorque => drive(
            seq,
            mode,
            ComputedTorqueLaw::new(ComputedTorqueGains {
                kp: v(&seq.ct_kp),
                kd: v(&seq.ct_kd),
            })
            .map_err(e)?,
        ),
    }
}

fn drive<T: Real, L: ControlLaw<T, DOF>>(
    seq: &Sequence,
    mode: GravityMode,
    law: L,
) -> Result<Vec<Line<T>>, String> {
    let lit = |x: f32| T::lit(x as f64);
    let parameters: [T; PARAMETERS] = core::array::from_fn(|i| lit(seq.parameters[i]));
    let gravity = [
        lit(seq.gravity[0]),
        lit(seq.gravity[1]),
        lit(seq.gravity[2]),
    ];
    let model =
        zerog_ffi::model_with_parameters(&parameters, &gravity).map_err(|e| e.to_string())?;
    let coefficients = |flat: &[f32]| -> [[T; H]; DOF] {
        core::array::from_fn(|i| core::array::from_fn(|l| lit(flat[i * H + l])))
    };
    let reference = FourierTrajectory::new(
        lit(seq.fundamental),
        vector(&seq.offset),
        coefficients(&seq.fourier_a),
        coefficients(&seq.fourier_b),
    )
    .map_err(|e| e.to_string())?;
    let safety = SafetyConfig {
        torque_limit: vector(&seq.torque_limit),
        torque_rate_limit: Some(vector(&seq.torque_rate_limit)),
        fault_torque: FaultTorque::HoldLast,
    };
    let mut controller =
        Controller::new(&model, mode, reference, law, &safety).map_err(|e| e.to_string())?;
    let mut lines = Vec::with_capacity(seq.steps());
    for k in 0..seq.steps() {
        if seq.event[k] == EVENT_RESET {
            controller.reset();
        }
        let mut q = vector::<T>(&seq.q[k * DOF..]);
        if seq.event[k] == EVENT_NAN_POSITION {
            q[0] = T::lit(f64::NAN);
        }
        let qd = vector::<T>(&seq.qd[k * DOF..]);
        let command = controller.step(lit(seq.period[k]), &q, &qd);
        lines.push(Line {
            status: ZerogStatus::of_step(&command.status),
            report: ZerogStepReport::of_step(&command.status),
            torque: core::array::from_fn(|i| command.torque[i]),
        });
    }
    Ok(lines)
}

/// The C test's line format: `run scalar step status saturated rate_limited fault_joint`
/// then each torque's bits in hex.
pub fn format<T: Real>(run: &str, scalar: &str, step: usize, line: &Line<T>, out: &mut String) {
    let _ = write!(
        out,
        "{run} {scalar} {step} {} {:x} {:x} {:x}",
        line.status as u32,
        line.report.saturated,
        line.report.rate_limited,
        line.report.fault_joint
    );
    for t in &line.torque {
        let _ = match scalar {
            "f64" => write!(out, " {:016x}", t.to_f64().to_bits()),
            _ => write!(out, " {:08x}", (t.to_f64() as f32).to_bits()),
        };
    }
    out.push('\n');
}

/// Every run in f64 then f32, as the C test prints them.
pub fn expected(seq: &Sequence) -> Result<String, String> {
    let mut out = String::new();
    for (name, kind, mode) in RUNS {
        for (k, line) in run::<f64>(seq, kind, mode)?.iter().enumerate() {
            format(name, "f64", k, line, &mut out);
        }
    }
    for (name, kind, mode) in RUNS {
        for (k, line) in run::<f32>(seq, kind, mode)?.iter().enumerate() {
            format(name, "f32", k, line, &mut out);
        }
    }
    Ok(out)
}
