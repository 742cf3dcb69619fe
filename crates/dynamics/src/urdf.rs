//! Loading a serial chain from a URDF (with `urdf-rs`): choose the chain by its base and tip
//! links, merge every fixed (and every locked off-chain) link into the body it is rigidly
//! attached to, and check what a dynamics model needs from the file.

extern crate std;
use std::collections::HashMap;
use std::format;
use std::string::{String, ToString};
use std::vec::Vec;

use nalgebra::{Matrix3, SymmetricEigen, Vector3};

use crate::Real;
use crate::inertia::BodyInertia;
use crate::load_error::{DocumentLimit, LoadError, LoadWarning};
use crate::model::{Drive, Joint, JointKind, JointLimits, Model};
use crate::spatial::rpy_to_rotation;
use crate::urdf_scan::{self, ELEMENT_NAME_CHARS, ElementLines, SourceLines, snippet};

/// Which chain of the URDF tree to take. `None` picks the default: the root link as base, and
/// as tip the end of the only moving chain below the base.
#[derive(Clone, Copy, Debug, Default)]
pub struct ChainSelection<'a> {
    /// The fixed base link.
    pub base: Option<&'a str>,
    /// The last link of the chain (its fixed descendants are merged into it).
    pub tip: Option<&'a str>,
}

/// A serial chain read from a URDF, with its names, in `f64`, of any length: the runtime-sized
/// front that Python and the command line use before choosing a compiled joint count with
/// [`RobotDescription::to_model`].
#[derive(Clone, Debug, PartialEq)]
pub struct RobotDescription {
    /// The `<robot name>`.
    pub name: String,
    /// The base link of the chain.
    pub base: String,
    /// The tip link of the chain.
    pub tip: String,
    /// The movable joints, base to tip.
    pub joint_names: Vec<String>,
    /// The link each joint moves (the body's name).
    pub link_names: Vec<String>,
    /// The joints with their bodies.
    pub joints: Vec<Joint<f64>>,
    /// Gravity in the base frame [m/s²].
    pub gravity: [f64; 3],
    /// What was suspect in the file but still usable.
    pub warnings: Vec<LoadWarning>,
}

/// Standard gravity, pointing down the base's z axis (the ROS convention).
pub const STANDARD_GRAVITY: [f64; 3] = [0.0, 0.0, -9.81];

/// The largest link mass accepted [kg]: 10⁶ kg (1 000 t). The heaviest industrial arms weigh a
/// few tonnes in all; a bound this far above keeps every product of masses, lengths and the
/// velocities a caller may pass finite in `f64`, and refuses numbers like 1e300 that are no mass.
pub const MAX_URDF_MASS: f64 = 1e6;

/// The largest magnitude of an inertia tensor entry accepted [kg m²]: 10⁶, a 1 000 t body a
/// metre across, where a large arm's links have hundreds to a few thousand.
pub const MAX_URDF_INERTIA: f64 = 1e6;

/// The largest magnitude of an origin coordinate accepted (joint and inertial `<origin xyz>`)
/// [m]: 10³ m (1 km), where an arm's links are centimetres to metres long.
pub const MAX_URDF_OFFSET: f64 = 1e3;

/// The largest magnitude of an `<origin rpy>` angle accepted [rad]: 10³ (159 turns). Files
/// write angles within a turn or two; beyond this the number is not an angle anyone meant.
pub const MAX_URDF_ANGLE: f64 = 1e3;

/// The largest `<dynamics>` friction [N m] or damping [N m s/rad] accepted: 10⁶, a hundred
/// times the largest arm's joint torque.
pub const MAX_URDF_FRICTION: f64 = 1e6;

