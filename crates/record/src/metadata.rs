//! What a run was: the robot, the URDF it came from (by hash), the controller, its gains and
//! mode, the zerog version and the wall-clock time of `t = 0`. Written once, first, so a file
//! cut short by a crash still says what it is.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::channels::FORMAT;

/// The metadata of one run (the `/metadata` channel).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunMetadata {
    /// The record layout version, [`FORMAT`].
    pub format: String,
    /// The robot's name.
    pub robot: String,
    /// The number of joints of every signal.
    pub dof: usize,
    /// The joints, base to tip (`dof` names).
    pub joint_names: Vec<String>,
    /// SHA-256 of the URDF text (lowercase hex), if the model came from one.
    pub urdf_sha256: Option<String>,
    /// The controller's name (e.g. `pd_plus`), empty if none ran.
    pub controller: String,
    /// The controller's gains by name, one value per joint (or one value for a scalar).
    pub gains: BTreeMap<String, Vec<f64>>,
    /// `ground` or `space`, empty if no controller ran.
    pub mode: String,
    /// The zerog version that wrote the record.
    pub zerog_version: String,
    /// Log time of `t = 0` [ns since the Unix epoch]; every message's log time is this plus
    /// its `t`.
    pub start_time_ns: u64,
    /// Anything else worth keeping, as text.
    #[serde(default)]
    pub notes: BTreeMap<String, String>,
    /// The drives between the logged joint state and the joints, when the log holds motor
    /// angles or motor currents: said once here, applied when the record is identified.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drives: Option<Drives>,
}

/// A run's drives, as the record carries them (the identification's `Transmission`): motor
/// angles `q_m = R q`, joint torques `τ = Rᵀ τ_m`, motor torques `τ_m = k_t i` from currents.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Drives {
    /// `R` by rows: turns of motor `m` per turn of joint `j` (gear ratios on the diagonal, a
    /// coupled wrist off it).
    pub matrix: Vec<Vec<f64>>,
    /// N·m per A of each motor, when the logged torques are motor currents.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_constants: Option<Vec<f64>>,
    /// `motor` (the logged positions are motor angles) or `joint` (joint encoders).
    pub positions: String,
}

impl RunMetadata {
    /// Metadata for a run of `robot` with these joints, started now, no controller yet.
    pub fn new(robot: impl Into<String>, joint_names: Vec<String>) -> Self {
        let start_time_ns = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_nanos() as u64)
            .unwrap_or(0);
        Self {
            format: FORMAT.to_string(),
            robot: robot.into(),
            dof: joint_names.len(),
            joint_names,
            urdf_sha256: None,
            controller: String::new(),
            gains: BTreeMap::new(),
            mode: String::new(),
            zerog_version: env!("CARGO_PKG_VERSION").to_string(),
            start_time_ns,
            notes: BTreeMap::new(),
            drives: None,
        }
    }

    /// The same, with the hash of the URDF text the model was loaded from.
    pub fn with_urdf(mut self, urdf_text: &str) -> Self {
        self.urdf_sha256 = Some(urdf_sha256(urdf_text));
        self
    }

    /// The same, for a run of `controller` in `mode` with `gains`.
    pub fn with_controller(
        mut self,
        controller: impl Into<String>,
        mode: impl Into<String>,
        gains: BTreeMap<String, Vec<f64>>,
    ) -> Self {
        self.controller = controller.into();
        self.mode = mode.into();
        self.gains = gains;
        self
    }

    /// The metadata as the string map of an MCAP metadata record (for tools that show those,
    /// such as `mcap info` and Foxglove's metadata panel); the channel message is the one
    /// zerog reads.
    pub(crate) fn as_string_map(&self) -> BTreeMap<String, String> {
        let mut map = BTreeMap::new();
        map.insert("format".into(), self.format.clone());
        map.insert("robot".into(), self.robot.clone());
        map.insert("dof".into(), self.dof.to_string());
        map.insert("joint_names".into(), self.joint_names.join(","));
        if let Some(h) = &self.urdf_sha256 {
            map.insert("urdf_sha256".into(), h.clone());
        }
        map.insert("controller".into(), self.controller.clone());
        map.insert(
            "gains".into(),
            serde_json::to_string(&self.gains).unwrap_or_default(),
        );
        map.insert("mode".into(), self.mode.clone());
        map.insert("zerog_version".into(), self.zerog_version.clone());
        map.insert("start_time_ns".into(), self.start_time_ns.to_string());
        for (k, v) in &self.notes {
            map.insert(format!("notes.{k}"), v.clone());
        }
        if let Some(d) = &self.drives {
            map.insert(
                "drives".into(),
                serde_json::to_string(d).unwrap_or_default(),
            );
        }
        map
    }
}

/// SHA-256 of a URDF text, lowercase hex: identifies the exact model file a run used.
pub fn urdf_sha256(text: &str) -> String {
    Sha256::digest(text.as_bytes())
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn urdf_hash_is_sha256() {
        // SHA-256 of "abc" (FIPS 180-2 test vector).
        assert_eq!(
            urdf_sha256("abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
    }
}
