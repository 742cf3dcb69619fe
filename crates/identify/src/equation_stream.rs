//! The processing of one experiment (see [`crate::Processing`]) streamed in chunks of samples:
//! the equations `W p ≈ τ` are built, filtered, decimated and thinned one chunk at a time and
//! handed to a consumer (the QR compression, the validation sums), so `W` never exists in
//! full and the memory beyond the record does not grow with its length.
//!
//! The zero-phase decimation filter needs a signal's past and future: each chunk is built
//! with a margin of samples on both sides, filtered as a whole, and only its core is kept.
//! The margin is long enough for the filter's impulse response to decay by `e^-40` (below
//! the rounding of a double), so the core equals, to rounding, filtering the whole signal;
//! the chunks at the record's ends see the same ends as the whole signal does.

use std::ops::Range;

use faer::{Mat, MatRef};
use zerog_dynamics::Model;

use crate::butterworth::ButterworthLowPass;
use crate::decimation::Decimator;
use crate::differentiate::central_difference_at;
use crate::error::IdentifyError;
use crate::observation::{Motion, SampleRows, thread_count};
use crate::parameter_layout::ParameterLayout;
use crate::record::ExperimentRecord;
use crate::signal_processing::{Processing, check_processing};

/// The signals of one experiment, ready for the equations: positions (filtered when the
/// processing filters them), the measured velocities and accelerations where given (filtered
/// alike), and which samples are kept. The filtered signals are never made whole: each
/// caller's [`FilteredWindow`] holds them for a stretch of samples around the ones it asks
/// for, filtered from the raw signals with [`ButterworthLowPass::settling_samples`] of margin
/// on each side, so they equal, to rounding, the whole signals filtered (and are the same to
/// the bit when the stretch reaches both ends of the record).
pub(crate) struct Signals<'a> {
    time: &'a [f64],
    /// The grid period when the samples are treated as uniform (with filtering).
    grid: Option<f64>,
    q: &'a [Vec<f64>],
    qd: Option<&'a [Vec<f64>]>,
    qdd: Option<&'a [Vec<f64>]>,
    /// The position filter, with its settling margin (samples).
    filter: Option<(ButterworthLowPass, usize)>,
    tau: &'a [Vec<f64>],
    /// The samples (record indices) whose equations are made.
    pub(crate) keep: Range<usize>,
    /// Samples per second.
    pub(crate) rate: f64,
}

/// The position-filtered `q`, `q̇`, `q̈` (the last two where measured) of the samples `span`,
/// joint by joint: one caller's stretch of the filtered signals (see [`Signals`]).
#[derive(Default)]
pub(crate) struct FilteredWindow {
    span: Range<usize>,
    signals: [Vec<Vec<f64>>; 3],
}

/// A filtered stretch spans at least this many settling margins, so the margins filtered on
/// both sides add at most a quarter to the filter's work.
const WINDOW_MARGINS: usize = 8;

impl<'a> Signals<'a> {
    /// Checks `record` against `processing` and prepares its signals: the position filter on
    /// `q` and on the measured `qd`, `qdd` (a derivative of the filtered positions equals the
    /// filtered derivative, so filtering both alike keeps them consistent); the missing
    /// derivatives are central differences (of the measured `qd` for `qdd` when only `qd` is
    /// given), which drop one sample at each end; then `border` samples at each end.
    pub(crate) fn new<const N: usize>(
        record: &'a ExperimentRecord,
        processing: &Processing,
    ) -> Result<Self, IdentifyError> {
        check_processing(processing)?;
        let tau = record.require_tau("identification")?;
        if record.dof() != N {
            return Err(IdentifyError::LengthMismatch {
                what: "experiment record (number of joints)".into(),
                expected: N,
                found: record.dof(),
            });
        }
        let clock = record.clock_deviation();
        let period = clock.period;
        let filtering = processing.position_filter.is_some() || processing.decimation > 1;
        let tolerance = processing.uniform_tolerance * period + clock.resolution;
        if filtering && clock.largest > tolerance {
            return Err(IdentifyError::InvalidArgument {
                what: "sample times".into(),
                value: format!(
                    "non-uniform: sample {} is {:.3e} s ({:.3e} periods) off the grid t0 + k·{period:.6e} s",
                    clock.index,
                    clock.largest,
                    clock.largest / period
                ),
                expected: format!(
                    "every stamp within {} periods of it (uniform_tolerance, plus {:.1e} s for the stamps' float rounding) for filtering and decimation",
                    processing.uniform_tolerance, clock.resolution
                ),
            });
        }
        let rate = 1.0 / period;
        let filter = match processing.position_filter {
            Some((order, cutoff)) => {
                let f = ButterworthLowPass::new(order, cutoff, rate)?;
                let settle = f.settling_samples();
                Some((f, settle))
            }
            None => None,
        };
        let (q, qd, qdd) = (record.q(), record.qd(), record.qdd());
        let first = usize::from(qd.is_none() || qdd.is_none());
        let derived = record.len() - 2 * first;
        let border = processing.border;
        if derived <= 2 * border + 1 {
            return Err(IdentifyError::TooFewSamples {
                what: "experiment record after border trimming".into(),
                needed: 2 * border + 2 + 2 * first,
                found: record.len(),
            });
        }
        Ok(Self {
            time: record.time(),
            // With filtering the record is on a uniform grid (checked above) and the filters
            // assume it; differences on the grid rather than on the stamps keep the stamps'
            // rounding (epoch clocks) out of the derivatives.
            grid: filtering.then_some(period),
            q,
            qd,
            qdd,
            filter,
            tau,
            keep: first + border..first + derived - border,
            rate,
        })
    }

