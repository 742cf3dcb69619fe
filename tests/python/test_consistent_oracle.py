"""clarabel as an outside oracle for zerog's physically consistent estimate.

zerog solves the physically consistent fit (crates/identify/src/physically_consistent.rs) with
its own primal-dual interior-point method, because clarabel's Rust PSD cones need a system
BLAS/LAPACK. Here the PyPI clarabel wheel (BLAS/LAPACK from SciPy) solves the very same conic
program, built from nothing but ``ident.compressed()`` and the prior model:

    min_y  ||A y - r||^2 + w ||y - y0||^2
    s.t.   J_i(y) PSD (the 4x4 pseudo-inertia of every link),  y_k >= 0 (Ia*, fc*, fv*),

with y_k = s_k x_k, s the column norms of R (unexcited columns at the median of the excited
ones), A = R / s, y0 = s * (prior parameters, drive columns 0) and w = max(prior_weight, 1e-12),
exactly as physically_consistent.rs. For clarabel the problem is divided by ||tau||^2 (then
every objective below is relative to ||tau||^2, the unit of zerog's stopping rule) and lifted
so that no constant cancels: v = [y / ||tau||, z, u], z = A y - r, u = y - y0 (zero cones),
objective ||z||^2 + w ||u||^2 through P. Dividing the objective by a constant, scaling the
variables or one link's whole PSD block by a positive number leaves the minimiser unchanged.

The data are a noisy simulated KR210 experiment (zerog's Python identification cannot express
the coupled wrist drive of the Stäubli TX40 real log, crates/identify/tests/staubli_tx40.rs,
so that log is not used here): exact torques of eq. (1) from ``inverse_dynamics`` on an
optimised excitation, plus Gaussian noise of the size crates/identify/tests/simulation.rs
uses, for a physical truth and for a truth the constraints must correct (a wrist link whose
centre of mass is too far out for its inertia, negative Coulomb friction on joint 4 and
viscous friction on joint 6), each with the default prior weight and a strong one.

What is checked, and why those tolerances (f is the objective relative to ||tau||^2):

- the oracle is trusted only at status Solved, with its gap below CLARABEL_TOL (on the hard
  cases, below a hundredth of zerog's target; the comparisons then use the gap it reaches);
  its dual objective L is a lower bound on the optimum f*;
- zerog stops when its duality gap (its objective minus its own dual bound) is below
  relative_gap (ZEROG_GAP = 1e-6) times the reference objective f_ref, the unconstrained
  optimum of f (floored at 1e-8), so f_zerog - f* <= 1e-6 f_ref: asserted against clarabel's
  L, the independent lower bound; and clarabel's optimum may not be worse than zerog's beyond
  its own tolerance. Since f* >= f_ref, this is an agreement of 1e-6 of the objective;
- the problem is strongly convex in the metric M = A^T A + w I, so every feasible y has
  f(y) - f* >= ||y - y*||_M^2: the two solutions are at most
  B = sqrt(f_zerog - L) + sqrt(f_clarabel - L) apart in that norm, and each parameter at most
  B sqrt((M^-1)_kk). That is the parameter tolerance the conditioning allows: w = 1e-6 holds
  the directions the data cannot see so loosely (cond(M) ~ 1e7) that, with both solvers within
  their stopping rules, Ia2 may be 7.3 in one and 2.7 kg m^2 in the other (its bound: 18) while
  the predicted torques agree to ~1e-7 of ||tau||; with w = 1e-2 the parameters agree to ~1e-3;
- both solutions are feasible: zerog strictly (its iterates stay interior), clarabel to
  FEASIBILITY;
- the oracle's checks reject a perturbed zerog solution (test_the_oracle_rejects_...).

The solvers' times are printed (no assertions on them).
"""
import time
from pathlib import Path

import clarabel
import numpy as np
import pytest
import scipy.sparse as sparse

import zerog

