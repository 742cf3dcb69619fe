//! Drive terms real arms need beyond the 13 parameters per link (item 7 of the issue), as extra
//! regressor columns: a constant torque offset per joint (current-sensor offset, gravity
//! compensation springs at rest) and coupled drives, a motor whose angle is a sum of joint
//! angles `s = Σ c_k q_k` (the Stäubli TX40's last motor turns with `q5 + q6`). Such a motor's
//! inertia and friction `Ia_m s̈ + fv_m ṡ + fc_m sign(ṡ)` reach joint `k` multiplied by `c_k`
//! (the transpose of the motion map, by the balance of power).

use zerog_dynamics::Real;

/// A motor driving a linear combination of joints.
#[derive(Clone, Debug, PartialEq)]
pub struct CoupledDrive {
    /// Suffix of its parameter names: `Ia{name}`, `fv{name}`, `fc{name}` (e.g. `"m6"`).
    pub name: String,
    /// `c_k` of `s = Σ c_k q_k`, one per joint (zero for joints it does not turn with).
    pub coefficients: Vec<f64>,
}

impl CoupledDrive {
    /// A drive turning with the sum of `joints` (0-based), as a coupled wrist does.
    pub fn sum_of(name: &str, joints: &[usize], dof: usize) -> Self {
        let mut coefficients = vec![0.0; dof];
        for &j in joints {
            coefficients[j] = 1.0;
        }
        Self {
            name: name.to_string(),
            coefficients,
        }
    }

    fn motion(&self, x: &[f64]) -> f64 {
        self.coefficients.iter().zip(x).map(|(c, v)| c * v).sum()
    }
}

/// The optional drive columns appended after the `13·n` standard ones.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DriveTerms {
    /// One constant torque offset per joint, `off1 … offn`.
    pub torque_offsets: bool,
    /// Coupled drives, three columns each.
    pub coupled: Vec<CoupledDrive>,
}

/// What a drive column stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DriveColumn {
    /// Torque offset of joint `j` (0-based).
    Offset(usize),
    /// Inertia of coupled drive `d`.
    CoupledInertia(usize),
    /// Viscous friction of coupled drive `d`.
    CoupledViscous(usize),
    /// Coulomb friction of coupled drive `d`.
    CoupledCoulomb(usize),
}

impl DriveTerms {
    /// No extra columns.
    pub fn none() -> Self {
        Self::default()
    }

    /// The columns, in order, for an arm with `dof` joints.
    pub fn columns(&self, dof: usize) -> Vec<DriveColumn> {
        let mut out = Vec::new();
        if self.torque_offsets {
            out.extend((0..dof).map(DriveColumn::Offset));
        }
        for d in 0..self.coupled.len() {
            out.extend([
                DriveColumn::CoupledInertia(d),
                DriveColumn::CoupledViscous(d),
                DriveColumn::CoupledCoulomb(d),
            ]);
        }
        out
    }

    /// The number of extra columns.
    pub fn count(&self, dof: usize) -> usize {
        usize::from(self.torque_offsets) * dof + 3 * self.coupled.len()
    }

    /// The parameter name of a column.
    pub fn name(&self, column: DriveColumn) -> String {
        match column {
            DriveColumn::Offset(j) => format!("off{}", j + 1),
            DriveColumn::CoupledInertia(d) => format!("Ia{}", self.coupled[d].name),
            DriveColumn::CoupledViscous(d) => format!("fv{}", self.coupled[d].name),
            DriveColumn::CoupledCoulomb(d) => format!("fc{}", self.coupled[d].name),
        }
    }

    /// Writes the `count(dof)` drive entries of torque row `joint` at one sample.
    pub fn write_row(&self, joint: usize, qd: &[f64], qdd: &[f64], out: &mut [f64]) {
        let dof = qd.len();
        let mut k = 0;
        if self.torque_offsets {
            for j in 0..dof {
                out[k] = if j == joint { 1.0 } else { 0.0 };
                k += 1;
            }
        }
        for d in &self.coupled {
            let c = d.coefficients[joint];
            let speed = d.motion(qd);
            out[k] = c * d.motion(qdd);
            out[k + 1] = c * speed;
            out[k + 2] = c * speed.sign_or_zero();
            k += 3;
        }
    }

    /// Checks the coupled drives against the number of joints.
    pub fn check(&self, dof: usize) -> Result<(), crate::IdentifyError> {
        for d in &self.coupled {
            if d.coefficients.len() != dof {
                return Err(crate::IdentifyError::LengthMismatch {
                    what: format!("coefficients of coupled drive '{}'", d.name),
                    expected: dof,
                    found: d.coefficients.len(),
                });
            }
            if d.coefficients.iter().any(|c| !c.is_finite()) {
                return Err(crate::IdentifyError::InvalidArgument {
                    what: format!("coefficients of coupled drive '{}'", d.name),
                    value: format!("{:?}", d.coefficients),
                    expected: "finite numbers".into(),
                });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coupled_wrist_columns() {
        let terms = DriveTerms {
            torque_offsets: true,
            coupled: vec![CoupledDrive::sum_of("m6", &[4, 5], 6)],
        };
        let names: Vec<String> = terms
            .columns(6)
            .into_iter()
            .map(|c| terms.name(c))
            .collect();
        assert_eq!(names[0], "off1");
        assert_eq!(names[6..], ["Iam6", "fvm6", "fcm6"]);
        let qd = [0.0, 0.0, 0.0, 0.0, 0.5, -1.0];
        let qdd = [0.0, 0.0, 0.0, 0.0, 2.0, 3.0];
        let mut row = vec![9.0; terms.count(6)];
        terms.write_row(4, &qd, &qdd, &mut row);
        assert_eq!(row, [0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 5.0, -0.5, -1.0]);
        terms.write_row(0, &qd, &qdd, &mut row);
        assert_eq!(row, [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    }
}
