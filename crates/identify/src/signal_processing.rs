//! From an experiment record to the equations `W p = τ`: zero-phase low-pass filtering of the
//! positions, central differences for velocities and accelerations, border trimming, `W` at
//! the full rate, the same anti-alias filter and decimation applied to `τ` and to every column
//! of `W` (parallel filtering), and per joint the removal of rows where `|q̇_j|` is below a
//! threshold, where the sign of Coulomb friction is ambiguous.

use std::ops::Range;

use faer::{Col, Mat};
use zerog_dynamics::Model;

use crate::decimation::Decimator;
use crate::equation_stream::{FilteredWindow, Signals};
use crate::error::{IdentifyError, require};
use crate::observation::{Motion, observation_matrix, thread_count};
use crate::parameter_layout::ParameterLayout;
use crate::record::ExperimentRecord;

/// The processing of one experiment.
///
/// Which signals each step uses:
/// - `position_filter` filters the positions `q` and, where the record has them, the
///   measured velocities `qd` and accelerations `qdd` alike (the filtered derivative of a
///   signal is the derivative of the filtered signal, so the three stay consistent);
/// - measured `qd` and `qdd` are always used where given; a missing `qd` is the central
///   difference of the (filtered) positions, a missing `qdd` that of the measured `qd` when
///   there is one, else the second difference of the positions; differences drop one
///   sample at each end;
/// - `border` drops samples at both ends (after the filter, before the equations);
/// - `decimation` filters every column of `W`, the torque and `qd` alike and keeps one sample
///   in `decimation`;
/// - `velocity_threshold` compares the (decimated) `|qd_j|` of each kept sample.
///
/// The torque `tau` is never filtered except by the decimation's anti-alias filter.
#[derive(Clone, Debug, PartialEq)]
pub struct Processing {
    /// Zero-phase Butterworth on the positions: `(order, cutoff (Hz))`; `None` for none.
    pub position_filter: Option<(usize, f64)>,
    /// Samples dropped at each end after the position filter, where its start-up transient
    /// lives (central differences drop one more).
    pub border: usize,
    /// Keep one sample in `decimation`, after the anti-alias filter (1 = keep all).
    pub decimation: usize,
    /// Order of the anti-alias Butterworth.
    pub decimation_filter_order: usize,
    /// Per joint, rows where the (decimated) `|q̇_j|` is below this are removed from joint
    /// `j`'s equations; `None` keeps every row.
    pub velocity_threshold: Option<Vec<f64>>,
    /// How far a stamp may stray from the uniform grid `t₀ + k·T`, as a fraction of the
    /// period `T`, for the record to count as uniformly sampled (filters need it); the stamps'
    /// own float resolution (4 ulps of the largest stamp) is allowed on top, for epoch clocks.
    pub uniform_tolerance: f64,
}

impl Default for Processing {
    /// No filtering, no decimation, no row removal: for clean (simulated) data with measured
    /// or exact derivatives.
    fn default() -> Self {
        Self {
            position_filter: None,
            border: 0,
            decimation: 1,
            decimation_filter_order: 8,
            velocity_threshold: None,
            uniform_tolerance: 1e-6,
        }
    }
}

impl Processing {
    /// The processing of a held-out validation that does not depend on the training's
    /// choices: the measured torque at every sample, with the position filter (and its
    /// `border`) kept only because derivatives of positions need it; no decimation, no
    /// row removal. Without a position filter, no border either.
    pub fn for_validation(&self) -> Processing {
        Processing {
            position_filter: self.position_filter,
            border: if self.position_filter.is_some() {
                self.border
            } else {
                0
            },
            decimation: 1,
            decimation_filter_order: self.decimation_filter_order,
            velocity_threshold: None,
            uniform_tolerance: self.uniform_tolerance,
        }
    }
}

/// The stacked equations `W p ≈ τ`, rows grouped by joint.
#[derive(Clone, Debug)]
pub struct IdentificationData {
    /// The observation matrix.
    pub w: Mat<f64>,
    /// The torques, in the row order of `w`.
    pub tau: Col<f64>,
    /// The rows of each joint's equations.
    pub joint_rows: Vec<Range<usize>>,
    /// What the columns are.
    pub layout: ParameterLayout,
}

