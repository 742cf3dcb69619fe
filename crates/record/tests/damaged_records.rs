//! Damaged record files: every damaged or skipped chunk is reported (an error by default, a
//! damage list when gaps are accepted), no damaged length is trusted before it is checked, and
//! paths that are not regular files are refused for what they are.

use std::path::PathBuf;

use mcap::records::op;
use zerog_record::{
    ReadOptions, Record, RecordError, RecordWriter, RunMetadata, StepSample, WriterOptions,
    read_record, read_record_bytes, read_record_bytes_with,
};

const DOF: usize = 2;
const STEPS: u64 = 100;
const LENIENT: ReadOptions = ReadOptions { accept_gaps: true };

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("zerog-damaged-tests-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn sample(k: u64) -> StepSample<DOF> {
    let x = |o: f64| -> [f64; DOF] {
        std::array::from_fn(|j| ((k as f64 + 1.0) * 0.1 + o + j as f64).sin())
    };
    StepSample {
        t_ns: k * 1_000_000,
        q: x(0.0),
        qd: x(1.0),
        tau_measured: x(2.0),
        q_desired: x(3.0),
        qd_desired: x(4.0),
        qdd_desired: x(5.0),
        tau: x(6.0),
        tau_feedforward: x(7.0),
        tau_feedback: x(8.0),
        tau_switching: x(9.0),
        saturated: [false; DOF],
        rate_limited: [false; DOF],
        fault: None,
        step_duration_ns: Some(500),
        period_ns: Some(1_000_000),
    }
}

/// A valid record of `STEPS` steps, a chunk per 10 ms (10 steps), zstd on.
fn record_bytes(name: &str) -> Vec<u8> {
    let path = temp(name);
    let metadata = RunMetadata {
        start_time_ns: 1_000_000_000,
        ..RunMetadata::new("arm", vec!["a".into(), "b".into()])
    };
    let options = WriterOptions {
        flush_interval_ns: 10_000_000,
        ..WriterOptions::default()
    };
    let mut w = RecordWriter::create(&path, &metadata, &options).unwrap();
    for k in 0..STEPS {
        w.write_step(&sample(k)).unwrap();
    }
    w.finish().unwrap();
    std::fs::read(&path).unwrap()
}

/// Offsets of the top-level chunk records, in file order.
fn chunks(bytes: &[u8]) -> Vec<usize> {
    let mut out = Vec::new();
    let mut pos = mcap::MAGIC.len();
    while pos + 9 <= bytes.len() && bytes[pos] != op::DATA_END {
        if bytes[pos] == op::CHUNK {
            out.push(pos);
        }
        pos += 9 + u64::from_le_bytes(bytes[pos + 1..pos + 9].try_into().unwrap()) as usize;
    }
    out
}

/// Where a chunk's compressed bytes start and how many there are.
fn compressed_part(bytes: &[u8], chunk: usize) -> (usize, usize) {
    let header = chunk + 9;
    let name_len = u32::from_le_bytes(bytes[header + 28..header + 32].try_into().unwrap());
    let size_at = header + 32 + name_len as usize;
    let size = u64::from_le_bytes(bytes[size_at..size_at + 8].try_into().unwrap());
    (size_at + 8, size as usize)
}

/// Every sample the record holds is the one written at its time.
fn samples_are_exact(record: &Record) {
    let js = &record.joint_state;
    for (k, &t) in js.time_ns.iter().enumerate() {
        let s = sample(t / 1_000_000);
        assert_eq!(&js.q[k * DOF..(k + 1) * DOF], &s.q, "q at t = {t} ns");
        assert_eq!(&js.tau[k * DOF..(k + 1) * DOF], &s.tau_measured);
    }
}

