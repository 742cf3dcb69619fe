//! The URDF loader fuzzed with mutated real URDFs, as a command anyone can rerun:
//!
//! ```text
//! cargo run --release -p zerog-dynamics --example fuzz_urdf -- --cases 100000 [--seed 1]
//! ```
//!
//! Every URDF in `tests/fixtures/urdf` and `data/` is mutated (byte flips, deleted, duplicated
//! and truncated ranges, duplicated elements, deep nesting, long appended chains, huge, tiny,
//! negative, NaN and infinite numbers, junk attribute values, a trailing second root) by a
//! seeded generator, so a run is reproducible from its seed. Each case is loaded under
//! `catch_unwind` and, if it loads, evaluated with RNEA. A stack overflow cannot be caught (it
//! aborts the process, which then ends without its summary): the cases run on a thread with a
//! 2 MiB stack, what a Python thread may have, so reaching the summary shows that none
//! overflows there. It prints the cases tried, how many loaded, the typed errors by kind, the
//! panics and the non-finite results, and exits with status 1 if there was a panic or a
//! non-finite result (a failing case is written to `fuzz_urdf_failure_<case>.urdf`).
//! proptest's `tests/urdf_fuzz.rs` keeps a small case count in `cargo test`.

use std::collections::BTreeMap;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::{Duration, Instant};

use zerog_dynamics::nalgebra::SVector;
use zerog_dynamics::{ChainSelection, LoadError, RobotDescription, Workspace, rnea};

const STACK: usize = 2 << 20;

/// SplitMix64: deterministic and dependency-free; a case is reproducible from the seed.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `0..n` (`n > 0`).
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }

    /// Roughly log-uniform in `1..=max`: small sizes often, large ones sometimes.
    fn size(&mut self, max: usize) -> usize {
        let bits = usize::BITS - max.leading_zeros();
        let top = 1usize << self.below(bits as usize + 1);
        1 + self.below(top.min(max))
    }

    fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
}

const NUMBERS: &[&str] = &[
    "nan",
    "NaN",
    "-nan",
    "inf",
    "-inf",
    "infinity",
    "1e300",
    "-1e300",
    "1e308",
    "-1.7976931348623157e308",
    "1e309",
    "1e-320",
    "-0",
    "0",
    "-1",
    "-1e6",
    "1e6",
    "1000.0001",
    "1e3",
    "4.9e-324",
    "0x10",
    "1_000",
    "",
    " ",
    "1 2",
    "1 2 3 4",
    "nan nan nan",
    "1e300 1e300 1e300",
    "0 0 0",
    "abc",
];

const JUNK: &[&str] = &[
    "floating",
    "planar",
    "spherical",
    "fixed",
    "continuous",
    "prismatic",
    "revolute",
    "base_link",
    "tool0",
    "world",
    "<",
    ">",
    "\"",
    "&amp;",
    "&#0;",
    "&xxe;",
    "]]>",
    "\u{0}",
    "\u{feff}",
    "<link name=\"x\"/>",
];

const TRAILERS: &[&str] = &[
    "<robot name=\"second\"><link name=\"a\"/></robot>",
    "trailing text",
    "<!-- a comment -->",
    "<?pi data?>",
    "<![CDATA[x]]>",
    "</robot>",
    "<robot>",
    "&amp;",
];

/// The byte offsets just after each `="` (where attribute values start).
fn attribute_starts(text: &[u8]) -> Vec<usize> {
    text.windows(2)
        .enumerate()
        .filter(|(_, w)| w == b"=\"")
        .map(|(i, _)| i + 2)
        .collect()
}

/// The byte offsets of each `<` followed by a letter (element starts).
fn element_starts(text: &[u8]) -> Vec<usize> {
    text.windows(2)
        .enumerate()
        .filter(|(_, w)| w[0] == b'<' && w[1].is_ascii_alphabetic())
        .map(|(i, _)| i)
        .collect()
}

