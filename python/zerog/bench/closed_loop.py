"""One closed-loop run: a zerog controller stepping the MuJoCo plant, every sample kept in
preallocated arrays (nothing is written while the loop runs), then turned into a record.

Timing of one servo period k (t_k = k·dt): the plant's encoder and drive give q_k, q̇_k; the
controller computes τ_k; the plant applies the torque that comes out of its delay line
(τ_{k−1} with one step of delay) during [t_k, t_{k+1}). The record's joint state holds the
measurement and the applied torque (what a drive reports as its torque), its command channel
τ_k, its parts and the saturation flags, its reference the desired motion at t_k.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, Dict, List, Optional

import numpy as np

from ..records import CommandLog, JointStateLog, Record, ReferenceLog, RunMetadata, StatusLog
from ..mujoco import Plant


@dataclass
class Run:
    """The arrays of one run, sample k at ``time[k]``."""

    time: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    applied: np.ndarray
    command: np.ndarray
    feedforward: np.ndarray
    feedback: np.ndarray
    switching: np.ndarray
    saturated: np.ndarray
    faults: List[Optional[Dict[str, Any]]]
    step_seconds: np.ndarray
    q_desired: np.ndarray
    qd_desired: np.ndarray
    qdd_desired: np.ndarray
    metadata: RunMetadata
    #: Wall time of the loop [s] (MuJoCo step plus controller step plus bookkeeping).
    wall_seconds: float = 0.0

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per wall-clock second."""
        span = self.time[-1] + (self.time[1] - self.time[0]) if len(self.time) > 1 else 0.0
        return span / self.wall_seconds if self.wall_seconds > 0 else float("inf")

    def to_record(self) -> Record:
        ns = np.round(self.time * 1e9).astype(np.int64)
        nan = np.full_like(self.q, np.nan)
        return Record(
            metadata=self.metadata,
            joint_state=JointStateLog(time_ns=ns, q=self.q, qd=self.qd, tau=self.applied),
            reference=ReferenceLog(time_ns=ns, q=self.q_desired, qd=self.qd_desired, qdd=self.qdd_desired),
            command=CommandLog(
                time_ns=ns,
                tau=self.command,
                feedforward=self.feedforward,
                feedback=self.feedback,
                switching=self.switching,
                saturated=self.saturated,
                rate_limited=np.zeros_like(self.saturated),
            ),
            status=StatusLog(
                time_ns=ns,
                fault=self.faults,
                step_duration=self.step_seconds,
                period=np.full(len(ns), self.time[1] - self.time[0] if len(ns) > 1 else np.nan),
            ),
        )


def run_closed_loop(plant: Plant, controller: Any, reference: Any, duration: float, metadata: RunMetadata) -> Run:
    """Runs ``controller`` (tracking ``reference``) on ``plant`` from the plant's current
    state for ``duration`` [s] (``round(duration / dt)`` samples)."""
    dt = plant.config.timestep
    n = int(round(duration / dt))
    if n < 2:
        raise ValueError(f"duration: expected at least two servo periods of {dt} s, got {duration} s")
    dof = plant.dof
    t = np.arange(n) * dt
    q = np.empty((n, dof))
    qd = np.empty((n, dof))
    applied = np.empty((n, dof))
    command = np.empty((n, dof))
    feedforward = np.empty((n, dof))
    feedback = np.empty((n, dof))
    switching = np.empty((n, dof))
    saturated = np.zeros((n, dof), dtype=bool)
    step_seconds = np.empty(n)
    faults: List[Optional[Dict[str, Any]]] = [None] * n
    tau = np.empty(dof)
    clock = time.perf_counter
    start = clock()
    for k in range(n):
        # The controller reads the recorded rows themselves: no copy beyond the record's.
        q[k] = plant.measured_q
        qd[k] = plant.measured_qd
        before = clock()
        controller.step_into(t[k], q[k], qd[k], tau)
        step_seconds[k] = clock() - before
        command[k] = tau
        p = controller.last_parts
        feedforward[k] = p["feedforward"]
        feedback[k] = p["feedback"]
        switching[k] = p["switching"]
        status = controller.status
        if not status.is_nominal:
            saturated[k] = status.saturated
            faults[k] = status.fault
        applied[k] = plant.step(tau)
    wall = clock() - start
    # The reference channel: the same compiled reference the controller sampled, at the same
    # times (its clock sums the periods with compensation, so the times agree to rounding).
    q_d, qd_d, qdd_d = reference.sample(t)
    return Run(
        time=t,
        q=q,
        qd=qd,
        applied=applied,
        command=command,
        feedforward=feedforward,
        feedback=feedback,
        switching=switching,
        saturated=saturated,
        faults=faults,
        step_seconds=step_seconds,
        q_desired=q_d,
        qd_desired=qd_d,
        qdd_desired=qdd_d,
        wall_seconds=wall,
        metadata=metadata,
    )
