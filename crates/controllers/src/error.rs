//! The one error type of configuration: every constructor checks its numbers and says which
//! one is wrong and what was expected. The servo path never returns it (faults go in the
//! [`Status`](crate::Status)).

use zerog_dynamics::Real;
use zerog_dynamics::nalgebra::SVector;

/// Why a controller, a reference or a gain design was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ConfigError {
    /// `what` (of joint `joint`, 0-based, when it is a per-joint value) is NaN or infinite.
    NotFinite {
        /// The parameter.
        what: &'static str,
        /// The joint, for per-joint values.
        joint: Option<usize>,
    },
    /// `what` is negative where it must be `>= 0`.
    Negative {
        /// The parameter.
        what: &'static str,
        /// The joint, for per-joint values.
        joint: Option<usize>,
    },
    /// `what` is zero, negative or NaN where it must be `> 0` (`+∞` allowed where the docs say
    /// so: a limit that is off).
    NotPositive {
        /// The parameter.
        what: &'static str,
        /// The joint, for per-joint values.
        joint: Option<usize>,
    },
    /// More joints than a [`JointMask`](crate::JointMask) has bits.
    TooManyJoints {
        /// The number of joints asked for.
        joints: usize,
        /// The most supported.
        max: usize,
    },
}

impl core::fmt::Display for ConfigError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let at = |f: &mut core::fmt::Formatter<'_>, joint: &Option<usize>| match joint {
            Some(j) => write!(f, " of joint {j}"),
            None => Ok(()),
        };
        match self {
            ConfigError::NotFinite { what, joint } => {
                write!(f, "{what}")?;
                at(f, joint)?;
                write!(f, " must be finite")
            }
            ConfigError::Negative { what, joint } => {
                write!(f, "{what}")?;
                at(f, joint)?;
                write!(f, " must be >= 0")
            }
            ConfigError::NotPositive { what, joint } => {
                write!(f, "{what}")?;
                at(f, joint)?;
                write!(f, " must be > 0")
            }
            ConfigError::TooManyJoints { joints, max } => {
                write!(f, "{joints} joints: at most {max} are supported")
            }
        }
    }
}

/// So `?` carries it into `Box<dyn Error>` and error-chaining libraries (`core::error`: no
/// std needed).
impl core::error::Error for ConfigError {}

/// Checks a scalar is finite.
pub(crate) fn finite<T: Real>(x: T, what: &'static str) -> Result<T, ConfigError> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(ConfigError::NotFinite { what, joint: None })
    }
}

/// Checks a scalar is finite and `> 0`.
pub(crate) fn finite_positive<T: Real>(x: T, what: &'static str) -> Result<T, ConfigError> {
    finite(x, what)?;
    if x > T::zero() {
        Ok(x)
    } else {
        Err(ConfigError::NotPositive { what, joint: None })
    }
}

/// Checks a scalar is finite and `>= 0`.
pub(crate) fn finite_non_negative<T: Real>(x: T, what: &'static str) -> Result<T, ConfigError> {
    finite(x, what)?;
    if x >= T::zero() {
        Ok(x)
    } else {
        Err(ConfigError::Negative { what, joint: None })
    }
}

/// Checks every entry is finite.
pub(crate) fn all_finite<T: Real, const N: usize>(
    v: &SVector<T, N>,
    what: &'static str,
) -> Result<(), ConfigError> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(j) => Err(ConfigError::NotFinite {
            what,
            joint: Some(j),
        }),
        None => Ok(()),
    }
}

/// Checks every entry is finite and `>= 0` (a gain).
pub(crate) fn all_gains<T: Real, const N: usize>(
    v: &SVector<T, N>,
    what: &'static str,
) -> Result<(), ConfigError> {
    all_finite(v, what)?;
    match v.iter().position(|x| *x < T::zero()) {
        Some(j) => Err(ConfigError::Negative {
            what,
            joint: Some(j),
        }),
        None => Ok(()),
    }
}

/// Checks every entry is `> 0`, `+∞` allowed (a limit that may be off).
pub(crate) fn all_limits<T: Real, const N: usize>(
    v: &SVector<T, N>,
    what: &'static str,
) -> Result<(), ConfigError> {
    match v.iter().position(|x| x.is_nan_value() || *x <= T::zero()) {
        Some(j) => Err(ConfigError::NotPositive {
            what,
            joint: Some(j),
        }),
        None => Ok(()),
    }
}