impl IdentificationData {
    /// Checks shapes and builds (e.g. from a `W` made elsewhere).
    pub fn new(
        w: Mat<f64>,
        tau: Col<f64>,
        joint_rows: Vec<Range<usize>>,
        layout: ParameterLayout,
    ) -> Result<Self, IdentifyError> {
        if w.ncols() != layout.count() {
            return Err(IdentifyError::LengthMismatch {
                what: "columns of W".into(),
                expected: layout.count(),
                found: w.ncols(),
            });
        }
        if tau.nrows() != w.nrows() {
            return Err(IdentifyError::LengthMismatch {
                what: "tau (rows of W)".into(),
                expected: w.nrows(),
                found: tau.nrows(),
            });
        }
        let mut next = 0;
        for (j, r) in joint_rows.iter().enumerate() {
            if r.start != next {
                return Err(IdentifyError::InvalidArgument {
                    what: format!("rows of joint {}", j + 1),
                    value: format!("{r:?}"),
                    expected: format!("a range starting at {next}"),
                });
            }
            next = r.end;
        }
        if next != w.nrows() {
            return Err(IdentifyError::LengthMismatch {
                what: "joint row ranges (rows covered)".into(),
                expected: w.nrows(),
                found: next,
            });
        }
        Ok(Self {
            w,
            tau,
            joint_rows,
            layout,
        })
    }

    /// The number of equations.
    pub fn rows(&self) -> usize {
        self.w.nrows()
    }
}

/// Runs the processing of `processing` on `record` (which must hold torques).
pub fn process_experiment<const N: usize>(
    model: &Model<f64, N>,
    layout: &ParameterLayout,
    record: &ExperimentRecord,
    processing: &Processing,
) -> Result<IdentificationData, IdentifyError> {
    let signals = Signals::new::<N>(record, processing)?;
    // W at the full rate, its decimated copy and the stacked equations (each 1/decimation of
    // it), before any is built.
    let cols = layout.count();
    let full = record.len().saturating_mul(N).saturating_mul(cols);
    let peak = crate::memory::f64_bytes(
        full.saturating_add(2 * (full / processing.decimation.max(1))),
        &|| format!("identification of {} samples", record.len()),
    )?;
    crate::memory::require_bytes(peak, &|| {
        format!(
            "identification of {} samples (the observation matrix W of {} x {cols} at the full rate, its decimated copy and the stacked equations; slice the experiment into shorter ones)",
            record.len(),
            N * record.len()
        )
    })?;
    let rate = signals.rate;
    let keep = signals.keep.clone();
    let mut motion = [Vec::new(), Vec::new(), Vec::new()];
    signals.motion(keep.clone(), &mut motion, &mut FilteredWindow::default());
    let [q, qd, qdd] = motion;
    let tau: Vec<Vec<f64>> = signals
        .tau()
        .iter()
        .map(|c| c[keep.clone()].to_vec())
        .collect();
    let w = observation_matrix(
        model,
        layout,
        Motion {
            q: &q,
            qd: &qd,
            qdd: &qdd,
        },
    )?;
    let decimator = Decimator::new(
        processing.decimation,
        rate,
        processing.decimation_filter_order,
    )?;
    let joint_blocks = decimate_blocks(&w, &tau, &qd, &decimator);
    let data = remove_slow_rows(joint_blocks, processing.velocity_threshold.as_deref(), N)?;
    IdentificationData::new(data.0, data.1, data.2, layout.clone())
}

/// One joint's equations after decimation: `W` block columns, `τ` and `q̇_j`, decimated.
struct JointBlock {
    columns: Vec<Vec<f64>>,
    tau: Vec<f64>,
    speed: Vec<f64>,
}

