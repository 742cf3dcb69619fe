//! Validation of an identified model: torque prediction errors on held-out data (per joint RMS,
//! per joint relative error `‖e_j‖/‖τ_j‖`, global relative error), and physical consistency
//! (each body's pseudo-inertia eigenvalues, non-negative drive parameters, and the mass matrix
//! positive definite on random configurations).

use zerog_dynamics::nalgebra::{SVector, SymmetricEigen};
use zerog_dynamics::{Model, mass_matrix};

use crate::data_checks::{IdentifyLimits, IdentifyWarning, check_validation};
use crate::equation_stream::{ChunkSink, Signals, stream_equations};
use crate::error::IdentifyError;
use crate::parameter_layout::ParameterLayout;
use crate::prediction::predicted_torque;
use crate::random::SplitMix64;
use crate::record::ExperimentRecord;
use crate::signal_processing::{IdentificationData, Processing};

/// Torque prediction errors.
#[derive(Clone, Debug, PartialEq)]
pub struct PredictionErrors {
    /// Per joint, RMS of `τ − W x` [N m] (NaN for a joint without equations).
    pub joint_rms: Vec<f64>,
    /// Per joint, `‖e_j‖ / ‖τ_j‖`: NaN, undefined, where `τ_j` is all zero or absent.
    pub joint_relative: Vec<f64>,
    /// `‖e‖ / ‖τ‖` over all joints: NaN when every torque is zero.
    pub global_relative: f64,
    /// Named warnings: NaN entries above, a global error beyond
    /// [`IdentifyLimits::max_validation_error`].
    pub warnings: Vec<IdentifyWarning>,
}

/// Errors of the torques predicted by the full parameter vector `x` (standard and drive
/// parameters; a base estimate through [`crate::BaseParameters::full_vector`]) on `data`,
/// typically a held-out experiment processed like the identification one; warnings against
/// the default [`IdentifyLimits`].
pub fn prediction_errors(data: &IdentificationData, x: &[f64]) -> PredictionErrors {
    prediction_errors_within(data, x, &IdentifyLimits::default())
}

/// [`prediction_errors`] with the warnings against `limits`.
pub fn prediction_errors_within(
    data: &IdentificationData,
    x: &[f64],
    limits: &IdentifyLimits,
) -> PredictionErrors {
    let mut predicted = vec![0.0; data.rows()];
    for (c, xc) in x.iter().enumerate() {
        if *xc != 0.0 {
            for (p, w) in predicted.iter_mut().zip(data.w.col_as_slice(c)) {
                *p += w * xc;
            }
        }
    }
    let (mut e2, mut t2) = (Vec::new(), Vec::new());
    for rows in &data.joint_rows {
        let (mut e, mut t) = (0.0, 0.0);
        for i in rows.clone() {
            e += (data.tau[i] - predicted[i]).powi(2);
            t += data.tau[i].powi(2);
        }
        e2.push(e);
        t2.push(t);
    }
    let rows: Vec<usize> = data.joint_rows.iter().map(|r| r.len()).collect();
    errors_from_sums(&e2, &t2, &rows, limits)
}

/// The errors from per joint `Σe²`, `Στ²` and row counts.
fn errors_from_sums(
    e2: &[f64],
    t2: &[f64],
    rows: &[usize],
    limits: &IdentifyLimits,
) -> PredictionErrors {
    // A relative error against a zero reference is undefined, not 0: NaN, with a warning.
    let joint_rms = e2
        .iter()
        .zip(rows)
        .map(|(e, m)| {
            if *m == 0 {
                f64::NAN
            } else {
                (e / *m as f64).sqrt()
            }
        })
        .collect();
    let joint_relative = e2
        .iter()
        .zip(t2)
        .map(|(e, t)| if *t > 0.0 { (e / t).sqrt() } else { f64::NAN })
        .collect();
    let reference: Vec<f64> = t2.iter().map(|t| t.sqrt()).collect();
    let (total_e, total_t) = (e2.iter().sum::<f64>(), t2.iter().sum::<f64>());
    let global_relative = if total_t > 0.0 {
        (total_e / total_t).sqrt()
    } else {
        f64::NAN
    };
    PredictionErrors {
        warnings: check_validation(
            rows,
            &reference,
            global_relative,
            limits.max_validation_error,
        ),
        joint_rms,
        joint_relative,
        global_relative,
    }
}

