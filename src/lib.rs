//! # zerog
//!
//! The facade of the zerog workspace: identify a serial arm's dynamics, design and compare its
//! joint controllers on the ground (gravity compensated) and for space (no gravity term), and
//! ship the chosen one into firmware. Each part lives in its own crate, re-exported here.

#[cfg(feature = "controllers")]
pub use zerog_controllers as controllers;
pub use zerog_dynamics as dynamics;
#[cfg(feature = "identify")]
pub use zerog_identify as identify;
