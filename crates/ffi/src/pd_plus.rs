//! PD+ through the C ABI (eq. 20–22 with Υ = 0): the dynamic feedforward on the desired
//! trajectory, one RNEA, plus diagonal PD on the tracking error.

use zerog_controllers::{PdGains, PdPlusLaw};
use zerog_dynamics::Real;
use zerog_dynamics::nalgebra::SVector;

use crate::dimensions::ZEROG_DOF;
use crate::law::{FfiLaw, LawDescription};
use crate::status::ZerogStatus;

/// PD+ gains.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct ZerogPdPlusGains<T> {
    /// `K_P` [N m/rad], finite, `>= 0`.
    pub kp: [T; ZEROG_DOF],
    /// `K_D` [N m s/rad], finite, `>= 0`.
    pub kd: [T; ZEROG_DOF],
}

/// The PD+ controller of the C ABI (see [`FfiLaw`]).
pub struct PdPlusAbi;

impl FfiLaw for PdPlusAbi {
    type Gains<T: Real> = ZerogPdPlusGains<T>;
    type Law<T: Real> = PdPlusLaw<T, ZEROG_DOF>;
    const DESCRIPTION: LawDescription = LawDescription {
        name: "pd_plus",
        type_name: "PdPlus",
        noun: "PD+ controller",
        tag: 0x7a65726f677064,
    };

    fn law<T: Real>(gains: &ZerogPdPlusGains<T>) -> Result<PdPlusLaw<T, ZEROG_DOF>, ZerogStatus> {
        Ok(PdPlusLaw::new(PdGains {
            kp: SVector::from(gains.kp),
            kd: SVector::from(gains.kd),
        })?)
    }
}