# ConsistentOptions::default().relative_gap, the stopping rule behind ident.consistent(): the
# duality gap (zerog's objective minus its dual's lower bound) relative to the reference
# objective, the unconstrained optimum of f floored at 1e-8 of ||tau||^2 (consistent_problem).
ZEROG_GAP = 1e-6
# The objective and the bound are sums of O(1) terms in float64 (relative to ||tau||^2).
ROUNDING_F = 1e-14
# clarabel's gap and feasibility tolerances, tightened from the default 1e-8 so that the oracle
# is a hundred times sharper than zerog's own stopping rule (it reaches them in ~16 steps).
CLARABEL_TOL = 1e-12
# Smallest pseudo-inertia eigenvalue allowed, relative to the largest, and the most negative
# armature/friction allowed relative to ||tau|| / s_k: clarabel's primal residual is ~1e-15,
# so 1e-9 is only a guard against rounding in the 4x4 eigenvalues.
FEASIBILITY = 1e-9
# Rounding in the energy-norm bound: f is summed from O(1) terms in float64.
ROUNDING = 1e-9
NOISE = np.array([20.0, 20.0, 10.0, 2.0, 2.0, 1.0])  # N m, as crates/identify/tests/simulation.rs
SAMPLES = 1500


def pseudo_inertia_basis():
    """dJ/dp for m, mx, my, mz, Ixx, Ixy, Ixz, Iyy, Iyz, Izz, as physically_consistent.rs:
    J = [[1/2 tr(I) 1 - I, h], [h^T, m]] with I about the joint origin."""
    e = np.zeros((10, 4, 4))
    e[0][3, 3] = 1.0
    for k in range(3):
        e[1 + k][k, 3] = e[1 + k][3, k] = 1.0
    for k, axis in ((4, 0), (7, 1), (9, 2)):
        for i in range(3):
            e[k][i, i] = -0.5 if i == axis else 0.5
    for k, (i, j) in ((5, (0, 1)), (6, (0, 2)), (8, (1, 2))):
        e[k][i, j] = e[k][j, i] = -1.0
    return e


BASIS = pseudo_inertia_basis()


def svec(m):
    """clarabel's PSDTriangleConeT vector of a symmetric matrix: the upper triangle by columns,
    off-diagonal entries times sqrt(2)."""
    n = m.shape[0]
    return np.array([m[i, j] * (1.0 if i == j else np.sqrt(2.0)) for j in range(n) for i in range(j + 1)])


def pseudo_inertia(x, link):
    return np.einsum("k,kij->ij", x[13 * link : 13 * link + 10], BASIS)


def smallest_eigenvalues(x, links):
    return np.array([np.linalg.eigvalsh(pseudo_inertia(x, i))[0] for i in range(links)])


