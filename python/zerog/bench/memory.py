"""How much memory a bench run holds, and how much this machine has: checked before the run
starts, so a duration the machine cannot hold is an error naming both numbers instead of a
``MemoryError`` (or the kernel's out-of-memory kill) minutes into the run."""
from __future__ import annotations

import os
from typing import Optional

# Per sample and joint, a run keeps ten float64 series (the measurement, the applied and
# commanded torque and its three parts, the three desired series) and one bool flag; per
# sample the time, the step duration and a fault slot. Writing its record makes one more copy
# of about as much at a time (the record's arrays, then their encoding).
_KEPT_PER_JOINT = 10 * 8 + 1
_KEPT_PER_SAMPLE = 3 * 8
_TRANSIENT_FACTOR = 2


def run_bytes(dof: int, samples: int, runs: int) -> int:
    """Bytes the bench holds at its peak for ``runs`` closed-loop runs of ``samples`` samples
    (all runs are kept for the report; the record of one is being written)."""
    per_run = samples * (dof * _KEPT_PER_JOINT + _KEPT_PER_SAMPLE)
    return per_run * (runs + _TRANSIENT_FACTOR)


def available_bytes() -> Optional[int]:
    """Memory available to new allocations without swapping (Linux's ``MemAvailable``), or
    the free physical pages elsewhere; ``None`` where neither can be read."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None
