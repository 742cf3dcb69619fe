"""zerog-identify next to Pinocchio + SciPy on the same problems, in one go.

Runs `cargo bench --bench identify -- --json` (the Rust side), then the same problems in
Python and prints both and the ratios:

1. pipeline: M = 10 000 random states of the KR210, 78 columns (13 per link: Pinocchio's 10
   inertial ones permuted to zerog's order, armature, Coulomb, viscous): regressor stacking,
   SciPy's column-pivoted QR (rank), SciPy's lstsq on the base columns and %σ;
2. excitation: the same objective (ln cond of the base regressor on the same 100-point grid,
   the same base columns), the same linear limits and boundary elimination, the same start,
   solved by SciPy's SLSQP.

Usage: python tools/identify_peer/side_by_side.py   (from anywhere; needs cargo, and
tools/identify_peer/requirements.txt installed)
"""
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pinocchio as pin
import scipy.linalg
import scipy.optimize

ROOT = Path(__file__).resolve().parents[2]
URDF = ROOT / "crates/dynamics/data/kr210l150.urdf"
PIN_TO_ZEROG = [0, 1, 2, 3, 4, 5, 7, 6, 8, 9]
ARMATURE = [3.0, 3.0, 1.5, 0.3, 0.3, 0.1]
COULOMB = [40.0, 50.0, 30.0, 8.0, 6.0, 4.0]
VISCOUS = [60.0, 70.0, 40.0, 10.0, 8.0, 5.0]


def rust_results():
    out = subprocess.run(
        ["cargo", "bench", "--quiet", "--bench", "identify", "--", "--json"],
        cwd=ROOT, check=True, capture_output=True, text=True, env=os.environ,
    ).stdout
    return {r["case"]: r for r in (json.loads(l) for l in out.splitlines() if l.startswith("{"))}


def kr210():
    model = pin.buildModelFromUrdf(str(URDF))
    return model, model.createData()


def regressor_rows(model, data, q, qd, qdd, out):
    """Writes the 6 × 78 rows of one sample into `out`."""
    y = pin.computeJointTorqueRegressor(model, data, q, qd, qdd)
    n = model.nv
    for link in range(n):
        out[:, 13 * link : 13 * link + 10] = y[:, 10 * link : 10 * link + 10][:, PIN_TO_ZEROG]
        out[:, 13 * link + 10 : 13 * link + 13] = 0.0
        out[link, 13 * link + 10] = qdd[link]
        out[link, 13 * link + 11] = np.sign(qd[link])
        out[link, 13 * link + 12] = qd[link]


def pipeline(samples=10_000, tolerance=1e-8):
    model, data = kr210()
    n = model.nv
    rng = np.random.default_rng(7)
    low = np.where(np.isfinite(model.lowerPositionLimit), model.lowerPositionLimit, -np.pi)
    high = np.where(np.isfinite(model.upperPositionLimit), model.upperPositionLimit, np.pi)
    q = rng.uniform(low, high, (samples, n))
    qd = rng.uniform(-2.0, 2.0, (samples, n))
    qdd = rng.uniform(-5.0, 5.0, (samples, n))
    model.armature[:] = ARMATURE
    tau = np.array([pin.rnea(model, data, q[k], qd[k], qdd[k]) for k in range(samples)])
    tau += np.array(COULOMB) * np.sign(qd) + np.array(VISCOUS) * qd
    tau = tau.ravel() + 0.5 * rng.standard_normal(samples * n)
    t0 = time.perf_counter()
    w = np.empty((samples * n, 13 * n))
    for k in range(samples):
        regressor_rows(model, data, q[k], qd[k], qdd[k], w[n * k : n * (k + 1)])
    t1 = time.perf_counter()
    _, r, piv = scipy.linalg.qr(w, pivoting=True, mode="economic")
    diag = np.abs(np.diag(r))
    rank = int(np.sum(diag > tolerance * diag[0]))
    t2 = time.perf_counter()
    w1 = w[:, np.sort(piv[:rank])]
    pi, residual, _, _ = scipy.linalg.lstsq(w1, tau)
    t3 = time.perf_counter()
    sigma2 = float(residual) / (w1.shape[0] - rank) if np.ndim(residual) == 0 else float(np.sum((tau - w1 @ pi) ** 2)) / (w1.shape[0] - rank)
    r1 = scipy.linalg.qr(w1, mode="r")[0][:rank]
    inverse = scipy.linalg.solve_triangular(r1, np.eye(rank))
    std_percent = 100 * np.sqrt(sigma2 * np.sum(inverse**2, axis=1)) / np.abs(pi)
    t4 = time.perf_counter()
    return dict(rank=rank, stacking_s=t1 - t0, qr_s=t2 - t1, lstsq_s=t3 - t2, std_s=t4 - t3,
                total_s=t4 - t0, median_std_percent=float(np.median(std_percent)))