/// Decimates, per joint block, every column of `W`, the torque and the joint velocity, the
/// columns shared out among threads.
fn decimate_blocks(
    w: &Mat<f64>,
    tau: &[Vec<f64>],
    qd: &[Vec<f64>],
    decimator: &Decimator,
) -> Vec<JointBlock> {
    let n = tau.len();
    let m = tau[0].len();
    let cols = w.ncols();
    // Task t < n·cols is column t % cols of joint t / cols; then τ_j and q̇_j.
    let tasks = n * cols + 2 * n;
    let signal = |t: usize| -> &[f64] {
        if t < n * cols {
            let (j, c) = (t / cols, t % cols);
            &w.col_as_slice(c)[j * m..(j + 1) * m]
        } else if t < n * cols + n {
            &tau[t - n * cols]
        } else {
            &qd[t - n * cols - n]
        }
    };
    let threads = thread_count(tasks * m, 1 << 16);
    let mut out: Vec<Vec<f64>> = vec![Vec::new(); tasks];
    std::thread::scope(|scope| {
        let chunk = tasks.div_ceil(threads);
        for (i, slot) in out.chunks_mut(chunk).enumerate() {
            let signal = &signal;
            scope.spawn(move || {
                for (k, s) in slot.iter_mut().enumerate() {
                    *s = decimator.apply(signal(i * chunk + k));
                }
            });
        }
    });
    let mut speeds = out.split_off(n * cols + n);
    let mut taus = out.split_off(n * cols);
    let mut blocks: Vec<JointBlock> = Vec::with_capacity(n);
    for j in (0..n).rev() {
        blocks.push(JointBlock {
            columns: out.split_off(j * cols),
            tau: taus.pop().unwrap_or_default(),
            speed: speeds.pop().unwrap_or_default(),
        });
    }
    blocks.reverse();
    blocks
}

/// `W`, `τ` and the rows of each joint.
type StackedEquations = (Mat<f64>, Col<f64>, Vec<Range<usize>>);

/// Drops the rows of joint `j` where `|q̇_j| < threshold[j]` and stacks the blocks.
fn remove_slow_rows(
    blocks: Vec<JointBlock>,
    threshold: Option<&[f64]>,
    dof: usize,
) -> Result<StackedEquations, IdentifyError> {
    if let Some(t) = threshold
        && t.len() != dof
    {
        return Err(IdentifyError::LengthMismatch {
            what: "velocity thresholds".into(),
            expected: dof,
            found: t.len(),
        });
    }
    let kept: Vec<Vec<usize>> = blocks
        .iter()
        .enumerate()
        .map(|(j, b)| {
            (0..b.tau.len())
                .filter(|&k| threshold.is_none_or(|t| b.speed[k].abs() >= t[j]))
                .collect()
        })
        .collect();
    let rows: usize = kept.iter().map(Vec::len).sum();
    let cols = blocks.first().map_or(0, |b| b.columns.len());
    let mut w = crate::memory::zeros(rows, cols, &|| {
        format!("stacked equations ({rows} x {cols})")
    })?;
    let mut tau = Col::<f64>::zeros(rows);
    let mut ranges = Vec::with_capacity(dof);
    let mut start = 0;
    for (b, keep) in blocks.iter().zip(&kept) {
        for c in 0..cols {
            let dst = &mut w.col_as_slice_mut(c)[start..start + keep.len()];
            for (d, &k) in dst.iter_mut().zip(keep) {
                *d = b.columns[c][k];
            }
        }
        for (i, &k) in keep.iter().enumerate() {
            tau[start + i] = b.tau[k];
        }
        ranges.push(start..start + keep.len());
        start += keep.len();
    }
    Ok((w, tau, ranges))
}

/// Checks the processing options that do not depend on the record.
pub(crate) fn check_processing(processing: &Processing) -> Result<(), IdentifyError> {
    require(
        processing.decimation >= 1,
        "decimation factor",
        processing.decimation,
        "at least 1",
    )?;
    require(
        processing.uniform_tolerance.is_finite() && processing.uniform_tolerance >= 0.0,
        "uniform sampling tolerance",
        processing.uniform_tolerance,
        "finite and non-negative (a fraction of the period)",
    )?;
    if let Some(t) = &processing.velocity_threshold {
        require(
            t.iter().all(|v| v.is_finite() && *v >= 0.0),
            "velocity thresholds",
            format!("{t:?}"),
            "finite and non-negative",
        )?;
    }
    Ok(())
}
