//! The last stage of every controller, between the control law and the drives: per-joint
//! torque saturation, an optional torque-rate limit, and the torque to command while faulted.

use zerog_dynamics::Real;
use zerog_dynamics::nalgebra::SVector;

use crate::error::{ConfigError, all_limits};
use crate::status::{Fault, JointMask, Status};

/// The torque commanded while a fault is latched.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FaultTorque {
    /// Zero torque: the drives go limp (the brakes, outside this crate, must hold the arm).
    #[default]
    Zero,
    /// The last torque commanded before the fault (zero if there was none): holds a slow arm
    /// against gravity for the moment the brakes need to close.
    HoldLast,
}

/// The limits the safety stage enforces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SafetyConfig<T: Real, const N: usize> {
    /// Per-joint torque limit [N m]: the command is clipped to `±torque_limit`. Each `> 0`;
    /// `+∞` turns a joint's saturation off.
    pub torque_limit: SVector<T, N>,
    /// Per-joint limit on `|τ_k − τ_{k−1}| / period` [N m/s], `None` for no rate limit. Each
    /// `> 0`; `+∞` turns a joint's limit off.
    pub torque_rate_limit: Option<SVector<T, N>>,
    /// What to command while faulted.
    pub fault_torque: FaultTorque,
}

impl<T: Real, const N: usize> SafetyConfig<T, N> {
    /// Saturation at `torque_limit`, no rate limit, zero torque on a fault.
    pub fn with_torque_limit(torque_limit: SVector<T, N>) -> Self {
        Self {
            torque_limit,
            torque_rate_limit: None,
            fault_torque: FaultTorque::Zero,
        }
    }
}

/// The safety stage's state: the configuration, the last command (for the rate limit and
/// [`FaultTorque::HoldLast`]) and the latched fault.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SafetyStage<T: Real, const N: usize> {
    torque_limit: SVector<T, N>,
    /// `+∞` where no rate limit applies, so every step runs the same arithmetic.
    torque_rate_limit: SVector<T, N>,
    fault_torque: FaultTorque,
    last_torque: SVector<T, N>,
    /// `false` until the first command after construction or reset: there is nothing to limit
    /// the rate against, and the first command (typically the gravity hold) must not ramp.
    has_last_torque: bool,
    fault: Option<Fault>,
}

impl<T: Real, const N: usize> SafetyStage<T, N> {
    /// Checks the limits (each `> 0`, `+∞` allowed) and starts with no command and no fault.
    pub fn new(config: &SafetyConfig<T, N>) -> Result<Self, ConfigError> {
        if N > JointMask::CAPACITY {
            return Err(ConfigError::TooManyJoints {
                joints: N,
                max: JointMask::CAPACITY,
            });
        }
        all_limits(&config.torque_limit, "torque limit")?;
        let infinite = SVector::repeat(T::lit(f64::INFINITY));
        let torque_rate_limit = config.torque_rate_limit.unwrap_or(infinite);
        all_limits(&torque_rate_limit, "torque rate limit")?;
        Ok(Self {
            torque_limit: config.torque_limit,
            torque_rate_limit,
            fault_torque: config.fault_torque,
            last_torque: SVector::zeros(),
            has_last_torque: false,
            fault: None,
        })
    }

    /// The latched fault, if any.
    pub fn fault(&self) -> Option<Fault> {
        self.fault
    }

    /// The last torque commanded (zero before the first step).
    pub fn last_torque(&self) -> &SVector<T, N> {
        &self.last_torque
    }

    /// `true` once a command went through [`limit`](Self::limit) since construction or
    /// [`reset`](Self::reset).
    pub(crate) fn has_last_torque(&self) -> bool {
        self.has_last_torque
    }

    /// Clears the fault and forgets the last command (the next command is not rate-limited).
    pub fn reset(&mut self) {
        self.fault = None;
        self.has_last_torque = false;
        self.last_torque = SVector::zeros();
    }

    /// Limits the control law's `torque` for a step of `period` \[s\] (finite, `> 0`: the caller
    /// checked), records it as the last command and reports which joints were clipped.
    #[inline]
    pub fn limit(&mut self, torque: &SVector<T, N>, period: T) -> (SVector<T, N>, Status) {
        let mut status = Status::default();
        let mut out = *torque;
        for i in 0..N {
            let mut tau = out[i];
            if self.has_last_torque {
                let step = self.torque_rate_limit[i] * period;
                let (low, high) = (self.last_torque[i] - step, self.last_torque[i] + step);
                status.rate_limited.set_if(i, (tau < low) | (tau > high));
                tau = clamp(tau, low, high);
            }
            let limit = self.torque_limit[i];
            status.saturated.set_if(i, (tau < -limit) | (tau > limit));
            out[i] = clamp(tau, -limit, limit);
        }
        self.last_torque = out;
        self.has_last_torque = true;
        (out, status)
    }

    /// Latches `fault` (keeping an earlier one, the root cause) and returns the safe command.
    /// The safe torque bypasses the rate limit: a fault must act at once.
    pub fn trip(&mut self, fault: Fault) -> (SVector<T, N>, Status) {
        if self.fault.is_none() {
            self.fault = Some(fault);
        }
        self.faulted()
    }

    /// The safe command while a fault is latched.
    pub fn faulted(&mut self) -> (SVector<T, N>, Status) {
        let torque = match self.fault_torque {
            FaultTorque::Zero => SVector::zeros(),
            FaultTorque::HoldLast => self.last_torque,
        };
        self.last_torque = torque;
        let status = Status {
            fault: self.fault,
            ..Status::default()
        };
        (torque, status)
    }
}

/// `x` limited to `[low, high]` by `max`/`min`, which compile to branch-free min/max
/// instructions (a compare-and-branch clamp would make the cost depend on the torque).
#[inline(always)]
fn clamp<T: Real>(x: T, low: T, high: T) -> T {
    x.max(low).min(high)
}
