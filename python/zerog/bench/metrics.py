"""Tracking metrics of a run, computed from its record alone (so anyone can recompute the
report's tables from the MCAP files): the error ``e = q_d − q`` of the reference channel
against the measured positions, the torque commanded, and the safety stage's flags."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, List

import numpy as np

from ..records import Record


@dataclass(frozen=True)
class TrackingMetrics:
    """Per joint: ``max |e|`` [rad], RMS of ``e`` [rad], RMS and peak of the commanded
    torque [N m], samples with the torque saturated; and the faulted samples."""

    max_error: np.ndarray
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
    e = record.reference.q - record.joint_state.q
    tau = record.command.tau
    return TrackingMetrics(
        max_error=np.abs(e).max(axis=0),
        rms_error=np.sqrt(np.mean(e * e, axis=0)),
        rms_torque=np.sqrt(np.mean(tau * tau, axis=0)),
        max_torque=np.abs(tau).max(axis=0),
        saturated=record.command.saturated.sum(axis=0).astype(int),
        faulted=sum(f is not None for f in record.status.fault),
    )
