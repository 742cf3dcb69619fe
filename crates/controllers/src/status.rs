//! What a step tells the firmware besides the torque: which joints the safety layer clipped,
//! and whether the controller is in fault.

/// One bit per joint (bit `i` for joint `i`, 0-based); up to [`JointMask::CAPACITY`] joints.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct JointMask(pub u32);

impl JointMask {
    /// The most joints a mask (and so a controller) supports.
    pub const CAPACITY: usize = 32;

    /// No joint.
    pub const EMPTY: Self = Self(0);

    /// The mask with only `joint` set.
    #[inline(always)]
    pub const fn joint(joint: usize) -> Self {
        Self(1 << joint)
    }

    /// Sets `joint`'s bit when `on`, without a branch.
    #[inline(always)]
    pub(crate) fn set_if(&mut self, joint: usize, on: bool) {
        self.0 |= (on as u32) << joint;
    }

    /// `true` if `joint`'s bit is set.
    #[inline(always)]
    pub const fn contains(self, joint: usize) -> bool {
        self.0 & (1 << joint) != 0
    }

    /// `true` if no bit is set.
    #[inline(always)]
    pub const fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// The number of joints set.
    pub const fn count(self) -> u32 {
        self.0.count_ones()
    }

    /// The lowest joint set, if any.
    pub const fn first(self) -> Option<usize> {
        if self.0 == 0 {
            None
        } else {
            Some(self.0.trailing_zeros() as usize)
        }
    }
}

/// Why the controller stopped computing torques. Faults latch (see
/// [`Controller::reset`](crate::Controller::reset)).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Fault {
    /// A measured position was NaN or infinite (the lowest such joint).
    NonFinitePosition {
        /// The joint (0-based).
        joint: usize,
    },
    /// A measured velocity was NaN or infinite (the lowest such joint).
    NonFiniteVelocity {
        /// The joint (0-based).
        joint: usize,
    },
    /// The measured period was NaN or infinite.
    NonFinitePeriod,
    /// The measured period was zero or negative (a stalled or wrapped timer).
    NonPositivePeriod,
    /// The control law produced a NaN or infinite torque from finite inputs (a state or a
    /// reference so far out that the arithmetic overflowed).
    NonFiniteTorque {
        /// The joint (0-based).
        joint: usize,
    },
}

impl core::fmt::Display for Fault {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Fault::NonFinitePosition { joint } => {
                write!(f, "measured position of joint {joint} is not finite")
            }
            Fault::NonFiniteVelocity { joint } => {
                write!(f, "measured velocity of joint {joint} is not finite")
            }
            Fault::NonFinitePeriod => write!(f, "measured period is not finite"),
            Fault::NonPositivePeriod => write!(f, "measured period is zero or negative"),
            Fault::NonFiniteTorque { joint } => {
                write!(f, "computed torque of joint {joint} is not finite")
            }
        }
    }
}

/// The status of one step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Status {
    /// Joints whose torque was clipped to its limit this step.
    pub saturated: JointMask,
    /// Joints whose torque change was clipped by the rate limit this step.
    pub rate_limited: JointMask,
    /// The latched fault, if any: set on the step that detected it and on every step after,
    /// until [`Controller::reset`](crate::Controller::reset). While set, the torque is the
    /// configured [`FaultTorque`](crate::FaultTorque) and the control law does not run.
    pub fault: Option<Fault>,
}

impl Status {
    /// `true` when the control law's torque went out unchanged: no fault, no clipping.
    pub fn is_nominal(&self) -> bool {
        self.fault.is_none() && self.saturated.is_empty() && self.rate_limited.is_empty()
    }

    /// `true` while a fault is latched.
    pub fn is_faulted(&self) -> bool {
        self.fault.is_some()
    }
}
