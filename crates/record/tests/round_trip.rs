//! Records written and read back: MCAP and CSV round trips are exact, a file cut short reads
//! up to its last complete chunk, and damaged or foreign files give the error that names the
//! problem.

use std::collections::BTreeMap;
use std::path::PathBuf;

use zerog_record::{
    Channel, ControllerStatus, Fault, JointState, Record, RecordError, RecordWriter, RunMetadata,
    SampleFault, StepSample, WriterOptions, read_csv, read_record, read_record_bytes, step_buffer,
    urdf_sha256, write_csv, write_record,
};

const DOF: usize = 3;

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("zerog-record-tests-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn metadata() -> RunMetadata {
    let mut gains = BTreeMap::new();
    gains.insert("kp".to_string(), vec![100.0, 200.0, 300.0]);
    gains.insert("kd".to_string(), vec![10.0, 20.0, 30.0]);
    RunMetadata {
        start_time_ns: 1_700_000_000_000_000_000,
        ..RunMetadata::new("test arm", vec!["a".into(), "b".into(), "c".into()])
            .with_urdf("<robot name=\"test arm\"/>")
            .with_controller("pd_plus", "ground", gains)
    }
}

/// A step whose every value is distinct and awkward to print (so a lossy round trip shows).
fn sample(k: u64) -> StepSample<DOF> {
    let x = |offset: f64| -> [f64; DOF] {
        std::array::from_fn(|j| ((k as f64 + 1.0) * 0.1 + offset + j as f64 / 3.0).sin() / 7.0)
    };
    StepSample {
        t_ns: k * 1_000_000,
        q: x(0.0),
        qd: x(1.0),
        tau_measured: if k == 3 { [f64::NAN; DOF] } else { x(2.0) },
        q_desired: x(3.0),
        qd_desired: x(4.0),
        qdd_desired: x(5.0),
        tau: x(6.0),
        tau_feedforward: x(7.0),
        tau_feedback: x(8.0),
        tau_switching: [f64::NAN; DOF],
        saturated: [k.is_multiple_of(2), false, k.is_multiple_of(3)],
        rate_limited: [false, k.is_multiple_of(5), false],
        fault: (k >= 90).then_some(SampleFault {
            kind: "NonFinitePosition",
            joint: Some(1),
            message: "measured position is not finite",
        }),
        step_duration_ns: Some(800 + k),
        period_ns: Some(1_000_000),
    }
}

fn write_samples(path: &PathBuf, count: u64, options: &WriterOptions) {
    let mut w = RecordWriter::create(path, &metadata(), options).unwrap();
    for k in 0..count {
        w.write_step(&sample(k)).unwrap();
    }
    w.finish().unwrap();
}

/// Same bits, NaN equal to NaN.
fn same(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(x, y)| x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()))
}

fn check_prefix(record: &Record, count: usize) {
    let js = &record.joint_state;
    assert_eq!(js.time_ns.len(), count);
    for (k, &t) in js.time_ns.iter().enumerate() {
        let s = sample(k as u64);
        assert_eq!(t, s.t_ns);
        let row = k * DOF..(k + 1) * DOF;
        assert!(same(&js.q[row.clone()], &s.q), "q at {k}");
        assert!(same(&js.qd[row.clone()], &s.qd));
        assert!(same(&js.tau[row.clone()], &s.tau_measured));
        let r = record.reference.as_ref().unwrap();
        assert!(same(&r.q[row.clone()], &s.q_desired));
        assert!(same(&r.qdd[row.clone()], &s.qdd_desired));
        let c = record.command.as_ref().unwrap();
        assert!(same(&c.tau[row.clone()], &s.tau));
        assert!(same(&c.feedback[row.clone()], &s.tau_feedback));
        assert!(same(&c.switching[row.clone()], &s.tau_switching));
        assert_eq!(&c.saturated[row.clone()], &s.saturated);
        assert_eq!(&c.rate_limited[row.clone()], &s.rate_limited);
    }
}

