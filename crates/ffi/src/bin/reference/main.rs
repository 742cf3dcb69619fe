//! The host side of zerog's firmware checks (scripts/firmware-check.sh):
//!
//! - `zerog-ffi-reference sequence`: writes the stored input sequence (`firmware/sequence.h`)
//!   to stdout; run once, the result is committed as data.
//! - `zerog-ffi-reference expected SEQUENCE_H`: the Rust reference torques of every run of the
//!   host C test, in its output format, bit patterns in hex.
//! - `zerog-ffi-reference compare SEQUENCE_H FIRMWARE_OUTPUT`: checks the firmware's VS
//!   torques against the host's f32 run (see `compare.rs` for the tolerance).

mod compare;
mod generate;
mod runs;
mod sequence;

use std::process::ExitCode;

use sequence::Sequence;

fn read(path: &str) -> Result<String, String> {
    std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let result = match args.as_slice() {
        ["sequence"] => generate::generate().map(|s| {
            print!("{}", s.to_c_header("KR210, VS closed loop on a perturbed plant"));
        }),
        ["expected", path] => read(path)
            .and_then(|t| Sequence::parse_c_header(&t))
            .and_then(|s| runs::expected(&s))
            .map(|out| print!("{out}")),
        ["compare", path, firmware] => read(path)
            .and_then(|t| Sequence::parse_c_header(&t))
            .and_then(|s| compare::compare(&s, &read(firmware)?))
            .map(|summary| println!("{summary}")),
        _ => Err("usage: zerog-ffi-reference sequence | expected SEQUENCE_H | compare SEQUENCE_H FIRMWARE_OUTPUT".into()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("zerog-ffi-reference: {message}");
            ExitCode::FAILURE
        }
    }
}