# --- excitation: the same parametrisation as crates/identify/src/excitation_design.rs ---

PAPER_Q = np.radians([153.0, 24.0, 40.0, 153.0, 90.0, 180.0])
PAPER_V = np.radians([296.0, 240.0, 310.0, 355.0, 267.0, 500.0])
PAPER_A = np.radians([1800.0, 1500.0, 1800.0, 1800.0, 1300.0, 3000.0])


def basis(w, harmonics, t, derivative):
    row = np.zeros(2 * harmonics + 1)
    for l in range(1, harmonics + 1):
        wl = w * l
        s, c = np.sin(wl * t), np.cos(wl * t)
        ra, rb = {"q": (s / wl, -c / wl), "v": (c, s), "a": (-wl * s, wl * c)}[derivative]
        row[l - 1], row[harmonics + l - 1] = ra, rb
    if derivative == "q":
        row[2 * harmonics] = 1.0
    return row


def coefficients(w, harmonics, start, z):
    """x = [a, b, q0] of one joint from its free coefficients (boundary conditions eliminated)."""
    x = np.zeros(2 * harmonics + 1)
    x[1:harmonics] = z[: harmonics - 1]
    x[harmonics + 1 : 2 * harmonics] = z[harmonics - 1 :]
    x[0] = -np.sum(x[1:harmonics])
    x[harmonics] = -np.sum(np.arange(2, harmonics + 1) * x[harmonics + 1 : 2 * harmonics])
    x[2 * harmonics] = start + np.sum(x[harmonics : 2 * harmonics] / (w * np.arange(1, harmonics + 1)))
    return x


def excitation(rust):
    model, data = kr210()
    n = model.nv
    w, harmonics, points, margin = rust["fundamental"], rust["harmonics"], rust["grid_points"], rust["margin"]
    independent = np.array(rust["independent"])
    k = 2 * harmonics - 2
    times = 2 * np.pi / w * np.arange(points) / points
    phi = {d: np.array([basis(w, harmonics, t, d) for t in times]) for d in "qva"}
    # Linear limits G z ≤ h, built like the Rust side (the maps z → x are affine).
    g_rows, h = [], []
    keep = 1.0 - margin
    for j in range(n):
        c0 = coefficients(w, harmonics, 0.0, np.zeros(k))
        basis_x = np.array([coefficients(w, harmonics, 0.0, e) - c0 for e in np.eye(k)]).T
        for d, lim in (("q", PAPER_Q[j]), ("v", PAPER_V[j]), ("a", PAPER_A[j])):
            m = phi[d] @ basis_x
            const = phi[d] @ c0
            for sign in (1.0, -1.0):
                row = np.zeros((points, n * k))
                row[:, j * k : (j + 1) * k] = sign * m
                g_rows.append(row)
                h.append(lim * keep - sign * const)
    g = np.vstack(g_rows)
    h = np.concatenate(h)

    def log_cond(z):
        rows = np.empty((points * n, 13 * n))
        xs = [coefficients(w, harmonics, 0.0, z[j * k : (j + 1) * k]) for j in range(n)]
        q = np.array([phi["q"] @ x for x in xs]).T
        qd = np.array([phi["v"] @ x for x in xs]).T
        qdd = np.array([phi["a"] @ x for x in xs]).T
        for i in range(points):
            regressor_rows(model, data, q[i], qd[i], qdd[i], rows[n * i : n * (i + 1)])
        s = np.linalg.svd(rows[:, independent], compute_uv=False)
        return float(np.log(s[0] / s[-1]))

    z0 = np.array(rust["start"])
    start = np.exp(log_cond(z0))
    t0 = time.perf_counter()
    result = scipy.optimize.minimize(
        log_cond, z0, method="SLSQP",
        constraints=[{"type": "ineq", "fun": lambda z: h - g @ z, "jac": lambda z: -g}],
        options={"maxiter": 100, "ftol": 1e-9},
    )
    seconds = time.perf_counter() - t0
    violation = float(np.max(g @ result.x - h))
    return dict(start_condition=float(start), condition=float(np.exp(result.fun)), seconds=seconds,
                iterations=int(result.nit), evaluations=int(result.nfev), violation=violation,
                message=str(result.message))