#[test]
fn a_flipped_byte_inside_a_zstd_chunk_is_reported_with_the_time_span_lost() {
    let mut bytes = record_bytes("flip.mcap");
    let chunk = chunks(&bytes)[4];
    let (start, len) = compressed_part(&bytes, chunk);
    bytes[start + len / 2] ^= 0x10;
    match read_record_bytes(&bytes, "flip") {
        Err(RecordError::Corrupt { message, .. }) => {
            assert!(message.contains("damaged chunk"), "{message}")
        }
        other => panic!("expected Corrupt, got {other:?}"),
    }
    let record = read_record_bytes_with(&bytes, "flip", &LENIENT).unwrap();
    assert!(record.is_damaged() && record.data_lost() && !record.truncated);
    let times = &record.joint_state.time_ns;
    assert!(times.len() < STEPS as usize && times.len() >= STEPS as usize - 20);
    samples_are_exact(&record);
    // The span names the chunk's bytes and brackets the missing samples.
    let span = record
        .damage
        .iter()
        .find(|d| d.bytes.is_some_and(|(s, _)| s == chunk as u64))
        .expect("a span at the damaged chunk");
    let (from, to) = (span.start_ns.unwrap(), span.end_ns.unwrap());
    let missing: Vec<u64> = (0..STEPS)
        .map(|k| k * 1_000_000)
        .filter(|t| !times.contains(t))
        .collect();
    assert!(!missing.is_empty());
    assert!(
        missing.iter().all(|t| (from..=to).contains(t)),
        "{missing:?} in {from}..={to}"
    );
    // The summary's message counts say how much of the joint state is missing.
    assert!(
        record
            .damage
            .iter()
            .any(|d| d.reason.contains("/joint_state")
                && d.reason.contains(&format!("{} messages read", times.len()))),
        "{:?}",
        record.damage
    );
}

#[test]
fn a_flipped_chunk_opcode_is_not_a_silently_dropped_chunk() {
    let clean = record_bytes("opcode.mcap");
    for opcode in [op::MESSAGE_INDEX, 0x46, 0x86, op::ATTACHMENT] {
        let mut bytes = clean.clone();
        bytes[chunks(&clean)[3]] = opcode;
        assert!(
            matches!(
                read_record_bytes(&bytes, "op"),
                Err(RecordError::Corrupt { .. })
            ),
            "opcode {opcode:#x}"
        );
        let record = read_record_bytes_with(&bytes, "op", &LENIENT).unwrap();
        assert!(record.is_damaged(), "opcode {opcode:#x}");
        samples_are_exact(&record);
    }
}

#[test]
fn damaged_chunk_sizes_are_refused_before_anything_is_allocated() {
    let clean = record_bytes("sizes.mcap");
    let chunk = chunks(&clean)[2];
    // The size that aborted the process in the mcap crate's reader, then the largest.
    for size in [3_834_029_160_418_063_880u64, u64::MAX, 1 << 40] {
        let mut bytes = clean.clone();
        bytes[chunk + 9 + 16..chunk + 9 + 24].copy_from_slice(&size.to_le_bytes());
        let record = read_record_bytes_with(&bytes, "size", &LENIENT).unwrap();
        assert!(
            record.damage.iter().any(|d| d.reason.contains("states")),
            "{:?}",
            record.damage
        );
        // And the record length of the chunk itself.
        let mut bytes = clean.clone();
        bytes[chunk + 1..chunk + 9].copy_from_slice(&size.to_le_bytes());
        let record = read_record_bytes_with(&bytes, "length", &LENIENT).unwrap();
        assert!(record.is_damaged());
        samples_are_exact(&record);
    }
}

