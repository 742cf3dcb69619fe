//! What can be wrong with a URDF, as typed errors (the model cannot be built) and warnings (it
//! can, but something in the file is suspect). Each names the element (a link or joint name,
//! cut to `ELEMENT_NAME_CHARS` in messages), the line of the file where it is, and what was
//! expected. Warnings reach the caller in [`RobotDescription::warnings`](crate::RobotDescription)
//! (and Python's `Model.warnings`).

extern crate std;
use std::format;
use std::string::{String, ToString};
use std::vec::Vec;

use crate::urdf_scan::{ELEMENT_NAME_CHARS, snippet};

/// `kind "name"` for a message, the name quoted and cut if absurdly long. Messages end with
/// the line, ` (line N)`, so that they start with what is wrong.
struct Named<'a>(&'static str, &'a str);

impl core::fmt::Display for Named<'_> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let Named(kind, name) = *self;
        write!(f, "{kind} \"{}\"", snippet(name, ELEMENT_NAME_CHARS))
    }
}

/// A URDF that zerog cannot turn into a serial-arm model.
#[derive(Clone, Debug, PartialEq)]
pub enum LoadError {
    /// The file could not be read.
    Io {
        /// The path as given.
        path: String,
        /// The operating system's message.
        message: String,
        /// The operating system's error kind (e.g. `NotFound`).
        kind: std::io::ErrorKind,
    },
    /// The path names something other than a regular file (a directory, a FIFO, a device),
    /// which is refused before it is opened: a FIFO would block, a device never end.
    NotAFile {
        /// The path as given.
        path: String,
        /// What it is: `"a directory"`, `"a FIFO"`, `"a character device"`, ...
        kind: &'static str,
    },
    /// The document is larger, deeper or has more elements than a URDF loader accepts; refused
    /// before it is parsed.
    LimitExceeded {
        /// Which limit.
        limit: DocumentLimit,
        /// The value found; `None` when a stream was read up to the limit without learning
        /// its size (a file whose size its metadata does not tell, e.g. in /proc).
        found: Option<u64>,
        /// The limit.
        max: u64,
    },
    /// The text is not a URDF `<robot>` document.
    NotUrdf {
        /// The parser's message.
        message: String,
    },
    /// The joints do not form a tree (a link with two parent joints, a joint naming a link
    /// that does not exist, no root or several roots).
    NotATree {
        /// What is wrong, naming the element.
        message: String,
    },
    /// A chosen base or tip link is not in the file.
    UnknownLink {
        /// `"base"` or `"tip"`.
        role: &'static str,
        /// The name asked for.
        name: String,
    },
    /// The tip is not below the base.
    TipNotBelowBase {
        /// The base link.
        base: String,
        /// The tip link.
        tip: String,
    },
    /// The tree below the base branches into several moving chains and no tip was chosen.
    AmbiguousTip {
        /// The link where the chains split.
        branch_link: String,
        /// The links each branch leads to: choose one as the tip.
        candidates: Vec<String>,
    },
    /// A joint type zerog does not model on a fixed-base serial chain.
    UnsupportedJoint {
        /// The joint's name.
        joint: String,
        /// `"floating"`, `"planar"` or `"spherical"`.
        kind: &'static str,
        /// The line of the `<joint>` in the file.
        line: usize,
    },
    /// A mimic joint on the chain (its coordinate would not be independent).
    MimicJoint {
        /// The joint's name.
        joint: String,
        /// The joint it mimics.
        mimics: String,
        /// The line of the `<mimic>` element.
        line: usize,
    },
    /// A link with a negative mass.
    NegativeMass {
        /// The link's name.
        link: String,
        /// Its mass [kg].
        mass: f64,
        /// The line of the `<mass>` element.
        line: usize,
    },
    /// A mass, inertia, length or coefficient beyond the physical bound zerog accepts (see
    /// the `MAX_*` constants of the URDF loader).
    OutOfRange {
        /// The element, e.g. `link "link_2" <mass value>`.
        element: String,
        /// The value in the file.
        value: f64,
        /// The bound on its magnitude.
        bound: f64,
        /// The unit of value and bound.
        unit: &'static str,
        /// The line of the element.
        line: usize,
    },
    /// A negative `<limit effort>` or `<limit velocity>` (a magnitude: a sign there is a
    /// mistake, and which value was meant cannot be known).
    NegativeLimit {
        /// The joint's name.
        joint: String,
        /// `"effort"` or `"velocity"`.
        limit: &'static str,
        /// The value in the file.
        value: f64,
        /// The line of the `<limit>` element.
        line: usize,
    },
    /// A joint's `<limit lower>` is above its `upper`.
    InvertedLimits {
        /// The joint's name.
        joint: String,
        /// `lower` in the file.
        lower: f64,
        /// `upper` in the file.
        upper: f64,
        /// The line of the `<limit>` element.
        line: usize,
    },
    /// A value that must be finite is NaN or infinite.
    NonFinite {
        /// The element, e.g. `link "link_2" <inertia ixx>`.
        element: String,
        /// The line of the element, when the value came from the file (not for a value
        /// computed from several, such as a merged body).
        line: Option<usize>,
    },
    /// A joint axis of zero length.
    ZeroAxis {
        /// The joint's name.
        joint: String,
        /// The line of the `<axis>` element.
        line: usize,
    },
    /// No movable joint between base and tip.
    NoMovableJoints {
        /// The base link.
        base: String,
        /// The tip link.
        tip: String,
    },
    /// The chain's values passed the loader's checks but the model refuses them (e.g. an
    /// axis that is not a unit vector after normalisation): the joint by name, and why.
    InvalidModel {
        /// The name of the joint the model's error is about; `None` for the whole model
        /// (gravity).
        joint: Option<String>,
        /// The model's own error.
        source: crate::ModelError,
    },
    /// The chain has a different number of joints than the model type asks for.
    DofMismatch {
        /// Joints the code was compiled for.
        expected: usize,
        /// Joints in the chain.
        found: usize,
    },
}

