//! The drives of an arm, described once: per motor a torque constant (current to motor
//! torque), and the transmission from joints to motors. Industrial arms log motor encoder
//! angles and motor torques or currents; with gear ratios and coupled joints (a wrist whose last
//! motor also turns with the joint before it) the motor angles are `q_m = R q` for a constant
//! matrix `R`, and by the balance of power `q̇_mᵀ τ_m = q̇ᵀ τ` the joint torques are
//! `τ = Rᵀ τ_m`. A motor current `i` gives `τ_m = k_t i`.

use faer::Mat;
use faer::linalg::solvers::DenseSolveCore;

use crate::error::IdentifyError;
use crate::record::ExperimentRecord;

/// Which side of the gears a record's positions (and velocities, accelerations) were measured.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PositionSide {
    /// Motor encoders: `q = R⁻¹ q_m` (the default).
    #[default]
    Motor,
    /// Joint encoders: the positions are used as they are; only the torques are converted.
    Joint,
}

/// The drives: the linear map from joint to motor angles, `q_m = R q`, the side the positions
/// were measured on, and, when the log holds motor currents, each motor's torque constant.
#[derive(Clone, Debug, PartialEq)]
pub struct Transmission {
    ratio: Mat<f64>,
    torque_constants: Option<Vec<f64>>,
    positions: PositionSide,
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
        Self::checked(Mat::from_fn(
            n,
            n,
            |i, j| if i == j { ratios[i] } else { 0.0 },
        ))
    }

    /// Any coupling: `rows[m][j]` turns of motor `m` per turn of joint `j` (`q_m = R q`), a
    /// square, invertible matrix.
    pub fn from_matrix(rows: &[Vec<f64>]) -> Result<Self, IdentifyError> {
        let n = rows.len();
        for (m, row) in rows.iter().enumerate() {
            if row.len() != n {
                return Err(IdentifyError::LengthMismatch {
                    what: format!("transmission matrix row {} (one entry per joint)", m + 1),
                    expected: n,
                    found: row.len(),
                });
            }
            if let Some(j) = row.iter().position(|x| !x.is_finite()) {
                return Err(IdentifyError::InvalidArgument {
                    what: format!("transmission matrix entry ({}, {})", m + 1, j + 1),
                    value: row[j].to_string(),
                    expected: "a finite number".into(),
                });
            }
        }
        Self::checked(Mat::from_fn(n, n, |i, j| rows[i][j]))
    }

    fn checked(ratio: Mat<f64>) -> Result<Self, IdentifyError> {
        let n = ratio.nrows();
        if n == 0 {
            return Err(IdentifyError::LengthMismatch {
                what: "transmission (number of joints)".into(),
                expected: 1,
                found: 0,
            });
        }
        let transmission = Self {
            ratio,
            torque_constants: None,
            positions: PositionSide::Motor,
        };
        transmission.inverse()?;
        Ok(transmission)
    }

    /// `R⁻¹`, or an error when `R` is singular (a joint no motor moves): checked by the
    /// residual of `R R⁻¹ = I`, which a partial-pivot LU gets to rounding for any invertible
    /// matrix of gear ratios.
    fn inverse(&self) -> Result<Mat<f64>, IdentifyError> {
        let n = self.ratio.nrows();
        let inverse = self.ratio.partial_piv_lu().inverse();
        let product = &self.ratio * &inverse;
        let scale = (0..n)
            .flat_map(|i| (0..n).map(move |j| (i, j)))
            .fold(1.0_f64, |m, (i, j)| m.max(self.ratio[(i, j)].abs()));
        // Entry by entry, so a NaN (a singular pivot's inf times 0) is not lost in a max.
        let singular = (0..n).any(|i| {
            (0..n).any(|j| {
                let identity = if i == j { 1.0 } else { 0.0 };
                let d = (product[(i, j)] - identity).abs();
                d.is_nan() || d > 1e-9 * scale
            })
        });
        if singular {
            return Err(IdentifyError::InvalidArgument {
                what: "transmission matrix".into(),
                value: format!("{:?}", self.ratio),
                expected: "an invertible matrix (every joint turned by some motor)".into(),
            });
        }
        Ok(inverse)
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
        self.inverse()?;
        Ok(self)
    }

    /// The torque signal is motor currents (A): motor `m` gives `constants[m]` N·m per A.
    pub fn with_torque_constants(mut self, constants: &[f64]) -> Result<Self, IdentifyError> {
        let n = self.ratio.nrows();
        if constants.len() != n {
            return Err(IdentifyError::LengthMismatch {
                what: "torque constants (one per motor)".into(),
                expected: n,
                found: constants.len(),
            });
        }
        if let Some(m) = constants.iter().position(|k| !k.is_finite() || *k == 0.0) {
            return Err(IdentifyError::InvalidArgument {
                what: format!("torque constant of motor {}", m + 1),
                value: constants[m].to_string(),
                expected: "a finite, non-zero number of N·m per A".into(),
            });
        }
        self.torque_constants = Some(constants.to_vec());
        Ok(self)
    }

    /// The side the positions were measured on (default [`PositionSide::Motor`]).
    pub fn with_positions_on(mut self, side: PositionSide) -> Self {
        self.positions = side;
        self
    }

    /// `R`, with `q_m = R q`.
    pub fn matrix(&self) -> &Mat<f64> {
        &self.ratio
    }

    /// The torque constants (N·m/A), when the torque signal is currents.
    pub fn torque_constants(&self) -> Option<&[f64]> {
        self.torque_constants.as_deref()
    }

    /// The side the positions were measured on.
    pub fn positions(&self) -> PositionSide {
        self.positions
    }

    /// The number of joints (and motors).
    pub fn dof(&self) -> usize {
        self.ratio.nrows()
    }

    /// Converts a record of motor-side signals into joint-side ones: positions, and measured
    /// velocities and accelerations, by `R⁻¹` (unless they are on the joint side already);
    /// currents to motor torques by the torque constants, motor torques to joint torques by
    /// `Rᵀ`.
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
        let inverse = self.inverse()?;
        let kinematic = |x: &[Vec<f64>]| match self.positions {
            PositionSide::Motor => mix(&inverse, x, false),
            PositionSide::Joint => x.to_vec(),
        };
        let tau = record.tau().map(|t| {
            let motor: Vec<Vec<f64>> = match &self.torque_constants {
                Some(k) => t
                    .iter()
                    .zip(k)
                    .map(|(i, k)| i.iter().map(|x| k * x).collect())
                    .collect(),
                None => t.to_vec(),
            };
            mix(&self.ratio, &motor, true)
        });
        let mut joint = ExperimentRecord::new(record.time().to_vec(), kinematic(record.q()))?;
        if let Some(qd) = record.qd() {
            joint = joint.with_velocities(kinematic(qd))?;
        }
        if let Some(qdd) = record.qdd() {
            joint = joint.with_accelerations(kinematic(qdd))?;
        }
        if let Some(tau) = tau {
            joint = joint.with_torques(tau)?;
        }
        Ok(joint)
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

    #[test]
    fn currents_and_joint_side_positions() {
        // Joint encoders, motor currents: q unchanged, τ = Rᵀ (k ∘ i).
        let t = Transmission::from_matrix(&[vec![2.0, 0.0], vec![3.0, 3.0]])
            .unwrap()
            .with_torque_constants(&[0.5, 0.25])
            .unwrap()
            .with_positions_on(PositionSide::Joint);
        let rec = ExperimentRecord::new(vec![0.0, 1.0], vec![vec![0.1, 0.2], vec![0.3, 0.4]])
            .unwrap()
            .with_velocities(vec![vec![1.0, 1.0], vec![2.0, 2.0]])
            .unwrap()
            .with_torques(vec![vec![2.0, 2.0], vec![8.0, 8.0]])
            .unwrap();
        let joint = t.to_joint_side(rec).unwrap();
        assert_eq!(joint.q()[1], [0.3, 0.4]);
        assert_eq!(joint.qd().unwrap()[0], [1.0, 1.0]);
        // Motor torques (1, 2), as in the round trip above: joint torques (8, 6).
        assert_eq!(joint.tau().unwrap()[0][0], 8.0);
        assert_eq!(joint.tau().unwrap()[1][0], 6.0);
        // A singular coupling (both motors on joint 1 only) and a bad constant are refused.
        let e = Transmission::from_matrix(&[vec![1.0, 0.0], vec![1.0, 0.0]]).unwrap_err();
        assert!(e.to_string().contains("invertible"), "{e}");
        let e = t.with_torque_constants(&[1.0, f64::NAN]).unwrap_err();
        assert!(e.to_string().contains("torque constant of motor 2"), "{e}");
    }
}
