//! The controller's own (estimated) model of the arm and the torques it computes from it:
//! the dynamic feedforward of eq. (21) in ground mode and (37) in space mode, and the
//! model term of computed torque. One struct so every controller shares the same RNEA path.

use zerog_dynamics::nalgebra::SVector;
use zerog_dynamics::{Model, Real, Workspace, friction_torque, mass_matrix, rnea};

use crate::reference::ReferenceSample;

/// Whether the controller compensates gravity.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum GravityMode {
    /// Gravity compensation on (eq. 20): the estimated model's gravity vector is used as given.
    /// On the ground, this is what makes a test stand in for microgravity.
    #[default]
    Ground,
    /// Gravity term removed (eq. 37): the estimated model is used with gravity zero, the
    /// controller a space robot flies.
    Space,
}

/// The estimated model (with gravity set by the mode) and its scratch workspace.
#[derive(Clone, Debug)]
pub struct ModelFeedforward<T: Real, const N: usize> {
    model: Model<T, N>,
    workspace: Workspace<T, N>,
    mode: GravityMode,
}

impl<T: Real, const N: usize> ModelFeedforward<T, N> {
    /// Copies the estimated `model`; in [`GravityMode::Space`] its gravity is set to zero. The
    /// model's size is the controller's `N` by type, and [`Model`] already guarantees finite,
    /// non-negative masses, armatures and friction.
    #[inline(always)]
    pub fn new(model: &Model<T, N>, mode: GravityMode) -> Self {
        let model = match mode {
            GravityMode::Ground => model.clone(),
            GravityMode::Space => model.without_gravity(),
        };
        Self {
            model,
            workspace: Workspace::new(),
            mode,
        }
    }

    /// The model as the controller uses it (zero gravity in space mode).
    pub fn model(&self) -> &Model<T, N> {
        &self.model
    }

    /// The gravity mode.
    pub fn mode(&self) -> GravityMode {
        self.mode
    }

    /// Eq. (21) (ground) or (37) (space), on the desired motion only:
    /// `M̂(q_d) q̈_d + Ĉ(q_d, q̇_d) q̇_d [+ Ĝ(q_d)] + f̂c sign(q̇_d) + f̂v q̇_d`, by one RNEA.
    #[inline]
    pub fn feedforward(&mut self, desired: &ReferenceSample<T, N>) -> SVector<T, N> {
        rnea(
            &self.model,
            &mut self.workspace,
            &desired.q,
            &desired.qd,
            &desired.qdd,
        ) + friction_torque(&self.model, &desired.qd)
    }

    /// The computed-torque model term `M̂(q) a + Ĉ(q, q̇) q̇ [+ Ĝ(q)] + f̂c sign(q̇_d) + f̂v q̇_d`
    /// at the measured state, by one RNEA. Friction is taken on the desired velocity, as in
    /// the feedforward: on the measured one, sensor noise around `q̇ = 0` would switch the full
    /// Coulomb torque back and forth.
    #[inline]
    pub fn computed_torque(
        &mut self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        acceleration: &SVector<T, N>,
        desired_velocity: &SVector<T, N>,
    ) -> SVector<T, N> {
        rnea(&self.model, &mut self.workspace, q, qd, acceleration)
            + friction_torque(&self.model, desired_velocity)
    }

    /// `M̂(q) a`, the estimated inertia's torque for acceleration `a` alone, by one CRBA (the
    /// computed-torque law's feedback part).
    pub fn inertia_torque(
        &mut self,
        q: &SVector<T, N>,
        acceleration: &SVector<T, N>,
    ) -> SVector<T, N> {
        mass_matrix(&self.model, q) * acceleration
    }
}
