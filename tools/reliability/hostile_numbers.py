"""Hostile numbers against every Model algorithm and setter, reference and controller of the
Python package: NaN, ±inf, ±1e308, 1e200, -0.0, 0, subnormals, empty, wrong-rank and huge
shapes, strided and Fortran views, wrong dtypes and objects, bad `out=` arrays.

Each case must end in a typed error (a `ValueError`, `TypeError` or `MemoryError`, zerog's
own subclasses included) or a finite result; an `InternalError`, any other exception, a NaN
or inf in a result, or a dead process is a failure. The cases run in child processes with
their address space capped (2 GiB by default), so a case that asks for too much memory must
say `MemoryError` instead of taking the machine; a child that dies is restarted after the
case that killed it, which counts as a crash.

    python tools/reliability/hostile_numbers.py [--group GROUP] [--cap-gib 2] [--verbose]

prints the counts per group and exits non-zero on any failure or crash.
tests/python/test_hostile_numbers.py runs the same sweep under pytest (one test per group).
"""

import argparse
import json
import math
import os
import resource
import subprocess
import sys
import time

import numpy as np

VALUES = [math.nan, math.inf, -math.inf, 1e308, -1e308, 1e200, -1e200, -0.0, 0.0, 5e-324, 1e-300]
#: Not real numbers, or not arrays of them.
NOT_NUMBERS = [
    None,
    "abc",
    b"\x00\x01",
    [1j] * 6,
    {"q": 1},
    [[1, 2], [3]],
    object(),
    np.array(["a"] * 6),
    np.array([True] * 6),
    np.zeros(6, dtype=complex),
    np.zeros(6, dtype=object),
]


def _dof_shapes(dof):
    """Shapes an argument of a `(dof,)` or `(T, dof)` method may wrongly have."""
    return [(), (0,), (dof - 1,), (dof + 1,), (0, dof), (2, dof, 1), (1, 1, dof), (dof, 2)]


def _readonly(a):
    a.setflags(write=False)
    return a


def _finite(x):
    if x is None or isinstance(x, (bool, str)):
        return True
    if isinstance(x, (int, float)):
        return math.isfinite(x)
    if isinstance(x, np.ndarray):
        return x.dtype.kind != "f" or bool(np.isfinite(x).all())
    if isinstance(x, (tuple, list)):
        return all(_finite(y) for y in x)
    if isinstance(x, dict):
        return all(_finite(y) for y in x.values())
    return True


# ---------------------------------------------------------------------------------------------
# The cases: (group, name, thunk). Thunks build their inputs when called, in the child.


