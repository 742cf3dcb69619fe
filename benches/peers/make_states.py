#!/usr/bin/env python3
"""Writes a states file for the peer benchmarks (pinocchio_bench and zerog's).

usage: make_states.py DOF NSTATES SEED OUT

Format: first line "dof nstates", then one line per state with 4*dof doubles
"q qd qdd tau" in zerog's coordinates (one angle per revolute or continuous
joint), drawn uniformly: q in [-1.5, 1.5], qd in [-2, 2], qdd in [-5, 5],
tau in [-100, 100].
"""

import sys

import numpy as np


def main(argv):
    if len(argv) != 5:
        sys.exit(__doc__)
    dof, n, seed, out = int(argv[1]), int(argv[2]), int(argv[3]), argv[4]
    if dof <= 0 or n <= 0:
        sys.exit("make_states.py: DOF and NSTATES must be positive")
    rng = np.random.default_rng(seed)
    cols = [
        rng.uniform(-1.5, 1.5, (n, dof)),
        rng.uniform(-2.0, 2.0, (n, dof)),
        rng.uniform(-5.0, 5.0, (n, dof)),
        rng.uniform(-100.0, 100.0, (n, dof)),
    ]
    states = np.hstack(cols)
    with open(out, "w") as f:
        f.write(f"{dof} {n}\n")
        for row in states:
            f.write(" ".join(repr(float(x)) for x in row) + "\n")


if __name__ == "__main__":
    main(sys.argv)
