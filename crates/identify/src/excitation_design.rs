//! Optimised excitation (equations 10–17, corrected): the Fourier coefficients that minimise
//! the condition number of the base regressor `W1` on a time grid, subject to position,
//! velocity and acceleration limits on that grid and the boundary conditions at `t = 0`.
//!
//! The boundary conditions (15)–(17) are linear equalities; they are eliminated exactly by
//! solving them for `a_i1`, `b_i1` and `q_i0`, so they hold to rounding at every iterate and
//! the free variables are `z_i = [a_i2 … a_iL, b_i2 … b_iL]`. The limits are then linear
//! inequalities in `z`. The objective `ln cond(W1(z))` is minimised by sequential convex
//! programming: at each iterate a clarabel QP `min gᵀd + ½dᵀBd` over the step `d`, subject to
//! every grid limit at `z + d` and a bound `‖d‖∞ ≤ Δ`, with the gradient `g` by central
//! differences and `B` a damped BFGS model of the curvature, then a backtracking line search
//! along `d` (every point of the segment is feasible, the limits being convex). Every iterate
//! satisfies the limits on the grid; the grid limits are tightened by a margin, and the result
//! is checked on a grid ten times finer.

use std::ops::ControlFlow;
use std::time::Instant;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus};
use faer::Mat;
use zerog_dynamics::Model;

use crate::base_parameters::BaseParameters;
use crate::compression::triangular_factor;
use crate::conditioning::{condition_number, normalised_condition_number, singular_values};
use crate::error::{IdentifyError, require};
use crate::fourier_trajectory::{Derivative, FourierTrajectory, basis};
use crate::observation::{Motion, observation_matrix};
use crate::parameter_layout::ParameterLayout;
use crate::random::SplitMix64;

/// Limits of an excitation trajectory, per joint.
#[derive(Clone, Debug, PartialEq)]
pub struct ExcitationLimits {
    /// `(lower, upper)` position (rad).
    pub position: Vec<(f64, f64)>,
    /// `|q̇| ≤` [rad/s].
    pub velocity: Vec<f64>,
    /// `|q̈| ≤` [rad/s²].
    pub acceleration: Vec<f64>,
    /// `q(0)` (rad) (equation 15 has 0).
    pub start: Vec<f64>,
}

impl ExcitationLimits {
    /// The limits of the paper (after equation 17) for a 6-joint arm, starting at zero:
    /// `q_max = [153, 24, 40, 153, 90, 180]°`, `v_max = [296, 240, 310, 355, 267, 500]°/s`,
    /// `a_max = [1800, 1500, 1800, 1800, 1300, 3000]°/s²`.
    pub fn paper() -> Self {
        let rad = std::f64::consts::PI / 180.0;
        let q = [153.0, 24.0, 40.0, 153.0, 90.0, 180.0];
        Self {
            position: q.iter().map(|v| (-v * rad, v * rad)).collect(),
            velocity: [296.0, 240.0, 310.0, 355.0, 267.0, 500.0]
                .iter()
                .map(|v| v * rad)
                .collect(),
            acceleration: [1800.0, 1500.0, 1800.0, 1800.0, 1300.0, 3000.0]
                .iter()
                .map(|v| v * rad)
                .collect(),
            start: vec![0.0; 6],
        }
    }

    /// The URDF's position and velocity limits of `model`, with the given accelerations,
    /// starting in the middle of each range.
    pub fn from_model<const N: usize>(
        model: &Model<f64, N>,
        acceleration: &[f64],
    ) -> Result<Self, IdentifyError> {
        let mut limits = Self {
            position: Vec::new(),
            velocity: Vec::new(),
            acceleration: acceleration.to_vec(),
            start: Vec::new(),
        };
        for (i, j) in model.joints().iter().enumerate() {
            let l = &j.limits;
            let velocity = l.velocity.ok_or_else(|| IdentifyError::InfeasibleLimits {
                joint: i,
                reason: "the model has no velocity limit".into(),
            })?;
            limits.position.push((l.lower, l.upper));
            limits.velocity.push(velocity);
            let mid = if l.lower.is_finite() && l.upper.is_finite() {
                0.5 * (l.lower + l.upper)
            } else {
                0.0
            };
            limits.start.push(mid);
        }
        Ok(limits)
    }

    fn dof(&self) -> usize {
        self.start.len()
    }

    fn check(&self, margin: f64) -> Result<(), IdentifyError> {
        let n = self.dof();
        for (what, len) in [
            ("position limits", self.position.len()),
            ("velocity limits", self.velocity.len()),
            ("acceleration limits", self.acceleration.len()),
        ] {
            if len != n {
                return Err(IdentifyError::LengthMismatch {
                    what: what.into(),
                    expected: n,
                    found: len,
                });
            }
        }
        for i in 0..n {
            let (low, high) = self.position[i];
            let shrink = margin * (high - low).abs() * 0.5;
            let reason = if low.is_nan() || high.is_nan() || low >= high {
                Some(format!("position range [{low}, {high}] is empty"))
            } else if !(self.start[i] > low + shrink && self.start[i] < high - shrink) {
                Some(format!(
                    "start {} is not inside [{low}, {high}] with the {:.0} % margin",
                    self.start[i],
                    margin * 100.0
                ))
            } else if self.velocity[i].is_nan() || self.velocity[i] <= 0.0 {
                Some(format!(
                    "velocity limit {} is not positive",
                    self.velocity[i]
                ))
            } else if self.acceleration[i].is_nan() || self.acceleration[i] <= 0.0 {
                Some(format!(
                    "acceleration limit {} is not positive",
                    self.acceleration[i]
                ))
            } else {
                None
            };
            if let Some(reason) = reason {
                return Err(IdentifyError::InfeasibleLimits { joint: i, reason });
            }
        }
        Ok(())
    }
}

/// Which condition number is minimised (both are always reported).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ConditionObjective {
    /// `cond(W1)` as it is (equation 11).
    Raw,
    /// `cond(W1)` with unit-norm columns (insensitive to the parameters' units).
    Normalised,
}

