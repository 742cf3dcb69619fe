//! A physically consistent estimate: all 13 parameters of every link (and the drive columns),
//! fitted to the compressed data under the constraints that make them a real arm, each link's
//! 4×4 pseudo-inertia `[[½tr(I)1 − I, h], [hᵀ, m]]` positive semidefinite (Wensing, Kim,
//! Slotine 2017: exactly the inertias of some mass distribution), and armatures, drive
//! inertias and friction coefficients non-negative, with an optional pull toward a prior:
//!
//! `min f(x) = ‖R [x; −1]‖² + λ Σ_k s_k² (x_k − x0_k)²   s.t.  J_i(x) ⪰ 0,  x_k ≥ 0 (drives)`.
//!
//! The data term is the QR-compressed one, so the size is set by the parameters, not the
//! samples. The problem is a small dense conic QP (a 4×4 PSD cone per link, an orthant for the
//! drives), solved by a primal-dual interior-point method: HKM search directions (Helmberg,
//! Rendl, Vanderbei, Wolkowicz 1996; Kojima, Shindoh, Hara 1997; Monteiro 1997) with
//! Mehrotra's predictor-corrector, from a strictly feasible primal point, so that every
//! iterate makes a valid model. A primal-dual method needs a few dozen factorisations whatever
//! the conditioning, where the log-barrier method this replaces needed hundreds of damped
//! Newton steps on ill-conditioned real logs (rank-deficient, cond in the thousands) and could
//! stall short of its target. The dual iterate gives a proven lower bound on the optimum, so
//! the stopping rule is a certificate: the gap `f(x) − bound` relative to the objective the fit
//! could reach without the constraints (OLS's squared residual plus the prior's pull).
//! (clarabel solves the same program, see tests/python/test_consistent_oracle.py, but its Rust
//! PSD cones need a system BLAS/LAPACK, which this project does not build with; this problem is
//! dense and has 4×4 cones, so the few hundred lines below are the whole solver.)

use faer::Mat;
use faer::linalg::solvers::Solve;
use zerog_dynamics::nalgebra::{Matrix4, SymmetricEigen};
use zerog_dynamics::{Model, PARAMETERS_PER_LINK, Parameters};

use crate::compression::{CompressedEquations, residual_norm};
use crate::drive_terms::DriveColumn;
use crate::error::{IdentifyError, require};

/// Options of [`physically_consistent_estimate`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConsistentOptions {
    /// `λ`, the pull toward the prior relative to the data (each parameter weighted by the
    /// norm of its data column, so the pull is in torque units). A small positive value
    /// (default 1e-6) only fixes what the data cannot see; larger values trust the prior more.
    pub prior_weight: f64,
    /// Stop when the duality gap, `f(x)` minus a proven lower bound on the optimum, is below
    /// this times the reference objective: the unconstrained optimum of `f` (OLS's squared
    /// residual plus the prior's pull), or `1e-8 ‖τ‖²` if that is smaller (noise-free data,
    /// where a relative rule would ask for more digits than `f` has). Default 1e-6: the
    /// squared residual is then within a millionth of the best consistent one.
    pub relative_gap: f64,
    /// Interior-point iterations allowed (one Newton system factored per iteration; default
    /// 100, where the hard cases need 20 to 40).
    pub max_newton_steps: usize,
}

impl Default for ConsistentOptions {
    fn default() -> Self {
        Self {
            prior_weight: 1e-6,
            relative_gap: 1e-6,
            max_newton_steps: 100,
        }
    }
}

/// How the solver ended. Every status comes with a strictly feasible estimate (a valid model);
/// only [`SolverStatus::Converged`] certifies [`ConsistentOptions::relative_gap`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SolverStatus {
    /// The duality gap is below the tolerance.
    Converged,
    /// [`ConsistentOptions::max_newton_steps`] were used first; the gap reached is reported.
    IterationLimit,
    /// Rounding stopped the progress (the steps became vanishingly short, or the Newton
    /// system lost positive definiteness) before the tolerance; the gap reached is reported.
    Stalled,
}

impl SolverStatus {
    /// A stable lower-case name: `"converged"`, `"iteration_limit"`, `"stalled"`.
    pub fn name(self) -> &'static str {
        match self {
            SolverStatus::Converged => "converged",
            SolverStatus::IterationLimit => "iteration_limit",
            SolverStatus::Stalled => "stalled",
        }
    }
}

