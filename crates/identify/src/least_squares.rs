//! Least-squares estimates of the base parameters (equation 9, solved through QR, never the
//! normal equations): ordinary least squares, and weighted least squares with one weight per
//! joint, the inverse of that joint's residual variance under the OLS estimate (Gautier's
//! method: joints measured with different noise, or modelled with different error, count by
//! their accuracy). With each, the covariance of the estimate and the relative standard
//! deviation `%σ = 100 σ_i / |π_i|` of every base parameter.

use faer::Mat;

use crate::base_parameters::BaseParameters;
use crate::compression::CompressedEquations;
use crate::conditioning::condition_number;
use crate::error::IdentifyError;

/// A least-squares estimate of the base parameters.
#[derive(Clone, Debug)]
pub struct LeastSquaresEstimate {
    /// The base parameter values `π̂`, in the order of [`BaseParameters::independent`].
    pub values: Vec<f64>,
    /// Their covariance.
    pub covariance: Mat<f64>,
    /// Standard deviation of each value.
    pub standard_deviation: Vec<f64>,
    /// `100 σ_i / |π_i|` [%].
    pub relative_std_percent: Vec<f64>,
    /// The weight of each joint's equations (all 1 for OLS).
    pub joint_weights: Vec<f64>,
    /// Per joint, the RMS of the (unweighted) torque residual.
    pub joint_residual_rms: Vec<f64>,
    /// `‖τ − W1 π̂‖ / ‖τ‖` over all (unweighted) equations.
    pub relative_residual: f64,
    /// The condition number of the (weighted) base regressor `W1`.
    pub condition_number: f64,
}

impl LeastSquaresEstimate {
    /// The full parameter vector with these base values (dependent parameters zero), which
    /// predicts the same torques: `W x = W1 π̂`.
    pub fn full_vector(&self, base: &BaseParameters) -> Vec<f64> {
        base.full_vector(&self.values)
    }
}

/// Ordinary least squares.
pub fn ordinary_least_squares(
    equations: &CompressedEquations,
    base: &BaseParameters,
) -> Result<LeastSquaresEstimate, IdentifyError> {
    let ones = vec![1.0; equations.joint_rows().len()];
    let (values, covariance, condition) = solve(equations, base, &ones, None)?;
    finish(equations, base, values, covariance, ones, condition)
}

/// Weighted least squares: OLS first, then each joint's equations weighted by
/// `1/σ_j`, `σ_j² = ‖e_j‖² / (m_j (M − r)/M)` its residual variance with the `M − r` degrees of
/// freedom shared among the joints by their number of equations `m_j`, and solved again.
pub fn weighted_least_squares(
    equations: &CompressedEquations,
    base: &BaseParameters,
) -> Result<LeastSquaresEstimate, IdentifyError> {
    let ols = ordinary_least_squares(equations, base)?;
    let m = equations.rows() as f64;
    let dof_share = (m - base.rank() as f64) / m;
    let residuals = equations.joint_residual_norms(&ols.full_vector(base));
    let mut weights = Vec::with_capacity(residuals.len());
    for (j, (e, rows)) in residuals.iter().zip(equations.joint_rows()).enumerate() {
        let variance = e * e / (*rows as f64 * dof_share);
        if *rows == 0 {
            weights.push(0.0);
        } else if variance > 0.0 && variance.is_finite() {
            weights.push(1.0 / variance.sqrt());
        } else {
            return Err(IdentifyError::InvalidArgument {
                what: format!("residual of joint {} for the weights", j + 1),
                value: format!("{e}"),
                expected: "a positive residual (exact data need no weights)".into(),
            });
        }
    }
    // With weights 1/σ_j the weighted residuals have unit variance: Cov = (W1ᵀ Σ⁻¹ W1)⁻¹.
    let (values, covariance, condition) = solve(equations, base, &weights, Some(1.0))?;
    finish(equations, base, values, covariance, weights, condition)
}

