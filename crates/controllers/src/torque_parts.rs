//! What a control law's torque is made of, for logs and plots: the model feedforward, the
//! feedback on the tracking error and the variable-structure switching term. Each law says
//! in its [`ControlLaw::parts`](crate::ControlLaw::parts) what its parts are.

use zerog_dynamics::Real;
use zerog_dynamics::nalgebra::SVector;

/// The parts of one step's control-law torque, before the safety stage [N m]; their
/// [`total`](Self::total) is that torque (exactly, except for computed torque: one rounding,
/// see [`ComputedTorqueLaw`](crate::ComputedTorqueLaw)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TorqueParts<T: Real, const N: usize> {
    /// The estimated model's torque: on the desired motion for PD+, VS and the cascade
    /// (eq. 21 or 37), at the measured state with the desired acceleration for computed torque.
    pub feedforward: SVector<T, N>,
    /// The feedback on the tracking error: `K_P e + K_D ė` (PD+, VS), the inner loop's torque
    /// on the outer loop's velocity reference (cascade), `M̂(q)(K_P e + K_D ė)` (computed
    /// torque).
    pub feedback: SVector<T, N>,
    /// The switching term `Υ sign(ė)` or `Υ sat(ė/φ)` of VS; zero for the other laws.
    pub switching: SVector<T, N>,
}

impl<T: Real, const N: usize> TorqueParts<T, N> {
    /// `feedforward + feedback + switching`, summed in that order: the laws' own order, so
    /// that the total equals their torque exactly.
    #[inline(always)]
    pub fn total(&self) -> SVector<T, N> {
        self.feedforward + self.feedback + self.switching
    }
}
