#!/usr/bin/env python3
"""Hostile identification inputs: every case of issue 17's identification sweep (zero and
constant torques, NaN, few samples, epoch clocks, repeated stamps, wrong shapes, bad
processing options, validation against nonsense, design_excitation options, experiments too
large for memory), each run through zerog's Python API in a child process under an
address-space cap, and counted by outcome.

    PYTHONPATH=... python tools/reliability/identify_sweep.py [--cap-gb 2] [--list]

Outcomes: a typed error (a zerog exception, ValueError, TypeError, MemoryError), a result with
named warnings, a result with none, an untyped error (InternalError or another exception: a
bug), a crash (the child died). Every case says what it expects: "refuse" (an error or a named
warning), "accept" (a clean result) or "any" (no crash, typed); the run fails (exit 1) on a
crash, an untyped error or a case that got what it did not expect.
"""

import argparse
import math
import os
import subprocess
import sys
from collections import Counter

import numpy as np


def build_cases():
    """(name, expectation, function of the context) for every case."""
    import zerog

    cases = []

    def case(name, expect):
        def register(f):
            cases.append((name, expect, f))
            return f

        return register

    # --- torques -------------------------------------------------------------------------
    def with_tau(c, tau, time=None, q=None):
        e = c["good"]
        return zerog.Experiment(e.time if time is None else time, e.q if q is None else q, tau, qd=e.qd, qdd=e.qdd)

    case("tau all zero", "refuse")(lambda c: zerog.identify(c["model"], with_tau(c, np.zeros_like(c["tau"]))))
    for v in (1.0, -5.0, 1e6, 1e-300):
        case(f"tau constant {v:g} on every joint", "refuse")(
            lambda c, v=v: zerog.identify(c["model"], with_tau(c, np.full_like(c["tau"], v)))
        )
    for j in range(6):

        def zero_joint(c, j=j):
            tau = c["tau"].copy()
            tau[:, j] = 0.0
            return zerog.identify(c["model"], with_tau(c, tau))

        def constant_joint(c, j=j):
            tau = c["tau"].copy()
            tau[:, j] = 2.5
            return zerog.identify(c["model"], with_tau(c, tau))

        case(f"tau of joint {j + 1} zero", "refuse")(zero_joint)
        case(f"tau of joint {j + 1} constant", "refuse")(constant_joint)
    for k, bad in ((0, math.nan), (700, math.nan), (1499, math.nan), (3, math.inf), (900, -math.inf)):

        def non_finite(c, k=k, bad=bad):
            tau = c["tau"].copy()
            tau[k, 2] = bad
            return zerog.identify(c["model"], with_tau(c, tau))

        case(f"tau[{k}] = {bad}", "refuse")(non_finite)
    case("tau random, unrelated to the motion", "refuse")(
        lambda c: zerog.identify(c["model"], with_tau(c, np.random.default_rng(5).uniform(-100, 100, c["tau"].shape)))
    )
    case("tau scaled by 1e300", "any")(lambda c: zerog.identify(c["model"], with_tau(c, 1e300 * c["tau"])))
    case("tau scaled by 1e-300", "any")(lambda c: zerog.identify(c["model"], with_tau(c, 1e-300 * c["tau"])))
    case("tau negated", "any")(lambda c: zerog.identify(c["model"], with_tau(c, -c["tau"])))
    case("tau with joints swapped", "any")(lambda c: zerog.identify(c["model"], with_tau(c, c["tau"][:, ::-1].copy())))
    case("tau without q motion (q constant)", "refuse")(
        lambda c: zerog.identify(
            c["model"],
            zerog.Experiment(c["good"].time, np.zeros_like(c["tau"]), c["tau"], qd=np.zeros_like(c["tau"]), qdd=np.zeros_like(c["tau"])),
        )
    )
    case("good data", "accept")(lambda c: zerog.identify(c["model"], c["good"]))
    case("good data, noisy", "accept")(lambda c: zerog.identify(c["model"], c["noisy"]))

    # --- sample counts -------------------------------------------------------------------
    for n in (2, 3, 5, 8, 9, 20, 50, 100):
        case(f"{n} samples", "refuse")(lambda c, n=n: zerog.identify(c["model"], c["make"](n, noise=0.5)))
    # 1 200 equations for 52 base parameters over a whole period: enough.
    case("200 samples", "accept")(lambda c: zerog.identify(c["model"], c["make"](200, noise=0.5)))
    case("1 sample", "refuse")(lambda c: zerog.Experiment(np.zeros(1), np.zeros((1, 6)), np.zeros((1, 6))))

    # --- time ----------------------------------------------------------------------------
    filtered = {"position_filter": (4, 20.0), "border": 20}
    case("epoch stamps, filtered", "accept")(lambda c: zerog.identify(c["model"], c["make"](1500, t0=1.7e9, noise=0.5), **filtered))
    case("epoch stamps, decimated", "accept")(
        lambda c: zerog.identify(c["model"], c["make"](1500, t0=1.7e9, noise=0.5), decimation=2, border=20)
    )
    case("epoch stamps, unfiltered", "accept")(lambda c: zerog.identify(c["model"], c["make"](1500, t0=1.7e9, noise=0.5)))
    case("stamps starting negative, filtered", "accept")(
        lambda c: zerog.identify(c["model"], c["make"](1500, t0=-30.0, noise=0.5), **filtered)
    )
    for k in (1, 700, 1499):

        def repeated(c, k=k):
            t = c["good"].time.copy()
            t[k] = t[k - 1]
            return with_tau(c, c["tau"], time=t)

        def backwards(c, k=k):
            t = c["good"].time.copy()
            t[k] = t[k - 1] - 0.01
            return with_tau(c, c["tau"], time=t)

        case(f"stamp {k} repeated", "refuse")(repeated)
        case(f"stamp {k} backwards", "refuse")(backwards)
    for bad in (math.nan, math.inf):

        def bad_time(c, bad=bad):
            t = c["good"].time.copy()
            t[10] = bad
            return with_tau(c, c["tau"], time=t)

        case(f"time {bad}", "refuse")(bad_time)
    for jitter in (0.01, 0.1, 0.5):

        def jittered(c, jitter=jitter):
            t = c["good"].time.copy()
            t[417] += jitter * (t[1] - t[0])
            return zerog.identify(c["model"], with_tau(c, c["tau"], time=t), **filtered)

        case(f"one stamp {jitter:g} period late, filtered", "refuse")(jittered)

    def gap(c):
        e = c["good"]
        keep = np.r_[0:600, 601:1500]
        return zerog.identify(
            c["model"], zerog.Experiment(e.time[keep], e.q[keep], e.tau[keep], qd=e.qd[keep], qdd=e.qdd[keep]), **filtered
        )

    case("a missing sample, filtered", "refuse")(gap)
    case("stamps in ms (cutoff above Nyquist)", "refuse")(
        lambda c: zerog.identify(c["model"], with_tau(c, c["tau"], time=1000 * c["good"].time), **filtered)
    )

    # --- shapes and types ----------------------------------------------------------------
    t = np.arange(100) * 0.01
    shapes = [
        ("q (T, 5) for a 6-joint model", lambda c: zerog.identify(c["model"], zerog.Experiment(t, np.zeros((100, 5)), np.ones((100, 5))))),
        ("tau (T, 5)", lambda c: zerog.Experiment(t, np.zeros((100, 6)), np.ones((100, 5)))),
        ("tau (T+1, 6)", lambda c: zerog.Experiment(t, np.zeros((100, 6)), np.ones((101, 6)))),
        ("q (T-1, 6)", lambda c: zerog.Experiment(t, np.zeros((99, 6)))),
        ("time 2-D", lambda c: zerog.Experiment(np.zeros((100, 1)), np.zeros((100, 6)))),
        ("q 1-D", lambda c: zerog.Experiment(t, np.zeros(100))),
        ("q 3-D", lambda c: zerog.Experiment(t, np.zeros((100, 6, 1)))),
        ("empty", lambda c: zerog.Experiment(np.zeros(0), np.zeros((0, 6)))),
        ("q (T, 0)", lambda c: zerog.Experiment(t, np.zeros((100, 0)))),
        ("q strings", lambda c: zerog.Experiment(t, [["a"] * 6] * 100)),
        ("q None", lambda c: zerog.Experiment(t, None)),
        ("time a string", lambda c: zerog.Experiment("0,1,2", np.zeros((3, 6)))),
        ("q complex", lambda c: zerog.Experiment(t, np.zeros((100, 6), dtype=complex))),
        ("qd (T, 5)", lambda c: zerog.Experiment(t, np.zeros((100, 6)), qd=np.zeros((100, 5)))),
        ("no torques", lambda c: zerog.identify(c["model"], zerog.Experiment(t, np.zeros((100, 6))))),
        ("experiment not an Experiment", lambda c: zerog.identify(c["model"], "data.csv")),
        ("model not a Model", lambda c: zerog.identify("kr210", c["good"])),
        ("13 joints", lambda c: zerog.identify(c["model"], zerog.Experiment(t, np.zeros((100, 13)), np.ones((100, 13))))),
    ]
    for name, f in shapes:
        case(name, "refuse")(f)
    case("lists instead of arrays", "accept")(
        lambda c: zerog.identify(c["model"], zerog.Experiment(c["good"].time.tolist(), c["good"].q.tolist(), c["noisy"].tau.tolist()))
    )
    case("float32 arrays", "accept")(
        lambda c: zerog.identify(
            c["model"], zerog.Experiment(c["good"].time, c["good"].q.astype(np.float32), c["noisy"].tau.astype(np.float32))
        )
    )

    # --- processing options --------------------------------------------------------------
    options = [
        ("border 10^6", {"border": 10**6}),
        ("border 749", {"border": 749}),
        ("border -1", {"border": -1}),
        ("decimation 0", {"decimation": 0}),
        ("decimation 10^6", {"decimation": 10**6}),
        ("decimation -2", {"decimation": -2}),
        ("filter cutoff 0", {"position_filter": (4, 0.0)}),
        ("filter cutoff -5", {"position_filter": (4, -5.0)}),
        ("filter cutoff NaN", {"position_filter": (4, math.nan)}),
        ("filter cutoff inf", {"position_filter": (4, math.inf)}),
        ("filter cutoff above Nyquist", {"position_filter": (4, 1e4)}),
        ("filter order 0", {"position_filter": (0, 5.0)}),
        ("filter order 100", {"position_filter": (100, 5.0)}),
        ("filter order -4", {"position_filter": (-4, 5.0)}),
        ("decimation filter order 0", {"decimation": 2, "decimation_filter_order": 0}),
        ("velocity threshold NaN", {"velocity_threshold": [math.nan] * 6}),
        ("velocity threshold negative", {"velocity_threshold": [-1.0] * 6}),
        ("velocity threshold length 5", {"velocity_threshold": [0.01] * 5}),
        ("velocity threshold removes every row", {"velocity_threshold": [1e9] * 6}),
        ("velocity threshold removes joint 1's rows", {"velocity_threshold": [1e9] + [0.0] * 5}),
        ("rank tolerance NaN", {"rank_tolerance": math.nan}),
        ("rank tolerance -1", {"rank_tolerance": -1.0}),
        ("rank tolerance 2", {"rank_tolerance": 2.0}),
        ("max_condition NaN", {"max_condition": math.nan}),
        ("max_condition 0", {"max_condition": 0.0}),
        ("min_rows_per_parameter -3", {"min_rows_per_parameter": -3.0}),
        ("max_relative_residual NaN", {"max_relative_residual": math.nan}),
        ("max_validation_error -1", {"max_validation_error": -1.0}),
        ("max_condition 10 (below the data's)", {"max_condition": 10.0}),
    ]
    for name, kw in options:
        case(name, "refuse")(lambda c, kw=kw: zerog.identify(c["model"], c["noisy"], **kw))
    case("max_condition inf", "accept")(lambda c: zerog.identify(c["model"], c["noisy"], max_condition=math.inf))

    # --- validation ----------------------------------------------------------------------
    def validate(c, tau=None, parameters=None, **kw):
        return c["ident"].validate(c["make"](1500) if tau is None else with_tau(c, tau), parameters, **kw)

    case("validate on all-zero torque", "refuse")(lambda c: validate(c, np.zeros_like(c["tau"])))
    for j in (0, 5):

        def zero_validation_joint(c, j=j):
            tau = c["tau"].copy()
            tau[:, j] = 0.0
            return validate(c, tau)

        case(f"validate with joint {j + 1}'s torque zero", "refuse")(zero_validation_joint)
    case("validate negated parameters", "refuse")(lambda c: validate(c, parameters=-c["ident"].ols.full_vector))
    case("validate NaN parameters", "refuse")(lambda c: validate(c, parameters=np.full(78, math.nan)))
    case("validate parameters of length 3", "refuse")(lambda c: validate(c, parameters=np.zeros(3)))
    case("validate 'best'", "refuse")(lambda c: validate(c, parameters="best"))
    case("validate max_relative_error NaN", "refuse")(lambda c: validate(c, max_relative_error=math.nan))
    case("validate 2-joint experiment", "refuse")(
        lambda c: c["ident"].validate(zerog.Experiment(t, np.zeros((100, 2)), np.ones((100, 2))))
    )
    case("validate good held-out data", "accept")(lambda c: validate(c))

    # --- design_excitation ---------------------------------------------------------------
    design = [
        ("step_bound NaN", {"step_bound": math.nan}),
        ("step_bound -1", {"step_bound": -1.0}),
        ("step_bound 0", {"step_bound": 0.0}),
        ("step_bound inf", {"step_bound": math.inf}),
        ("harmonics 0", {"harmonics": 0}),
        ("harmonics 1", {"harmonics": 1}),
        ("harmonics 11", {"harmonics": 11}),
        ("harmonics 1000", {"harmonics": 1000}),
        ("harmonics -1", {"harmonics": -1}),
        ("fundamental 0", {"fundamental": 0.0}),
        ("fundamental -1", {"fundamental": -1.0}),
        ("fundamental NaN", {"fundamental": math.nan}),
        ("fundamental inf", {"fundamental": math.inf}),
        ("fundamental 1e-300", {"fundamental": 1e-300}),
        ("fundamental 1e300", {"fundamental": 1e300}),
        ("fundamental 1e-5", {"fundamental": 1e-5}),
        ("grid_points 0", {"grid_points": 0}),
        ("grid_points 10", {"grid_points": 10}),
        ("grid_points 10^12", {"grid_points": 10**12}),
        ("margin -0.1", {"margin": -0.1}),
        ("margin 0.5", {"margin": 0.5}),
        ("margin NaN", {"margin": math.nan}),
        ("max_iterations -1", {"max_iterations": -1}),
        ("seed -1", {"seed": -1}),
        ("objective 'best'", {"objective": "best"}),
        ("limits with NaN velocity", {"limits": {"position": np.tile([-1.0, 1.0], (6, 1)), "velocity": np.full(6, math.nan), "acceleration": np.ones(6)}}),
        ("limits with inverted positions", {"limits": {"position": np.tile([1.0, -1.0], (6, 1)), "velocity": np.ones(6), "acceleration": np.ones(6)}}),
        ("limits with zero acceleration", {"limits": {"position": np.tile([-1.0, 1.0], (6, 1)), "velocity": np.ones(6), "acceleration": np.zeros(6)}}),
        ("limits 'moon'", {"limits": "moon"}),
    ]
    for name, kw in design:
        case(f"design_excitation {name}", "refuse")(lambda c, kw=kw: zerog.design_excitation(c["model"], **{"max_iterations": 0, **kw}))
    case("design_excitation harmonics 10, reference", "accept")(
        lambda c: zerog.design_excitation(c["model"], harmonics=10, max_iterations=0).reference()
    )
    case("design_excitation fundamental 1e-4", "any")(lambda c: zerog.design_excitation(c["model"], fundamental=1e-4, max_iterations=0))

    # --- memory --------------------------------------------------------------------------
    for n in (10**6, 4 * 10**6):

        def huge(c, n=n):
            tt = np.arange(n) * 1e-3
            q = np.sin(np.outer(tt, np.arange(1, 7)))
            return zerog.identify(c["model"], zerog.Experiment(tt, q, np.cos(np.outer(tt, np.arange(1, 7)))), check_excitation=False)

        case(f"{n} samples of q only (memory)", "refuse")(huge)
    return cases


