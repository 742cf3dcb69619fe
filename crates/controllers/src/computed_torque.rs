//! Computed torque, for comparison: the estimated model inverts the dynamics at the measured
//! state, `τ = M̂(q)(q̈_d + K_D ė + K_P e) + Ĉ(q, q̇) q̇ + Ĝ(q) + friction`, so the gains are
//! accelerations per unit error and the same for every joint at a given bandwidth. The model
//! is inside the loop: one RNEA at the measured state every step, not precomputable.

use zerog_dynamics::Real;
use zerog_dynamics::nalgebra::SVector;

use crate::controller::{ControlLaw, Controller};
use crate::error::{ConfigError, all_gains, finite_non_negative, finite_positive};
use crate::model_feedforward::ModelFeedforward;
use crate::pd::TrackingError;
use crate::reference::ReferenceSample;
use crate::torque_parts::TorqueParts;

/// Computed-torque gains, in acceleration units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ComputedTorqueGains<T: Real, const N: usize> {
    /// `K_P` [1/s²], finite, `>= 0`.
    pub kp: SVector<T, N>,
    /// `K_D` [1/s], finite, `>= 0`.
    pub kd: SVector<T, N>,
}

impl<T: Real, const N: usize> ComputedTorqueGains<T, N> {
    /// `K_P = ω²`, `K_D = 2ζω` on every joint: with an exact model, the error dynamics
    /// `ë + K_D ė + K_P e = 0` of PD+ on its design inertia.
    pub fn for_bandwidth(bandwidth: T, damping: T) -> Result<Self, ConfigError> {
        finite_positive(bandwidth, "bandwidth")?;
        finite_non_negative(damping, "damping ratio")?;
        Ok(Self {
            kp: SVector::repeat(bandwidth * bandwidth),
            kd: SVector::repeat(T::lit(2.0) * damping * bandwidth),
        })
    }
}

/// The computed-torque control law. Its [`TorqueParts`]: feedback `M̂(q)(K_P e + K_D ė)`, the
/// model's inertia on the feedback acceleration; feedforward the rest of the torque,
/// `M̂(q) q̈_d + Ĉ(q, q̇) q̇ [+ Ĝ(q)] + friction(q̇_d)` (the model at the measured state, so not
/// a pure feedforward), taken as torque − feedback; switching zero. The law computes its torque
/// by one RNEA on the summed acceleration, not as these two products, so the parts' total
/// differs from the torque by that subtraction's rounding and the sum's: at most one ulp of
/// the larger of the torque and the feedforward.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ComputedTorqueLaw<T: Real, const N: usize> {
    gains: ComputedTorqueGains<T, N>,
}

/// A computed-torque controller tracking reference `R`.
pub type ComputedTorque<T, const N: usize, R> = Controller<T, N, R, ComputedTorqueLaw<T, N>>;

impl<T: Real, const N: usize> ComputedTorqueLaw<T, N> {
    /// Checks the gains (finite, `>= 0`).
    pub fn new(gains: ComputedTorqueGains<T, N>) -> Result<Self, ConfigError> {
        all_gains(&gains.kp, "computed-torque K_P")?;
        all_gains(&gains.kd, "computed-torque K_D")?;
        Ok(Self { gains })
    }

    /// The gains.
    pub fn gains(&self) -> &ComputedTorqueGains<T, N> {
        &self.gains
    }

    /// The torque, and the feedback acceleration `K_D ė + K_P e` [rad/s²] summed into it.
    #[inline(always)]
    fn torque_and_feedback_acceleration(
        &self,
        model: &mut ModelFeedforward<T, N>,
        desired: &ReferenceSample<T, N>,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
    ) -> (SVector<T, N>, SVector<T, N>) {
        let error = TrackingError::new(desired, q, qd);
        let damping = self.gains.kd.component_mul(&error.velocity);
        let stiffness = self.gains.kp.component_mul(&error.position);
        // Summed from q̈_d, as this law always has: grouping the feedback first would change
        // the command's last bits.
        let acceleration = desired.qdd + damping + stiffness;
        let torque = model.computed_torque(q, qd, &acceleration, &desired.qd);
        (torque, damping + stiffness)
    }
}

impl<T: Real, const N: usize> ControlLaw<T, N> for ComputedTorqueLaw<T, N> {
    #[inline]
    fn torque(
        &mut self,
        model: &mut ModelFeedforward<T, N>,
        desired: &ReferenceSample<T, N>,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        _period: T,
    ) -> SVector<T, N> {
        // The feedback acceleration is for `parts`; unused here, the optimiser drops it.
        self.torque_and_feedback_acceleration(model, desired, q, qd)
            .0
    }

    fn parts(
        &self,
        model: &mut ModelFeedforward<T, N>,
        desired: &ReferenceSample<T, N>,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
    ) -> TorqueParts<T, N> {
        let (torque, acceleration) = self.torque_and_feedback_acceleration(model, desired, q, qd);
        split(model, q, &torque, &acceleration)
    }

    fn torque_with_parts(
        &mut self,
        model: &mut ModelFeedforward<T, N>,
        desired: &ReferenceSample<T, N>,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        _period: T,
    ) -> (SVector<T, N>, TorqueParts<T, N>) {
        let (torque, acceleration) = self.torque_and_feedback_acceleration(model, desired, q, qd);
        (torque, split(model, q, &torque, &acceleration))
    }
}

/// The parts of computed torque's `torque` at `q` whose feedback acceleration was
/// `acceleration`: the feedback `M̂(q) acceleration`, the feedforward the rest.
#[inline(always)]
fn split<T: Real, const N: usize>(
    model: &mut ModelFeedforward<T, N>,
    q: &SVector<T, N>,
    torque: &SVector<T, N>,
    acceleration: &SVector<T, N>,
) -> TorqueParts<T, N> {
    let feedback = model.inertia_torque(q, acceleration);
    TorqueParts {
        feedforward: torque - feedback,
        feedback,
        switching: SVector::zeros(),
    }
}