/// A limit on the URDF document itself, checked before it is parsed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DocumentLimit {
    /// Its size in bytes.
    Bytes,
    /// The depth of XML element nesting.
    Depth,
    /// The number of XML elements.
    Elements,
    /// The number of XML attributes.
    Attributes,
    /// The number of `<link>` elements.
    Links,
    /// The number of `<joint>` elements.
    Joints,
}

impl DocumentLimit {
    fn what(self) -> &'static str {
        match self {
            DocumentLimit::Bytes => "size",
            DocumentLimit::Depth => "XML nesting depth",
            DocumentLimit::Elements => "number of XML elements",
            DocumentLimit::Attributes => "number of XML attributes",
            DocumentLimit::Links => "number of <link> elements",
            DocumentLimit::Joints => "number of <joint> elements",
        }
    }

    fn unit(self) -> &'static str {
        match self {
            DocumentLimit::Bytes => " bytes",
            DocumentLimit::Depth => " levels",
            DocumentLimit::Elements
            | DocumentLimit::Attributes
            | DocumentLimit::Links
            | DocumentLimit::Joints => "",
        }
    }
}

impl core::fmt::Display for LoadError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            LoadError::Io { path, message, .. } => {
                write!(f, "cannot read URDF file {path:?}: {message}")
            }
            LoadError::NotAFile { path, kind } => {
                write!(f, "URDF path {path:?} is {kind}: expected a regular file")
            }
            LoadError::LimitExceeded { limit, found, max } => {
                let (what, unit) = (limit.what(), limit.unit());
                match found {
                    Some(found) => write!(
                        f,
                        "the URDF's {what} is {found}{unit}, over the limit of {max}{unit}"
                    ),
                    None => write!(f, "the URDF's {what} is over the limit of {max}{unit}"),
                }
            }
            LoadError::NotUrdf { message } => {
                write!(
                    f,
                    "not a URDF document (expected <robot> with <link> and <joint> elements): {message}"
                )
            }
            LoadError::NotATree { message } => {
                write!(f, "the URDF's joints do not form a tree: {message}")
            }
            LoadError::UnknownLink { role, name } => {
                write!(f, "the {role} link {name:?} is not in the URDF")
            }
            LoadError::TipNotBelowBase { base, tip } => {
                write!(f, "tip link {tip:?} is not below base link {base:?}")
            }
            LoadError::AmbiguousTip {
                branch_link,
                candidates,
            } => write!(
                f,
                "the chain branches at link {branch_link:?} into moving chains ending at {candidates:?}: choose a tip link"
            ),
            LoadError::UnsupportedJoint { joint, kind, line } => write!(
                f,
                "{} is {kind}: a fixed-base serial arm has only revolute, continuous, prismatic and fixed joints (line {line})",
                Named("joint", joint)
            ),
            LoadError::MimicJoint {
                joint,
                mimics,
                line,
            } => write!(
                f,
                "{} mimics \"{}\": mimic joints on the chain are not supported (expected independent joints) (line {line})",
                Named("joint", joint),
                snippet(mimics, ELEMENT_NAME_CHARS)
            ),
            LoadError::NegativeMass { link, mass, line } => write!(
                f,
                "{} has mass {mass} kg: expected a mass >= 0 (line {line})",
                Named("link", link)
            ),
            LoadError::OutOfRange {
                element,
                value,
                bound,
                unit,
                line,
            } => write!(
                f,
                "{element} is {value:e} {unit}: expected a magnitude of at most {bound:e} {unit} (line {line})"
            ),
            LoadError::NegativeLimit {
                joint,
                limit,
                value,
                line,
            } => write!(
                f,
                "{} has <limit {limit}=\"{value}\">: expected a magnitude >= 0 (0 means unknown; line {line})",
                Named("joint", joint)
            ),
            LoadError::InvertedLimits {
                joint,
                lower,
                upper,
                line,
            } => write!(
                f,
                "{} has <limit lower=\"{lower}\"> above upper=\"{upper}\": expected lower <= upper (line {line})",
                Named("joint", joint)
            ),
            LoadError::NonFinite {
                element,
                line: Some(line),
            } => write!(f, "{element} is not a finite number (line {line})"),
            LoadError::NonFinite {
                element,
                line: None,
            } => write!(f, "{element} is not a finite number"),
            LoadError::ZeroAxis { joint, line } => write!(
                f,
                "{} has a zero-length axis: expected a non-zero vector (line {line})",
                Named("joint", joint)
            ),
            LoadError::InvalidModel {
                joint: Some(joint),
                source,
            } => write!(f, "{}: {source}", Named("joint", joint)),
            LoadError::InvalidModel {
                joint: None,
                source,
            } => write!(f, "{source}"),
            LoadError::NoMovableJoints { base, tip } => {
                write!(f, "no movable joint between base {base:?} and tip {tip:?}")
            }
            LoadError::DofMismatch { expected, found } => write!(
                f,
                "the chain has {found} movable joints but the model was asked for {expected}"
            ),
        }
    }
}

