//! What identification refuses and what it flags: data that hold nothing to identify from are
//! errors (a model made from them would be nonsense whatever its numbers); data or estimates
//! that are usable but doubtful carry named warnings, each with its value and the limit it
//! crossed, so a caller (the bench, a script) can stop on them.
//!
//! Errors: every torque zero, every torque constant (a frozen or unconnected sensor), fewer
//! equations than base parameters, a non-finite estimate. Warnings: a condition number, a
//! number of equations per parameter or a residual beyond its limit, a joint whose torque is
//! zero or constant (its equations then say that joint needs no torque, which biases every
//! parameter it couples to: flagged rather than refused, since the other joints' data remain
//! and a user may have a drive without a torque channel), a joint left without equations, and
//! on validation a relative error beyond its limit or with a zero reference.

use std::fmt;

use crate::error::IdentifyError;
use crate::least_squares::LeastSquaresEstimate;

/// The limits behind the warnings, each a documented default a user can change.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IdentifyLimits {
    /// `cond(W1)` of the OLS base regressor above this is [`WarningCode::IllConditioned`].
    /// Default `1e7`. The raw condition number also reflects the parameters' units (masses
    /// against inertias), so good data reach well beyond the textbook 1e2–1e3: the TX40 log
    /// 1e3, an optimised excitation of the default robot 1e2, its random feasible starts up to
    /// 9e5; the 100-sample experiment that identified nonsense reached 1.3e10.
    pub max_condition: f64,
    /// Equations (rows after processing) per base parameter below this are
    /// [`WarningCode::FewSamplesPerParameter`]. Default 20: the rule of thumb for least
    /// squares with noisy data (the TX40 log has 34).
    pub min_rows_per_parameter: f64,
    /// An OLS relative residual `‖τ − W1 π̂‖/‖τ‖` above this is [`WarningCode::PoorFit`].
    /// Default 0.5: the model then explains less than three quarters of the torque's energy
    /// (TX40: 0.05).
    pub max_relative_residual: f64,
    /// A validation's global relative error above this is
    /// [`WarningCode::ValidationErrorHigh`]. Default 1.0 (100 %: predicting zero torque would
    /// do as well).
    pub max_validation_error: f64,
}

impl Default for IdentifyLimits {
    fn default() -> Self {
        Self {
            max_condition: 1e7,
            min_rows_per_parameter: 20.0,
            max_relative_residual: 0.5,
            max_validation_error: 1.0,
        }
    }
}

impl IdentifyLimits {
    /// Checks that every limit is a number it can be compared with.
    pub fn check(&self) -> Result<(), IdentifyError> {
        for (what, value) in [
            ("max_condition", self.max_condition),
            ("min_rows_per_parameter", self.min_rows_per_parameter),
            ("max_relative_residual", self.max_relative_residual),
            ("max_validation_error", self.max_validation_error),
        ] {
            // Infinity is allowed: it switches the warning off.
            crate::error::require(
                value > 0.0,
                what,
                value,
                "a positive number (inf switches the warning off)",
            )?;
        }
        Ok(())
    }
}

/// The kind of a warning, with a stable name ([`WarningCode::as_str`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum WarningCode {
    /// `"ill_conditioned"`: `cond(W1)` above [`IdentifyLimits::max_condition`].
    IllConditioned,
    /// `"few_samples_per_parameter"`: rows per base parameter below
    /// [`IdentifyLimits::min_rows_per_parameter`].
    FewSamplesPerParameter,
    /// `"poor_fit"`: OLS relative residual above [`IdentifyLimits::max_relative_residual`].
    PoorFit,
    /// `"joint_torque_zero"`: one joint's measured torque is 0 at every sample.
    JointTorqueZero,
    /// `"joint_torque_constant"`: one joint's measured torque never changes.
    JointTorqueConstant,
    /// `"joint_without_equations"`: processing left a joint no equations (e.g. every row
    /// slower than its velocity threshold).
    JointWithoutEquations,
    /// `"validation_error_high"`: a validation's global relative error above
    /// [`IdentifyLimits::max_validation_error`].
    ValidationErrorHigh,
    /// `"validation_torque_zero"`: a joint's (or, with no joint, every joint's) held-out
    /// torque is all zero, so its relative error is undefined (reported as NaN).
    ValidationTorqueZero,
    /// `"validation_joint_without_equations"`: a joint has no held-out equations; its errors
    /// are NaN.
    ValidationJointWithoutEquations,
}

