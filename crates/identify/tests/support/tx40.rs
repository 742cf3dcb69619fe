//! The real Stäubli TX40 log (tests/data/staubli_tx40, from FIGAROH, Apache-2.0) read the way
//! its README describes: motor-side at 5 kHz, joint angles `q = R⁻¹ q_m` and torques
//! `τ = Rᵀ τ_m` with the coupled wrist, the URDF's MDH offsets on q2 and q3, a 4th-order
//! zero-phase Butterworth at 100 Hz on the positions, decimation to 50 Hz and the per-joint
//! removal of rows below `dq_lim`; identified with torque offsets and the coupled wrist drive.
//! Variants of the log (other clocks, split files, currents) start from [`record`].

use std::path::PathBuf;

use zerog_dynamics::{ChainSelection, Model, RobotDescription};
use zerog_identify::{
    CoupledDrive, CsvColumns, CsvTable, DriveTerms, ExperimentRecord, ParameterLayout, Processing,
    Transmission,
};

pub fn data_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/staubli_tx40")
}

pub const RATIOS: [f64; 6] = [32.0, 32.0, 45.0, -48.0, 45.0, 32.0];
pub const DQ_LIM: [f64; 6] = [0.0501, 0.0501, 0.0750, 0.0716, 0.0559, 0.1222];

/// The joint-side record of the whole log.
pub fn record() -> ExperimentRecord {
    let joints: Vec<String> = (1..=6).map(|j| format!("Joint_{j}")).collect();
    let columns = CsvColumns {
        sample_period: Some(0.0002),
        q: joints.iter().map(|j| j.as_str().into()).collect(),
        ..Default::default()
    };
    let positions = CsvTable::read(data_dir().join("pos_read_data.csv")).unwrap();
    let torques = CsvTable::read(data_dir().join("curr_data.csv")).unwrap();
    let names: Vec<&str> = joints.iter().map(String::as_str).collect();
    let motor = ExperimentRecord::from_table(&positions, &columns)
        .unwrap()
        .with_torques(torques.select(&names).unwrap())
        .unwrap();
    let transmission = Transmission::from_ratios(&RATIOS)
        .unwrap()
        .with_coupling(5, 4, RATIOS[5])
        .unwrap();
    let mut record = transmission.to_joint_side(motor).unwrap();
    let half_pi = std::f64::consts::FRAC_PI_2;
    record
        .offset_positions(&[0.0, -half_pi, half_pi, 0.0, 0.0, 0.0])
        .unwrap();
    record
}

pub fn model() -> Model<f64, 6> {
    RobotDescription::from_urdf_file(
        data_dir().join("tx40_mdh_modified.urdf"),
        &ChainSelection::default(),
    )
    .unwrap()
    .to_model()
    .unwrap()
}

/// Torque offsets and the coupled wrist drive on `q5 + q6`.
pub fn layout() -> ParameterLayout {
    ParameterLayout::new(
        6,
        DriveTerms {
            torque_offsets: true,
            coupled: vec![CoupledDrive::sum_of("m6", &[4, 5], 6)],
        },
    )
    .unwrap()
}

/// The README's processing.
pub fn processing() -> Processing {
    Processing {
        position_filter: Some((4, 100.0)),
        border: 20,
        decimation: 100,
        decimation_filter_order: 8,
        velocity_threshold: Some(DQ_LIM.to_vec()),
        ..Processing::default()
    }
}