/// Options of [`design_excitation`]: the problem (the trajectory's form, the grid, the
/// objective) and the optimiser's budget; the optimiser's tolerances are in
/// [`ExcitationSolverSettings`].
#[derive(Clone, Debug, PartialEq)]
pub struct ExcitationOptions {
    /// `w_f` [rad/s]; the paper uses 0.05.
    pub fundamental: f64,
    /// Harmonics per joint (default 5).
    pub harmonics: usize,
    /// Grid points over one period for the objective and the limits.
    pub grid_points: usize,
    /// The grid limits are tightened by this fraction, so the limits hold between the grid
    /// points too (default 1 %).
    pub margin: f64,
    /// SCP iterations (default 150).
    pub max_iterations: usize,
    /// Bound on the change of each free coefficient in one step [rad/s] (default 10: loose, it
    /// only keeps the QP bounded; it shrinks whenever a step fails even with a fresh
    /// curvature model, which happens at kinks of the condition number).
    pub step_bound: f64,
    /// The objective.
    pub objective: ConditionObjective,
    /// The optimiser's tolerances and line search.
    pub solver: ExcitationSolverSettings,
}

impl Default for ExcitationOptions {
    fn default() -> Self {
        Self {
            fundamental: 0.05,
            harmonics: 5,
            grid_points: 200,
            margin: 0.01,
            max_iterations: 150,
            step_bound: 10.0,
            objective: ConditionObjective::Raw,
            solver: ExcitationSolverSettings::default(),
        }
    }
}

/// The sequential convex optimiser's policy: tolerances, the line search and the step bound's
/// adaptation. The defaults ([`ExcitationSolverSettings::default`]) are the values every
/// design in the repository was made with.
#[derive(Clone, Debug, PartialEq)]
pub struct ExcitationSolverSettings {
    /// Largest relative limit violation on the grid accepted for the start and for a trial
    /// point (default 1e-9: the QP's rounding, not a real violation).
    pub feasibility_tolerance: f64,
    /// The optimiser stops when the QP step's directional derivative `gᵀd` is above
    /// `−descent_tolerance` (default 1e-10: no descent left).
    pub descent_tolerance: f64,
    /// The optimiser stops when `stall_window` iterations in a row decreased `ln cond` by
    /// less than `stall_decrease` in all (defaults 10 and 1e-5).
    pub stall_window: usize,
    /// See [`Self::stall_window`].
    pub stall_decrease: f64,
    /// Halvings of the step tried by the backtracking line search (default 12: a step of
    /// 1/4096 of the QP's is not worth taking).
    pub line_search_halvings: usize,
    /// Armijo's sufficient-decrease factor of the line search (default 1e-4).
    pub sufficient_decrease: f64,
    /// The step bound is multiplied by this when even a fresh curvature model gives no
    /// decrease (default 0.25) …
    pub step_bound_shrink: f64,
    /// … and by this (up to [`ExcitationOptions::step_bound`]) after an accepted step
    /// (default 2).
    pub step_bound_growth: f64,
    /// The optimiser stops when the step bound fell below this fraction of
    /// [`ExcitationOptions::step_bound`] (default 1e-6).
    pub smallest_step_bound: f64,
    /// The step's QP starts from the grid limits whose slack is at most this fraction of
    /// their half range and adds the others its solution violates (default 0.05: the rows
    /// near their limit, where the active ones are; the result does not depend on it, only
    /// the number of QP solves does).
    pub working_set_slack: f64,
    /// Sharpness `p` of the smoothed condition number minimised first (default 30: within
    /// `2 ln(52)/30 ≈ 0.26` of `ln cond` for the KR210's 52 base parameters, smooth enough
    /// for BFGS); `None` minimises the exact one only.
    pub smoothing: Option<f64>,
}

impl Default for ExcitationSolverSettings {
    fn default() -> Self {
        Self {
            feasibility_tolerance: 1e-9,
            descent_tolerance: 1e-10,
            stall_window: 10,
            stall_decrease: 1e-5,
            line_search_halvings: 12,
            sufficient_decrease: 1e-4,
            step_bound_shrink: 0.25,
            step_bound_growth: 2.0,
            smallest_step_bound: 1e-6,
            working_set_slack: 0.05,
            smoothing: Some(30.0),
        }
    }
}

impl ExcitationSolverSettings {
    fn check(&self) -> Result<(), IdentifyError> {
        let positive = |v: f64| v > 0.0 && v.is_finite();
        let nonnegative = |v: f64| v >= 0.0 && v.is_finite();
        require(
            nonnegative(self.feasibility_tolerance),
            "feasibility tolerance",
            format!("{:?}", self.feasibility_tolerance),
            "a finite number >= 0",
        )?;
        require(
            nonnegative(self.descent_tolerance),
            "descent tolerance",
            format!("{:?}", self.descent_tolerance),
            "a finite number >= 0",
        )?;
        require(
            self.stall_window >= 1,
            "stall window",
            self.stall_window,
            "at least 1",
        )?;
        require(
            nonnegative(self.stall_decrease),
            "stall decrease",
            format!("{:?}", self.stall_decrease),
            "a finite number >= 0",
        )?;
        require(
            self.line_search_halvings >= 1,
            "line search halvings",
            self.line_search_halvings,
            "at least 1",
        )?;
        require(
            self.sufficient_decrease > 0.0 && self.sufficient_decrease < 1.0,
            "sufficient decrease factor",
            format!("{:?}", self.sufficient_decrease),
            "in (0, 1)",
        )?;
        require(
            self.step_bound_shrink > 0.0 && self.step_bound_shrink < 1.0,
            "step bound shrink factor",
            format!("{:?}", self.step_bound_shrink),
            "in (0, 1)",
        )?;
        require(
            positive(self.step_bound_growth) && self.step_bound_growth >= 1.0,
            "step bound growth factor",
            format!("{:?}", self.step_bound_growth),
            "a finite number >= 1",
        )?;
        require(
            self.smallest_step_bound > 0.0 && self.smallest_step_bound < 1.0,
            "smallest step bound (fraction of the step bound)",
            format!("{:?}", self.smallest_step_bound),
            "in (0, 1)",
        )?;
        require(
            nonnegative(self.working_set_slack),
            "working set slack",
            format!("{:?}", self.working_set_slack),
            "a finite number >= 0",
        )?;
        require(
            self.smoothing.is_none_or(positive),
            "smoothing sharpness",
            format!("{:?}", self.smoothing),
            "None or a finite positive number",
        )
    }
}

