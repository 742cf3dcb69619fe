//! Base parameters (equations 5–8, corrected: docs/ARCHITECTURE.md, "Errata", item 4). The columns of `W` that the
//! data cannot tell apart are found on the QR-compressed `W` (same column geometry, `n × n`):
//! columns with no effect at all are set aside, the others normalised to unit length (so the
//! rank does not depend on the units of the parameters), and a column-pivoted QR (faer)
//! decides the numeric rank `r`: the number of diagonal entries `|R_kk|` above a stated
//! relative tolerance. The `r` independent columns are then chosen either as the pivots, or,
//! by default, greedily in the layout's order (a column is kept if it is not in the span of
//! the ones kept before it), which reproduces the classical regrouping rules (`Ia1`, `Iyy2`,
//! `m3`, … into `Izz1`; `Iyy_j` into `Ixx_j`) and does not depend on the sample set. With
//! `W = [W1 W2]` ordered that way and `R = [R1 R2]`, the base parameters are
//! `π* = π1 + K π2` with `K = R1⁻¹ R2`.

use faer::{Mat, MatRef};

use crate::compression::triangular_factor;
use crate::error::{IdentifyError, require};
use crate::parameter_layout::{ParameterClass, ParameterLayout};

/// How the independent columns are chosen once the rank is known.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColumnChoice {
    /// The first `r` pivots of the column-pivoted QR (largest remaining norm first).
    Pivots,
    /// Greedily in column order (falls back to [`ColumnChoice::Pivots`] if that does not give
    /// exactly `r` columns, which only near-dependent data can cause).
    InOrder,
}

/// Options of [`BaseParameters::new`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BaseParameterOptions {
    /// A unit-normalised column is independent when its distance to the span of the chosen
    /// ones exceeds this; a column whose norm is below this times the largest column norm has
    /// no effect. Structural dependencies leave ~1e-13 here; default 1e-8.
    pub relative_tolerance: f64,
    /// How to choose the independent columns.
    pub choice: ColumnChoice,
    /// Regrouping coefficients smaller than this are left out of the expressions (they are
    /// round-off of structural zeros); default 1e-9.
    pub expression_tolerance: f64,
}

impl Default for BaseParameterOptions {
    fn default() -> Self {
        Self {
            relative_tolerance: 1e-8,
            choice: ColumnChoice::InOrder,
            expression_tolerance: 1e-9,
        }
    }
}

/// The base parameters of a data set: which standard parameters are independent, and how the
/// others regroup into them.
#[derive(Clone, Debug)]
pub struct BaseParameters {
    names: Vec<String>,
    classes: Vec<ParameterClass>,
    independent: Vec<usize>,
    dependent: Vec<usize>,
    unexcited: Vec<usize>,
    regrouping: Mat<f64>,
    pivot_diagonal: Vec<f64>,
    choice: ColumnChoice,
    options: BaseParameterOptions,
}

impl BaseParameters {
    /// Finds the base parameters of the columns of `a`, a matrix with the column geometry of
    /// `W` (`W` itself, or its compressed factor `R`), whose columns `layout` names.
    pub fn new(
        a: MatRef<'_, f64>,
        layout: &ParameterLayout,
        options: BaseParameterOptions,
    ) -> Result<Self, IdentifyError> {
        require(
            options.relative_tolerance > 0.0 && options.relative_tolerance < 1.0,
            "base-parameter relative tolerance",
            options.relative_tolerance,
            "between 0 and 1",
        )?;
        let n = a.ncols();
        if n != layout.count() {
            return Err(IdentifyError::LengthMismatch {
                what: "columns of W for the base parameters".into(),
                expected: layout.count(),
                found: n,
            });
        }
        let tol = options.relative_tolerance;
        let norms: Vec<f64> = (0..n).map(|c| a.col(c).norm_l2()).collect();
        let largest = norms.iter().copied().fold(0.0, f64::max);
        if !largest.is_finite() || largest == 0.0 {
            return Err(IdentifyError::RankDeficient {
                what: "base parameters".into(),
                rank: 0,
                needed: 1,
            });
        }
        let excited: Vec<usize> = (0..n).filter(|&c| norms[c] > tol * largest).collect();
        let unexcited: Vec<usize> = (0..n).filter(|&c| norms[c] <= tol * largest).collect();
        let normalised = Mat::from_fn(a.nrows(), excited.len(), |i, k| {
            a[(i, excited[k])] / norms[excited[k]]
        });
        let qr = normalised.col_piv_qr();
        let r_factor = qr.R();
        let size = r_factor.nrows().min(r_factor.ncols());
        let pivot_diagonal: Vec<f64> = (0..size).map(|k| r_factor[(k, k)].abs()).collect();
        let rank = pivot_diagonal.iter().take_while(|d| **d > tol).count();
        let pivots: Vec<usize> = qr.P().arrays().0[..rank]
            .iter()
            .map(|&k| excited[k])
            .collect();
        let (mut independent, choice) = match options.choice {
            ColumnChoice::Pivots => (pivots, ColumnChoice::Pivots),
            ColumnChoice::InOrder => {
                let greedy: Vec<usize> = greedy_in_order(normalised.as_ref(), tol)
                    .into_iter()
                    .map(|k| excited[k])
                    .collect();
                if greedy.len() == rank {
                    (greedy, ColumnChoice::InOrder)
                } else {
                    (pivots, ColumnChoice::Pivots)
                }
            }
        };
        independent.sort_unstable();
        let dependent: Vec<usize> = (0..n).filter(|c| !independent.contains(c)).collect();
        let regrouping = regrouping_matrix(a, &independent, &dependent, &unexcited);
        Ok(Self {
            names: layout.names(),
            classes: (0..n).map(|c| layout.class(c)).collect(),
            independent,
            dependent,
            unexcited,
            regrouping,
            pivot_diagonal,
            choice,
            options,
        })
    }

