//! What an experiment's log is, said once: the drives between the logged signals and the
//! joints, and how its clock is taken. Applied when the experiment is built, so every later
//! stage sees joint-side signals on a uniform clock.

use crate::error::IdentifyError;
use crate::record::ExperimentRecord;
use crate::resampling::{ClockHandling, ClockReport};
use crate::transmission::Transmission;

/// How a logged experiment becomes the joint-side record the identification takes.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ExperimentOptions {
    /// The drives, when the log is motor-side or holds currents; `None` (default): joint
    /// positions and joint torques as logged.
    pub drives: Option<Transmission>,
    /// The clock: by default resampled onto a uniform grid when the stamps are not uniform.
    pub clock: ClockHandling,
}

impl ExperimentRecord {
    /// The record converted by `options.drives` (each sample on its own, so before or after
    /// the resampling is the same) and put on a uniform clock, with what was done to the
    /// clock.
    pub fn with_options(
        self,
        options: &ExperimentOptions,
    ) -> Result<(Self, ClockReport), IdentifyError> {
        let joint_side = match &options.drives {
            Some(drives) => drives.to_joint_side(self)?,
            None => self,
        };
        joint_side.on_uniform_clock(&options.clock)
    }
}
