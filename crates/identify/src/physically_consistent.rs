//! A physically consistent estimate: all 13 parameters of every link (and the drive columns),
//! fitted to the compressed data under the constraints that make them a real arm, each link's
//! 4×4 pseudo-inertia `[[½tr(I)1 − I, h], [hᵀ, m]]` positive semidefinite (Wensing, Kim,
//! Slotine 2017: exactly the inertias of some mass distribution), and armatures, drive
//! inertias and friction coefficients non-negative, with an optional pull toward a prior:
//!
//! `min ‖R [x; −1]‖² + λ Σ_k s_k² (x_k − x0_k)²   s.t.  J_i(x) ⪰ 0,  x_k ≥ 0 (drive terms)`.
//!
//! The data term is the QR-compressed one, so the size is set by the parameters, not the
//! samples. The problem is solved by a primal log-barrier interior-point method (Boyd &
//! Vandenberghe ch. 11): damped Newton steps on `t·f(x) − Σ log det J_i − Σ log x_k` for
//! `t = t0, 10 t0, …` until the duality gap `m/t` is below the tolerance. Variables are scaled
//! by the data column norms `s_k` so the Hessian is well conditioned. Every iterate is
//! strictly feasible, so the result always makes a valid model. (clarabel's PSD cones need a
//! system BLAS/LAPACK, which this project does not build with; the problem is small and dense
//! enough that a dedicated barrier method is both simpler and exact.)

use faer::Mat;
use faer::linalg::solvers::Solve;
use zerog_dynamics::nalgebra::Matrix4;
use zerog_dynamics::{Model, PARAMETERS_PER_LINK, Parameters};

use crate::compression::{CompressedEquations, residual_norm};
use crate::error::{IdentifyError, require};

/// Options of [`physically_consistent_estimate`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConsistentOptions {
    /// `λ`, the pull toward the prior relative to the data (each parameter weighted by the
    /// norm of its data column, so the pull is in torque units). A small positive value
    /// (default 1e-6) only fixes what the data cannot see; larger values trust the prior more.
    pub prior_weight: f64,
    /// Stop when the duality gap is below this times `‖τ‖²` (default 1e-10).
    pub relative_gap: f64,
    /// Newton steps allowed in all (default 500).
    pub max_newton_steps: usize,
}

impl Default for ConsistentOptions {
    fn default() -> Self {
        Self {
            prior_weight: 1e-6,
            relative_gap: 1e-10,
            max_newton_steps: 500,
        }
    }
}

/// The result of [`physically_consistent_estimate`].
#[derive(Clone, Debug)]
pub struct ConsistentEstimate<const N: usize> {
    /// The prior model with the estimated inertias, armatures and friction: ready for the
    /// controllers.
    pub model: Model<f64, N>,
    /// All estimated parameters, in the layout's column order (drive columns included).
    pub parameters: Vec<f64>,
    /// Per link, the smallest eigenvalue of the pseudo-inertia (≥ 0).
    pub smallest_pseudo_inertia_eigenvalue: Vec<f64>,
    /// `‖τ − W x‖ / ‖τ‖`.
    pub relative_residual: f64,
    /// Newton steps taken.
    pub newton_steps: usize,
    /// The duality gap bound reached, relative to `‖τ‖²`.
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

/// The problem in scaled variables `y_k = s_k x_k`.
struct Problem {
    /// `R` of `[W τ]` with its first `n` columns divided by `s`.
    r: Mat<f64>,
    /// `AᵀA` and `Aᵀb` of that `R = [A b]`, fixed for the whole solve.
    ata: Mat<f64>,
    atb: Vec<f64>,
    scale: Vec<f64>,
    prior: Vec<f64>,
    weight: f64,
    links: usize,
    nonnegative: Vec<usize>,
    basis: [Matrix4<f64>; 10],
}

impl Problem {
    fn n(&self) -> usize {
        self.scale.len()
    }

    fn pseudo_inertia(&self, y: &[f64], link: usize) -> Matrix4<f64> {
        let base = link * PARAMETERS_PER_LINK;
        let mut j = Matrix4::zeros();
        for k in 0..10 {
            j += self.basis[k] * (y[base + k] / self.scale[base + k]);
        }
        j
    }

    /// `f(y)`: data misfit plus prior pull.
    fn objective(&self, y: &[f64]) -> f64 {
        let data = residual_norm(self.r.as_ref(), y).powi(2);
        let prior: f64 = y
            .iter()
            .zip(&self.prior)
            .map(|(a, b)| (a - b).powi(2))
            .sum();
        data + self.weight * prior
    }