impl std::error::Error for LoadError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            LoadError::InvalidModel { source, .. } => Some(source),
            _ => None,
        }
    }
}

/// Something suspect in a URDF that still gives a usable model.
#[derive(Clone, Debug, PartialEq)]
pub enum LoadWarning {
    /// The rotational inertia about the centre of mass has a negative eigenvalue.
    InertiaNotPositiveSemidefinite {
        /// The link's name.
        link: String,
        /// The principal moments [kg m²], ascending.
        principal_moments: [f64; 3],
    },
    /// The principal moments break the triangle inequality (`I1 + I2 >= I3`), which no real
    /// mass distribution does.
    InertiaTriangleInequality {
        /// The link's name.
        link: String,
        /// The principal moments [kg m²], ascending.
        principal_moments: [f64; 3],
    },
    /// `effort="0"`: the effort limit is unknown (not zero); no torque limit is set.
    UnknownEffortLimit {
        /// The joint's name.
        joint: String,
    },
    /// `velocity="0"`: the velocity limit is unknown (not zero); none is set.
    UnknownVelocityLimit {
        /// The joint's name.
        joint: String,
    },
    /// A movable joint off the chosen chain, locked at q = 0 and merged into its parent.
    LockedJoint {
        /// The joint's name.
        joint: String,
    },
    /// A joint axis that was not of unit length, normalised.
    AxisNormalised {
        /// The joint's name.
        joint: String,
        /// Its length in the file.
        length: f64,
    },
    /// An element that a `<link>`, `<joint>` or `<inertial>` has once appears several times
    /// (two `<origin>` in a joint, say). The first is used, as ROS's urdfdom (and so
    /// Pinocchio) reads it; the others are ignored.
    DuplicateElement {
        /// `"link"` or `"joint"`.
        owner: &'static str,
        /// The link's or joint's name.
        name: String,
        /// The line of the link or joint.
        line: usize,
        /// The repeated element: `"origin"`, `"limit"`, ..., `"inertial/mass"` inside a link's
        /// `<inertial>`.
        element: &'static str,
        /// The line of every occurrence, the one used first.
        lines: Vec<usize>,
    },
    /// A negative `<dynamics friction>` or `<dynamics damping>` (identification toolboxes
    /// write such estimates): a model's friction must be >= 0, so that coefficient is not used
    /// (it is 0 in the model) and the rest of the joint is read as usual.
    NegativeDynamics {
        /// The joint's name.
        joint: String,
        /// `"friction"` or `"damping"`.
        attribute: &'static str,
        /// The value in the file.
        value: f64,
        /// The line of the `<dynamics>` element.
        line: usize,
    },
}

