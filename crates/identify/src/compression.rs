//! The equations `W p ≈ τ` compressed by QR: for each joint's block, the triangular factor `R_j`
//! of `[W_j τ_j]`. Since `‖W_j x − τ_j‖ = ‖R_j [x; −1]‖` for every `x`, each least-squares
//! question (base parameters, OLS, weights, the physically consistent fit, residuals) is
//! answered from these small `(n+1)²` blocks, whatever the number of samples, and the large
//! `W` is factored once, by a backward-stable Householder QR.

use faer::{Mat, MatRef};
use zerog_dynamics::Model;

use crate::equation_stream::{ChunkSink, Signals, stream_equations};
use crate::error::IdentifyError;
use crate::observation::{Motion, SampleRows, thread_count};
use crate::parameter_layout::ParameterLayout;
use crate::record::ExperimentRecord;
use crate::signal_processing::{IdentificationData, Processing};

/// The per-joint triangular factors of `[W_j τ_j]`.
#[derive(Clone, Debug)]
pub struct CompressedEquations {
    blocks: Vec<Mat<f64>>,
    rows: Vec<usize>,
    layout: ParameterLayout,
}

/// Replaces `a` by its triangular factor `R` in its top `min(m, n)` rows, zeros below, by
/// blocked Householder QR (faer), sequential below a million entries: spreading a small QR
/// over the thread pool costs more than it saves, and the callers already run one per thread.
fn factor_in_place(mut a: faer::MatMut<'_, f64>) {
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::linalg::qr::no_pivoting::factor;
    let (m, n) = a.shape();
    let k = m.min(n);
    if k == 0 {
        return;
    }
    let par = if m * n < 1 << 20 {
        faer::Par::Seq
    } else {
        faer::get_global_parallelism()
    };
    let block = factor::recommended_block_size::<f64>(m, n);
    let mut coefficients = Mat::<f64>::zeros(block, k);
    let mut buffer = MemBuffer::new(factor::qr_in_place_scratch::<f64>(
        m,
        n,
        block,
        par,
        Default::default(),
    ));
    factor::qr_in_place(
        a.as_mut(),
        coefficients.as_mut(),
        par,
        MemStack::new(&mut buffer),
        Default::default(),
    );
    // Below the diagonal faer keeps the Householder vectors.
    for j in 0..n {
        for i in (j + 1).min(m)..m {
            a[(i, j)] = 0.0;
        }
    }
}

/// The triangular factor `R` (at most `ncols` rows) of `a`.
pub(crate) fn triangular_factor(a: MatRef<'_, f64>) -> Mat<f64> {
    let mut r = a.to_owned();
    factor_in_place(r.as_mut());
    let k = a.nrows().min(a.ncols());
    r.as_ref().subrows(0, k).to_owned()
}

impl CompressedEquations {
    /// Compresses the equations joint block by joint block. Columns that are zero in a
    /// joint's block (a joint does not feel the links before it, nor other joints' drives)
    /// are left out of its QR, which for a 6-joint arm divides the work by about three.
    pub fn new(data: &IdentificationData) -> Self {
        let n = data.w.ncols();
        let blocks = data
            .joint_rows
            .iter()
            .map(|rows| {
                let m = rows.len();
                let columns: Vec<usize> = (0..n)
                    .filter(|&c| {
                        data.w.col_as_slice(c)[rows.clone()]
                            .iter()
                            .any(|v| *v != 0.0)
                    })
                    .collect();
                let mut block = Mat::<f64>::zeros(m, columns.len() + 1);
                for (local, &c) in columns.iter().enumerate() {
                    block
                        .col_as_slice_mut(local)
                        .copy_from_slice(&data.w.col_as_slice(c)[rows.clone()]);
                }
                for i in 0..m {
                    block[(i, columns.len())] = data.tau[rows.start + i];
                }
                scatter(&triangular_factor(block.as_ref()), &columns, n)
            })
            .collect();
        Self {
            blocks,
            rows: data.joint_rows.iter().map(|r| r.len()).collect(),
            layout: data.layout.clone(),
        }
    }