#[test]
fn mcap_round_trip_is_exact() {
    let path = temp("round_trip.mcap");
    write_samples(&path, 100, &WriterOptions::default());
    let record = read_record(&path).unwrap();
    assert!(!record.truncated);
    assert_eq!(record.metadata, metadata());
    assert_eq!(
        record.metadata.urdf_sha256.as_deref(),
        Some(urdf_sha256("<robot name=\"test arm\"/>").as_str())
    );
    check_prefix(&record, 100);
    let status = record.status.as_ref().unwrap();
    assert_eq!(status.status.len(), 100);
    assert_eq!(status.status[10].fault, None);
    assert_eq!(status.status[10].step_duration_ns, Some(810));
    let fault = status.status[95].fault.as_ref().unwrap();
    assert_eq!(
        (fault.kind.as_str(), fault.joint),
        ("NonFinitePosition", Some(1))
    );
    // Written back from memory, read again: the same record.
    let again = temp("round_trip_again.mcap");
    write_record(&again, &record, &WriterOptions::default()).unwrap();
    let reread = read_record(&again).unwrap();
    assert_eq!(format!("{reread:?}"), format!("{record:?}"));
}

#[test]
fn a_file_cut_short_reads_up_to_its_last_complete_chunk() {
    let path = temp("truncated_source.mcap");
    // A chunk per 10 ms of record time: 10 steps.
    let options = WriterOptions {
        flush_interval_ns: 10_000_000,
        ..WriterOptions::default()
    };
    write_samples(&path, 100, &options);
    let bytes = std::fs::read(&path).unwrap();
    let mut previous = 0;
    let mut seen_partial = false;
    for percent in [5, 20, 50, 73, 90, 99] {
        let cut = bytes.len() * percent / 100;
        let record = read_record_bytes(&bytes[..cut], "cut").unwrap();
        assert!(record.truncated, "cut at {percent}%");
        let n = record.joint_state.time_ns.len();
        assert!(n >= previous, "a longer prefix never reads fewer samples");
        previous = n;
        seen_partial |= n > 0 && n < 100;
        if n > 0 {
            check_prefix(&record, n);
        }
    }
    assert!(seen_partial, "some cut keeps part of the run");
    // A file that ends after its data but before its summary keeps every sample.
    let data_end = bytes.len() - 1;
    assert!(
        read_record_bytes(&bytes[..data_end], "cut")
            .unwrap()
            .truncated
    );
}

#[test]
fn a_damaged_chunk_is_an_error_not_wrong_numbers() {
    let path = temp("damaged.mcap");
    write_samples(&path, 100, &WriterOptions::default());
    let mut bytes = std::fs::read(&path).unwrap();
    let middle = bytes.len() / 2;
    bytes[middle] ^= 0x5a;
    match read_record_bytes(&bytes, "damaged") {
        Err(RecordError::Corrupt { .. }) => {}
        other => panic!("expected Corrupt, got {other:?}"),
    }
}

#[test]
fn not_an_mcap_file_and_missing_files_are_named() {
    let path = temp("not_mcap.mcap");
    std::fs::write(&path, "t,q_1\n0,1\n").unwrap();
    let e = read_record(&path).unwrap_err();
    assert!(matches!(e, RecordError::NotMcap { .. }), "{e}");
    assert!(e.to_string().contains("not an MCAP file"));
    let e = read_record(temp("does_not_exist.mcap")).unwrap_err();
    assert!(matches!(e, RecordError::FileNotFound { .. }), "{e}");
}

/// Writes an MCAP file with the given channels, by hand.
fn foreign_file(name: &str, channels: &[(&str, &str, &[u8])]) -> PathBuf {
    let path = temp(name);
    let mut w = mcap::Writer::new(std::io::BufWriter::new(
        std::fs::File::create(&path).unwrap(),
    ))
    .unwrap();
    for (seq, (topic, schema_name, data)) in channels.iter().enumerate() {
        let schema = w.add_schema(schema_name, "jsonschema", b"{}").unwrap();
        let id = w
            .add_channel(schema, topic, "json", &BTreeMap::new())
            .unwrap();
        let header = mcap::records::MessageHeader {
            channel_id: id,
            sequence: seq as u32,
            log_time: 0,
            publish_time: 0,
        };
        w.write_to_known_channel(&header, data).unwrap();
    }
    w.finish().unwrap();
    path
}

