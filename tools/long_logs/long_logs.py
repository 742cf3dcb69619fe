"""The long-log table: identification time and peak memory for M = 10^4, 10^5, 10^6 samples
of the default robot (simulated Fourier motion at 1 kHz), per processing path.

    PYTHONPATH=python python tools/long_logs/long_logs.py [--sizes 10000 100000 1000000]

Paths: ``no filter`` (q, qd, qdd and tau given), ``filter`` (q and tau only: a 4th-order
20 Hz position filter, 100-sample borders, derivatives by differences), ``decimation`` (q,
qd, qdd, tau decimated by 10 to 100 Hz), ``several files`` (the no-filter log split into four
experiments identified together), ``record on disk`` (the log written as an MCAP record with
zerog's writer, time, q, qd and tau, read by ``Experiment.from_record``; qdd by differences
of the measured qd; input = those four signals as float64). Each case runs in a child process that loads the arrays
from .npy files (or the record) and reports its own peak RSS (``VmHWM``), its RSS before loading
(interpreter, numpy and zerog), the input arrays' bytes, and the time of ``identify`` alone
(the record's reading is in the ``Experiment()`` column).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

PATHS = ("no filter", "filter", "decimation", "several files", "record on disk")
RATE = 1000.0


def _status_kib(field: str) -> int:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(f"{field}:"):
                return int(line.split()[1])
    raise RuntimeError(f"no {field} in /proc/self/status")


def _rss_kib() -> int:
    return _status_kib("VmRSS")


def _peak_rss_kib() -> int:
    # VmHWM is the peak of this process image's own memory. Not ru_maxrss: Linux carries the
    # peak of the image replaced by exec (here the parent's, holding the simulated log) into
    # it, which hides every child peak below the parent's.
    return _status_kib("VmHWM")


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
    from zerog.records import RecordWriter, RunMetadata

    with RecordWriter(folder / "log.mcap", RunMetadata.for_model(model).to_dict()) as writer:
        for k in range(m):
            writer.write_joint_state(float(t[k]), q[k], qd[k], tau[k])


def child(folder: Path, path: str) -> None:
    """One case, in this (fresh) process: prints a JSON line."""
    from zerog import Experiment, Model, identify

    model = Model.default_robot()
    before = _rss_kib()
    if path == "record on disk":
        samples = len(np.load(folder / "time.npy", mmap_mode="r"))
        arrays = {}
        # The signals the experiment takes from the record: time, q, qd, tau.
        input_bytes = samples * 8 * (1 + 3 * model.dof)
    else:
        names = ("time", "q", "tau") if path == "filter" else ("time", "q", "tau", "qd", "qdd")
        arrays = {n: np.load(folder / f"{n}.npy") for n in names}
        input_bytes = sum(a.nbytes for a in arrays.values())
        samples = len(arrays["time"])
    options: dict = {"check_excitation": False}
    if path == "filter":
        options.update(position_filter=(4, 20.0), border=100)
    elif path == "decimation":
        options.update(decimation=10)
    start = time.perf_counter()
    if path == "record on disk":
        experiments = Experiment.from_record(folder / "log.mcap")
    elif path == "several files":
        m = len(arrays["time"])
        bounds = np.linspace(0, m, 5).astype(int)
        experiments = [
            Experiment(**{n: a[lo:hi] for n, a in arrays.items()}) for lo, hi in zip(bounds[:-1], bounds[1:])
        ]
    else:
        experiments = Experiment(**arrays)
    built = time.perf_counter()
    cpu = time.process_time()
    identification = identify(model, experiments, **options)
    done = time.perf_counter()
    cpu = time.process_time() - cpu
    peak = _peak_rss_kib()
    print(
        json.dumps(
            {
                "path": path,
                "samples": samples,
                "experiment_s": built - start,
                "identify_s": done - built,
                "identify_cpu_s": cpu,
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
    print(f"load average {os.getloadavg()[0]:.2f} at the start")
    print(
        "| M | path | identify [s] | identify CPU (all threads) [s] | Experiment() [s] | peak RSS [MiB] | "
        "before loading [MiB] | input arrays [MiB] | (peak − before) / input |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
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
                    print(f"| {m} | {path} | failed: {out.stderr.strip().splitlines()[-1]} | | | | | | |")
                    continue
                r = json.loads(out.stdout.strip().splitlines()[-1])
                ratio = (r["peak_mib"] - r["baseline_mib"]) / r["input_mib"]
                print(
                    f"| {m} | {path} | {r['identify_s']:.3f} | {r['identify_cpu_s']:.3f} | {r['experiment_s']:.3f} | "
                    f"{r['peak_mib']:.0f} | "
                    f"{r['baseline_mib']:.0f} | {r['input_mib']:.0f} | {ratio:.2f} |",
                    flush=True,
                )


if __name__ == "__main__":
    main()
