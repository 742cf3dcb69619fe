"""The CPU cost of one campaign run, inside the native servo loop and outside it (BENCHMARKS.md,
"Robustness campaign"): the runs of a few plants made in this process one group after the
other, as a worker makes them, with ``ServoLoop.run`` wrapped to time it. CPU time
(``time.thread_time``: the native loop runs in the calling thread), best of ``--repeat``, so
the figure holds on a shared machine better than a wall time.

    PYTHONPATH=python python tools/campaign/run_cost.py --basis FOLDER [--plants 2] [--repeat 3]
        [--scenarios nominal,all,mass,payload]   (FOLDER: a campaign folder, whose basis is used)
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path
from typing import Any, List

from zerog import _native
from zerog.campaign.basis import basis_from_state
from zerog.campaign.executor import RUNS_PER_TASK
from zerog.campaign.folder import read_state
from zerog.campaign.runs import MODES, RunSpec, plant_groups, run_plant


class _TimedLoop:
    """``zerog._native.ServoLoop`` with the CPU time of its ``run`` calls added up."""

    native: Any = None  # the real class, set in main
    seconds = 0.0

    def __init__(self, *args: Any) -> None:
        self._loop = _TimedLoop.native(*args)

    def run(self, *args: Any) -> Any:
        start = time.thread_time()
        try:
            return self._loop.run(*args)
        finally:
            _TimedLoop.seconds += time.thread_time() - start

    def __getattr__(self, name: str) -> Any:
        return getattr(self._loop, name)


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--basis", required=True, help="a campaign folder whose basis (identification and gains) to use")
    p.add_argument("--plants", type=int, default=2)
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--scenarios", default="nominal,all,mass,payload")
    a = p.parse_args()
    state = read_state(Path(a.basis))
    if state is None:
        sys.exit(f"run_cost: {a.basis!r} holds no campaign state (campaign.json)")
    basis = basis_from_state(state["basis"])
    specs = [
        RunSpec(s, i, c, m)
        for s in a.scenarios.split(",")
        for i in range(a.plants)
        for c in basis.gains
        for m in MODES
    ]
    groups: List[List[RunSpec]] = plant_groups(specs, RUNS_PER_TASK)
    for g in groups[:1]:
        run_plant(basis, g)  # imports and first calls out of the figure
    _TimedLoop.native = _native.ServoLoop
    setattr(_native, "ServoLoop", _TimedLoop)
    best = None
    try:
        for _ in range(a.repeat):
            _TimedLoop.seconds = 0.0
            start = time.thread_time()
            for g in groups:
                run_plant(basis, g)
            total = time.thread_time() - start
            figure = (total / len(specs), _TimedLoop.seconds / len(specs))
            if best is None or figure[0] - figure[1] < best[0] - best[1]:
                best = figure
    finally:
        setattr(_native, "ServoLoop", _TimedLoop.native)
    assert best is not None
    print(f"{len(specs)} runs of {basis.duration:g} s, best of {a.repeat}, load average {os.getloadavg()[0]:.1f}:")
    print("| CPU per run | in ServoLoop.run | outside it |")
    print("|---:|---:|---:|")
    print(f"| {1e3 * best[0]:.1f} ms | {1e3 * best[1]:.1f} ms | {1e3 * (best[0] - best[1]):.1f} ms |")


if __name__ == "__main__":
    main()