    /// The numeric rank: the number of base parameters.
    pub fn rank(&self) -> usize {
        self.independent.len()
    }

    /// The independent columns (ascending).
    pub fn independent(&self) -> &[usize] {
        &self.independent
    }

    /// The dependent columns (ascending), those with no effect included.
    pub fn dependent(&self) -> &[usize] {
        &self.dependent
    }

    /// The columns with no effect on the torques at all (unidentifiable, in no expression).
    pub fn unexcited(&self) -> &[usize] {
        &self.unexcited
    }

    /// `K` (`rank × dependent`), with `π* = π1 + K π2`.
    pub fn regrouping(&self) -> &Mat<f64> {
        &self.regrouping
    }

    /// `|R_kk|` of the pivoted QR of the normalised columns, in pivot order.
    pub fn pivot_diagonal(&self) -> &[f64] {
        &self.pivot_diagonal
    }

    /// How the independent columns were actually chosen.
    pub fn choice(&self) -> ColumnChoice {
        self.choice
    }

    /// The names of the standard parameters (all columns).
    pub fn column_names(&self) -> &[String] {
        &self.names
    }

    /// The number of base parameters whose independent column is of `class`.
    pub fn count_of(&self, class: ParameterClass) -> usize {
        self.independent
            .iter()
            .filter(|&&c| self.classes[c] == class)
            .count()
    }

    /// `C` (`rank × n`) with `π* = C p`: row `i` is the unit vector of independent column `i`
    /// plus row `i` of `K` on the dependent columns.
    pub fn coefficients(&self) -> Mat<f64> {
        let n = self.names.len();
        let mut c = Mat::<f64>::zeros(self.rank(), n);
        for (i, &col) in self.independent.iter().enumerate() {
            c[(i, col)] = 1.0;
            for (k, &d) in self.dependent.iter().enumerate() {
                c[(i, d)] = self.regrouping[(i, k)];
            }
        }
        c
    }

    /// The base parameter values `π* = π1 + K π2` of a full parameter vector.
    pub fn base_values(&self, p: &[f64]) -> Vec<f64> {
        let c = self.coefficients();
        (0..self.rank())
            .map(|i| (0..p.len()).map(|k| c[(i, k)] * p[k]).sum())
            .collect()
    }

    /// A full parameter vector whose base values are `pi` (independent columns set, the
    /// dependent ones zero): `W x = W1 π`.
    pub fn full_vector(&self, pi: &[f64]) -> Vec<f64> {
        let mut x = vec![0.0; self.names.len()];
        for (i, &c) in self.independent.iter().enumerate() {
            x[c] = pi[i];
        }
        x
    }

    /// The columns `W1` of a matrix with `W`'s columns.
    pub fn base_columns(&self, w: MatRef<'_, f64>) -> Mat<f64> {
        Mat::from_fn(w.nrows(), self.rank(), |i, k| w[(i, self.independent[k])])
    }

    /// Each base parameter as an expression in the standard ones, e.g.
    /// `"Izz1 + 1.0*Ia1 + 1.0*Iyy2 + 0.05185*m3"`, coefficients to 6 significant digits.
    pub fn expressions(&self) -> Vec<String> {
        self.independent
            .iter()
            .enumerate()
            .map(|(i, &col)| {
                let mut s = self.names[col].clone();
                for (k, &d) in self.dependent.iter().enumerate() {
                    let v = self.regrouping[(i, k)];
                    if v.abs() < self.options.expression_tolerance {
                        continue;
                    }
                    let sign = if v < 0.0 { '-' } else { '+' };
                    s.push_str(&format!(
                        " {sign} {}*{}",
                        coefficient(v.abs()),
                        self.names[d]
                    ));
                }
                s
            })
            .collect()
    }
}

/// A positive number to 6 significant digits, always with a decimal point ("1.0", "0.05185").
fn coefficient(v: f64) -> String {
    let digits = (5 - v.log10().floor() as i32).clamp(0, 17) as usize;
    let mut s = format!("{v:.digits$}");
    if s.contains('.') {
        while s.ends_with('0') {
            s.pop();
        }
        if s.ends_with('.') {
            s.push('0');
        }
    } else {
        s.push_str(".0");
    }
    s
}

