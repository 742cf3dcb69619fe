//! The excitation trajectory of equation (10), corrected (docs/ARCHITECTURE.md, "Errata",
//! items 1 and 2): per joint `i`,
//!
//! `q_i(t)  = q_i0 + Σ_l [a_il/(w_f l) sin(w_f l t) − b_il/(w_f l) cos(w_f l t)]`,
//! `q̇_i(t)  = Σ_l [a_il cos(w_f l t) + b_il sin(w_f l t)]`,
//! `q̈_i(t)  = w_f Σ_l l [−a_il sin(w_f l t) + b_il cos(w_f l t)]`,
//!
//! linear in the coefficients `x_i = [a_i1 … a_iL, b_i1 … b_iL, q_i0]`, which is what makes the
//! limits (12)–(14) on a time grid and the boundary conditions (15)–(17),
//! `q_i(0) = q_i0 − Σ b_il/(w_f l)`, `q̇_i(0) = Σ a_il`, `q̈_i(0) = w_f Σ l b_il`, linear
//! constraints on `x`.
//!
//! Its evaluation is the controllers' (`zerog_controllers::fourier_joint`), so the trajectory
//! designed here is, sample for sample, the reference a controller runs; [`basis`] is the same
//! series as a linear map of the coefficients, for the optimiser's constraints.

/// A finite Fourier series per joint with a common fundamental.
#[derive(Clone, Debug, PartialEq)]
pub struct FourierTrajectory {
    /// The fundamental `w_f` [rad/s]; the trajectory repeats every `2π/w_f`.
    pub fundamental: f64,
    /// `a[i][l−1]`: cosine amplitudes of joint `i`'s velocity [rad/s].
    pub a: Vec<Vec<f64>>,
    /// `b[i][l−1]`: sine amplitudes of joint `i`'s velocity [rad/s].
    pub b: Vec<Vec<f64>>,
    /// `q_i0`, the offsets (rad).
    pub offset: Vec<f64>,
}

/// Which signal a basis row gives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Derivative {
    /// `q`.
    Position,
    /// `q̇`.
    Velocity,
    /// `q̈`.
    Acceleration,
}

/// The row `φ(t)` with `signal_i(t) = φ(t) · x_i` for `x_i = [a_1…a_L, b_1…b_L, q0]`.
pub fn basis(fundamental: f64, harmonics: usize, t: f64, derivative: Derivative) -> Vec<f64> {
    let mut row = vec![0.0; 2 * harmonics + 1];
    for l in 1..=harmonics {
        let wl = fundamental * l as f64;
        let (s, c) = (wl * t).sin_cos();
        let (ra, rb) = match derivative {
            Derivative::Position => (s / wl, -c / wl),
            Derivative::Velocity => (c, s),
            Derivative::Acceleration => (-wl * s, wl * c),
        };
        row[l - 1] = ra;
        row[harmonics + l - 1] = rb;
    }
    if derivative == Derivative::Position {
        row[2 * harmonics] = 1.0;
    }
    row
}

impl FourierTrajectory {
    /// The trajectory of coefficient vectors `x` (one per joint, `2L+1` each).
    pub fn from_coefficients(fundamental: f64, harmonics: usize, x: &[Vec<f64>]) -> Self {
        Self {
            fundamental,
            a: x.iter().map(|xi| xi[..harmonics].to_vec()).collect(),
            b: x.iter()
                .map(|xi| xi[harmonics..2 * harmonics].to_vec())
                .collect(),
            offset: x.iter().map(|xi| xi[2 * harmonics]).collect(),
        }
    }

    /// The coefficient vectors `x_i`.
    pub fn coefficients(&self) -> Vec<Vec<f64>> {
        (0..self.dof())
            .map(|i| {
                let mut x = self.a[i].clone();
                x.extend_from_slice(&self.b[i]);
                x.push(self.offset[i]);
                x
            })
            .collect()
    }

    /// The number of joints.
    pub fn dof(&self) -> usize {
        self.offset.len()
    }

    /// The number of harmonics `L`.
    pub fn harmonics(&self) -> usize {
        self.a.first().map_or(0, Vec::len)
    }

    /// The period `2π / w_f` (s).
    pub fn period(&self) -> f64 {
        2.0 * std::f64::consts::PI / self.fundamental
    }

    /// One signal of every joint at time `t`.
    pub fn evaluate(&self, t: f64, derivative: Derivative) -> Vec<f64> {
        let signal = match derivative {
            Derivative::Position => 0,
            Derivative::Velocity => 1,
            Derivative::Acceleration => 2,
        };
        let evaluator = Evaluator::new(self);
        let mut harmonics = evaluator.harmonics();
        evaluator.at(t, &mut harmonics);
        (0..self.dof())
            .map(|i| evaluator.joint(self, i, &harmonics)[signal])
            .collect()
    }

