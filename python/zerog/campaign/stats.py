"""The statistics that decide: paired comparisons of controllers on the same plants.

Two controllers are compared on the plants where both ran, by the log of the ratio of their
errors (``log e_a − log e_b`` per plant: the plants' errors span orders of magnitude, a
payload's more than a noise re-draw's, and a ratio weighs each plant alike). Its mean's 95 %
confidence interval is SciPy's bootstrap (BCa); an interval entirely below zero is "better,
95 % confidence", above zero "worse", and one that holds zero "not distinguishable with N
plants", with the number of plants the observed effect and spread would need (a two-sided
5 % test with 80 % power: ``n = ((z₀.₉₇₅ + z₀.₈) s / |d̄|)²``). The win rate counts a failed
run as a loss against one that ran, and ties as half.

The premise of the paper (the ground test ranks the controllers as space does) is measured
per plant: how often the two rankings are the same, and Kendall's τ between them.
"""

from __future__ import annotations

import math
from typing import Any, Dict, Optional, Sequence, Tuple

import numpy as np
from scipy import stats as sp  # type: ignore[import-untyped]

CONFIDENCE = 0.95
RESAMPLES = 9999
#: The most plants an estimate of the plants needed is given for.
MAX_NEEDED = 10_000
#: z of the two-sided 5 % level and of 80 % power.
_Z = 1.959964 + 0.841621


def _ok(row: Dict[str, Any]) -> bool:
    return bool(row["status"] == "ok")


def table(rows: Sequence[Dict[str, Any]], scenario: str, mode: str, metric: str) -> Dict[str, Dict[int, Optional[float]]]:
    """controller -> plant -> metric (None for a failed run)."""
    out: Dict[str, Dict[int, Optional[float]]] = {}
    for r in rows:
        if r["scenario"] == scenario and r["mode"] == mode:
            out.setdefault(r["controller"], {})[int(r["plant"])] = float(r[metric]) if _ok(r) else None
    return out


def paired(values: Dict[str, Dict[int, Optional[float]]], a: str, b: str, seed: int = 0) -> Dict[str, Any]:
    """``a`` against ``b`` on the same plants (smaller is better)."""
    va, vb = values.get(a, {}), values.get(b, {})
    plants = sorted(set(va) & set(vb))
    wins = 0.0
    counted = 0
    d = []
    for p in plants:
        x, y = va[p], vb[p]
        if x is None and y is None:
            continue
        counted += 1
        if x is None:
            continue
        if y is None:
            wins += 1
            continue
        wins += 1.0 if x < y else 0.5 if x == y else 0.0
        d.append(math.log(max(x, 1e-300)) - math.log(max(y, 1e-300)))
    diff = np.asarray(d)
    n = len(diff)
    result: Dict[str, Any] = {
        "a": a,
        "b": b,
        "plants": n,
        "win_rate": wins / counted if counted else None,
        "failed_a": sum(1 for p in plants if va[p] is None),
        "failed_b": sum(1 for p in plants if vb[p] is None),
    }
    if n == 0:
        result.update(ratio=None, ci=None, verdict="not distinguishable", plants_needed=None, negligible=False)
        return result
    mean = float(diff.mean())
    if n < 3 or float(np.ptp(diff)) == 0.0:
        low = high = mean
        if n < 3:
            low, high = -math.inf, math.inf
    else:
        ci = sp.bootstrap(
            (diff,), np.mean, confidence_level=CONFIDENCE, n_resamples=RESAMPLES, method="BCa",
            rng=np.random.default_rng(seed),
        ).confidence_interval
        low, high = float(ci.low), float(ci.high)
        if not (math.isfinite(low) and math.isfinite(high)):  # BCa degenerate: the percentile interval
            ci = sp.bootstrap(
                (diff,), np.mean, confidence_level=CONFIDENCE, n_resamples=RESAMPLES, method="percentile",
                rng=np.random.default_rng(seed),
            ).confidence_interval
            low, high = float(ci.low), float(ci.high)
    verdict = "better" if high < 0 else "worse" if low > 0 else "not distinguishable"
    sd = float(diff.std(ddof=1)) if n > 1 else math.nan
    needed = None
    negligible = False
    if verdict == "not distinguishable" and mean != 0 and math.isfinite(sd):
        estimate = (_Z * sd / abs(mean)) ** 2
        # Beyond MAX_NEEDED plants the difference is too small to matter, not a plan.
        negligible = estimate > MAX_NEEDED
        needed = None if negligible else max(n + 1, int(math.ceil(estimate)))
    result.update(
        ratio=math.exp(mean),
        ci=[math.exp(low), math.exp(high)],
        mean_log_ratio=mean,
        sd_log_ratio=sd,
        verdict=verdict,
        plants_needed=needed,
        negligible=negligible,
    )
    return result


