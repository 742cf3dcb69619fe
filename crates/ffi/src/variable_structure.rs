//! The variable-structure controller through the C ABI (eq. 20–22): PD+ plus `Υ sign(ė)`
//! (`sign(0) = 0`), or `Υ sat(ė/φ)` on joints with a boundary layer `φ > 0`.

use zerog_controllers::{PdGains, SwitchingGains, VariableStructureLaw};
use zerog_dynamics::Real;
use zerog_dynamics::nalgebra::SVector;

use crate::dimensions::ZEROG_DOF;
use crate::law::{FfiLaw, LawDescription};
use crate::status::ZerogStatus;

/// Variable-structure gains.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct ZerogVsGains<T> {
    /// `K_P` [N m/rad], finite, `>= 0`.
    pub kp: [T; ZEROG_DOF],
    /// `K_D` [N m s/rad], finite, `>= 0`.
    pub kd: [T; ZEROG_DOF],
    /// The switching gain `Υ` [N m], finite, `>= 0`.
    pub upsilon: [T; ZEROG_DOF],
    /// The boundary layer `φ` [rad/s], finite, `>= 0`: `Υ sat(ė/φ)` where `φ > 0`, `Υ sign(ė)`
    /// where `φ = 0`.
    pub boundary_layer: [T; ZEROG_DOF],
}

/// The variable-structure controller of the C ABI (see [`FfiLaw`]).
pub struct VsAbi;

impl FfiLaw for VsAbi {
    type Gains<T: Real> = ZerogVsGains<T>;
    type Law<T: Real> = VariableStructureLaw<T, ZEROG_DOF>;
    const DESCRIPTION: LawDescription = LawDescription {
        name: "vs",
        type_name: "Vs",
        noun: "variable-structure controller",
        tag: 0x7a65726f677673,
    };

    fn law<T: Real>(
        gains: &ZerogVsGains<T>,
    ) -> Result<VariableStructureLaw<T, ZEROG_DOF>, ZerogStatus> {
        Ok(VariableStructureLaw::new(
            PdGains {
                kp: SVector::from(gains.kp),
                kd: SVector::from(gains.kd),
            },
            SwitchingGains {
                upsilon: SVector::from(gains.upsilon),
                boundary_layer: SVector::from(gains.boundary_layer),
            },
        )?)
    }
}