    /// `[q, q̇, q̈]` at `times`, joint by joint (`q[j][k]`).
    pub fn sample(&self, times: &[f64]) -> [Vec<Vec<f64>>; 3] {
        let evaluator = Evaluator::new(self);
        let mut harmonics = evaluator.harmonics();
        let mut out: [Vec<Vec<f64>>; 3] =
            core::array::from_fn(|_| vec![Vec::with_capacity(times.len()); self.dof()]);
        for &t in times {
            evaluator.at(t, &mut harmonics);
            for i in 0..self.dof() {
                let values = evaluator.joint(self, i, &harmonics);
                for (signal, value) in out.iter_mut().zip(values) {
                    signal[i].push(value);
                }
            }
        }
        out
    }
}

/// What the controllers' evaluation needs besides the coefficients: `1/(w_f l)` and `w_f l`.
struct Evaluator {
    fundamental: f64,
    inverse_frequency: Vec<f64>,
    frequency: Vec<f64>,
}

impl Evaluator {
    fn new(trajectory: &FourierTrajectory) -> Self {
        let frequency: Vec<f64> = (1..=trajectory.harmonics())
            .map(|l| trajectory.fundamental * l as f64)
            .collect();
        Self {
            fundamental: trajectory.fundamental,
            inverse_frequency: frequency.iter().map(|w| 1.0 / w).collect(),
            frequency,
        }
    }

    /// Room for the sines and cosines of every harmonic.
    fn harmonics(&self) -> [Vec<f64>; 2] {
        [
            vec![0.0; self.frequency.len()],
            vec![0.0; self.frequency.len()],
        ]
    }

    /// The sines and cosines at `t`.
    fn at(&self, t: f64, [sines, cosines]: &mut [Vec<f64>; 2]) {
        zerog_controllers::fourier_harmonics(self.fundamental * t, sines, cosines);
    }

    /// `[q, q̇, q̈]` of joint `i` at the instant of `harmonics`.
    fn joint(
        &self,
        trajectory: &FourierTrajectory,
        i: usize,
        [sines, cosines]: &[Vec<f64>; 2],
    ) -> [f64; 3] {
        let [q, qd, qdd] = zerog_controllers::fourier_joint(
            &trajectory.a[i],
            &trajectory.b[i],
            sines,
            cosines,
            &self.inverse_frequency,
            &self.frequency,
        );
        [trajectory.offset[i] + q, qd, qdd]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn example() -> FourierTrajectory {
        FourierTrajectory {
            fundamental: 0.7,
            a: vec![vec![0.3, -0.2, 0.1], vec![0.05, 0.0, -0.4]],
            b: vec![vec![-0.1, 0.25, 0.2], vec![0.3, 0.1, 0.0]],
            offset: vec![0.2, -0.5],
        }
    }

    #[test]
    fn derivatives_agree_with_finite_differences_of_q() {
        let traj = example();
        let h = 1e-4;
        for t in [0.0, 1.3, 4.0, 8.8] {
            let q = |t| traj.evaluate(t, Derivative::Position);
            let (qm, q0, qp) = (q(t - h), q(t), q(t + h));
            let v = traj.evaluate(t, Derivative::Velocity);
            let a = traj.evaluate(t, Derivative::Acceleration);
            for j in 0..2 {
                // Central differences err by h²/6 q''' and h²/12 q'''' (|q⁽ᵏ⁾| < 10 here),
                // plus rounding 4ε|q|/h² for the second difference.
                let fd_v = (qp[j] - qm[j]) / (2.0 * h);
                let fd_a = (qp[j] - 2.0 * q0[j] + qm[j]) / (h * h);
                assert!((fd_v - v[j]).abs() < 2e-8, "t {t} joint {j}");
                assert!(
                    (fd_a - a[j]).abs() < 1e-6,
                    "t {t} joint {j}: {fd_a} vs {}",
                    a[j]
                );
            }
        }
    }

    #[test]
    fn boundary_values_of_equations_15_to_17() {
        let traj = example();
        let q = traj.evaluate(0.0, Derivative::Position);
        let v = traj.evaluate(0.0, Derivative::Velocity);
        let a = traj.evaluate(0.0, Derivative::Acceleration);
        for j in 0..2 {
            let l = |k: usize| (k + 1) as f64;
            let q0: f64 = traj.offset[j] - (0..3).map(|k| traj.b[j][k] / (0.7 * l(k))).sum::<f64>();
            let v0: f64 = traj.a[j].iter().sum();
            let a0: f64 = 0.7 * (0..3).map(|k| l(k) * traj.b[j][k]).sum::<f64>();
            assert!((q[j] - q0).abs() < 1e-15 && (v[j] - v0).abs() < 1e-15);
            assert!((a[j] - a0).abs() < 1e-15);
        }
    }
}