/// The result of [`physically_consistent_estimate`].
#[derive(Clone, Debug)]
pub struct ConsistentEstimate<const N: usize> {
    /// The prior model with the estimated inertias, armatures, friction and (with
    /// [`crate::DriveTerms::torque_offsets`]) torque offsets: ready for the controllers, and it
    /// predicts exactly the torques of [`ConsistentEstimate::parameters`] unless the layout
    /// has coupled drives (see [`ConsistentEstimate::not_in_model`]).
    pub model: Model<f64, N>,
    /// All estimated parameters, in the layout's column order (drive columns included).
    pub parameters: Vec<f64>,
    /// Columns of [`ConsistentEstimate::parameters`] that `model` cannot hold (the coupled
    /// drives' inertia and friction: the dynamics model has per-joint drives only), by name.
    pub not_in_model: Vec<String>,
    /// Per link, the smallest eigenvalue of the pseudo-inertia (≥ 0).
    pub smallest_pseudo_inertia_eigenvalue: Vec<f64>,
    /// `‖τ − W x‖ / ‖τ‖`.
    pub relative_residual: f64,
    /// `‖τ − W x‖ / ‖τ‖` of the unconstrained minimiser of the same objective (OLS with the
    /// prior's pull): the fit the constraints are measured against.
    pub unconstrained_relative_residual: f64,
    /// How the solver ended.
    pub status: SolverStatus,
    /// Interior-point iterations taken.
    pub newton_steps: usize,
    /// The duality gap reached, relative to the reference objective of
    /// [`ConsistentOptions::relative_gap`].
    pub relative_gap: f64,
}

/// `∂J/∂p_k` for the 10 inertial parameters `m, mx, my, mz, Ixx, Ixy, Ixz, Iyy, Iyz, Izz`.
fn pseudo_inertia_basis() -> [Matrix4<f64>; 10] {
    let mut e = [Matrix4::zeros(); 10];
    e[0][(3, 3)] = 1.0;
    for k in 0..3 {
        e[1 + k][(k, 3)] = 1.0;
        e[1 + k][(3, k)] = 1.0;
    }
    // Σ = ½ tr(I) 1 − I.
    let diagonal = |e: &mut Matrix4<f64>, axis: usize| {
        for i in 0..3 {
            e[(i, i)] = if i == axis { -0.5 } else { 0.5 };
        }
    };
    diagonal(&mut e[4], 0);
    diagonal(&mut e[7], 1);
    diagonal(&mut e[9], 2);
    for (k, (i, j)) in [(5, (0, 1)), (6, (0, 2)), (8, (1, 2))] {
        e[k][(i, j)] = -1.0;
        e[k][(j, i)] = -1.0;
    }
    e
}

/// The problem in scaled variables `y_k = s_k x_k`: `f(y) = ½ yᵀ H y + cᵀ y + const`,
/// `S_i = Σ_k B_ik y_k ⪰ 0`, `y_k ≥ 0` on the drive columns.
struct Problem {
    /// `R` of `[W τ]` with its first `n` columns divided by `s`.
    r: Mat<f64>,
    /// `∇²f = 2 (AᵀA + λ 1)` of that `R = [A b]`.
    hessian: Mat<f64>,
    /// `c = −2 (Aᵀb + λ y0)`.
    linear: Vec<f64>,
    scale: Vec<f64>,
    prior: Vec<f64>,
    weight: f64,
    links: usize,
    nonnegative: Vec<usize>,
    /// Per link, `∂S/∂y_k = E_k / s_k`.
    basis: Vec<[Matrix4<f64>; 10]>,
}

impl Problem {
    fn n(&self) -> usize {
        self.scale.len()
    }

    /// The barrier parameter's degree: the order of the cones.
    fn degree(&self) -> f64 {
        (4 * self.links + self.nonnegative.len()) as f64
    }

    fn pseudo_inertia(&self, y: &[f64], link: usize) -> Matrix4<f64> {
        let base = link * PARAMETERS_PER_LINK;
        let mut j = Matrix4::zeros();
        for k in 0..10 {
            j += self.basis[link][k] * y[base + k];
        }
        j
    }

    /// `f(y)`: data misfit plus prior pull, summed as squares (no cancellation).
    fn objective(&self, y: &[f64]) -> f64 {
        let data = residual_norm(self.r.as_ref(), y).powi(2);
        let prior: f64 = y
            .iter()
            .zip(&self.prior)
            .map(|(a, b)| (a - b).powi(2))
            .sum();
        data + self.weight * prior
    }