def main():
    print("running the Rust side: cargo bench --bench identify -- --json ...", flush=True)
    rust = rust_results()
    py = pipeline()
    r = rust["pipeline"]
    print(f"\npipeline, KR210, M = 10 000, 78 columns")
    print(f"  Python (Pinocchio + SciPy): stacking {py['stacking_s']:.3f} s, pivoted QR {py['qr_s']:.3f} s, "
          f"lstsq {py['lstsq_s']:.3f} s, %σ {py['std_s']:.3f} s, total {py['total_s']:.3f} s, rank {py['rank']}")
    print(f"  Rust (zerog-identify):      W + QR {r['assembly_and_qr_s']:.4f} s, base {r['base_s']:.4f} s, "
          f"OLS + %σ {r['ols_s']:.4f} s, total {r['total_s']:.4f} s, rank {r['rank']}")
    print(f"  ratio Python / Rust: {py['total_s'] / r['total_s']:.1f}x")
    e = rust["excitation"]
    print("\nexcitation, KR210, paper limits, same start (Python: SciPy SLSQP) ...", flush=True)
    pe = excitation(e)
    print(f"  start cond(W1): Rust {e['start_condition']:.1f}, Python {pe['start_condition']:.1f}")
    print(f"  Rust  (SCP, clarabel QPs): cond {e['condition']:.1f} in {e['seconds']:.2f} s, "
          f"{e['iterations']} iterations, fine-grid violation {e['fine_grid_violation']}")
    print(f"  SciPy (SLSQP):             cond {pe['condition']:.1f} in {pe['seconds']:.2f} s, "
          f"{pe['iterations']} iterations, {pe['evaluations']} evaluations, grid violation {pe['violation']:.2e} ({pe['message']})")
    print(f"  ratio: condition SciPy / Rust {pe['condition'] / e['condition']:.2f}, time SciPy / Rust {pe['seconds'] / e['seconds']:.1f}x")
    reached = next((t for t, c in e["history"] if c <= pe["condition"]), None)
    if reached is not None:
        print(f"  Rust reached SciPy's final cond {pe['condition']:.1f} after {reached:.2f} s: "
              f"{pe['seconds'] / reached:.1f}x sooner than SciPy")
    else:
        print("  Rust did not reach SciPy's final condition number")
    c = rust["consistent"]
    print(f"\nphysically consistent estimate (Rust): {c['seconds'] * 1e3:.1f} ms, {c['newton_steps']} Newton steps")
    print(f"TX40 real log, CSV to OLS (Rust): {rust['tx40']['seconds']:.2f} s")


if __name__ == "__main__":
    sys.exit(main())