/// The end of the element starting at `start`: after its `/>` or its matching close tag by
/// name (approximate, as a fuzzer may be), else after its start tag.
fn element_end(text: &[u8], start: usize) -> usize {
    let name_end = text[start + 1..]
        .iter()
        .position(|c| !(c.is_ascii_alphanumeric() || *c == b'_' || *c == b':'))
        .map_or(text.len(), |p| start + 1 + p);
    let name = &text[start + 1..name_end];
    let tag_end = text[start..]
        .iter()
        .position(|&c| c == b'>')
        .map_or(text.len(), |p| start + p + 1);
    if tag_end >= 2 && text[tag_end - 2] == b'/' {
        return tag_end;
    }
    let close = [b"</".as_slice(), name, b">"].concat();
    text[tag_end..]
        .windows(close.len())
        .position(|w| w == close.as_slice())
        .map_or(tag_end, |p| tag_end + p + close.len())
}

/// The value of the first `<link name="...">`.
fn first_link(text: &[u8]) -> Option<String> {
    let key = b"<link name=\"";
    let at = text.windows(key.len()).position(|w| w == key)? + key.len();
    let len = text[at..].iter().position(|&c| c == b'"')?;
    Some(String::from_utf8_lossy(&text[at..at + len]).into_owned())
}

fn mutate(rng: &mut Rng, text: &mut Vec<u8>) -> &'static str {
    let n = text.len().max(1);
    match rng.below(15) {
        0 => {
            // Byte flips.
            for _ in 0..rng.size(8) {
                let i = rng.below(n).min(text.len().saturating_sub(1));
                if let Some(b) = text.get_mut(i) {
                    *b ^= 1 << rng.below(8);
                }
            }
            "byte flip"
        }
        1..=4 => {
            let starts = attribute_starts(text);
            if starts.is_empty() {
                return "none";
            }
            let start = *rng.pick(&starts);
            let end = text[start..]
                .iter()
                .position(|&c| c == b'"')
                .map_or(text.len(), |p| start + p);
            let value = if rng.below(4) == 0 {
                rng.pick(JUNK).to_string()
            } else if rng.below(8) == 0 {
                // A number with hundreds of digits.
                format!("1{}", "9".repeat(rng.size(2000)))
            } else {
                rng.pick(NUMBERS).to_string()
            };
            text.splice(start..end, value.into_bytes());
            "attribute value"
        }
        5 => {
            let starts = element_starts(text);
            if starts.is_empty() {
                return "none";
            }
            let start = *rng.pick(&starts);
            let end = element_end(text, start);
            let copy = text[start..end].to_vec();
            for _ in 0..rng.size(64) {
                text.splice(end..end, copy.iter().copied());
            }
            "element duplication"
        }
        6 => {
            // Deep nesting, balanced or not, up to 200 000 levels.
            let starts = element_starts(text);
            let at = if starts.is_empty() {
                0
            } else {
                *rng.pick(&starts)
            };
            let depth = rng.size(200_000);
            let name = *rng.pick(&["gazebo", "link", "a", "visual", "robot"]);
            let mut nest = format!("<{name}>").repeat(depth);
            if rng.below(2) == 0 {
                nest += &format!("</{name}>").repeat(depth);
            }
            text.splice(at..at, nest.into_bytes());
            "deep nesting"
        }
        7 => {
            // A long chain appended below the first link.
            let Some(parent) = first_link(text) else {
                return "none";
            };
            let links = rng.size(6000);
            let kind = *rng.pick(&["revolute", "fixed", "continuous", "prismatic"]);
            let mut chain = String::new();
            for i in 0..links {
                let p = if i == 0 {
                    parent.clone()
                } else {
                    format!("fz{}", i - 1)
                };
                chain += &format!(
                    r#"<link name="fz{i}"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link><joint name="fzj{i}" type="{kind}"><parent link="{p}"/><child link="fz{i}"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#
                );
            }
            let close = text
                .windows(8)
                .rposition(|w| w == b"</robot>")
                .unwrap_or(text.len());
            text.splice(close..close, chain.into_bytes());
            "long chain"
        }
        8 => {
            let s = rng.below(n).min(text.len());
            let e = (s + rng.size(400)).min(text.len());
            text.drain(s..e);
            "delete range"
        }
        9 => {
            let s = rng.below(n).min(text.len());
            let e = (s + rng.size(400)).min(text.len());
            let copy = text[s..e].to_vec();
            text.splice(e..e, copy);
            "duplicate range"
        }
        10 => {
            text.truncate(rng.below(n));
            "truncate"
        }
        11 => {
            text.extend_from_slice(rng.pick(TRAILERS).as_bytes());
            "trailer"
        }
        12 | 13 => {
            // A numeric attribute inside a value list scaled to the extremes.
            let starts = attribute_starts(text);
            if starts.is_empty() {
                return "none";
            }
            let start = *rng.pick(&starts);
            let exponent = *rng.pick(&["e300", "e-300", "e7", "e4", "e308", "e-320"]);
            let sign = if rng.below(2) == 0 { "" } else { "-" };
            text.splice(start..start, format!("{sign}1{exponent} ").into_bytes());
            "huge number"
        }
        _ => {
            // A random byte inserted (often `<`, `>`, `&` or a quote).
            let i = rng.below(n).min(text.len());
            let byte = *rng.pick(&[b'<', b'>', b'&', b'"', b'\'', b'/', 0, 0xff, b'=']);
            text.insert(i, byte);
            "byte insert"
        }
    }
}