    fn gradient(&self, y: &[f64]) -> Vec<f64> {
        let n = self.n();
        (0..n)
            .map(|i| (0..n).map(|k| self.hessian[(i, k)] * y[k]).sum::<f64>() + self.linear[i])
            .collect()
    }

    /// `G Δy`: the change of every pseudo-inertia.
    fn cone_step(&self, dy: &[f64]) -> Vec<Matrix4<f64>> {
        (0..self.links)
            .map(|i| self.pseudo_inertia(dy, i))
            .collect()
    }

    /// Adds `Gᵀ(X)` (`tr(B_ik X_i)` on link `i`'s columns, `x_k` on the drive columns) to `out`.
    fn add_adjoint(&self, matrices: &[Matrix4<f64>], drive: &[f64], out: &mut [f64]) {
        for (link, x) in matrices.iter().enumerate() {
            let base = link * PARAMETERS_PER_LINK;
            for k in 0..10 {
                out[base + k] += self.basis[link][k].component_mul(x).sum();
            }
        }
        for (&k, v) in self.nonnegative.iter().zip(drive) {
            out[k] += v;
        }
    }
}

/// The primal-dual iterate: `y` (primal, `S_i = J_i(y)`, `s = y` on the drive columns) and
/// the dual `Z_i ⪰ 0`, `z ≥ 0`.
struct Iterate {
    y: Vec<f64>,
    cones: Vec<Matrix4<f64>>,
    cone_duals: Vec<Matrix4<f64>>,
    duals: Vec<f64>,
}

impl Iterate {
    fn slacks<'a>(&'a self, problem: &'a Problem) -> impl Iterator<Item = f64> + 'a {
        problem.nonnegative.iter().map(|&k| self.y[k])
    }

    /// `⟨S, Z⟩ + sᵀz`.
    fn complementarity(&self, problem: &Problem) -> f64 {
        let cones: f64 = self
            .cones
            .iter()
            .zip(&self.cone_duals)
            .map(|(s, z)| s.component_mul(z).sum())
            .sum();
        cones
            + self
                .slacks(problem)
                .zip(&self.duals)
                .map(|(s, z)| s * z)
                .sum::<f64>()
    }
}

/// The largest `α ≤ 1` keeping `X + α ΔX ⪰ 0`, from the eigenvalues of `L⁻¹ ΔX L⁻ᵀ` (`X = LLᵀ`).
fn psd_step(x: &Matrix4<f64>, dx: &Matrix4<f64>) -> f64 {
    let Some(chol) = x.cholesky() else {
        return 0.0;
    };
    let Some(l_inv) = chol.l().try_inverse() else {
        return 0.0;
    };
    let m = l_inv * dx * l_inv.transpose();
    let lowest = SymmetricEigen::new((m + m.transpose()) * 0.5)
        .eigenvalues
        .min();
    if lowest < 0.0 {
        (-1.0 / lowest).min(1.0)
    } else {
        1.0
    }
}

/// The largest `α ≤ 1` keeping `x + α Δx ≥ 0`.
fn orthant_step(x: impl Iterator<Item = f64>, dx: &[f64]) -> f64 {
    x.zip(dx)
        .filter(|(_, d)| **d < 0.0)
        .map(|(v, d)| -v / d)
        .fold(1.0, f64::min)
}

fn symmetric(m: Matrix4<f64>) -> Matrix4<f64> {
    (m + m.transpose()) * 0.5
}