def context():
    import zerog

    model = zerog.Model.default_robot()
    design = zerog.design_excitation(model, max_iterations=0, seed=4)

    def make(samples, t0=0.0, noise=0.0):
        t = np.linspace(0.0, design.period, samples, endpoint=False)
        q, qd, qdd = design.reference().sample(t)
        tau = model.inverse_dynamics(q, qd, qdd)
        tau = tau + noise * np.random.default_rng(1).standard_normal(tau.shape)
        return zerog.Experiment(t + t0, q, tau, qd=qd, qdd=qdd)

    good = make(1500)
    c = {"model": model, "make": make, "good": good, "noisy": make(1500, noise=0.5), "tau": good.tau}
    c["ident"] = zerog.identify(model, c["noisy"])
    return c


def classify(result):
    """'warned' with the codes, or 'clean'."""
    warnings = getattr(result, "warnings", None) or []
    if warnings:
        return "warned", ",".join(w.code for w in warnings)
    return "clean", type(result).__name__


def worker(start, cap_gb):
    import resource

    if cap_gb > 0:
        cap = int(cap_gb * (1 << 30))
        resource.setrlimit(resource.RLIMIT_AS, (cap, cap))
    import zerog

    typed = (zerog.InternalError,)
    c = context()
    for i, (name, expect, f) in enumerate(build_cases()):
        if i < start:
            continue
        print(f"START {i}", flush=True)
        try:
            kind, detail = classify(f(c))
        except typed as e:
            kind, detail = "untyped", f"{type(e).__name__}: {e}"
        except (ValueError, TypeError, MemoryError, OSError) as e:
            kind, detail = "typed", f"{type(e).__name__}: {str(e)[:160]}"
        except Exception as e:  # noqa: BLE001 - anything else is a bug to count
            kind, detail = "untyped", f"{type(e).__name__}: {e}"
        print(f"RESULT {i}\t{kind}\t{detail}", flush=True)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cap-gb", type=float, default=2.0, help="address-space cap of the child [GB] (0: none)")
    p.add_argument("--worker", type=int, default=None, help=argparse.SUPPRESS)
    p.add_argument("--list", action="store_true", help="list the cases and exit")
    p.add_argument("--verbose", action="store_true", help="print every case's outcome")
    a = p.parse_args()
    if a.worker is not None:
        worker(a.worker, a.cap_gb)
        return 0
    cases = build_cases()
    if a.list:
        for i, (name, expect, _) in enumerate(cases):
            print(f"{i:3d} {expect:6s} {name}")
        return 0
    results = {}
    start = 0
    while start < len(cases):
        proc = subprocess.run(
            [sys.executable, os.path.abspath(__file__), "--worker", str(start), "--cap-gb", str(a.cap_gb)],
            capture_output=True,
            text=True,
        )
        current = None
        for line in proc.stdout.splitlines():
            if line.startswith("START "):
                current = int(line.split()[1])
            elif line.startswith("RESULT "):
                head, kind, detail = line.split("\t", 2)
                results[int(head.split()[1])] = (kind, detail)
                current = None
        if current is None and proc.returncode == 0:
            break
        if current is None:  # died before the first case: the context itself
            print(proc.stderr, file=sys.stderr)
            return 2
        results[current] = ("crash", f"exit {proc.returncode}: {proc.stderr.strip().splitlines()[-1:]}")
        start = current + 1
    counts = Counter(kind for kind, _ in results.values())
    unexpected = []
    for i, (name, expect, _) in enumerate(cases):
        kind, detail = results.get(i, ("missing", ""))
        bad = kind in ("crash", "untyped", "missing")
        bad = bad or (expect == "refuse" and kind == "clean") or (expect == "accept" and kind != "clean")
        if bad:
            unexpected.append((i, name, expect, kind, detail))
        if a.verbose or bad:
            print(f"{i:3d} {'!!' if bad else '  '} {expect:6s} {kind:7s} {name}: {detail}")
    print(
        f"identification sweep: {len(cases)} cases, cap {a.cap_gb:g} GB: "
        f"{counts['typed']} typed errors, {counts['warned']} named warnings, {counts['clean']} clean results, "
        f"{counts['untyped']} untyped errors, {counts['crash']} crashes; {len(unexpected)} not as expected"
    )
    return 1 if unexpected else 0


if __name__ == "__main__":
    sys.exit(main())