/// The columns of `a` (unit-norm) kept greedily in order: each is kept if its distance to the
/// span of those kept before exceeds `tol`. Householder reflections of the kept columns are
/// applied to the later ones, so each test is a norm of the trailing part of a column.
fn greedy_in_order(a: MatRef<'_, f64>, tol: f64) -> Vec<usize> {
    let (m, n) = (a.nrows(), a.ncols());
    let mut work = a.to_owned();
    let mut kept = Vec::new();
    for c in 0..n {
        let row = kept.len();
        if row == m {
            break;
        }
        let tail_norm = (row..m).map(|i| work[(i, c)].powi(2)).sum::<f64>().sqrt();
        if tail_norm <= tol {
            continue;
        }
        // v = x − α e₁ with α = −sign(x₀)‖x‖ (no cancellation); H = I − 2 v vᵀ / vᵀv.
        let alpha = -work[(row, c)].signum() * tail_norm;
        let mut v: Vec<f64> = (row..m).map(|i| work[(i, c)]).collect();
        v[0] -= alpha;
        let vv: f64 = v.iter().map(|x| x * x).sum();
        for later in c + 1..n {
            let dot: f64 = (row..m).map(|i| v[i - row] * work[(i, later)]).sum();
            let f = 2.0 * dot / vv;
            for i in row..m {
                work[(i, later)] -= f * v[i - row];
            }
        }
        kept.push(c);
    }
    kept
}

/// `K = R1⁻¹ R2` from the QR of `[A_independent A_dependent]`; columns with no effect get
/// exact zeros (their tiny `R2` entries are noise).
fn regrouping_matrix(
    a: MatRef<'_, f64>,
    independent: &[usize],
    dependent: &[usize],
    unexcited: &[usize],
) -> Mat<f64> {
    let r = independent.len();
    let ordered = Mat::from_fn(a.nrows(), a.ncols(), |i, k| {
        let col = if k < r {
            independent[k]
        } else {
            dependent[k - r]
        };
        a[(i, col)]
    });
    let factor = triangular_factor(ordered.as_ref());
    let r1 = factor.as_ref().submatrix(0, 0, r, r);
    let mut k = factor
        .as_ref()
        .submatrix(0, r, r, dependent.len())
        .to_owned();
    r1.solve_upper_triangular_in_place(k.as_mut());
    for (j, d) in dependent.iter().enumerate() {
        if unexcited.contains(d) {
            for i in 0..r {
                k[(i, j)] = 0.0;
            }
        }
    }
    k
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::drive_terms::DriveTerms;

    #[test]
    fn coefficient_format() {
        assert_eq!(coefficient(1.0), "1.0");
        assert_eq!(coefficient(0.05185), "0.05185");
        assert_eq!(coefficient(0.050625), "0.050625");
        assert_eq!(coefficient(123.456789), "123.457");
        assert_eq!(coefficient(1.0 - 1e-12), "1.0");
    }

    #[test]
    fn regroups_a_known_dependency() {
        // Columns: a, b = 2a, c independent, d = 0: base parameters a + 2b and c.
        let layout = ParameterLayout::new(1, DriveTerms::none()).unwrap();
        let m = 40;
        let a = Mat::from_fn(m, 13, |i, c| {
            let x = (i as f64 * 0.37).sin();
            let y = (i as f64 * 1.3).cos();
            match c {
                0 => x,
                1 => 2.0 * x,
                2 => y,
                _ => 0.0,
            }
        });
        let base =
            BaseParameters::new(a.as_ref(), &layout, BaseParameterOptions::default()).unwrap();
        assert_eq!(base.rank(), 2);
        assert_eq!(base.independent(), [0, 2]);
        assert_eq!(base.expressions(), ["m1 + 2.0*mx1", "my1"]);
        assert_eq!(base.unexcited().len(), 10);
        let p: Vec<f64> = (0..13).map(|k| k as f64 + 1.0).collect();
        assert!((base.base_values(&p)[0] - 5.0).abs() < 1e-12);
        for choice in [ColumnChoice::Pivots, ColumnChoice::InOrder] {
            let options = BaseParameterOptions {
                choice,
                ..Default::default()
            };
            let base = BaseParameters::new(a.as_ref(), &layout, options).unwrap();
            // W p = W1 π* for any p.
            let pi = base.base_values(&p);
            let w1 = base.base_columns(a.as_ref());
            for i in 0..m {
                let wp: f64 = (0..13).map(|c| a[(i, c)] * p[c]).sum();
                let w1pi: f64 = (0..2).map(|k| w1[(i, k)] * pi[k]).sum();
                assert!((wp - w1pi).abs() < 1e-12, "{choice:?} row {i}");
            }
        }
    }
}