/// Whatever loads must evaluate to finite torques at a moderate state.
fn evaluate(d: &RobotDescription) -> bool {
    fn run<const N: usize>(d: &RobotDescription) -> bool {
        match d.to_model::<f64, N>() {
            Ok(model) => {
                let mut ws = Workspace::new();
                let q = SVector::<f64, N>::from_element(0.3);
                rnea(&model, &mut ws, &q, &q, &q)
                    .iter()
                    .all(|t| t.is_finite())
            }
            Err(_) => true,
        }
    }
    match d.dof() {
        1 => run::<1>(d),
        2 => run::<2>(d),
        3 => run::<3>(d),
        4 => run::<4>(d),
        5 => run::<5>(d),
        6 => run::<6>(d),
        7 => run::<7>(d),
        8 => run::<8>(d),
        _ => true,
    }
}

fn kind(e: &LoadError) -> String {
    let debug = format!("{e:?}");
    let end = debug.find([' ', '{', '(']).unwrap_or(debug.len());
    let mut name = debug[..end].to_string();
    if let LoadError::LimitExceeded { limit, .. } = e {
        name += &format!("({limit:?})");
    }
    name
}

#[derive(Default)]
struct Tally {
    cases: u64,
    loaded: u64,
    errors: BTreeMap<String, u64>,
    mutations: BTreeMap<&'static str, u64>,
    panics: u64,
    non_finite: u64,
    slowest: Duration,
}

fn seeds() -> Vec<(String, Vec<u8>)> {
    let root = env!("CARGO_MANIFEST_DIR");
    let mut out = Vec::new();
    for dir in ["tests/fixtures/urdf", "data"] {
        let mut paths: Vec<_> = std::fs::read_dir(format!("{root}/{dir}"))
            .unwrap_or_else(|e| panic!("{root}/{dir}: {e}"))
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "urdf"))
            .collect();
        paths.sort();
        for p in paths {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            out.push((name, std::fs::read(&p).unwrap()));
        }
    }
    out
}

