"""One closed-loop run: a zerog controller stepping the MuJoCo plant, every sample kept in
preallocated arrays (nothing is written while the loop runs), then turned into a record.

Timing of one servo period k (t_k = k·dt): the plant's encoder and drive give q_k, q̇_k; the
controller computes τ_k; the plant applies the torque that comes out of its delay line
(τ_{k−1} with one step of delay) during [t_k, t_{k+1}). The record's joint state holds the
measurement and the applied torque (what a drive reports as its torque), its command channel
τ_k, its parts and the saturation flags, its reference the desired motion at t_k.

Two loops run it: the native one (:mod:`zerog.bench.native_loop`, the default: the whole
servo period in compiled code beside MuJoCo's step) and the Python one below
(:func:`run_python_loop`, the readable reference; the native loop does the same arithmetic
in the same order and its records agree bit for bit). A plant whose state goes bad (MuJoCo
resets it) stops the run at that sample: the arrays end there, :attr:`Run.stopped` says why
and the last sample's fault names it.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, Dict, List, Literal, Optional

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
    #: Why the run stopped before its end (the plant's state went bad), or None.
    stopped: Optional[str] = None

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


Loop = Literal["native", "python"]
LOOPS = ("native", "python")

#: The fault recorded at the sample whose plant step went bad.
PLANT_FAULT_KIND = "PlantStateBad"


def run_closed_loop(
    plant: Plant, controller: Any, reference: Any, duration: float, metadata: RunMetadata, *, loop: Loop = "native"
) -> Run:
    """Runs ``controller`` (tracking ``reference``) on ``plant`` from the plant's current
    state for ``duration`` [s] (``round(duration / dt)`` samples), with the native loop
    (``loop="native"``, a zerog controller) or the Python reference loop (``"python"``, any
    object with ``step_into``, ``last_parts`` and ``status``)."""
    samples(plant, duration)
    if loop == "native":
        from .native_loop import run_native_loop

        return run_native_loop(plant, controller, reference, duration, metadata)
    if loop == "python":
        return run_python_loop(plant, controller, reference, duration, metadata)
    raise ValueError(f"loop: expected one of {LOOPS}, got {loop!r}")


def samples(plant: Plant, duration: float) -> int:
    """The samples of a run of ``duration`` [s] on ``plant``; at least two."""
    dt = plant.config.timestep
    n = int(round(duration / dt))
    if n < 2:
        raise ValueError(f"duration: expected at least two servo periods of {dt} s, got {duration} s")
    return n


def plant_fault(why: str) -> Dict[str, Any]:
    """The fault of the sample whose plant step went bad."""
    return {"kind": PLANT_FAULT_KIND, "joint": None, "message": why}


def finish_run(
    arrays: Dict[str, np.ndarray],
    faults: List[Optional[Dict[str, Any]]],
    done: int,
    stopped: Optional[str],
    dt: float,
    reference: Any,
    wall: float,
    metadata: RunMetadata,
) -> Run:
    """The :class:`Run` of the first ``done`` samples of ``arrays`` (rows per sample)."""
    faults = faults[:done]
    if stopped is not None and faults[-1] is None:
        faults[-1] = plant_fault(stopped)
    t = np.arange(done) * dt
    # The reference channel: the same compiled reference the controller sampled, at the same
    # times (its clock sums the periods with compensation, so the times agree to rounding).
    q_d, qd_d, qdd_d = reference.sample(t)
    a = {k: v[:done] for k, v in arrays.items()}
    return Run(
        time=t,
        q=a["q"],
        qd=a["qd"],
        applied=a["applied"],
        command=a["command"],
        feedforward=a["feedforward"],
        feedback=a["feedback"],
        switching=a["switching"],
        saturated=a["saturated"],
        faults=faults,
        step_seconds=a["step_seconds"],
        q_desired=q_d,
        qd_desired=qd_d,
        qdd_desired=qdd_d,
        wall_seconds=wall,
        metadata=metadata,
        stopped=stopped,
    )


def run_python_loop(plant: Plant, controller: Any, reference: Any, duration: float, metadata: RunMetadata) -> Run:
    """:func:`run_closed_loop` with one Python round trip per servo period: the reference."""
    dt = plant.config.timestep
    n = samples(plant, duration)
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
    counts = plant.warning_counts()
    stopped: Optional[str] = None
    done = n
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
        stopped = plant.bad_state(counts, (k + 1) * dt)
        if stopped is not None:
            done = k + 1
            break
    wall = clock() - start
    arrays = {
        "q": q,
        "qd": qd,
        "applied": applied,
        "command": command,
        "feedforward": feedforward,
        "feedback": feedback,
        "switching": switching,
        "saturated": saturated,
        "step_seconds": step_seconds,
    }
    return finish_run(arrays, faults, done, stopped, dt, reference, wall, metadata)
