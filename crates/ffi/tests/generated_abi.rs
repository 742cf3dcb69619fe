//! The committed `src/generated_abi.rs` is what the generator writes from the laws'
//! descriptions and the measured sizes of this build.

#[path = "../src/bin/generate/render.rs"]
mod render;

#[test]
fn committed_generated_abi_is_fresh() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/src/generated_abi.rs");
    let committed = std::fs::read_to_string(path).expect("src/generated_abi.rs is readable");
    assert!(
        committed == render::render(),
        "{path} is stale: run cargo run -p zerog-ffi --features measure --bin zerog-ffi-generate, then regenerate include/zerog.h"
    );
}

#[test]
fn every_law_has_its_six_functions_per_scalar() {
    let text = render::render();
    for law in zerog_ffi::LAWS {
        for scalar in ["f64", "f32"] {
            for call in [
                "init",
                "init_parameters",
                "step",
                "reset",
                "set_time",
                "set_desired",
            ] {
                let name = format!("fn zerog_{}_{scalar}_{call}(", law.description.name);
                assert_eq!(text.matches(&name).count(), 1, "{name}");
            }
        }
    }
}
