//! # zerog-controllers
//!
//! The joint controllers of the paper (section 3) for a serial arm, fit for a firmware servo
//! loop: `#![no_std]`, no allocation, a step whose cost does not depend on its inputs, and
//! faults reported through a status, never a panic or a NaN.
//!
//! - [`PdPlus`]: dynamic feedforward on the desired trajectory plus PD (eq. 20–22, Υ = 0).
//! - [`VariableStructure`]: PD+ plus `Υ sign(ė)` (eq. 22), `sign(0) = 0`, optional boundary
//!   layer; [`switching_gain_bound`] gives the smallest Υ of eq. (25).
//! - [`CascadedPdPlus`]: outer position PD making a velocity reference, inner velocity PD with
//!   a filtered derivative, plus the feedforward (eq. 36); [`PositionLoop`] and
//!   [`VelocityLoop`] are usable on their own.
//! - [`ComputedTorque`]: `M̂(q)(q̈_d + K_D ė + K_P e) + Ĉ q̇ + Ĝ + friction`, for comparison.
//!
//! Every controller runs in [`GravityMode::Ground`] (gravity compensation, eq. 20) or
//! [`GravityMode::Space`] (gravity term removed, eq. 37), behind the same [`SafetyStage`]
//! (torque saturation, optional torque-rate limit, latched faults with a configurable
//! [`FaultTorque`]). References: [`FourierTrajectory`] (eq. 10, corrected), [`QuinticMove`],
//! [`Hold`]. For logs, [`Controller::last_parts`] splits the last step's torque into its
//! [`TorqueParts`] (feedforward, feedback, switching), recomputed off the servo path; a loop
//! that logs every step's parts uses [`Controller::step_with_parts`] instead, which takes
//! them from the step's own evaluation of the law.
//!
//! ## Gains for the default robot (KUKA KR210)
//!
//! The gains of Tables 1 and 3 are in the paper's units for another robot. Here every
//! controller is designed for the same closed-loop error dynamics on each joint: natural
//! frequency ω = 30 rad/s (≈ 4.8 Hz, below the ~10 Hz first structural modes of an arm this
//! size, 1/33 of a 1 kHz servo rate), damping ζ = 1, on the joint's largest inertia `J_i`
//! along the trajectory ([`joint_inertia_envelope`] of the estimated model, plus the motors'
//! armature from their data sheets). PD+: `K_P = Jω²`, `K_D = 2ζJω`. Cascade: inner
//! `K_P* = 2ζωJ`, outer `K_p = ω/(2ζ)`, so the same stiffness `K_P* K_p` and damping as
//! PD+, plus `K_D* = 0.1 J` (filtered, τ_f = 2 ms). Computed torque: `ω²`, `2ζω`. VS: PD+'s
//! gains plus `Υ = 1.2 max|σ̄|` from [`switching_gain_bound`]. For the closed-loop tests'
//! plant (armature 150, 150, 80, 12, 12, 3 kg m²) and trajectory:
//!
//! | joint | J [kg m²] | K_P [N m/rad] | K_D = K_P* [N m s/rad] | K_D* [N m s²/rad] | Υ [N m] |
//! |---|---|---|---|---|---|
//! | 1 | 2080 | 1.87e6 | 1.25e5 | 208 | 889 |
//! | 2 | 3090 | 2.78e6 | 1.86e5 | 309 | 468 |
//! | 3 | 646 | 5.81e5 | 3.87e4 | 64.6 | 331 |
//! | 4 | 14.7 | 1.32e4 | 881 | 1.47 | 79.8 |
//! | 5 | 13.0 | 1.17e4 | 780 | 1.30 | 66.2 |
//! | 6 | 3.03 | 2.73e3 | 182 | 0.303 | 43.4 |
//!
//! (`K_p` = 15 1/s on every joint; computed torque 900 1/s², 60 1/s.) Table 1's joint-2 gains,
//! 8.9e5 and 2.1e5, are of the same order: the paper's robot is of this size.
//!
//! ## Conventions
//!
//! `e = q_d − q`, `ė = q̇_d − q̇`; SI units, radians. `step` takes the measured period; the
//! controller's clock is the (compensated) sum of periods, and the first step after
//! construction, `reset` or `set_time` samples the reference at the clock's time.
#![no_std]
#![warn(missing_docs)]

mod cascade;
mod clock;
mod computed_torque;
mod controller;
mod default_robot_drives;
mod derivative_filter;
mod error;
mod fourier;
mod gain_design;
mod hold;
mod model_feedforward;
mod pd;
mod pd_plus;
mod quintic;
mod reference;
mod safety;
mod status;
mod switching_gain;
mod torque_parts;
mod variable_structure;

pub use cascade::{
    CascadeGains, CascadeLaw, CascadedPdPlus, PositionLoop, VelocityFeedforward, VelocityLoop,
};
pub use clock::Clock;
pub use computed_torque::{ComputedTorque, ComputedTorqueGains, ComputedTorqueLaw};
pub use controller::{Command, ControlLaw, Controller};
pub use default_robot_drives::{DEFAULT_ROBOT_DRIVES, DriveTable};
pub use derivative_filter::FilteredDerivative;
pub use error::ConfigError;
pub use fourier::{FourierPeaks, FourierTrajectory, fourier_harmonics, fourier_joint};
pub use gain_design::joint_inertia_envelope;
pub use hold::Hold;
pub use model_feedforward::{GravityMode, ModelFeedforward};
pub use pd::{PdGains, TrackingError};
pub use pd_plus::{PdPlus, PdPlusLaw};
pub use quintic::QuinticMove;
pub use reference::{Reference, ReferenceSample};
pub use safety::{FaultTorque, SafetyConfig, SafetyStage};
pub use status::{Fault, JointMask, Status};
pub use switching_gain::{SwitchingBound, switching_gain_bound};
pub use torque_parts::TorqueParts;
pub use variable_structure::{SwitchingGains, VariableStructure, VariableStructureLaw};
