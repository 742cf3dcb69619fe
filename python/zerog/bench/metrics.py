"""Tracking metrics of a run, computed from its record alone (so anyone can recompute the
report's tables from the MCAP files): the error ``e = q_d − q`` of the reference channel
against the measured positions, the torque commanded, and the safety stage's flags."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, List

import numpy as np

from ..records import Record


#: The fraction of a joint's peak desired speed above which it counts as moving.
MOVING = 0.05


@dataclass(frozen=True)
class TrackingMetrics:
    """Per joint: ``max |e|`` [rad] and when it happened [s], RMS of ``e`` [rad], RMS and peak
    of the commanded torque [N m], samples with the torque saturated; and the faulted
    samples."""

    max_error: np.ndarray
    max_error_time: np.ndarray
    #: ``max |e_j|`` over the samples where joint j's desired speed is at least
    #: ``MOVING`` of its peak: tracking, without the starts and stops at rest, where dry
    #: friction rather than the control law sets the error.
    moving_max_error: np.ndarray
    rms_error: np.ndarray
    rms_torque: np.ndarray
    max_torque: np.ndarray
    saturated: np.ndarray
    faulted: int

    @property
    def worst_error(self) -> float:
        """``max_j max_t |e_j|`` [rad]: the number the paper's bounds are about."""
        return float(self.max_error.max())

    def to_dict(self) -> Dict[str, List[float]]:
        return {
            "max_error": self.max_error.tolist(),
            "max_error_time": self.max_error_time.tolist(),
            "moving_max_error": self.moving_max_error.tolist(),
            "rms_error": self.rms_error.tolist(),
            "rms_torque": self.rms_torque.tolist(),
            "max_torque": self.max_torque.tolist(),
            "saturated": self.saturated.tolist(),
            "faulted": self.faulted,
        }


def tracking_metrics(record: Record) -> TrackingMetrics:
    """The metrics of ``record`` (a run with reference and command channels)."""
    if record.reference is None or record.command is None or record.status is None:
        raise ValueError("tracking_metrics: the record has no reference, command or status channel")
    # Each channel as one contiguous row per joint: numpy reduces a (samples, joints) array
    # along its samples axis a few joints at a time, several times slower than along rows.
    e = np.ascontiguousarray((record.reference.q - record.joint_state.q).T)
    magnitude = np.abs(e)
    peak = magnitude.argmax(axis=1)
    tau = np.ascontiguousarray(record.command.tau.T)
    speed = np.abs(np.ascontiguousarray(record.reference.qd.T))
    moving = speed >= MOVING * speed.max(axis=1, keepdims=True)
    fault = record.status.fault
    return TrackingMetrics(
        max_error=magnitude.max(axis=1),
        max_error_time=record.reference.t[peak],
        moving_max_error=magnitude.max(axis=1, where=moving, initial=0.0),
        rms_error=np.sqrt(np.mean(e * e, axis=1)),
        rms_torque=np.sqrt(np.mean(tau * tau, axis=1)),
        max_torque=np.abs(tau).max(axis=1),
        saturated=np.count_nonzero(record.command.saturated, axis=0),
        # Counted in C on a list (a run has one entry per sample, almost all None).
        faulted=len(fault) - fault.count(None) if isinstance(fault, list) else sum(f is not None for f in fault),
    )