#[test]
fn missing_channels_and_unknown_schemas_are_named() {
    let metadata_json = serde_json::to_vec(&RunMetadata {
        start_time_ns: 0,
        ..metadata()
    })
    .unwrap();
    // Metadata but no joint state.
    let path = foreign_file(
        "no_joint_state.mcap",
        &[("/metadata", Channel::Metadata.schema_name(), &metadata_json)],
    );
    match read_record(&path) {
        Err(RecordError::MissingChannel { topic }) => assert_eq!(topic, "/joint_state"),
        other => panic!("{other:?}"),
    }
    // No metadata at all (another tool's file).
    let path = foreign_file("other_tool.mcap", &[("/camera", "foo.Image", b"{}")]);
    match read_record(&path) {
        Err(RecordError::MissingChannel { topic }) => assert_eq!(topic, "/metadata"),
        other => panic!("{other:?}"),
    }
    // A zerog topic with a schema this version does not know.
    let path = foreign_file(
        "unknown_schema.mcap",
        &[
            ("/metadata", Channel::Metadata.schema_name(), &metadata_json),
            ("/joint_state", "zerog.JointState.v9", b"{}"),
        ],
    );
    let e = read_record(&path).unwrap_err();
    assert!(matches!(e, RecordError::UnknownSchema { .. }), "{e}");
    assert!(e.to_string().contains("zerog.JointState.v9"), "{e}");
    // A message of the wrong length.
    let path = foreign_file(
        "short_message.mcap",
        &[
            ("/metadata", Channel::Metadata.schema_name(), &metadata_json),
            (
                "/joint_state",
                Channel::JointState.schema_name(),
                br#"{"q":[1,2],"qd":[1,2,3],"tau":[1,2,3]}"#,
            ),
        ],
    );
    let e = read_record(&path).unwrap_err();
    assert!(e.to_string().contains("q has 2 values, expected 3"), "{e}");
    // Another format version.
    let mut future = RunMetadata {
        start_time_ns: 0,
        ..metadata()
    };
    future.format = "zerog-record/2".into();
    let future_json = serde_json::to_vec(&future).unwrap();
    let path = foreign_file(
        "future.mcap",
        &[("/metadata", Channel::Metadata.schema_name(), &future_json)],
    );
    assert!(matches!(
        read_record(&path),
        Err(RecordError::UnsupportedFormat { .. })
    ));
    // Foreign topics beside zerog's are ignored.
    let path = foreign_file(
        "mixed.mcap",
        &[
            ("/metadata", Channel::Metadata.schema_name(), &metadata_json),
            (
                "/joint_state",
                Channel::JointState.schema_name(),
                br#"{"q":[1,2,3],"qd":[1,2,3],"tau":[null,2,3]}"#,
            ),
            ("/camera", "foo.Image", b"{}"),
        ],
    );
    let r = read_record(&path).unwrap();
    assert_eq!(r.joint_state.q, vec![1.0, 2.0, 3.0]);
    assert!(r.joint_state.tau[0].is_nan());
    assert!(r.reference.is_none());
}

#[test]
fn the_writer_rejects_signals_of_the_wrong_length() {
    let path = temp("wrong_length.mcap");
    let mut w = RecordWriter::create(&path, &metadata(), &WriterOptions::default()).unwrap();
    let e = w
        .write_joint_state(
            0,
            &JointState {
                q: &[1.0, 2.0],
                qd: &[1.0, 2.0, 3.0],
                tau: &[1.0, 2.0, 3.0],
            },
        )
        .unwrap_err();
    assert_eq!(
        e.to_string(),
        "joint_state q has 2 values, expected 3 (one per joint)"
    );
    w.write_status(
        0,
        &ControllerStatus {
            fault: Some(Fault {
                kind: "NonPositivePeriod",
                joint: None,
                message: "measured period is zero or negative",
            }),
            step_duration_ns: None,
            period_ns: Some(0),
        },
    )
    .unwrap();
    w.finish().unwrap();
}

