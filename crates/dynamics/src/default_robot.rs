//! The embedded default robot: the KUKA KR 210 L150 (see `data/KR210_README.md` for its origin,
//! MIT licence and attribution), so the examples and the bench run without a path.

use crate::Real;
use crate::load_error::LoadError;
use crate::model::Model;
use crate::urdf::{ChainSelection, RobotDescription};

/// The KR 210 L150 URDF text, as vendored.
pub const DEFAULT_ROBOT_URDF: &str = include_str!("../data/kr210l150.urdf");

/// The name of the embedded robot.
pub const DEFAULT_ROBOT_NAME: &str = "KUKA KR 210 L150";

/// The embedded robot's description (names, limits, load warnings).
pub fn default_robot_description() -> RobotDescription {
    RobotDescription::from_urdf_str(DEFAULT_ROBOT_URDF, &ChainSelection::default())
        .expect("the embedded KR210 URDF is checked by the test suite")
}

impl<T: Real> Model<T, 6> {
    /// The embedded KUKA KR 210 L150, base `base_link` to tip `tool0` (merged into `link_6`),
    /// gravity −9.81 m/s² along the base z axis, no friction or armature (unknown until
    /// identified).
    pub fn default_robot() -> Self {
        Self::try_default_robot().expect("the embedded KR210 URDF is checked by the test suite")
    }

    /// As [`Model::default_robot`], reporting a load failure instead of panicking.
    pub fn try_default_robot() -> Result<Self, LoadError> {
        RobotDescription::from_urdf_str(DEFAULT_ROBOT_URDF, &ChainSelection::default())?.to_model()
    }
}