/// The text of a URDF file, read with the checks that keep a bad path from hanging or
/// exhausting memory: only a regular file is opened (a FIFO would block forever, a device
/// never end), one larger than [`MAX_URDF_BYTES`](crate::MAX_URDF_BYTES) by its metadata is
/// refused unread, and the read itself stops after that many bytes (files in /proc report a
/// size of 0 whatever they hold).
pub fn read_urdf_file(path: impl AsRef<std::path::Path>) -> Result<String, LoadError> {
    use zerog_user_file::{UserFileError, read_regular_file};
    let path = path.as_ref();
    let bytes = read_regular_file(path, crate::MAX_URDF_BYTES as u64).map_err(|e| match e {
        UserFileError::NotAFile { kind } => LoadError::NotAFile {
            path: path.display().to_string(),
            kind,
        },
        UserFileError::TooLarge { found, max } => LoadError::LimitExceeded {
            limit: DocumentLimit::Bytes,
            found,
            max,
        },
        UserFileError::Io(e) => LoadError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
            kind: e.kind(),
        },
    })?;
    String::from_utf8(bytes).map_err(|e| LoadError::NotUrdf {
        message: format!(
            "not UTF-8 text (an invalid byte at offset {})",
            e.utf8_error().valid_up_to()
        ),
    })
}

impl RobotDescription {
    /// Reads a URDF file (see [`read_urdf_file`] for what is refused before parsing).
    pub fn from_urdf_file(
        path: impl AsRef<std::path::Path>,
        selection: &ChainSelection<'_>,
    ) -> Result<Self, LoadError> {
        Self::from_urdf_str(&read_urdf_file(path)?, selection)
    }

    /// Reads URDF text. Its size, XML nesting depth and numbers of links and joints are
    /// checked against the `MAX_URDF_*` limits before it is parsed. Only the elements the
    /// model needs are parsed (inertials and joints; visuals, collisions and extensions are
    /// skipped), and an element the model needs that appears twice is read as ROS's urdfdom
    /// reads it, the first one, with a warning. Errors and warnings name the link or joint
    /// and the line.
    pub fn from_urdf_str(text: &str, selection: &ChainSelection<'_>) -> Result<Self, LoadError> {
        let scanned = urdf_scan::scan(text)?;
        let robot = urdf_rs::read_from_string(&scanned.text).map_err(|e| LoadError::NotUrdf {
            message: urdf_scan::locate_parse_error(&scanned, &e.to_string()),
        })?;
        let mut description = Tree::new(&robot, &scanned.lines)?.chain(&robot, selection)?;
        let mut warnings = scanned.warnings;
        warnings.append(&mut description.warnings);
        description.warnings = warnings;
        Ok(description)
    }

    /// The number of movable joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The model with `N` joints in scalar `T`; [`LoadError::DofMismatch`] if the chain has
    /// another length.
    pub fn to_model<T: Real, const N: usize>(&self) -> Result<Model<T, N>, LoadError> {
        if self.joints.len() != N {
            return Err(LoadError::DofMismatch {
                expected: N,
                found: self.joints.len(),
            });
        }
        let joints: [Joint<f64>; N] = core::array::from_fn(|i| self.joints[i]);
        let model = Model::new(joints, Vector3::from(self.gravity)).map_err(|source| {
            LoadError::InvalidModel {
                joint: source.joint().map(|i| self.joint_names[i].clone()),
                source,
            }
        })?;
        Ok(model.cast())
    }
}

impl<T: Real, const N: usize> Model<T, N> {
    /// The default chain of a URDF text (see [`ChainSelection`]); warnings are dropped; use
    /// [`RobotDescription`] to see them.
    pub fn from_urdf_str(text: &str) -> Result<Self, LoadError> {
        RobotDescription::from_urdf_str(text, &ChainSelection::default())?.to_model()
    }

    /// The default chain of a URDF file.
    pub fn from_urdf_file(path: impl AsRef<std::path::Path>) -> Result<Self, LoadError> {
        RobotDescription::from_urdf_file(path, &ChainSelection::default())?.to_model()
    }
}

/// The URDF's links and joints as a tree, by index.
struct Tree<'r> {
    robot: &'r urdf_rs::Robot,
    /// Where each link and joint is in the file.
    lines: &'r SourceLines,
    link_index: HashMap<&'r str, usize>,
    /// The joint whose child each link is.
    parent_joint: Vec<Option<usize>>,
    /// The joints whose parent each link is.
    child_joints: Vec<Vec<usize>>,
    /// Does a movable joint hang anywhere below each link?
    moves_below: Vec<bool>,
    root: usize,
}

fn is_movable(kind: &urdf_rs::JointType) -> bool {
    matches!(
        kind,
        urdf_rs::JointType::Revolute
            | urdf_rs::JointType::Continuous
            | urdf_rs::JointType::Prismatic
    )
}

