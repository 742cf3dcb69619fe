"""This machine's QR rate against zerog's identification of a long log.

    PYTHONPATH=python python tools/long_logs/qr_flop_rate.py [--samples 1000000] [--threads 2]

Measures LAPACK's Householder QR (``numpy.linalg.qr(mode="r")``, i.e. dgeqrf through
numpy's BLAS/LAPACK) on a dense matrix of the identification's full shape (``M·dof`` rows ×
the layout's columns + 1), and on blocks of one joint's shape (``M`` rows × that joint's
columns + 1), the shape zerog's streamed QR factors: joint ``j``'s equations only involve the
parameters of links ``j..dof`` and joint ``j``'s own drive terms, so zerog factors one block
per joint instead of the dense matrix. Flops are Householder QR's ``2mn² − 2n³/3``. Then it
times zerog's ``identify`` (no filter, no decimation, ``qd``, ``qdd`` given) on the same
log and divides the QR flops zerog does by its whole time (regressor included): the
fraction of this machine's QR rate zerog reaches.

The dense matrix of 6·10^6 × 79 doubles is 3.8 GB: with ``--dense-rows`` the dense QR is
measured on fewer rows (the rate of a tall QR does not depend on the row count once the
matrix is far taller than wide) and the full-shape time is extrapolated from that rate.
"""

from __future__ import annotations

import argparse
import os
import time


def householder_flops(m: int, n: int) -> float:
    return 2.0 * m * n * n - 2.0 * n**3 / 3.0


def best_time(f, repeats: int) -> tuple[float, float]:
    """The shortest wall and thread-CPU time of `repeats` calls (the machine is shared)."""
    walls, cpus = [], []
    for _ in range(repeats):
        w, c = time.perf_counter(), time.process_time()
        f()
        walls.append(time.perf_counter() - w)
        cpus.append(time.process_time() - c)
    return min(walls), min(cpus)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--samples", type=int, default=1_000_000)
    parser.add_argument("--dense-rows", type=int, default=1_000_000, help="rows of the dense QR measured")
    parser.add_argument("--threads", type=int, default=2, help="BLAS threads (set before numpy loads)")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[var] = str(args.threads)
    import numpy as np

    from zerog import Experiment, FourierTrajectory, Model, identify

    model = Model.default_robot()
    dof = model.dof
    rng = np.random.default_rng(3)
    trajectory = FourierTrajectory(
        0.5, rng.uniform(-0.5, 0.5, dof), rng.uniform(-0.3, 0.3, (dof, 5)), rng.uniform(-0.3, 0.3, (dof, 5))
    )
    t = np.arange(args.samples) / 1000.0
    q, qd, qdd = trajectory.sample(t)
    tau = model.inverse_dynamics(q, qd, qdd)
    experiment = Experiment(t, q, tau, qd, qdd)
    ident = identify(model, experiment, check_excitation=False)  # also warms caches and pages
    wall, cpu = best_time(lambda: identify(model, experiment, check_excitation=False), args.repeats)

    columns = len(ident.parameter_names)
    per_link = columns // dof  # 10 inertial + the drive terms of its joint
    # Joint j (0-based) sees link j's parameters with its drive terms and the 10 inertial
    # ones of every link beyond it; + 1 for the torque column.
    joint_widths = [per_link + 10 * (dof - 1 - j) + 1 for j in range(dof)]
    zerog_flops = sum(householder_flops(args.samples, n) for n in joint_widths)
    dense_shape = (dof * args.samples, columns + 1)
    dense_flops = householder_flops(*dense_shape)

    a = np.asfortranarray(rng.standard_normal((args.dense_rows, columns + 1)))
    dense_wall, dense_cpu = best_time(lambda: np.linalg.qr(a, mode="r"), args.repeats)
    dense_rate = householder_flops(*a.shape) / dense_wall
    del a
    blocks = []
    for n in joint_widths:
        b = np.asfortranarray(rng.standard_normal((args.dense_rows, n)))
        bw, _ = best_time(lambda: np.linalg.qr(b, mode="r"), args.repeats)
        blocks.append((n, householder_flops(*b.shape) / bw))
        del b
    block_time = sum(householder_flops(args.samples, n) / r for n, r in blocks)

    load = os.getloadavg()[0]
    print(f"load average {load:.2f}; BLAS threads {args.threads}; M = {args.samples}, {dof} joints, {columns} parameters")
    print(f"LAPACK dgeqrf {args.dense_rows} x {columns + 1}: {dense_wall:.3f} s wall ({dense_cpu:.3f} s CPU), {dense_rate / 1e9:.2f} GFlop/s")
    for n, r in blocks:
        print(f"LAPACK dgeqrf {args.dense_rows} x {n}: {r / 1e9:.2f} GFlop/s")
    print(
        f"dense QR of {dense_shape[0]} x {dense_shape[1]}: {dense_flops:.3e} flops, "
        f"{dense_flops / dense_rate:.2f} s at that rate"
    )
    print(
        f"zerog's per-joint QR blocks {joint_widths} x {args.samples} rows: {zerog_flops:.3e} flops, "
        f"{block_time:.2f} s by LAPACK at the rates above"
    )
    print(
        f"zerog identify (regressor + streamed QR + OLS/WLS): {wall:.3f} s wall ({cpu:.3f} s CPU); "
        f"{zerog_flops / wall / 1e9:.2f} GFlop/s of QR work = {zerog_flops / wall / dense_rate:.0%} of the dense "
        f"LAPACK rate; {block_time / wall:.0%} of LAPACK's speed on the same blocks"
    )


if __name__ == "__main__":
    main()
