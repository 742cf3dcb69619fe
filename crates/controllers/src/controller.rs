//! The servo step every controller shares: check the measurements, advance the clock, sample
//! the reference, run the control law, then the safety stage. The four controllers differ
//! only in their [`ControlLaw`].

use zerog_dynamics::nalgebra::SVector;
use zerog_dynamics::{Model, Real};

use crate::clock::Clock;
use crate::error::{ConfigError, finite};
use crate::model_feedforward::{GravityMode, ModelFeedforward};
use crate::reference::{Reference, ReferenceSample};
use crate::safety::{SafetyConfig, SafetyStage};
use crate::status::{Fault, JointMask, Status};
use crate::torque_parts::TorqueParts;

/// The torque-producing part of a controller: PD+, VS, cascaded PD+ or computed torque.
pub trait ControlLaw<T: Real, const N: usize> {
    /// The torque for measured `q`, `qd` against `desired`, `period` \[s\] (finite, `> 0`) after
    /// the previous step, before saturation. `model` is the controller's estimated model.
    fn torque(
        &mut self,
        model: &mut ModelFeedforward<T, N>,
        desired: &ReferenceSample<T, N>,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        period: T,
    ) -> SVector<T, N>;

    /// The parts of the torque that the last call of [`torque`](Self::torque) returned, given
    /// the same `model`, `desired`, `q` and `qd` as that call: recomputed by the same
    /// arithmetic (a law with state, the cascade's filter, reads the state the call left), so
    /// the servo step keeps only its inputs. Off the servo path: it may cost as much as a step.
    fn parts(
        &self,
        model: &mut ModelFeedforward<T, N>,
        desired: &ReferenceSample<T, N>,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
    ) -> TorqueParts<T, N>;

    /// [`torque`](Self::torque) and the [`parts`](Self::parts) it is made of, from one
    /// evaluation where the law computes its parts on the way to its torque: the same torque
    /// bit for bit, and the parts `parts` would then return. For a servo loop that logs every
    /// step's parts (the bench's native loop), where a second evaluation would double the
    /// law's cost. The default evaluates twice.
    #[inline(always)]
    fn torque_with_parts(
        &mut self,
        model: &mut ModelFeedforward<T, N>,
        desired: &ReferenceSample<T, N>,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        period: T,
    ) -> (SVector<T, N>, TorqueParts<T, N>) {
        let torque = self.torque(model, desired, q, qd, period);
        (torque, self.parts(model, desired, q, qd))
    }

    /// Forgets internal state (filters), as after construction.
    fn reset(&mut self) {}
}

/// What one step sends to the drives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Command<T: Real, const N: usize> {
    /// Joint torques [N m]: always finite and within the torque limits.
    pub torque: SVector<T, N>,
    /// What the safety stage did, and the latched fault.
    pub status: Status,
}

/// A joint controller: an estimated model, a reference, a control law and the safety stage.
///
/// Faults latch: after a non-finite measurement, a bad period or a non-finite torque, every
/// step returns the [`FaultTorque`](crate::FaultTorque) with the fault in its status, whatever
/// its inputs, until [`reset`](Self::reset). A servo loop that resumed on its own after a
/// glitch would restart with a stale filter and a torque jump; the firmware should decide.
#[derive(Clone, Debug)]
pub struct Controller<T: Real, const N: usize, R, L> {
    model: ModelFeedforward<T, N>,
    reference: R,
    law: L,
    safety: SafetyStage<T, N>,
    clock: Clock<T>,
    desired: ReferenceSample<T, N>,
    /// The last step's measured `q` and `q̇`, for [`last_parts`](Self::last_parts): 2N
    /// stores per step, where keeping the three parts would take 3N and more of the C ABI's
    /// fixed controller storage.
    measured: [SVector<T, N>; 2],
}

