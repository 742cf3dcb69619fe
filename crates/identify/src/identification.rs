//! The whole least-squares identification of one or several experiments: processing, compression, base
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
use crate::signal_processing::Processing;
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
/// estimates carry [`Identification::warnings`]. One experiment of
/// [`identify_experiments`].
pub fn identify<const N: usize>(
    model: &Model<f64, N>,
    layout: &ParameterLayout,
    record: &ExperimentRecord,
    options: &IdentificationOptions,
) -> Result<Identification, IdentifyError> {
    identify_experiments(model, layout, &[record], options)
}

/// Identifies from several experiments of the same arm at once: each is processed on its
/// own (filters, differences, borders and decimation never run across the boundary between
/// two records) and compressed as it is processed, then their equations are stacked (the
/// compressed factors merged). Every record's torques are checked first; an error names
/// the experiment (1-based) when there are several.
pub fn identify_experiments<const N: usize>(
    model: &Model<f64, N>,
    layout: &ParameterLayout,
    records: &[&ExperimentRecord],
    options: &IdentificationOptions,
) -> Result<Identification, IdentifyError> {
    options.limits.check()?;
    if records.is_empty() {
        return Err(IdentifyError::InvalidArgument {
            what: "experiments".into(),
            value: "none".into(),
            expected: "at least one experiment record".into(),
        });
    }
    let several = records.len() > 1;
    let name = |i: usize, e: IdentifyError| {
        if several { e.in_experiment(i + 1) } else { e }
    };
    let mut warnings = Vec::new();
    for (i, record) in records.iter().enumerate() {
        let tau = record
            .require_tau("identification")
            .map_err(|e| name(i, e))?;
        let found = check_torques(tau).map_err(|e| name(i, e))?;
        warnings.extend(found.into_iter().map(|mut w| {
            if several {
                w.message = format!("experiment {}: {}", i + 1, w.message);
            }
            w
        }));
    }
    let mut equations: Option<CompressedEquations> = None;
    for (i, record) in records.iter().enumerate() {
        let part = CompressedEquations::from_experiment(model, layout, record, &options.processing)
            .map_err(|e| name(i, e))?;
        match &mut equations {
            None => equations = Some(part),
            Some(all) => all.merge(&part)?,
        }
    }
    let equations = equations.expect("at least one experiment");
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