/// Fits a physically consistent model to `equations`, starting from (and pulled toward) the
/// parameters of `prior` (drive columns start at zero, non-negative ones slightly above).
/// Fails only on unusable input (a wrong joint count, a negative or non-finite prior weight,
/// all-zero torques, non-finite equations); a solver that stops short of the tolerance still
/// returns its strictly feasible iterate, with [`ConsistentEstimate::status`] saying so.
pub fn physically_consistent_estimate<const N: usize>(
    prior: &Model<f64, N>,
    equations: &CompressedEquations,
    options: &ConsistentOptions,
) -> Result<ConsistentEstimate<N>, IdentifyError> {
    require(
        options.prior_weight >= 0.0 && options.prior_weight.is_finite(),
        "prior weight",
        options.prior_weight,
        "a finite number >= 0",
    )?;
    require(
        options.relative_gap > 0.0 && options.relative_gap.is_finite(),
        "relative gap tolerance",
        options.relative_gap,
        "a finite number > 0",
    )?;
    require(
        options.max_newton_steps >= 1,
        "iteration limit",
        options.max_newton_steps,
        "at least 1",
    )?;
    let layout = equations.layout();
    if layout.dof() != N {
        return Err(IdentifyError::LengthMismatch {
            what: "equations (number of joints)".into(),
            expected: N,
            found: layout.dof(),
        });
    }
    let n = layout.count();
    let mut r = equations.combined(None);
    if let Some(bad) = (0..r.ncols())
        .flat_map(|c| (0..r.nrows()).map(move |i| (i, c)))
        .find(|&(i, c)| !r[(i, c)].is_finite())
    {
        return Err(IdentifyError::NonFinite {
            what: "compressed equations of the consistent estimate (row, column)".into(),
            index: bad.0 * r.ncols() + bad.1,
            value: r[bad],
        });
    }
    let torque_norm2 = residual_norm(r.as_ref(), &vec![0.0; n]).powi(2);
    require(
        torque_norm2 > 0.0,
        "measured torques",
        "all zero",
        "some non-zero torque",
    )?;
    let norms: Vec<f64> = (0..n).map(|c| r.col(c).norm_l2()).collect();
    let largest = norms.iter().copied().fold(0.0, f64::max);
    // Columns the data do not see get the median scale of those they do, so the prior holds
    // them as firmly as a typical parameter (a tiny scale would make their prior pull, in
    // torque units, negligible against the constraints).
    let mut excited: Vec<f64> = norms
        .iter()
        .copied()
        .filter(|s| *s > 1e-9 * largest)
        .collect();
    excited.sort_by(f64::total_cmp);
    let median = excited.get(excited.len() / 2).copied().unwrap_or(1.0);
    let scale: Vec<f64> = norms
        .iter()
        .map(|s| if *s > 1e-9 * largest { *s } else { median })
        .collect();
    for c in 0..n {
        for i in 0..r.nrows() {
            r[(i, c)] /= scale[c];
        }
    }
    let mut x_prior = vec![0.0; n];
    x_prior[..PARAMETERS_PER_LINK * N].copy_from_slice(prior.parameters().as_slice());
    let nonnegative: Vec<usize> = (0..n).filter(|&c| layout.is_nonnegative(c)).collect();
    let weight = options.prior_weight.max(1e-12);
    let prior_y: Vec<f64> = x_prior.iter().zip(&scale).map(|(x, s)| x * s).collect();
    let a = r.as_ref().subcols(0, n);
    let ata = a.transpose() * a;
    let hessian = Mat::from_fn(n, n, |i, j| {
        2.0 * (ata[(i, j)] + if i == j { weight } else { 0.0 })
    });
    let linear = (0..n)
        .map(|c| {
            let atb: f64 = (0..r.nrows()).map(|i| r[(i, c)] * r[(i, n)]).sum();
            -2.0 * (atb + weight * prior_y[c])
        })
        .collect();
    let unit = pseudo_inertia_basis();
    let problem = Problem {
        hessian,
        linear,
        r,
        prior: prior_y,
        weight,
        links: N,
        nonnegative,
        basis: (0..N)
            .map(|link| std::array::from_fn(|k| unit[k] / scale[link * PARAMETERS_PER_LINK + k]))
            .collect(),
        scale,
    };
    let hessian_factor =
        problem
            .hessian
            .llt(faer::Side::Lower)
            .map_err(|_| IdentifyError::SolverFailed {
                problem: "physically consistent estimate".into(),
                status: "the data and prior Hessian is not positive definite".into(),
            })?;
    let solve_hessian = |v: &[f64]| -> Vec<f64> {
        let rhs = Mat::from_fn(v.len(), 1, |i, _| v[i]);
        let x = hessian_factor.solve(rhs.as_ref());
        (0..v.len()).map(|i| x[(i, 0)]).collect()
    };
    let minus_c: Vec<f64> = problem.linear.iter().map(|c| -c).collect();
    let y_free = solve_hessian(&minus_c);
    let reference = problem.objective(&y_free).max(1e-8 * torque_norm2);
    let target = options.relative_gap * reference;

    let (iterate, status, steps, gap) = solve(&problem, options, target, &solve_hessian);

    let x: Vec<f64> = iterate
        .y
        .iter()
        .zip(&problem.scale)
        .map(|(y, s)| y / s)
        .collect();
    let x_free: Vec<f64> = y_free
        .iter()
        .zip(&problem.scale)
        .map(|(y, s)| y / s)
        .collect();
    let mut model = prior.clone();
    let params = Parameters::<f64, N>::from_slice(&x[..PARAMETERS_PER_LINK * N])
        .expect("the layout has 13 parameters per joint");
    model.set_parameters(&params)?;
    let mut not_in_model = Vec::new();
    let standard = layout.standard_count();
    let mut offsets = [0.0; N];
    for (k, column) in layout.drive().columns(N).into_iter().enumerate() {
        match column {
            DriveColumn::Offset(j) => offsets[j] = x[standard + k],
            _ => not_in_model.push(layout.name(standard + k)),
        }
    }
    if layout.drive().torque_offsets {
        model.set_torque_offsets(&offsets)?;
    }
    let smallest = model
        .joints()
        .iter()
        .map(|j| {
            SymmetricEigen::new(j.body.pseudo_inertia())
                .eigenvalues
                .min()
        })
        .collect();
    let combined = equations.combined(None);
    let norm = torque_norm2.sqrt();
    Ok(ConsistentEstimate {
        model,
        relative_residual: residual_norm(combined.as_ref(), &x) / norm,
        unconstrained_relative_residual: residual_norm(combined.as_ref(), &x_free) / norm,
        parameters: x,
        not_in_model,
        smallest_pseudo_inertia_eigenvalue: smallest,
        status,
        newton_steps: steps,
        relative_gap: gap / reference,
    })
}