    /// The barrier `−Σ log det J_i − Σ log x_k`, or `None` outside the interior.
    fn barrier(&self, y: &[f64]) -> Option<f64> {
        let mut value = 0.0;
        for i in 0..self.links {
            let chol = self.pseudo_inertia(y, i).cholesky()?;
            let l = chol.l();
            value -= 2.0 * (0..4).map(|k| l[(k, k)].ln()).sum::<f64>();
        }
        for &k in &self.nonnegative {
            if y[k] <= 0.0 {
                return None;
            }
            value -= y[k].ln();
        }
        value.is_finite().then_some(value)
    }

    /// Gradient and Hessian of `t·f + barrier` at an interior `y`.
    fn derivatives(&self, y: &[f64], t: f64) -> (Vec<f64>, Mat<f64>) {
        let n = self.n();
        let mut g: Vec<f64> = (0..n)
            .map(|c| {
                let data: f64 = (0..n).map(|k| self.ata[(c, k)] * y[k]).sum::<f64>() - self.atb[c];
                2.0 * t * (data + self.weight * (y[c] - self.prior[c]))
            })
            .collect();
        let mut h = Mat::from_fn(n, n, |i, j| {
            2.0 * t * (self.ata[(i, j)] + if i == j { self.weight } else { 0.0 })
        });
        for link in 0..self.links {
            let base = link * PARAMETERS_PER_LINK;
            let inverse = self
                .pseudo_inertia(y, link)
                .try_inverse()
                .unwrap_or_else(Matrix4::zeros);
            // In y: ∂J/∂y_k = E_k / s_k.
            let scaled: Vec<Matrix4<f64>> = (0..10)
                .map(|k| inverse * self.basis[k] / self.scale[base + k])
                .collect();
            for k in 0..10 {
                g[base + k] -= scaled[k].trace();
                for l in 0..10 {
                    h[(base + k, base + l)] += (scaled[k] * scaled[l]).trace();
                }
            }
        }
        for &k in &self.nonnegative {
            g[k] -= 1.0 / y[k];
            h[(k, k)] += 1.0 / (y[k] * y[k]);
        }
        (g, h)
    }
}

/// Fits a physically consistent model to `equations`, starting from (and pulled toward) the
/// parameters of `prior` (drive columns start at zero, non-negative ones slightly above).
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
    // them as firmly as a typical parameter (a tiny scale would let the barrier push them far
    // out and cost hundreds of Newton steps to come back).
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
    let a = r.as_ref().subcols(0, n);
    let ata = a.transpose() * a;
    let atb = (0..n)
        .map(|c| (0..r.nrows()).map(|i| r[(i, c)] * r[(i, n)]).sum())
        .collect();
    let problem = Problem {
        ata,
        atb,
        r,
        prior: x_prior.iter().zip(&scale).map(|(x, s)| x * s).collect(),
        weight: options.prior_weight.max(1e-12),
        links: N,
        nonnegative,
        basis: pseudo_inertia_basis(),
        scale,
    };
    let mut y = strictly_feasible_start(&problem, &x_prior);
    let barrier_degree = (4 * N + problem.nonnegative.len()) as f64;
    let target_gap = options.relative_gap * torque_norm2;
    // t0 balances the data and barrier gradients at the start.
    let mut t = barrier_degree / problem.objective(&y).max(1e-300);
    let mut steps = 0;
    loop {
        steps += center(&problem, &mut y, t, options.max_newton_steps - steps)?;
        if barrier_degree / t < target_gap {
            break;
        }
        if steps >= options.max_newton_steps {
            return Err(IdentifyError::SolverFailed {
                problem: "physically consistent estimate".into(),
                status: format!(
                    "{steps} Newton steps, duality gap {:.3e} of ‖τ‖²",
                    barrier_degree / t / torque_norm2
                ),
            });
        }
        t *= 10.0;
    }
    let x: Vec<f64> = y.iter().zip(&problem.scale).map(|(y, s)| y / s).collect();
    let mut model = prior.clone();
    let params = Parameters::<f64, N>::from_slice(&x[..PARAMETERS_PER_LINK * N])
        .expect("the layout has 13 parameters per joint");
    model.set_parameters(&params)?;
    let smallest = model
        .joints()
        .iter()
        .map(|j| {
            zerog_dynamics::nalgebra::SymmetricEigen::new(j.body.pseudo_inertia())
                .eigenvalues
                .min()
        })
        .collect();
    let residual = residual_norm(equations.combined(None).as_ref(), &x);
    Ok(ConsistentEstimate {
        model,
        parameters: x,
        smallest_pseudo_inertia_eigenvalue: smallest,
        relative_residual: residual / torque_norm2.sqrt(),
        newton_steps: steps,
        relative_gap: barrier_degree / t / torque_norm2,
    })
}