/// One iteration of the optimiser.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExcitationProgress {
    /// Iteration number (0 is the start).
    pub iteration: usize,
    /// `cond(W1)` at the iterate.
    pub condition: f64,
    /// `cond(W1)` with normalised columns.
    pub normalised_condition: f64,
    /// Largest limit violation on the grid, relative to the limit (≤ 0 when feasible).
    pub violation: f64,
    /// The fraction of the QP step taken by the line search.
    pub step: f64,
    /// Whether the step was taken.
    pub accepted: bool,
    /// Seconds since the optimiser started.
    pub seconds: f64,
}

impl std::fmt::Display for ExcitationProgress {
    /// One line: the iteration, both condition numbers, the violation, the step taken.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "excitation {:>3}: cond {:>12.3} (normalised {:>10.3})  violation {:>+9.2e}  step {:.3e}  {}",
            self.iteration,
            self.condition,
            self.normalised_condition,
            self.violation,
            self.step,
            if self.accepted { "step" } else { "rejected" }
        )
    }
}

/// The result of [`design_excitation`].
#[derive(Clone, Debug)]
pub struct ExcitationDesign {
    /// The optimised trajectory.
    pub trajectory: FourierTrajectory,
    /// `cond(W1)` and its column-normalised value at the result.
    pub condition: (f64, f64),
    /// The same at the start.
    pub start_condition: (f64, f64),
    /// One entry per iteration.
    pub history: Vec<ExcitationProgress>,
    /// Largest violation on a grid ten times finer, relative to the limits (≤ 0: feasible).
    pub fine_grid_violation: f64,
    /// Wall time (s).
    pub seconds: f64,
    /// Whether the caller's progress callback stopped the optimiser (see
    /// [`design_excitation_with_control`]): the result is then the last accepted iterate.
    pub stopped_by_caller: bool,
}

/// The free coefficients `z` and the exact elimination of the boundary conditions.
#[derive(Clone, Debug)]
pub struct ExcitationParametrisation {
    fundamental: f64,
    harmonics: usize,
    start: Vec<f64>,
}

impl ExcitationParametrisation {
    /// For `w_f`, `L` harmonics and the start positions.
    pub fn new(fundamental: f64, harmonics: usize, start: &[f64]) -> Self {
        Self {
            fundamental,
            harmonics,
            start: start.to_vec(),
        }
    }

    /// Free coefficients per joint, `2L − 2`.
    pub fn per_joint(&self) -> usize {
        2 * self.harmonics - 2
    }

    /// All free coefficients.
    pub fn len(&self) -> usize {
        self.per_joint() * self.start.len()
    }

    /// `true` with no free coefficient (one harmonic).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// `x_i = [a, b, q0]` of joint `i` from its free coefficients: `a_1 = −Σ_{l≥2} a_l`,
    /// `b_1 = −Σ_{l≥2} l b_l / 1`, `q0 = q(0) + Σ_l b_l/(w_f l)`.
    fn coefficients(&self, joint: usize, z: &[f64]) -> Vec<f64> {
        let l_max = self.harmonics;
        let w = self.fundamental;
        let mut x = vec![0.0; 2 * l_max + 1];
        for l in 2..=l_max {
            x[l - 1] = z[l - 2];
            x[l_max + l - 1] = z[l_max - 1 + l - 2];
        }
        x[0] = -(2..=l_max).map(|l| x[l - 1]).sum::<f64>();
        x[l_max] = -(2..=l_max)
            .map(|l| l as f64 * x[l_max + l - 1])
            .sum::<f64>();
        x[2 * l_max] = self.start[joint]
            + (1..=l_max)
                .map(|l| x[l_max + l - 1] / (w * l as f64))
                .sum::<f64>();
        x
    }

    /// The trajectory of free coefficients `z` (joint by joint).
    pub fn trajectory(&self, z: &[f64]) -> FourierTrajectory {
        let k = self.per_joint();
        let x: Vec<Vec<f64>> = (0..self.start.len())
            .map(|i| self.coefficients(i, &z[i * k..(i + 1) * k]))
            .collect();
        FourierTrajectory::from_coefficients(self.fundamental, self.harmonics, &x)
    }

    /// `(row, constant)` with `signal_i(t) = row · z_i + constant`.
    fn affine_row(&self, joint: usize, t: f64, derivative: Derivative) -> (Vec<f64>, f64) {
        let phi = basis(self.fundamental, self.harmonics, t, derivative);
        let k = self.per_joint();
        let value = |z: &[f64]| -> f64 {
            let x = self.coefficients(joint, z);
            x.iter().zip(&phi).map(|(a, b)| a * b).sum()
        };
        let zero = vec![0.0; k];
        let constant = value(&zero);
        let row = (0..k)
            .map(|c| {
                let mut e = zero.clone();
                e[c] = 1.0;
                value(&e) - constant
            })
            .collect();
        (row, constant)
    }
}

/// The grid limits as `G z ≤ h` (one row per joint, time, derivative and side), and the
/// scale of each row's limit for relative violations.
struct LinearLimits {
    rows: Vec<(usize, Vec<f64>)>,
    bound: Vec<f64>,
    scale: Vec<f64>,
}

impl LinearLimits {
    fn new(
        param: &ExcitationParametrisation,
        limits: &ExcitationLimits,
        times: &[f64],
        margin: f64,
    ) -> Self {
        let mut out = Self {
            rows: Vec::new(),
            bound: Vec::new(),
            scale: Vec::new(),
        };
        let keep = 1.0 - margin;
        for joint in 0..limits.dof() {
            let (low, high) = limits.position[joint];
            let mid = 0.5 * (low + high);
            let half = 0.5 * (high - low) * keep;
            for &t in times {
                for (derivative, lower, upper) in [
                    (Derivative::Position, mid - half, mid + half),
                    (
                        Derivative::Velocity,
                        -limits.velocity[joint] * keep,
                        limits.velocity[joint] * keep,
                    ),
                    (
                        Derivative::Acceleration,
                        -limits.acceleration[joint] * keep,
                        limits.acceleration[joint] * keep,
                    ),
                ] {
                    let (row, constant) = param.affine_row(joint, t, derivative);
                    let scale = 0.5 * (upper - lower) / keep;
                    // row·z + c ≤ upper and −row·z − c ≤ −lower.
                    out.rows.push((joint, row.clone()));
                    out.bound.push(upper - constant);
                    out.scale.push(scale);
                    out.rows.push((joint, row.iter().map(|v| -v).collect()));
                    out.bound.push(constant - lower);
                    out.scale.push(scale);
                }
            }
        }
        out
    }

