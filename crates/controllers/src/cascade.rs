//! Cascaded PD+ (eq. 36): an outer position PD turns the position error into a velocity
//! reference, an inner velocity PD (with a filtered derivative) turns the velocity error into
//! torque, on top of the same dynamic feedforward as PD+.
//!
//! The outer loop may add the desired velocity: `v_ref = q̇_d + K_p e + K_d ė`
//! ([`VelocityFeedforward::Desired`], the default), or not: `v_ref = K_p e + K_d ė` (eq. 36 as
//! printed). Without it, perfect tracking makes the inner loop command `−K_P* q̇`, braking the
//! motion the feedforward drives, so the arm must lag by `e ≈ q̇_d / K_p` for the outer loop to
//! ask for the speed: a velocity-proportional error that the default does not have. With it,
//! and `K_d = K_D* = 0`, the cascade is exactly PD+ with `K_P = K_P* K_p` and `K_D = K_P*`;
//! the inner derivative adds a filtered acceleration feedback (virtual inertia `K_D*`).

use zerog_dynamics::Real;
use zerog_dynamics::nalgebra::SVector;

use crate::controller::{ControlLaw, Controller};
use crate::derivative_filter::FilteredDerivative;
use crate::error::{ConfigError, all_gains, finite_non_negative, finite_positive};
use crate::model_feedforward::ModelFeedforward;
use crate::pd::TrackingError;
use crate::reference::ReferenceSample;
use crate::torque_parts::TorqueParts;

/// Whether the outer loop adds the desired velocity to its velocity reference.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum VelocityFeedforward {
    /// `v_ref = q̇_d + K_p e + K_d ė`: no velocity-proportional lag (the default).
    #[default]
    Desired,
    /// `v_ref = K_p e + K_d ė`, eq. (36) as printed.
    Off,
}

/// Gains of the cascade.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CascadeGains<T: Real, const N: usize> {
    /// Outer `K_p` [1/s], finite, `>= 0`.
    pub position_kp: SVector<T, N>,
    /// Outer `K_d` \[1\] (on ė), finite, `>= 0`.
    pub position_kd: SVector<T, N>,
    /// Inner `K_P*` [N m s/rad], finite, `>= 0`.
    pub velocity_kp: SVector<T, N>,
    /// Inner `K_D*` [N m s²/rad], finite, `>= 0`.
    pub velocity_kd: SVector<T, N>,
    /// Time constant of the inner derivative's filter \[s\], finite, `>= 0`.
    pub derivative_filter_time: T,
    /// Whether the outer loop adds `q̇_d`.
    pub velocity_feedforward: VelocityFeedforward,
}

impl<T: Real, const N: usize> CascadeGains<T, N> {
    /// Gains with the same error dynamics as [`PdGains::for_bandwidth`](crate::PdGains) on
    /// the same inertias, in the cascade's form: inner velocity loop at `2ζω`
    /// (`K_P* = 2ζωJ`), outer position loop at `ω/(2ζ)` (`K_p = ω/(2ζ)`, four times slower
    /// at ζ = 1, the usual separation), `K_d = 0`, so the static stiffness `K_P* K_p = Jω²` and
    /// the damping `K_P* = 2ζωJ` equal PD+'s. `acceleration_feedback` α (finite, `>= 0`)
    /// sets `K_D* = αJ`, a virtual inertia that slows the poles by `√(1 + α)`;
    /// `filter_time` is `τ_f`. Uses [`VelocityFeedforward::Desired`].
    pub fn for_bandwidth(
        inertia: &SVector<T, N>,
        bandwidth: T,
        damping: T,
        acceleration_feedback: T,
        filter_time: T,
    ) -> Result<Self, ConfigError> {
        all_gains(inertia, "joint inertia")?;
        finite_positive(bandwidth, "bandwidth")?;
        finite_positive(damping, "damping ratio")?;
        finite_non_negative(acceleration_feedback, "acceleration feedback")?;
        finite_non_negative(filter_time, "derivative filter time constant")?;
        let two_zeta = T::lit(2.0) * damping;
        Ok(Self {
            position_kp: SVector::repeat(bandwidth / two_zeta),
            position_kd: SVector::zeros(),
            velocity_kp: inertia * (two_zeta * bandwidth),
            velocity_kd: inertia * acceleration_feedback,
            derivative_filter_time: filter_time,
            velocity_feedforward: VelocityFeedforward::Desired,
        })
    }
}

/// The outer loop: position error to velocity reference. Stateless.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PositionLoop<T: Real, const N: usize> {
    kp: SVector<T, N>,
    kd: SVector<T, N>,
    velocity_feedforward: VelocityFeedforward,
}

impl<T: Real, const N: usize> PositionLoop<T, N> {
    /// The outer loop with `K_p` [1/s] and `K_d` \[1\] (finite, `>= 0`).
    pub fn new(
        kp: SVector<T, N>,
        kd: SVector<T, N>,
        velocity_feedforward: VelocityFeedforward,
    ) -> Result<Self, ConfigError> {
        all_gains(&kp, "outer K_p")?;
        all_gains(&kd, "outer K_d")?;
        Ok(Self {
            kp,
            kd,
            velocity_feedforward,
        })
    }

