//! The safety stage's limits, as C passes them.

use zerog_controllers::{FaultTorque, SafetyConfig};
use zerog_dynamics::Real;
use zerog_dynamics::nalgebra::SVector;

use crate::dimensions::ZEROG_DOF;
use crate::status::ZerogStatus;

/// The values of [`ZerogSafety::fault_torque`].
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ZerogFaultTorque {
    /// Zero torque while faulted: the drives go limp (the brakes must hold the arm).
    Zero = 0,
    /// The last torque commanded before the fault, to hold the arm while the brakes close.
    HoldLast = 1,
}

/// The limits between the control law and the drives.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct ZerogSafety<T> {
    /// Per-joint torque limit [N m or N], each `> 0`; `INFINITY` turns a joint's off.
    pub torque_limit: [T; ZEROG_DOF],
    /// Per-joint limit on the torque's rate of change [N m/s or N/s], each `> 0`; `INFINITY`
    /// turns a joint's off.
    pub torque_rate_limit: [T; ZEROG_DOF],
    /// One of `ZEROG_FAULT_TORQUE_*`.
    pub fault_torque: u32,
}

impl<T: Real> ZerogSafety<T> {
    /// The controllers' form (the limits are checked by the controller's constructor).
    pub fn config(&self) -> Result<SafetyConfig<T, ZEROG_DOF>, ZerogStatus> {
        let fault_torque = match self.fault_torque {
            f if f == ZerogFaultTorque::Zero as u32 => FaultTorque::Zero,
            f if f == ZerogFaultTorque::HoldLast as u32 => FaultTorque::HoldLast,
            _ => return Err(ZerogStatus::UnknownEnumValue),
        };
        Ok(SafetyConfig {
            torque_limit: SVector::from(self.torque_limit),
            torque_rate_limit: Some(SVector::from(self.torque_rate_limit)),
            fault_torque,
        })
    }
}