    /// `max (row·z − bound) / scale`: ≤ 0 when every limit holds.
    fn violation(&self, z: &[f64], per_joint: usize) -> f64 {
        self.rows
            .iter()
            .zip(&self.bound)
            .zip(&self.scale)
            .map(|(((j, row), b), s)| {
                let zi = &z[j * per_joint..(j + 1) * per_joint];
                (row.iter().zip(zi).map(|(a, b)| a * b).sum::<f64>() - b) / s
            })
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

/// The objective: condition numbers of `W1` on the grid.
struct Objective<'a, const N: usize> {
    model: &'a Model<f64, N>,
    layout: &'a ParameterLayout,
    base: &'a BaseParameters,
    times: Vec<f64>,
    param: &'a ExcitationParametrisation,
}

impl<const N: usize> Objective<'_, N> {
    /// `R1` of `W1` on the grid (same singular values as `W1`).
    fn base_factor(&self, z: &[f64]) -> Result<Mat<f64>, IdentifyError> {
        let [q, qd, qdd] = self.param.trajectory(z).sample(&self.times);
        let motion = Motion {
            q: &q,
            qd: &qd,
            qdd: &qdd,
        };
        let w = observation_matrix(self.model, self.layout, motion)?;
        Ok(triangular_factor(
            self.base.base_columns(w.as_ref()).as_ref(),
        ))
    }

    fn conditions(&self, z: &[f64]) -> Result<(f64, f64), IdentifyError> {
        let r1 = self.base_factor(z)?;
        Ok((
            condition_number(r1.as_ref())?,
            normalised_condition_number(r1.as_ref())?,
        ))
    }

    /// `ln cond(W1)`, or with `sharpness = Some(p)` its smooth upper bound
    /// `softmax_p(ln σ) − softmin_p(ln σ)` (`softmax_p(x) = ln(Σ e^{p x})/p`), within
    /// `2 ln(r)/p` of it.
    fn value(
        &self,
        z: &[f64],
        objective: ConditionObjective,
        sharpness: Option<f64>,
    ) -> Result<f64, IdentifyError> {
        let r1 = self.base_factor(z)?;
        let logs: Vec<f64> =
            singular_values(r1.as_ref(), objective == ConditionObjective::Normalised)?
                .iter()
                .map(|s| s.max(f64::MIN_POSITIVE).ln())
                .collect();
        let high = logs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let low = logs.iter().copied().fold(f64::INFINITY, f64::min);
        Ok(match sharpness {
            None => high - low,
            Some(p) => {
                let soft_max = high
                    + logs
                        .iter()
                        .map(|l| (p * (l - high)).exp())
                        .sum::<f64>()
                        .ln()
                        / p;
                let soft_min = low
                    - logs
                        .iter()
                        .map(|l| (-p * (l - low)).exp())
                        .sum::<f64>()
                        .ln()
                        / p;
                soft_max - soft_min
            }
        })
    }

    /// Central-difference gradient of [`Self::value`], the coordinates shared among threads.
    fn gradient(
        &self,
        z: &[f64],
        objective: ConditionObjective,
        sharpness: Option<f64>,
    ) -> Result<Vec<f64>, IdentifyError> {
        let n = z.len();
        let threads = crate::observation::thread_count(n, 1);
        let chunk = n.div_ceil(threads);
        let mut g = vec![0.0; n];
        let results: Vec<Result<(), IdentifyError>> = std::thread::scope(|scope| {
            let handles: Vec<_> = g
                .chunks_mut(chunk)
                .enumerate()
                .map(|(c, slot)| {
                    scope.spawn(move || {
                        for (k, gk) in slot.iter_mut().enumerate() {
                            let i = c * chunk + k;
                            // ln cond is computed to ~1e-13; with h ~ 1e-5 the rounding
                            // (1e-13/h) and truncation (h² f'''/6) errors stay near 1e-8.
                            let h = 1e-5 * z[i].abs().max(0.1);
                            let mut zp = z.to_vec();
                            zp[i] += h;
                            let up = self.value(&zp, objective, sharpness)?;
                            zp[i] -= 2.0 * h;
                            *gk = (up - self.value(&zp, objective, sharpness)?) / (2.0 * h);
                        }
                        Ok(())
                    })
                })
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().unwrap_or(Ok(())))
                .collect()
        });
        results.into_iter().collect::<Result<(), _>>()?;
        Ok(g)
    }
}

/// Grid times over one period.
fn grid(fundamental: f64, points: usize) -> Vec<f64> {
    let period = 2.0 * std::f64::consts::PI / fundamental;
    (0..points)
        .map(|k| period * k as f64 / points as f64)
        .collect()
}

/// The fundamental frequencies [rad/s] the design accepts. Below, a period of more than 17
/// hours; the positions `q0 + Σ b/(w_f l)` of velocity amplitudes within the limits then leave
/// any position range, and at 1e-300 they overflow (cond inf). Above, a fundamental of
/// 1 600 Hz, past any servo loop's rate.
pub const FUNDAMENTAL_RANGE: (f64, f64) = (1e-4, 1e4);

fn check_options(options: &ExcitationOptions) -> Result<(), IdentifyError> {
    let (low, high) = FUNDAMENTAL_RANGE;
    require(
        options.fundamental >= low && options.fundamental <= high,
        "fundamental frequency [rad/s]",
        format!("{:?}", options.fundamental),
        &format!("a number in [{low:e}, {high:e}]"),
    )?;
    require(
        options.step_bound > 0.0 && options.step_bound.is_finite(),
        "step bound [rad/s]",
        format!("{:?}", options.step_bound),
        "a finite positive number",
    )?;
    require(
        options.harmonics >= 2,
        "harmonics",
        options.harmonics,
        "at least 2",
    )?;
    require(
        options.grid_points >= 4 * options.harmonics,
        "grid points",
        options.grid_points,
        &format!("at least {} (4 per harmonic)", 4 * options.harmonics),
    )?;
    require(
        (0.0..0.5).contains(&options.margin),
        "limit margin",
        options.margin,
        "in [0, 0.5)",
    )?;
    options.solver.check()
}

