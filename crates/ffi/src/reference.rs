//! The reference trajectory of a C-ABI controller: one `#[repr(C)]` description whose `kind`
//! picks a hold, a quintic move, a Fourier series (eq. 10), or an external reference that the
//! firmware feeds every step (from its own trajectory generator or a stored table).

use core::cell::Cell;

use zerog_controllers::{FourierTrajectory, Hold, QuinticMove, Reference, ReferenceSample};
use zerog_dynamics::Real;
use zerog_dynamics::nalgebra::SVector;

use crate::dimensions::{ZEROG_DOF, ZEROG_FOURIER_HARMONICS};
use crate::status::ZerogStatus;

/// The values of [`ZerogReference::kind`].
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ZerogReferenceKind {
    /// Hold `position`: zero velocity and acceleration.
    Hold = 0,
    /// Rest-to-rest quintic move from `position` to `goal`, over `[start_time, start_time +
    /// duration]`; holds the start before and the goal after.
    Quintic = 1,
    /// Fourier series, eq. (10) corrected: `q_i(t) = position_i + Σ_l [a_il/(w l) sin(w l t) −
    /// b_il/(w l) cos(w l t)]` with `w = fundamental`, `l = 1..ZEROG_FOURIER_HARMONICS`.
    Fourier = 2,
    /// Whatever the last `set_desired` gave (at rest at `position` until then).
    External = 3,
}

/// A reference trajectory. Only the fields its `kind` names are read (set the others to 0).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct ZerogReference<T> {
    /// One of `ZEROG_REFERENCE_KIND_*`.
    pub kind: u32,
    /// Hold: the position; quintic: the start; Fourier: the offsets `q_i0`; external: the
    /// position to hold until the first `set_desired` [rad or m].
    pub position: [T; ZEROG_DOF],
    /// Quintic: the goal [rad or m].
    pub goal: [T; ZEROG_DOF],
    /// Quintic: when the move starts, on the controller's clock, in seconds.
    pub start_time: T,
    /// Quintic: how long it lasts, in seconds, `> 0`.
    pub duration: T,
    /// Fourier: the fundamental `w_f` [rad/s], `> 0`.
    pub fundamental: T,
    /// Fourier: velocity amplitudes `a_il` of the cosines [rad/s], `a[joint][harmonic - 1]`.
    pub a: [[T; ZEROG_FOURIER_HARMONICS]; ZEROG_DOF],
    /// Fourier: velocity amplitudes `b_il` of the sines [rad/s], `b[joint][harmonic - 1]`.
    pub b: [[T; ZEROG_FOURIER_HARMONICS]; ZEROG_DOF],
}

/// The reference inside a C-ABI controller.
#[derive(Clone, Debug)]
pub enum AnyReference<T: Real, const N: usize = ZEROG_DOF> {
    /// See [`ZerogReferenceKind::Hold`].
    Hold(Hold<T, N>),
    /// See [`ZerogReferenceKind::Quintic`].
    Quintic(QuinticMove<T, N>),
    /// See [`ZerogReferenceKind::Fourier`].
    Fourier(FourierTrajectory<T, N, ZEROG_FOURIER_HARMONICS>),
    /// See [`ZerogReferenceKind::External`]. A `Cell`, because the controller owns its
    /// reference and lends it out only shared.
    External(Cell<ReferenceSample<T, N>>),
}

impl<T: Real> AnyReference<T, ZEROG_DOF> {
    /// Checks and builds the reference `description` describes.
    pub fn new(description: &ZerogReference<T>) -> Result<Self, ZerogStatus> {
        let d = description;
        let position = SVector::from(d.position);
        Ok(match d.kind {
            k if k == ZerogReferenceKind::Hold as u32 => Self::Hold(Hold::new(position)?),
            k if k == ZerogReferenceKind::Quintic as u32 => Self::Quintic(QuinticMove::new(
                position,
                SVector::from(d.goal),
                d.start_time,
                d.duration,
            )?),
            k if k == ZerogReferenceKind::Fourier as u32 => {
                Self::Fourier(FourierTrajectory::new(d.fundamental, position, d.a, d.b)?)
            }
            k if k == ZerogReferenceKind::External as u32 => {
                Hold::new(position)?; // the same finiteness check as a hold
                Self::External(Cell::new(ReferenceSample::at_rest(position)))
            }
            _ => return Err(ZerogStatus::UnknownEnumValue),
        })
    }

    /// Sets the external reference's next sample; refused (and nothing changes) if a value is
    /// not finite or the reference is not external.
    pub fn set_desired(&self, sample: ReferenceSample<T, ZEROG_DOF>) -> Result<(), ZerogStatus> {
        let Self::External(cell) = self else {
            return Err(ZerogStatus::NotExternalReference);
        };
        let finite = sample
            .q
            .iter()
            .chain(sample.qd.iter())
            .chain(sample.qdd.iter())
            .all(|x| x.is_finite());
        if !finite {
            return Err(ZerogStatus::InvalidConfig);
        }
        cell.set(sample);
        Ok(())
    }
}

impl<T: Real, const N: usize> Reference<T, N> for AnyReference<T, N> {
    #[inline]
    fn sample(&self, t: T) -> ReferenceSample<T, N> {
        match self {
            Self::Hold(r) => r.sample(t),
            Self::Quintic(r) => r.sample(t),
            Self::Fourier(r) => r.sample(t),
            Self::External(cell) => cell.get(),
        }
    }
}