/// The interior-point iterations from a strictly feasible start; returns the last iterate,
/// the status, the iterations and the duality gap `f(y) − L(Z, z)`.
fn solve(
    problem: &Problem,
    options: &ConsistentOptions,
    target: f64,
    solve_hessian: &dyn Fn(&[f64]) -> Vec<f64>,
) -> (Iterate, SolverStatus, usize, f64) {
    let y = strictly_feasible_start(problem);
    let cones = (0..problem.links)
        .map(|i| problem.pseudo_inertia(&y, i))
        .collect::<Vec<_>>();
    // On the central path at μ0 = f(y0)/m: a complementarity gap the size of the objective.
    let mu0 = problem.objective(&y).max(target) / problem.degree();
    let cone_duals = cones
        .iter()
        .map(|s| s.try_inverse().unwrap_or_else(Matrix4::identity) * mu0)
        .collect();
    let duals = problem.nonnegative.iter().map(|&k| mu0 / y[k]).collect();
    let mut it = Iterate {
        y,
        cones,
        cone_duals,
        duals,
    };
    let n = problem.n();
    let mut short_steps = 0;
    let mut steps = 0;
    loop {
        let gradient = problem.gradient(&it.y);
        // The dual residual r_d = ∇f − Gᵀ(Z) − z; the gap f(y) − L(Z, z) = ⟨S,Z⟩ + sᵀz +
        // ½ r_dᵀ H⁻¹ r_d (the Lagrangian is quadratic with Hessian H), a sum of non-negative
        // terms, computed without cancellation.
        let mut adjoint = vec![0.0; n];
        problem.add_adjoint(&it.cone_duals, &it.duals, &mut adjoint);
        let residual: Vec<f64> = gradient.iter().zip(&adjoint).map(|(g, a)| g - a).collect();
        let correction: f64 = solve_hessian(&residual)
            .iter()
            .zip(&residual)
            .map(|(a, b)| a * b)
            .sum();
        let complementarity = it.complementarity(problem);
        let gap = complementarity + 0.5 * correction.max(0.0);
        if gap <= target {
            return (it, SolverStatus::Converged, steps, gap);
        }
        if steps >= options.max_newton_steps {
            return (it, SolverStatus::IterationLimit, steps, gap);
        }
        steps += 1;
        let Some(system) = NewtonSystem::new(problem, &it) else {
            return (it, SolverStatus::Stalled, steps, gap);
        };
        let mu = complementarity / problem.degree();
        // Predictor (affine scaling, σ = 0).
        let minus_gradient: Vec<f64> = gradient.iter().map(|g| -g).collect();
        let affine = system.direction(problem, &it, &minus_gradient, 0.0, None);
        let alpha_affine = affine.step_length(problem, &it);
        let mut trial = 0.0;
        for i in 0..problem.links {
            let s = it.cones[i] + affine.cones[i] * alpha_affine;
            let z = it.cone_duals[i] + affine.cone_duals[i] * alpha_affine;
            trial += s.component_mul(&z).sum();
        }
        for (k, &c) in problem.nonnegative.iter().enumerate() {
            let s = it.y[c] + alpha_affine * affine.dy[c];
            trial += s * (it.duals[k] + alpha_affine * affine.duals[k]);
        }
        let sigma = (trial.max(0.0) / complementarity).powi(3).min(1.0);
        // Corrector: centring at σμ and Mehrotra's second-order term ΔS_aff ΔZ_aff.
        let direction = system.direction(problem, &it, &minus_gradient, sigma * mu, Some(&affine));
        let alpha = (0.99 * direction.step_length(problem, &it)).min(1.0);
        if alpha < 1e-10 {
            short_steps += 1;
            if short_steps >= 3 {
                return (it, SolverStatus::Stalled, steps, gap);
            }
        } else {
            short_steps = 0;
        }
        for i in 0..n {
            it.y[i] += alpha * direction.dy[i];
        }
        for i in 0..problem.links {
            // Recomputed from y so that S = J(y) holds exactly, not up to accumulated steps.
            it.cones[i] = problem.pseudo_inertia(&it.y, i);
            it.cone_duals[i] = symmetric(it.cone_duals[i] + direction.cone_duals[i] * alpha);
        }
        for (z, dz) in it.duals.iter_mut().zip(&direction.duals) {
            *z += alpha * dz;
        }
    }
}

