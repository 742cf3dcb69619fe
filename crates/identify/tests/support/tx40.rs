//! Test support: the real Stäubli TX40 log (tests/data/staubli_tx40) as its files hold it, the
//! drives it needs, and the ways a real log differs from a clean one (a jittered clock with
//! dropped samples, currents instead of torques), for any test file to build hard cases from
//! (`mod support;`, then `support::tx40`).

use std::path::PathBuf;

use zerog_dynamics::{ChainSelection, Model, RobotDescription};
use zerog_identify::{
    ClockReport, CoupledDrive, CsvColumns, CsvTable, DriveTerms, ExperimentOptions,
    ExperimentRecord, ParameterLayout, Processing, SplitMix64, Transmission,
};

pub fn tx40_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/staubli_tx40")
}

/// The log's gear ratios (its README).
pub const TX40_RATIOS: [f64; 6] = [32.0, 32.0, 45.0, -48.0, 45.0, 32.0];
/// Its per-joint velocity thresholds for the Coulomb rows (its README's `dq_lim`).
pub const TX40_DQ_LIM: [f64; 6] = [0.0501, 0.0501, 0.0750, 0.0716, 0.0559, 0.1222];
/// Its sample period (5 kHz).
pub const TX40_PERIOD: f64 = 0.0002;

/// The log as its files hold it: motor encoder angles and motor torques at 5 kHz.
pub fn tx40_motor_log() -> ExperimentRecord {
    let joints: Vec<String> = (1..=6).map(|j| format!("Joint_{j}")).collect();
    let columns = CsvColumns {
        sample_period: Some(TX40_PERIOD),
        q: joints.iter().map(|j| j.as_str().into()).collect(),
        ..Default::default()
    };
    let positions = CsvTable::read(tx40_dir().join("pos_read_data.csv")).unwrap();
    let torques = CsvTable::read(tx40_dir().join("curr_data.csv")).unwrap();
    let names: Vec<&str> = joints.iter().map(String::as_str).collect();
    ExperimentRecord::from_table(&positions, &columns)
        .unwrap()
        .with_torques(torques.select(&names).unwrap())
        .unwrap()
}

/// The TX40's drives, described once: gear ratios and the coupled wrist (motor 6 also turns
/// with joint 5).
pub fn tx40_drives() -> Transmission {
    Transmission::from_ratios(&TX40_RATIOS)
        .unwrap()
        .with_coupling(5, 4, TX40_RATIOS[5])
        .unwrap()
}

/// A motor-side log made joint-side by `options` (its drives and clock), with the URDF's MDH
/// offsets on q2 and q3, and what was done to its clock.
pub fn tx40_joint_record(
    log: ExperimentRecord,
    options: &ExperimentOptions,
) -> (ExperimentRecord, ClockReport) {
    let (mut record, clock) = log.with_options(options).unwrap();
    let half_pi = std::f64::consts::FRAC_PI_2;
    record
        .offset_positions(&[0.0, -half_pi, half_pi, 0.0, 0.0, 0.0])
        .unwrap();
    (record, clock)
}

pub fn tx40_model() -> Model<f64, 6> {
    RobotDescription::from_urdf_file(
        tx40_dir().join("tx40_mdh_modified.urdf"),
        &ChainSelection::default(),
    )
    .unwrap()
    .to_model()
    .unwrap()
}

pub fn tx40_layout() -> ParameterLayout {
    ParameterLayout::new(
        6,
        DriveTerms {
            torque_offsets: true,
            coupled: vec![CoupledDrive::sum_of("m6", &[4, 5], 6)],
        },
    )
    .unwrap()
}