/// The grid limits: 6 rows (3 signals, 2 sides) per joint and grid point, each of `2H − 2`
/// coefficients, held by the optimiser and copied into the QP (about three copies); checked
/// before the rows are built, so a huge grid is a typed error rather than an abort.
fn check_grid_memory(options: &ExcitationOptions, dof: usize) -> Result<(), IdentifyError> {
    let entries = options
        .grid_points
        .saturating_mul(6 * 3)
        .saturating_mul(dof)
        .saturating_mul(2 * options.harmonics);
    let what = || {
        format!(
            "excitation limits on a grid of {} points with {} harmonics for {dof} joints",
            options.grid_points, options.harmonics
        )
    };
    crate::memory::require_bytes(crate::memory::f64_bytes(entries, &what)?, &what)
}

/// Refuses a design whose base regressor is singular on the grid: a condition number of
/// infinity (or NaN) would be no design at all.
fn finite_conditions(conditions: (f64, f64), at: &str) -> Result<(f64, f64), IdentifyError> {
    if conditions.0.is_finite() && conditions.1.is_finite() {
        Ok(conditions)
    } else {
        Err(IdentifyError::Uninformative {
            what: "excitation design".into(),
            found: format!(
                "cond(W1) {} (normalised {}) {at}",
                conditions.0, conditions.1
            ),
            expected: "a trajectory that excites every base parameter on the grid (more harmonics or grid points, or a different fundamental)".into(),
        })
    }
}

/// Random free coefficients in `[−0.5, 0.5]` (the paper's start), scaled down by bisection
/// until every limit holds on the grid (scaling moves every signal toward its start value,
/// which is inside the limits).
pub fn random_feasible_coefficients(
    limits: &ExcitationLimits,
    options: &ExcitationOptions,
    rng: &mut SplitMix64,
) -> Result<Vec<f64>, IdentifyError> {
    check_options(options)?;
    limits.check(options.margin)?;
    check_grid_memory(options, limits.dof())?;
    let param =
        ExcitationParametrisation::new(options.fundamental, options.harmonics, &limits.start);
    let constraints = LinearLimits::new(
        &param,
        limits,
        &grid(options.fundamental, options.grid_points),
        options.margin,
    );
    let z: Vec<f64> = (0..param.len()).map(|_| rng.uniform(-0.5, 0.5)).collect();
    let scaled = |s: f64| z.iter().map(|v| v * s).collect::<Vec<f64>>();
    if constraints.violation(&z, param.per_joint()) <= 0.0 {
        return Ok(z);
    }
    let (mut low, mut high) = (0.0, 1.0);
    for _ in 0..60 {
        let mid = 0.5 * (low + high);
        if constraints.violation(&scaled(mid), param.per_joint()) <= 0.0 {
            low = mid;
        } else {
            high = mid;
        }
    }
    Ok(scaled(low))
}

/// The largest relative limit violation of `trajectory` on `points` grid points per period.
pub fn limit_violation(
    trajectory: &FourierTrajectory,
    limits: &ExcitationLimits,
    points: usize,
) -> f64 {
    let [q, qd, qdd] = trajectory.sample(&grid(trajectory.fundamental, points));
    let mut worst = f64::NEG_INFINITY;
    for j in 0..limits.dof() {
        let (low, high) = limits.position[j];
        let half = 0.5 * (high - low);
        for k in 0..points {
            worst = worst
                .max((q[j][k] - high) / half)
                .max((low - q[j][k]) / half)
                .max((qd[j][k].abs() - limits.velocity[j]) / limits.velocity[j])
                .max((qdd[j][k].abs() - limits.acceleration[j]) / limits.acceleration[j]);
        }
    }
    worst
}

/// Minimises the condition number of the base regressor `W1` (the independent columns of
/// `base`) over excitation trajectories, from the free coefficients `start` (for example
/// [`random_feasible_coefficients`]). Prints nothing: [`design_excitation_with_progress`]
/// reports each iteration as it is made.
pub fn design_excitation<const N: usize>(
    model: &Model<f64, N>,
    layout: &ParameterLayout,
    base: &BaseParameters,
    limits: &ExcitationLimits,
    start: &[f64],
    options: &ExcitationOptions,
) -> Result<ExcitationDesign, IdentifyError> {
    design_excitation_with_control(model, layout, base, limits, start, options, &mut |_| {
        ControlFlow::Continue(())
    })
}

/// As [`design_excitation`], calling `progress` with every iteration (the start first) as
/// soon as it is made; the same entries are in [`ExcitationDesign::history`].
pub fn design_excitation_with_progress<const N: usize>(
    model: &Model<f64, N>,
    layout: &ParameterLayout,
    base: &BaseParameters,
    limits: &ExcitationLimits,
    start: &[f64],
    options: &ExcitationOptions,
    progress: &mut dyn FnMut(&ExcitationProgress),
) -> Result<ExcitationDesign, IdentifyError> {
    design_excitation_with_control(model, layout, base, limits, start, options, &mut |p| {
        progress(p);
        ControlFlow::Continue(())
    })
}

