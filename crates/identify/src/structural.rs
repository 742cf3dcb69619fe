//! The base parameters of the model's structure, independent of any experiment: `W` from random
//! joint states (positions across the joint limits, velocities and accelerations of both
//! signs), which excite every combination the structure allows. An experiment whose rank falls
//! short of this one does not excite the arm enough.

use zerog_dynamics::Model;

use crate::base_parameters::{BaseParameterOptions, BaseParameters};
use crate::error::{IdentifyError, require};
use crate::observation::{Motion, observation_matrix};
use crate::parameter_layout::ParameterLayout;
use crate::random::SplitMix64;

/// Random joint states: `q` uniform within the joint limits (±π where unbounded), `q̇` and `q̈`
/// uniform in ±`speed` and ±`acceleration`. Joint by joint, `samples` each.
pub fn random_motion<const N: usize>(
    model: &Model<f64, N>,
    samples: usize,
    speed: f64,
    acceleration: f64,
    rng: &mut SplitMix64,
) -> [Vec<Vec<f64>>; 3] {
    let mut q = vec![Vec::with_capacity(samples); N];
    let mut qd = q.clone();
    let mut qdd = q.clone();
    for _ in 0..samples {
        for j in 0..N {
            let limits = &model.joint(j).limits;
            let pi = std::f64::consts::PI;
            let low = if limits.lower.is_finite() {
                limits.lower
            } else {
                -pi
            };
            let high = if limits.upper.is_finite() {
                limits.upper
            } else {
                pi
            };
            q[j].push(rng.uniform(low, high));
            qd[j].push(rng.uniform(-speed, speed));
            qdd[j].push(rng.uniform(-acceleration, acceleration));
        }
    }
    [q, qd, qdd]
}

/// The structural base parameters from `samples` random states drawn with `seed`.
pub fn structural_base_parameters<const N: usize>(
    model: &Model<f64, N>,
    layout: &ParameterLayout,
    samples: usize,
    seed: u64,
    options: BaseParameterOptions,
) -> Result<BaseParameters, IdentifyError> {
    require(
        samples * N >= layout.count(),
        "random samples for the structural base parameters",
        samples,
        &format!("at least {} (columns / joints)", layout.count().div_ceil(N)),
    )?;
    let [q, qd, qdd] = random_motion(model, samples, 2.0, 5.0, &mut SplitMix64::new(seed));
    let w = observation_matrix(
        model,
        layout,
        Motion {
            q: &q,
            qd: &qd,
            qdd: &qdd,
        },
    )?;
    let r = crate::compression::triangular_factor(w.as_ref());
    BaseParameters::new(r.as_ref(), layout, options)
}