/// The prior, moved inside the feasible set: each pseudo-inertia shifted by `δ·1₄` (adds mass
/// `δ` and `2δ` to each principal inertia) until clearly positive definite, and non-negative
/// parameters lifted off zero.
fn strictly_feasible_start(problem: &Problem, x_prior: &[f64]) -> Vec<f64> {
    let mut x = x_prior.to_vec();
    for link in 0..problem.links {
        let base = link * PARAMETERS_PER_LINK;
        let y: Vec<f64> = x.iter().zip(&problem.scale).map(|(x, s)| x * s).collect();
        let eig = zerog_dynamics::nalgebra::SymmetricEigen::new(problem.pseudo_inertia(&y, link))
            .eigenvalues;
        let (low, high) = (eig.min(), eig.max().abs().max(1e-3));
        let delta = (1e-2 * high - low).max(0.0);
        x[base] += delta;
        for k in [4, 7, 9] {
            x[base + k] += 2.0 * delta;
        }
    }
    let mut y: Vec<f64> = x.iter().zip(&problem.scale).map(|(x, s)| x * s).collect();
    for &k in &problem.nonnegative {
        y[k] = y[k].max(0.0) + 1e-3;
    }
    y
}

/// Solves `H Δ = −g` by Cholesky of the Jacobi-scaled `D H D` (`D = diag(H)^-½`): the
/// barrier and data parts of `H` differ by many decades, which unscaled Cholesky would turn
/// into rounding. A tiny ridge is added if rounding still breaks positive definiteness.
fn newton_direction(h: &Mat<f64>, g: &[f64]) -> Result<Mat<f64>, IdentifyError> {
    let n = g.len();
    let d: Vec<f64> = (0..n)
        .map(|i| 1.0 / h[(i, i)].max(f64::MIN_POSITIVE).sqrt())
        .collect();
    let rhs = Mat::from_fn(n, 1, |i, _| -g[i] * d[i]);
    let mut ridge = 0.0;
    loop {
        let scaled = Mat::from_fn(n, n, |i, j| {
            h[(i, j)] * d[i] * d[j] + if i == j { ridge } else { 0.0 }
        });
        if let Ok(llt) = scaled.llt(faer::Side::Lower) {
            let z = llt.solve(rhs.as_ref());
            return Ok(Mat::from_fn(n, 1, |i, _| z[(i, 0)] * d[i]));
        }
        ridge = if ridge == 0.0 { 1e-12 } else { ridge * 100.0 };
        if ridge > 1e-4 {
            return Err(IdentifyError::SolverFailed {
                problem: "physically consistent estimate (Newton system)".into(),
                status: "the Newton matrix is not positive definite".into(),
            });
        }
    }
}

/// Damped Newton on `t·f + barrier` from the interior point `y`; returns the steps taken.
fn center(
    problem: &Problem,
    y: &mut Vec<f64>,
    t: f64,
    budget: usize,
) -> Result<usize, IdentifyError> {
    let value = |y: &[f64]| problem.barrier(y).map(|b| t * problem.objective(y) + b);
    let mut current = value(y).ok_or_else(|| IdentifyError::SolverFailed {
        problem: "physically consistent estimate".into(),
        status: "the start is not strictly feasible".into(),
    })?;
    for step in 0..budget {
        let (g, h) = problem.derivatives(y, t);
        let n = g.len();
        let direction = newton_direction(&h, &g)?;
        let decrement: f64 = (0..n).map(|i| -g[i] * direction[(i, 0)]).sum();
        if decrement / 2.0 < 1e-9 {
            return Ok(step);
        }
        // Backtracking: stay strictly inside, then the Armijo condition.
        let mut alpha = 1.0;
        loop {
            let trial: Vec<f64> = (0..n).map(|i| y[i] + alpha * direction[(i, 0)]).collect();
            if let Some(v) = value(&trial)
                && v <= current - 0.25 * alpha * decrement
            {
                *y = trial;
                current = v;
                break;
            }
            alpha *= 0.5;
            if alpha < 1e-12 {
                return Ok(step + 1);
            }
        }
    }
    Ok(budget)
}
