//! Motor-side signals to joint-side ones. Industrial arms log motor encoder angles and motor
//! torques; with gear ratios and coupled joints (a wrist whose last motor also turns with the
//! joint before it) the motor angles are `q_m = R q` for a constant matrix `R`, and by the
//! balance of power `q̇_mᵀ τ_m = q̇ᵀ τ` the joint torques are `τ = Rᵀ τ_m`.

use faer::Mat;
use faer::linalg::solvers::DenseSolveCore;

use crate::error::IdentifyError;
use crate::record::ExperimentRecord;

/// The linear map from joint to motor angles, `q_m = R q`.
#[derive(Clone, Debug, PartialEq)]
pub struct Transmission {
    ratio: Mat<f64>,
}

impl Transmission {
    /// Independent joints, motor `j` turning `ratios[j]` times per turn of joint `j` (a
    /// negative ratio reverses the direction).
    pub fn from_ratios(ratios: &[f64]) -> Result<Self, IdentifyError> {
        for (j, r) in ratios.iter().enumerate() {
            if !r.is_finite() || *r == 0.0 {
                return Err(IdentifyError::InvalidArgument {
                    what: format!("gear ratio of joint {}", j + 1),
                    value: r.to_string(),
                    expected: "a finite, non-zero number".into(),
                });
            }
        }
        let n = ratios.len();
        Ok(Self {
            ratio: Mat::from_fn(n, n, |i, j| if i == j { ratios[i] } else { 0.0 }),
        })
    }

    /// Adds a coupling: motor `motor` also turns `ratio` times per turn of joint `joint`
    /// (0-based). The Stäubli TX40's wrist is `from_ratios(N)?.with_coupling(5, 4, N[5])`.
    pub fn with_coupling(
        mut self,
        motor: usize,
        joint: usize,
        ratio: f64,
    ) -> Result<Self, IdentifyError> {
        let n = self.ratio.nrows();
        if motor >= n || joint >= n || motor == joint || !ratio.is_finite() {
            return Err(IdentifyError::InvalidArgument {
                what: "transmission coupling".into(),
                value: format!("motor {motor}, joint {joint}, ratio {ratio}"),
                expected: format!("two different indices below {n} and a finite ratio"),
            });
        }
        self.ratio[(motor, joint)] = ratio;
        Ok(self)
    }

    /// `R`, with `q_m = R q`.
    pub fn matrix(&self) -> &Mat<f64> {
        &self.ratio
    }

    /// Converts a record of motor angles (and motor torques) into joint positions (and joint
    /// torques). Velocities and accelerations, if any, are dropped: derive them after.
    pub fn to_joint_side(
        &self,
        record: ExperimentRecord,
    ) -> Result<ExperimentRecord, IdentifyError> {
        let n = self.ratio.nrows();
        if record.dof() != n {
            return Err(IdentifyError::LengthMismatch {
                what: "transmission (number of joints of the record)".into(),
                expected: n,
                found: record.dof(),
            });
        }
        let inverse = self.ratio.partial_piv_lu().inverse();
        let q = mix(&inverse, record.q(), false);
        let tau = record.tau().map(|t| mix(&self.ratio, t, true));
        record.map_signals(q, tau)
    }
}

/// `out_i(k) = Σ_j A_ij x_j(k)` (or with `Aᵀ`).
fn mix(a: &Mat<f64>, x: &[Vec<f64>], transpose: bool) -> Vec<Vec<f64>> {
    let n = a.nrows();
    let len = x[0].len();
    (0..n)
        .map(|i| {
            let mut out = vec![0.0; len];
            for (j, xj) in x.iter().enumerate() {
                let c = if transpose { a[(j, i)] } else { a[(i, j)] };
                if c != 0.0 {
                    out.iter_mut().zip(xj).for_each(|(o, v)| *o += c * v);
                }
            }
            out
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coupled_wrist_round_trip() {
        // R = [[2, 0], [3, 3]]: motor 2 turns with both joints. Joint angles (0.5, 0.25) give
        // motor angles (1, 2.25); motor torques (1, 2) give joint torques Rᵀ (1, 2) = (8, 6).
        let t = Transmission::from_ratios(&[2.0, 3.0])
            .unwrap()
            .with_coupling(1, 0, 3.0)
            .unwrap();
        let rec = ExperimentRecord::new(vec![0.0, 1.0], vec![vec![1.0, 1.0], vec![2.25, 2.25]])
            .unwrap()
            .with_torques(vec![vec![1.0, 1.0], vec![2.0, 2.0]])
            .unwrap();
        let joint = t.to_joint_side(rec).unwrap();
        assert!((joint.q()[0][0] - 0.5).abs() < 1e-15);
        assert!((joint.q()[1][0] - 0.25).abs() < 1e-15);
        assert_eq!(joint.tau().unwrap()[0][0], 2.0 * 1.0 + 3.0 * 2.0);
        assert_eq!(joint.tau().unwrap()[1][0], 3.0 * 2.0);
        assert!(Transmission::from_ratios(&[1.0, 0.0]).is_err());
    }
}
