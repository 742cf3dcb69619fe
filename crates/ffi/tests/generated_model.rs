//! The model build.rs generated equals the URDF loader's, in f64 and f32, bit for bit: the
//! firmware runs the same model the host identified and designed on.

use zerog_dynamics::{ChainSelection, Model, RobotDescription};
use zerog_ffi::{CHAIN, GENERATED_DOF, JOINT_NAMES, URDF_SOURCE, ZEROG_DOF, generated_model};

/// What the URDF loader makes of the build's URDF and chain.
fn loaded() -> RobotDescription {
    let selection = ChainSelection {
        base: Some(CHAIN.0),
        tip: Some(CHAIN.1),
    };
    if URDF_SOURCE == "embedded KR210" {
        RobotDescription::from_urdf_str(zerog_dynamics::DEFAULT_ROBOT_URDF, &selection).unwrap()
    } else {
        RobotDescription::from_urdf_file(URDF_SOURCE, &selection).unwrap()
    }
}

#[test]
fn generated_model_is_the_loaded_model_in_f64_and_f32() {
    let description = loaded();
    assert_eq!(GENERATED_DOF, ZEROG_DOF);
    assert_eq!(JOINT_NAMES.to_vec(), description.joint_names);
    let f64_model: Model<f64, ZEROG_DOF> = description.to_model().unwrap();
    let f32_model: Model<f32, ZEROG_DOF> = description.to_model().unwrap();
    assert_eq!(generated_model::<f64>().unwrap(), f64_model);
    assert_eq!(generated_model::<f32>().unwrap(), f32_model);
}

#[test]
fn the_check_sees_a_changed_constant() {
    // A positive control: one rounded mass differs, and the comparison says so.
    let mut model: Model<f32, ZEROG_DOF> = loaded().to_model().unwrap();
    let mut p = model.parameters();
    p.links[2][0] = f32::from_bits(p.links[2][0].to_bits() + 1);
    model.set_parameters(&p).unwrap();
    assert_ne!(generated_model::<f32>().unwrap(), model);
}
