//! The design tool for the VS gain Υ: the model error σ̄ of eq. (24) along a trajectory, whose
//! maximum is the smallest Υ that eq. (25) accepts.
//!
//! Eq. (24) depends on the actual motion `q`, `q̇`; before the arm has moved it is evaluated
//! on the desired motion, `q = q_d`, `q̇ = q̇_d`, the usual design-time bound. Then
//! `σ̄ = τ̂(q_d, q̇_d, q̈_d) − τ(q_d, q̇_d, q̈_d)`: the controller's feedforward (in its gravity
//! mode, friction included) minus the true model's inverse dynamics, eq. (1). A tracking
//! error adds terms of order `∂τ/∂q · e`, hence a margin on top. What the design-time bound
//! cannot see: near a velocity reversal `sign(q̇)` and `sign(q̇_d)` differ for a moment, and the
//! friction term of σ̄ jumps from `(f̂c − fc)` to up to `f̂c + fc`; a Υ meant to dominate that
//! too needs `Υ_i ≥ max|σ̄_i| + 2 fc_i` or so.

use zerog_dynamics::nalgebra::SVector;
use zerog_dynamics::{Model, Real, Workspace, inverse_dynamics};

use crate::error::ConfigError;
use crate::gain_design::SampleTimes;
use crate::model_feedforward::{GravityMode, ModelFeedforward};
use crate::reference::Reference;

/// The size of σ̄ along a trajectory.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SwitchingBound<T: Real, const N: usize> {
    /// `max_t |σ̄_i(t)|` [N m]: `Υ_i` above it satisfies `ėᵀ(σ̄ + Υ sign ė) ≥ 0` joint by
    /// joint, the sufficient condition behind eq. (26).
    pub per_joint: SVector<T, N>,
    /// `max_t ‖σ̄(t)‖₂` [N m]: eq. (25) as printed (`r_i > ‖σ̄‖max` for every `i`), more
    /// conservative.
    pub norm: T,
    /// The time \[s\] at which the norm peaks.
    pub norm_peak_time: T,
}

/// σ̄ of eq. (24) on the desired motion at `samples` (≥ 2) evenly spaced times in
/// `[start, end]`: the controller's `estimated` model in `mode` against the `truth` (whose
/// own gravity vector is the plant's: zero for a space plant).
pub fn switching_gain_bound<T: Real, const N: usize, R: Reference<T, N>>(
    estimated: &Model<T, N>,
    mode: GravityMode,
    truth: &Model<T, N>,
    reference: &R,
    start: T,
    end: T,
    samples: usize,
) -> Result<SwitchingBound<T, N>, ConfigError> {
    let times = SampleTimes::new(start, end, samples)?;
    let mut controller_model = ModelFeedforward::new(estimated, mode);
    let mut workspace = Workspace::new();
    let mut bound = SwitchingBound {
        per_joint: SVector::zeros(),
        norm: T::zero(),
        norm_peak_time: start,
    };
    for t in times {
        let desired = reference.sample(t);
        let sigma: SVector<T, N> = controller_model.feedforward(&desired)
            - inverse_dynamics(truth, &mut workspace, &desired.q, &desired.qd, &desired.qdd);
        for i in 0..N {
            bound.per_joint[i] = bound.per_joint[i].max(sigma[i].abs());
        }
        let norm = sigma.norm();
        if norm > bound.norm {
            bound.norm = norm;
            bound.norm_peak_time = t;
        }
    }
    Ok(bound)
}