    /// The time of sample `k` from the first.
    fn t(&self, k: usize) -> f64 {
        match self.grid {
            Some(period) => k as f64 * period,
            None => self.time[k] - self.time[0],
        }
    }

    /// `q`, `q̇`, `q̈` of samples `range` (within [`Self::keep`] or its neighbours used for
    /// differences), joint by joint, into `out` (resized); `window` holds the filtered
    /// signals between calls (refilled when `range` leaves it).
    pub(crate) fn motion(
        &self,
        range: Range<usize>,
        out: &mut [Vec<Vec<f64>>; 3],
        window: &mut FilteredWindow,
    ) {
        let dof = self.q.len();
        for signal in out.iter_mut() {
            signal.resize(dof, Vec::new());
            for c in signal.iter_mut() {
                c.clear();
            }
        }
        let differences = self.qd.is_none() || self.qdd.is_none();
        // Sample k of the signals read is `k - base` of their slices.
        let (q, qd, qdd, base) = match &self.filter {
            None => (self.q, self.qd, self.qdd, 0),
            Some((filter, settle)) => {
                let need = range.start.saturating_sub(1)..(range.end + 1).min(self.time.len());
                if need.start < window.span.start || need.end > window.span.end {
                    self.fill(window, need, filter, *settle);
                }
                let [q, qd, qdd] = &window.signals;
                (
                    &q[..],
                    self.qd.map(|_| &qd[..]),
                    self.qdd.map(|_| &qdd[..]),
                    window.span.start,
                )
            }
        };
        for k in range {
            // Only with differences is a neighbour needed (and there, k ≥ 1 by `keep`).
            let t = if differences {
                [self.t(k - 1), self.t(k), self.t(k + 1)]
            } else {
                [0.0; 3]
            };
            let i = k - base;
            let around = |x: &[f64]| [x[i - 1], x[i], x[i + 1]];
            for j in 0..dof {
                let q = &q[j];
                let qd_j = match qd {
                    Some(v) => v[j][i],
                    None => central_difference_at(t, around(q)).0,
                };
                let qdd_j = match (qdd, qd) {
                    (Some(a), _) => a[j][i],
                    (None, Some(v)) => central_difference_at(t, around(&v[j])).0,
                    (None, None) => central_difference_at(t, around(q)).1,
                };
                out[0][j].push(q[i]);
                out[1][j].push(qd_j);
                out[2][j].push(qdd_j);
            }
        }
    }

    /// Refills `window` with the filtered signals of at least `need` (and up to
    /// [`WINDOW_MARGINS`] settling margins beyond its start), each filtered from the raw
    /// samples `settle` beyond the window on both sides (fewer at the record's ends, which
    /// the filter's end treatment then sees as the whole signal's filter does).
    fn fill(
        &self,
        window: &mut FilteredWindow,
        need: Range<usize>,
        filter: &ButterworthLowPass,
        settle: usize,
    ) {
        let len = self.time.len();
        let span = need.start..(need.start + need.len().max(WINDOW_MARGINS * settle)).min(len);
        let source = span.start.saturating_sub(settle)..(span.end + settle).min(len);
        let core = span.start - source.start..span.end - source.start;
        let raw = [Some(self.q), self.qd, self.qdd];
        for (signal, raw) in window.signals.iter_mut().zip(raw) {
            let Some(raw) = raw else {
                signal.clear();
                continue;
            };
            signal.resize(raw.len(), Vec::new());
            for (out, x) in signal.iter_mut().zip(raw) {
                let filtered = filter.filtfilt(&x[source.clone()]);
                out.clear();
                out.extend_from_slice(&filtered[core.clone()]);
            }
        }
        window.span = span;
    }

