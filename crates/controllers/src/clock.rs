//! The controller's trajectory clock: the sum of the measured periods. It is summed with
//! Kahan compensation because in `f32` a plain `t += 0.001` drifts by milliseconds within
//! minutes (each addition rounds to the ulp of `t`, 2 µs at t = 30 s), which a trajectory
//! would turn into a position error.

use zerog_dynamics::Real;

/// A compensated running sum of periods, with the "first step samples the start time" rule.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clock<T: Real> {
    time: T,
    compensation: T,
    started: bool,
}

impl<T: Real> Clock<T> {
    /// A clock at `start` \[s\] whose next [`tick`](Self::tick) returns `start` itself.
    pub fn new(start: T) -> Self {
        Self {
            time: start,
            compensation: T::zero(),
            started: false,
        }
    }

    /// The time of the last sample \[s\] (the start before the first tick).
    pub fn time(&self) -> T {
        self.time
    }

    /// The time of this step: the start on the first tick, else the last time plus `period`.
    #[inline]
    pub fn tick(&mut self, period: T) -> T {
        if self.started {
            // Kahan: carry the part of `period` that rounding dropped into the next step.
            let y = period - self.compensation;
            let t = self.time + y;
            self.compensation = (t - self.time) - y;
            self.time = t;
        }
        self.started = true;
        self.time
    }
}
