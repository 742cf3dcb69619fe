//! The immutable model of a serial arm: one joint and one rigid body per degree of freedom, the
//! drive parameters of each joint, and the gravity vector. Algorithms read it and write into a
//! separate [`Workspace`](crate::Workspace).

use nalgebra::{Matrix3, Vector3};

use crate::Real;
use crate::inertia::BodyInertia;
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
    /// The recursions may skip the joint's fixed rotation `R₀`: it is the identity, or a turn
    /// about the joint's own axis that the model's angle offset takes over.
    pub skip_fixed_rotation: bool,
}

impl JointShape {
    /// The shape of `joint`, and its angle offset: `φ` when `R₀` turns about the joint's own
    /// coordinate axis `a` by `φ`, else 0. Then `R₀ Rot(a, q) = Rot(a, q + φ)`, so the joint
    /// turns by `q + φ` with no fixed rotation left. URDFs write such joints often (the UR
    /// arms' shoulder and wrist: `rpy="0 π/2 0"` on a `y` axis), and the recursions then save
    /// a full 3×3 rotation per vector.
    fn of<T: Real>(joint: &Joint<T>) -> (Self, T) {
        let axis_kind = AxisKind::of(&joint.axis);
        let identity = joint.rotation == Matrix3::identity();
        let offset = match joint.kind {
            JointKind::Revolute if !identity => turn_about_axis(&joint.rotation, axis_kind),
            _ => None,
        };
        let shape = Self {
            axis_kind,
            skip_fixed_rotation: identity || offset.is_some(),
        };
        (shape, offset.unwrap_or(T::zero()))
    }

    /// Shapes and angle offsets of a chain.
    fn of_chain<T: Real, const N: usize>(joints: &[Joint<T>; N]) -> ([Self; N], [T; N]) {
        let mut shapes = [Self {
            axis_kind: AxisKind::General,
            skip_fixed_rotation: false,
        }; N];
        let mut offsets = [T::zero(); N];
        for i in 0..N {
            (shapes[i], offsets[i]) = Self::of(&joints[i]);
        }
        (shapes, offsets)
    }
}

/// The angle `φ` with `r = Rot(axis, φ)` for a coordinate axis, when `r` is that rotation to
/// within rounding (4ε per entry, absolute: an `rpy` of a single angle about the axis gives
/// it exactly, other rotations miss by far more). The folded joint then differs from
/// `R₀ Rot(a, q)` by the rounding of `q + φ`, half an ulp of `q`: nothing in `f64`; in `f32`
/// about 2e-4 rad on a continuous joint wound up to 5000 rad, where `q` itself is only known
/// to that.
fn turn_about_axis<T: Real>(r: &Matrix3<T>, kind: AxisKind) -> Option<T> {
    // The plane (i, j) the turn acts in: vᵢ ← c vᵢ − s vⱼ, vⱼ ← s vᵢ + c vⱼ.
    let (i, j, axis) = match kind {
        AxisKind::X => (1, 2, Vector3::x()),
        AxisKind::Y => (2, 0, Vector3::y()),
        AxisKind::Z => (0, 1, Vector3::z()),
        AxisKind::General => return None,
    };
    // Read (cos φ, sin φ) off r and check that r is the turn they make (no sine or cosine is
    // evaluated: this runs at init on the firmware, whose stack is measured).
    let (c, s) = (r[(i, i)], r[(j, i)]);
    let turn = crate::spatial::axis_rotation(kind, &axis, s, c);
    let tolerance = T::lit(4.0) * T::machine_epsilon();
    let close = r
        .iter()
        .zip(turn.iter())
        .all(|(a, b)| (*a - *b).abs() <= tolerance)
        && (c * c + s * s - T::one()).abs() <= tolerance;
    close.then(|| s.atan2(c))
}

/// The largest gravity magnitude a model takes [m/s²]: about 100 g, above any surface gravity
/// in the solar system (the Sun's is 274 m/s²) and any test rig an arm is run in, so a larger
/// value is a unit or input mistake; with it, gravity terms stay far from overflow.
pub const MAX_GRAVITY: f64 = 1e3;

/// The largest magnitude of a body or drive parameter (mass [kg], first moment [kg m],
/// inertia [kg m²], armature [kg m²], Coulomb [N m] and viscous [N m s/rad] friction): a
/// million times the links of the largest industrial arms (10³ kg, 10³ kg m²), so only unit
/// mistakes and garbage exceed it, and products with any plausible velocity and acceleration
/// stay far from floating-point overflow (in `f32` too).
pub const MAX_PARAMETER: f64 = 1e9;