    /// The measured torques, joint by joint (record indices).
    pub(crate) fn tau(&self) -> &[Vec<f64>] {
        self.tau
    }
}

/// Takes the processed equations of one joint, a chunk at a time: `equations` has the
/// joint's columns ([`ParameterLayout::row_columns`]) and the torque last.
pub(crate) trait ChunkSink {
    fn absorb(&mut self, joint: usize, equations: MatRef<'_, f64>);
}

/// How the samples are cut into chunks.
struct Chunking {
    /// Samples per chunk core (a multiple of the decimation factor).
    core: usize,
    /// Samples built and filtered beyond each side of the core.
    margin: usize,
}

/// Samples per chunk without decimation: a joint's chunk (≤ 256 × 80 doubles, 160 kB) stays
/// in the L2 cache.
const PLAIN_CHUNK: usize = 256;

impl Chunking {
    fn new(decimator: &Decimator) -> Self {
        match decimator.filter() {
            None => Self {
                core: PLAIN_CHUNK,
                margin: 0,
            },
            Some(filter) => {
                let margin = filter.settling_samples();
                // A core of eight margins wastes a fifth of the work on the margins.
                let core = (8 * margin).max(2048).next_multiple_of(decimator.factor());
                Self { core, margin }
            }
        }
    }
}

/// Streams the equations of `signals` under `processing` to sinks made by `make`, one per
/// thread, and returns them (the chunks shared out among threads in contiguous runs).
pub(crate) fn stream_equations<const N: usize, S: ChunkSink + Send>(
    model: &Model<f64, N>,
    layout: &ParameterLayout,
    signals: &Signals<'_>,
    processing: &Processing,
    make: &(dyn Fn() -> S + Sync),
) -> Result<Vec<S>, IdentifyError> {
    let decimator = Decimator::new(
        processing.decimation,
        signals.rate,
        processing.decimation_filter_order,
    )?;
    if let Some(t) = &processing.velocity_threshold
        && t.len() != N
    {
        return Err(IdentifyError::LengthMismatch {
            what: "velocity thresholds".into(),
            expected: N,
            found: t.len(),
        });
    }
    let chunking = Chunking::new(&decimator);
    let keep = signals.keep.clone();
    let cores: Vec<Range<usize>> = (keep.start..keep.end)
        .step_by(chunking.core)
        .map(|s| s..(s + chunking.core).min(keep.end))
        .collect();
    let columns: Vec<Vec<usize>> = (0..N).map(|j| layout.row_columns(j)).collect();
    // Row layout of a chunk: per joint its columns and τ_j, then q̇ of every joint (the speed
    // of the row-removal rule, decimated like the rest).
    let mut offsets = Vec::with_capacity(N + 1);
    let mut width = 0;
    for c in &columns {
        offsets.push(width);
        width += c.len() + 1;
    }
    offsets.push(width);
    width += N;
    let rows = chunking.core + 2 * chunking.margin;
    let pad = decimator.filter().map_or(0, |f| f.padding(rows));
    crate::memory::require_bytes(
        crate::memory::f64_bytes((rows + 2 * pad) * width, &|| "an equation chunk".into())?,
        &|| format!("an equation chunk of {rows} samples × {width} values"),
    )?;
    let threads = thread_count(keep.len(), 4 * PLAIN_CHUNK).min(cores.len().max(1));
    let share = cores.len().div_ceil(threads.max(1)).max(1);
    let layout_ref = ChunkLayout {
        columns: &columns,
        offsets: &offsets,
        width,
    };
    let sinks = std::thread::scope(|scope| {
        let handles: Vec<_> = cores
            .chunks(share)
            .map(|mine| {
                let (layout_ref, chunking, decimator) = (&layout_ref, &chunking, &decimator);
                scope.spawn(move || {
                    let mut sink = make();
                    let mut worker = ChunkWorker::<N>::new(layout);
                    for core in mine {
                        worker.run(
                            model,
                            layout,
                            signals,
                            processing,
                            layout_ref,
                            chunking,
                            decimator,
                            core.clone(),
                            &mut sink,
                        );
                    }
                    sink
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("equation stream thread"))
            .collect::<Vec<S>>()
    });
    Ok(sinks)
}

/// Where each joint's values sit in a chunk row.
struct ChunkLayout<'a> {
    columns: &'a [Vec<usize>],
    offsets: &'a [usize],
    width: usize,
}

/// One thread's scratch memory, reused from chunk to chunk.
struct ChunkWorker<const N: usize> {
    rows: SampleRows<N>,
    motion: [Vec<Vec<f64>>; 3],
    window: FilteredWindow,
    block: Vec<f64>,
    out: Vec<Mat<f64>>,
}

impl<const N: usize> ChunkWorker<N> {
    fn new(layout: &ParameterLayout) -> Self {
        Self {
            rows: SampleRows::new(layout),
            motion: [Vec::new(), Vec::new(), Vec::new()],
            window: FilteredWindow::default(),
            block: Vec::new(),
            out: Vec::new(),
        }
    }

    /// Builds, filters and thins the chunk around `core` and hands each joint's rows to
    /// `sink`.
    #[allow(clippy::too_many_arguments)] // the stream's shared context, passed down once
    fn run<S: ChunkSink>(
        &mut self,
        model: &Model<f64, N>,
        layout: &ParameterLayout,
        signals: &Signals<'_>,
        processing: &Processing,
        chunk: &ChunkLayout<'_>,
        chunking: &Chunking,
        decimator: &Decimator,
        core: Range<usize>,
        sink: &mut S,
    ) {
        let keep = &signals.keep;
        let built = core.start.saturating_sub(chunking.margin).max(keep.start)
            ..(core.end + chunking.margin).min(keep.end);
        let n = built.len();
        let pad = decimator.filter().map_or(0, |f| f.padding(n));
        let width = chunk.width;
        // Not cleared: every value of the block is written below (the rows' entries, τ and q̇,
        // and the padding by the filter's extension), so only a change of size touches it.
        self.block.resize((n + 2 * pad) * width, 0.0);
        signals.motion(built.clone(), &mut self.motion, &mut self.window);
        let motion = Motion {
            q: &self.motion[0],
            qd: &self.motion[1],
            qdd: &self.motion[2],
        };
        let standard = layout.standard_count();
        let tau = signals.tau();
        for (i, k) in built.clone().enumerate() {
            self.rows.evaluate(model, &motion, i);
            let row = &mut self.block[(pad + i) * width..(pad + i + 1) * width];
            for j in 0..N {
                let (entries, drive) = self.rows.row(layout, j);
                let dst = &mut row[chunk.offsets[j]..chunk.offsets[j + 1]];
                for (d, &c) in dst.iter_mut().zip(&chunk.columns[j]) {
                    *d = if c < standard {
                        entries[c]
                    } else {
                        drive[c - standard]
                    };
                }
                dst[chunk.columns[j].len()] = tau[j][k];
                row[chunk.offsets[N] + j] = motion.qd[j][i];
            }
        }
        if let Some(filter) = decimator.filter() {
            filter.filtfilt_padded_columns(&mut self.block, width, pad);
        }
        // The core's samples that decimation keeps (every factor-th from the first kept one)
        // and, per joint, that are fast enough.
        let factor = decimator.factor();
        let first = core.start + (factor - (core.start - keep.start) % factor) % factor;
        let picked: Vec<usize> = (first..core.end).step_by(factor).collect();
        self.out.resize_with(N, Mat::new);
        for j in 0..N {
            let cols = chunk.columns[j].len() + 1;
            let fast: Vec<usize> = picked
                .iter()
                .map(|k| pad + k - built.start)
                .filter(|&r| {
                    processing
                        .velocity_threshold
                        .as_ref()
                        .is_none_or(|t| self.block[r * width + chunk.offsets[N] + j].abs() >= t[j])
                })
                .collect();
            let out = &mut self.out[j];
            out.resize_with(fast.len(), cols, |_, _| 0.0);
            for (i, &r) in fast.iter().enumerate() {
                let src = &self.block[r * width + chunk.offsets[j]..];
                for c in 0..cols {
                    out[(i, c)] = src[c];
                }
            }
            if !fast.is_empty() {
                sink.absorb(j, out.as_ref());
            }
        }
    }
}
