//! The columns of the observation matrix: 13 standard parameters per link in the order of
//! docs/ARCHITECTURE.md, "Conventions" (`m, mx, my, mz, Ixx, Ixy, Ixz, Iyy, Iyz, Izz, Ia, fc, fv`), named with the
//! 1-based link number (`Izz1`, `fv6`), then the optional drive columns.

use zerog_dynamics::{PARAMETER_NAMES, PARAMETERS_PER_LINK};

use crate::drive_terms::{DriveColumn, DriveTerms};

/// What kind of quantity a column's parameter is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ParameterClass {
    /// One of the 10 inertial parameters of a link (mass, first moment, inertia).
    Inertial,
    /// Armature of a joint, or inertia of a coupled drive.
    Armature,
    /// Coulomb friction of a joint or a coupled drive.
    Coulomb,
    /// Viscous friction of a joint or a coupled drive.
    Viscous,
    /// Constant torque offset.
    Offset,
}

/// The columns of `W` for an arm of `dof` joints with the given drive terms.
#[derive(Clone, Debug, PartialEq)]
pub struct ParameterLayout {
    dof: usize,
    drive: DriveTerms,
}

impl ParameterLayout {
    /// The layout for `dof` joints; fails if a coupled drive does not have `dof`
    /// coefficients.
    pub fn new(dof: usize, drive: DriveTerms) -> Result<Self, crate::IdentifyError> {
        drive.check(dof)?;
        Ok(Self { dof, drive })
    }

    /// The number of joints.
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// The drive terms.
    pub fn drive(&self) -> &DriveTerms {
        &self.drive
    }

    /// `13·dof`, the standard columns.
    pub fn standard_count(&self) -> usize {
        PARAMETERS_PER_LINK * self.dof
    }

    /// All columns.
    pub fn count(&self) -> usize {
        self.standard_count() + self.drive.count(self.dof)
    }

    /// The name of column `c`.
    pub fn name(&self, c: usize) -> String {
        if c < self.standard_count() {
            format!(
                "{}{}",
                PARAMETER_NAMES[c % PARAMETERS_PER_LINK],
                c / PARAMETERS_PER_LINK + 1
            )
        } else {
            self.drive
                .name(self.drive.columns(self.dof)[c - self.standard_count()])
        }
    }

    /// The names of all columns.
    pub fn names(&self) -> Vec<String> {
        (0..self.count()).map(|c| self.name(c)).collect()
    }

    /// The column of a name, if any.
    pub fn column(&self, name: &str) -> Option<usize> {
        (0..self.count()).find(|&c| self.name(c) == name)
    }

    /// The class of column `c`.
    pub fn class(&self, c: usize) -> ParameterClass {
        if c < self.standard_count() {
            return match c % PARAMETERS_PER_LINK {
                10 => ParameterClass::Armature,
                11 => ParameterClass::Coulomb,
                12 => ParameterClass::Viscous,
                _ => ParameterClass::Inertial,
            };
        }
        match self.drive.columns(self.dof)[c - self.standard_count()] {
            DriveColumn::Offset(_) => ParameterClass::Offset,
            DriveColumn::CoupledInertia(_) => ParameterClass::Armature,
            DriveColumn::CoupledViscous(_) => ParameterClass::Viscous,
            DriveColumn::CoupledCoulomb(_) => ParameterClass::Coulomb,
        }
    }

    /// The columns that can be non-zero in joint `j`'s torque row: the inertial parameters of
    /// the links it carries (`b ≥ j`, a serial chain), its own armature and friction, its
    /// offset, and the coupled drives that turn with it.
    pub fn row_columns(&self, j: usize) -> Vec<usize> {
        let mut out: Vec<usize> = Vec::new();
        for b in j..self.dof {
            let first = b * PARAMETERS_PER_LINK;
            let last = if b == j { PARAMETERS_PER_LINK } else { 10 };
            out.extend(first..first + last);
        }
        let standard = self.standard_count();
        for (k, column) in self.drive.columns(self.dof).into_iter().enumerate() {
            let acts = match column {
                DriveColumn::Offset(i) => i == j,
                DriveColumn::CoupledInertia(d)
                | DriveColumn::CoupledViscous(d)
                | DriveColumn::CoupledCoulomb(d) => self.drive.coupled[d].coefficients[j] != 0.0,
            };
            if acts {
                out.push(standard + k);
            }
        }
        out
    }

    /// `true` for a parameter that must not be negative in a physical model (armatures,
    /// drive inertias and friction coefficients).
    pub fn is_nonnegative(&self, c: usize) -> bool {
        matches!(
            self.class(c),
            ParameterClass::Armature | ParameterClass::Coulomb | ParameterClass::Viscous
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::drive_terms::CoupledDrive;

    #[test]
    fn names_and_classes() {
        let layout = ParameterLayout::new(
            2,
            DriveTerms {
                torque_offsets: true,
                coupled: vec![CoupledDrive::sum_of("m2", &[0, 1], 2)],
            },
        )
        .unwrap();
        assert_eq!(layout.count(), 26 + 2 + 3);
        assert_eq!(layout.name(9), "Izz1");
        assert_eq!(layout.name(13 + 12), "fv2");
        assert_eq!(layout.name(26), "off1");
        assert_eq!(layout.name(30), "fcm2");
        assert_eq!(layout.column("Iam2"), Some(28));
        assert_eq!(layout.class(10), ParameterClass::Armature);
        assert_eq!(layout.class(27), ParameterClass::Offset);
        assert!(layout.is_nonnegative(29) && !layout.is_nonnegative(27));
        assert!(ParameterLayout::new(3, layout.drive().clone()).is_err());
    }
}