/// The README's processing for a log at `period` (s): a 4th-order zero-phase Butterworth at
/// 100 Hz on the positions, 4 ms of border trimmed, decimation to 50 Hz, the slow rows removed.
/// (FIGAROH's script passes `ts·fc/2` as scipy's normalised cutoff, so its position filter is
/// really at 25 Hz; with 25 Hz the worst errors against its results drop from 1.9 % to 1.1 %
/// (friction) and 1.5 % (well-identified): the README's 100 Hz is kept.)
pub fn tx40_processing(period: f64) -> Processing {
    let per_second = (1.0 / period).round() as usize;
    Processing {
        position_filter: Some((4, 100.0)),
        border: per_second / 250,
        decimation: per_second / 50,
        decimation_filter_order: 8,
        velocity_threshold: Some(TX40_DQ_LIM.to_vec()),
        ..Processing::default()
    }
}

/// Every `every`-th sample of a record on a uniform clock: the same log at a lower rate.
pub fn subsample(record: &ExperimentRecord, every: usize) -> ExperimentRecord {
    subsample_from(record, 0, every)
}

/// Every `every`-th sample from sample `first`: the same lower rate at another phase (other
/// source samples, so other noise).
pub fn subsample_from(record: &ExperimentRecord, first: usize, every: usize) -> ExperimentRecord {
    let picks: Vec<usize> = (first..record.len()).step_by(every).collect();
    pick(record, &picks)
}

/// A logger's clock on a record sampled uniformly and finely (the truth): a nominal period of
/// `every` source samples, each stamp off by up to `±jitter` of it (uniform, rounded to the
/// source's period, so every value is one the source measured, at its true time), and each
/// sample but the first and last dropped with probability `drop`. Deterministic in `seed`.
pub fn jitter_clock(
    record: &ExperimentRecord,
    every: usize,
    jitter: f64,
    drop: f64,
    seed: u64,
) -> ExperimentRecord {
    assert!(
        jitter < 0.5,
        "a jitter below half a period keeps the stamps in order"
    );
    let mut rng = SplitMix64::new(seed);
    let spread = jitter * every as f64;
    let last = (record.len() - 1) / every;
    let mut picks = Vec::new();
    for k in 0..=last {
        let offset = rng.uniform(-spread, spread).round() as i64;
        let dropped = rng.unit() < drop;
        if dropped && k != 0 && k != last {
            continue;
        }
        let index = (k * every) as i64 + offset;
        picks.push(index.clamp(0, record.len() as i64 - 1) as usize);
    }
    pick(record, &picks)
}

/// The record's torques as motor currents of motors with torque constants `constants`
/// (N·m/A): `i = τ_m / k_t`.
pub fn to_currents(record: &ExperimentRecord, constants: &[f64]) -> ExperimentRecord {
    let currents = record
        .tau()
        .unwrap()
        .iter()
        .zip(constants)
        .map(|(tau, k)| tau.iter().map(|x| x / k).collect())
        .collect();
    ExperimentRecord::new(record.time().to_vec(), record.q().to_vec())
        .unwrap()
        .with_torques(currents)
        .unwrap()
}

fn pick(record: &ExperimentRecord, picks: &[usize]) -> ExperimentRecord {
    let at = |s: &[Vec<f64>]| -> Vec<Vec<f64>> {
        s.iter()
            .map(|c| picks.iter().map(|&k| c[k]).collect())
            .collect()
    };
    let time = picks.iter().map(|&k| record.time()[k]).collect();
    let mut out = ExperimentRecord::new(time, at(record.q())).unwrap();
    if let Some(tau) = record.tau() {
        out = out.with_torques(at(tau)).unwrap();
    }
    out
}

/// The whole log joint-side through its drives, on its own uniform 5 kHz clock.
pub fn tx40_record() -> ExperimentRecord {
    let options = ExperimentOptions {
        drives: Some(tx40_drives()),
        ..Default::default()
    };
    tx40_joint_record(tx40_motor_log(), &options).0
}

/// Samples `[start, end)` of a record: one file of a log split into several.
pub fn part(record: &ExperimentRecord, start: usize, end: usize) -> ExperimentRecord {
    let picks: Vec<usize> = (start..end.min(record.len())).collect();
    pick(record, &picks)
}