def _model_cases(zerog):
    m = zerog.Model.default_robot()
    dof = m.dof
    algorithms = {
        "rnea": 3,
        "inverse_dynamics": 3,
        "gravity_torque": 1,
        "mass_matrix": 1,
        "coriolis_matrix": 2,
        "forward_dynamics": 3,
        "regressor": 3,
        "friction_torque": 1,
        "kinetic_energy": 2,
        "potential_energy": 1,
    }
    good = np.linspace(-0.5, 0.5, dof)
    cases = []
    for name, k in algorithms.items():
        f = getattr(m, name)
        for pos in range(k):

            def with_arg(arg, pos=pos, f=f, k=k):
                args = [good] * k
                args[pos] = arg
                return lambda: f(*[a() if callable(a) else a for a in args])

            for v in VALUES:
                cases.append((f"{name} arg{pos} all={v!r}", with_arg(np.full(dof, v))))
                one = good.copy()
                one[dof // 2] = v
                cases.append((f"{name} arg{pos} one={v!r}", with_arg(one)))
                batch = np.tile(good, (3, 1))
                batch[2, 0] = v
                cases.append((f"{name} arg{pos} batch[2,0]={v!r}", with_arg(batch)))
            for shape in _dof_shapes(dof):
                cases.append((f"{name} arg{pos} shape={shape}", with_arg(np.zeros(shape))))
            for bad in NOT_NUMBERS:
                cases.append((f"{name} arg{pos} type={type(bad).__name__}:{bad!r:.30}", with_arg(bad)))
            cases.append((f"{name} arg{pos} strided", with_arg(np.zeros((8, 2 * dof))[::2, ::2])))
            cases.append((f"{name} arg{pos} fortran", with_arg(np.asfortranarray(np.zeros((5, dof))))))
            cases.append((f"{name} arg{pos} float32", with_arg(np.zeros(dof, dtype=np.float32))))
            cases.append((f"{name} arg{pos} int8", with_arg(np.zeros(dof, dtype=np.int8))))
            cases.append((f"{name} arg{pos} list", with_arg(list(good))))
            # Huge batches: broadcast views cost nothing until converted, then numpy (or the
            # result's allocation) must say MemoryError under the cap.
            for t in (10**6, 10**8, 10**12, 2**62):
                cases.append(
                    (f"{name} arg{pos} broadcast T={t}", with_arg(lambda t=t: np.broadcast_to(good, (t, dof))))
                )
        # Every argument of the same huge batch (the result is the largest allocation).
        for t in (10**6, 3 * 10**6):
            cases.append((f"{name} all args T={t}", lambda f=f, k=k, t=t: f(*[np.zeros((t, dof))] * k)))
        outs = [
            ("float32", lambda: np.zeros(dof, dtype=np.float32)),
            ("wrong shape", lambda: np.zeros(dof + 1)),
            ("readonly", lambda: _readonly(np.zeros(dof))),
            ("strided", lambda: np.zeros(2 * dof)[::2]),
            ("list", lambda: [0.0] * dof),
            ("scalar", lambda: 1.0),
        ]
        for label, make in outs:
            cases.append(
                (f"{name} out={label}", lambda f=f, k=k, make=make: f(*[good] * k, out=make()))
            )
    # Overflow of finite inputs: the result must not be NaN (a DynamicsError instead).
    for v in (1e154, 1e200, 1e308):
        for name in ("rnea", "inverse_dynamics", "regressor", "forward_dynamics"):
            f = getattr(m, name)
            cases.append((f"{name} qd={v}", lambda f=f, v=v: f(good, np.full(dof, v), good)))
            cases.append((f"{name} arg2={v}", lambda f=f, v=v: f(good, good, np.full(dof, v))))
        cases.append((f"coriolis_matrix qd={v}", lambda v=v: m.coriolis_matrix(good, np.full(dof, v))))
        cases.append((f"kinetic_energy qd={v}", lambda v=v: m.kinetic_energy(good, np.full(dof, v))))
    return [("model", n, c) for n, c in cases]


def _setter_cases(zerog):
    cases = []
    dof = 6
    n = 13 * dof

    def set_gravity(value):
        def run():
            m = zerog.Model.default_robot()
            m.gravity = value
            return m.rnea(np.zeros(dof), np.zeros(dof), np.zeros(dof))

        return run

    def set_parameters(make):
        def run():
            m = zerog.Model.default_robot()
            m.parameters = make(m.parameters)
            return m.rnea(np.full(dof, 0.3), np.full(dof, 0.2), np.full(dof, 0.1))

        return run

    for v in VALUES + [1e3, 1e3 + 1e-9, 1e4, -9.81]:
        cases.append((f"gravity z={v!r}", set_gravity([0.0, 0.0, v])))
        cases.append((f"gravity all={v!r}", set_gravity([v] * 3)))
    for shape in [(), (0,), (2,), (4,), (3, 1), (1, 3)]:
        cases.append((f"gravity shape={shape}", set_gravity(np.zeros(shape))))
    for bad in NOT_NUMBERS:
        cases.append((f"gravity type={type(bad).__name__}", set_gravity(bad)))
    for v in VALUES + [1e9, 1.0000001e9, -1.0, 1e12]:
        for k in (0, 1, 4, 5, 10, 11, 12):  # mass, first moment, inertia, Ixy, armature, fc, fv

            def make(p, k=k, v=v):
                p = p.copy()
                p[13 + k] = v
                return p

            cases.append((f"parameters[link 2, {k}]={v!r}", set_parameters(make)))
        cases.append((f"parameters all={v!r}", set_parameters(lambda p, v=v: np.full(n, v))))
    for shape in [(), (0,), (n - 1,), (n + 1,), (dof, 12), (13, dof)]:
        cases.append((f"parameters shape={shape}", set_parameters(lambda p, s=shape: np.zeros(s))))
    for bad in NOT_NUMBERS:
        cases.append((f"parameters type={type(bad).__name__}", set_parameters(lambda p, b=bad: b)))
    return [("setters", n, c) for n, c in cases]


def _reference_cases(zerog):
    dof = 6
    a = np.full((dof, 3), 0.1)
    cases = []
    for v in VALUES + [-1.0, 1e-300]:
        cases.append((f"Fourier fundamental={v!r}", lambda v=v: zerog.FourierTrajectory(v, np.zeros(dof), a, a).sample(0.5)))
        cases.append((f"Fourier offset={v!r}", lambda v=v: zerog.FourierTrajectory(0.5, np.full(dof, v), a, a).sample(0.5)))
        cases.append((f"Fourier a={v!r}", lambda v=v: zerog.FourierTrajectory(0.5, np.zeros(dof), np.full((dof, 3), v), a).sample(0.5)))
        cases.append((f"Fourier starting_at start={v!r}", lambda v=v: zerog.FourierTrajectory.starting_at(0.5, np.full(dof, v), a, a).sample(0.5)))
        cases.append((f"Fourier sample t={v!r}", lambda v=v: zerog.FourierTrajectory(0.5, np.zeros(dof), a, a).sample(v)))
        cases.append((f"Quintic start={v!r}", lambda v=v: zerog.QuinticMove(np.full(dof, v), np.zeros(dof), 0.0, 1.0).sample(0.5)))
        cases.append((f"Quintic start_time={v!r}", lambda v=v: zerog.QuinticMove(np.zeros(dof), np.ones(dof), v, 1.0).sample(0.5)))
        cases.append((f"Quintic duration={v!r}", lambda v=v: zerog.QuinticMove(np.zeros(dof), np.ones(dof), 0.0, v).sample(0.5)))
        cases.append((f"Quintic sample t={v!r}", lambda v=v: zerog.QuinticMove(np.zeros(dof), np.ones(dof), 0.0, 1.0).sample(v)))
        cases.append((f"Hold position={v!r}", lambda v=v: zerog.Hold(np.full(dof, v)).sample(0.5)))
    for h in (0, 1, 10**4, 10**6):
        cases.append((f"Fourier harmonics={h}", lambda h=h: zerog.FourierTrajectory(0.5, np.zeros(dof), np.zeros((dof, h)), np.zeros((dof, h))).sample(0.5)))
    for t in (10**6, 10**9, 2**62):
        cases.append((f"Hold sample T={t}", lambda t=t: zerog.Hold(np.zeros(dof)).sample(np.broadcast_to(0.5, (t,)))))
    for bad in NOT_NUMBERS:
        cases.append((f"Hold position type={type(bad).__name__}", lambda b=bad: zerog.Hold(b)))
        cases.append((f"Hold sample type={type(bad).__name__}", lambda b=bad: zerog.Hold(np.zeros(dof)).sample(b)))
    return [("references", n, c) for n, c in cases]


def _controller_cases(zerog):
    m = zerog.Model.default_robot()
    dof = m.dof
    ref = zerog.Hold(np.zeros(dof))
    kp, kd = np.full(dof, 1e3), np.full(dof, 1e2)
    makers = {
        "PdPlus": lambda **g: zerog.PdPlus(m, ref, g.get("kp", kp), g.get("kd", kd), **g.get("kw", {})),
        "VariableStructure": lambda **g: zerog.VariableStructure(
            m, ref, g.get("kp", kp), g.get("kd", kd), g.get("upsilon", 1.0), g.get("boundary_layer"), **g.get("kw", {})
        ),
        "CascadedPdPlus": lambda **g: zerog.CascadedPdPlus(
            m, ref, g.get("kp", 10.0), g.get("kd", 0.0), g.get("vkp", kd), g.get("vkd", 1.0), g.get("tf", 2e-3), **g.get("kw", {})
        ),
        "ComputedTorque": lambda **g: zerog.ComputedTorque(m, ref, g.get("kp", 900.0), g.get("kd", 60.0), **g.get("kw", {})),
    }
    cases = []

    def built_and_stepped(make, **g):
        def run():
            c = make(**g)
            return [c.step(k * 1e-3, np.full(dof, 0.01), np.zeros(dof)) for k in range(3)]

        return run

    for cname, make in makers.items():
        for v in VALUES + [-1.0]:
            for key in ("kp", "kd") + (("upsilon", "boundary_layer") if cname == "VariableStructure" else ()) + (
                ("vkp", "vkd", "tf") if cname == "CascadedPdPlus" else ()
            ):
                arg = v if key == "tf" else np.full(dof, v)
                cases.append((f"{cname} {key}={v!r}", built_and_stepped(make, **{key: arg})))
            for key in ("torque_limit", "torque_rate_limit", "servo_period"):
                cases.append((f"{cname} {key}={v!r}", built_and_stepped(make, kw={key: v})))
        for bad in NOT_NUMBERS:
            cases.append((f"{cname} kp type={type(bad).__name__}", built_and_stepped(make, kp=bad)))
        for shape in [(0,), (dof + 1,), (dof, 1)]:
            cases.append((f"{cname} kp shape={shape}", built_and_stepped(make, kp=np.ones(shape))))
        for key, value in (("mode", "moon"), ("fault_torque", "explode"), ("mode", None)):
            cases.append((f"{cname} {key}={value!r}", built_and_stepped(make, kw={key: value})))

    def stepped(method, t=None, q=None, qd=None, out=None):
        def run():
            c = makers["PdPlus"]()
            c.step(0.0, np.zeros(dof), np.zeros(dof))
            a = [t if t is not None else 1e-3, q if q is not None else np.zeros(dof), qd if qd is not None else np.zeros(dof)]
            if method == "step_into":
                r = c.step_into(*a, out if out is not None else np.zeros(dof))
            else:
                r = getattr(c, method)(*a)
            return r, c.last_torque, c.desired, c.status.is_faulted
        return run

    for method in ("step", "step_period", "step_into"):
        for v in VALUES + [-1.0]:
            cases.append((f"{method} t={v!r}", stepped(method, t=v)))
            cases.append((f"{method} q={v!r}", stepped(method, q=np.full(dof, v))))
            cases.append((f"{method} qd={v!r}", stepped(method, qd=np.full(dof, v))))
        for shape in _dof_shapes(dof):
            cases.append((f"{method} q shape={shape}", stepped(method, q=np.zeros(shape))))
        for bad in NOT_NUMBERS:
            cases.append((f"{method} q type={type(bad).__name__}", stepped(method, q=bad)))
            cases.append((f"{method} t type={type(bad).__name__}", stepped(method, t=bad)))
    for label, out in (("float32", np.zeros(dof, np.float32)), ("short", np.zeros(dof - 1)), ("list", [0.0] * dof)):
        cases.append((f"step_into out={label}", stepped("step_into", out=out)))
    return [("controllers", n, c) for n, c in cases]


def all_cases(zerog):
    return _model_cases(zerog) + _setter_cases(zerog) + _reference_cases(zerog) + _controller_cases(zerog)


GROUPS = ("model", "setters", "references", "controllers")

# ---------------------------------------------------------------------------------------------
# Child: run cases [start, end) of a group, one JSON line each (written before the case runs
# too, so the parent knows which case killed a child).


def _child(group, start, end):
    import zerog

    cases = [c for c in all_cases(zerog) if c[0] == group]
    typed = (ValueError, TypeError, MemoryError)
    for i in range(start, min(end, len(cases))):
        _, name, thunk = cases[i]
        print(json.dumps({"start": i}), flush=True)
        try:
            result = thunk()
            outcome = "finite" if _finite(result) else "non-finite result"
        except zerog.InternalError as e:
            outcome = f"InternalError: {e}"
        except typed as e:
            outcome = "typed"
            detail = f"{type(e).__name__}: {e}"
        except BaseException as e:  # noqa: BLE001 - anything else is what the sweep looks for
            outcome = f"{type(e).__name__}: {e}"
        line = {"case": i, "name": name, "outcome": outcome}
        if outcome == "typed":
            line["detail"] = detail[:200]
        print(json.dumps(line), flush=True)


def _cap(gib):
    def limit():
        size = int(gib * (1 << 30))
        resource.setrlimit(resource.RLIMIT_AS, (size, size))

    return limit


def run_group(group, cap_gib=2.0, verbose=False):
    """Runs every case of `group`; returns the counts and the failures."""
    import zerog

    total = sum(1 for c in all_cases(zerog) if c[0] == group)
    counts = {"tried": 0, "finite": 0, "typed": 0, "failed": 0, "crashed": 0}
    failures = []
    start = 0
    env = dict(os.environ, PYTHONFAULTHANDLER="1")
    while start < total:
        proc = subprocess.run(
            [sys.executable, os.path.abspath(__file__), "--child", group, str(start), str(total)],
            capture_output=True,
            text=True,
            preexec_fn=_cap(cap_gib),
            env=env,
        )
        last_started, last_done = None, start - 1
        for raw in proc.stdout.splitlines():
            try:
                line = json.loads(raw)
            except json.JSONDecodeError:
                continue
            if "start" in line:
                last_started = line["start"]
                continue
            last_done = line["case"]
            counts["tried"] += 1
            outcome = line["outcome"]
            if outcome in ("finite", "typed"):
                counts[outcome] += 1
                if verbose:
                    print(f"  {group} #{line['case']} {line['name']}: {line.get('detail', outcome)}")
            else:
                counts["failed"] += 1
                failures.append(f"{line['name']}: {outcome}")
        if last_done >= total - 1 and proc.returncode == 0:
            break
        # The child died in the case after the last one it finished.
        dead = last_started if last_started is not None and last_started > last_done else last_done + 1
        counts["tried"] += 1
        counts["crashed"] += 1
        names = [c[1] for c in all_cases(zerog) if c[0] == group]
        failures.append(
            f"{names[dead] if dead < total else dead}: child died (exit {proc.returncode}): {proc.stderr[-500:]}"
        )
        start = dead + 1
    return counts, failures


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--group", choices=GROUPS, action="append")
    parser.add_argument("--cap-gib", type=float, default=2.0)
    parser.add_argument("--verbose", action="store_true")
    parser.add_argument("--child", nargs=3, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        group, start, end = args.child
        _child(group, int(start), int(end))
        return 0
    bad = 0
    totals = {"tried": 0, "finite": 0, "typed": 0, "failed": 0, "crashed": 0}
    began = time.monotonic()
    for group in args.group or GROUPS:
        counts, failures = run_group(group, args.cap_gib, args.verbose)
        for k in totals:
            totals[k] += counts[k]
        print(f"{group}: " + ", ".join(f"{k} {v}" for k, v in counts.items()))
        for f in failures:
            print(f"  FAIL {f}")
        bad += len(failures)
    print(
        f"total: cases {totals['tried']}, finite results {totals['finite']}, typed errors {totals['typed']}, "
        f"failures {totals['failed']}, crashes {totals['crashed']} ({time.monotonic() - began:.0f} s, "
        f"address space capped at {args.cap_gib:g} GiB)"
    )
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
