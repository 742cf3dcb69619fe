//! The channels of a zerog record: topic, schema name and JSON schema of each, and the message
//! types written on them (JSON, `jsonschema` schemas, so Foxglove can open and plot them).
//!
//! Every signal is an array with one number per joint. JSON has no NaN: a value that is not
//! finite, or not recorded (a torque nobody measured), is written as `null` and read back as
//! NaN.

use serde::{Deserialize, Deserializer, Serialize};
use serde_json::{Value, json};

/// The version of the channel layout; a reader refuses another.
pub const FORMAT: &str = "zerog-record/1";

/// Schema encoding of every channel.
pub const SCHEMA_ENCODING: &str = "jsonschema";

/// Message encoding of every channel.
pub const MESSAGE_ENCODING: &str = "json";

/// One of the channels of a record.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Channel {
    /// What was run: robot, URDF hash, controller, gains, mode, zerog version (one message).
    Metadata,
    /// The measured joint state: `q`, `qd`, `tau` (measured torque).
    JointState,
    /// The reference: `q`, `qd`, `qdd` (desired).
    Reference,
    /// The command: `tau` and its parts (`feedforward`, `feedback`, `switching`) and the
    /// safety stage's `saturated` and `rate_limited` flags.
    Command,
    /// The controller's fault and the step's timing.
    ControllerStatus,
}

impl Channel {
    /// Every channel, in the order the writer adds them.
    pub const ALL: [Channel; 5] = [
        Channel::Metadata,
        Channel::JointState,
        Channel::Reference,
        Channel::Command,
        Channel::ControllerStatus,
    ];

    /// The MCAP topic.
    pub const fn topic(self) -> &'static str {
        match self {
            Channel::Metadata => "/metadata",
            Channel::JointState => "/joint_state",
            Channel::Reference => "/reference",
            Channel::Command => "/command",
            Channel::ControllerStatus => "/controller_status",
        }
    }

    /// The schema name.
    pub const fn schema_name(self) -> &'static str {
        match self {
            Channel::Metadata => "zerog.RunMetadata",
            Channel::JointState => "zerog.JointState",
            Channel::Reference => "zerog.Reference",
            Channel::Command => "zerog.Command",
            Channel::ControllerStatus => "zerog.ControllerStatus",
        }
    }

    /// The channel of a topic, if it is a zerog topic.
    pub fn from_topic(topic: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|c| c.topic() == topic)
    }

    /// The JSON schema of the channel's messages for an arm of `dof` joints.
    pub fn schema(self, dof: usize) -> Value {
        let signal = |what: &str| {
            json!({
                "type": "array", "minItems": dof, "maxItems": dof, "description": what,
                "items": {"type": ["number", "null"]}
            })
        };
        let flags = |what: &str| {
            json!({
                "type": "array", "minItems": dof, "maxItems": dof, "description": what,
                "items": {"type": "boolean"}
            })
        };
        let nanoseconds =
            |what: &str| json!({"type": ["integer", "null"], "minimum": 0, "description": what});
        let (title, properties, required): (&str, Value, &[&str]) = match self {
            Channel::Metadata => (
                "What was run",
                json!({
                    "format": {"type": "string", "const": FORMAT},
                    "robot": {"type": "string"},
                    "dof": {"type": "integer", "minimum": 1},
                    "joint_names": {"type": "array", "items": {"type": "string"}},
                    "urdf_sha256": {"type": ["string", "null"], "description": "SHA-256 of the URDF text, hex"},
                    "controller": {"type": "string"},
                    "gains": {"type": "object", "additionalProperties": {"type": "array", "items": {"type": ["number", "null"]}}},
                    "mode": {"type": "string", "description": "ground (gravity compensated) or space (gravity term removed); empty if no controller ran"},
                    "zerog_version": {"type": "string"},
                    "start_time_ns": {"type": "integer", "minimum": 0, "description": "log time of t = 0 [ns since the Unix epoch]"},
                    "notes": {"type": "object", "additionalProperties": {"type": "string"}},
                    "drives": {
                        "type": "object",
                        "description": "the drives between the logged joint state and the joints: q_motor = matrix q, tau = matrix^T tau_motor, tau_motor = torque_constants * current",
                        "properties": {
                            "matrix": {"type": "array", "items": {"type": "array", "items": {"type": "number"}}},
                            "torque_constants": {"type": "array", "items": {"type": "number"}},
                            "positions": {"type": "string", "enum": ["motor", "joint"]}
                        },
                        "required": ["matrix", "positions"]
                    }
                }),
                &[
                    "format",
                    "robot",
                    "dof",
                    "joint_names",
                    "controller",
                    "mode",
                    "zerog_version",
                    "start_time_ns",
                ],
            ),
            Channel::JointState => (
                "Measured joint state",
                json!({
                    "q": signal("joint positions [rad or m]"),
                    "qd": signal("joint velocities [rad/s or m/s]"),
                    "tau": signal("measured joint torques [N m or N]; null if not measured"),
                }),
                &["q", "qd", "tau"],
            ),
            Channel::Reference => (
                "Reference trajectory sample",
                json!({
                    "q": signal("desired positions"),
                    "qd": signal("desired velocities"),
                    "qdd": signal("desired accelerations"),
                }),
                &["q", "qd", "qdd"],
            ),
            Channel::Command => (
                "Commanded torque and its parts",
                json!({
                    "tau": signal("commanded torque after the safety stage [N m or N]"),
                    "feedforward": signal("model feedforward part; null if not recorded"),
                    "feedback": signal("PD (or inner-loop) part; null if not recorded"),
                    "switching": signal("variable-structure part; null if not recorded"),
                    "saturated": flags("torque clipped to its limit"),
                    "rate_limited": flags("torque change clipped by the rate limit"),
                }),
                &[
                    "tau",
                    "feedforward",
                    "feedback",
                    "switching",
                    "saturated",
                    "rate_limited",
                ],
            ),
            Channel::ControllerStatus => (
                "Controller status and step timing",
                json!({
                    "fault": {
                        "type": ["object", "null"],
                        "properties": {
                            "kind": {"type": "string"},
                            "joint": {"type": ["integer", "null"]},
                            "message": {"type": "string"}
                        },
                        "required": ["kind", "joint", "message"]
                    },
                    "step_duration_ns": nanoseconds("time the step took to compute"),
                    "period_ns": nanoseconds("measured period since the previous step"),
                }),
                &["fault", "step_duration_ns", "period_ns"],
            ),
        };
        json!({
            "$schema": "https://json-schema.org/draft/2020-12/schema",
            "title": title,
            "type": "object",
            "properties": properties,
            "required": required,
        })
    }
}

