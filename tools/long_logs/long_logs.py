"""The long-log table: identification time and peak memory for M = 10^4, 10^5, 10^6 samples
of the default robot (simulated Fourier motion at 1 kHz), per processing path.

    PYTHONPATH=python python tools/long_logs/long_logs.py [--sizes 10000 100000 1000000]

Paths: ``no filter`` (q, qd, qdd and tau given), ``filter`` (q and tau only: a 4th-order
20 Hz position filter, 100-sample borders, derivatives by differences), ``decimation`` (q,
qd, qdd, tau decimated by 10 to 100 Hz), ``several files`` (the no-filter log split into four
experiments identified together). Each case runs in a child process that loads the arrays
from .npy files and reports its own peak RSS (``ru_maxrss``), its RSS before loading
(interpreter, numpy and zerog), the input arrays' bytes, and the time of ``identify`` alone.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

PATHS = ("no filter", "filter", "decimation", "several files")
RATE = 1000.0


def _rss_kib() -> int:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    raise RuntimeError("no VmRSS in /proc/self/status")


def simulate(m: int, folder: Path) -> None:
    """Writes time, q, qd, qdd and tau of an M-sample Fourier motion of the default robot."""
    from zerog import FourierTrajectory, Model

    model = Model.default_robot()
    dof = model.dof
    rng = np.random.default_rng(3)
    trajectory = FourierTrajectory(
        0.5, rng.uniform(-0.5, 0.5, dof), rng.uniform(-0.3, 0.3, (dof, 5)), rng.uniform(-0.3, 0.3, (dof, 5))
    )
    t = np.arange(m) / RATE
    q, qd, qdd = trajectory.sample(t)
    tau = model.inverse_dynamics(q, qd, qdd)
    for name, a in (("time", t), ("q", q), ("qd", qd), ("qdd", qdd), ("tau", tau)):
        np.save(folder / f"{name}.npy", np.ascontiguousarray(a))


def child(folder: Path, path: str) -> None:
    """One case, in this (fresh) process: prints a JSON line."""
    from zerog import Experiment, Model, identify

    model = Model.default_robot()
    before = _rss_kib()
    names = ("time", "q", "tau") if path == "filter" else ("time", "q", "tau", "qd", "qdd")
    arrays = {n: np.load(folder / f"{n}.npy") for n in names}
    input_bytes = sum(a.nbytes for a in arrays.values())
    options: dict = {"check_excitation": False}
    if path == "filter":
        options.update(position_filter=(4, 20.0), border=100)
    elif path == "decimation":
        options.update(decimation=10)
    start = time.perf_counter()
    if path == "several files":
        m = len(arrays["time"])
        bounds = np.linspace(0, m, 5).astype(int)
        experiments = [
            Experiment(**{n: a[lo:hi] for n, a in arrays.items()}) for lo, hi in zip(bounds[:-1], bounds[1:])
        ]
    else:
        experiments = Experiment(**arrays)
    built = time.perf_counter()
    identification = identify(model, experiments, **options)
    done = time.perf_counter()
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    print(
        json.dumps(
            {
                "path": path,
                "samples": len(arrays["time"]),
                "experiment_s": built - start,
                "identify_s": done - built,
                "baseline_mib": before / 1024,
                "peak_mib": peak / 1024,
                "input_mib": input_bytes / 2**20,
                "rows": identification.rows,
                "ols_residual": identification.ols.relative_residual,
            }
        )
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sizes", type=int, nargs="+", default=[10_000, 100_000, 1_000_000])
    parser.add_argument("--child", nargs=2, metavar=("FOLDER", "PATH"), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        child(Path(args.child[0]), args.child[1])
        return
    print("| M | path | identify [s] | Experiment() [s] | peak RSS [MiB] | before loading [MiB] | input arrays [MiB] | (peak − before) / input |")
    print("|---|---|---|---|---|---|---|---|")
    for m in args.sizes:
        with tempfile.TemporaryDirectory(prefix="zerog-long-logs-") as tmp:
            folder = Path(tmp)
            simulate(m, folder)
            for path in PATHS:
                out = subprocess.run(
                    [sys.executable, __file__, "--child", str(folder), path],
                    capture_output=True,
                    text=True,
                    env=os.environ,
                )
                if out.returncode != 0:
                    print(f"| {m} | {path} | failed: {out.stderr.strip().splitlines()[-1]} | | | | | |")
                    continue
                r = json.loads(out.stdout.strip().splitlines()[-1])
                ratio = (r["peak_mib"] - r["baseline_mib"]) / r["input_mib"]
                print(
                    f"| {m} | {path} | {r['identify_s']:.3f} | {r['experiment_s']:.3f} | {r['peak_mib']:.0f} | "
                    f"{r['baseline_mib']:.0f} | {r['input_mib']:.0f} | {ratio:.2f} |",
                    flush=True,
                )


if __name__ == "__main__":
    main()