    /// Builds `W` chunk of samples by chunk and folds each chunk into the running factors
    /// straight away (TSQR), the sample range shared among threads: `W` never exists in
    /// full, the chunks stay in cache, and each joint's QR covers only the columns its row
    /// can have (`ParameterLayout::row_columns`). Equal, to rounding, to building `W` with
    /// [`crate::observation_matrix`] and calling [`CompressedEquations::new`].
    pub fn from_motion<const N: usize>(
        model: &Model<f64, N>,
        layout: &ParameterLayout,
        motion: Motion<'_>,
        tau: &[Vec<f64>],
    ) -> Result<Self, IdentifyError> {
        let m = motion.samples(N)?;
        if layout.dof() != N || tau.len() != N || tau.iter().any(|t| t.len() != m) {
            return Err(IdentifyError::LengthMismatch {
                what: "torques for the compressed equations (joints × samples)".into(),
                expected: N * m,
                found: tau.iter().map(Vec::len).sum(),
            });
        }
        let columns: Vec<Vec<usize>> = (0..N).map(|j| layout.row_columns(j)).collect();
        let threads = thread_count(m, 512);
        let bounds: Vec<usize> = (0..=threads).map(|t| t * m / threads).collect();
        let partial: Vec<Vec<Mat<f64>>> = std::thread::scope(|scope| {
            let handles: Vec<_> = (0..threads)
                .map(|t| {
                    let (columns, range) = (&columns, bounds[t]..bounds[t + 1]);
                    scope.spawn(move || compress_range(model, layout, &motion, tau, columns, range))
                })
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().expect("compression thread"))
                .collect()
        });
        let n = layout.count();
        let blocks = (0..N)
            .map(|j| {
                let parts: Vec<&Mat<f64>> = partial.iter().map(|p| &p[j]).collect();
                scatter(&stack_and_factor(&parts), &columns[j], n)
            })
            .collect();
        Ok(Self {
            blocks,
            rows: vec![m; N],
            layout: layout.clone(),
        })
    }

    /// Processes `record` under `processing` and compresses its equations as they are made,
    /// chunk of samples by chunk, each thread folding its chunks into its own running factors
    /// (see [`crate::Processing`] for what each option does): `W` never exists in full, and
    /// the memory beyond the record is the filtered signals (with a position filter) and a
    /// few chunks. Equal, to rounding, to [`crate::process_experiment`] followed by
    /// [`CompressedEquations::new`].
    pub fn from_experiment<const N: usize>(
        model: &Model<f64, N>,
        layout: &ParameterLayout,
        record: &ExperimentRecord,
        processing: &Processing,
    ) -> Result<Self, IdentifyError> {
        if layout.dof() != N {
            return Err(IdentifyError::LengthMismatch {
                what: "parameter layout (number of joints)".into(),
                expected: N,
                found: layout.dof(),
            });
        }
        let signals = Signals::new::<N>(record, processing)?;
        let columns: Vec<Vec<usize>> = (0..N).map(|j| layout.row_columns(j)).collect();
        let make = || RunningFactors::new(&columns);
        let partial = stream_equations(model, layout, &signals, processing, &make)?;
        let n = layout.count();
        let blocks = (0..N)
            .map(|j| {
                let parts: Vec<&Mat<f64>> = partial.iter().map(|p| &p.factors[j]).collect();
                scatter(&stack_and_factor(&parts), &columns[j], n)
            })
            .collect();
        Ok(Self {
            blocks,
            rows: (0..N)
                .map(|j| partial.iter().map(|p| p.rows[j]).sum())
                .collect(),
            layout: layout.clone(),
        })
    }

    /// Appends another experiment of the same arm and layout (its equations join these).
    pub fn merge(&mut self, other: &CompressedEquations) -> Result<(), IdentifyError> {
        if other.layout != self.layout {
            return Err(IdentifyError::InvalidArgument {
                what: "merged equations".into(),
                value: format!("{} columns", other.layout.count()),
                expected: format!(
                    "the same parameter layout ({} columns)",
                    self.layout.count()
                ),
            });
        }
        for (j, b) in other.blocks.iter().enumerate() {
            let mut stacked = Mat::<f64>::zeros(self.blocks[j].nrows() + b.nrows(), b.ncols());
            stacked
                .as_mut()
                .subrows_mut(0, self.blocks[j].nrows())
                .copy_from(&self.blocks[j]);
            stacked
                .as_mut()
                .subrows_mut(self.blocks[j].nrows(), b.nrows())
                .copy_from(b);
            self.blocks[j] = triangular_factor(stacked.as_ref());
            self.rows[j] += other.rows[j];
        }
        Ok(())
    }

    /// What the columns are.
    pub fn layout(&self) -> &ParameterLayout {
        &self.layout
    }

    /// The number of parameters (columns of `W`).
    pub fn parameters(&self) -> usize {
        self.layout.count()
    }

    /// Equations per joint.
    pub fn joint_rows(&self) -> &[usize] {
        &self.rows
    }

    /// All equations.
    pub fn rows(&self) -> usize {
        self.rows.iter().sum()
    }

    /// The blocks, each scaled by `weights[j]` (all ones: plain least squares), stacked and
    /// factored again: `R` of `[diag(w) W, diag(w) τ]`, `(n+1) × (n+1)` or fewer rows.
    pub fn combined(&self, weights: Option<&[f64]>) -> Mat<f64> {
        let total: usize = self.blocks.iter().map(Mat::nrows).sum();
        let cols = self.parameters() + 1;
        let mut stacked = Mat::<f64>::zeros(total, cols);
        let mut start = 0;
        for (j, b) in self.blocks.iter().enumerate() {
            let w = weights.map_or(1.0, |w| w[j]);
            let mut dst = stacked.as_mut().subrows_mut(start, b.nrows());
            dst.copy_from(b);
            if w != 1.0 {
                for c in 0..cols {
                    for i in 0..b.nrows() {
                        dst[(i, c)] *= w;
                    }
                }
            }
            start += b.nrows();
        }
        triangular_factor(stacked.as_ref())
    }

    /// Per joint, `‖τ_j − W_j x‖` for a full parameter vector `x`.
    pub fn joint_residual_norms(&self, x: &[f64]) -> Vec<f64> {
        self.blocks
            .iter()
            .map(|b| residual_norm(b.as_ref(), x))
            .collect()
    }

    /// Per joint, `‖τ_j‖`.
    pub fn joint_torque_norms(&self) -> Vec<f64> {
        let zero = vec![0.0; self.parameters()];
        self.joint_residual_norms(&zero)
    }
}