impl core::fmt::Display for LoadWarning {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            LoadWarning::InertiaNotPositiveSemidefinite {
                link,
                principal_moments,
            } => write!(
                f,
                "link {link:?}: inertia is not positive semidefinite (principal moments {principal_moments:?} kg m²)"
            ),
            LoadWarning::InertiaTriangleInequality {
                link,
                principal_moments,
            } => write!(
                f,
                "link {link:?}: principal moments {principal_moments:?} kg m² break the triangle inequality I1 + I2 >= I3"
            ),
            LoadWarning::UnknownEffortLimit { joint } => {
                write!(
                    f,
                    "joint {joint:?}: effort=\"0\" read as an unknown effort limit"
                )
            }
            LoadWarning::UnknownVelocityLimit { joint } => {
                write!(
                    f,
                    "joint {joint:?}: velocity=\"0\" read as an unknown velocity limit"
                )
            }
            LoadWarning::LockedJoint { joint } => {
                write!(f, "joint {joint:?} is off the chain: locked at q = 0")
            }
            LoadWarning::AxisNormalised { joint, length } => {
                write!(f, "joint {joint:?}: axis of length {length} normalised")
            }
            LoadWarning::DuplicateElement {
                owner,
                name,
                line,
                element,
                lines,
            } => {
                let (inside, tag) = match element.split_once('/') {
                    Some((outer, tag)) => (format!(" in its <{outer}>"), tag),
                    None => (String::new(), *element),
                };
                write!(
                    f,
                    "{} (line {line}) has {} <{tag}> elements{inside} (lines {}): the first is used, as ROS's urdfdom reads it",
                    Named(owner, name),
                    lines.len(),
                    lines
                        .iter()
                        .map(|l| l.to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            }
            LoadWarning::NegativeDynamics {
                joint,
                attribute,
                value,
                line,
            } => {
                let coefficient = match *attribute {
                    "friction" => "Coulomb",
                    _ => "viscous",
                };
                write!(
                    f,
                    "{} has <dynamics {attribute}=\"{value}\">, negative: not used, the model's {coefficient} friction of this joint is 0 as it must be >= 0 (line {line})",
                    Named("joint", joint)
                )
            }
        }
    }
}