fn unsupported_kind(kind: &urdf_rs::JointType) -> Option<&'static str> {
    match kind {
        urdf_rs::JointType::Floating => Some("floating"),
        urdf_rs::JointType::Planar => Some("planar"),
        urdf_rs::JointType::Spherical => Some("spherical"),
        _ => None,
    }
}

/// A rigid placement: rotation and translation of a frame in a parent frame.
#[derive(Clone, Copy)]
struct Pose {
    rotation: Matrix3<f64>,
    translation: Vector3<f64>,
}

impl Pose {
    fn identity() -> Self {
        Self {
            rotation: Matrix3::identity(),
            translation: Vector3::zeros(),
        }
    }

    fn then(&self, inner: &Pose) -> Pose {
        Pose {
            rotation: self.rotation * inner.rotation,
            translation: self.translation + self.rotation * inner.translation,
        }
    }
}

/// `link "name"` or `joint "name"` for an element string, the name cut if absurdly long.
fn owner(kind: &str, name: &str) -> String {
    format!("{kind} \"{}\"", snippet(name, ELEMENT_NAME_CHARS))
}

fn finite3(
    v: &[f64; 3],
    line: usize,
    element: impl Fn() -> String,
) -> Result<Vector3<f64>, LoadError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(Vector3::new(v[0], v[1], v[2]))
    } else {
        Err(LoadError::NonFinite {
            element: element(),
            line: Some(line),
        })
    }
}

/// `value`, if finite and of magnitude at most `bound`.
fn bounded(
    value: f64,
    bound: f64,
    unit: &'static str,
    line: usize,
    element: impl Fn() -> String,
) -> Result<f64, LoadError> {
    if !value.is_finite() {
        return Err(LoadError::NonFinite {
            element: element(),
            line: Some(line),
        });
    }
    if value.abs() > bound {
        return Err(LoadError::OutOfRange {
            element: element(),
            value,
            bound,
            unit,
            line,
        });
    }
    Ok(value)
}

fn bounded3(
    v: &[f64; 3],
    bound: f64,
    unit: &'static str,
    line: usize,
    element: impl Fn() -> String,
) -> Result<Vector3<f64>, LoadError> {
    let v = finite3(v, line, &element)?;
    for x in v.iter() {
        bounded(*x, bound, unit, line, &element)?;
    }
    Ok(v)
}

fn pose_of(
    p: &urdf_rs::Pose,
    line: usize,
    element: impl Fn() -> String + Copy,
) -> Result<Pose, LoadError> {
    let xyz = bounded3(&p.xyz.0, MAX_URDF_OFFSET, "m", line, || {
        format!("{} <origin xyz>", element())
    })?;
    let rpy = bounded3(&p.rpy.0, MAX_URDF_ANGLE, "rad", line, || {
        format!("{} <origin rpy>", element())
    })?;
    Ok(Pose {
        rotation: rpy_to_rotation(rpy.x, rpy.y, rpy.z),
        translation: xyz,
    })
}

