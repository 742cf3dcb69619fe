//! Cascaded PD+ through the C ABI (eq. 36): an outer position loop makes a velocity reference,
//! an inner velocity loop with a filtered derivative makes the torque, on top of the dynamic
//! feedforward.

use zerog_controllers::{CascadeGains, CascadeLaw, VelocityFeedforward};
use zerog_dynamics::Real;
use zerog_dynamics::nalgebra::SVector;

use crate::dimensions::ZEROG_DOF;
use crate::law::{FfiLaw, LawDescription};
use crate::status::ZerogStatus;

/// The values of [`ZerogCascadeGains::velocity_feedforward`].
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ZerogVelocityFeedforward {
    /// `v_ref = q̇_d + K_p e + K_d ė`: no velocity-proportional lag (the default).
    Desired = 0,
    /// `v_ref = K_p e + K_d ė`, eq. (36) as printed.
    Off = 1,
}

/// Cascaded PD+ gains.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct ZerogCascadeGains<T> {
    /// Outer `K_p` [1/s], finite, `>= 0`.
    pub position_kp: [T; ZEROG_DOF],
    /// Outer `K_d` (on ė), finite, `>= 0`.
    pub position_kd: [T; ZEROG_DOF],
    /// Inner `K_P*` [N m s/rad], finite, `>= 0`.
    pub velocity_kp: [T; ZEROG_DOF],
    /// Inner `K_D*` [N m s²/rad], finite, `>= 0`.
    pub velocity_kd: [T; ZEROG_DOF],
    /// Time constant of the inner derivative's filter, in seconds, finite, `>= 0`.
    pub derivative_filter_time: T,
    /// One of `ZEROG_VELOCITY_FEEDFORWARD_*`.
    pub velocity_feedforward: u32,
}

/// The cascaded PD+ controller of the C ABI (see [`FfiLaw`]).
pub struct CascadeAbi;

impl FfiLaw for CascadeAbi {
    type Gains<T: Real> = ZerogCascadeGains<T>;
    type Law<T: Real> = CascadeLaw<T, ZEROG_DOF>;
    const DESCRIPTION: LawDescription = LawDescription {
        name: "cascade",
        type_name: "Cascade",
        noun: "cascaded PD+ controller",
        tag: 0x7a65726f676373,
    };

    fn law<T: Real>(gains: &ZerogCascadeGains<T>) -> Result<CascadeLaw<T, ZEROG_DOF>, ZerogStatus> {
        let velocity_feedforward = match gains.velocity_feedforward {
            v if v == ZerogVelocityFeedforward::Desired as u32 => VelocityFeedforward::Desired,
            v if v == ZerogVelocityFeedforward::Off as u32 => VelocityFeedforward::Off,
            _ => return Err(ZerogStatus::UnknownEnumValue),
        };
        Ok(CascadeLaw::new(&CascadeGains {
            position_kp: SVector::from(gains.position_kp),
            position_kd: SVector::from(gains.position_kd),
            velocity_kp: SVector::from(gains.velocity_kp),
            velocity_kd: SVector::from(gains.velocity_kd),
            derivative_filter_time: gains.derivative_filter_time,
            velocity_feedforward,
        })?)
    }
}