impl WarningCode {
    /// The stable name, e.g. `"ill_conditioned"`.
    pub fn as_str(self) -> &'static str {
        match self {
            WarningCode::IllConditioned => "ill_conditioned",
            WarningCode::FewSamplesPerParameter => "few_samples_per_parameter",
            WarningCode::PoorFit => "poor_fit",
            WarningCode::JointTorqueZero => "joint_torque_zero",
            WarningCode::JointTorqueConstant => "joint_torque_constant",
            WarningCode::JointWithoutEquations => "joint_without_equations",
            WarningCode::ValidationErrorHigh => "validation_error_high",
            WarningCode::ValidationTorqueZero => "validation_torque_zero",
            WarningCode::ValidationJointWithoutEquations => "validation_joint_without_equations",
        }
    }
}

/// A named warning: what is doubtful, with the number and the limit it crossed.
#[derive(Clone, Debug, PartialEq)]
pub struct IdentifyWarning {
    /// The kind.
    pub code: WarningCode,
    /// The joint (0-based) it concerns, if one.
    pub joint: Option<usize>,
    /// The value found (NaN where there is none, e.g. a zero torque).
    pub value: f64,
    /// The limit it crossed (NaN where there is none).
    pub limit: f64,
    /// In words, with what to do.
    pub message: String,
}

impl fmt::Display for IdentifyWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.code.as_str(), self.message)
    }
}

fn warning(
    code: WarningCode,
    joint: Option<usize>,
    value: f64,
    limit: f64,
    message: String,
) -> IdentifyWarning {
    IdentifyWarning {
        code,
        joint,
        value,
        limit,
        message,
    }
}

/// Refuses torques with nothing to identify from, and flags joints whose torque is zero or
/// constant. "Constant" is exact equality of every sample: a frozen or unconnected channel
/// repeats one value, while a live one has at least its noise.
pub(crate) fn check_torques(tau: &[Vec<f64>]) -> Result<Vec<IdentifyWarning>, IdentifyError> {
    let constant: Vec<Option<f64>> = tau
        .iter()
        .map(|joint| {
            let first = joint.first().copied().unwrap_or(0.0);
            joint.iter().all(|v| *v == first).then_some(first)
        })
        .collect();
    if constant.iter().all(|c| *c == Some(0.0)) {
        return Err(IdentifyError::Uninformative {
            what: "tau".into(),
            found: "0 at every sample of every joint".into(),
            expected: "measured joint torques (a log of zeros holds no dynamics to identify)"
                .into(),
        });
    }
    if constant.iter().all(Option::is_some) {
        return Err(IdentifyError::Uninformative {
            what: "tau".into(),
            found: format!(
                "constant on every joint ({:?})",
                constant.iter().map(|c| c.unwrap_or(0.0)).collect::<Vec<_>>()
            ),
            expected: "torques that change with the motion (a frozen or unconnected sensor repeats one value)".into(),
        });
    }
    Ok(constant
        .iter()
        .enumerate()
        .filter_map(|(j, c)| match c {
            Some(v) if *v == 0.0 => Some(warning(
                WarningCode::JointTorqueZero,
                Some(j),
                0.0,
                f64::NAN,
                format!(
                    "the torque of joint {} is 0 at every sample: its equations say the joint needs no torque, which biases every parameter it couples to (check the torque channel)",
                    j + 1
                ),
            )),
            Some(v) => Some(warning(
                WarningCode::JointTorqueConstant,
                Some(j),
                *v,
                f64::NAN,
                format!(
                    "the torque of joint {} is {v} at every sample: a frozen or unconnected channel (its equations bias every parameter it couples to)",
                    j + 1
                ),
            )),
            None => None,
        })
        .collect())
}