impl<'r> Tree<'r> {
    fn new(robot: &'r urdf_rs::Robot, lines: &'r SourceLines) -> Result<Self, LoadError> {
        let link_line = |i: usize| lines.links.get(i).map_or(0, |l| l.line);
        let joint_lines = |i: usize| lines.joints.get(i).cloned().unwrap_or_default();
        let mut link_index = HashMap::new();
        for (i, l) in robot.links.iter().enumerate() {
            if let Some(first) = link_index.insert(l.name.as_str(), i) {
                return Err(LoadError::NotATree {
                    message: format!(
                        "{} is defined twice (lines {} and {})",
                        owner("link", &l.name),
                        link_line(first),
                        link_line(i)
                    ),
                });
            }
        }
        if robot.links.is_empty() {
            return Err(LoadError::NotATree {
                message: "the robot has no <link>".into(),
            });
        }
        let n = robot.links.len();
        let mut parent_joint = std::vec![None; n];
        let mut child_joints = std::vec![Vec::new(); n];
        for (ji, j) in robot.joints.iter().enumerate() {
            let at = joint_lines(ji);
            let find = |name: &str, role: &'static str| {
                link_index
                    .get(name)
                    .copied()
                    .ok_or_else(|| LoadError::NotATree {
                        message: format!(
                            "{} names {role} link \"{}\", which is not defined (line {})",
                            owner("joint", &j.name),
                            snippet(name, ELEMENT_NAME_CHARS),
                            at.of(role)
                        ),
                    })
            };
            let parent = find(&j.parent.link, "parent")?;
            let child = find(&j.child.link, "child")?;
            if let Some(other) = parent_joint[child] {
                let other_joint: &urdf_rs::Joint = &robot.joints[other];
                return Err(LoadError::NotATree {
                    message: format!(
                        "{} is the child of both {} (line {}) and {} (line {})",
                        owner("link", &j.child.link),
                        owner("joint", &other_joint.name),
                        joint_lines(other).line,
                        owner("joint", &j.name),
                        at.line
                    ),
                });
            }
            parent_joint[child] = Some(ji);
            child_joints[parent].push(ji);
        }
        let roots: Vec<usize> = (0..n).filter(|&i| parent_joint[i].is_none()).collect();
        if roots.len() != 1 {
            let names: Vec<String> = roots
                .iter()
                .map(|&i| snippet(&robot.links[i].name, ELEMENT_NAME_CHARS))
                .collect();
            return Err(LoadError::NotATree {
                message: format!("expected exactly one root link, found {names:?}"),
            });
        }
        let root = roots[0];
        // Every link must hang below the root (no cycles). Walked with a stack, not
        // recursion: a chain as long as the file allows must not overflow a thread's stack.
        let mut seen = std::vec![false; n];
        let mut order = Vec::with_capacity(n);
        let mut stack = std::vec![root];
        while let Some(l) = stack.pop() {
            seen[l] = true;
            order.push(l);
            for &j in &child_joints[l] {
                stack.push(link_index[robot.joints[j].child.link.as_str()]);
            }
        }
        if let Some(i) = seen.iter().position(|s| !s) {
            return Err(LoadError::NotATree {
                message: format!(
                    "{} is not connected to the root, a cycle? (line {})",
                    owner("link", &robot.links[i].name),
                    link_line(i)
                ),
            });
        }
        // Children come after their parents in `order`, so backwards every child is done first.
        let mut moves_below = std::vec![false; n];
        for &l in order.iter().rev() {
            moves_below[l] = child_joints[l].iter().any(|&j| {
                let child = link_index[robot.joints[j].child.link.as_str()];
                is_movable(&robot.joints[j].joint_type) || moves_below[child]
            });
        }
        Ok(Self {
            robot,
            lines,
            link_index,
            parent_joint,
            child_joints,
            moves_below,
            root,
        })
    }

    fn child_of(&self, joint: usize) -> usize {
        self.link_index[self.robot.joints[joint].child.link.as_str()]
    }

    fn parent_of(&self, joint: usize) -> usize {
        self.link_index[self.robot.joints[joint].parent.link.as_str()]
    }

    /// Does the joint move, or anything below it?
    fn branch_moves(&self, joint: usize) -> bool {
        is_movable(&self.robot.joints[joint].joint_type) || self.moves_below[self.child_of(joint)]
    }

    /// The moving branches below `link`.
    fn moving_children(&self, link: usize) -> Vec<usize> {
        self.child_joints[link]
            .iter()
            .copied()
            .filter(|&j| self.branch_moves(j))
            .collect()
    }

    /// The links where moving chains end below `link`, depth first in file order.
    fn motion_leaves(&self, link: usize) -> Vec<String> {
        let mut out = Vec::new();
        let mut stack = std::vec![link];
        while let Some(l) = stack.pop() {
            let moving = self.moving_children(l);
            if moving.is_empty() {
                out.push(self.robot.links[l].name.clone());
            }
            stack.extend(moving.iter().rev().map(|&j| self.child_of(j)));
        }
        out
    }

    fn default_tip(&self, base: usize) -> Result<usize, LoadError> {
        let mut link = base;
        loop {
            match self.moving_children(link).as_slice() {
                [] => return Ok(link),
                [j] => link = self.child_of(*j),
                _ => {
                    return Err(LoadError::AmbiguousTip {
                        branch_link: self.robot.links[link].name.clone(),
                        candidates: self.motion_leaves(link),
                    });
                }
            }
        }
    }

    fn find_link(&self, role: &'static str, name: &str) -> Result<usize, LoadError> {
        self.link_index
            .get(name)
            .copied()
            .ok_or_else(|| LoadError::UnknownLink {
                role,
                name: name.to_string(),
            })
    }

    fn chain(
        &self,
        robot: &urdf_rs::Robot,
        selection: &ChainSelection<'_>,
    ) -> Result<RobotDescription, LoadError> {
        let base = match selection.base {
            Some(name) => self.find_link("base", name)?,
            None => self.root,
        };
        let tip = match selection.tip {
            Some(name) => self.find_link("tip", name)?,
            None => self.default_tip(base)?,
        };
        let (base_name, tip_name) = (
            robot.links[base].name.clone(),
            robot.links[tip].name.clone(),
        );
        // The joints from base to tip, found by walking up from the tip.
        let mut path = Vec::new();
        let mut link = tip;
        while link != base {
            match self.parent_joint[link] {
                Some(j) => {
                    path.push(j);
                    link = self.parent_of(j);
                }
                None => {
                    return Err(LoadError::TipNotBelowBase {
                        base: base_name,
                        tip: tip_name,
                    });
                }
            }
        }
        path.reverse();
        let mut on_path = std::vec![false; robot.joints.len()];
        for &j in &path {
            on_path[j] = true;
        }

        let mut builder = ChainBuilder {
            tree: self,
            on_path: &on_path,
            bodies: Vec::new(),
            joint_names: Vec::new(),
            link_names: Vec::new(),
            warnings: Vec::new(),
        };
        builder.walk(base)?;
        if builder.bodies.is_empty() {
            return Err(LoadError::NoMovableJoints {
                base: base_name,
                tip: tip_name,
            });
        }
        Ok(RobotDescription {
            name: robot.name.clone(),
            base: base_name,
            tip: tip_name,
            joint_names: builder.joint_names,
            link_names: builder.link_names,
            joints: builder.bodies,
            gravity: STANDARD_GRAVITY,
            warnings: builder.warnings,
        })
    }
}