def reversed_pair(p: Dict[str, Any]) -> Dict[str, Any]:
    """``b`` against ``a`` from ``a`` against ``b`` (the same plants, the same resamples)."""
    flip = {"better": "worse", "worse": "better"}
    r = dict(p, a=p["b"], b=p["a"], failed_a=p["failed_b"], failed_b=p["failed_a"])
    r["win_rate"] = None if p["win_rate"] is None else 1.0 - p["win_rate"]
    r["verdict"] = flip.get(p["verdict"], p["verdict"])
    if p.get("ratio") is not None:
        r["ratio"] = 1.0 / p["ratio"]
        low, high = p["ci"]
        r["ci"] = [1.0 / high if high > 0 else math.inf, 1.0 / low if low > 0 else math.inf]
        r["mean_log_ratio"] = -p["mean_log_ratio"]
    return r


def all_pairs(values: Dict[str, Dict[int, Optional[float]]], controllers: Sequence[str], seed: int = 0) -> Dict[str, Dict[str, Any]]:
    """``"a|b"`` -> :func:`paired` for every ordered pair (each bootstrap made once)."""
    out: Dict[str, Dict[str, Any]] = {}
    for i, a in enumerate(controllers):
        for b in controllers[i + 1 :]:
            p = paired(values, a, b, seed)
            out[f"{a}|{b}"] = p
            out[f"{b}|{a}"] = reversed_pair(p)
    return out


def geometric_mean(values: Dict[int, Optional[float]]) -> Optional[float]:
    ok = [v for v in values.values() if v is not None and v > 0]
    return math.exp(sum(math.log(v) for v in ok) / len(ok)) if ok else None


def ranking(
    values: Dict[str, Dict[int, Optional[float]]], controllers: Sequence[str], seed: int = 0,
    pairs: Optional[Dict[str, Dict[str, Any]]] = None,
) -> Dict[str, Any]:
    """The controllers best first (by the geometric mean of the metric), each step said to be
    "better, 95 % confidence" or "not distinguishable" from the next (``pairs``: the
    comparisons of :func:`all_pairs`, when made already)."""
    means = {c: geometric_mean(values.get(c, {})) for c in controllers}
    order = sorted(controllers, key=lambda c: _or_inf(means[c]))
    known = pairs or {}
    steps = [known.get(f"{a}|{b}") or paired(values, a, b, seed) for a, b in zip(order, order[1:])]
    return {"order": order, "geometric_mean": means, "steps": steps}


def _or_inf(value: Optional[float]) -> float:
    return math.inf if value is None else value


def premise(ground: Dict[str, Dict[int, Optional[float]]], space: Dict[str, Dict[int, Optional[float]]], controllers: Sequence[str]) -> Dict[str, Any]:
    """Per plant where every controller ran in both modes: is the ground ranking the space
    ranking, and Kendall's τ between the two."""
    plants = sorted(set.intersection(*(set(ground.get(c, {})) & set(space.get(c, {})) for c in controllers)))
    same = 0
    taus = []
    used = 0
    for p in plants:
        g_maybe = [ground[c][p] for c in controllers]
        s_maybe = [space[c][p] for c in controllers]
        if any(v is None for v in g_maybe + s_maybe):
            continue
        g = [_or_inf(v) for v in g_maybe]
        s = [_or_inf(v) for v in s_maybe]
        used += 1
        same += list(np.argsort(g, kind="stable")) == list(np.argsort(s, kind="stable"))
        if len(controllers) >= 2:
            tau = sp.kendalltau(g, s).statistic
            if math.isfinite(tau):
                taus.append(float(tau))
    return {
        "plants": used,
        "same_ranking": same,
        "same_ranking_share": same / used if used else None,
        "kendall_tau_mean": float(np.mean(taus)) if taus else None,
        "kendall_tau_min": float(np.min(taus)) if taus else None,
    }


def bound_share(values: Dict[int, Optional[float]], bound: float) -> Tuple[int, int]:
    """(plants within ``bound``, plants that ran or failed)."""
    return sum(1 for v in values.values() if v is not None and v <= bound), len(values)
