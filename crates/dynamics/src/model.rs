//! The immutable model of a serial arm: one joint and one rigid body per degree of freedom, the
//! drive parameters of each joint, and the gravity vector. Algorithms read it and write into a
//! separate [`Workspace`](crate::Workspace).

use nalgebra::{Matrix3, Vector3};

use crate::Real;
use crate::inertia::BodyInertia;
use crate::parameters::Parameters;
use crate::spatial::AxisKind;

/// How a joint moves its child body.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis; `continuous` URDF joints are revolute joints without position
    /// limits (one coordinate, the angle, not cos/sin).
    Revolute,
    /// Translation along the axis.
    Prismatic,
}

/// Limits of one joint. `None` (or infinite position bounds) means the URDF gave no limit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLimits<T: Real> {
    /// Lower position bound [rad or m]; `-∞` for a continuous joint.
    pub lower: T,
    /// Upper position bound [rad or m]; `+∞` for a continuous joint.
    pub upper: T,
    /// Velocity limit [rad/s or m/s], if known.
    pub velocity: Option<T>,
    /// Effort limit [N m or N], if known (a URDF `effort="0"` means unknown).
    pub effort: Option<T>,
}

impl<T: Real> Default for JointLimits<T> {
    fn default() -> Self {
        let inf = T::lit(f64::INFINITY);
        Self {
            lower: -inf,
            upper: inf,
            velocity: None,
            effort: None,
        }
    }
}

/// The drive of one joint: what the rotor and gearbox add to the rigid-body dynamics.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Drive<T: Real> {
    /// Armature `Ia`: rotor inertia reflected to the joint [kg m²], on the diagonal of M.
    pub armature: T,
    /// Coulomb friction `fc` [N m]: torque `fc·sign(q̇)` with `sign(0) = 0`.
    pub coulomb: T,
    /// Viscous friction `fv` [N m s/rad]: torque `fv·q̇`.
    pub viscous: T,
}

/// One joint and the body it carries.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Joint<T: Real> {
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// `true` for a URDF `continuous` joint (revolute, unbounded).
    pub continuous: bool,
    /// Unit axis, in the joint frame (which is also the child body's frame).
    pub axis: Vector3<T>,
    /// Orientation of the joint frame at `q = 0` in the parent body's frame.
    pub rotation: Matrix3<T>,
    /// Origin of the joint frame in the parent body's frame.
    pub translation: Vector3<T>,
    /// Position, velocity and effort limits.
    pub limits: JointLimits<T>,
    /// Armature and friction.
    pub drive: Drive<T>,
    /// The child body's inertia, in the joint frame, about its origin (merged fixed links
    /// included).
    pub body: BodyInertia<T>,
}

/// Per-joint data derived once from a [`Joint`] so the recursions can take shortcuts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct JointShape {
    pub axis_kind: AxisKind,
    pub rotation_is_identity: bool,
}

impl JointShape {
    fn of<T: Real>(joint: &Joint<T>) -> Self {
        Self {
            axis_kind: AxisKind::of(&joint.axis),
            rotation_is_identity: joint.rotation == Matrix3::identity(),
        }
    }
}

/// Why a set of joints does not make a model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ModelError {
    /// Joint `joint`'s axis is not a finite vector of unit length.
    AxisNotUnit {
        /// Index of the joint (0-based).
        joint: usize,
    },
    /// A value of joint `joint` (its origin, limits, drive or body) is NaN or infinite where a
    /// finite number is needed.
    NonFinite {
        /// Index of the joint (0-based).
        joint: usize,
        /// Which value.
        what: &'static str,
    },
    /// Body `joint` has a negative mass.
    NegativeMass {
        /// Index of the joint carrying the body (0-based).
        joint: usize,
    },
    /// Armature or friction of joint `joint` is negative.
    NegativeDrive {
        /// Index of the joint (0-based).
        joint: usize,
    },
    /// The gravity vector is not finite.
    NonFiniteGravity,
}