/// Walks the tree below the base, giving every link to the chain body it is rigidly attached
/// to (`None`: the fixed base, whose inertia does not matter).
struct ChainBuilder<'t, 'r> {
    tree: &'t Tree<'r>,
    on_path: &'t [bool],
    bodies: Vec<Joint<f64>>,
    joint_names: Vec<String>,
    link_names: Vec<String>,
    warnings: Vec<LoadWarning>,
}

/// A step of the walk below the base: a link to merge into a body, or a joint to cross.
enum Step {
    /// `link` belongs to `body` and sits at `pose` in that body's frame.
    Link {
        link: usize,
        body: Option<usize>,
        pose: Pose,
    },
    /// Joint `joint` hangs from a link of `body` placed at `pose` in that body's frame.
    Joint {
        joint: usize,
        body: Option<usize>,
        pose: Pose,
    },
}

impl ChainBuilder<'_, '_> {
    /// Visits every link and joint below `base`, depth first in file order (the order in which
    /// inertias are summed). An explicit stack, not recursion: the walk is as deep as the
    /// chain is long, and a thread's stack must not bound that.
    fn walk(&mut self, base: usize) -> Result<(), LoadError> {
        let robot = self.tree.robot;
        let mut stack = std::vec![Step::Link {
            link: base,
            body: None,
            pose: Pose::identity(),
        }];
        while let Some(step) = stack.pop() {
            match step {
                Step::Link { link, body, pose } => {
                    let at = self.tree.lines.links.get(link).cloned().unwrap_or_default();
                    let inertia = self.link_inertia(&robot.links[link], &at)?;
                    if let Some(b) = body {
                        let moved = inertia.transformed(&pose.rotation, &pose.translation);
                        self.bodies[b].body = self.bodies[b].body.added(&moved);
                    }
                    let joints = &self.tree.child_joints[link];
                    stack.extend(joints.iter().rev().map(|&joint| Step::Joint {
                        joint,
                        body,
                        pose,
                    }));
                }
                Step::Joint { joint, body, pose } => {
                    let step = self.cross(joint, body, &pose)?;
                    stack.push(step);
                }
            }
        }
        Ok(())
    }

