//! The servo side of logging: a step copies a fixed-size [`StepSample`] into a bounded buffer
//! allocated once, and never waits: when the buffer is full the sample is dropped and counted.
//! The writer side ([`StepDrain`]) turns the samples into MCAP messages off the servo path.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, TrySendError, sync_channel};

use crate::channels::{Command, ControllerStatus, Fault, JointState, Reference};
use crate::error::RecordError;
use crate::writer::RecordWriter;

/// A controller fault as the servo side can hold it without allocating: static text only.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SampleFault {
    /// A short name, e.g. `NonFinitePosition`.
    pub kind: &'static str,
    /// The joint concerned (0-based), if any.
    pub joint: Option<u32>,
    /// What the fault means.
    pub message: &'static str,
}

/// Everything one servo step logs, for an arm of `N` joints. NaN marks a value that was not
/// measured or not computed (written as JSON `null`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepSample<const N: usize> {
    /// Time since `t = 0` [ns].
    pub t_ns: u64,
    /// Measured positions.
    pub q: [f64; N],
    /// Measured velocities.
    pub qd: [f64; N],
    /// Measured torques.
    pub tau_measured: [f64; N],
    /// Desired positions.
    pub q_desired: [f64; N],
    /// Desired velocities.
    pub qd_desired: [f64; N],
    /// Desired accelerations.
    pub qdd_desired: [f64; N],
    /// Torque sent.
    pub tau: [f64; N],
    /// Feedforward part of the torque.
    pub tau_feedforward: [f64; N],
    /// Feedback part.
    pub tau_feedback: [f64; N],
    /// Switching (variable-structure) part.
    pub tau_switching: [f64; N],
    /// Joints clipped to their torque limit.
    pub saturated: [bool; N],
    /// Joints clipped by the torque-rate limit.
    pub rate_limited: [bool; N],
    /// The latched fault, if any.
    pub fault: Option<SampleFault>,
    /// Compute time of the step [ns], if measured.
    pub step_duration_ns: Option<u64>,
    /// Measured period since the previous step [ns], if known.
    pub period_ns: Option<u64>,
}

impl<const N: usize> Default for StepSample<N> {
    fn default() -> Self {
        let nan = [f64::NAN; N];
        Self {
            t_ns: 0,
            q: nan,
            qd: nan,
            tau_measured: nan,
            q_desired: nan,
            qd_desired: nan,
            qdd_desired: nan,
            tau: nan,
            tau_feedforward: nan,
            tau_feedback: nan,
            tau_switching: nan,
            saturated: [false; N],
            rate_limited: [false; N],
            fault: None,
            step_duration_ns: None,
            period_ns: None,
        }
    }
}

impl RecordWriter {
    /// Writes one step on every channel.
    pub fn write_step<const N: usize>(&mut self, s: &StepSample<N>) -> Result<(), RecordError> {
        self.write_joint_state(
            s.t_ns,
            &JointState {
                q: &s.q[..],
                qd: &s.qd[..],
                tau: &s.tau_measured[..],
            },
        )?;
        self.write_reference(
            s.t_ns,
            &Reference {
                q: &s.q_desired[..],
                qd: &s.qd_desired[..],
                qdd: &s.qdd_desired[..],
            },
        )?;
        self.write_command(
            s.t_ns,
            &Command {
                tau: &s.tau[..],
                feedforward: &s.tau_feedforward[..],
                feedback: &s.tau_feedback[..],
                switching: &s.tau_switching[..],
                saturated: &s.saturated[..],
                rate_limited: &s.rate_limited[..],
            },
        )?;
        self.write_status(
            s.t_ns,
            &ControllerStatus {
                fault: s.fault.map(|f| Fault {
                    kind: f.kind,
                    joint: f.joint,
                    message: f.message,
                }),
                step_duration_ns: s.step_duration_ns,
                period_ns: s.period_ns,
            },
        )
    }
}

/// The servo side: [`push`](Self::push) copies a sample into the buffer, never allocates
/// and never blocks.
pub struct StepBuffer<const N: usize> {
    sender: SyncSender<StepSample<N>>,
    dropped: Arc<AtomicU64>,
}

/// The writer side: takes the buffered samples and writes them.
pub struct StepDrain<const N: usize> {
    receiver: Receiver<StepSample<N>>,
    dropped: Arc<AtomicU64>,
}

/// A buffer of `capacity` samples (at least 1), allocated here, once.
pub fn step_buffer<const N: usize>(capacity: usize) -> (StepBuffer<N>, StepDrain<N>) {
    let (sender, receiver) = sync_channel(capacity.max(1));
    let dropped = Arc::new(AtomicU64::new(0));
    (
        StepBuffer {
            sender,
            dropped: dropped.clone(),
        },
        StepDrain { receiver, dropped },
    )
}

impl<const N: usize> StepBuffer<N> {
    /// Queues a sample. `false` if the buffer was full (the writer is behind) or the writer
    /// side is gone: the sample is dropped and counted, the step goes on.
    #[inline]
    pub fn push(&self, sample: &StepSample<N>) -> bool {
        match self.sender.try_send(*sample) {
            Ok(()) => true,
            Err(TrySendError::Full(_)) | Err(TrySendError::Disconnected(_)) => {
                self.dropped.fetch_add(1, Ordering::Relaxed);
                false
            }
        }
    }

    /// Samples dropped so far because the buffer was full.
    pub fn dropped(&self) -> u64 {
        self.dropped.load(Ordering::Relaxed)
    }
}

impl<const N: usize> StepDrain<N> {
    /// The oldest queued sample, if any.
    pub fn try_take(&self) -> Option<StepSample<N>> {
        self.receiver.try_recv().ok()
    }

    /// Writes every sample queued now; returns how many.
    pub fn drain_into(&self, writer: &mut RecordWriter) -> Result<usize, RecordError> {
        let mut count = 0;
        while let Some(sample) = self.try_take() {
            writer.write_step(&sample)?;
            count += 1;
        }
        Ok(count)
    }

    /// Writes samples until the servo side is dropped and the buffer is empty (for a writer
    /// thread); returns how many.
    pub fn drain_until_closed(&self, writer: &mut RecordWriter) -> Result<usize, RecordError> {
        let mut count = 0;
        while let Ok(sample) = self.receiver.recv() {
            writer.write_step(&sample)?;
            count += 1;
        }
        Ok(count)
    }

    /// Samples the servo side dropped so far because the buffer was full.
    pub fn dropped(&self) -> u64 {
        self.dropped.load(Ordering::Relaxed)
    }
}
