//! Computed torque through the C ABI, for comparison: the estimated model inverted at the
//! measured state, `M̂(q)(q̈_d + K_D ė + K_P e) + Ĉ q̇ + Ĝ + friction`, one RNEA per step.

use zerog_controllers::{ComputedTorqueGains, ComputedTorqueLaw};
use zerog_dynamics::Real;
use zerog_dynamics::nalgebra::SVector;

use crate::dimensions::ZEROG_DOF;
use crate::law::{FfiLaw, LawDescription};
use crate::status::ZerogStatus;

/// Computed-torque gains, in acceleration units.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct ZerogComputedTorqueGains<T> {
    /// `K_P` [1/s²], finite, `>= 0`.
    pub kp: [T; ZEROG_DOF],
    /// `K_D` [1/s], finite, `>= 0`.
    pub kd: [T; ZEROG_DOF],
}

/// The computed-torque controller of the C ABI (see [`FfiLaw`]).
pub struct ComputedTorqueAbi;

impl FfiLaw for ComputedTorqueAbi {
    type Gains<T: Real> = ZerogComputedTorqueGains<T>;
    type Law<T: Real> = ComputedTorqueLaw<T, ZEROG_DOF>;
    const DESCRIPTION: LawDescription = LawDescription {
        name: "computed_torque",
        type_name: "ComputedTorque",
        noun: "computed-torque controller",
        tag: 0x7a65726f676374,
    };

    fn law<T: Real>(
        gains: &ZerogComputedTorqueGains<T>,
    ) -> Result<ComputedTorqueLaw<T, ZEROG_DOF>, ZerogStatus> {
        Ok(ComputedTorqueLaw::new(ComputedTorqueGains {
            kp: SVector::from(gains.kp),
            kd: SVector::from(gains.kd),
        })?)
    }
}
