//! The observation matrix `W` of equation (4): the regressor `Y(q, q̇, q̈)` of every sample
//! stacked, plus the drive columns. Rows are grouped by joint (`row = j·M + k` for joint `j`,
//! sample `k`), so each joint's equations form one block: per-joint filtering, row removal and
//! weights work on contiguous rows. Built in parallel, each thread on its own samples, writing
//! into its own disjoint row blocks.

use faer::{Col, Mat, MatMut};
use zerog_dynamics::nalgebra::SVector;
use zerog_dynamics::{Model, Regressor, Workspace, regressor};

use crate::error::IdentifyError;
use crate::parameter_layout::ParameterLayout;

/// Joint motion samples, joint by joint: `q[j][k]`.
#[derive(Clone, Copy, Debug)]
pub struct Motion<'a> {
    /// Positions.
    pub q: &'a [Vec<f64>],
    /// Velocities.
    pub qd: &'a [Vec<f64>],
    /// Accelerations.
    pub qdd: &'a [Vec<f64>],
}

impl Motion<'_> {
    /// The number of samples, after checking that every signal of every joint has it.
    pub fn samples(&self, dof: usize) -> Result<usize, IdentifyError> {
        let m = self.q.first().map_or(0, Vec::len);
        for (name, signal) in [("q", self.q), ("qd", self.qd), ("qdd", self.qdd)] {
            if signal.len() != dof {
                return Err(IdentifyError::LengthMismatch {
                    what: format!("{name} (number of joints)"),
                    expected: dof,
                    found: signal.len(),
                });
            }
            for (j, column) in signal.iter().enumerate() {
                if column.len() != m {
                    return Err(IdentifyError::LengthMismatch {
                        what: format!("{name} of joint {}", j + 1),
                        expected: m,
                        found: column.len(),
                    });
                }
            }
        }
        Ok(m)
    }
}

/// How many threads to use for `work` units (at least one; no more than the machine has).
pub(crate) fn thread_count(work: usize, per_thread_minimum: usize) -> usize {
    let available = std::thread::available_parallelism().map_or(1, usize::from);
    available.min(work / per_thread_minimum.max(1)).max(1)
}

/// `W` (`N·M × layout.count()`) for the motion samples.
pub fn observation_matrix<const N: usize>(
    model: &Model<f64, N>,
    layout: &ParameterLayout,
    motion: Motion<'_>,
) -> Result<Mat<f64>, IdentifyError> {
    if layout.dof() != N {
        return Err(IdentifyError::LengthMismatch {
            what: "parameter layout (number of joints)".into(),
            expected: N,
            found: layout.dof(),
        });
    }
    let m = motion.samples(N)?;
    let cols = layout.count();
    let mut w = crate::memory::zeros(N.saturating_mul(m), cols, &|| {
        format!("observation matrix W ({} x {cols})", N.saturating_mul(m))
    })?;
    let threads = thread_count(m, 256);
    let bounds: Vec<usize> = (0..=threads).map(|t| t * m / threads).collect();
    // Split the rows into joint blocks, then each block into the threads' sample ranges.
    let mut views: Vec<Vec<MatMut<'_, f64>>> = (0..threads).map(|_| Vec::new()).collect();
    let mut rest = w.as_mut();
    for _ in 0..N {
        let (mut block, tail) = rest.split_at_row_mut(m);
        rest = tail;
        for (t, view) in views.iter_mut().enumerate() {
            let (chunk, tail) = block.split_at_row_mut(bounds[t + 1] - bounds[t]);
            view.push(chunk);
            block = tail;
        }
    }
    std::thread::scope(|scope| {
        for (t, view) in views.into_iter().enumerate() {
            let range = bounds[t]..bounds[t + 1];
            scope.spawn(move || fill_rows(model, layout, motion, range, view));
        }
    });
    Ok(w)
}

/// The rows of `W` at one sample at a time, reusing its scratch memory.
pub(crate) struct SampleRows<const N: usize> {
    ws: Workspace<f64, N>,
    y: Regressor<f64, N>,
    drive: Vec<f64>,
    qd: [f64; N],
    qdd: [f64; N],
}