    /// Crosses joint `ji` (hanging from a link of `body` at `pose`): a new body if it is a
    /// movable joint of the chain, else its child is rigidly part of `body`.
    fn cross(&mut self, ji: usize, body: Option<usize>, pose: &Pose) -> Result<Step, LoadError> {
        let robot = self.tree.robot;
        let j = &robot.joints[ji];
        let child = self.tree.child_of(ji);
        let at = self.tree.lines.joints.get(ji).cloned().unwrap_or_default();
        if let Some(kind) = unsupported_kind(&j.joint_type) {
            return Err(LoadError::UnsupportedJoint {
                joint: j.name.clone(),
                kind,
                line: at.line,
            });
        }
        let origin = pose.then(&pose_of(&j.origin, at.of("origin"), || {
            owner("joint", &j.name)
        })?);
        if self.on_path[ji] && is_movable(&j.joint_type) {
            if let Some(m) = &j.mimic {
                return Err(LoadError::MimicJoint {
                    joint: j.name.clone(),
                    mimics: m.joint.clone(),
                    line: at.of("mimic"),
                });
            }
            let joint = self.joint(j, &at, &origin)?;
            self.bodies.push(joint);
            self.joint_names.push(j.name.clone());
            self.link_names.push(robot.links[child].name.clone());
            Ok(Step::Link {
                link: child,
                body: Some(self.bodies.len() - 1),
                pose: Pose::identity(),
            })
        } else {
            if is_movable(&j.joint_type) {
                // Off the chain: rigid at q = 0, where a joint's motion is the identity.
                self.warnings.push(LoadWarning::LockedJoint {
                    joint: j.name.clone(),
                });
            }
            Ok(Step::Link {
                link: child,
                body,
                pose: origin,
            })
        }
    }

