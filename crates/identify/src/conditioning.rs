//! Condition numbers of regressors: `σ_max / σ_min` (the objective of equation 11), raw and with
//! the columns scaled to unit length (which removes the part of the raw number that only
//! reflects the parameters' units).

use faer::{Mat, MatRef};

use crate::error::IdentifyError;

/// The singular values of `a`, of its column-normalised form if `normalised`.
pub(crate) fn singular_values(
    a: MatRef<'_, f64>,
    normalised: bool,
) -> Result<Vec<f64>, IdentifyError> {
    let values = if normalised {
        let norms: Vec<f64> = (0..a.ncols()).map(|c| a.col(c).norm_l2()).collect();
        Mat::from_fn(a.nrows(), a.ncols(), |i, c| {
            if norms[c] > 0.0 {
                a[(i, c)] / norms[c]
            } else {
                0.0
            }
        })
        .singular_values()
    } else {
        a.singular_values()
    };
    values.map_err(|e| IdentifyError::SolverFailed {
        problem: "singular values for the condition number".into(),
        status: format!("{e:?}"),
    })
}

/// `σ_max / σ_min` of `a` (infinite when `a` is rank deficient).
pub fn condition_number(a: MatRef<'_, f64>) -> Result<f64, IdentifyError> {
    let s = singular_values(a, false)?;
    let largest = s.iter().copied().fold(0.0, f64::max);
    let smallest = s.iter().copied().fold(f64::INFINITY, f64::min);
    Ok(if smallest > 0.0 {
        largest / smallest
    } else {
        f64::INFINITY
    })
}

/// The condition number of `a` with every column scaled to unit norm (zero columns kept).
pub fn normalised_condition_number(a: MatRef<'_, f64>) -> Result<f64, IdentifyError> {
    let s = singular_values(a, true)?;
    let largest = s.iter().copied().fold(0.0, f64::max);
    let smallest = s.iter().copied().fold(f64::INFINITY, f64::min);
    Ok(if smallest > 0.0 {
        largest / smallest
    } else {
        f64::INFINITY
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn diagonal_matrix() {
        let a = Mat::from_fn(3, 2, |i, j| if i == j { [4.0, 0.5][i] } else { 0.0 });
        assert!((condition_number(a.as_ref()).unwrap() - 8.0).abs() < 1e-12);
        assert!((normalised_condition_number(a.as_ref()).unwrap() - 1.0).abs() < 1e-12);
    }
}
