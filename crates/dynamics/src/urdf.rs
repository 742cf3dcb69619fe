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
use crate::load_error::{LoadError, LoadWarning};
use crate::model::{Drive, Joint, JointKind, JointLimits, Model};
use crate::spatial::rpy_to_rotation;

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

impl RobotDescription {
    /// Reads a URDF file.
    pub fn from_urdf_file(
        path: impl AsRef<std::path::Path>,
        selection: &ChainSelection<'_>,
    ) -> Result<Self, LoadError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| LoadError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_urdf_str(&text, selection)
    }

    /// Reads URDF text.
    pub fn from_urdf_str(text: &str, selection: &ChainSelection<'_>) -> Result<Self, LoadError> {
        check_root_is_robot(text)?;
        let robot = urdf_rs::read_from_string(text).map_err(|e| LoadError::NotUrdf {
            message: e.to_string(),
        })?;
        Tree::new(&robot)?.chain(&robot, selection)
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
        let model =
            Model::new(joints, Vector3::from(self.gravity)).map_err(|e| LoadError::NonFinite {
                element: e.to_string(),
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

/// urdf-rs reads any XML root as a robot; a URDF's root element must be `<robot>`.
fn check_root_is_robot(text: &str) -> Result<(), LoadError> {
    let mut rest = text.trim_start_matches('\u{feff}').trim_start();
    // Skip the XML declaration, processing instructions, comments and a doctype.
    loop {
        let skip = if rest.starts_with("<?") {
            rest.find("?>").map(|e| e + 2)
        } else if rest.starts_with("<!--") {
            rest.find("-->").map(|e| e + 3)
        } else if rest.starts_with("<!") {
            rest.find('>').map(|e| e + 1)
        } else {
            break;
        };
        match skip {
            Some(n) => rest = rest[n..].trim_start(),
            None => break,
        }
    }
    let root_is_robot = rest
        .strip_prefix("<robot")
        .and_then(|r| r.chars().next())
        .is_some_and(|c| c.is_whitespace() || c == '>' || c == '/');
    if root_is_robot {
        Ok(())
    } else {
        let found: String = rest.chars().take(40).collect();
        Err(LoadError::NotUrdf {
            message: format!("the root element must be <robot>, found {found:?}"),
        })
    }
}

/// The URDF's links and joints as a tree, by index.
struct Tree<'r> {
    robot: &'r urdf_rs::Robot,
    link_index: HashMap<&'r str, usize>,
    /// The joint whose child each link is.
    parent_joint: Vec<Option<usize>>,
    /// The joints whose parent each link is.
    child_joints: Vec<Vec<usize>>,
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

fn finite3(v: &[f64; 3], element: impl Fn() -> String) -> Result<Vector3<f64>, LoadError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(Vector3::new(v[0], v[1], v[2]))
    } else {
        Err(LoadError::NonFinite { element: element() })
    }
}

fn pose_of(p: &urdf_rs::Pose, element: impl Fn() -> String + Copy) -> Result<Pose, LoadError> {
    let xyz = finite3(&p.xyz.0, || format!("{} <origin xyz>", element()))?;
    let rpy = finite3(&p.rpy.0, || format!("{} <origin rpy>", element()))?;
    Ok(Pose {
        rotation: rpy_to_rotation(rpy.x, rpy.y, rpy.z),
        translation: xyz,
    })
}

impl<'r> Tree<'r> {
    fn new(robot: &'r urdf_rs::Robot) -> Result<Self, LoadError> {
        let mut link_index = HashMap::new();
        for (i, l) in robot.links.iter().enumerate() {
            if link_index.insert(l.name.as_str(), i).is_some() {
                return Err(LoadError::NotATree {
                    message: format!("link {:?} is defined twice", l.name),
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
            let find = |name: &str, role: &str| {
                link_index
                    .get(name)
                    .copied()
                    .ok_or_else(|| LoadError::NotATree {
                        message: format!(
                            "joint {:?} names {role} link {name:?}, which is not defined",
                            j.name
                        ),
                    })
            };
            let parent = find(&j.parent.link, "parent")?;
            let child = find(&j.child.link, "child")?;
            if let Some(other) = parent_joint[child] {
                let other: &urdf_rs::Joint = &robot.joints[other];
                return Err(LoadError::NotATree {
                    message: format!(
                        "link {:?} is the child of both joint {:?} and joint {:?}",
                        j.child.link, other.name, j.name
                    ),
                });
            }
            parent_joint[child] = Some(ji);
            child_joints[parent].push(ji);
        }
        let roots: Vec<usize> = (0..n).filter(|&i| parent_joint[i].is_none()).collect();
        if roots.len() != 1 {
            let names: Vec<&str> = roots
                .iter()
                .map(|&i| robot.links[i].name.as_str())
                .collect();
            return Err(LoadError::NotATree {
                message: format!("expected exactly one root link, found {names:?}"),
            });
        }
        let root = roots[0];
        // Every link must hang below the root (no cycles).
        let mut seen = std::vec![false; n];
        let mut stack = std::vec![root];
        while let Some(l) = stack.pop() {
            seen[l] = true;
            for &j in &child_joints[l] {
                stack.push(link_index[robot.joints[j].child.link.as_str()]);
            }
        }
        if let Some(i) = seen.iter().position(|s| !s) {
            return Err(LoadError::NotATree {
                message: format!(
                    "link {:?} is not connected to the root (a cycle?)",
                    robot.links[i].name
                ),
            });
        }
        Ok(Self {
            robot,
            link_index,
            parent_joint,
            child_joints,
            root,
        })
    }

    fn child_of(&self, joint: usize) -> usize {
        self.link_index[self.robot.joints[joint].child.link.as_str()]
    }

    fn parent_of(&self, joint: usize) -> usize {
        self.link_index[self.robot.joints[joint].parent.link.as_str()]
    }

    /// Does anything below `link` move?
    fn has_motion(&self, link: usize) -> bool {
        self.child_joints[link]
            .iter()
            .any(|&j| self.branch_moves(j))
    }

    fn branch_moves(&self, joint: usize) -> bool {
        is_movable(&self.robot.joints[joint].joint_type) || self.has_motion(self.child_of(joint))
    }

    /// The links where moving chains end, below `link`.
    fn motion_leaves(&self, link: usize, out: &mut Vec<String>) {
        let moving: Vec<usize> = self.child_joints[link]
            .iter()
            .copied()
            .filter(|&j| self.branch_moves(j))
            .collect();
        if moving.is_empty() {
            out.push(self.robot.links[link].name.clone());
        }
        for j in moving {
            self.motion_leaves(self.child_of(j), out);
        }
    }

    fn default_tip(&self, base: usize) -> Result<usize, LoadError> {
        let mut link = base;
        loop {
            let moving: Vec<usize> = self.child_joints[link]
                .iter()
                .copied()
                .filter(|&j| self.branch_moves(j))
                .collect();
            match moving.as_slice() {
                [] => return Ok(link),
                [j] => link = self.child_of(*j),
                _ => {
                    let mut candidates = Vec::new();
                    self.motion_leaves(link, &mut candidates);
                    return Err(LoadError::AmbiguousTip {
                        branch_link: self.robot.links[link].name.clone(),
                        candidates,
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
        builder.visit(base, None, Pose::identity())?;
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

impl ChainBuilder<'_, '_> {
    /// `link` belongs to `body` and sits at `pose` in that body's frame.
    fn visit(&mut self, link: usize, body: Option<usize>, pose: Pose) -> Result<(), LoadError> {
        let robot = self.tree.robot;
        let inertia = self.link_inertia(&robot.links[link])?;
        if let Some(b) = body {
            let moved = inertia.transformed(&pose.rotation, &pose.translation);
            self.bodies[b].body = self.bodies[b].body.added(&moved);
        }
        for &ji in &self.tree.child_joints[link] {
            let j = &robot.joints[ji];
            let child = self.tree.child_of(ji);
            if let Some(kind) = unsupported_kind(&j.joint_type) {
                return Err(LoadError::UnsupportedJoint {
                    joint: j.name.clone(),
                    kind,
                });
            }
            let origin = pose.then(&pose_of(&j.origin, || format!("joint {:?}", j.name))?);
            if self.on_path[ji] && is_movable(&j.joint_type) {
                if let Some(m) = &j.mimic {
                    return Err(LoadError::MimicJoint {
                        joint: j.name.clone(),
                        mimics: m.joint.clone(),
                    });
                }
                let joint = self.joint(j, &origin)?;
                self.bodies.push(joint);
                self.joint_names.push(j.name.clone());
                self.link_names.push(robot.links[child].name.clone());
                self.visit(child, Some(self.bodies.len() - 1), Pose::identity())?;
            } else {
                if is_movable(&j.joint_type) {
                    // Off the chain: rigid at q = 0, where a joint's motion is the identity.
                    self.warnings.push(LoadWarning::LockedJoint {
                        joint: j.name.clone(),
                    });
                }
                self.visit(child, body, origin)?;
            }
        }
        Ok(())
    }

    fn joint(&mut self, j: &urdf_rs::Joint, origin: &Pose) -> Result<Joint<f64>, LoadError> {
        let element = |what: &str| format!("joint {:?} {what}", j.name);
        let axis = finite3(&j.axis.xyz.0, || element("<axis xyz>"))?;
        let length = axis.norm();
        if length == 0.0 {
            return Err(LoadError::ZeroAxis {
                joint: j.name.clone(),
            });
        }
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
                });
            }
        }
        let mut limits = JointLimits {
            lower: l.lower,
            upper: l.upper,
            velocity: Some(l.velocity.abs()),
            effort: Some(l.effort.abs()),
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
            if !d.friction.is_finite() || !d.damping.is_finite() {
                return Err(LoadError::NonFinite {
                    element: element("<dynamics>"),
                });
            }
            if d.friction < 0.0 || d.damping < 0.0 {
                return Err(LoadError::NegativeFriction {
                    joint: j.name.clone(),
                });
            }
            drive.coulomb = d.friction;
            drive.viscous = d.damping;
        }
        Ok(Joint {
            kind,
            continuous,
            axis: axis / length,
            rotation: origin.rotation,
            translation: origin.translation,
            limits,
            drive,
            body: BodyInertia::zero(),
        })
    }

    /// A link's inertia about its own frame origin, checked.
    fn link_inertia(&mut self, link: &urdf_rs::Link) -> Result<BodyInertia<f64>, LoadError> {
        let inertial = &link.inertial;
        let element = |what: &str| format!("link {:?} {what}", link.name);
        let mass = inertial.mass.value;
        if !mass.is_finite() {
            return Err(LoadError::NonFinite {
                element: element("<mass value>"),
            });
        }
        if mass < 0.0 {
            return Err(LoadError::NegativeMass {
                link: link.name.clone(),
                mass,
            });
        }
        let i = &inertial.inertia;
        let entries = [i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz];
        if let Some(k) = entries.iter().position(|x| !x.is_finite()) {
            let names = ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"];
            return Err(LoadError::NonFinite {
                element: element(&format!("<inertia {}>", names[k])),
            });
        }
        let frame = pose_of(&inertial.origin, || {
            format!("link {:?} <inertial>", link.name)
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