/// As [`design_excitation_with_progress`], the callback deciding after every iteration
/// whether the optimiser goes on: `ControlFlow::Break(())` stops it at once (a user's
/// interrupt, a deadline) and the design is the last accepted iterate, with
/// [`ExcitationDesign::stopped_by_caller`] set.
pub fn design_excitation_with_control<const N: usize>(
    model: &Model<f64, N>,
    layout: &ParameterLayout,
    base: &BaseParameters,
    limits: &ExcitationLimits,
    start: &[f64],
    options: &ExcitationOptions,
    progress: &mut dyn FnMut(&ExcitationProgress) -> ControlFlow<()>,
) -> Result<ExcitationDesign, IdentifyError> {
    let clock = Instant::now();
    let (param, constraints, times) = checked_problem::<N>(limits, start, options)?;
    let objective = Objective {
        model,
        layout,
        base,
        times,
        param: &param,
    };
    let start_condition = finite_conditions(objective.conditions(start)?, "at the start")?;
    let mut run = Run {
        objective: &objective,
        constraints: &constraints,
        options,
        per_joint: param.per_joint(),
        clock,
        z: start.to_vec(),
        current: start_condition,
        iteration: 0,
        history: Vec::new(),
        progress,
        stopped: false,
    };
    run.record(constraints.violation(start, param.per_joint()), 0.0, true);
    // First a smoothed condition number (kinks where the extreme singular values cross stall
    // a quasi-Newton method), then the exact one from where it ended.
    if let Some(sharpness) = options.solver.smoothing {
        run.minimise(Some(sharpness))?;
    }
    if !run.stopped {
        run.minimise(None)?;
    }
    let current = finite_conditions(run.current, "at the result")?;
    let trajectory = param.trajectory(&run.z);
    let fine_grid_violation = limit_violation(&trajectory, limits, 10 * options.grid_points);
    Ok(ExcitationDesign {
        trajectory,
        condition: current,
        start_condition,
        history: run.history,
        fine_grid_violation,
        seconds: clock.elapsed().as_secs_f64(),
        stopped_by_caller: run.stopped,
    })
}

/// Checks the options, the limits and the start against each other, before any long work;
/// the parametrisation, the grid limits and the grid.
fn checked_problem<const N: usize>(
    limits: &ExcitationLimits,
    start: &[f64],
    options: &ExcitationOptions,
) -> Result<(ExcitationParametrisation, LinearLimits, Vec<f64>), IdentifyError> {
    check_options(options)?;
    limits.check(options.margin)?;
    if limits.dof() != N {
        return Err(IdentifyError::LengthMismatch {
            what: "excitation limits (number of joints)".into(),
            expected: N,
            found: limits.dof(),
        });
    }
    check_grid_memory(options, N)?;
    let param =
        ExcitationParametrisation::new(options.fundamental, options.harmonics, &limits.start);
    if start.len() != param.len() {
        return Err(IdentifyError::LengthMismatch {
            what: "start coefficients".into(),
            expected: param.len(),
            found: start.len(),
        });
    }
    let times = grid(options.fundamental, options.grid_points);
    let constraints = LinearLimits::new(&param, limits, &times, options.margin);
    let start_violation = constraints.violation(start, param.per_joint());
    if start_violation > options.solver.feasibility_tolerance {
        return Err(IdentifyError::InvalidArgument {
            what: "start coefficients".into(),
            value: format!("violating a limit by {:.3e} of it", start_violation),
            expected: "a trajectory within the limits".into(),
        });
    }
    Ok((param, constraints, times))
}

/// The optimiser's state across its phases: the iterate, its condition numbers, the history.
struct Run<'a, 'p, const N: usize> {
    objective: &'a Objective<'a, N>,
    constraints: &'a LinearLimits,
    options: &'a ExcitationOptions,
    per_joint: usize,
    clock: Instant,
    z: Vec<f64>,
    current: (f64, f64),
    iteration: usize,
    history: Vec<ExcitationProgress>,
    progress: &'p mut dyn FnMut(&ExcitationProgress) -> ControlFlow<()>,
    /// Set when `progress` asked to stop.
    stopped: bool,
}

impl<const N: usize> Run<'_, '_, N> {
    /// Appends the current iterate to the history and reports it; notes whether the caller
    /// asked to stop.
    fn record(&mut self, violation: f64, step: f64, accepted: bool) {
        let entry = ExcitationProgress {
            iteration: self.iteration,
            condition: self.current.0,
            normalised_condition: self.current.1,
            violation,
            step,
            accepted,
            seconds: self.clock.elapsed().as_secs_f64(),
        };
        if (self.progress)(&entry).is_break() {
            self.stopped = true;
        }
        self.history.push(entry);
    }

    /// Sequential convex programming on the objective at `sharpness` (`None`: the exact
    /// condition number) from the current iterate, until the iteration budget, a stall, no
    /// descent or a vanishing step bound.
    fn minimise(&mut self, sharpness: Option<f64>) -> Result<(), IdentifyError> {
        let options = self.options;
        let settings = &options.solver;
        let objective = self.objective;
        let mut f = objective.value(&self.z, options.objective, sharpness)?;
        let mut gradient = objective.gradient(&self.z, options.objective, sharpness)?;
        // Quasi-Newton model of the curvature (damped BFGS), started from the identity as
        // SLSQP does: the first step is the steepest descent one, as long as the limits allow.
        let n = self.z.len();
        let identity = || Mat::<f64>::identity(n, n);
        let mut hessian = identity();
        let mut fresh = true;
        // The step bound shrinks when even a fresh model gives no decrease (a kink), and
        // grows back after successes.
        let bound = options.step_bound;
        let mut box_bound = bound;
        let mut recent: Vec<f64> = vec![f];
        while !self.stopped
            && self.iteration < options.max_iterations
            && box_bound > settings.smallest_step_bound * bound
        {
            if stalled(&recent, f, settings) {
                break;
            }
            let step = qp_step(
                self.constraints,
                &self.z,
                &gradient,
                &hessian,
                box_bound,
                self.per_joint,
                settings,
            )?;
            let slope: f64 = gradient.iter().zip(&step).map(|(g, d)| g * d).sum();
            if slope > -settings.descent_tolerance {
                break;
            }
            self.iteration += 1;
            let (found, alpha) = self.line_search(&step, f, slope, sharpness)?;
            let accepted = found.is_some();
            match found {
                Some((trial, value)) => {
                    let new_gradient = objective.gradient(&trial, options.objective, sharpness)?;
                    let s: Vec<f64> = trial.iter().zip(&self.z).map(|(a, b)| a - b).collect();
                    let y: Vec<f64> = new_gradient
                        .iter()
                        .zip(&gradient)
                        .map(|(a, b)| a - b)
                        .collect();
                    update_bfgs(&mut hessian, &s, &y);
                    self.current = objective.conditions(&trial)?;
                    self.z = trial;
                    f = value;
                    gradient = new_gradient;
                    fresh = false;
                    box_bound = (settings.step_bound_growth * box_bound).min(bound);
                }
                // The model is poor: start it again from the identity.
                None if !fresh => {
                    hessian = identity();
                    fresh = true;
                }
                None => box_bound *= settings.step_bound_shrink,
            }
            let violation = self.constraints.violation(&self.z, self.per_joint);
            self.record(violation, alpha, accepted);
            recent.push(f);
        }
        Ok(())
    }

