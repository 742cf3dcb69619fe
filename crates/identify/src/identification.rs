//! The whole least-squares identification of one experiment: processing, compression, base
//! parameters, a check that the experiment excites every structural base parameter, OLS and
//! (for noisy data) WLS.

use zerog_dynamics::Model;

use crate::base_parameters::{BaseParameterOptions, BaseParameters};
use crate::compression::CompressedEquations;
use crate::data_checks::{IdentifyLimits, IdentifyWarning, check_estimate, check_torques};
use crate::error::IdentifyError;
use crate::least_squares::{LeastSquaresEstimate, ordinary_least_squares, weighted_least_squares};
use crate::parameter_layout::ParameterLayout;
use crate::record::ExperimentRecord;
use crate::signal_processing::{Processing, process_experiment};
use crate::structural::structural_base_parameters;

/// Options of [`identify`].
#[derive(Clone, Debug, PartialEq)]
pub struct IdentificationOptions {
    /// Signal processing of the record.
    pub processing: Processing,
    /// Rank tolerance and column choice.
    pub base: BaseParameterOptions,
    /// Compare the experiment's rank with the structural one (from random states) and fail
    /// with [`IdentifyError::RankDeficient`] if it falls short.
    pub check_excitation: bool,
    /// The limits behind [`Identification::warnings`].
    pub limits: IdentifyLimits,
}

impl Default for IdentificationOptions {
    fn default() -> Self {
        Self {
            processing: Processing::default(),
            base: BaseParameterOptions::default(),
            check_excitation: true,
            limits: IdentifyLimits::default(),
        }
    }
}

/// The result of [`identify`].
#[derive(Clone, Debug)]
pub struct Identification {
    /// The compressed equations (for further estimates, e.g. physically consistent).
    pub equations: CompressedEquations,
    /// The base parameters of the experiment.
    pub base: BaseParameters,
    /// Ordinary least squares.
    pub ols: LeastSquaresEstimate,
    /// Weighted least squares, when every joint's OLS residual is non-zero.
    pub wls: Option<LeastSquaresEstimate>,
    /// What is doubtful about the data or the estimate (empty when nothing is): each named,
    /// with its value and limit ([`IdentificationOptions::limits`]).
    pub warnings: Vec<IdentifyWarning>,
}

/// Identifies the base parameters of `model`'s arm from `record`. Torques with nothing to
/// identify from (all zero, all constant) are refused before processing; doubtful data or
/// estimates carry [`Identification::warnings`].
pub fn identify<const N: usize>(
    model: &Model<f64, N>,
    layout: &ParameterLayout,
    record: &ExperimentRecord,
    options: &IdentificationOptions,
) -> Result<Identification, IdentifyError> {
    options.limits.check()?;
    let mut warnings = check_torques(record.require_tau("identification")?)?;
    let data = process_experiment(model, layout, record, &options.processing)?;
    let equations = CompressedEquations::new(&data);
    let n = layout.count();
    let combined = equations.combined(None);
    let base = BaseParameters::new(combined.as_ref().subcols(0, n), layout, options.base)?;
    if options.check_excitation {
        // Twice as many random states as columns excite every structural combination.
        let structural =
            structural_base_parameters(model, layout, 2 * n.div_ceil(N) + 50, 1, options.base)?;
        if equations.rows() <= structural.rank() {
            return Err(IdentifyError::TooFewSamples {
                what: "identification (equations after processing)".into(),
                needed: structural.rank() + 1,
                found: equations.rows(),
            });
        }
        if base.rank() < structural.rank() {
            return Err(IdentifyError::RankDeficient {
                what: "identification experiment".into(),
                rank: base.rank(),
                needed: structural.rank(),
            });
        }
    }
    let ols = ordinary_least_squares(&equations, &base)?;
    warnings.extend(check_estimate(
        &ols,
        equations.rows(),
        equations.joint_rows(),
        &options.limits,
    )?);
    let wls = if ols.joint_residual_rms.iter().all(|r| *r > 0.0) {
        Some(weighted_least_squares(&equations, &base)?)
    } else {
        None
    };
    Ok(Identification {
        equations,
        base,
        ols,
        wls,
        warnings,
    })
}
