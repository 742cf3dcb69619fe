//! The inertia of one rigid body, in the form that makes the dynamics linear in it: mass, first
//! moment `h = m·c` and the rotational inertia about the body frame's origin (not the centre of
//! mass).

use nalgebra::{Matrix3, Vector3};

use crate::Real;
use crate::joint_rotation::JointRotation;
use crate::spatial::{rotate, rotate_symmetric, skew, symmetric};

/// A rigid body's inertial parameters, expressed in (and about the origin of) some frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyInertia<T: Real> {
    /// Mass `m` [kg].
    pub mass: T,
    /// First moment of mass `h = m·c` [kg m], `c` the centre of mass in this frame.
    pub first_moment: Vector3<T>,
    /// Rotational inertia about this frame's origin [kg m²], symmetric.
    pub inertia: Matrix3<T>,
}

impl<T: Real> Default for BodyInertia<T> {
    fn default() -> Self {
        Self::zero()
    }
}

impl<T: Real> BodyInertia<T> {
    /// No mass at all (a frame-only link).
    pub fn zero() -> Self {
        Self {
            mass: T::zero(),
            first_moment: Vector3::zeros(),
            inertia: Matrix3::zeros(),
        }
    }

    /// From the URDF form: mass, centre of mass `com` and rotational inertia `inertia_com` about
    /// the centre of mass, both already expressed in this frame's axes.
    pub fn from_com(mass: T, com: Vector3<T>, inertia_com: Matrix3<T>) -> Self {
        // Parallel-axis theorem: I_o = I_c + m (|c|² 1 − c cᵀ) = I_c − m [c×]².
        let sc = skew(&com);
        Self {
            mass,
            first_moment: com * mass,
            inertia: inertia_com - sc * sc * mass,
        }
    }

    /// The centre of mass (the origin when the mass is zero).
    pub fn com(&self) -> Vector3<T> {
        if self.mass > T::zero() {
            self.first_moment / self.mass
        } else {
            Vector3::zeros()
        }
    }

    /// Rotational inertia about the centre of mass.
    pub fn inertia_about_com(&self) -> Matrix3<T> {
        if self.mass > T::zero() {
            let sc = skew(&self.com());
            self.inertia + sc * sc * self.mass
        } else {
            self.inertia
        }
    }

    /// The same body seen from a parent frame in which this frame has orientation `rotation`
    /// and origin `translation`.
    pub fn transformed(&self, rotation: &Matrix3<T>, translation: &Vector3<T>) -> Self {
        let h = rotate(rotation, &self.first_moment);
        let rotated = rotate_symmetric(rotation, &self.inertia);
        self.shifted(h, rotated, translation)
    }

    /// As [`BodyInertia::transformed`], for a joint rotation in factored form.
    #[inline(always)]
    pub(crate) fn transformed_by_joint(
        &self,
        rotation: &JointRotation<'_, T>,
        translation: &Vector3<T>,
    ) -> Self {
        let h = rotation.apply(&self.first_moment);
        let rotated = rotation.apply_symmetric(&self.inertia);
        self.shifted(h, rotated, translation)
    }

    /// The body with first moment `h` and inertia `rotated` (both already in the parent's
    /// axes) seen from a reference point moved by `translation`.
    #[inline(always)]
    fn shifted(&self, h: Vector3<T>, rotated: Matrix3<T>, translation: &Vector3<T>) -> Self {
        // Moving the reference point by r adds −[r×][h×] − [h×][r×] − m[r×]² to the inertia,
        // which with the new first moment h' = h + m r is (r·h' + r·h) 1 − (r h'ᵀ + h rᵀ):
        // entry (a, b) off the diagonal is −(r_a h'_b + h_a r_b), and with
        // g_c = r_c (h'_c + h_c) the diagonal gains the two g of the other axes.
        let r = translation;
        let moved = h + r * self.mass;
        let g = r.component_mul(&(moved + h));
        let off = |a: usize, b: usize| rotated[(a, b)] - (r[a] * moved[b] + h[a] * r[b]);
        let (xy, xz, yz) = (off(0, 1), off(0, 2), off(1, 2));
        let inertia = Matrix3::new(
            rotated[(0, 0)] + (g.y + g.z),
            xy,
            xz,
            xy,
            rotated[(1, 1)] + (g.x + g.z),
            yz,
            xz,
            yz,
            rotated[(2, 2)] + (g.x + g.y),
        );
        Self {
            mass: self.mass,
            first_moment: moved,
            inertia,
        }
    }

    /// Two rigidly joined bodies, both expressed in the same frame. The inertias are symmetric,
    /// so only the upper triangles are added and the lower one mirrors them: in the mass
    /// matrix's sweep that is 6 additions instead of 9, and the compiler then knows the
    /// mirrored entries are equal, which shortens the sweep (BENCHMARKS.md has the figure).
    pub fn added(&self, other: &Self) -> Self {
        Self {
            mass: self.mass + other.mass,
            first_moment: self.first_moment + other.first_moment,
            inertia: symmetric(|a, b| self.inertia[(a, b)] + other.inertia[(a, b)]),
        }
    }

    /// The 4×4 pseudo-inertia `[[½tr(I)1 − I, h], [hᵀ, m]]`; the body is physically
    /// consistent exactly when it is positive semidefinite.
    pub fn pseudo_inertia(&self) -> nalgebra::Matrix4<T> {
        let half_trace =
            (self.inertia[(0, 0)] + self.inertia[(1, 1)] + self.inertia[(2, 2)]) * T::lit(0.5);
        let sigma = Matrix3::identity() * half_trace - self.inertia;
        let mut j = nalgebra::Matrix4::zeros();
        j.fixed_view_mut::<3, 3>(0, 0).copy_from(&sigma);
        j.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.first_moment);
        j.fixed_view_mut::<1, 3>(3, 0)
            .copy_from(&self.first_moment.transpose());
        j[(3, 3)] = self.mass;
        j
    }

    /// Converts the scalar type.
    pub fn cast<U: Real>(&self) -> BodyInertia<U> {
        BodyInertia {
            mass: U::lit(self.mass.to_f64()),
            first_moment: self.first_moment.map(|x| U::lit(x.to_f64())),
            inertia: self.inertia.map(|x| U::lit(x.to_f64())),
        }
    }
}