/// A search direction: `Δy`, and the matching `ΔS = G Δy`, `ΔZ`, `Δz`.
struct Direction {
    dy: Vec<f64>,
    cones: Vec<Matrix4<f64>>,
    cone_duals: Vec<Matrix4<f64>>,
    duals: Vec<f64>,
}

impl Direction {
    /// The largest step in `[0, 1]` keeping `S`, `Z`, `s` and `z` in their cones.
    fn step_length(&self, problem: &Problem, it: &Iterate) -> f64 {
        let mut alpha: f64 = 1.0;
        for i in 0..problem.links {
            alpha = alpha.min(psd_step(&it.cones[i], &self.cones[i]));
            alpha = alpha.min(psd_step(&it.cone_duals[i], &self.cone_duals[i]));
        }
        let ds: Vec<f64> = problem.nonnegative.iter().map(|&k| self.dy[k]).collect();
        alpha = alpha.min(orthant_step(it.slacks(problem), &ds));
        alpha.min(orthant_step(it.duals.iter().copied(), &self.duals))
    }
}

/// The factored reduced Newton matrix `H + M + D` of the HKM direction,
/// `M_kl = tr(B_k S⁻¹ B_l Z)` per link and `D = diag(z/s)`, Jacobi-scaled.
struct NewtonSystem {
    factor: faer::linalg::solvers::Llt<f64>,
    jacobi: Vec<f64>,
    cone_inverses: Vec<Matrix4<f64>>,
}

impl NewtonSystem {
    /// `None` when rounding has made the matrix indefinite beyond a small ridge.
    fn new(problem: &Problem, it: &Iterate) -> Option<Self> {
        let n = problem.n();
        let mut h = problem.hessian.clone();
        let mut cone_inverses = Vec::with_capacity(problem.links);
        for link in 0..problem.links {
            let inverse = it.cones[link].try_inverse()?;
            let base = link * PARAMETERS_PER_LINK;
            let left: Vec<Matrix4<f64>> =
                (0..10).map(|k| problem.basis[link][k] * inverse).collect();
            let right: Vec<Matrix4<f64>> = (0..10)
                .map(|l| problem.basis[link][l] * it.cone_duals[link])
                .collect();
            for k in 0..10 {
                for l in 0..10 {
                    // tr(X Y) = Σ X_ab Y_ba.
                    h[(base + k, base + l)] += left[k].component_mul(&right[l].transpose()).sum();
                }
            }
            cone_inverses.push(inverse);
        }
        for (i, &k) in problem.nonnegative.iter().enumerate() {
            h[(k, k)] += it.duals[i] / it.y[k];
        }
        // The data, barrier and complementarity parts differ by many decades near the
        // solution: unscaled Cholesky would turn that into rounding.
        let jacobi: Vec<f64> = (0..n)
            .map(|i| 1.0 / h[(i, i)].max(f64::MIN_POSITIVE).sqrt())
            .collect();
        let mut ridge = 0.0;
        loop {
            let scaled = Mat::from_fn(n, n, |i, j| {
                let v = 0.5 * (h[(i, j)] + h[(j, i)]) * jacobi[i] * jacobi[j];
                v + if i == j { ridge } else { 0.0 }
            });
            if let Ok(factor) = scaled.llt(faer::Side::Lower) {
                return Some(Self {
                    factor,
                    jacobi,
                    cone_inverses,
                });
            }
            ridge = if ridge == 0.0 { 1e-14 } else { ridge * 100.0 };
            if ridge > 1e-6 {
                return None;
            }
        }
    }

