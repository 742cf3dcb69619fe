"""Experiment records: what a run measured, commanded and logged, as numpy arrays.

One MCAP file per run (Foxglove opens it; see ``crates/record``), with channels
``/metadata``, ``/joint_state``, ``/reference``, ``/command`` and ``/controller_status``.
Times are integer nanoseconds since the run's ``t = 0`` (``time_ns``); ``t`` gives seconds.
Signals are ``(T, dof)`` float64 arrays; NaN marks a value that was not recorded.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Tuple, Union

import numpy as np

from . import _native

PathLike = Union[str, bytes, "os.PathLike[str]", "os.PathLike[bytes]"]

#: The record layout this version reads and writes.
FORMAT = "zerog-record/1"


def _span(time_ns: np.ndarray) -> str:
    if len(time_ns) == 0:
        return "no samples"
    return f"{len(time_ns)} samples, t = {time_ns[0] * 1e-9:g} .. {time_ns[-1] * 1e-9:g} s"


@dataclass
class RunMetadata:
    """What a run was: robot, URDF hash, controller, gains, mode, zerog version, start time."""

    robot: str
    joint_names: List[str]
    urdf_sha256: Optional[str] = None
    controller: str = ""
    gains: Dict[str, List[float]] = field(default_factory=dict)
    mode: str = ""
    #: Log time of t = 0 [ns since the Unix epoch]; None means "now" when written.
    start_time_ns: Optional[int] = None
    notes: Dict[str, str] = field(default_factory=dict)
    #: The drives between the logged joint state and the joints (``{"matrix": R by rows,
    #: "torque_constants": N m/A per motor or absent, "positions": "motor" or "joint"}``),
    #: applied by ``Experiment.from_record``; None for joint-side torques.
    drives: Optional[Dict[str, Any]] = None
    zerog_version: str = _native.__version__
    format: str = FORMAT

    @property
    def dof(self) -> int:
        return len(self.joint_names)

    @classmethod
    def for_model(
        cls,
        model: "_native.Model",
        controller: str = "",
        mode: str = "",
        gains: Optional[Dict[str, Any]] = None,
    ) -> "RunMetadata":
        """Metadata naming ``model``'s robot, joints and URDF hash."""
        return cls(
            robot=model.name,
            joint_names=model.joint_names,
            urdf_sha256=model.urdf_sha256,
            controller=controller,
            mode=mode,
            gains={k: np.atleast_1d(np.asarray(v, float)).tolist() for k, v in (gains or {}).items()},
        )

    def to_dict(self) -> Dict[str, Any]:
        d = {
            "format": self.format,
            "robot": self.robot,
            "dof": self.dof,
            "joint_names": list(self.joint_names),
            "urdf_sha256": self.urdf_sha256,
            "controller": self.controller,
            "gains": {k: [float(x) for x in v] for k, v in self.gains.items()},
            "mode": self.mode,
            "zerog_version": self.zerog_version,
            "notes": dict(self.notes),
        }
        if self.start_time_ns is not None:
            d["start_time_ns"] = int(self.start_time_ns)
        if self.drives is not None:
            d["drives"] = dict(self.drives)
        return d

    @classmethod
    def from_dict(cls, d: Dict[str, Any]) -> "RunMetadata":
        return cls(
            robot=d["robot"],
            joint_names=list(d["joint_names"]),
            urdf_sha256=d.get("urdf_sha256"),
            controller=d.get("controller", ""),
            gains={k: list(v) for k, v in d.get("gains", {}).items()},
            mode=d.get("mode", ""),
            start_time_ns=d.get("start_time_ns"),
            notes=dict(d.get("notes", {})),
            drives=d.get("drives"),
            zerog_version=d.get("zerog_version", ""),
            format=d.get("format", FORMAT),
        )


@dataclass(repr=False)
class JointStateLog:
    """The measured joint state: positions, velocities, measured torques (NaN if none)."""

    time_ns: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    tau: np.ndarray

    @property
    def t(self) -> np.ndarray:
        """Sample times [s]."""
        return self.time_ns * 1e-9

    def __repr__(self) -> str:
        return f"JointStateLog({_span(self.time_ns)})"


@dataclass(repr=False)
class ReferenceLog:
    """The desired trajectory as sampled by the controller."""

    time_ns: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray

    @property
    def t(self) -> np.ndarray:
        return self.time_ns * 1e-9

    def __repr__(self) -> str:
        return f"ReferenceLog({_span(self.time_ns)})"


@dataclass(repr=False)
class CommandLog:
    """The torque sent and its parts (NaN where not recorded), and the safety flags."""

    time_ns: np.ndarray
    tau: np.ndarray
    feedforward: np.ndarray
    feedback: np.ndarray
    switching: np.ndarray
    saturated: np.ndarray
    rate_limited: np.ndarray

    @property
    def t(self) -> np.ndarray:
        return self.time_ns * 1e-9

    def __repr__(self) -> str:
        return f"CommandLog({_span(self.time_ns)}, {int(self.saturated.any(axis=1).sum())} saturated)"


