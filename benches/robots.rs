//! The robots the dynamics benchmarks and the instruction probe run on: the embedded KR210 and
//! the 6-joint arms of the Pinocchio fixtures (by file name), shared by `#[path]`.

use zerog::dynamics::{ChainSelection, Model, RobotDescription};

/// `kr210`, or a 6-joint fixture URDF such as `ur5`, `ur10`.
pub fn robot(name: &str) -> Model<f64, 6> {
    match name {
        "kr210" => Model::default_robot(),
        _ => RobotDescription::from_urdf_file(
            format!(
                "{}/crates/dynamics/tests/fixtures/urdf/{name}.urdf",
                env!("CARGO_MANIFEST_DIR")
            ),
            &ChainSelection::default(),
        )
        .unwrap_or_else(|e| panic!("{name}: {e}"))
        .to_model()
        .unwrap_or_else(|e| panic!("{name}: {e}")),
    }
}