    /// Backtracking along `step` from the iterate: the first point with Armijo's decrease that
    /// meets the limits (every point of the segment does, the limits being convex and both
    /// ends satisfying them, up to rounding), and the fraction of the step last tried.
    #[allow(clippy::type_complexity)] // a trial point and its value, or none
    fn line_search(
        &self,
        step: &[f64],
        f: f64,
        slope: f64,
        sharpness: Option<f64>,
    ) -> Result<(Option<(Vec<f64>, f64)>, f64), IdentifyError> {
        let options = self.options;
        let settings = &options.solver;
        let mut alpha = 1.0;
        for _ in 0..settings.line_search_halvings {
            let trial: Vec<f64> = self
                .z
                .iter()
                .zip(step)
                .map(|(a, d)| a + alpha * d)
                .collect();
            let value = self.objective.value(&trial, options.objective, sharpness)?;
            if value <= f + settings.sufficient_decrease * alpha * slope
                && self.constraints.violation(&trial, self.per_joint)
                    <= settings.feasibility_tolerance
            {
                return Ok((Some((trial, value)), alpha));
            }
            alpha *= 0.5;
        }
        Ok((None, alpha))
    }
}

/// Whether the last `stall_window` iterations (of the objective values `recent`, then `f`)
/// decreased it by less than `stall_decrease` in all.
fn stalled(recent: &[f64], f: f64, settings: &ExcitationSolverSettings) -> bool {
    let window = settings.stall_window;
    recent.len() > window && recent[recent.len() - 1 - window] - f < settings.stall_decrease
}

/// Damped BFGS update of `b` with step `s` and gradient change `y` (Powell's damping keeps
/// `b` positive definite where the objective is not convex).
fn update_bfgs(b: &mut Mat<f64>, s: &[f64], y: &[f64]) {
    let n = s.len();
    let bs: Vec<f64> = (0..n)
        .map(|i| (0..n).map(|j| b[(i, j)] * s[j]).sum())
        .collect();
    let sbs: f64 = s.iter().zip(&bs).map(|(a, b)| a * b).sum();
    let sy: f64 = s.iter().zip(y).map(|(a, b)| a * b).sum();
    if sbs <= 0.0 {
        return;
    }
    let theta = if sy >= 0.2 * sbs {
        1.0
    } else {
        0.8 * sbs / (sbs - sy)
    };
    let r: Vec<f64> = (0..n)
        .map(|i| theta * y[i] + (1.0 - theta) * bs[i])
        .collect();
    let sr: f64 = s.iter().zip(&r).map(|(a, b)| a * b).sum();
    for i in 0..n {
        for j in 0..n {
            b[(i, j)] += r[i] * r[j] / sr - bs[i] * bs[j] / sbs;
        }
    }
}

/// The QP of one SCP step: `min gᵀd + ½dᵀBd` with `G(z + d) ≤ h` and `|d_k| ≤ Δ`, solved by
/// constraint generation. Most grid limits are far from active (a limit is tight at a few
/// instants of the period), and clarabel's cost grows with the number of rows, so the QP is
/// solved on the rows within `working_set_slack` of their limit (a relaxation: its feasible
/// set contains the full one); the rows its solution violates are added and it is solved
/// again, until the solution meets every row. That solution is then the full QP's: optimal
/// on a larger set and feasible on the smaller one.
fn qp_step(
    constraints: &LinearLimits,
    z: &[f64],
    gradient: &[f64],
    hessian: &Mat<f64>,
    bound: f64,
    per_joint: usize,
    settings: &ExcitationSolverSettings,
) -> Result<Vec<f64>, IdentifyError> {
    let slack: Vec<f64> = constraints
        .rows
        .iter()
        .zip(&constraints.bound)
        .map(|((joint, row), b)| {
            let zi = &z[joint * per_joint..(joint + 1) * per_joint];
            (b - row.iter().zip(zi).map(|(a, v)| a * v).sum::<f64>()).max(0.0)
        })
        .collect();
    let mut working: Vec<bool> = slack
        .iter()
        .zip(&constraints.scale)
        .map(|(s, scale)| *s <= settings.working_set_slack * scale)
        .collect();
    loop {
        let rows: Vec<usize> = (0..working.len()).filter(|&r| working[r]).collect();
        let step = qp_on_rows(
            constraints,
            &rows,
            &slack,
            gradient,
            hessian,
            bound,
            per_joint,
        )?;
        let mut added = false;
        for (r, ((joint, row), (s, scale))) in constraints
            .rows
            .iter()
            .zip(slack.iter().zip(&constraints.scale))
            .enumerate()
        {
            if working[r] {
                continue;
            }
            let di = &step[joint * per_joint..(joint + 1) * per_joint];
            let change: f64 = row.iter().zip(di).map(|(a, d)| a * d).sum();
            if (change - s) / scale > settings.feasibility_tolerance {
                working[r] = true;
                added = true;
            }
        }
        if !added {
            return Ok(step);
        }
    }
}

