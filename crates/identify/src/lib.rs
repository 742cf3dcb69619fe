//! # zerog-identify
//!
//! Identification of a serial arm's dynamic parameters (section 2 of the paper, with the errata
//! of docs/ARCHITECTURE.md): experiment records and their signal processing, the observation matrix `W`,
//! base parameters by column-pivoted QR, least-squares and physically consistent estimates,
//! validation metrics and optimised excitation trajectories.
//!
//! The path of an experiment:
//!
//! 1. [`ExperimentRecord`] (from CSV, checked: lengths, finite values, increasing time), mapped
//!    from motor to joint side by a [`Transmission`] (torque constants, gear ratios, coupled
//!    wrists) and put on a uniform clock (a jittered or gappy log resampled), both said once
//!    in [`ExperimentOptions`];
//! 2. [`process_experiment`]: zero-phase [`ButterworthLowPass`] on the positions, central
//!    differences, border trimming, `W` ([`observation_matrix`], in parallel), the same
//!    [`Decimator`] on `τ` and every column of `W`, per-joint removal of slow rows;
//! 3. [`CompressedEquations`]: `W` reduced by QR to a few `(n+1)²` blocks (or built that way
//!    straight from the samples, [`CompressedEquations::from_motion`]);
//! 4. [`BaseParameters`] (rank by a relative tolerance on a column-pivoted QR, `K = R1⁻¹R2`,
//!    expressions such as `"Izz1 + 1.0*Ia1 + 1.0*Iyy2"`), then [`ordinary_least_squares`],
//!    [`weighted_least_squares`] with `%σ`, or [`physically_consistent_estimate`], which
//!    returns a feasible `Model` for the controllers;
//! 5. [`prediction_errors`] on held-out data and [`physical_consistency`].
//!
//! [`identify`] runs 2–4 and checks that the experiment excites every structural base
//! parameter. [`design_excitation`] optimises the Fourier trajectory of equation (10).
//! The columns are 13 per link in the order of docs/ARCHITECTURE.md ("Conventions"), then the optional [`DriveTerms`]
//! (torque offsets, coupled drives), described by a [`ParameterLayout`].
//!
//! ```
//! use zerog_dynamics::Model;
//! use zerog_identify::{
//!     DriveTerms, FourierTrajectory, IdentificationOptions, ParameterLayout,
//!     SimulationOptions, identify, simulate_experiment,
//! };
//!
//! let model = Model::<f64, 6>::default_robot();
//! let trajectory = FourierTrajectory {
//!     fundamental: 0.6,
//!     a: vec![vec![0.3, -0.1, 0.05]; 6],
//!     b: vec![vec![-0.2, 0.1, 0.08]; 6],
//!     offset: vec![0.1, -0.6, 0.7, 0.2, -0.3, 0.4],
//! };
//! let record = simulate_experiment(&model, &trajectory, &SimulationOptions::default())?;
//! let layout = ParameterLayout::new(6, DriveTerms::none())?;
//! let options = IdentificationOptions { check_excitation: false, ..Default::default() };
//! let id = identify(&model, &layout, &record, &options)?;
//! for (expression, value) in id.base.expressions().iter().zip(&id.ols.values).take(3) {
//!     println!("{expression} = {value:.4}");
//! }
//! # Ok::<(), zerog_identify::IdentifyError>(())
//! ```
#![warn(missing_docs)]

mod base_parameters;
mod butterworth;
mod compression;
mod conditioning;
mod csv_table;
mod data_checks;
mod decimation;
mod differentiate;
mod drive_terms;
mod equation_stream;
mod error;
mod excitation_design;
mod experiment_options;
mod fourier_trajectory;
mod identification;
mod least_squares;
mod memory;
mod observation;
mod parameter_layout;
mod physically_consistent;
mod prediction;
mod random;
mod record;
mod resampling;
mod run_record;
mod signal_processing;
mod simulated_experiment;
mod structural;
mod transmission;
mod validation;

pub use base_parameters::{BaseParameterOptions, BaseParameters, ColumnChoice};
pub use butterworth::ButterworthLowPass;
pub use compression::CompressedEquations;
pub use conditioning::{condition_number, normalised_condition_number};
pub use csv_table::{CsvColumn, CsvTable};
pub use data_checks::{IdentifyLimits, IdentifyWarning, WarningCode};
pub use decimation::Decimator;
pub use differentiate::central_differences;
pub use drive_terms::{CoupledDrive, DriveColumn, DriveTerms};
pub use error::IdentifyError;
pub use excitation_design::{
    ConditionObjective, ExcitationDesign, ExcitationLimits, ExcitationOptions,
    ExcitationParametrisation, ExcitationProgress, ExcitationSolverSettings, FUNDAMENTAL_RANGE,
    design_excitation, design_excitation_with_control, design_excitation_with_progress,
    limit_violation, random_feasible_coefficients,
};
pub use experiment_options::ExperimentOptions;
pub use fourier_trajectory::{Derivative, FourierTrajectory, basis};
pub use identification::{Identification, IdentificationOptions, identify, identify_experiments};
pub use least_squares::{LeastSquaresEstimate, ordinary_least_squares, weighted_least_squares};
pub use observation::{Motion, observation_matrix, stacked_torques};
pub use parameter_layout::{ParameterClass, ParameterLayout};
pub use physically_consistent::{
    ConsistentEstimate, ConsistentOptions, SolverStatus, physically_consistent_estimate,
};
pub use prediction::{JointPrediction, predict_torques};
pub use random::SplitMix64;
pub use record::{ClockDeviation, CsvColumns, ExperimentRecord, uniform_time};
pub use resampling::{ClockHandling, ClockReport, ResampleOptions};
pub use signal_processing::{IdentificationData, Processing, process_experiment};
pub use simulated_experiment::{SimulationOptions, simulate_experiment};
pub use structural::{random_motion, structural_base_parameters};
pub use transmission::{PositionSide, Transmission};
pub use validation::{
    ConsistencyReport, PredictionErrors, physical_consistency, prediction_errors,
    prediction_errors_within, validate_experiments,
};

/// Re-exported so users name the same matrix types.
pub use faer;