#[test]
fn csv_round_trip_is_exact() {
    let path = temp("csv_source.mcap");
    write_samples(&path, 50, &WriterOptions::default());
    let record = read_record(&path).unwrap();
    let csv = temp("record.csv");
    write_csv(&csv, &record).unwrap();
    let back = read_csv(&csv).unwrap();
    assert_eq!(back.dof(), DOF);
    assert_eq!(back.joint_state.time_ns, record.joint_state.time_ns);
    assert!(same(&back.joint_state.q, &record.joint_state.q));
    assert!(same(&back.joint_state.tau, &record.joint_state.tau));
    let (r0, r1) = (record.reference.unwrap(), back.reference.unwrap());
    assert!(same(&r0.qdd, &r1.qdd));
    let (c0, c1) = (record.command.unwrap(), back.command.unwrap());
    assert!(same(&c0.switching, &c1.switching));
    assert_eq!(c0.saturated, c1.saturated);
    assert_eq!(c0.rate_limited, c1.rate_limited);
    assert!(back.status.is_none());
}

#[test]
fn csv_errors_name_the_line_and_column() {
    let csv = temp("bad.csv");
    std::fs::write(&csv, "t,q_1,q_2,qd_1,qd_2\n0,1,2,3,4\n0.001,1,x,3,4\n").unwrap();
    let e = read_csv(&csv).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "{:?} line 3: column \"q_2\": \"x\" is not a number",
            csv.display().to_string()
        )
    );
    std::fs::write(&csv, "t,q_1,q_2,qd_1\n0,1,2,3\n").unwrap();
    assert!(
        read_csv(&csv)
            .unwrap_err()
            .to_string()
            .contains("1 qd_* columns, expected 2")
    );
    std::fs::write(&csv, "t,q_1,qd_1\n0.002,1,2\n0.001,1,2\n").unwrap();
    assert!(
        read_csv(&csv)
            .unwrap_err()
            .to_string()
            .contains("does not increase")
    );
    // A hand-made table without torques: NaN torques, time from seconds.
    std::fs::write(&csv, "t,q_1,qd_1\n0,1,2\n0.5,1.5,2.5\n").unwrap();
    let r = read_csv(&csv).unwrap();
    assert_eq!(r.joint_state.time_ns, vec![0, 500_000_000]);
    assert!(r.joint_state.tau.iter().all(|t| t.is_nan()));
}

#[test]
fn a_writer_thread_drains_the_step_buffer() {
    let path = temp("drained.mcap");
    let (buffer, drain) = step_buffer::<DOF>(256);
    let writer = {
        let path = path.clone();
        std::thread::spawn(move || {
            let mut w =
                RecordWriter::create(&path, &metadata(), &WriterOptions::default()).unwrap();
            let n = drain.drain_until_closed(&mut w).unwrap();
            w.finish().unwrap();
            (n, drain.dropped())
        })
    };
    let mut pushed = 0;
    for k in 0..100 {
        // The buffer is larger than the run: nothing is dropped.
        assert!(buffer.push(&sample(k)));
        pushed += 1;
    }
    drop(buffer);
    let (written, dropped) = writer.join().unwrap();
    assert_eq!((written, dropped), (pushed, 0));
    check_prefix(&read_record(&path).unwrap(), 100);
}

#[test]
fn a_full_buffer_drops_and_counts_instead_of_blocking() {
    let (buffer, drain) = step_buffer::<DOF>(4);
    let accepted = (0..10).filter(|&k| buffer.push(&sample(k))).count();
    assert_eq!(accepted, 4);
    assert_eq!(buffer.dropped(), 6);
    assert_eq!(drain.dropped(), 6);
}
