//! The torques a parameter vector predicts on an experiment, beside the processed measured
//! ones, streamed in chunks (see [`crate::equation_stream`]): only the two torque series
//! per joint are kept, never the observation matrix `W` that produces them.

use faer::MatRef;
use zerog_dynamics::Model;

use crate::equation_stream::{ChunkSink, Signals, stream_equations};
use crate::error::IdentifyError;
use crate::parameter_layout::ParameterLayout;
use crate::record::ExperimentRecord;
use crate::signal_processing::Processing;

/// One joint's processed torques: measured, and predicted by the parameters.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct JointPrediction {
    /// The measured torque of each kept equation (after the processing's decimation filter).
    pub measured: Vec<f64>,
    /// `W x` on the same equations.
    pub predicted: Vec<f64>,
}

/// Per joint, the measured torques of `record` processed by `processing` and those the full
/// parameter vector `x` predicts on the same equations, in sample order (a joint's equations
/// may be fewer than the samples where slow rows were removed). Equal, to rounding, to
/// `W x` and `τ` of [`crate::process_experiment`], in the memory of the two results.
pub fn predict_torques<const N: usize>(
    model: &Model<f64, N>,
    layout: &ParameterLayout,
    record: &ExperimentRecord,
    processing: &Processing,
    x: &[f64],
) -> Result<Vec<JointPrediction>, IdentifyError> {
    if x.len() != layout.count() {
        return Err(IdentifyError::LengthMismatch {
            what: "parameter vector for prediction".into(),
            expected: layout.count(),
            found: x.len(),
        });
    }
    let signals = Signals::new::<N>(record, processing)?;
    let columns: Vec<Vec<f64>> = (0..N)
        .map(|j| layout.row_columns(j).iter().map(|&c| x[c]).collect())
        .collect();
    let make = || Predictions {
        x: &columns,
        joints: vec![JointPrediction::default(); N],
    };
    // The threads' sinks hold consecutive runs of chunks, so appending them in order keeps
    // the sample order.
    let mut out = vec![JointPrediction::default(); N];
    for part in stream_equations(model, layout, &signals, processing, &make)? {
        for (all, mine) in out.iter_mut().zip(part.joints) {
            all.measured.extend(mine.measured);
            all.predicted.extend(mine.predicted);
        }
    }
    Ok(out)
}

/// One thread's predictions, chunk after chunk.
struct Predictions<'a> {
    /// Per joint, the parameters of its row's columns.
    x: &'a [Vec<f64>],
    joints: Vec<JointPrediction>,
}

impl ChunkSink for Predictions<'_> {
    fn absorb(&mut self, joint: usize, equations: MatRef<'_, f64>) {
        let x = &self.x[joint];
        let out = &mut self.joints[joint];
        for i in 0..equations.nrows() {
            out.predicted.push(predicted_torque(equations, i, x));
            out.measured.push(equations[(i, x.len())]);
        }
    }
}

/// `W x` of row `i` of a joint's chunk (its columns first, see [`ChunkSink`]).
pub(crate) fn predicted_torque(equations: MatRef<'_, f64>, i: usize, x: &[f64]) -> f64 {
    x.iter()
        .enumerate()
        .map(|(c, v)| equations[(i, c)] * v)
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::drive_terms::DriveTerms;
    use crate::random::SplitMix64;
    use crate::signal_processing::process_experiment;
    use crate::structural::random_motion;

    #[test]
    fn streamed_prediction_equals_w_times_x_of_the_processed_equations() {
        let model = Model::<f64, 6>::default_robot();
        let layout = ParameterLayout::new(6, DriveTerms::default()).unwrap();
        let mut rng = SplitMix64::new(11);
        // Several decimation chunks (cores of at least 2 048 samples), the last partial.
        let m = 5_000;
        let [q, qd, qdd] = random_motion(&model, m, 2.0, 5.0, &mut rng);
        let tau: Vec<Vec<f64>> = (0..6)
            .map(|_| (0..m).map(|_| rng.normal()).collect())
            .collect();
        let time: Vec<f64> = (0..m).map(|k| k as f64 * 1e-3).collect();
        let record = ExperimentRecord::new(time, q)
            .and_then(|r| r.with_velocities(qd))
            .and_then(|r| r.with_accelerations(qdd))
            .and_then(|r| r.with_torques(tau))
            .unwrap();
        let processing = Processing {
            decimation: 5,
            velocity_threshold: Some(vec![0.5; 6]),
            ..Processing::default()
        };
        let x: Vec<f64> = (0..layout.count()).map(|_| rng.normal()).collect();
        let streamed = predict_torques(&model, &layout, &record, &processing, &x).unwrap();
        let data = process_experiment(&model, &layout, &record, &processing).unwrap();
        for (j, (joint, rows)) in streamed.iter().zip(&data.joint_rows).enumerate() {
            assert_eq!(joint.measured.len(), rows.len(), "joint {j}: rows");
            assert_eq!(joint.predicted.len(), rows.len(), "joint {j}: rows");
            // The chunks are filtered with margins where the impulse response has decayed
            // below e^-40: equal to filtering the whole record up to rounding, which the
            // scale of the torques (and of W x) bounds.
            let scale = rows.clone().map(|i| data.tau[i].abs()).fold(1.0, f64::max);
            for (k, i) in rows.clone().enumerate() {
                let predicted: f64 = (0..x.len()).map(|c| data.w[(i, c)] * x[c]).sum();
                let terms: f64 = (0..x.len()).map(|c| (data.w[(i, c)] * x[c]).abs()).sum();
                assert!(
                    (joint.measured[k] - data.tau[i]).abs() < 1e-12 * scale,
                    "joint {j} row {k}: measured {} vs {}",
                    joint.measured[k],
                    data.tau[i]
                );
                assert!(
                    (joint.predicted[k] - predicted).abs() < 1e-12 * terms.max(f64::MIN_POSITIVE),
                    "joint {j} row {k}: predicted {} vs {predicted}",
                    joint.predicted[k]
                );
            }
        }
        let short = predict_torques(&model, &layout, &record, &processing, &x[1..]);
        assert!(matches!(short, Err(IdentifyError::LengthMismatch { .. })));
    }
}