impl core::fmt::Display for ModelError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            ModelError::AxisNotUnit { joint } => {
                write!(f, "joint {joint}: axis must be a finite unit vector")
            }
            ModelError::NonFinite { joint, what } => {
                write!(f, "joint {joint}: {what} must be finite")
            }
            ModelError::NegativeMass { joint } => {
                write!(f, "body of joint {joint}: mass must be >= 0")
            }
            ModelError::NegativeDrive { joint } => write!(
                f,
                "joint {joint}: armature, Coulomb and viscous friction must be >= 0"
            ),
            ModelError::NonFiniteGravity => write!(f, "gravity must be a finite 3-vector"),
        }
    }
}

/// So `?` carries it into `Box<dyn Error>` and error-chaining libraries (`core::error`: no
/// std needed).
impl core::error::Error for ModelError {}

/// A serial arm with `N` movable joints, in scalar `T`. Immutable once built except through
/// the setters, which keep its derived data consistent.
#[derive(Clone, Debug, PartialEq)]
pub struct Model<T: Real, const N: usize> {
    joints: [Joint<T>; N],
    shapes: [JointShape; N],
    gravity: Vector3<T>,
}

impl<T: Real, const N: usize> Model<T, N> {
    /// Builds a model from its joints (base to tip) and the gravity vector in the base frame
    /// [m/s²], checking that every value is usable.
    pub fn new(joints: [Joint<T>; N], gravity: Vector3<T>) -> Result<Self, ModelError> {
        if !gravity.iter().all(|g| g.is_finite()) {
            return Err(ModelError::NonFiniteGravity);
        }
        let tolerance = T::lit(1e3) * T::machine_epsilon();
        for (i, j) in joints.iter().enumerate() {
            let norm = j.axis.norm();
            if !norm.is_finite() || (norm - T::one()).abs() > tolerance {
                return Err(ModelError::AxisNotUnit { joint: i });
            }
            let finite = |it: &mut dyn Iterator<Item = T>| {
                let mut ok = true;
                for x in it {
                    ok &= x.is_finite();
                }
                ok
            };
            if !finite(
                &mut j
                    .rotation
                    .iter()
                    .copied()
                    .chain(j.translation.iter().copied()),
            ) {
                return Err(ModelError::NonFinite {
                    joint: i,
                    what: "the joint origin",
                });
            }
            let b = &j.body;
            if !finite(
                &mut core::iter::once(b.mass)
                    .chain(b.first_moment.iter().copied())
                    .chain(b.inertia.iter().copied()),
            ) {
                return Err(ModelError::NonFinite {
                    joint: i,
                    what: "the body inertia",
                });
            }
            if b.mass < T::zero() {
                return Err(ModelError::NegativeMass { joint: i });
            }
            let d = &j.drive;
            if !finite(&mut [d.armature, d.coulomb, d.viscous].into_iter()) {
                return Err(ModelError::NonFinite {
                    joint: i,
                    what: "the drive parameters",
                });
            }
            if d.armature < T::zero() || d.coulomb < T::zero() || d.viscous < T::zero() {
                return Err(ModelError::NegativeDrive { joint: i });
            }
            if j.limits.lower.is_nan_value() || j.limits.upper.is_nan_value() {
                return Err(ModelError::NonFinite {
                    joint: i,
                    what: "the position limits",
                });
            }
        }
        Ok(Self {
            shapes: core::array::from_fn(|i| JointShape::of(&joints[i])),
            joints,
            gravity,
        })
    }

    /// The number of movable joints.
    pub const fn dof(&self) -> usize {
        N
    }

    /// The joints, base to tip.
    pub fn joints(&self) -> &[Joint<T>; N] {
        &self.joints
    }

    /// Joint `i` (0-based).
    pub fn joint(&self, i: usize) -> &Joint<T> {
        &self.joints[i]
    }

    pub(crate) fn shape(&self, i: usize) -> &JointShape {
        &self.shapes[i]
    }

    /// Gravity in the base frame [m/s²]; zero for a space robot.
    pub fn gravity(&self) -> &Vector3<T> {
        &self.gravity
    }