/// `q`, `qd` and the measured torque: `S` is `&[f64]` when writing, [`Values`] when reading.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct JointState<S> {
    /// Joint positions.
    pub q: S,
    /// Joint velocities.
    pub qd: S,
    /// Measured joint torques (NaN if not measured).
    pub tau: S,
}

/// The desired motion.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Reference<S> {
    /// Desired positions.
    pub q: S,
    /// Desired velocities.
    pub qd: S,
    /// Desired accelerations.
    pub qdd: S,
}

/// The command sent to the drives. `S` holds numbers, `B` per-joint flags.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Command<S, B> {
    /// The torque sent, after the safety stage.
    pub tau: S,
    /// The model feedforward part (NaN if not recorded).
    pub feedforward: S,
    /// The feedback (PD) part (NaN if not recorded).
    pub feedback: S,
    /// The variable-structure switching part (NaN if not recorded).
    pub switching: S,
    /// Joints whose torque was clipped to its limit.
    pub saturated: B,
    /// Joints whose torque change was clipped by the rate limit.
    pub rate_limited: B,
}

/// A latched controller fault. `S` is `&str` when writing, `String` when reading.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Fault<S> {
    /// A short name, e.g. `NonFinitePosition`.
    pub kind: S,
    /// The joint concerned (0-based), if any.
    pub joint: Option<u32>,
    /// The human-readable description.
    pub message: S,
}

/// The controller's fault and the step's timing.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ControllerStatus<S> {
    /// The latched fault, if any.
    pub fault: Option<Fault<S>>,
    /// How long the step took to compute [ns], if measured.
    pub step_duration_ns: Option<u64>,
    /// The measured period since the previous step [ns], if known.
    pub period_ns: Option<u64>,
}

/// One number per joint as read from JSON: `null` becomes NaN.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Values(pub Vec<f64>);

impl<'de> Deserialize<'de> for Values {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let values: Vec<Option<f64>> = Vec::deserialize(deserializer)?;
        Ok(Values(
            values.into_iter().map(|v| v.unwrap_or(f64::NAN)).collect(),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn non_finite_values_round_trip_as_null_then_nan() {
        let q = [1.0, f64::NAN, f64::INFINITY];
        let msg = JointState {
            q: &q[..],
            qd: &q[..],
            tau: &q[..],
        };
        let text = serde_json::to_string(&msg).unwrap();
        assert!(text.contains("[1.0,null,null]"), "{text}");
        let back: JointState<Values> = serde_json::from_str(&text).unwrap();
        assert_eq!(back.q.0[0], 1.0);
        assert!(back.q.0[1].is_nan() && back.q.0[2].is_nan());
    }

    #[test]
    fn every_schema_names_its_required_properties() {
        for c in Channel::ALL {
            let s = c.schema(3);
            let props = s["properties"].as_object().unwrap();
            for r in s["required"].as_array().unwrap() {
                assert!(props.contains_key(r.as_str().unwrap()), "{c:?} {r}");
            }
        }
    }
}