/// The factor of a block on `columns` (plus `τ` last) written into the full width `n + 1`,
/// zeros in the columns left out (exact: they were zero in the block).
fn scatter(r: &Mat<f64>, columns: &[usize], n: usize) -> Mat<f64> {
    let mut full = Mat::<f64>::zeros(r.nrows(), n + 1);
    for (local, &c) in columns.iter().chain(std::iter::once(&n)).enumerate() {
        full.col_as_slice_mut(c)
            .copy_from_slice(r.col_as_slice(local));
    }
    full
}

/// `R` of the matrices stacked on top of each other.
fn stack_and_factor(parts: &[&Mat<f64>]) -> Mat<f64> {
    let rows: usize = parts.iter().map(|p| p.nrows()).sum();
    let mut stacked = Mat::<f64>::zeros(rows, parts[0].ncols());
    let mut start = 0;
    for p in parts {
        stacked.as_mut().subrows_mut(start, p.nrows()).copy_from(*p);
        start += p.nrows();
    }
    triangular_factor(stacked.as_ref())
}

/// Samples per chunk of the streaming QR: a joint's chunk (≤ 256 × 80 doubles, 160 kB) stays
/// in the L2 cache, and the running factor on top of it adds at most 30 % to the QR's work.
const CHUNK: usize = 256;

/// The per-joint factors of the samples `range`, folded in chunk by chunk.
fn compress_range<const N: usize>(
    model: &Model<f64, N>,
    layout: &ParameterLayout,
    motion: &Motion<'_>,
    tau: &[Vec<f64>],
    columns: &[Vec<usize>],
    range: std::ops::Range<usize>,
) -> Vec<Mat<f64>> {
    let standard = layout.standard_count();
    let mut rows = SampleRows::<N>::new(layout);
    // Per joint: the running factor in the top `width` rows, the next chunk below it.
    let mut work: Vec<Mat<f64>> = columns
        .iter()
        .map(|c| Mat::zeros(c.len() + 1 + CHUNK, c.len() + 1))
        .collect();
    let mut start = range.start;
    while start < range.end {
        let len = CHUNK.min(range.end - start);
        for (row, k) in (start..start + len).enumerate() {
            rows.evaluate(model, motion, k);
            for j in 0..N {
                let (entries, drive) = rows.row(layout, j);
                let width = columns[j].len() + 1;
                let w = &mut work[j];
                for (local, &c) in columns[j].iter().enumerate() {
                    w[(width + row, local)] = if c < standard {
                        entries[c]
                    } else {
                        drive[c - standard]
                    };
                }
                w[(width + row, width - 1)] = tau[j][k];
            }
        }
        for (j, w) in work.iter_mut().enumerate() {
            let width = columns[j].len() + 1;
            factor_in_place(w.as_mut().subrows_mut(0, width + len));
        }
        start += len;
    }
    work.into_iter()
        .zip(columns)
        .map(|(w, c)| {
            let width = c.len() + 1;
            let rows = width.min(range.len());
            w.as_ref().subrows(0, rows).to_owned()
        })
        .collect()
}