/// The largest joint-origin offset [m] a model takes (1000 km): a larger one is garbage, and
/// its products with velocities squared overflow sooner.
pub const MAX_OFFSET: f64 = 1e6;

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
    /// The gravity vector is longer than [`MAX_GRAVITY`].
    GravityOutOfRange {
        /// Its length [m/s²].
        magnitude: f64,
    },
    /// A finite value of joint `joint` is larger in magnitude than its bound
    /// ([`MAX_PARAMETER`] for body and drive parameters, [`MAX_OFFSET`] for the origin).
    OutOfRange {
        /// Index of the joint (0-based).
        joint: usize,
        /// Which value.
        what: &'static str,
        /// The value.
        value: f64,
        /// The largest magnitude allowed.
        bound: f64,
    },
}

impl ModelError {
    /// The index of the joint the error is about; `None` for the gravity vector.
    pub fn joint(&self) -> Option<usize> {
        match *self {
            ModelError::AxisNotUnit { joint }
            | ModelError::NonFinite { joint, .. }
            | ModelError::NegativeMass { joint }
            | ModelError::NegativeDrive { joint }
            | ModelError::OutOfRange { joint, .. } => Some(joint),
            ModelError::NonFiniteGravity | ModelError::GravityOutOfRange { .. } => None,
        }
    }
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
            ModelError::GravityOutOfRange { magnitude } => write!(
                f,
                "gravity of magnitude {magnitude:e} m/s² is beyond the bound of {MAX_GRAVITY:e} m/s² (about 100 g): expected a physical gravity vector in m/s²"
            ),
            ModelError::OutOfRange {
                joint,
                what,
                value,
                bound,
            } => write!(
                f,
                "joint {joint}: {what} is {value:e}, beyond the bound of ±{bound:e} (SI units): expected the values of a physical arm"
            ),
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
    /// Added to each joint coordinate before its sine and cosine (see `JointShape::of`), in
    /// one array so that all angles load together.
    angle_offsets: [T; N],
    /// Per joint, a constant torque the drive adds [N m] (a torque sensor's or current
    /// sensor's offset, a spring's torque at rest), zero unless set: identified as the
    /// `off1 … offn` columns, it must reach inverse dynamics, the simulator and the
    /// controllers' feedforward like friction does ([`crate::friction_torque`] carries it).
    torque_offsets: [T; N],
    gravity: Vector3<T>,
}

/// Checks a gravity vector: finite and within [`MAX_GRAVITY`].
fn check_gravity<T: Real>(gravity: &Vector3<T>) -> Result<(), ModelError> {
    if !gravity.iter().all(|g| g.is_finite()) {
        return Err(ModelError::NonFiniteGravity);
    }
    // Scaled by the largest entry, so that the squares cannot overflow and the error reports
    // the true length of any finite vector.
    let largest = gravity.iter().fold(T::zero(), |m, g| m.max(g.abs()));
    let magnitude = if largest == T::zero() {
        0.0
    } else {
        (largest * gravity.map(|g| g / largest).norm()).to_f64()
    };
    if magnitude > MAX_GRAVITY {
        return Err(ModelError::GravityOutOfRange { magnitude });
    }
    Ok(())
}

/// The first of `values` beyond `bound` in magnitude, as an error of joint `joint`.
fn check_bound<T: Real>(
    joint: usize,
    what: &'static str,
    values: impl IntoIterator<Item = T>,
    bound: f64,
) -> Result<(), ModelError> {
    match values.into_iter().find(|x| x.to_f64().abs() > bound) {
        Some(x) => Err(ModelError::OutOfRange {
            joint,
            what,
            value: x.to_f64(),
            bound,
        }),
        None => Ok(()),
    }
}