/// Refuses a non-finite estimate and flags a doubtful one: the condition number, the rows per
/// base parameter, the residual, joints without equations.
pub(crate) fn check_estimate(
    ols: &LeastSquaresEstimate,
    rows: usize,
    joint_rows: &[usize],
    limits: &IdentifyLimits,
) -> Result<Vec<IdentifyWarning>, IdentifyError> {
    let rank = ols.values.len();
    if let Some(i) = ols.values.iter().position(|v| !v.is_finite()) {
        return Err(IdentifyError::SolverFailed {
            problem: "least squares".into(),
            status: format!(
                "base parameter {} is {}, expected a finite value",
                i + 1,
                ols.values[i]
            ),
        });
    }
    for (what, value) in [
        ("relative residual", ols.relative_residual),
        ("condition number", ols.condition_number),
    ] {
        if !value.is_finite() {
            return Err(IdentifyError::SolverFailed {
                problem: "least squares".into(),
                status: format!("the {what} is {value}, expected a finite number"),
            });
        }
    }
    let mut warnings = Vec::new();
    if ols.condition_number > limits.max_condition {
        warnings.push(warning(
            WarningCode::IllConditioned,
            None,
            ols.condition_number,
            limits.max_condition,
            format!(
                "cond(W1) is {:.3e}, above the limit {:.3e}: the estimate amplifies torque errors by up to that factor (excite more, e.g. an optimised trajectory, or take more samples)",
                ols.condition_number, limits.max_condition
            ),
        ));
    }
    let per_parameter = rows as f64 / rank.max(1) as f64;
    if per_parameter < limits.min_rows_per_parameter {
        warnings.push(warning(
            WarningCode::FewSamplesPerParameter,
            None,
            per_parameter,
            limits.min_rows_per_parameter,
            format!(
                "{rows} equations for {rank} base parameters ({per_parameter:.1} per parameter), fewer than the limit {}: the estimate fits the noise (record longer)",
                limits.min_rows_per_parameter
            ),
        ));
    }
    if ols.relative_residual > limits.max_relative_residual {
        warnings.push(warning(
            WarningCode::PoorFit,
            None,
            ols.relative_residual,
            limits.max_relative_residual,
            format!(
                "the OLS relative residual is {:.3}, above the limit {}: the model explains little of the measured torque (wrong torque channels, units or model?)",
                ols.relative_residual, limits.max_relative_residual
            ),
        ));
    }
    for (j, r) in joint_rows.iter().enumerate() {
        if *r == 0 {
            warnings.push(warning(
                WarningCode::JointWithoutEquations,
                Some(j),
                0.0,
                f64::NAN,
                format!(
                    "joint {} has no equations after processing (its velocity threshold or the trimming removed every row): nothing constrains its torque",
                    j + 1
                ),
            ));
        }
    }
    Ok(warnings)
}

/// Flags a validation: joints without equations or with a zero reference (their relative
/// error is NaN, undefined), and a global relative error beyond the limit.
pub(crate) fn check_validation(
    joint_rows: &[usize],
    joint_reference_norm: &[f64],
    global_relative: f64,
    limit: f64,
) -> Vec<IdentifyWarning> {
    let mut warnings = Vec::new();
    for (j, (rows, t)) in joint_rows.iter().zip(joint_reference_norm).enumerate() {
        if *rows == 0 {
            warnings.push(warning(
                WarningCode::ValidationJointWithoutEquations,
                Some(j),
                0.0,
                f64::NAN,
                format!(
                    "joint {} has no held-out equations after processing: its errors are NaN",
                    j + 1
                ),
            ));
        } else if *t == 0.0 {
            warnings.push(warning(
                WarningCode::ValidationTorqueZero,
                Some(j),
                0.0,
                f64::NAN,
                format!(
                    "the held-out torque of joint {} is 0 at every equation: its relative error is undefined (NaN); its RMS error still holds",
                    j + 1
                ),
            ));
        }
    }
    if joint_reference_norm.iter().all(|t| *t == 0.0) {
        warnings.push(warning(
            WarningCode::ValidationTorqueZero,
            None,
            0.0,
            f64::NAN,
            "every held-out torque is 0: the global relative error is undefined (NaN); the RMS errors still hold".into(),
        ));
    } else if global_relative > limit {
        warnings.push(warning(
            WarningCode::ValidationErrorHigh,
            None,
            global_relative,
            limit,
            format!(
                "the held-out relative error is {:.1} %, above the limit {:.1} %: the model does not predict torques it was not fitted to",
                100.0 * global_relative,
                100.0 * limit
            ),
        ));
    }
    warnings
}