fn run(cases: u64, seed: u64) -> Tally {
    let seeds = seeds();
    let mut tally = Tally::default();
    let selections = [
        ChainSelection::default(),
        ChainSelection {
            base: None,
            tip: Some("tool0"),
        },
    ];
    for case in 0..cases {
        let mut rng = Rng(seed ^ case.wrapping_mul(0xD1B5_4A32_D192_ED03));
        let (_, original) = rng.pick(&seeds);
        let mut bytes = original.clone();
        for _ in 0..1 + rng.below(3) {
            *tally
                .mutations
                .entry(mutate(&mut rng, &mut bytes))
                .or_default() += 1;
        }
        // The loader takes text, as Python's `from_urdf_string` gives it; invalid UTF-8 is
        // the file reader's concern (tested in urdf_hostile.rs).
        let text = String::from_utf8_lossy(&bytes);
        let started = Instant::now();
        let outcome = catch_unwind(AssertUnwindSafe(|| {
            selections
                .iter()
                .map(|s| {
                    RobotDescription::from_urdf_str(&text, s).map(|d| {
                        let finite = evaluate(&d);
                        (d.dof(), finite)
                    })
                })
                .collect::<Vec<_>>()
        }));
        tally.slowest = tally.slowest.max(started.elapsed());
        tally.cases += 1;
        match outcome {
            Ok(results) => {
                for r in results {
                    match r {
                        Ok((_, finite)) => {
                            tally.loaded += 1;
                            if !finite {
                                tally.non_finite += 1;
                                keep(case, &text, "non-finite torque");
                            }
                        }
                        Err(e) => *tally.errors.entry(kind(&e)).or_default() += 1,
                    }
                }
            }
            Err(_) => {
                tally.panics += 1;
                keep(case, &text, "panic");
            }
        }
    }
    tally
}

fn keep(case: u64, text: &str, what: &str) {
    let path = format!("fuzz_urdf_failure_{case}.urdf");
    eprintln!("case {case}: {what}, written to {path}");
    let _ = std::fs::write(path, text);
}

fn arg(args: &[String], name: &str, default: u64) -> u64 {
    match args.iter().position(|a| a == name) {
        None => default,
        Some(i) => match args.get(i + 1).and_then(|v| v.parse().ok()) {
            Some(v) => v,
            None => {
                eprintln!("{name} needs a non-negative integer");
                std::process::exit(2);
            }
        },
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if let Some(a) = args
        .iter()
        .find(|a| a.starts_with("--") && !["--cases", "--seed"].contains(&a.as_str()))
    {
        eprintln!("unknown option {a}; usage: fuzz_urdf [--cases N] [--seed S]");
        std::process::exit(2);
    }
    let cases = arg(&args, "--cases", 100_000);
    let seed = arg(&args, "--seed", 1);
    // Panics are counted, not printed one by one.
    std::panic::set_hook(Box::new(|_| {}));
    let started = Instant::now();
    let tally = std::thread::Builder::new()
        .stack_size(STACK)
        .spawn(move || run(cases, seed))
        .expect("a fuzzing thread")
        .join()
        .expect("the fuzzing loop itself does not panic");
    let _ = std::panic::take_hook();
    let loads = tally.cases * 2;
    let errors: u64 = tally.errors.values().sum();
    println!(
        "fuzz_urdf: {} cases (seed {seed}), each loaded with 2 chain selections on a {} MiB stack, in {:.1} s (slowest case {:.3} s)",
        tally.cases,
        STACK >> 20,
        started.elapsed().as_secs_f64(),
        tally.slowest.as_secs_f64()
    );
    println!(
        "  loads: {loads}; loaded {}, typed errors {errors}, panics {}, non-finite results {}",
        tally.loaded, tally.panics, tally.non_finite
    );
    println!("  typed errors by kind:");
    for (k, v) in &tally.errors {
        println!("    {k:<28} {v}");
    }
    println!("  mutations applied:");
    for (k, v) in &tally.mutations {
        println!("    {k:<28} {v}");
    }
    if tally.panics > 0 || tally.non_finite > 0 {
        std::process::exit(1);
    }
}