@dataclass(repr=False)
class StatusLog:
    """The controller's fault (None or a dict with kind, joint, message) and step timing [s]."""

    time_ns: np.ndarray
    fault: List[Optional[Dict[str, Any]]]
    step_duration: np.ndarray
    period: np.ndarray

    @property
    def t(self) -> np.ndarray:
        return self.time_ns * 1e-9

    def __repr__(self) -> str:
        faults = sum(f is not None for f in self.fault)
        return f"StatusLog({_span(self.time_ns)}, {faults} faulted)"


@dataclass(frozen=True)
class DamagedSpan:
    """A part of a record file that was damaged or skipped: what was wrong, where in the file
    (``bytes``, ``[start, end)``, None if not at one place) and the times [ns since t = 0]
    between which the lost samples lie (None: from the start / up to the end / unknown)."""

    reason: str
    bytes: Optional[Tuple[int, int]] = None
    start_ns: Optional[int] = None
    end_ns: Optional[int] = None

    @property
    def start(self) -> Optional[float]:
        """``start_ns`` in seconds."""
        return None if self.start_ns is None else self.start_ns * 1e-9

    @property
    def end(self) -> Optional[float]:
        """``end_ns`` in seconds."""
        return None if self.end_ns is None else self.end_ns * 1e-9


_CHANNELS = {
    "joint_state": JointStateLog,
    "reference": ReferenceLog,
    "command": CommandLog,
    "status": StatusLog,
}


@dataclass(repr=False)
class Record:
    """One run: its metadata and channels (``reference``, ``command``, ``status`` are None
    when the run did not log them). ``truncated`` is True for a file a crash cut short: what
    is here is its complete part. ``damaged`` is True when part of the file was damaged or
    skipped (only ``read_record(path, accept_gaps=True)`` returns such a record); ``damage``
    lists each part as a :class:`DamagedSpan`."""

    metadata: RunMetadata
    joint_state: JointStateLog
    reference: Optional[ReferenceLog] = None
    command: Optional[CommandLog] = None
    status: Optional[StatusLog] = None
    truncated: bool = False
    damage: List[DamagedSpan] = field(default_factory=list)

    @property
    def dof(self) -> int:
        return self.metadata.dof

    @property
    def damaged(self) -> bool:
        """True if part of the file was damaged or skipped (see ``damage``)."""
        return bool(self.damage)

    def to_dict(self) -> Dict[str, Any]:
        d: Dict[str, Any] = {"metadata": self.metadata.to_dict(), "truncated": self.truncated}
        for name in _CHANNELS:
            log = getattr(self, name)
            d[name] = None if log is None else dict(vars(log))
        return d

    @classmethod
    def from_dict(cls, d: Dict[str, Any]) -> "Record":
        def log(name: str) -> Any:
            return None if d.get(name) is None else _CHANNELS[name](**d[name])

        return cls(
            metadata=RunMetadata.from_dict(d["metadata"]),
            joint_state=log("joint_state"),
            reference=log("reference"),
            command=log("command"),
            status=log("status"),
            truncated=bool(d.get("truncated", False)),
            damage=[
                DamagedSpan(
                    reason=x["reason"],
                    bytes=None if x.get("bytes") is None else tuple(x["bytes"]),
                    start_ns=x.get("start_ns"),
                    end_ns=x.get("end_ns"),
                )
                for x in d.get("damage", [])
            ],
        )

    def __repr__(self) -> str:
        parts = [f"{self.metadata.robot!r}", f"dof={self.dof}"]
        if self.metadata.controller:
            parts.append(f"controller={self.metadata.controller!r} ({self.metadata.mode})")
        parts += [repr(getattr(self, n)) for n in _CHANNELS if getattr(self, n) is not None]
        if self.truncated:
            parts.append("truncated")
        if self.damage:
            parts.append(f"damaged: {len(self.damage)} part{'s' if len(self.damage) != 1 else ''}")
        return f"Record({', '.join(parts)})"


def read_record(path: PathLike, *, accept_gaps: bool = False) -> Record:
    """Reads an MCAP record. FileNotFoundError if there is no file, RecordError if it is not a
    regular file or not a zerog record (missing channel, unknown schema) or is damaged: the
    error names every damaged part. With ``accept_gaps=True`` a damaged file is read anyway,
    its damaged parts in ``Record.damage`` (``Record.damaged`` True). A file cut short is read
    either way, ``truncated`` True."""
    return Record.from_dict(_native.read_record(path, accept_gaps=accept_gaps))


def write_record(
    path: PathLike, record: Record, *, flush_interval: float = 1.0, compress: bool = True
) -> None:
    """Writes a record to an MCAP file."""
    _native.write_record(path, record.to_dict(), flush_interval=flush_interval, compress=compress)


def read_csv(path: PathLike) -> Record:
    """Reads a CSV record table (columns t_ns or t, q_1.., qd_1.., optional tau_1.., and the
    reference and command groups); metadata are placeholders."""
    return Record.from_dict(_native.read_csv(path))


def write_csv(path: PathLike, record: Record) -> None:
    """Writes the joint state, reference and command as one CSV table, a row per sample."""
    _native.write_csv(path, record.to_dict())


#: An MCAP record written step by step (see its stub for the methods).
RecordWriter = _native.RecordWriter
