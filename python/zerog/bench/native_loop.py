"""The closed loop of :mod:`zerog.bench.closed_loop` in native code: ``zerog._native.ServoLoop``
runs each servo period (measurement model, controller step and its torque parts, delay line,
torque limits, record rows) and calls MuJoCo's ``mj_step`` itself, with no Python in between.

Why it calls ``mj_step`` rather than installing MuJoCo's control callback
(``mujoco.set_mjcb_control``): that callback is one pointer for the whole process, so two
plants stepping at once in two threads would share it; the ``mj_step`` of the library the
``mujoco`` package has loaded is the same MuJoCo with no global state, so any number of runs
may step at once (each holds its own controller and MuJoCo data; the GIL is released while
it steps). The design is in ``crates/pybind/src/servo_loop.rs``.

Python drives the run in chunks of :data:`CHUNK_STEPS` periods: Ctrl-C
(``KeyboardInterrupt``) lands between chunks, and however the run ends (its end, a bad plant
state, an exception) the plant gets back its measurement and delay line as they are after the
steps run, so it can be used on as after the Python loop. The encoder noise of the whole run
is drawn before it starts (numpy, the plant's generator, in the Python loop's order): a run
that stops early has taken the stream of a whole run.
"""

from __future__ import annotations

import ctypes
import functools
import glob
import os
import time
from typing import Any, Dict, List, Optional

import mujoco  # type: ignore[import-untyped]
import numpy as np

from .. import _native
from ..mujoco import BAD_STATE_WARNINGS, Plant
from ..records import RunMetadata
from .closed_loop import Run, finish_run, samples

#: Servo periods per call into the native loop: a few milliseconds of wall time, so Ctrl-C
#: answers at once, for a call overhead that is a fraction of a per mille.
CHUNK_STEPS = 2000

#: MuJoCo's global callbacks; one written in Python needs the interpreter inside ``mj_step``.
_CALLBACK_GETTERS = (
    "get_mjcb_control",
    "get_mjcb_passive",
    "get_mjcb_act_bias",
    "get_mjcb_act_gain",
    "get_mjcb_act_dyn",
    "get_mjcb_sensor",
    "get_mjcb_time",
    "get_mjcb_contactfilter",
)


class NativeLoopUnavailable(RuntimeError):
    """The native loop cannot run here (no MuJoCo library file found, or a platform without
    ``dlopen``); ``loop="python"`` runs the same loop in Python."""


@functools.lru_cache(maxsize=1)
def mujoco_library() -> str:
    """The path of the MuJoCo C library the ``mujoco`` package loaded (in its folder)."""
    folder = os.path.dirname(mujoco.__file__)
    found = sorted(glob.glob(os.path.join(folder, "libmujoco.so*")) + glob.glob(os.path.join(folder, "libmujoco*.dylib")))
    if not found:
        raise NativeLoopUnavailable(f"no MuJoCo library (libmujoco.so*, libmujoco*.dylib) in {folder}")
    # Opening it here is a no-op for a library the package has loaded; it also loads it if the
    # package loaded it under another name, so that the native side can find it.
    ctypes.CDLL(found[0])
    return found[0]


def python_callbacks_installed() -> bool:
    """A MuJoCo global callback is installed (then the native loop keeps the GIL)."""
    return any(getattr(mujoco, g)() is not None for g in _CALLBACK_GETTERS if hasattr(mujoco, g))


def run_native_loop(plant: Plant, controller: Any, reference: Any, duration: float, metadata: RunMetadata) -> Run:
    """:func:`zerog.bench.closed_loop.run_closed_loop` in native code (same arguments, same
    :class:`Run`)."""
    if not hasattr(_native, "ServoLoop"):
        raise NativeLoopUnavailable("this build of zerog._native has no native closed loop; use loop='python'")
    if not isinstance(controller, _native.Controller):
        raise TypeError(
            f"controller: the native loop needs a zerog controller (zerog.Controller), got {type(controller).__name__}; "
            "use loop='python' for another kind"
        )
    if controller.dof != plant.dof:
        raise ValueError(f"controller: expected {plant.dof} joints like the plant, got {controller.dof}")
    dt = plant.config.timestep
    n = samples(plant, duration)
    noise = plant.take_noise(n) if plant.config.position_noise else None
    loop = _native.ServoLoop(
        plant.model,
        plant.data,
        mujoco_library(),
        int(mujoco.mj_version()),
        [int(i) for i in plant._qpos],
        dt,
        n,
        plant.torque_limit,
        plant.quantum,
        plant._keep,
        plant._gain,
        plant._q_measured,
        plant._q_previous,
        plant._qd_measured,
        plant._queue,
        plant._head,
        noise,
        [i for i, _ in BAD_STATE_WARNINGS],
    )
    release = not python_callbacks_installed()
    clock = time.perf_counter
    start = clock()
    try:
        while not loop.finished:
            loop.run(controller, CHUNK_STEPS, release)
    finally:
        wall = clock() - start
        plant.restore_servo_state(*loop.plant_state(), steps=loop.done)
    return _run(loop, n, plant.dof, dt, reference, wall, metadata)


def _run(loop: Any, n: int, dof: int, dt: float, reference: Any, wall: float, metadata: RunMetadata) -> Run:
    record = loop.record()
    done = loop.done
    arrays: Dict[str, np.ndarray] = {}
    for name in ("q", "qd", "applied", "command", "feedforward", "feedback", "switching", "saturated"):
        arrays[name] = record[name].reshape(done, dof)
    arrays["step_seconds"] = record["step_seconds"]
    faults: List[Optional[Dict[str, Any]]] = [None] * done
    for k, status in record["statuses"]:
        faults[k] = status.fault
    return finish_run(arrays, faults, done, loop.stopped, dt, reference, wall, metadata)
