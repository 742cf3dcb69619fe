//! Identification takes a zerog run record (MCAP or CSV) as its input.

use zerog_identify::{ExperimentRecord, IdentifyError};
use zerog_record::{Record, RecordWriter, RunMetadata, WriterOptions, write_csv};

const DOF: usize = 3;
const SAMPLES: usize = 200;

fn record(with_torque: bool) -> Record {
    let names = (1..=DOF).map(|j| format!("j{j}")).collect();
    let mut r = Record::new(RunMetadata::new("test arm", names));
    let js = &mut r.joint_state;
    for k in 0..SAMPLES {
        js.time_ns.push(k as u64 * 2_000_000);
        for j in 0..DOF {
            let t = k as f64 * 2e-3;
            js.q.push((t * (j + 1) as f64).sin() / 3.0);
            js.qd
                .push((t * (j + 1) as f64).cos() * (j + 1) as f64 / 3.0);
            js.tau.push(if with_torque {
                (t + j as f64).sin() * 10.0
            } else {
                f64::NAN
            });
        }
    }
    r
}

fn temp(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("zerog_identify_{}_{name}", std::process::id()))
}

fn write_mcap(path: &std::path::Path, r: &Record) {
    let mut w = RecordWriter::create(path, &r.metadata, &WriterOptions::default()).unwrap();
    w.write_record(r).unwrap();
    w.finish().unwrap();
}

#[test]
fn an_mcap_record_becomes_the_same_experiment() {
    let r = record(true);
    let path = temp("run.mcap");
    write_mcap(&path, &r);
    let e = ExperimentRecord::from_run_file(&path).unwrap();
    std::fs::remove_file(&path).ok();
    assert_eq!((e.len(), e.dof()), (SAMPLES, DOF));
    for k in 0..SAMPLES {
        assert_eq!(
            e.time()[k],
            (k as u64 * 2_000_000) as f64 * 1e-9,
            "time in seconds from ns"
        );
        for j in 0..DOF {
            assert_eq!(e.q()[j][k], r.joint_state.q[k * DOF + j]);
            assert_eq!(e.qd().unwrap()[j][k], r.joint_state.qd[k * DOF + j]);
            assert_eq!(e.tau().unwrap()[j][k], r.joint_state.tau[k * DOF + j]);
        }
    }
}

#[test]
fn an_unmeasured_torque_is_absent_and_a_csv_record_reads_too() {
    let r = record(false);
    let path = temp("run.csv");
    write_csv(&path, &r).unwrap();
    let e = ExperimentRecord::from_run_file(&path).unwrap();
    std::fs::remove_file(&path).ok();
    assert!(
        e.tau().is_none(),
        "an all-NaN torque channel means not measured"
    );
    assert!(e.require_tau("identification").is_err());
    assert_eq!(e.q()[2][7], r.joint_state.q[7 * DOF + 2]);
}

#[test]
fn a_nan_sample_or_a_missing_file_is_a_typed_error() {
    let mut r = record(true);
    r.joint_state.q[5 * DOF + 1] = f64::NAN;
    assert!(matches!(
        ExperimentRecord::from_run_record(&r),
        Err(IdentifyError::NonFinite { index: 5, .. })
    ));
    let missing = ExperimentRecord::from_run_file("/no/such/run.mcap").unwrap_err();
    assert!(
        missing.to_string().contains("/no/such/run.mcap"),
        "{missing}"
    );
}
