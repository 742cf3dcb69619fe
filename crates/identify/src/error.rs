//! Every error a user of the identification pipeline can cause, each naming the thing that was
//! wrong, where, and what was expected.

use std::fmt;

/// What went wrong in identification.
#[derive(Clone, Debug, PartialEq)]
pub enum IdentifyError {
    /// A file could not be read.
    Io {
        /// The file.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// A CSV file is malformed.
    Csv {
        /// The file (or `"<text>"`).
        path: String,
        /// 1-based line number.
        line: usize,
        /// What was wrong there.
        message: String,
    },
    /// A named column was asked for but is not in the table.
    MissingColumn {
        /// The file (or `"<text>"`).
        path: String,
        /// The column asked for.
        column: String,
        /// The columns the table has.
        available: Vec<String>,
    },
    /// Two things that must have the same length do not.
    LengthMismatch {
        /// What has the wrong length, e.g. `"q of joint 3"`.
        what: String,
        /// The length it must have.
        expected: usize,
        /// The length it has.
        found: usize,
    },
    /// A sample is NaN or infinite.
    NonFinite {
        /// The signal, e.g. `"tau of joint 2"`.
        what: String,
        /// 0-based sample index.
        index: usize,
        /// The value found.
        value: f64,
    },
    /// Time does not strictly increase.
    TimeNotIncreasing {
        /// 0-based index of the offending sample.
        index: usize,
        /// The time before it.
        previous: f64,
        /// Its time.
        value: f64,
    },
    /// Two stamps are further apart than the resampling may bridge.
    ClockGap {
        /// 0-based index of the sample after the gap.
        index: usize,
        /// The time before it (s).
        previous: f64,
        /// Its time (s).
        value: f64,
        /// The longest interval allowed (s).
        limit: f64,
    },
    /// Not enough samples (or rows) for what was asked.
    TooFewSamples {
        /// What needs them.
        what: String,
        /// How many are needed.
        needed: usize,
        /// How many there are.
        found: usize,
    },
    /// The data do not excite enough parameters: the observation matrix has lower rank than
    /// needed.
    RankDeficient {
        /// What was being computed.
        what: String,
        /// The numeric rank found.
        rank: usize,
        /// The rank needed.
        needed: usize,
    },
    /// No trajectory of the requested form can meet the limits.
    InfeasibleLimits {
        /// 0-based joint index.
        joint: usize,
        /// Why, in words.
        reason: String,
    },
    /// An option or argument is out of its range.
    InvalidArgument {
        /// The argument.
        what: String,
        /// Its value, in words.
        value: String,
        /// What it must be.
        expected: String,
    },
    /// A numerical solver did not reach a solution.
    SolverFailed {
        /// Which problem.
        problem: String,
        /// The solver's status or the reason.
        status: String,
    },
    /// The estimated parameters do not make a model (e.g. a negative mass in OLS values).
    Model {
        /// The dynamics crate's message.
        message: String,
    },
    /// The data hold no information to identify from (every torque zero, every torque
    /// constant): any model fitted to them would be nonsense, so none is made.
    Uninformative {
        /// The signal, e.g. `"tau"`.
        what: String,
        /// What it is, e.g. `"0 at every sample of every joint"`.
        found: String,
        /// What identification needs.
        expected: String,
    },
    /// Memory for a step could not be allocated (checked before the step starts).
    OutOfMemory {
        /// What needed it, e.g. `"observation matrix W (6000000 x 78)"`.
        what: String,
        /// The bytes asked for.
        bytes: usize,
    },
}

impl IdentifyError {
    /// The error with what it names prefixed by `experiment {index}: ` (1-based), for errors
    /// from one of several experiments identified or validated together.
    pub fn in_experiment(self, index: usize) -> Self {
        let prefix = |s: String| format!("experiment {index}: {s}");
        match self {
            IdentifyError::LengthMismatch {
                what,
                expected,
                found,
            } => IdentifyError::LengthMismatch {
                what: prefix(what),
                expected,
                found,
            },
            IdentifyError::NonFinite {
                what,
                index: i,
                value,
            } => IdentifyError::NonFinite {
                what: prefix(what),
                index: i,
                value,
            },
            IdentifyError::TooFewSamples {
                what,
                needed,
                found,
            } => IdentifyError::TooFewSamples {
                what: prefix(what),
                needed,
                found,
            },
            IdentifyError::RankDeficient { what, rank, needed } => IdentifyError::RankDeficient {
                what: prefix(what),
                rank,
                needed,
            },
            IdentifyError::InvalidArgument {
                what,
                value,
                expected,
            } => IdentifyError::InvalidArgument {
                what: prefix(what),
                value,
                expected,
            },
            IdentifyError::Uninformative {
                what,
                found,
                expected,
            } => IdentifyError::Uninformative {
                what: prefix(what),
                found,
                expected,
            },
            IdentifyError::OutOfMemory { what, bytes } => IdentifyError::OutOfMemory {
                what: prefix(what),
                bytes,
            },
            // The others name their file, sample or problem already.
            other => other,
        }
    }
}

impl fmt::Display for IdentifyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            IdentifyError::Io { path, message } => write!(f, "{path}: cannot read: {message}"),
            IdentifyError::Csv {
                path,
                line,
                message,
            } => write!(f, "{path}, line {line}: {message}"),
            IdentifyError::MissingColumn {
                path,
                column,
                available,
            } => write!(
                f,
                "{path}: no column named '{column}' (the header has: {})",
                available.join(", ")
            ),
            IdentifyError::LengthMismatch {
                what,
                expected,
                found,
            } => write!(f, "{what}: length {found}, expected {expected}"),
            IdentifyError::NonFinite { what, index, value } => {
                write!(
                    f,
                    "{what}: sample {index} is {value}, expected a finite number"
                )
            }
            IdentifyError::TimeNotIncreasing {
                index,
                previous,
                value,
            } => {
                write!(
                    f,
                    "time: sample {index} is {value} s after {previous} s; time must strictly increase"
                )?;
                if value == previous {
                    write!(
                        f,
                        " (sample {index} repeats the stamp of sample {})",
                        index.saturating_sub(1)
                    )
                } else {
                    write!(
                        f,
                        " (time goes back by {} s at sample {index})",
                        previous - value
                    )
                }
            }
            IdentifyError::ClockGap {
                index,
                previous,
                value,
                limit,
            } => write!(
                f,
                "time: a gap of {} s between sample {} ({previous} s) and sample {index} ({value} s), expected at most {limit} s (max_gap_periods of the resampling period): interpolating across it would invent the motion there",
                value - previous,
                index.saturating_sub(1)
            ),
            IdentifyError::TooFewSamples {
                what,
                needed,
                found,
            } => write!(f, "{what}: {found} samples, at least {needed} needed"),
            IdentifyError::RankDeficient { what, rank, needed } => write!(
                f,
                "{what}: the trajectory does not excite the dynamics enough (numeric rank {rank}, {needed} needed)"
            ),
            IdentifyError::InfeasibleLimits { joint, reason } => {
                write!(
                    f,
                    "joint {}: no trajectory meets the limits: {reason}",
                    joint + 1
                )
            }
            IdentifyError::InvalidArgument {
                what,
                value,
                expected,
            } => write!(f, "{what} is {value}, expected {expected}"),
            IdentifyError::SolverFailed { problem, status } => {
                write!(f, "{problem}: the solver did not converge ({status})")
            }
            IdentifyError::Model { message } => {
                write!(f, "the estimated parameters do not make a model: {message}")
            }
            IdentifyError::Uninformative {
                what,
                found,
                expected,
            } => write!(f, "{what}: {found}; expected {expected}"),
            IdentifyError::OutOfMemory { what, bytes } => write!(
                f,
                "{what}: cannot allocate {bytes} bytes ({:.2} GB)",
                *bytes as f64 / 1e9
            ),
        }
    }
}

impl std::error::Error for IdentifyError {}

impl From<zerog_dynamics::ModelError> for IdentifyError {
    fn from(e: zerog_dynamics::ModelError) -> Self {
        IdentifyError::Model {
            message: e.to_string(),
        }
    }
}

/// `Ok` when the caller's check `ok` holds; otherwise an [`IdentifyError::InvalidArgument`]
/// naming the argument `what`, its `value` and what was `expected`.
pub(crate) fn require(
    ok: bool,
    what: &str,
    value: impl fmt::Display,
    expected: &str,
) -> Result<(), IdentifyError> {
    if ok {
        Ok(())
    } else {
        Err(IdentifyError::InvalidArgument {
            what: what.to_string(),
            value: value.to_string(),
            expected: expected.to_string(),
        })
    }
}