impl<T, const N: usize, R, L> Controller<T, N, R, L>
where
    T: Real,
    R: Reference<T, N>,
    L: ControlLaw<T, N>,
{
    /// A controller on the estimated `model` in `mode`, tracking `reference` from time 0 with
    /// `law` (built, and so validated, by its own constructor) behind the limits of `safety`.
    // Inlined so the model copy and workspace are built in the caller's frame, not in a
    // temporary that is then moved: on a Cortex-M that halves the stack at initialisation.
    #[inline(always)]
    pub fn new(
        model: &Model<T, N>,
        mode: GravityMode,
        reference: R,
        law: L,
        safety: &SafetyConfig<T, N>,
    ) -> Result<Self, ConfigError> {
        let safety = SafetyStage::new(safety)?;
        let desired = reference.sample(T::zero());
        Ok(Self {
            model: ModelFeedforward::new(model, mode),
            reference,
            law,
            safety,
            clock: Clock::new(T::zero()),
            desired,
            measured: [SVector::zeros(); 2],
        })
    }

    /// One servo step. `period` \[s\] is the measured time since the previous step (on the
    /// first step after construction, [`set_time`](Self::set_time) or [`reset`](Self::reset)
    /// the reference is sampled at the clock's time and `period` is only checked); `q` \[rad\]
    /// and `qd` [rad/s] are the measured joint positions and velocities.
    ///
    /// Never panics and never returns a non-finite torque. The cost is the same for every
    /// finite input (the tests check callgrind instruction counts); a faulted step is cheaper.
    #[inline]
    pub fn step(&mut self, period: T, q: &SVector<T, N>, qd: &SVector<T, N>) -> Command<T, N> {
        let (torque, status) = self.step_inner(period, q, qd, |law, model, desired, period| {
            law.torque(model, desired, q, qd, period)
        });
        Command { torque, status }
    }

    /// [`step`](Self::step) that also returns what [`last_parts`](Self::last_parts) would
    /// return after it, without evaluating the law a second time where the law computes its
    /// parts in its step ([`ControlLaw::torque_with_parts`]): for a loop that logs the parts
    /// of every step. The command is `step`'s, bit for bit.
    #[inline]
    pub fn step_with_parts(
        &mut self,
        period: T,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
    ) -> (Command<T, N>, Option<TorqueParts<T, N>>) {
        let mut parts = None;
        let (torque, status) = self.step_inner(period, q, qd, |law, model, desired, period| {
            let (torque, p) = law.torque_with_parts(model, desired, q, qd, period);
            parts = Some(p);
            torque
        });
        // As `last_parts`: none once a fault is latched, also when the law's own torque
        // tripped it.
        if status.fault.is_some() {
            parts = None;
        }
        (Command { torque, status }, parts)
    }

    /// The servo step around `law`, the law's evaluation (given the law, the model workspace,
    /// the reference sample and the period): called only when the measurements are healthy
    /// and no fault is latched.
    #[inline(always)]
    fn step_inner(
        &mut self,
        period: T,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        law: impl FnOnce(
            &mut L,
            &mut ModelFeedforward<T, N>,
            &ReferenceSample<T, N>,
            T,
        ) -> SVector<T, N>,
    ) -> (SVector<T, N>, Status) {
        if self.safety.fault().is_some() {
            return self.safety.faulted();
        }
        if let Some(fault) = measurement_fault(period, q, qd) {
            return self.safety.trip(fault);
        }
        let t = self.clock.tick(period);
        self.desired = self.reference.sample(t);
        self.measured = [*q, *qd];
        let torque = law(&mut self.law, &mut self.model, &self.desired, period);
        if let Some(joint) = non_finite(&torque).first() {
            return self.safety.trip(Fault::NonFiniteTorque { joint });
        }
        self.safety.limit(&torque, period)
    }

    /// Clears a latched fault, the law's filters and the rate limiter's memory. The clock
    /// keeps its time: the next step samples the reference there again (use
    /// [`set_time`](Self::set_time) to move it).
    pub fn reset(&mut self) {
        self.safety.reset();
        self.law.reset();
        let time = self.clock.time();
        self.clock = Clock::new(time);
    }

    /// Moves the clock: the next step samples the reference at `time` \[s\] (finite).
    pub fn set_time(&mut self, time: T) -> Result<(), ConfigError> {
        self.clock = Clock::new(finite(time, "controller time")?);
        Ok(())
    }

    /// The time of the last sample of the reference \[s\].
    pub fn time(&self) -> T {
        self.clock.time()
    }

    /// The reference sampled by the last step (at time 0 before the first).
    pub fn desired(&self) -> &ReferenceSample<T, N> {
        &self.desired
    }

    /// The latched fault, if any.
    pub fn fault(&self) -> Option<Fault> {
        self.safety.fault()
    }

    /// The last torque commanded.
    pub fn last_torque(&self) -> &SVector<T, N> {
        self.safety.last_torque()
    }

    /// The parts of the last step's control-law torque (before saturation and rate limit; the
    /// command is [`last_torque`](Self::last_torque), what was clipped is in the step's
    /// [`Status`]). `None` when no step has run the law since construction or
    /// [`reset`](Self::reset), and while a fault is latched (the command is then the fault
    /// torque, made of no parts).
    ///
    /// Recomputed from the last reference sample and measurement ([`ControlLaw::parts`]), so
    /// it costs about one step (computed torque: plus a mass matrix) and is for logging, not
    /// for the servo interrupt. `&mut` because it runs in the controller's model workspace.
    pub fn last_parts(&mut self) -> Option<TorqueParts<T, N>> {
        // Without a fault, a last command exists exactly when a step since construction or
        // reset ran the law and the safety stage (a faulted step latches, and only reset
        // clears both).
        if self.safety.fault().is_some() || !self.safety.has_last_torque() {
            return None;
        }
        let [q, qd] = &self.measured;
        Some(self.law.parts(&mut self.model, &self.desired, q, qd))
    }

    /// The reference.
    pub fn reference(&self) -> &R {
        &self.reference
    }

    /// The control law (its gains and state).
    pub fn law(&self) -> &L {
        &self.law
    }

    /// The estimated model and gravity mode.
    pub fn model(&self) -> &ModelFeedforward<T, N> {
        &self.model
    }
}

/// The joints where `v` is not finite.
#[inline(always)]
fn non_finite<T: Real, const N: usize>(v: &SVector<T, N>) -> JointMask {
    // Every entry is tested (no early exit) so that a healthy step always costs the same.
    let mut mask = JointMask::EMPTY;
    for i in 0..N {
        mask.set_if(i, !v[i].is_finite());
    }
    mask
}

/// The first thing wrong with a step's measurements, if any.
#[inline(always)]
fn measurement_fault<T: Real, const N: usize>(
    period: T,
    q: &SVector<T, N>,
    qd: &SVector<T, N>,
) -> Option<Fault> {
    let (bad_q, bad_qd) = (non_finite(q), non_finite(qd));
    if let Some(joint) = bad_q.first() {
        Some(Fault::NonFinitePosition { joint })
    } else if let Some(joint) = bad_qd.first() {
        Some(Fault::NonFiniteVelocity { joint })
    } else if !period.is_finite() {
        Some(Fault::NonFinitePeriod)
    } else if period <= T::zero() {
        Some(Fault::NonPositivePeriod)
    } else {
        None
    }
}