/// The clarabel QP of [`qp_step`] on the grid limits `rows` (their slack at `z` in `slack`).
fn qp_on_rows(
    constraints: &LinearLimits,
    rows: &[usize],
    slack: &[f64],
    gradient: &[f64],
    hessian: &Mat<f64>,
    bound: f64,
    per_joint: usize,
) -> Result<Vec<f64>, IdentifyError> {
    let n = gradient.len();
    // Upper triangle, column by column.
    let (mut colptr, mut rowval, mut nzval) = (vec![0], Vec::new(), Vec::new());
    for j in 0..n {
        for i in 0..=j {
            rowval.push(i);
            nzval.push(0.5 * (hessian[(i, j)] + hessian[(j, i)]));
        }
        colptr.push(rowval.len());
    }
    let p = CscMatrix::new(n, n, colptr, rowval, nzval);
    let (mut a_rows, mut cols, mut values, mut b) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (k, &r) in rows.iter().enumerate() {
        let (joint, row) = &constraints.rows[r];
        for (c, v) in row.iter().enumerate() {
            a_rows.push(k);
            cols.push(joint * per_joint + c);
            values.push(*v);
        }
        b.push(slack[r]);
    }
    let m = rows.len();
    for c in 0..n {
        a_rows.extend([m + 2 * c, m + 2 * c + 1]);
        cols.extend([c, c]);
        values.extend([1.0, -1.0]);
        b.extend([bound, bound]);
    }
    let a = CscMatrix::new_from_triplets(m + 2 * n, n, a_rows, cols, values);
    let settings = DefaultSettings::<f64> {
        verbose: false,
        ..DefaultSettings::default()
    };
    let cones = [NonnegativeConeT(m + 2 * n)];
    let mut solver = DefaultSolver::new(&p, gradient, &a, &b, &cones, settings).map_err(|e| {
        IdentifyError::SolverFailed {
            problem: "excitation step (clarabel)".into(),
            status: format!("{e:?}"),
        }
    })?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Ok(solver.solution.x.clone()),
        status => Err(IdentifyError::SolverFailed {
            problem: "excitation step (clarabel)".into(),
            status: format!("{status:?}"),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eliminated_boundary_conditions_hold_to_rounding() {
        let param = ExcitationParametrisation::new(0.6, 5, &[0.3, -0.2]);
        let mut rng = SplitMix64::new(4);
        let z: Vec<f64> = (0..param.len()).map(|_| rng.uniform(-0.5, 0.5)).collect();
        let traj = param.trajectory(&z);
        let q = traj.evaluate(0.0, Derivative::Position);
        let v = traj.evaluate(0.0, Derivative::Velocity);
        let a = traj.evaluate(0.0, Derivative::Acceleration);
        for j in 0..2 {
            assert!((q[j] - [0.3, -0.2][j]).abs() < 1e-12);
            assert!(v[j].abs() < 1e-12 && a[j].abs() < 1e-12);
        }
    }

    #[test]
    fn impossible_limits_are_named() {
        let mut limits = ExcitationLimits::paper();
        limits.start[2] = 1.0; // beyond ±40°
        let e = random_feasible_coefficients(
            &limits,
            &ExcitationOptions::default(),
            &mut SplitMix64::new(1),
        )
        .unwrap_err();
        assert!(
            matches!(e, IdentifyError::InfeasibleLimits { joint: 2, .. }),
            "{e}"
        );
        let mut limits = ExcitationLimits::paper();
        limits.velocity[4] = 0.0;
        let e = random_feasible_coefficients(
            &limits,
            &ExcitationOptions::default(),
            &mut SplitMix64::new(1),
        )
        .unwrap_err();
        assert!(
            e.to_string()
                .contains("joint 5: no trajectory meets the limits"),
            "{e}"
        );
    }

    #[test]
    fn the_working_set_qp_is_the_full_qp() {
        // Steepest descent under the limits from a feasible start: the step pushes several
        // limits, so rows outside the first working set become active and must be added.
        let limits = ExcitationLimits::paper();
        let options = ExcitationOptions {
            fundamental: 0.5,
            grid_points: 100,
            ..ExcitationOptions::default()
        };
        let (param, constraints, _) = checked_problem::<6>(
            &limits,
            &random_feasible_coefficients(&limits, &options, &mut SplitMix64::new(3)).unwrap(),
            &options,
        )
        .unwrap();
        let z = random_feasible_coefficients(&limits, &options, &mut SplitMix64::new(3)).unwrap();
        let mut rng = SplitMix64::new(9);
        let gradient: Vec<f64> = (0..z.len()).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let hessian = Mat::<f64>::identity(z.len(), z.len());
        let all_rows = ExcitationSolverSettings {
            working_set_slack: f64::MAX,
            ..ExcitationSolverSettings::default()
        };
        let per_joint = param.per_joint();
        let full = qp_step(
            &constraints,
            &z,
            &gradient,
            &hessian,
            10.0,
            per_joint,
            &all_rows,
        )
        .unwrap();
        let settings = ExcitationSolverSettings::default();
        let working = qp_step(
            &constraints,
            &z,
            &gradient,
            &hessian,
            10.0,
            per_joint,
            &settings,
        )
        .unwrap();
        // Both are clarabel's solutions of one strictly convex QP, each to its default
        // tolerances (1e-8 relative): they agree to about that, on a step of order 1.
        let scale = full.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        assert!(scale > 1e-3, "the step is not trivial: {scale}");
        for (a, b) in full.iter().zip(&working) {
            assert!((a - b).abs() <= 1e-6 * scale, "{a} vs {b}");
        }
        let trial: Vec<f64> = z.iter().zip(&working).map(|(a, d)| a + d).collect();
        assert!(constraints.violation(&trial, per_joint) <= settings.feasibility_tolerance);
        // The first working set left rows out that the step needed: the test exercises the
        // constraint generation, not only the screen.
        let first: usize = constraints
            .rows
            .iter()
            .zip(&constraints.bound)
            .zip(&constraints.scale)
            .filter(|(((j, row), b), s)| {
                let zi = &z[j * per_joint..(j + 1) * per_joint];
                *b - row.iter().zip(zi).map(|(a, v)| a * v).sum::<f64>()
                    <= settings.working_set_slack * **s
            })
            .count();
        let full_trial: Vec<f64> = z.iter().zip(&full).map(|(a, d)| a + d).collect();
        let active = constraints
            .rows
            .iter()
            .zip(&constraints.bound)
            .zip(&constraints.scale)
            .filter(|(((j, row), b), s)| {
                let zi = &full_trial[j * per_joint..(j + 1) * per_joint];
                (row.iter().zip(zi).map(|(a, v)| a * v).sum::<f64>() - *b) / **s > -1e-6
            })
            .count();
        assert!(
            active > 0 && first < constraints.rows.len(),
            "{first} {active}"
        );
    }
}