/// Solves the weighted problem from the compressed blocks; `variance` fixes the residual
/// variance (WLS) or, when `None`, estimates it as `‖e‖² / (M − r)`.
fn solve(
    equations: &CompressedEquations,
    base: &BaseParameters,
    weights: &[f64],
    variance: Option<f64>,
) -> Result<(Vec<f64>, Mat<f64>, f64), IdentifyError> {
    let r = base.rank();
    let m = equations.rows();
    if m <= r {
        return Err(IdentifyError::TooFewSamples {
            what: "least squares (equations)".into(),
            needed: r + 1,
            found: m,
        });
    }
    let combined = equations.combined(Some(weights));
    let n = equations.parameters();
    // [W1 τ] from the compressed [W τ], factored again: R1, Q1ᵀτ and the residual norm.
    let mut columns: Vec<usize> = base.independent().to_vec();
    columns.push(n);
    let selected = Mat::from_fn(combined.nrows(), r + 1, |i, k| combined[(i, columns[k])]);
    let factor = crate::compression::triangular_factor(selected.as_ref());
    if factor.nrows() < r + 1 {
        return Err(IdentifyError::TooFewSamples {
            what: "least squares (independent equations)".into(),
            needed: r + 1,
            found: factor.nrows(),
        });
    }
    let r1 = factor.as_ref().submatrix(0, 0, r, r);
    let largest = (0..r).map(|k| r1[(k, k)].abs()).fold(0.0, f64::max);
    let smallest = (0..r)
        .map(|k| r1[(k, k)].abs())
        .fold(f64::INFINITY, f64::min);
    if smallest.is_nan() || smallest <= 1e-12 * largest {
        return Err(IdentifyError::RankDeficient {
            what: "least squares on these data".into(),
            rank: (0..r)
                .filter(|&k| r1[(k, k)].abs() > 1e-12 * largest)
                .count(),
            needed: r,
        });
    }
    let mut x = factor.as_ref().submatrix(0, r, r, 1).to_owned();
    r1.solve_upper_triangular_in_place(x.as_mut());
    let residual = factor[(r, r)].abs();
    let sigma2 = variance.unwrap_or(residual * residual / (m - r) as f64);
    // Cov = σ² (R1ᵀ R1)⁻¹ = σ² R1⁻¹ R1⁻ᵀ.
    let mut inverse = Mat::<f64>::identity(r, r);
    r1.solve_upper_triangular_in_place(inverse.as_mut());
    let covariance = Mat::from_fn(r, r, |i, k| {
        sigma2
            * (0..r)
                .map(|l| inverse[(i, l)] * inverse[(k, l)])
                .sum::<f64>()
    });
    let condition = condition_number(r1)?;
    Ok(((0..r).map(|i| x[(i, 0)]).collect(), covariance, condition))
}

fn finish(
    equations: &CompressedEquations,
    base: &BaseParameters,
    values: Vec<f64>,
    covariance: Mat<f64>,
    joint_weights: Vec<f64>,
    condition_number: f64,
) -> Result<LeastSquaresEstimate, IdentifyError> {
    let standard_deviation: Vec<f64> = (0..values.len())
        .map(|i| covariance[(i, i)].max(0.0).sqrt())
        .collect();
    let relative_std_percent = standard_deviation
        .iter()
        .zip(&values)
        .map(|(s, v)| 100.0 * s / v.abs())
        .collect();
    let residuals = equations.joint_residual_norms(&base.full_vector(&values));
    let torques = equations.joint_torque_norms();
    let total = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let joint_residual_rms = residuals
        .iter()
        .zip(equations.joint_rows())
        .map(|(e, m)| if *m == 0 { 0.0 } else { e / (*m as f64).sqrt() })
        .collect();
    Ok(LeastSquaresEstimate {
        relative_residual: total(&residuals) / total(&torques),
        values,
        covariance,
        standard_deviation,
        relative_std_percent,
        joint_weights,
        joint_residual_rms,
        condition_number,
    })
}