/// A file of one zstd chunk whose CRC is right but whose inner record states a length far
/// beyond the chunk: the case where a trusted length aborted the process.
#[test]
fn a_record_length_inside_a_chunk_is_checked_against_the_chunk() {
    let mut inner = vec![op::MESSAGE];
    inner.extend_from_slice(&3_834_029_160_418_063_880u64.to_le_bytes());
    inner.extend_from_slice(&[7; 40]);
    let compressed = zstd::bulk::compress(&inner, 3).unwrap();
    let mut body = Vec::new();
    body.extend_from_slice(&0u64.to_le_bytes());
    body.extend_from_slice(&0u64.to_le_bytes());
    body.extend_from_slice(&(inner.len() as u64).to_le_bytes());
    body.extend_from_slice(&crc32fast::hash(&inner).to_le_bytes());
    body.extend_from_slice(&4u32.to_le_bytes());
    body.extend_from_slice(b"zstd");
    body.extend_from_slice(&(compressed.len() as u64).to_le_bytes());
    body.extend_from_slice(&compressed);
    let record = |opcode: u8, body: &[u8]| {
        let mut r = vec![opcode];
        r.extend_from_slice(&(body.len() as u64).to_le_bytes());
        r.extend_from_slice(body);
        r
    };
    let mut file = mcap::MAGIC.to_vec();
    file.extend(record(op::HEADER, &[0; 8]));
    file.extend(record(op::CHUNK, &body));
    file.extend(record(op::DATA_END, &[0; 4]));
    file.extend(record(op::FOOTER, &[0; 20]));
    file.extend_from_slice(mcap::MAGIC);
    match read_record_bytes_with(&file, "crafted", &LENIENT) {
        Err(RecordError::Corrupt { message, .. }) => {
            assert!(message.contains("runs past"), "{message}")
        }
        other => panic!("expected Corrupt, got {other:?}"),
    }
}

/// A sweep over the file, a byte flipped at a time: every read is exact, reports damage or
/// truncation, or is a typed error; an unreported change never gives other values.
#[test]
fn a_flip_anywhere_is_exact_reported_or_a_typed_error() {
    let clean = record_bytes("sweep.mcap");
    let expected = format!("{:?}", read_record_bytes(&clean, "clean").unwrap());
    let (mut exact, mut reported, mut errors) = (0, 0, 0);
    for at in (0..clean.len()).step_by(53) {
        let mut bytes = clean.clone();
        bytes[at] ^= 0x21;
        match read_record_bytes_with(&bytes, "sweep", &LENIENT) {
            Ok(r) if r.data_lost() => {
                reported += 1;
                samples_are_exact(&r);
                assert!(read_record_bytes(&bytes, "strict").is_err() || !r.is_damaged());
            }
            Ok(r) => {
                exact += 1;
                assert_eq!(format!("{r:?}"), expected, "flip at byte {at}");
            }
            Err(_) => errors += 1,
        }
    }
    assert!(reported > 0 && errors > 0, "{exact} {reported} {errors}");
}

#[test]
fn a_damaged_chunk_in_a_file_cut_short_is_both_damage_and_truncation() {
    let mut bytes = record_bytes("cut_and_flip.mcap");
    let (start, len) = compressed_part(&bytes, chunks(&bytes)[2]);
    bytes[start + len / 3] ^= 0x01;
    bytes.truncate(bytes.len() * 8 / 10);
    let record = read_record_bytes_with(&bytes, "cut", &LENIENT).unwrap();
    assert!(record.truncated && record.is_damaged());
    samples_are_exact(&record);
}

#[test]
fn paths_that_are_not_regular_files_are_refused_for_what_they_are() {
    let dir = temp("a_folder.mcap");
    std::fs::create_dir_all(&dir).unwrap();
    let e = read_record(&dir).unwrap_err();
    assert!(
        matches!(
            e,
            RecordError::NotAFile {
                kind: "a directory",
                ..
            }
        ),
        "{e:?}"
    );
    assert!(e.to_string().contains("is a directory"), "{e}");
    #[cfg(unix)]
    {
        let e = read_record("/dev/zero").unwrap_err();
        assert!(e.to_string().contains("character device"), "{e}");
        let fifo = temp("fifo.mcap");
        let _ = std::fs::remove_file(&fifo);
        let made = std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap();
        assert!(made.success());
        let e = read_record(&fifo).unwrap_err();
        assert!(e.to_string().contains("FIFO"), "{e}");
        let metadata = RunMetadata::new("arm", vec!["a".into()]);
        let e = RecordWriter::create(&fifo, &metadata, &WriterOptions::default())
            .err()
            .unwrap();
        assert!(e.to_string().contains("FIFO"), "{e}");
    }
}

