//! The variable-structure controller (eq. 20–22): PD+ plus the switching term `Υ sign(ė)`,
//! which dominates the model error σ̄ of eq. (24) when `Υ_i > |σ̄_i|` (eq. 25), so that the
//! Lyapunov function (18) decreases. `sign(0) = 0` (a joint tracking exactly gets no kick),
//! and an optional boundary layer replaces the sign by a saturation, the usual cure for the
//! chattering a discrete-time sign term causes.

use zerog_dynamics::Real;
use zerog_dynamics::nalgebra::SVector;

use crate::controller::{ControlLaw, Controller};
use crate::error::{ConfigError, all_finite, all_gains, finite_non_negative, finite_positive};
use crate::model_feedforward::ModelFeedforward;
use crate::pd::{PdGains, TrackingError};
use crate::reference::ReferenceSample;
use crate::torque_parts::TorqueParts;

/// The switching term's gains.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SwitchingGains<T: Real, const N: usize> {
    /// `Υ = diag(r_1, …, r_N)` [N m], finite, `>= 0`.
    pub upsilon: SVector<T, N>,
    /// Boundary-layer width `φ_i` [rad/s], finite, `>= 0`: the term is
    /// `Υ_i sat(ė_i / φ_i)` where `φ_i > 0` and `Υ_i sign(ė_i)` where `φ_i = 0`.
    pub boundary_layer: SVector<T, N>,
}

impl<T: Real, const N: usize> SwitchingGains<T, N> {
    /// Checks the gains (finite, `>= 0`).
    pub fn validate(&self) -> Result<(), ConfigError> {
        all_gains(&self.upsilon, "switching gain Υ")?;
        all_gains(&self.boundary_layer, "boundary layer")
    }

    /// `Υ_i = margin · bound_i` (eq. 25 asks for `Υ_i > |σ̄_i|max`; `margin > 1` covers the
    /// motion's departure from the desired trajectory the bound was taken on), with a
    /// boundary layer `φ_i = layer · Υ_i · period / J_i`: the velocity-error change that the
    /// full switching torque makes in one servo period on inertia `J_i`. With `layer = 0` the
    /// term is a pure sign; `layer ≈ 2–5` removes the period-to-period chattering while the
    /// layer's slope `Υ_i/φ_i = J_i / (layer · period)` stays a stable discrete damping.
    pub fn for_bound(
        bound: &SVector<T, N>,
        margin: T,
        inertia: &SVector<T, N>,
        period: T,
        layer: T,
    ) -> Result<Self, ConfigError> {
        all_gains(bound, "switching bound")?;
        finite_positive(margin, "switching margin")?;
        finite_positive(period, "servo period")?;
        finite_non_negative(layer, "boundary layer factor")?;
        for i in 0..N {
            if inertia[i].is_nan_value() || inertia[i] <= T::zero() {
                return Err(ConfigError::NotPositive {
                    what: "joint inertia",
                    joint: Some(i),
                });
            }
        }
        let upsilon = bound * margin;
        let boundary_layer = SVector::from_fn(|i, _| layer * upsilon[i] * period / inertia[i]);
        all_finite(&boundary_layer, "boundary layer")?;
        Ok(Self {
            upsilon,
            boundary_layer,
        })
    }

    /// `Υ sign(ė)` or `Υ sat(ė/φ)` per joint.
    #[inline(always)]
    pub fn torque(&self, velocity_error: &SVector<T, N>) -> SVector<T, N> {
        SVector::from_fn(|i, _| {
            let (upsilon, layer, e) = (self.upsilon[i], self.boundary_layer[i], velocity_error[i]);
            // Which branch is taken depends on the configuration only; inside each, no
            // branch on the state (the step's cost must not depend on it).
            let switch = if layer > T::zero() {
                (e / layer).max(-T::one()).min(T::one())
            } else {
                e.sign_or_zero()
            };
            upsilon * switch
        })
    }
}

/// The VS control law `τ = τ_dynamic(q_d, q̇_d, q̈_d) + K_P e + K_D ė + Υ sign(ė)`. Its
/// [`TorqueParts`]: feedforward `τ_dynamic`, feedback `K_P e + K_D ė`, switching `Υ sign(ė)`
/// (or `Υ sat(ė/φ)`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VariableStructureLaw<T: Real, const N: usize> {
    pd: PdGains<T, N>,
    switching: SwitchingGains<T, N>,
}

/// A variable-structure controller tracking reference `R`.
pub type VariableStructure<T, const N: usize, R> = Controller<T, N, R, VariableStructureLaw<T, N>>;

impl<T: Real, const N: usize> VariableStructureLaw<T, N> {
    /// Checks the gains (finite, `>= 0`).
    pub fn new(pd: PdGains<T, N>, switching: SwitchingGains<T, N>) -> Result<Self, ConfigError> {
        pd.validate()?;
        switching.validate()?;
        Ok(Self { pd, switching })
    }

    /// The PD gains.
    pub fn pd_gains(&self) -> &PdGains<T, N> {
        &self.pd
    }

    /// The switching gains.
    pub fn switching_gains(&self) -> &SwitchingGains<T, N> {
        &self.switching
    }
}

impl<T: Real, const N: usize> ControlLaw<T, N> for VariableStructureLaw<T, N> {
    #[inline]
    fn torque(
        &mut self,
        model: &mut ModelFeedforward<T, N>,
        desired: &ReferenceSample<T, N>,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        _period: T,
    ) -> SVector<T, N> {
        self.parts(model, desired, q, qd).total()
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
        (parts.total(), parts)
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
            feedback: self.pd.torque(&error),
            switching: self.switching.torque(&error.velocity),
        }
    }
}
