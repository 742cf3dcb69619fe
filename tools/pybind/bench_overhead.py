#!/usr/bin/env python3
"""Per-call cost of zerog's Python API next to Pinocchio's, on the default robot (KR210).

    scripts/python-package.sh            # build and install zerog into .venv
    .venv/bin/python tools/pybind/bench_overhead.py [--quick]

Reports, in microseconds per call (median of repeated timeit runs, so a busy neighbour on a
shared machine inflates the spread, not the median):
- one state: zerog `rnea` (new array, and `out=`), `PdPlus.step` (and `step_into`),
  against `pin.rnea` on the same URDF;
- 10 000 states: one batched zerog call against a Python loop over the Pinocchio call, for
  rnea, the mass matrix and the regressor.
"""

import argparse
import platform
import timeit
from pathlib import Path

import numpy as np
import pinocchio as pin

import zerog


def per_call(stmt, number, repeat):
    """Median seconds per call of `stmt` over `repeat` runs of `number` calls."""
    times = timeit.repeat(stmt, number=number, repeat=repeat)
    return float(np.median(times)) / number


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repetitions (a smoke run)")
    args = parser.parse_args()
    number, repeat, batch = (2_000, 3, 1_000) if args.quick else (50_000, 9, 10_000)

    model = zerog.Model.default_robot()
    n = model.dof
    # Pinocchio on the very URDF zerog embeds.
    urdf = Path(__file__).resolve().parents[2] / "crates/dynamics/data/kr210l150.urdf"
    pmodel = pin.buildModelFromUrdf(str(urdf))
    pdata = pmodel.createData()
    assert pmodel.nv == n

    rng = np.random.default_rng(0)
    q, qd, qdd = (rng.uniform(-1, 1, n) for _ in range(3))
    out = np.empty(n)
    np.testing.assert_allclose(model.rnea(q, qd, qdd), pin.rnea(pmodel, pdata, q, qd, qdd), rtol=1e-9)

    controller = zerog.PdPlus(model, zerog.Hold(q), 1e4, 1e3, torque_limit=np.inf)
    t = [0.0]

    def step():
        t[0] += 1e-3
        return controller.step(t[0], q, qd)

    def step_into():
        t[0] += 1e-3
        return controller.step_into(t[0], q, qd, out)

    rows = [
        ("zerog Model.dof (attribute, the floor)", lambda: model.dof),
        ("zerog rnea(q, qd, qdd)", lambda: model.rnea(q, qd, qdd)),
        ("zerog rnea(q, qd, qdd, out=out)", lambda: model.rnea(q, qd, qdd, out=out)),
        ("pin.rnea(model, data, q, v, a)", lambda: pin.rnea(pmodel, pdata, q, qd, qdd)),
        ("zerog PdPlus.step(t, q, qd)", step),
        ("zerog PdPlus.step_into(t, q, qd, out)", step_into),
        ("zerog mass_matrix(q)", lambda: model.mass_matrix(q)),
        ("pin.crba(model, data, q)", lambda: pin.crba(pmodel, pdata, q)),
    ]
    print(f"# {platform.processor() or platform.machine()}, Python {platform.python_version()}, "
          f"numpy {np.__version__}, pin {pin.__version__}, zerog {zerog.__version__}")
    print(f"# one state, {number} calls x {repeat} runs, median")
    print("| call | µs per call |")
    print("|---|---|")
    for name, f in rows:
        print(f"| {name} | {per_call(f, number, repeat) * 1e6:.2f} |")

    Q, QD, QDD = (rng.uniform(-1, 1, (batch, n)) for _ in range(3))

    def loop(f):
        return lambda: [f(Q[k], QD[k], QDD[k]) for k in range(batch)]

    pairs = [
        ("rnea", lambda: model.rnea(Q, QD, QDD), loop(lambda a, b, c: pin.rnea(pmodel, pdata, a, b, c))),
        ("mass matrix", lambda: model.mass_matrix(Q), loop(lambda a, b, c: pin.crba(pmodel, pdata, a))),
        (
            "regressor",
            lambda: model.regressor(Q, QD, QDD),
            loop(lambda a, b, c: pin.computeJointTorqueRegressor(pmodel, pdata, a, b, c)),
        ),
    ]
    runs = max(3, repeat // 3)
    print(f"\n# {batch} states, {runs} runs, median")
    print("| algorithm | zerog, one batched call [ms] | Python loop over Pinocchio [ms] | ratio |")
    print("|---|---|---|---|")
    for name, ours, theirs in pairs:
        a = per_call(ours, 1, runs) * 1e3
        b = per_call(theirs, 1, runs) * 1e3
        print(f"| {name} | {a:.2f} | {b:.2f} | {b / a:.1f}x |")


if __name__ == "__main__":
    main()
