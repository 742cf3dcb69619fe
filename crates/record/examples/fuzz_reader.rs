//! Fuzzes the MCAP record reader with seeded mutations of valid records written by this crate's
//! own writer (several chunks, zstd on, and one uncompressed): bit flips, byte sets, cuts,
//! insertions, deletions and edits of record and chunk length fields. Every read must return
//! `Ok` or a typed `Err`, never panic, never allocate more than a per-read cap, and a read that
//! reports neither damage nor truncation must give exactly what was written (a truncated one
//! without damage an exact prefix of it).
//!
//! ```text
//! cargo run --release -p zerog-record --example fuzz_reader -- --cases 1000000 --seed 1
//! ```
//!
//! Prints the cases tried, how they ended (exact, damage or truncation reported, typed errors
//! by kind), panics, silent wrong results and the largest allocation of one read; exits 1 if a
//! case failed. cargo-fuzz needs a nightly toolchain, so this is a plain seeded loop anyone can
//! rerun: the same seed gives the same cases.

use std::alloc::{GlobalAlloc, Layout, System};
use std::collections::BTreeMap;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicUsize, Ordering};

use zerog_record::{
    ReadOptions, Record, RecordError, RecordWriter, RunMetadata, SampleFault, StepSample,
    WriterOptions, read_record_bytes, read_record_bytes_with,
};