impl<const N: usize> SampleRows<N> {
    pub(crate) fn new(layout: &ParameterLayout) -> Self {
        Self {
            ws: Workspace::new(),
            y: Regressor::default(),
            drive: vec![0.0; layout.count() - layout.standard_count()],
            qd: [0.0; N],
            qdd: [0.0; N],
        }
    }

    /// Evaluates the regressor at sample `k`.
    pub(crate) fn evaluate(&mut self, model: &Model<f64, N>, motion: &Motion<'_>, k: usize) {
        let q = SVector::<f64, N>::from_fn(|i, _| motion.q[i][k]);
        for i in 0..N {
            self.qd[i] = motion.qd[i][k];
            self.qdd[i] = motion.qdd[i][k];
        }
        let qd = SVector::<f64, N>::from(self.qd);
        let qdd = SVector::<f64, N>::from(self.qdd);
        regressor(model, &mut self.ws, &q, &qd, &qdd, &mut self.y);
    }

    /// Row `j` of the evaluated sample: the `13·N` standard entries and the drive entries.
    pub(crate) fn row(&mut self, layout: &ParameterLayout, j: usize) -> (&[f64], &[f64]) {
        layout
            .drive()
            .write_row(j, &self.qd, &self.qdd, &mut self.drive);
        (self.y.rows[j].as_flattened(), &self.drive)
    }
}

/// Fills the rows of samples `range` into `view[j]` (one block per joint).
fn fill_rows<const N: usize>(
    model: &Model<f64, N>,
    layout: &ParameterLayout,
    motion: Motion<'_>,
    range: std::ops::Range<usize>,
    mut view: Vec<MatMut<'_, f64>>,
) {
    let mut rows = SampleRows::<N>::new(layout);
    let standard = layout.standard_count();
    for (row, k) in range.enumerate() {
        rows.evaluate(model, &motion, k);
        for (j, block) in view.iter_mut().enumerate() {
            let (entries, drive) = rows.row(layout, j);
            for (c, value) in entries.iter().enumerate() {
                block[(row, c)] = *value;
            }
            for (c, value) in drive.iter().enumerate() {
                block[(row, standard + c)] = *value;
            }
        }
    }
}

/// The measured torques stacked in the row order of `W` (joint by joint).
pub fn stacked_torques(tau: &[Vec<f64>]) -> Col<f64> {
    let values: Vec<f64> = tau.iter().flatten().copied().collect();
    Col::from_fn(values.len(), |i| values[i])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::drive_terms::DriveTerms;
    use zerog_dynamics::inverse_dynamics;

    #[test]
    fn w_times_p_is_inverse_dynamics_in_joint_blocks() {
        let model = Model::<f64, 6>::default_robot();
        let layout = ParameterLayout::new(6, DriveTerms::none()).unwrap();
        let m = 700;
        let signal = |phase: f64| -> Vec<Vec<f64>> {
            (0..6)
                .map(|j| {
                    (0..m)
                        .map(|k| (0.01 * k as f64 + phase * j as f64).sin())
                        .collect()
                })
                .collect()
        };
        let (q, qd, qdd) = (signal(0.3), signal(1.1), signal(2.3));
        let w = observation_matrix(
            &model,
            &layout,
            Motion {
                q: &q,
                qd: &qd,
                qdd: &qdd,
            },
        )
        .unwrap();
        let mut params = model.parameters();
        for (i, link) in params.links.iter_mut().enumerate() {
            link[10] = 0.1 * (i + 1) as f64;
            link[11] = 2.0;
            link[12] = 3.0;
        }
        let mut model = model;
        model.set_parameters(&params).unwrap();
        let p = params.as_slice();
        let mut ws = Workspace::new();
        for k in [0, 311, 699] {
            let s = |x: &Vec<Vec<f64>>| SVector::<f64, 6>::from_fn(|i, _| x[i][k]);
            let tau = inverse_dynamics(&model, &mut ws, &s(&q), &s(&qd), &s(&qdd));
            for j in 0..6 {
                let row: f64 = (0..78).map(|c| w[(j * m + k, c)] * p[c]).sum();
                assert!(
                    (row - tau[j]).abs() < 1e-9 * (1.0 + tau[j].abs()),
                    "{k} {j}"
                );
            }
        }
    }
}
