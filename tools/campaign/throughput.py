"""The campaign's throughput with 1 and 2 Ray workers (BENCHMARKS.md, "Robustness campaign"): one small
campaign identifies the arm and tunes the gains, then the same runs are made again from that
basis (``--resume`` into a copy holding only the basis) with each worker count, so the
numbers are the run phase alone (Ray's start, the identification and the report are not in
them; the time to the first results, the workers' start-up, is, and is printed beside them).
It prints the JSON of each campaign's throughput and a Markdown table with the machine's load
average over the measurement (``os.getloadavg``: on a shared machine, say it with the figures).

    PYTHONPATH=python python tools/campaign/throughput.py [--plants 3] [--duration 10] [--scenarios nominal,all]
        [--workers 1,2] [--basis FOLDER]   (a campaign folder whose basis to reuse, kept; otherwise one is made and removed)
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import List

from zerog.campaign.folder import MARKER, STATE


def campaign(args: List[str]) -> None:
    subprocess.run([sys.executable, "-m", "zerog.campaign", "--no-figures", "--no-progress", *args], check=True)


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--plants", default="3")
    p.add_argument("--duration", default="10")
    p.add_argument("--scenarios", default="nominal,all")
    p.add_argument("--workers", default="1,2")
    p.add_argument("--basis", help="a campaign folder whose identification and gains to reuse")
    a = p.parse_args()
    root = Path(tempfile.mkdtemp(prefix="zerog-throughput-"))
    common = ["--duration", a.duration, "--scenarios", a.scenarios]
    if a.basis:
        base = Path(a.basis)
        common = ["--scenarios", a.scenarios]  # the basis's own duration
    else:
        base = root / "basis"
        campaign(["--out", str(base), "--plants", "1", "--scenarios", "nominal", "--duration", a.duration, "--workers", "2"])
    results = {}
    for workers in a.workers.split(","):
        folder = root / f"workers-{workers}"
        folder.mkdir()
        for name in (MARKER, STATE):
            shutil.copy(base / name, folder / name)
        before = os.getloadavg()[0]
        campaign(["--out", str(folder), "--resume", "--plants", a.plants, "--workers", workers, *common])
        results[workers] = json.loads((folder / "summary.json").read_text())["throughput"]
        results[workers]["load_average"] = [before, os.getloadavg()[0]]
    print(json.dumps(results, indent=1))
    print("| workers | runs | wall [s] | runs / min | simulated s / wall s | first results after [s] | load average (1 min, before-after) |")
    print("|---:|---:|---:|---:|---:|---:|---|")
    for workers, t in results.items():
        first = t.get("phases", {}).get("first_result")
        print(
            f"| {workers} | {t['runs']} | {t['seconds']:.1f} | {t['runs_per_minute']:.1f} | "
            f"{t['simulated_seconds_per_wall_second']:.1f} | {'' if first is None else f'{first:.1f}'} | "
            f"{t['load_average'][0]:.1f}-{t['load_average'][1]:.1f} |"
        )
    shutil.rmtree(root)


if __name__ == "__main__":
    main()