/// Errors of the torques predicted by the full parameter vector `x` on held-out
/// `records` taken together (their squared errors and torques summed per joint), each
/// processed on its own by `processing`, streamed in chunks (no `W` in memory). For the
/// measured torque at every sample, whatever the training's decimation and row removal,
/// pass [`Processing::for_validation`] of the training processing; the training processing
/// itself gives the errors on the equations the estimate was fitted to (fewer, slower rows
/// removed, decimated), which move with those options.
pub fn validate_experiments<const N: usize>(
    model: &Model<f64, N>,
    layout: &ParameterLayout,
    records: &[&ExperimentRecord],
    processing: &Processing,
    x: &[f64],
    limits: &IdentifyLimits,
) -> Result<PredictionErrors, IdentifyError> {
    limits.check()?;
    if x.len() != layout.count() {
        return Err(IdentifyError::LengthMismatch {
            what: "parameter vector for validation".into(),
            expected: layout.count(),
            found: x.len(),
        });
    }
    if records.is_empty() {
        return Err(IdentifyError::InvalidArgument {
            what: "held-out experiments".into(),
            value: "none".into(),
            expected: "at least one experiment record".into(),
        });
    }
    let columns: Vec<Vec<f64>> = (0..N)
        .map(|j| layout.row_columns(j).iter().map(|&c| x[c]).collect())
        .collect();
    let (mut e2, mut t2, mut rows) = (vec![0.0; N], vec![0.0; N], vec![0; N]);
    for (i, record) in records.iter().enumerate() {
        let name = |e: IdentifyError| {
            if records.len() > 1 {
                e.in_experiment(i + 1)
            } else {
                e
            }
        };
        let signals = Signals::new::<N>(record, processing).map_err(name)?;
        let make = || ErrorSums {
            x: &columns,
            e2: vec![0.0; N],
            t2: vec![0.0; N],
            rows: vec![0; N],
        };
        for sums in stream_equations(model, layout, &signals, processing, &make).map_err(name)? {
            for j in 0..N {
                e2[j] += sums.e2[j];
                t2[j] += sums.t2[j];
                rows[j] += sums.rows[j];
            }
        }
    }
    Ok(errors_from_sums(&e2, &t2, &rows, limits))
}

/// Per joint sums of squared prediction errors and torques over the streamed chunks.
struct ErrorSums<'a> {
    /// Per joint, the parameters of its row's columns.
    x: &'a [Vec<f64>],
    e2: Vec<f64>,
    t2: Vec<f64>,
    rows: Vec<usize>,
}

impl ChunkSink for ErrorSums<'_> {
    fn absorb(&mut self, joint: usize, equations: faer::MatRef<'_, f64>) {
        let x = &self.x[joint];
        let tau = equations.col(x.len());
        for i in 0..equations.nrows() {
            let predicted = predicted_torque(equations, i, x);
            self.e2[joint] += (tau[i] - predicted).powi(2);
            self.t2[joint] += tau[i].powi(2);
        }
        self.rows[joint] += equations.nrows();
    }
}

/// The physical consistency of a model.
#[derive(Clone, Debug, PartialEq)]
pub struct ConsistencyReport {
    /// Per body, the eigenvalues of its 4×4 pseudo-inertia, ascending (all ≥ 0 when the body
    /// is a real mass distribution).
    pub pseudo_inertia_eigenvalues: Vec<[f64; 4]>,
    /// Joints (0-based) with a negative armature or friction coefficient.
    pub negative_drive: Vec<usize>,
    /// The smallest eigenvalue of `M(q)` over the configurations tried.
    pub smallest_mass_matrix_eigenvalue: f64,
    /// How many configurations were tried.
    pub configurations: usize,
}

impl ConsistencyReport {
    /// `true` when every pseudo-inertia is PSD within `tolerance` (relative to its largest
    /// eigenvalue), no drive parameter is negative and `M(q)` was positive definite everywhere.
    pub fn is_consistent(&self, tolerance: f64) -> bool {
        self.pseudo_inertia_eigenvalues
            .iter()
            .all(|e| e[0] >= -tolerance * e[3].abs())
            && self.negative_drive.is_empty()
            && self.smallest_mass_matrix_eigenvalue > 0.0
    }
}

/// Checks `model`: pseudo-inertias, drives, and `M(q)` on `configurations` random
/// configurations within the joint limits (±π where unbounded).
pub fn physical_consistency<const N: usize>(
    model: &Model<f64, N>,
    configurations: usize,
    seed: u64,
) -> ConsistencyReport {
    let pseudo_inertia_eigenvalues = model
        .joints()
        .iter()
        .map(|j| {
            let mut e: Vec<f64> = SymmetricEigen::new(j.body.pseudo_inertia())
                .eigenvalues
                .iter()
                .copied()
                .collect();
            e.sort_by(f64::total_cmp);
            [e[0], e[1], e[2], e[3]]
        })
        .collect();
    let negative_drive = (0..N)
        .filter(|&i| {
            let d = &model.joint(i).drive;
            d.armature < 0.0 || d.coulomb < 0.0 || d.viscous < 0.0
        })
        .collect();
    let mut rng = SplitMix64::new(seed);
    let mut smallest = f64::INFINITY;
    for _ in 0..configurations {
        let q = SVector::<f64, N>::from_fn(|i, _| {
            let l = &model.joint(i).limits;
            let pi = std::f64::consts::PI;
            let low = if l.lower.is_finite() { l.lower } else { -pi };
            let high = if l.upper.is_finite() { l.upper } else { pi };
            rng.uniform(low, high)
        });
        let m = mass_matrix(model, &q);
        let m = faer::Mat::from_fn(N, N, |i, j| m[(i, j)]);
        let e = m
            .self_adjoint_eigenvalues(faer::Side::Lower)
            .map_or(f64::NAN, |e| {
                e.iter().copied().fold(f64::INFINITY, f64::min)
            });
        smallest = smallest.min(e);
    }
    ConsistencyReport {
        pseudo_inertia_eigenvalues,
        negative_drive,
        smallest_mass_matrix_eigenvalue: smallest,
        configurations,
    }
}