    fn joint(
        &mut self,
        j: &urdf_rs::Joint,
        at: &ElementLines,
        origin: &Pose,
    ) -> Result<Joint<f64>, LoadError> {
        let element = |what: &str| format!("{} {what}", owner("joint", &j.name));
        let axis = finite3(&j.axis.xyz.0, at.of("axis"), || element("<axis xyz>"))?;
        // Scaled by the largest component first: the norm of (1e300, 0, 0) would overflow to
        // infinity (and the axis divide to zero), that of (1e-300, 0, 0) underflow to zero.
        let largest = axis.amax();
        if largest == 0.0 {
            return Err(LoadError::ZeroAxis {
                joint: j.name.clone(),
                line: at.of("axis"),
            });
        }
        let scaled = axis / largest;
        let direction = scaled / scaled.norm();
        let length = largest * scaled.norm();
        if (length - 1.0).abs() > 1e-12 {
            self.warnings.push(LoadWarning::AxisNormalised {
                joint: j.name.clone(),
                length,
            });
        }
        let (kind, continuous) = match j.joint_type {
            urdf_rs::JointType::Prismatic => (JointKind::Prismatic, false),
            urdf_rs::JointType::Continuous => (JointKind::Revolute, true),
            _ => (JointKind::Revolute, false),
        };
        let l = &j.limit;
        for (name, v) in [
            ("lower", l.lower),
            ("upper", l.upper),
            ("effort", l.effort),
            ("velocity", l.velocity),
        ] {
            if v.is_nan() || (name != "lower" && name != "upper" && v.is_infinite()) {
                return Err(LoadError::NonFinite {
                    element: element(&format!("<limit {name}>")),
                    line: Some(at.of("limit")),
                });
            }
        }
        for (limit, value) in [("effort", l.effort), ("velocity", l.velocity)] {
            // `-0` is zero (unknown), not negative.
            if value < 0.0 {
                return Err(LoadError::NegativeLimit {
                    joint: j.name.clone(),
                    limit,
                    value,
                    line: at.of("limit"),
                });
            }
        }
        // A continuous joint has no position limits: the file's (often absent, read as 0) are
        // not used.
        if !continuous && l.lower > l.upper {
            return Err(LoadError::InvertedLimits {
                joint: j.name.clone(),
                lower: l.lower,
                upper: l.upper,
                line: at.of("limit"),
            });
        }
        let mut limits = JointLimits {
            lower: l.lower,
            upper: l.upper,
            velocity: Some(l.velocity),
            effort: Some(l.effort),
        };
        if continuous {
            limits.lower = f64::NEG_INFINITY;
            limits.upper = f64::INFINITY;
        }
        if l.effort == 0.0 {
            limits.effort = None;
            self.warnings.push(LoadWarning::UnknownEffortLimit {
                joint: j.name.clone(),
            });
        }
        if l.velocity == 0.0 {
            limits.velocity = None;
            self.warnings.push(LoadWarning::UnknownVelocityLimit {
                joint: j.name.clone(),
            });
        }
        let mut drive = Drive::default();
        if let Some(d) = &j.dynamics {
            let line = at.of("dynamics");
            // Finite and bounded as every number of the file; a negative coefficient (an
            // identification toolbox's unconstrained estimate) is a warning, not an error:
            // the model cannot use it, and nothing else in the file depends on it.
            let mut coefficient = |value: f64, attribute: &'static str, unit| {
                bounded(value, MAX_URDF_FRICTION, unit, line, || {
                    element(&format!("<dynamics {attribute}>"))
                })?;
                if value < 0.0 {
                    self.warnings.push(LoadWarning::NegativeDynamics {
                        joint: j.name.clone(),
                        attribute,
                        value,
                        line,
                    });
                    return Ok(0.0);
                }
                Ok::<f64, LoadError>(value)
            };
            drive.coulomb = coefficient(d.friction, "friction", "N m")?;
            drive.viscous = coefficient(d.damping, "damping", "N m s/rad")?;
        }
        Ok(Joint {
            kind,
            continuous,
            axis: direction,
            rotation: origin.rotation,
            translation: origin.translation,
            limits,
            drive,
            body: BodyInertia::zero(),
        })
    }

    /// A link's inertia about its own frame origin, checked.
    fn link_inertia(
        &mut self,
        link: &urdf_rs::Link,
        at: &ElementLines,
    ) -> Result<BodyInertia<f64>, LoadError> {
        let inertial = &link.inertial;
        let element = |what: &str| format!("{} {what}", owner("link", &link.name));
        let mass = inertial.mass.value;
        let mass_line = at.of("inertial/mass");
        if !mass.is_finite() {
            return Err(LoadError::NonFinite {
                element: element("<mass value>"),
                line: Some(mass_line),
            });
        }
        if mass < 0.0 {
            return Err(LoadError::NegativeMass {
                link: link.name.clone(),
                mass,
                line: mass_line,
            });
        }
        bounded(mass, MAX_URDF_MASS, "kg", mass_line, || {
            element("<mass value>")
        })?;
        let i = &inertial.inertia;
        let entries = [i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz];
        let names = ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"];
        for (value, name) in entries.iter().zip(names) {
            bounded(
                *value,
                MAX_URDF_INERTIA,
                "kg m²",
                at.of("inertial/inertia"),
                || element(&format!("<inertia {name}>")),
            )?;
        }
        let frame = pose_of(&inertial.origin, at.of("inertial/origin"), || {
            format!("{} <inertial>", owner("link", &link.name))
        })?;
        let local = Matrix3::new(
            i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
        );
        if local != Matrix3::zeros() {
            self.check_inertia(&link.name, &local);
        }
        let about_com = frame.rotation * local * frame.rotation.transpose();
        Ok(BodyInertia::from_com(mass, frame.translation, about_com))
    }

    fn check_inertia(&mut self, link: &str, inertia: &Matrix3<f64>) {
        let mut principal: Vec<f64> = SymmetricEigen::new(*inertia)
            .eigenvalues
            .iter()
            .copied()
            .collect();
        principal.sort_by(f64::total_cmp);
        let moments = [principal[0], principal[1], principal[2]];
        // Round-off in the file's digits and in the eigen solver, relative to the largest moment.
        let tolerance = 1e-9 * moments[2].abs().max(f64::MIN_POSITIVE);
        if moments[0] < -tolerance {
            self.warnings
                .push(LoadWarning::InertiaNotPositiveSemidefinite {
                    link: link.to_string(),
                    principal_moments: moments,
                });
        } else if moments[0] + moments[1] < moments[2] - tolerance {
            self.warnings.push(LoadWarning::InertiaTriangleInequality {
                link: link.to_string(),
                principal_moments: moments,
            });
        }
    }
}
