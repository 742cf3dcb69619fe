#!/usr/bin/env python3
"""Speed of the bench's closed loop on the default robot (KR 210), next to its ceiling.

    scripts/python-package.sh            # build and install zerog into .venv
    .venv/bin/python tools/bench/closed_loop_speed.py [--duration 10] [--repeat 5]

For each controller (ground mode, the bench's default plant), the real-time factor of one run
(simulated seconds per wall-clock second) with the native loop and with the Python reference
loop, and MuJoCo's ``mj_step`` alone on the run's own motion (the native run's applied
torques replayed from the same start by ``zerog._native.mj_step_controls``, one C loop: the
ceiling; the constraint solver's work depends on the motion). "native part" is the native
loop's time per step minus that: the measurement model, the controller step and its torque
parts, the limits and the record. ``mj_step(model, data, nstep=N)`` with the arm held at rest
is printed first for reference. Each figure twice: from wall-clock time (what a user waits) and from the
thread's CPU time (``time.thread_time``: what the run costs, nearly blind to other processes
on a shared machine, which stretch the wall clock). Medians of ``--repeat`` runs.
"""

import argparse
import os
import platform
import time

import mujoco
import numpy as np

from zerog.bench.closed_loop import run_closed_loop
from zerog.bench.gains import CONTROLLERS, DesignRule, design_gains, joint_inertia
from zerog.bench.pipeline import _controller
from zerog.bench.trajectories import random_trajectory
from zerog.bench.native_loop import mujoco_library
from zerog.mujoco import BAD_STATE_WARNINGS, Plant, PlantConfig
from zerog.records import RunMetadata
import zerog


def reference(plant):
    model = plant.truth
    limits = zerog.excitation_limits(model)
    limits["start"] = np.zeros(plant.dof)
    return random_trajectory(limits, 0.5, 5, 0.5, seed=1)


def start(plant, ref):
    q0 = ref.sample(np.zeros(1))[0][0]
    plant.reset(q0, torque=plant.truth.gravity_torque(q0))


def run_once(plant, name, ref, duration, loop):
    """(wall, CPU) seconds per step of one run, and its applied torques; the CPU time includes
    the run's set-up (its noise and record arrays), a fraction of a per cent of it."""
    q_d = ref.sample(np.arange(0.0, 2.0, 1e-3))[0]
    gains = design_gains(joint_inertia(plant.truth, q_d) + plant.armature, np.full(plant.dof, 50.0), DesignRule())
    controller = _controller(name, plant.truth, ref, gains[name], "ground", plant.torque_limit)
    start(plant, ref)
    cpu = time.thread_time()
    run = run_closed_loop(plant, controller, ref, duration, RunMetadata.for_model(plant.truth), loop=loop)
    cpu = time.thread_time() - cpu
    if run.stopped:
        raise SystemExit(f"{name}, {loop} loop: the run stopped: {run.stopped}")
    return np.array([run.wall_seconds, cpu]) / len(run.time), run.applied


def mj_step_on(plant, ref, applied):
    """(wall, CPU) seconds per ``mj_step`` replaying ``applied`` from the run's start."""
    start(plant, ref)
    watched = [i for i, _ in BAD_STATE_WARNINGS]
    wall, cpu = time.perf_counter(), time.thread_time()
    done = zerog._native.mj_step_controls(plant.model, plant.data, mujoco_library(), mujoco.mj_version(), applied, watched)
    cpu, wall = time.thread_time() - cpu, time.perf_counter() - wall
    if done != len(applied):
        raise SystemExit(f"the replay stopped at a bad plant state after {done} of {len(applied)} steps")
    return np.array([wall, cpu]) / len(applied)


def mj_step_alone(plant, steps):
    plant.reset(np.zeros(plant.dof), torque=plant.truth.gravity_torque(np.zeros(plant.dof)))
    plant.data.ctrl[:] = plant.truth.gravity_torque(np.zeros(plant.dof))
    start, cpu = time.perf_counter(), time.thread_time()
    mujoco.mj_step(plant.model, plant.data, nstep=steps)
    return np.array([time.perf_counter() - start, time.thread_time() - cpu]) / steps


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=10.0, help="simulated seconds per run (default 10)")
    p.add_argument("--repeat", type=int, default=5, help="runs per figure, median taken (default 5)")
    p.add_argument("--python-duration", type=float, default=2.0, help="simulated seconds per Python-loop run (default 2)")
    a = p.parse_args()
    plant = Plant(config=PlantConfig())
    ref = reference(plant)
    dt = plant.config.timestep
    steps = int(round(a.duration / dt))
    print(f"machine: {platform.processor() or platform.machine()}, {platform.python_implementation()} {platform.python_version()}")
    print("load average at start: " + ", ".join(f"{x:.2f}" for x in os.getloadavg()))
    at_rest = np.median([mj_step_alone(plant, steps) for _ in range(a.repeat)], axis=0)

    def line(label, v):
        print(f"{label:<46}" + "".join(f"{c * 1e6:>12.2f} {dt / c:>7.0f}x  " for c in v))

    print(f"{'per step [us], real-time factor':<46} {'wall clock':>22} {'CPU time':>22}")
    line("mj_step alone, arm at rest", at_rest)
    for name in CONTROLLERS:
        # Each native run is followed at once by its ceiling on the same motion: the VM's speed
        # drifts between seconds, and a paired difference does not see that drift.
        pairs = []
        for _ in range(a.repeat):
            seconds, motion = run_once(plant, name, ref, a.duration, "native")
            pairs.append((seconds, mj_step_on(plant, ref, motion)))
        native = np.median([n for n, _ in pairs], axis=0)
        ceiling = np.median([c for _, c in pairs], axis=0)
        python = np.median(
            [run_once(plant, name, ref, a.python_duration, "python")[0] for _ in range(max(1, a.repeat // 2))], axis=0
        )
        line(f"{name}, mj_step alone on its motion", ceiling)
        line(f"{name}, native loop", native)
        line(f"{name}, python loop", python)
        part = np.median([n - c for n, c in pairs], axis=0)
        print(f"{'  native part (median of paired differences)':<46}" + "".join(f"{c * 1e6:>12.2f}           " for c in part))
    print("load average at end: " + ", ".join(f"{x:.2f}" for x in os.getloadavg()))

if __name__ == "__main__":
    main()