def consistent_problem(ident, prior, prior_weight):
    """The problem of physically_consistent.rs, from the compressed equations."""
    big_r, r = ident.compressed()
    n = big_r.shape[1]
    norms = np.linalg.norm(big_r, axis=0)
    seen = norms > 1e-9 * norms.max()
    excited = np.sort(norms[seen])
    median = excited[len(excited) // 2] if len(excited) else 1.0
    scale = np.where(seen, norms, median)
    x_prior = np.zeros(n)
    x_prior[: prior.parameters.size] = prior.parameters
    nonnegative = [c for c, name in enumerate(ident.parameter_names) if name.startswith(("Ia", "fc", "fv"))]
    tau_norm = np.linalg.norm(r)  # = ||tau||: the QR keeps the norm of the torque column
    a = big_r / scale
    weight = max(prior_weight, 1e-12)
    metric = a.T @ a + weight * np.eye(n)
    y0 = x_prior * scale / tau_norm
    y_free = np.linalg.solve(metric, a.T @ (r / tau_norm) + weight * y0)
    f_free = np.sum((a @ y_free - r / tau_norm) ** 2) + weight * np.sum((y_free - y0) ** 2)
    return {
        "R": big_r, "r": r, "a": a, "scale": scale, "tau_norm": tau_norm, "weight": weight,
        "reference": max(f_free, 1e-8),
        "y0": x_prior * scale / tau_norm, "nonnegative": nonnegative, "links": prior.dof,
        # The metric of strong convexity, in y / ||tau||.
        "metric": a.T @ a + weight * np.eye(n),
    }


def normalised(pb, x):
    """y / ||tau|| of a parameter vector x."""
    return x * pb["scale"] / pb["tau_norm"]


def objective(pb, x):
    """The objective at x, relative to ||tau||^2."""
    y = normalised(pb, x)
    return np.sum((pb["a"] @ y - pb["r"] / pb["tau_norm"]) ** 2) + pb["weight"] * np.sum((y - pb["y0"]) ** 2)


def solve_with_clarabel(pb, tolerance=CLARABEL_TOL):
    """The same program for clarabel; returns x, clarabel's solution and the wall time of
    setup + solve."""
    a, k, n, tn = pb["a"], pb["a"].shape[0], pb["a"].shape[1], pb["tau_norm"]
    columns = 2 * n + k
    p = sparse.block_diag(
        [sparse.csc_matrix((n, n)), 2.0 * sparse.eye(k), 2.0 * pb["weight"] * sparse.eye(n)], format="csc"
    )
    rows = [
        sparse.hstack([-sparse.csc_matrix(a), sparse.eye(k), sparse.csc_matrix((k, n))]),  # z = A y - r
        sparse.hstack([-sparse.eye(n), sparse.csc_matrix((n, k)), sparse.eye(n)]),  # u = y - y0
    ]
    rhs = [-pb["r"] / tn, -pb["y0"]]
    cones = [clarabel.ZeroConeT(k + n)]
    for link in range(pb["links"]):
        # s = svec(J(x)) with x_k = ||tau|| y_k / s_k, the block scaled to a largest entry of 1.
        block = np.column_stack([svec(BASIS[c]) * tn / pb["scale"][13 * link + c] for c in range(10)])
        rows_link = np.zeros((10, columns))
        rows_link[:, 13 * link : 13 * link + 10] = -block / np.abs(block).max()
        rows.append(sparse.csc_matrix(rows_link))
        rhs.append(np.zeros(10))
        cones.append(clarabel.PSDTriangleConeT(4))
    nn = pb["nonnegative"]
    rows_nn = np.zeros((len(nn), columns))
    rows_nn[np.arange(len(nn)), nn] = -1.0
    rows.append(sparse.csc_matrix(rows_nn))
    rhs.append(np.zeros(len(nn)))
    cones.append(clarabel.NonnegativeConeT(len(nn)))
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.tol_gap_abs = settings.tol_gap_rel = settings.tol_feas = tolerance
    settings.tol_ktratio = min(1e-6, 1e4 * tolerance)  # the default 1e-6 at the default 1e-8
    a_cone, b_cone = sparse.vstack(rows, format="csc"), np.concatenate(rhs)
    start = time.perf_counter()
    solution = clarabel.DefaultSolver(p, np.zeros(columns), a_cone, b_cone, cones, settings).solve()
    seconds = time.perf_counter() - start
    x = np.array(solution.x)[:n] * tn / pb["scale"]
    return x, solution, seconds


def check_feasible(pb, x, what):
    """Every pseudo-inertia PSD and every armature/friction >= 0, to FEASIBILITY."""
    for link in range(pb["links"]):
        eig = np.linalg.eigvalsh(pseudo_inertia(x, link))
        assert eig[0] >= -FEASIBILITY * abs(eig[-1]), f"{what}: link {link + 1} pseudo-inertia eigenvalues {eig}"
    y = normalised(pb, x)[pb["nonnegative"]]
    assert y.min() >= -FEASIBILITY, f"{what}: a negative armature or friction ({y.min():.3e} ||tau||/s)"


def check_against_oracle(pb, x, x_oracle, oracle):
    """The objective and parameter bounds of the module docstring; returns what was measured."""
    lower = oracle.obj_val_dual
    # What clarabel certifies: its objective is within its gap of the optimum.
    oracle_gap = max(CLARABEL_TOL, oracle.obj_val - oracle.obj_val_dual)
    f, f_oracle = objective(pb, x), objective(pb, x_oracle)
    assert f - lower <= ZEROG_GAP * pb["reference"] + oracle_gap + ROUNDING_F, (
        f"zerog's objective {f:.12e} is {f - lower:.3e} above clarabel's lower bound {lower:.12e}"
    )
    assert f_oracle - f <= oracle_gap, f"clarabel's optimum {f_oracle:.12e} is worse than {f:.12e}"
    d = normalised(pb, x) - normalised(pb, x_oracle)
    bound = np.sqrt(max(f - lower, 0.0)) + np.sqrt(max(f_oracle - lower, 0.0)) + ROUNDING
    distance = np.sqrt(d @ pb["metric"] @ d)
    assert distance <= bound, f"||y - y_clarabel||_M = {distance:.3e} > {bound:.3e}"
    per_parameter = bound * np.sqrt(np.diag(np.linalg.inv(pb["metric"])))
    worst = int(np.argmax(np.abs(d) / per_parameter))
    assert abs(d[worst]) <= per_parameter[worst], f"parameter {worst}: {abs(d[worst]):.3e} > {per_parameter[worst]:.3e}"
    return {
        "f": f, "f_oracle": f_oracle, "lower": lower, "distance": distance, "bound": bound,
        "worst_ratio": abs(d[worst]) / per_parameter[worst],
        "torque_difference": np.linalg.norm(pb["a"] @ d),  # ||W (x - x_clarabel)|| / ||tau||
    }


def best_of(runs, solve):
    best = None
    for _ in range(runs):
        start = time.perf_counter()
        result = solve()
        seconds = time.perf_counter() - start
        best = (result, seconds) if best is None or seconds < best[1] else best
    return best


def experiment(model, design, truth, correction=None, seed=1):
    """One period of ``design`` on ``truth``, torques of eq. (1) plus noise."""
    t = np.linspace(0.0, design.period, SAMPLES, endpoint=False)
    q, qd, qdd = design.reference().sample(t)
    tau = truth.inverse_dynamics(q, qd, qdd)
    if correction is not None:
        tau = tau - correction.friction_torque(qd)
    tau = tau + np.random.default_rng(seed).normal(size=tau.shape) * NOISE
    return zerog.identify(model, zerog.Experiment(t, q, tau, qd=qd, qdd=qdd))


@pytest.fixture(scope="module")
def model():
    return zerog.Model.default_robot()


def kr210_identifications(model):
    """The two noisy KR210 experiments, identified with ``model`` (also used by
    tools/identify_peer/consistent_vs_clarabel.py)."""
    design = zerog.design_excitation(model, max_iterations=5, seed=3)
    p = model.parameters.reshape(6, 13).copy()
    p[:, 10:] = [[5.0, 40.0, 20.0]] * 6  # armature, Coulomb and viscous friction to find
    physical = model.copy()
    physical.parameters = p.ravel()
    # Not physical: link 6's centre of mass 0.24 m off its axis with its tiny wrist inertia (its
    # pseudo-inertia has eigenvalue -0.34), and fc4 = -5 N m, fv6 = -2 N m s (the Python model
    # refuses negative friction, so those are subtracted as the friction of a second model).
    p[5, 1], p[3, 11], p[5, 12] = -1.5, 0.0, 0.0
    wrong = model.copy()
    wrong.parameters = p.ravel()
    negative = model.copy()
    friction = np.zeros((6, 13))
    friction[:, :10] = p[:, :10]
    friction[3, 11], friction[5, 12] = 5.0, 2.0
    negative.parameters = friction.ravel()
    assert smallest_eigenvalues(wrong.parameters, 6)[5] < -0.3
    return {
        "physical": experiment(model, design, physical),
        "inconsistent": experiment(model, design, wrong, correction=negative),
    }


@pytest.fixture(scope="module")
def identifications(model):
    return kr210_identifications(model)


def test_the_conventions_match_clarabel_and_zerog(model):
    """svec is clarabel's convention (max t s.t. S - t 1 PSD is S's smallest eigenvalue), and
    the pseudo-inertia basis is zerog's (the prior's eigenvalues as physical_consistency)."""
    rng = np.random.default_rng(0)
    g = rng.normal(size=(4, 4))
    s = g + g.T
    # variables (t); s_cone = svec(S) - t svec(1) in the PSD cone; minimise -t.
    a = sparse.csc_matrix(svec(np.eye(4)).reshape(-1, 1))
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    solution = clarabel.DefaultSolver(
        sparse.csc_matrix((1, 1)), np.array([-1.0]), a, svec(s), [clarabel.PSDTriangleConeT(4)], settings
    ).solve()
    assert str(solution.status) == "Solved"
    np.testing.assert_allclose(solution.x[0], np.linalg.eigvalsh(s)[0], rtol=1e-7)
    report = zerog.physical_consistency(model, 10)
    ours = np.array([np.linalg.eigvalsh(pseudo_inertia(model.parameters, i)) for i in range(6)])
    np.testing.assert_allclose(ours, report["pseudo_inertia_eigenvalues"], rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("prior_weight", [1e-6, 1e-2])
@pytest.mark.parametrize("case", ["physical", "inconsistent"])
def test_zerog_matches_clarabel(identifications, model, case, prior_weight, capsys):
    ident = identifications[case]
    pb = consistent_problem(ident, model, prior_weight)
    estimate, zerog_seconds = best_of(3, lambda: ident.consistent(model, prior_weight=prior_weight))
    (x_oracle, oracle, clarabel_seconds), _ = best_of(3, lambda: solve_with_clarabel(pb))
    x = np.asarray(estimate.parameters)
    # At 1e-12 clarabel's residuals sit at the limit of double precision on these programs:
    # on the inconsistent one it may stop at AlmostSolved with a duality gap of 1e-13 (seen
    # after a 1-ulp change in the dynamics). What the comparison needs from it, the gap and the
    # feasibility of its solution, is asserted on its own below.
    assert str(oracle.status) in ("Solved", "AlmostSolved")
    assert oracle.obj_val - oracle.obj_val_dual <= CLARABEL_TOL
    assert estimate.relative_gap <= ZEROG_GAP
    # The same data term: zerog's reported residual is ||R x - r|| / ||tau|| of compressed().
    np.testing.assert_allclose(
        estimate.relative_residual, np.linalg.norm(pb["R"] @ x - pb["r"]) / pb["tau_norm"], rtol=1e-9
    )

    m = check_against_oracle(pb, x, x_oracle, oracle)

    # Feasible: zerog strictly inside (and its eigenvalues are those of our J), clarabel to
    # FEASIBILITY.
    ours = smallest_eigenvalues(x, pb["links"])
    reported = np.asarray(estimate.smallest_pseudo_inertia_eigenvalue)
    assert np.all(reported > 0) and np.all(x[pb["nonnegative"]] > 0)
    np.testing.assert_allclose(ours, reported, rtol=1e-9, atol=1e-12)
    check_feasible(pb, x, "zerog")
    check_feasible(pb, x_oracle, "clarabel")

    # Without the constraints the optimum would be lower by this much (relative to ||tau||^2).
    y_free = np.linalg.solve(pb["metric"], pb["a"].T @ (pb["r"] / pb["tau_norm"]) + pb["weight"] * pb["y0"])
    constraint_cost = m["f_oracle"] - objective(pb, y_free * pb["tau_norm"] / pb["scale"])
    first = pb["R"].shape[0] + x.size  # clarabel's z follows the cones: zero, 6 PSD, non-negative
    psd_duals = [np.linalg.norm(oracle.z[first + 10 * i : first + 10 * i + 10]) for i in range(6)]
    active_psd = [i + 1 for i, z in enumerate(psd_duals) if z > 1e-7]
    nn_duals = np.array(oracle.z[-len(pb["nonnegative"]) :])
    active_bounds = [ident.parameter_names[pb["nonnegative"][i]] for i in np.flatnonzero(nn_duals > 1e-7)]
    if case == "inconsistent":
        # The constraints cost a hundred times zerog's tolerance or more (~1e-7 of ||tau||^2,
        # against a tolerance of 1e-6 f_ref ~ 1e-11).
        # The unconstrained fit shows the truth's violations (link 6's pseudo-inertia, fc4 and
        # fv6 negative), both solutions repair them (feasibility, checked above), and the
        # friction bounds bind (convexity guarantees that some constraint the unconstrained
        # fit violates binds; the friction columns are excited on their own). Link 6's cone
        # need not bind: with fc4 and fv6 held at zero the optimum may sit strictly inside it,
        # and does for some excitations (the design is seeded, but its SCP path moves with the
        # last bits of the regressor, so a change of the dynamics' rounding gives another
        # excitation: in one link 6 binds at both prior weights, in the next only at 1e-2).
        assert constraint_cost > 1e2 * ZEROG_GAP * pb["reference"]
        x_free = y_free * pb["tau_norm"] / pb["scale"]
        names = list(ident.parameter_names)
        assert smallest_eigenvalues(x_free, 6)[5] < 0
        assert x_free[names.index("fc4")] < 0 and x_free[names.index("fv6")] < 0
        assert {"fc4", "fv6"} <= set(active_bounds)

    scale = np.maximum(np.abs(x_oracle), 1e-3 * np.abs(x_oracle).max())
    relative = np.abs(x - x_oracle) / scale
    worst = int(np.argmax(relative))
    with capsys.disabled():
        print(
            f"\n[{case}, prior_weight {prior_weight:g}] zerog {zerog_seconds * 1e3:.1f} ms "
            f"({estimate.newton_steps} Newton steps, gap {estimate.relative_gap:.1e}), clarabel "
            f"{clarabel_seconds * 1e3:.1f} ms (solve {oracle.solve_time * 1e3:.1f} ms, {oracle.iterations} "
            f"iterations)\n  f/||tau||^2: zerog {m['f']:.12e}, clarabel {m['f_oracle']:.12e}, dual "
            f"{m['lower']:.12e}; zerog - clarabel {m['f'] - m['f_oracle']:.2e} (relative "
            f"{(m['f'] - m['f_oracle']) / m['f_oracle']:.1e}, allowed "
            f"{(ZEROG_GAP * pb['reference'] + CLARABEL_TOL) / m['f_oracle']:.1e})\n  ||dy||_M {m['distance']:.2e} "
            f"<= {m['bound']:.2e}, worst parameter at {m['worst_ratio']:.2f} of its bound; torque "
            f"difference {m['torque_difference']:.1e} of ||tau||; largest parameter difference "
            f"{ident.parameter_names[worst]} {x[worst]:.6g} vs {x_oracle[worst]:.6g} ({relative[worst]:.1e})"
            f"\n  smallest pseudo-inertia eigenvalue zerog {ours.min():.2e}, clarabel "
            f"{smallest_eigenvalues(x_oracle, 6).min():.2e}; constraints cost {constraint_cost:.1e}, active: "
            f"PSD links {active_psd}, bounds {active_bounds}"
        )


def test_the_oracle_rejects_a_wrong_solution(identifications, model):
    """The checks can fail: a feasible zerog solution scaled by 1 + 1e-4 (objective 1e-8 of
    ||tau||^2 too high), one moved along the least identifiable direction by ten times the
    parameter bound, and one with link 6's mass lowered until its pseudo-inertia is not PSD."""
    ident = identifications["inconsistent"]
    pb = consistent_problem(ident, model, 1e-6)
    x = np.asarray(ident.consistent(model).parameters)
    x_oracle, oracle, _ = solve_with_clarabel(pb)
    check_against_oracle(pb, x, x_oracle, oracle)  # the unperturbed solution passes
    with pytest.raises(AssertionError, match="above clarabel's lower bound"):
        check_against_oracle(pb, x * (1.0 + 1e-4), x_oracle, oracle)
    # The metric's weakest direction, normalised to ||.||_M = 10 B: the objective rises by
    # ~100 B^2 (above the gap bound) even though the data barely see it.
    eigenvalues, vectors = np.linalg.eigh(pb["metric"])
    bound = check_against_oracle(pb, x, x_oracle, oracle)["bound"]
    step = vectors[:, 0] * 10 * bound / np.sqrt(eigenvalues[0])
    with pytest.raises(AssertionError, match="above clarabel's lower bound"):
        check_against_oracle(pb, x + step * pb["tau_norm"] / pb["scale"], x_oracle, oracle)
    # Link 6 at half the mass its first moment needs (m >= h^T Sigma^-1 h for J PSD).
    j = pseudo_inertia(x, 5)
    lighter = x.copy()
    lighter[13 * 5] = 0.5 * j[:3, 3] @ np.linalg.solve(j[:3, :3], j[:3, 3])
    with pytest.raises(AssertionError, match="link 6 pseudo-inertia"):
        check_feasible(pb, lighter, "perturbed zerog")


# ---------------------------------------------------------------------------------------------
# Hard cases: real or realistic logs, where the barrier method zerog used before stalled. The
# same kinds of data as crates/identify/tests/hard_cases.rs (built here in NumPy; Python's
# identify has no coupled-drive column, so the TX40 runs with torque offsets only and the
# wrist drive's inertia and friction are unmodelled torque). Each case returns the
# identification, the prior and the prior weight; more cases are one entry of HARD_CASES.

REPO = Path(__file__).resolve().parents[2]
TX40 = REPO / "crates/identify/tests/data/staubli_tx40"
PANDA_URDF = REPO / "crates/dynamics/tests/fixtures/urdf/panda.urdf"


def tx40_identification():
    """The real TX40 log as its README processes it (crates/identify/tests/support/tx40.rs):
    joint side through the gear ratios and the coupled wrist, MDH offsets, 100 Hz position
    filter, decimation to 50 Hz, slow rows removed; torque offsets identified."""
    ratios = np.array([32.0, 32.0, 45.0, -48.0, 45.0, 32.0])
    coupling = np.diag(ratios)
    coupling[5, 4] = ratios[5]  # q_m = R q
    q_motor = np.loadtxt(TX40 / "pos_read_data.csv", delimiter=",", skiprows=1)
    tau_motor = np.loadtxt(TX40 / "curr_data.csv", delimiter=",", skiprows=1)
    q = np.linalg.solve(coupling, q_motor.T).T + [0.0, -np.pi / 2, np.pi / 2, 0.0, 0.0, 0.0]
    tau = tau_motor @ coupling  # tau = R^T tau_m, row by row
    t = np.arange(len(q)) * 0.0002
    model = zerog.Model.from_urdf(TX40 / "tx40_mdh_modified.urdf")
    ident = zerog.identify(
        model, zerog.Experiment(t, q, tau), position_filter=(4, 100.0), border=20, decimation=100,
        velocity_threshold=[0.0501, 0.0501, 0.0750, 0.0716, 0.0559, 0.1222], torque_offsets=True,
    )
    return ident, model, 1e-6


PANDA_DRIVE = [[0.30, 0.8, 0.9], [0.30, 0.9, 1.1], [0.25, 0.7, 0.6], [0.25, 0.8, 0.7], [0.10, 0.4, 0.25],
               [0.10, 0.3, 0.2], [0.05, 0.3, 0.15]]
PANDA_OFFSETS = [0.6, -1.2, 0.4, 0.9, -0.3, 0.2, -0.15]
PANDA_CENTRE = np.array([0.0, 0.0, 0.0, -1.6, 0.0, 1.8, 0.0])
PANDA_STRIBECK = np.array([2.5, 3.0, 2.0, 2.0, 0.8, 0.6, 0.5])  # N m, at speeds below ~0.08 rad/s
PANDA_NOISE = np.array([0.4, 0.6, 0.3, 0.3, 0.08, 0.06, 0.04])


def panda_identification(amplitude, seed, prior_scale=None, prior_weight=1e-6):
    """A simulated Panda (the example-robot-data URDF): rigid body, armature, friction and
    torque offsets of a truth, plus an unmodelled Stribeck hump and noise, on a 5-harmonic
    0.1 Hz Fourier motion with the given peak excursions (small ones: poorly excited)."""
    urdf = zerog.Model.from_urdf(PANDA_URDF, base="panda_link0", tip="panda_hand")
    truth = urdf.copy()
    p = truth.parameters.reshape(7, 13).copy()
    p[:, 10:] = PANDA_DRIVE
    truth.parameters = p.ravel()
    truth.torque_offsets = PANDA_OFFSETS
    rng = np.random.default_rng(seed)
    w, harmonics, samples = 2 * np.pi * 0.1, 5, 3000
    t = np.arange(samples) * 0.01
    l = np.arange(1, harmonics + 1)
    a, b = rng.normal(size=(7, harmonics)), rng.normal(size=(7, harmonics))
    s, c = np.sin(np.outer(t, w * l)), np.cos(np.outer(t, w * l))
    q = (s / (w * l)) @ a.T - (c / (w * l)) @ b.T
    k = np.asarray(amplitude) / np.abs(q).max(axis=0)
    q = PANDA_CENTRE + q * k
    qd = (c @ a.T + s @ b.T) * k
    qdd = ((-s * w * l) @ a.T + (c * w * l) @ b.T) * k
    tau = truth.inverse_dynamics(q, qd, qdd)
    tau += PANDA_STRIBECK * np.exp(-((qd / 0.08) ** 2)) * np.sign(qd)
    tau += rng.normal(size=tau.shape) * PANDA_NOISE
    prior = urdf.copy()
    if prior_scale is not None:
        p = prior.parameters.reshape(7, 13).copy()
        p[:, [0, 4, 5, 6, 7, 8, 9]] *= prior_scale[0]
        p[:, 1:4] *= prior_scale[1]
        prior.parameters = p.ravel()
    ident = zerog.identify(prior, zerog.Experiment(t, q, tau, qd=qd, qdd=qdd), torque_offsets=True)
    return ident, prior, prior_weight


WELL_EXCITED = [1.2, 0.8, 1.2, 0.9, 1.5, 1.0, 1.5]
POORLY_EXCITED = [1.0, 0.5, 0.8, 0.4, 0.03, 0.025, 0.03]
HARD_CASES = {
    "tx40_real_offsets": tx40_identification,
    "panda_offsets_stribeck": lambda: panda_identification(WELL_EXCITED, 11),
    "panda_offsets_stribeck_poorly_excited": lambda: panda_identification(POORLY_EXCITED, 12),
    "panda_poorly_excited_wrong_prior": lambda: panda_identification(POORLY_EXCITED, 12, (1.4, 0.7)),
    "panda_poorly_excited_strong_prior": lambda: panda_identification(POORLY_EXCITED, 12, prior_weight=1e-2),
}


@pytest.mark.parametrize("case", list(HARD_CASES))
def test_zerog_matches_clarabel_on_hard_cases(case, capsys):
    ident, prior, prior_weight = HARD_CASES[case]()
    pb = consistent_problem(ident, prior, prior_weight)
    start = time.perf_counter()
    estimate = ident.consistent(prior, prior_weight=prior_weight)
    zerog_seconds = time.perf_counter() - start
    assert estimate.status == "converged", estimate
    assert estimate.relative_gap <= ZEROG_GAP
    x_oracle, oracle, clarabel_seconds = solve_with_clarabel(pb)
    assert str(oracle.status) in ("Solved", "AlmostSolved")
    # On the hard cases clarabel's own gap can stop a little above CLARABEL_TOL (seen:
    # 1.45e-12 on an objective of 1.3e-3, where a tighter tolerance changes nothing: double
    # precision on cond 4 654). The oracle is trusted while its gap stays 100 times below
    # zerog's target, and the comparisons below use the gap it certifies.
    assert oracle.obj_val - oracle.obj_val_dual <= max(CLARABEL_TOL, 1e-2 * ZEROG_GAP * pb["reference"])
    x = np.asarray(estimate.parameters)
    m = check_against_oracle(pb, x, x_oracle, oracle)
    check_feasible(pb, x, "zerog")
    check_feasible(pb, x_oracle, "clarabel")
    # The model holds the offsets: validating it is validating the parameters.
    np.testing.assert_array_equal(np.asarray(estimate.model.torque_offsets), x[13 * prior.dof : 14 * prior.dof])
    with capsys.disabled():
        print(
            f"\n[{case}] rank {ident.rank}, OLS residual {ident.ols.relative_residual:.5f}, consistent "
            f"{estimate.relative_residual:.5f}; zerog {zerog_seconds * 1e3:.1f} ms ({estimate.newton_steps} steps, "
            f"gap {estimate.relative_gap:.1e}), clarabel {clarabel_seconds * 1e3:.1f} ms ({oracle.iterations} "
            f"iterations, {oracle.status}); f zerog {m['f']:.12e}, clarabel {m['f_oracle']:.12e}, dual "
            f"{m['lower']:.12e}; torque difference {m['torque_difference']:.1e} of ||tau||"
        )