/// Counts the bytes live and the peak since the last reset: the per-read allocation cap is
/// checked on it (zstd's own window comes from C's allocator and is bounded by its window
/// limit instead).
struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let live = LIVE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
        PEAK.fetch_max(live, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if new_size > layout.size() {
            let live = LIVE.fetch_add(new_size - layout.size(), Ordering::Relaxed) + new_size
                - layout.size();
            PEAK.fetch_max(live, Ordering::Relaxed);
        } else {
            LIVE.fetch_sub(layout.size() - new_size, Ordering::Relaxed);
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// What one read may allocate at most: far above what a few-kB record decodes to, far below
/// what a trusted damaged length asks for.
const ALLOCATION_CAP: usize = 64 << 20;

/// SplitMix64: a few lines of well-known seeded generator, so the cases depend on no crate's
/// version.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

fn sample<const N: usize>(k: u64) -> StepSample<N> {
    let x = |o: f64| -> [f64; N] {
        std::array::from_fn(|j| ((k as f64 + 1.0) * 0.1 + o + j as f64 / 3.0).sin() / 7.0)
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
        tau_switching: [f64::NAN; N],
        saturated: std::array::from_fn(|j| (k + j as u64).is_multiple_of(3)),
        rate_limited: [false; N],
        fault: (k % 17 == 16).then_some(SampleFault {
            kind: "NonFinitePosition",
            joint: Some(0),
            message: "measured position is not finite",
        }),
        step_duration_ns: Some(700 + k),
        period_ns: Some(1_000_000),
    }
}

/// A valid record file: `steps` steps of an `N`-joint arm, a chunk per `flush_ms` of record time.
fn source<const N: usize>(steps: u64, flush_ms: u64, compress: bool) -> Vec<u8> {
    let dir = std::env::temp_dir().join(format!("zerog-fuzz-reader-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temporary folder");
    let path = dir.join(format!("source-{N}-{steps}-{flush_ms}-{compress}.mcap"));
    let names = (0..N).map(|j| format!("joint_{j}")).collect();
    let metadata = RunMetadata {
        start_time_ns: 1_700_000_000_000_000_000,
        ..RunMetadata::new("fuzz arm", names)
    };
    let options = WriterOptions {
        flush_interval_ns: flush_ms * 1_000_000,
        compress,
        ..WriterOptions::default()
    };
    let mut w = RecordWriter::create(&path, &metadata, &options).expect("writer");
    for k in 0..steps {
        w.write_step(&sample::<N>(k)).expect("a step");
    }
    w.finish().expect("finish");
    let bytes = std::fs::read(&path).expect("the written file");
    let _ = std::fs::remove_dir_all(&dir);
    bytes
}

/// Offsets of the top-level records' length fields and of each chunk's size fields: where a
/// length edit does the most harm.
fn length_fields(bytes: &[u8]) -> Vec<usize> {
    let mut out = Vec::new();
    let mut pos = mcap::MAGIC.len();
    while pos + 9 <= bytes.len() {
        let len = u64::from_le_bytes(bytes[pos + 1..pos + 9].try_into().unwrap()) as usize;
        out.push(pos + 1);
        if bytes[pos] == mcap::records::op::CHUNK {
            // uncompressed size, then (after the CRC and compression string) compressed size.
            out.push(pos + 9 + 16);
            let name_len =
                u32::from_le_bytes(bytes[pos + 9 + 28..pos + 9 + 32].try_into().unwrap()) as usize;
            out.push(pos + 9 + 32 + name_len);
        }
        if bytes[pos] == mcap::records::op::FOOTER {
            break;
        }
        pos += 9 + len;
    }
    out
}

fn mutate(rng: &mut Rng, bytes: &mut Vec<u8>, lengths: &[usize]) {
    let n = 1 + rng.below(3);
    for _ in 0..n {
        if bytes.is_empty() {
            return;
        }
        let at = rng.below(bytes.len());
        match rng.below(8) {
            0 | 1 => bytes[at] ^= 1 << rng.below(8),
            2 => bytes[at] = rng.next() as u8,
            3 => bytes[at] = [0x00, 0xff, 0x06, 0x05, 0x0f][rng.below(5)],
            4 => bytes.truncate(at),
            5 => {
                let extra: Vec<u8> = (0..1 + rng.below(16)).map(|_| rng.next() as u8).collect();
                bytes.splice(at..at, extra);
            }
            6 => {
                let end = (at + 1 + rng.below(64)).min(bytes.len());
                bytes.drain(at..end);
            }
            _ => {
                let field = lengths[rng.below(lengths.len())];
                if field + 8 <= bytes.len() {
                    let old = u64::from_le_bytes(bytes[field..field + 8].try_into().unwrap());
                    let new = match rng.below(4) {
                        0 => rng.next(),
                        1 => u64::MAX - rng.below(16) as u64,
                        2 => old.wrapping_add(rng.below(64) as u64).wrapping_sub(32),
                        _ => rng.next() >> (8 + rng.below(48)),
                    };
                    bytes[field..field + 8].copy_from_slice(&new.to_le_bytes());
                }
            }
        }
    }
}

fn error_kind(e: &RecordError) -> &'static str {
    match e {
        RecordError::FileNotFound { .. } => "FileNotFound",
        RecordError::Io { .. } => "Io",
        RecordError::NotAFile { .. } => "NotAFile",
        RecordError::NotMcap { .. } => "NotMcap",
        RecordError::Corrupt { .. } => "Corrupt",
        RecordError::MissingChannel { .. } => "MissingChannel",
        RecordError::UnknownSchema { .. } => "UnknownSchema",
        RecordError::UnsupportedFormat { .. } => "UnsupportedFormat",
        RecordError::BadMessage { .. } => "BadMessage",
        RecordError::WrongLength { .. } => "WrongLength",
        RecordError::InvalidArgument { .. } => "InvalidArgument",
        RecordError::Csv { .. } => "Csv",
    }
}

/// `part`'s joint state is an exact prefix of `whole`'s (NaN equal to NaN).
fn is_prefix(part: &Record, whole: &Record) -> bool {
    let (p, w) = (&part.joint_state, &whole.joint_state);
    let same = |a: &[f64], b: &[f64]| {
        a.len() <= b.len()
            && a.iter()
                .zip(b)
                .all(|(x, y)| x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()))
    };
    part.metadata == whole.metadata
        && w.time_ns.starts_with(&p.time_ns)
        && same(&p.q, &w.q)
        && same(&p.qd, &w.qd)
        && same(&p.tau, &w.tau)
}

fn arg(args: &[String], name: &str, default: u64) -> u64 {
    match args.iter().position(|a| a == name) {
        Some(i) => args
            .get(i + 1)
            .and_then(|v| v.parse().ok())
            .unwrap_or_else(|| panic!("{name} takes a whole number")),
        None => default,
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let cases = arg(&args, "--cases", 100_000);
    let seed = arg(&args, "--seed", 1);
    // `--case K --dump FILE`: writes case K's mutated file, to look at one failure.
    let only = args
        .iter()
        .position(|a| a == "--case")
        .map(|_| arg(&args, "--case", 0));
    let dump = args
        .iter()
        .position(|a| a == "--dump")
        .and_then(|i| args.get(i + 1).cloned());
    let sources: Vec<(Vec<u8>, Record)> = [
        source::<2>(40, 10, true),
        source::<3>(25, 5, true),
        source::<2>(60, 20, true),
        source::<2>(20, 5, false),
    ]
    .into_iter()
    .map(|bytes| {
        let record = read_record_bytes(&bytes, "source").expect("a valid source reads");
        assert!(!record.truncated && record.damage.is_empty());
        (bytes, record)
    })
    .collect();
    let lengths: Vec<Vec<usize>> = sources.iter().map(|(b, _)| length_fields(b)).collect();
    let sizes: Vec<usize> = sources.iter().map(|(b, _)| b.len()).collect();
    println!(
        "sources: {} records of {sizes:?} bytes; seed {seed}",
        sources.len()
    );

    std::panic::set_hook(Box::new(|_| {}));
    let mut rng = Rng(seed);
    let mut exact = 0u64;
    let mut unchanged = 0u64;
    let mut damaged = 0u64;
    let mut truncated_only = 0u64;
    let mut errors: BTreeMap<&str, u64> = BTreeMap::new();
    let mut panics = Vec::new();
    let mut wrong = Vec::new();
    let mut over_cap = Vec::new();
    let mut max_alloc = 0usize;
    let options = ReadOptions { accept_gaps: true };
    let started = std::time::Instant::now();
    for case in 0..cases {
        let which = rng.below(sources.len());
        let (original, expected) = &sources[which];
        let mut bytes = original.clone();
        mutate(&mut rng, &mut bytes, &lengths[which]);
        let is_unchanged = bytes == *original;
        if only.is_some_and(|k| k != case) {
            continue;
        }
        if let Some(file) = &dump {
            std::fs::write(file, &bytes).expect("the dump file");
            std::fs::write(format!("{file}.orig"), original).expect("the dump file");
            println!("case {case}: source {which}, written to {file}");
        }
        let base = LIVE.load(Ordering::Relaxed);
        PEAK.store(base, Ordering::Relaxed);
        let result = catch_unwind(AssertUnwindSafe(|| {
            read_record_bytes_with(&bytes, "fuzz", &options)
        }));
        let used = PEAK.load(Ordering::Relaxed) - base;
        max_alloc = max_alloc.max(used);
        if used > ALLOCATION_CAP {
            over_cap.push(case);
        }
        match result {
            Err(_) => panics.push(case),
            Ok(Err(e)) => *errors.entry(error_kind(&e)).or_default() += 1,
            Ok(Ok(r)) if r.is_damaged() => damaged += 1,
            Ok(Ok(r)) if r.truncated => {
                truncated_only += 1;
                if !is_prefix(&r, expected) {
                    wrong.push(case);
                }
            }
            Ok(Ok(r)) => {
                if format!("{r:?}") == format!("{expected:?}") {
                    exact += 1;
                    unchanged += u64::from(is_unchanged);
                } else {
                    wrong.push(case);
                }
            }
        }
    }
    let seconds = started.elapsed().as_secs_f64();
    let typed: u64 = errors.values().sum();
    println!("cases: {cases} in {seconds:.1} s");
    println!(
        "Ok, exact (no damage, not truncated): {exact} (of them {unchanged} left unchanged by their mutations)"
    );
    println!("Ok, damage reported: {damaged}");
    println!("Ok, truncated (exact prefix checked): {truncated_only}");
    println!("typed errors: {typed} {errors:?}");
    println!(
        "panics: {} {:?}",
        panics.len(),
        &panics[..panics.len().min(10)]
    );
    println!(
        "silent wrong results: {} {:?}",
        wrong.len(),
        &wrong[..wrong.len().min(10)]
    );
    println!(
        "largest allocation of one read: {max_alloc} bytes (cap {ALLOCATION_CAP}); over the cap: {} {:?}",
        over_cap.len(),
        &over_cap[..over_cap.len().min(10)]
    );
    if !panics.is_empty() || !wrong.is_empty() || !over_cap.is_empty() {
        println!("FAILED (rerun with the same --seed; the case numbers above say which)");
        std::process::exit(1);
    }
    println!("passed");
}
