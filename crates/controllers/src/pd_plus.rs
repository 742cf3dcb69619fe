//! PD+ (eq. 20–22 with Υ = 0): the estimated model's torque along the desired trajectory plus
//! a diagonal PD on the tracking error. The model term is evaluated on `q_d`, not on the
//! measured state, so it could be precomputed; the feedback is linear and cheap.

use zerog_dynamics::Real;
use zerog_dynamics::nalgebra::SVector;

use crate::controller::{ControlLaw, Controller};
use crate::error::ConfigError;
use crate::model_feedforward::ModelFeedforward;
use crate::pd::{PdGains, TrackingError};
use crate::reference::ReferenceSample;
use crate::torque_parts::TorqueParts;

/// The PD+ control law `τ = τ_dynamic(q_d, q̇_d, q̈_d) + K_P e + K_D ė`. Its
/// [`TorqueParts`]: feedforward `τ_dynamic`, feedback `K_P e + K_D ė`, switching zero.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PdPlusLaw<T: Real, const N: usize> {
    gains: PdGains<T, N>,
}

/// A PD+ controller tracking reference `R`.
pub type PdPlus<T, const N: usize, R> = Controller<T, N, R, PdPlusLaw<T, N>>;

impl<T: Real, const N: usize> PdPlusLaw<T, N> {
    /// Checks the gains (finite, `>= 0`).
    pub fn new(gains: PdGains<T, N>) -> Result<Self, ConfigError> {
        gains.validate()?;
        Ok(Self { gains })
    }

    /// The gains.
    pub fn gains(&self) -> &PdGains<T, N> {
        &self.gains
    }
}

impl<T: Real, const N: usize> ControlLaw<T, N> for PdPlusLaw<T, N> {
    #[inline]
    fn torque(
        &mut self,
        model: &mut ModelFeedforward<T, N>,
        desired: &ReferenceSample<T, N>,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        _period: T,
    ) -> SVector<T, N> {
        let parts = self.parts(model, desired, q, qd);
        // Not `total()`: adding PD+'s zero switching term would only cost N additions.
        parts.feedforward + parts.feedback
    }

    #[inline(always)]
    fn torque_with_parts(
        &mut self,
        model: &mut ModelFeedforward<T, N>,
        desired: &ReferenceSample<T, N>,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        _period: T,
    ) -> (SVector<T, N>, TorqueParts<T, N>) {
        let parts = self.parts(model, desired, q, qd);
        (parts.feedforward + parts.feedback, parts)
    }

    #[inline(always)]
    fn parts(
        &self,
        model: &mut ModelFeedforward<T, N>,
        desired: &ReferenceSample<T, N>,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
    ) -> TorqueParts<T, N> {
        let error = TrackingError::new(desired, q, qd);
        TorqueParts {
            feedforward: model.feedforward(desired),
            feedback: self.gains.torque(&error),
            switching: SVector::zeros(),
        }
    }
}