impl<T: Real, const N: usize> Model<T, N> {
    /// Builds a model from its joints (base to tip) and the gravity vector in the base frame
    /// [m/s²], checking that every value is usable: finite, masses and drive parameters not
    /// negative, and within the bounds [`MAX_GRAVITY`], [`MAX_PARAMETER`] and [`MAX_OFFSET`].
    pub fn new(joints: [Joint<T>; N], gravity: Vector3<T>) -> Result<Self, ModelError> {
        check_gravity(&gravity)?;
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
            check_bound(
                i,
                "the joint origin",
                j.translation.iter().copied(),
                MAX_OFFSET,
            )?;
            check_bound(i, "the body mass", [b.mass], MAX_PARAMETER)?;
            check_bound(
                i,
                "the body's first moment of mass",
                b.first_moment.iter().copied(),
                MAX_PARAMETER,
            )?;
            check_bound(
                i,
                "the body's inertia",
                b.inertia.iter().copied(),
                MAX_PARAMETER,
            )?;
            check_bound(
                i,
                "the drive's armature or friction",
                [d.armature, d.coulomb, d.viscous],
                MAX_PARAMETER,
            )?;
            if j.limits.lower.is_nan_value() || j.limits.upper.is_nan_value() {
                return Err(ModelError::NonFinite {
                    joint: i,
                    what: "the position limits",
                });
            }
        }
        let (shapes, angle_offsets) = JointShape::of_chain(&joints);
        Ok(Self {
            shapes,
            angle_offsets,
            torque_offsets: [T::zero(); N],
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

    /// See [`JointShape::of`].
    pub(crate) fn angle_offsets(&self) -> &[T; N] {
        &self.angle_offsets
    }

    /// Gravity in the base frame [m/s²]; zero for a space robot.
    pub fn gravity(&self) -> &Vector3<T> {
        &self.gravity
    }

    /// Replaces the gravity vector (zero gives the space-mode model).
    pub fn set_gravity(&mut self, gravity: Vector3<T>) -> Result<(), ModelError> {
        check_gravity(&gravity)?;
        self.gravity = gravity;
        Ok(())
    }

    /// The same model with gravity zero (the space-mode model).
    pub fn without_gravity(&self) -> Self {
        let mut m = self.clone();
        m.gravity = Vector3::zeros();
        m
    }

    /// Per joint, the constant torque offset of the drive [N m] (zero unless set).
    pub fn torque_offsets(&self) -> &[T; N] {
        &self.torque_offsets
    }

    /// Sets the per-joint constant torque offsets [N m]: finite and within
    /// [`MAX_PARAMETER`]. On an error the model is unchanged.
    pub fn set_torque_offsets(&mut self, offsets: &[T; N]) -> Result<(), ModelError> {
        for (i, o) in offsets.iter().enumerate() {
            if !o.is_finite() {
                return Err(ModelError::NonFinite {
                    joint: i,
                    what: "the drive's torque offset",
                });
            }
            check_bound(i, "the drive's torque offset", [*o], MAX_PARAMETER)?;
        }
        self.torque_offsets = *offsets;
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
        // Re-derive the shapes and angle offsets in the new type; the axis classification (or
        // whether a fixed rotation folds) may only change when a value rounds onto an axis or
        // a turn, and either outcome is correct.
        let (shapes, angle_offsets) = JointShape::of_chain(&joints);
        Model {
            shapes,
            angle_offsets,
            torque_offsets: self.torque_offsets.map(c),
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spatial::rpy_to_rotation;
    use crate::{Workspace, body_poses};

    fn revolute(axis: Vector3<f64>, rotation: Matrix3<f64>) -> Joint<f64> {
        Joint {
            kind: JointKind::Revolute,
            continuous: false,
            axis,
            rotation,
            translation: Vector3::new(0.1, -0.2, 0.3),
            limits: JointLimits::default(),
            drive: Drive {
                armature: 0.0,
                coulomb: 0.0,
                viscous: 0.0,
            },
            body: BodyInertia::from_com(2.0, Vector3::new(0.05, 0.0, 0.1), Matrix3::identity()),
        }
    }

    #[test]
    fn a_fixed_turn_about_the_joint_axis_becomes_an_angle_offset() {
        let (folded, offset) =
            JointShape::of(&revolute(Vector3::y(), rpy_to_rotation(0.0, 0.7, 0.0)));
        assert!(folded.skip_fixed_rotation);
        assert!((offset - 0.7).abs() < 1e-15, "{offset}");
        // A rotation about another axis stays a fixed rotation.
        let (kept, offset) =
            JointShape::of(&revolute(Vector3::y(), rpy_to_rotation(0.3, 0.0, 0.0)));
        assert!(!kept.skip_fixed_rotation);
        assert_eq!(offset, 0.0);
        // So does one about the axis combined with a small tilt (well above rounding).
        let (tilted, _) = JointShape::of(&revolute(Vector3::z(), rpy_to_rotation(1e-9, 0.0, 2.0)));
        assert!(!tilted.skip_fixed_rotation);
    }

    #[test]
    fn folded_joints_place_their_bodies_as_the_fixed_rotation_would() {
        let r0 = rpy_to_rotation(0.0, core::f64::consts::FRAC_PI_2, 0.0);
        let r1 = rpy_to_rotation(0.0, 0.0, -2.5);
        let model = Model::new(
            [revolute(Vector3::y(), r0), revolute(Vector3::z(), r1)],
            Vector3::zeros(),
        )
        .unwrap();
        assert!(model.shape(0).skip_fixed_rotation && model.shape(1).skip_fixed_rotation);
        let mut ws = Workspace::new();
        for q in [[0.0, 0.0], [0.4, -1.3], [-3.0, 2.9]] {
            let poses = body_poses(&model, &mut ws, &nalgebra::SVector::from(q));
            let turn = |axis: Vector3<f64>, angle: f64| {
                nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_unchecked(axis), angle)
                    .into_inner()
            };
            let expected0 = r0 * turn(Vector3::y(), q[0]);
            let expected1 = expected0 * r1 * turn(Vector3::z(), q[1]);
            assert!((poses[0].0 - expected0).abs().max() < 1e-15, "q = {q:?}");
            assert!((poses[1].0 - expected1).abs().max() < 1e-15, "q = {q:?}");
        }
    }
}