    /// The direction for complementarity target `σμ` (`0`: the predictor), with Mehrotra's
    /// second-order term from `affine` when given.
    fn direction(
        &self,
        problem: &Problem,
        it: &Iterate,
        minus_gradient: &[f64],
        centring: f64,
        affine: Option<&Direction>,
    ) -> Direction {
        let n = problem.n();
        // Per cone, P = σμ I − ΔS_aff ΔZ_aff; the right-hand side −∇f + Gᵀ(S⁻¹ P) + (σμ − Δs Δz)/s.
        let products: Vec<Matrix4<f64>> = (0..problem.links)
            .map(|i| {
                let second = affine.map_or(Matrix4::zeros(), |a| a.cones[i] * a.cone_duals[i]);
                Matrix4::identity() * centring - second
            })
            .collect();
        let orthant: Vec<f64> = problem
            .nonnegative
            .iter()
            .enumerate()
            .map(|(k, &c)| {
                let second = affine.map_or(0.0, |a| a.dy[c] * a.duals[k]);
                centring - second
            })
            .collect();
        let mut rhs = minus_gradient.to_vec();
        let weighted: Vec<Matrix4<f64>> = (0..problem.links)
            .map(|i| symmetric(self.cone_inverses[i] * products[i]))
            .collect();
        let drive: Vec<f64> = problem
            .nonnegative
            .iter()
            .zip(&orthant)
            .map(|(&k, p)| p / it.y[k])
            .collect();
        problem.add_adjoint(&weighted, &drive, &mut rhs);
        let b = Mat::from_fn(n, 1, |i, _| rhs[i] * self.jacobi[i]);
        let z = self.factor.solve(b.as_ref());
        let dy: Vec<f64> = (0..n).map(|i| z[(i, 0)] * self.jacobi[i]).collect();
        let cones = problem.cone_step(&dy);
        // ΔZ = S⁻¹(P − ΔS Z) − Z, symmetrised; Δz = (p − z Δs)/s − z.
        let cone_duals = (0..problem.links)
            .map(|i| {
                symmetric(self.cone_inverses[i] * (products[i] - cones[i] * it.cone_duals[i]))
                    - it.cone_duals[i]
            })
            .collect();
        let duals = problem
            .nonnegative
            .iter()
            .enumerate()
            .map(|(k, &c)| (orthant[k] - it.duals[k] * dy[c]) / it.y[c] - it.duals[k])
            .collect();
        Direction {
            dy,
            cones,
            cone_duals,
            duals,
        }
    }
}

/// The prior, moved inside the feasible set: each pseudo-inertia shifted by `δ·1₄` (adds mass
/// `δ` and `2δ` to each principal inertia) until clearly positive definite, and non-negative
/// parameters lifted off zero.
fn strictly_feasible_start(problem: &Problem) -> Vec<f64> {
    let mut y = problem.prior.clone();
    for link in 0..problem.links {
        let base = link * PARAMETERS_PER_LINK;
        let eig = SymmetricEigen::new(problem.pseudo_inertia(&y, link)).eigenvalues;
        let (low, high) = (eig.min(), eig.max().abs().max(1e-3));
        let delta = (1e-2 * high - low).max(0.0);
        y[base] += delta * problem.scale[base];
        for k in [4, 7, 9] {
            y[base + k] += 2.0 * delta * problem.scale[base + k];
        }
    }
    for &k in &problem.nonnegative {
        y[k] = y[k].max(0.0) + 1e-3;
    }
    y
}
