//! Writes `crates/ffi/src/generated_abi.rs` (see `render.rs`); with `--check`, only says
//! whether the committed file is fresh. Built with the `measure` feature, under which the
//! library compiles even while the committed storage sizes are stale (too small), so the
//! generator can always measure the real ones.

mod render;

use std::path::Path;
use std::process::ExitCode;

fn main() -> ExitCode {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/generated_abi.rs");
    let text = render::render();
    let check = std::env::args().skip(1).any(|a| a == "--check");
    let current = std::fs::read_to_string(&path).unwrap_or_default();
    if check {
        if current == text {
            println!("{}: up to date", path.display());
            return ExitCode::SUCCESS;
        }
        eprintln!(
            "{} is stale: run cargo run -p zerog-ffi --features measure --bin zerog-ffi-generate",
            path.display()
        );
        return ExitCode::FAILURE;
    }
    if current == text {
        println!("{}: up to date", path.display());
        return ExitCode::SUCCESS;
    }
    match std::fs::write(&path, text) {
        Ok(()) => {
            println!(
                "wrote {}; regenerate include/zerog.h (see cbindgen.toml)",
                path.display()
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("{}: {e}", path.display());
            ExitCode::FAILURE
        }
    }
}
