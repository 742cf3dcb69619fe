//! The inertia that gain design scales by: how heavy each joint feels along a trajectory.
//! Gains scaled by it (`PdGains::for_bandwidth`, `CascadeGains::for_bandwidth`) give every
//! joint the same bandwidth, from the 1.4 t base of a KR210 to its wrist, and so make the
//! controllers comparable.

use zerog_dynamics::nalgebra::SVector;
use zerog_dynamics::{Model, Real, mass_matrix};

use crate::error::{ConfigError, finite};
use crate::reference::Reference;

/// `max_t M_ii(q_d(t))` [kg m²] over `samples` (≥ 2) evenly spaced times in `[start, end]`:
/// the largest inertia each joint meets on the reference (armature included, as the model
/// has it). Design-time: a mass matrix per sample.
pub fn joint_inertia_envelope<T: Real, const N: usize, R: Reference<T, N>>(
    model: &Model<T, N>,
    reference: &R,
    start: T,
    end: T,
    samples: usize,
) -> Result<SVector<T, N>, ConfigError> {
    let times = SampleTimes::new(start, end, samples)?;
    let mut envelope = SVector::<T, N>::zeros();
    for t in times {
        let m = mass_matrix(model, &reference.sample(t).q);
        for i in 0..N {
            envelope[i] = envelope[i].max(m[(i, i)]);
        }
    }
    Ok(envelope)
}

/// `samples` evenly spaced times from `start` to `end` inclusive.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SampleTimes<T: Real> {
    start: T,
    step: T,
    next: usize,
    samples: usize,
}

impl<T: Real> SampleTimes<T> {
    pub(crate) fn new(start: T, end: T, samples: usize) -> Result<Self, ConfigError> {
        finite(start, "sampling start time")?;
        finite(end, "sampling end time")?;
        if end <= start {
            return Err(ConfigError::NotPositive {
                what: "sampling interval (end - start)",
                joint: None,
            });
        }
        if samples < 2 {
            return Err(ConfigError::NotPositive {
                what: "number of samples minus one",
                joint: None,
            });
        }
        Ok(Self {
            start,
            step: (end - start) / T::lit((samples - 1) as f64),
            next: 0,
            samples,
        })
    }
}

impl<T: Real> Iterator for SampleTimes<T> {
    type Item = T;
    fn next(&mut self) -> Option<T> {
        if self.next == self.samples {
            return None;
        }
        let t = self.start + self.step * T::lit(self.next as f64);
        self.next += 1;
        Some(t)
    }
}