/// One thread's running triangular factor per joint, fed by the equation stream: each chunk
/// is copied below the factor and the two factored together.
struct RunningFactors {
    factors: Vec<Mat<f64>>,
    rows: Vec<usize>,
    work: Vec<Mat<f64>>,
}

impl RunningFactors {
    fn new(columns: &[Vec<usize>]) -> Self {
        Self {
            factors: columns.iter().map(|c| Mat::zeros(0, c.len() + 1)).collect(),
            rows: vec![0; columns.len()],
            work: columns.iter().map(|_| Mat::new()).collect(),
        }
    }
}

impl ChunkSink for RunningFactors {
    fn absorb(&mut self, joint: usize, equations: MatRef<'_, f64>) {
        let factor = &mut self.factors[joint];
        let (top, len, cols) = (factor.nrows(), equations.nrows(), equations.ncols());
        let work = &mut self.work[joint];
        work.resize_with(top + len, cols, |_, _| 0.0);
        work.as_mut().subrows_mut(0, top).copy_from(factor.as_ref());
        work.as_mut().subrows_mut(top, len).copy_from(equations);
        factor_in_place(work.as_mut());
        let kept = (top + len).min(cols);
        *factor = work.as_ref().subrows(0, kept).to_owned();
        self.rows[joint] += len;
    }
}

/// `‖R [x; −1]‖` for a compressed block `R` of `[W τ]`.
pub(crate) fn residual_norm(r: MatRef<'_, f64>, x: &[f64]) -> f64 {
    let n = x.len();
    (0..r.nrows())
        .map(|i| {
            let e: f64 = (0..n).map(|c| r[(i, c)] * x[c]).sum::<f64>() - r[(i, n)];
            e * e
        })
        .sum::<f64>()
        .sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::drive_terms::{CoupledDrive, DriveTerms};
    use crate::observation::observation_matrix;
    use crate::random::SplitMix64;
    use crate::structural::random_motion;

    #[test]
    fn streaming_compression_equals_compressing_w() {
        let model = Model::<f64, 6>::default_robot();
        let layout = ParameterLayout::new(
            6,
            DriveTerms {
                torque_offsets: true,
                coupled: vec![CoupledDrive::sum_of("m6", &[4, 5], 6)],
            },
        )
        .unwrap();
        let mut rng = SplitMix64::new(5);
        // Not a multiple of the chunk, so the last chunk is partial.
        let m = 3 * CHUNK + 17;
        let [q, qd, qdd] = random_motion(&model, m, 2.0, 5.0, &mut rng);
        let tau: Vec<Vec<f64>> = (0..6)
            .map(|_| (0..m).map(|_| rng.normal()).collect())
            .collect();
        let motion = Motion {
            q: &q,
            qd: &qd,
            qdd: &qdd,
        };
        let streamed = CompressedEquations::from_motion(&model, &layout, motion, &tau).unwrap();
        let w = observation_matrix(&model, &layout, motion).unwrap();
        let stacked: Vec<f64> = tau.iter().flatten().copied().collect();
        let data = IdentificationData::new(
            w,
            faer::Col::from_fn(stacked.len(), |i| stacked[i]),
            (0..6).map(|j| j * m..(j + 1) * m).collect(),
            layout.clone(),
        )
        .unwrap();
        let direct = CompressedEquations::new(&data);
        // Same residual norm for any parameter vector (the factors differ by row signs).
        for _ in 0..3 {
            let x: Vec<f64> = (0..layout.count()).map(|_| rng.normal()).collect();
            let (a, b) = (
                streamed.joint_residual_norms(&x),
                direct.joint_residual_norms(&x),
            );
            for j in 0..6 {
                assert!(
                    (a[j] - b[j]).abs() < 1e-11 * b[j],
                    "joint {j}: {} vs {}",
                    a[j],
                    b[j]
                );
            }
        }
        assert_eq!(streamed.joint_rows(), direct.joint_rows());
    }
}