    /// `v_ref = [q̇_d +] K_p e + K_d ė` [rad/s].
    #[inline(always)]
    pub fn velocity_reference(
        &self,
        error: &TrackingError<T, N>,
        desired_velocity: &SVector<T, N>,
    ) -> SVector<T, N> {
        let pd = self.kp.component_mul(&error.position) + self.kd.component_mul(&error.velocity);
        match self.velocity_feedforward {
            VelocityFeedforward::Desired => pd + desired_velocity,
            VelocityFeedforward::Off => pd,
        }
    }
}

/// The inner loop: velocity error to torque, `K_P* x + K_D* dx/dt` with `x = v_ref − q̇` and
/// the derivative filtered. Holds the filter's state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VelocityLoop<T: Real, const N: usize> {
    kp: SVector<T, N>,
    kd: SVector<T, N>,
    derivative: FilteredDerivative<T, N>,
}

impl<T: Real, const N: usize> VelocityLoop<T, N> {
    /// The inner loop with `K_P*` [N m s/rad], `K_D*` [N m s²/rad] (finite, `>= 0`) and the
    /// derivative filter's time constant \[s\] (finite, `>= 0`).
    pub fn new(kp: SVector<T, N>, kd: SVector<T, N>, filter_time: T) -> Result<Self, ConfigError> {
        all_gains(&kp, "inner K_P*")?;
        all_gains(&kd, "inner K_D*")?;
        Ok(Self {
            kp,
            kd,
            derivative: FilteredDerivative::new(filter_time)?,
        })
    }

    /// The torque for velocity reference `v_ref` and measured `qd`, `period` \[s\] after the
    /// previous call.
    #[inline(always)]
    pub fn torque(
        &mut self,
        velocity_reference: &SVector<T, N>,
        qd: &SVector<T, N>,
        period: T,
    ) -> SVector<T, N> {
        self.derivative.update(&(velocity_reference - qd), period);
        self.last_torque()
    }

    /// The torque of the last [`torque`](Self::torque) call (zero before the first and after
    /// [`reset`](Self::reset)), from the filter's state: its last input `x` and output.
    #[inline(always)]
    pub fn last_torque(&self) -> SVector<T, N> {
        self.kp.component_mul(self.derivative.last_input())
            + self.kd.component_mul(self.derivative.output())
    }

    /// Forgets the derivative filter's state.
    pub fn reset(&mut self) {
        self.derivative.reset();
    }
}

/// The cascaded PD+ control law: feedforward plus inner(outer(e, ė)). Its [`TorqueParts`]:
/// feedforward `τ_dynamic(q_d, q̇_d, q̈_d)` as PD+'s, feedback the inner loop's torque
/// `K_P* x + K_D* ẋ` on `x = v_ref − q̇` (so both loops' feedback, and with
/// [`VelocityFeedforward::Desired`] the `K_P* ė` that `q̇_d` in `v_ref` brings), switching zero.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CascadeLaw<T: Real, const N: usize> {
    outer: PositionLoop<T, N>,
    inner: VelocityLoop<T, N>,
}

/// A cascaded PD+ controller tracking reference `R`.
pub type CascadedPdPlus<T, const N: usize, R> = Controller<T, N, R, CascadeLaw<T, N>>;

impl<T: Real, const N: usize> CascadeLaw<T, N> {
    /// Checks the gains and builds both loops.
    pub fn new(gains: &CascadeGains<T, N>) -> Result<Self, ConfigError> {
        Ok(Self {
            outer: PositionLoop::new(
                gains.position_kp,
                gains.position_kd,
                gains.velocity_feedforward,
            )?,
            inner: VelocityLoop::new(
                gains.velocity_kp,
                gains.velocity_kd,
                gains.derivative_filter_time,
            )?,
        })
    }

    /// The outer (position) loop.
    pub fn outer(&self) -> &PositionLoop<T, N> {
        &self.outer
    }

    /// The inner (velocity) loop.
    pub fn inner(&self) -> &VelocityLoop<T, N> {
        &self.inner
    }
}

impl<T: Real, const N: usize> ControlLaw<T, N> for CascadeLaw<T, N> {
    #[inline]
    fn torque(
        &mut self,
        model: &mut ModelFeedforward<T, N>,
        desired: &ReferenceSample<T, N>,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        period: T,
    ) -> SVector<T, N> {
        self.torque_with_parts(model, desired, q, qd, period).0
    }

    #[inline(always)]
    fn torque_with_parts(
        &mut self,
        model: &mut ModelFeedforward<T, N>,
        desired: &ReferenceSample<T, N>,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        period: T,
    ) -> (SVector<T, N>, TorqueParts<T, N>) {
        let error = TrackingError::new(desired, q, qd);
        let velocity_reference = self.outer.velocity_reference(&error, &desired.qd);
        let parts = TorqueParts {
            feedforward: model.feedforward(desired),
            feedback: self.inner.torque(&velocity_reference, qd, period),
            switching: SVector::zeros(),
        };
        (parts.feedforward + parts.feedback, parts)
    }

    /// The inner loop's part is read from its filter, which the last `torque` call left at
    /// that call's `x` and `ẋ`: `q` and `qd` are not needed again.
    #[inline(always)]
    fn parts(
        &self,
        model: &mut ModelFeedforward<T, N>,
        desired: &ReferenceSample<T, N>,
        _q: &SVector<T, N>,
        _qd: &SVector<T, N>,
    ) -> TorqueParts<T, N> {
        TorqueParts {
            feedforward: model.feedforward(desired),
            feedback: self.inner.last_torque(),
            switching: SVector::zeros(),
        }
    }

    fn reset(&mut self) {
        self.inner.reset();
    }
}
