//! Every outcome of an API call, as one documented enum, and the per-step report.
//!
//! The values fall in three ranges, so firmware can test a range instead of listing codes:
//! `0..=1` the step computed its torque; `2..=6` a fault is latched and the torque written is
//! the configured fault torque; `16..` the call was refused and wrote nothing.

use core::ffi::c_char;

use zerog_controllers::{ConfigError, Fault, Status};
use zerog_dynamics::ModelError;

use crate::dimensions::ZEROG_NO_JOINT;

/// What a call did. A `uint32_t` in C.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ZerogStatus {
    /// Done; for a step, the control law's torque went out unchanged.
    Ok = 0,
    /// Step: the torque was clipped by the torque or torque-rate limit (see the report's masks).
    Limited = 1,
    /// Step: a measured position was NaN or infinite. Fault latched until reset.
    FaultNonFinitePosition = 2,
    /// Step: a measured velocity was NaN or infinite. Fault latched until reset.
    FaultNonFiniteVelocity = 3,
    /// Step: the measured period was NaN or infinite. Fault latched until reset.
    FaultNonFinitePeriod = 4,
    /// Step: the measured period was zero or negative. Fault latched until reset.
    FaultNonPositivePeriod = 5,
    /// Step: the law produced a non-finite torque from finite inputs. Fault latched until reset.
    FaultNonFiniteTorque = 6,
    /// Refused: a required pointer was null.
    NullPointer = 16,
    /// Refused: a pointer was not aligned for its type.
    Misaligned = 17,
    /// Refused: the object was not initialised by its `_init` function (or its last `_init`
    /// failed).
    NotInitialised = 18,
    /// Refused: the model's parameters or gravity are not finite, or a mass, armature or
    /// friction is negative, or an axis is not a unit vector.
    InvalidModel = 19,
    /// Refused: a gain, limit, time or reference parameter is not finite, negative or zero
    /// where the field's documentation forbids it.
    InvalidConfig = 20,
    /// Refused: an enum-valued `uint32_t` field (gravity mode, reference kind, fault torque,
    /// velocity feedforward) has no meaning.
    UnknownEnumValue = 21,
    /// Refused: `set_desired` on a controller whose reference is not `ZEROG_REFERENCE_EXTERNAL`.
    NotExternalReference = 22,
}

impl ZerogStatus {
    /// The status of a completed step.
    pub fn of_step(status: &Status) -> Self {
        match status.fault {
            Some(Fault::NonFinitePosition { .. }) => Self::FaultNonFinitePosition,
            Some(Fault::NonFiniteVelocity { .. }) => Self::FaultNonFiniteVelocity,
            Some(Fault::NonFinitePeriod) => Self::FaultNonFinitePeriod,
            Some(Fault::NonPositivePeriod) => Self::FaultNonPositivePeriod,
            Some(Fault::NonFiniteTorque { .. }) => Self::FaultNonFiniteTorque,
            None if status.is_nominal() => Self::Ok,
            None => Self::Limited,
        }
    }

    /// The message of [`zerog_status_message`], without the terminating NUL.
    pub fn message(self) -> &'static core::ffi::CStr {
        match self {
            Self::Ok => c"ok",
            Self::Limited => c"torque clipped by the torque or torque-rate limit",
            Self::FaultNonFinitePosition => c"fault: a measured position is not finite",
            Self::FaultNonFiniteVelocity => c"fault: a measured velocity is not finite",
            Self::FaultNonFinitePeriod => c"fault: the measured period is not finite",
            Self::FaultNonPositivePeriod => c"fault: the measured period is zero or negative",
            Self::FaultNonFiniteTorque => c"fault: the computed torque is not finite",
            Self::NullPointer => c"refused: a required pointer is null",
            Self::Misaligned => c"refused: a pointer is misaligned for its type",
            Self::NotInitialised => c"refused: object not initialised",
            Self::InvalidModel => c"refused: invalid model parameters or gravity",
            Self::InvalidConfig => c"refused: invalid gain, limit, time or reference parameter",
            Self::UnknownEnumValue => c"refused: unknown enum value",
            Self::NotExternalReference => c"refused: the reference is not external",
        }
    }
}

/// Every status, for the message lookup.
const ALL: [ZerogStatus; 14] = {
    use ZerogStatus as S;
    [
        S::Ok,
        S::Limited,
        S::FaultNonFinitePosition,
        S::FaultNonFiniteVelocity,
        S::FaultNonFinitePeriod,
        S::FaultNonPositivePeriod,
        S::FaultNonFiniteTorque,
        S::NullPointer,
        S::Misaligned,
        S::NotInitialised,
        S::InvalidModel,
        S::InvalidConfig,
        S::UnknownEnumValue,
        S::NotExternalReference,
    ]
};

impl From<ConfigError> for ZerogStatus {
    fn from(_: ConfigError) -> Self {
        Self::InvalidConfig
    }
}

impl From<ModelError> for ZerogStatus {
    fn from(_: ModelError) -> Self {
        Self::InvalidModel
    }
}

/// What a step did besides the torque, for the caller who asks (the report pointer may be null).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ZerogStepReport {
    /// Bit `i` set: joint `i`'s torque was clipped to its torque limit.
    pub saturated: u32,
    /// Bit `i` set: joint `i`'s torque change was clipped by the torque-rate limit.
    pub rate_limited: u32,
    /// The joint of a latched position, velocity or torque fault (0-based), else
    /// `ZEROG_NO_JOINT`.
    pub fault_joint: u32,
}

impl ZerogStepReport {
    /// The report of a completed step.
    pub fn of_step(status: &Status) -> Self {
        let joint = match status.fault {
            Some(
                Fault::NonFinitePosition { joint }
                | Fault::NonFiniteVelocity { joint }
                | Fault::NonFiniteTorque { joint },
            ) => joint as u32,
            _ => ZEROG_NO_JOINT,
        };
        Self {
            saturated: status.saturated.0,
            rate_limited: status.rate_limited.0,
            fault_joint: joint,
        }
    }
}

/// A static, NUL-terminated English description of `status` (any value; unknown values get
/// "unknown status"). Never null; the caller must not free it.
#[unsafe(no_mangle)]
pub extern "C" fn zerog_status_message(status: u32) -> *const c_char {
    match ALL.iter().find(|s| **s as u32 == status) {
        Some(s) => s.message().as_ptr(),
        None => c"unknown status".as_ptr(),
    }
}

/// Folds an early-returned refusal and a result into the one status a call returns.
#[inline(always)]
pub(crate) fn status_of(result: Result<ZerogStatus, ZerogStatus>) -> ZerogStatus {
    match result {
        Ok(status) | Err(status) => status,
    }
}
