#!/usr/bin/env python3
"""Speed of the bench's closed loop on the default robot (KR 210), next to its ceiling.

    scripts/python-package.sh            # build and install zerog into .venv
    .venv/bin/python tools/bench/closed_loop_speed.py [--duration 10] [--repeat 5]

For each controller (ground mode, the bench's default plant), the real-time factor of one run
(simulated seconds per wall-clock second) with the native loop and with the Python reference
loop, and MuJoCo's ``mj_step`` alone on the same plant (``mj_step(model, data, nstep=N)``:
one C loop, the ceiling). "native part" is the native loop's time per step minus
``mj_step``'s: the measurement model, the controller step and its torque parts, the limits
and the record. Each figure twice: from wall-clock time (what a user waits) and from the
thread's CPU time (``time.thread_time``: what the run costs, nearly blind to other processes
on a shared machine, which stretch the wall clock). Medians of ``--repeat`` runs.
"""

import argparse
import platform
import time

import mujoco
import numpy as np

from zerog.bench.closed_loop import run_closed_loop
from zerog.bench.gains import CONTROLLERS, DesignRule, design_gains, joint_inertia
from zerog.bench.pipeline import _controller
from zerog.bench.trajectories import random_trajectory
from zerog.mujoco import Plant, PlantConfig
from zerog.records import RunMetadata
import zerog


def reference(plant):
    model = plant.truth
    limits = zerog.excitation_limits(model)
    limits["start"] = np.zeros(plant.dof)
    return random_trajectory(limits, 0.5, 5, 0.5, seed=1)


def run_once(plant, name, ref, duration, loop):
    """(wall, CPU) seconds per step of one run; the CPU time includes the run's set-up (its
    noise and record arrays), a fraction of a per cent of it."""
    q_d = ref.sample(np.arange(0.0, 2.0, 1e-3))[0]
    gains = design_gains(joint_inertia(plant.truth, q_d) + plant.armature, np.full(plant.dof, 50.0), DesignRule())
    controller = _controller(name, plant.truth, ref, gains[name], "ground", plant.torque_limit)
    plant.reset(q_d[0], torque=plant.truth.gravity_torque(q_d[0]))
    cpu = time.thread_time()
    run = run_closed_loop(plant, controller, ref, duration, RunMetadata.for_model(plant.truth), loop=loop)
    cpu = time.thread_time() - cpu
    return np.array([run.wall_seconds, cpu]) / len(run.time)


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
    ceiling = np.median([mj_step_alone(plant, steps) for _ in range(a.repeat)], axis=0)
    print(f"{'per step [us], real-time factor':<34} {'wall clock':>22} {'CPU time':>22}")
    print(f"{'mj_step alone (the ceiling)':<34}" + "".join(f"{c * 1e6:>12.2f} {dt / c:>7.0f}x  " for c in ceiling))
    for name in CONTROLLERS:
        native = np.median([run_once(plant, name, ref, a.duration, "native") for _ in range(a.repeat)], axis=0)
        python = np.median(
            [run_once(plant, name, ref, a.python_duration, "python") for _ in range(max(1, a.repeat // 2))], axis=0
        )
        for label, v in ((f"{name}, native loop", native), (f"{name}, python loop", python)):
            print(f"{label:<34}" + "".join(f"{c * 1e6:>12.2f} {dt / c:>7.0f}x  " for c in v))
        part = native - ceiling
        print(f"{'  native part beside mj_step':<34}" + "".join(f"{c * 1e6:>12.2f}           " for c in part))

if __name__ == "__main__":
    main()