#[test]
fn errors_do_not_echo_the_file() {
    let mut bytes = mcap::MAGIC.to_vec();
    for _ in 0..50 {
        bytes.extend_from_slice(b"root:x:0:0:root:/root:/bin/bash\n");
    }
    let e = read_record_bytes_with(&bytes, "passwd", &LENIENT).unwrap_err();
    let text = e.to_string();
    assert!(
        !text.contains("/bin/bash") && !text.contains("root:x"),
        "{text}"
    );
}

#[test]
fn the_writer_refuses_chunks_the_reader_would_refuse() {
    let options = WriterOptions {
        chunk_size: zerog_record::MAX_CHUNK_BYTES,
        ..WriterOptions::default()
    };
    let metadata = RunMetadata::new("arm", vec!["a".into()]);
    let e = RecordWriter::create(temp("big.mcap"), &metadata, &options)
        .err()
        .unwrap();
    assert!(matches!(e, RecordError::InvalidArgument { .. }), "{e:?}");
}

/// Where the data end record starts.
fn data_end(bytes: &[u8]) -> usize {
    let mut pos = mcap::MAGIC.len();
    while bytes[pos] != op::DATA_END {
        pos += 9 + u64::from_le_bytes(bytes[pos + 1..pos + 9].try_into().unwrap()) as usize;
    }
    pos
}

#[test]
fn records_after_the_data_end_are_reported_not_dropped() {
    let clean = record_bytes("after-end.mcap");
    let first = chunks(&clean)[0];
    let second = chunks(&clean)[1];
    let end = data_end(&clean);
    let end_record = end + 9 + 4;
    // A chunk written after the data end record, and a footer that says there is no summary:
    // everything between the data end and the footer is outside the data section.
    let mut bytes = clean[..end_record].to_vec();
    bytes.extend_from_slice(&clean[first..second]);
    let after = bytes.len() - end_record;
    let footer = clean.len() - mcap::MAGIC.len() - 29;
    bytes.extend_from_slice(&clean[end_record..footer]);
    let summary_bytes = footer - end_record;
    bytes.push(op::FOOTER);
    bytes.extend_from_slice(&20u64.to_le_bytes());
    bytes.extend_from_slice(&[0; 20]);
    bytes.extend_from_slice(mcap::MAGIC);
    assert!(matches!(
        read_record_bytes(&bytes, "after-end"),
        Err(RecordError::Corrupt { .. })
    ));
    let record = read_record_bytes_with(&bytes, "after-end", &LENIENT).unwrap();
    let span = record
        .damage
        .iter()
        .find(|d| d.reason.contains("after the data end record"))
        .expect("the bytes after the data end are listed");
    assert!(
        span.reason
            .starts_with(&format!("{} bytes", after + summary_bytes)),
        "{}",
        span.reason
    );
    assert_eq!(
        span.bytes,
        Some((
            end_record as u64,
            (end_record + after + summary_bytes) as u64
        ))
    );
    assert_eq!(record.joint_state.time_ns.len(), STEPS as usize);
    samples_are_exact(&record);
}

#[test]
fn definitions_of_a_damaged_chunk_do_not_take_effect() {
    // The writer defines its channels in the chunks that first use them: with the first
    // chunk's data broken, the later chunks' messages name channels nothing defined, so they
    // are damage too, and without its metadata the file is no record even with gaps accepted.
    let mut bytes = record_bytes("defs.mcap");
    let first = chunks(&bytes)[0];
    let (at, _) = compressed_part(&bytes, first);
    bytes[at + 3] ^= 0x40;
    let text = read_record_bytes_with(&bytes, "defs", &LENIENT)
        .unwrap_err()
        .to_string();
    assert!(text.contains("no /metadata channel"), "{text}");
    assert!(
        text.contains("a message on channel 2 before its channel record"),
        "{text}"
    );
}