    /// Replaces the gravity vector (zero gives the space-mode model).
    pub fn set_gravity(&mut self, gravity: Vector3<T>) -> Result<(), ModelError> {
        if !gravity.iter().all(|g| g.is_finite()) {
            return Err(ModelError::NonFiniteGravity);
        }
        self.gravity = gravity;
        Ok(())
    }

    /// The same model with gravity zero (the space-mode model).
    pub fn without_gravity(&self) -> Self {
        let mut m = self.clone();
        m.gravity = Vector3::zeros();
        m
    }

    /// The 13-per-link parameter vector `m, mx, my, mz, Ixx, Ixy, Ixz, Iyy, Iyz, Izz, Ia, fc,
    /// fv` of every body.
    pub fn parameters(&self) -> Parameters<T, N> {
        Parameters::from_model(self)
    }

    /// Writes a parameter vector back into the model. Any real parameter vector is accepted,
    /// physically consistent or not (identification needs both), but it must be finite and
    /// its masses, armatures and friction coefficients must not be negative.
    pub fn set_parameters(&mut self, p: &Parameters<T, N>) -> Result<(), ModelError> {
        let mut joints = self.joints;
        for (i, j) in joints.iter_mut().enumerate() {
            let (body, drive) = p.link(i);
            j.body = body;
            j.drive = drive;
        }
        *self = Self::new(joints, self.gravity)?;
        Ok(())
    }

    /// The model in another scalar type (e.g. `f32` for a Cortex-M4F).
    pub fn cast<U: Real>(&self) -> Model<U, N> {
        let c = |x: T| U::lit(x.to_f64());
        let joints = core::array::from_fn(|i| {
            let j = &self.joints[i];
            Joint {
                kind: j.kind,
                continuous: j.continuous,
                axis: j.axis.map(c),
                rotation: j.rotation.map(c),
                translation: j.translation.map(c),
                limits: JointLimits {
                    lower: c(j.limits.lower),
                    upper: c(j.limits.upper),
                    velocity: j.limits.velocity.map(c),
                    effort: j.limits.effort.map(c),
                },
                drive: Drive {
                    armature: c(j.drive.armature),
                    coulomb: c(j.drive.coulomb),
                    viscous: c(j.drive.viscous),
                },
                body: j.body.cast(),
            }
        });
        // Re-derive the shapes in the new type; the axis classification may only change when
        // a non-axis-aligned unit vector rounds onto an axis, which is still correct.
        Model {
            shapes: core::array::from_fn(|i| JointShape::of(&joints[i])),
            joints,
            gravity: self.gravity.map(c),
        }
    }
}

impl<T: Real, const N: usize> core::fmt::Display for Model<T, N> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let g = self.gravity;
        writeln!(
            f,
            "serial arm, {N} joints, gravity [{:.4}, {:.4}, {:.4}] m/s²",
            g.x.to_f64(),
            g.y.to_f64(),
            g.z.to_f64()
        )?;
        for (i, j) in self.joints.iter().enumerate() {
            let kind = match (j.kind, j.continuous) {
                (JointKind::Revolute, false) => "revolute",
                (JointKind::Revolute, true) => "continuous",
                (JointKind::Prismatic, _) => "prismatic",
            };
            let c = j.body.com();
            writeln!(
                f,
                "  joint {}: {kind:<10} axis [{:+.3}, {:+.3}, {:+.3}]  mass {:>9.4} kg  com [{:+.4}, {:+.4}, {:+.4}] m  Ia {:.4}  fc {:.4}  fv {:.4}",
                i + 1,
                j.axis.x.to_f64(),
                j.axis.y.to_f64(),
                j.axis.z.to_f64(),
                j.body.mass.to_f64(),
                c.x.to_f64(),
                c.y.to_f64(),
                c.z.to_f64(),
                j.drive.armature.to_f64(),
                j.drive.coulomb.to_f64(),
                j.drive.viscous.to_f64()
            )?;
        }
        Ok(())
    }
}
