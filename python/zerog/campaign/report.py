"""The campaign's report: ``report.md`` (verdict, rankings, claims, premise, tables, the gain
rule and its gains), ``summary.json`` (every number in full) and ``figures/`` (per scenario,
the worst-joint error of each controller as box plots and CDFs, the win-rate matrices, and
the error traces of each scenario's recorded plant)."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Set, Tuple

import numpy as np

from ..bench.gains import TITLES
from ..bench.report import CASCADE_BOUND, SINGLE_LOOP_BOUND
from ..records import read_record
from . import stats
from .runs import MODES
from .scenarios import DESCRIPTIONS
from .tuning import NOISE_BUDGET, PHASE_MARGIN

PRIMARY = "worst_error"


def analyse(rows: Sequence[Dict[str, Any]], scenarios: Sequence[str], controllers: Sequence[str], seed: int) -> Dict[str, Any]:
    """Every statistic of the report."""
    out: Dict[str, Any] = {"scenarios": {}}
    present = [s for s in scenarios if any(r["scenario"] == s for r in rows)]
    for s in present:
        entry: Dict[str, Any] = {"modes": {}}
        for m in MODES:
            values = stats.table(rows, s, m, PRIMARY)
            pairs = stats.all_pairs(values, controllers, seed)
            entry["modes"][m] = {
                "ranking": stats.ranking(values, controllers, seed, pairs),
                "pairs": pairs,
                "failed": {c: sum(1 for v in values.get(c, {}).values() if v is None) for c in controllers},
                "runs": {c: len(values.get(c, {})) for c in controllers},
            }
        entry["premise"] = stats.premise(stats.table(rows, s, "ground", PRIMARY), stats.table(rows, s, "space", PRIMARY), controllers)
        entry["claims"] = claims(rows, s, controllers, seed, entry["modes"]["ground"]["pairs"])
        out["scenarios"][s] = entry
    out["verdict"], out["take"] = verdict(out["scenarios"], controllers)
    return out


def claims(
    rows: Sequence[Dict[str, Any]], scenario: str, controllers: Sequence[str], seed: int,
    pairs: Optional[Dict[str, Dict[str, Any]]] = None,
) -> List[Dict[str, Any]]:
    """The paper's claims over the plants of ``scenario`` (ground runs, as the paper's)."""
    found: List[Dict[str, Any]] = []
    if "variable_structure" in controllers and "pd_plus" in controllers:
        rms3 = stats.table(rows, scenario, "ground", "rms_error_j3") if any("rms_error_j3" in r for r in rows[:1]) else {}
        if rms3:
            p = stats.paired(rms3, "variable_structure", "pd_plus", seed)
            found.append({"claim": "VS tracks joint 3 better than PD+ (RMS error)", "holds": _holds([p]), "evidence": [p]})
    if "cascaded_pd_plus" in controllers:
        worst = stats.table(rows, scenario, "ground", PRIMARY)
        singles = [c for c in ("variable_structure", "pd_plus") if c in controllers]
        if singles:
            # The ground comparisons of the rankings, made again here only when not made there.
            ps = [stats.paired(worst, "cascaded_pd_plus", c, seed) for c in singles] if pairs is None else [
                pairs[f"cascaded_pd_plus|{c}"] for c in singles
            ]
            found.append({"claim": "cascaded PD+ tracks better than the single-loop VS and PD+", "holds": _holds(ps), "evidence": ps})
    worst = stats.table(rows, scenario, "ground", PRIMARY)
    for c, bound in (("cascaded_pd_plus", CASCADE_BOUND), ("variable_structure", SINGLE_LOOP_BOUND), ("pd_plus", SINGLE_LOOP_BOUND)):
        if c in controllers:
            within, total = stats.bound_share(worst.get(c, {}), bound)
            found.append({
                "claim": f"{TITLES[c]} keeps every joint within ±{bound:g} rad",
                "holds": None if total == 0 else within == total,
                "evidence": [{"within": within, "plants": total}],
            })
    return found


def _holds(pairs: List[Dict[str, Any]]) -> Any:
    if all(p["verdict"] == "better" for p in pairs):
        return True
    if any(p["verdict"] == "worse" for p in pairs):
        return False
    return None


def verdict(scenarios: Dict[str, Any], controllers: Sequence[str]) -> Tuple[str, str]:
    """The controller to take (space mode, the robot's mission) and why, in words."""
    if not scenarios:
        return "No runs yet.", ""
    score = {c: 0 for c in controllers}
    mean_log = {c: 0.0 for c in controllers}
    for entry in scenarios.values():
        space = entry["modes"]["space"]
        for key, p in space["pairs"].items():
            a, b = key.split("|")
            score[a] += {"better": 1, "worse": -1}.get(p["verdict"], 0)
        for c in controllers:
            g = space["ranking"]["geometric_mean"].get(c)
            mean_log[c] += math.log(g) if g else math.inf
    take = max(controllers, key=lambda c: (score[c], -mean_log[c]))
    if len(controllers) == 1:
        return f"Only {TITLES[take]} was run: nothing to compare.", take
    better: Dict[str, List[str]] = {}
    tied: Dict[str, List[str]] = {}
    worse: Dict[str, List[str]] = {}
    needed: Dict[str, List[int]] = {}
    small: Set[str] = set()
    for s, entry in scenarios.items():
        for c in controllers:
            if c == take:
                continue
            p = entry["modes"]["space"]["pairs"][f"{take}|{c}"]
            bucket = better if p["verdict"] == "better" else worse if p["verdict"] == "worse" else tied
            bucket.setdefault(c, []).append(s)
            if p["verdict"] == "not distinguishable" and p["plants_needed"]:
                needed.setdefault(c, []).append(p["plants_needed"])
            if p.get("negligible"):
                small.add(c)
    parts = []
    for c in controllers:
        if c == take:
            continue
        words = []
        if c in better:
            words.append(f"better than {TITLES[c]} on {', '.join(better[c])} with 95 % confidence")
        if c in tied:
            more = (
                f" (about {max(needed[c])} plants would resolve it)" if c in needed
                else " (a difference too small to resolve)" if c in small else ""
            )
            words.append(f"not distinguishable from {TITLES[c]} on {', '.join(tied[c])}{more}")
        if c in worse:
            words.append(f"worse than {TITLES[c]} on {', '.join(worse[c])} with 95 % confidence")
        parts.append("; ".join(words))
    return f"Take {TITLES[take]} (space mode, worst-joint max |e|): " + "; ".join(parts) + ".", take


def _g(x: Any) -> str:
    if x is None:
        return "-"
    if isinstance(x, float) and not math.isfinite(x):
        return "-"
    return f"{x:.3g}" if isinstance(x, float) else str(x)


def _table(header: List[str], rows: List[List[str]]) -> List[str]:
    def line(cells: List[str]) -> str:
        return "| " + " | ".join(str(c).replace("|", "\\|") for c in cells) + " |"

    return [line(header), "|" + "---|" * len(header)] + [line(r) for r in rows] + [""]


def _pair_text(p: Dict[str, Any]) -> str:
    if p["ratio"] is None:
        return "no paired runs"
    ci = p["ci"]
    interval = f"[{_g(ci[0])}, {_g(ci[1])}]" if math.isfinite(ci[1]) and ci[0] > 0 else "[too few plants for an interval]"
    text = f"x{p['ratio']:.3g} {interval}, wins {_g(p['win_rate'])}, n={p['plants']}: {p['verdict']}"
    if p.get("plants_needed"):
        text += f" (~{p['plants_needed']} plants to resolve)"
    elif p.get("negligible"):
        text += f" (more than {stats.MAX_NEEDED} plants to resolve: a negligible difference)"
    return text


def markdown(result: Any, options: Any, analysis: Dict[str, Any], figures: List[str]) -> str:
    state = result.state
    controllers = list(options.controllers)
    lines = [
        "# zerog campaign",
        "",
        f"{len(result.rows)} runs: scenarios {', '.join(analysis['scenarios'])}; up to {options.plants} plants each; "
        f"controllers {', '.join(TITLES[c] for c in controllers)}; ground and space; {result.basis.duration:g} s each; "
        f"seed {result.basis.seed}; run on {result.executor}.",
        "",
        "## Verdict",
        "",
        analysis["verdict"],
        "",
    ]
    if result.warnings:
        lines += ["**Warnings:**", ""] + [f"- {w}" for w in result.warnings] + [""]
    lines += [
        "## Rankings (worst-joint max |e|, geometric mean over the plants, best first)",
        "",
        "`>`: better, 95 % confidence (bootstrap of the paired log ratio); `~`: not distinguishable with the "
        "plants run. Ratios are the geometric mean of e_a / e_b with its 95 % interval; wins: the share of plants "
        "where the first has the smaller error.",
        "",
    ]
    rank_rows = []
    for s, entry in analysis["scenarios"].items():
        for m in MODES:
            r = entry["modes"][m]["ranking"]
            text = TITLES[r["order"][0]]
            for step, c in zip(r["steps"], r["order"][1:]):
                text += (" > " if step["verdict"] == "better" else " ~ ") + TITLES[c]
            detail = "; ".join(f"{TITLES[st['a']]} vs {TITLES[st['b']]}: {_pair_text(st)}" for st in r["steps"])
            rank_rows.append([s, m, text, detail])
    lines += _table(["scenario", "mode", "ranking", "each step"], rank_rows)
    lines += ["## Worst-joint max |e| per controller [rad] (median, 90th percentile, failed runs)", ""]
    rows = []
    for s in analysis["scenarios"]:
        for m in MODES:
            cells = [s, m]
            for c in controllers:
                v = [x for x in stats.table(result.rows, s, m, PRIMARY).get(c, {}).values()]
                ok = [x for x in v if x is not None]
                failed = len(v) - len(ok)
                cells.append(
                    f"{_g(float(np.median(ok)))}, {_g(float(np.percentile(ok, 90)))}" + (f", {failed} failed" if failed else "")
                    if ok else f"{failed} failed"
                )
            rows.append(cells)
    lines += _table(["scenario", "mode"] + [TITLES[c] for c in controllers], rows)
    lines += ["## Win rates (space mode: share of plants where the row's controller beats the column's)", ""]
    for s, entry in analysis["scenarios"].items():
        pairs = entry["modes"]["space"]["pairs"]
        lines += [f"**{s}**", ""]
        lines += _table(
            [""] + [TITLES[c] for c in controllers],
            [[TITLES[a]] + ["" if a == b else _g(pairs[f"{a}|{b}"]["win_rate"]) for b in controllers] for a in controllers],
        )
    lines += ["## The paper's claims over the plants (ground runs)", ""]
    answer = {True: "holds (95 %)", False: "**does not hold** (95 %)", None: "not resolved"}
    claim_rows = []
    for s, entry in analysis["scenarios"].items():
        for c in entry["claims"]:
            ev = c["evidence"]
            if "within" in ev[0]:
                text = f"{ev[0]['within']} of {ev[0]['plants']} plants within the bound"
                holds = {True: "holds on every plant", False: "**not on every plant**", None: "no runs"}[c["holds"]]
            else:
                text = "; ".join(f"vs {TITLES[p['b']]}: {_pair_text(p)}" for p in ev)
                holds = answer[c["holds"]]
            claim_rows.append([s, c["claim"], holds, text])
    lines += _table(["scenario", "claim", "result", "evidence"], claim_rows)
    lines += ["## The paper's premise: does the ground test rank the controllers as space does?", ""]
    lines += _table(
        ["scenario", "plants", "same ranking", "Kendall τ (mean)", "Kendall τ (min)"],
        [
            [s, str(e["premise"]["plants"]), f"{e['premise']['same_ranking']} ({_g(e['premise']['same_ranking_share'])})",
             _g(e["premise"]["kendall_tau_mean"]), _g(e["premise"]["kendall_tau_min"])]
            for s, e in analysis["scenarios"].items()
        ],
    )
    lines += ["## Scenarios", ""]
    lines += _table(["scenario", "plants drawn"], [[s, DESCRIPTIONS.get(s, s)] for s in analysis["scenarios"]])
    lines += [
        f"The rated payload is {_g(result.basis.nominal.rated_payload)} kg. Each plant is run by every controller in both "
        "modes (paired): the same parameters and the same noise. Every row, with the drawn parameters, is in "
        "`results.csv`; the ground runs of plant 0 of each scenario (the figures' traces) are in `records/`.",
        "",
    ]
    lines += ["## Gains: the rule and what it gives", ""]
    lines += [
        "One rule for every controller: each is tuned to its own best on the nominal identified arm under the same "
        f"limits. At each bandwidth tried, the bench's design (the same error dynamics on every joint, scaled by its "
        f"inertia) must keep the torque noise from the plant's encoder within {100 * NOISE_BUDGET:g} % of the torque "
        f"limit (RMS), keep a phase margin of at least {PHASE_MARGIN:g}° with the plant's delay, and run the test "
        "trajectory on the nominal plant without a saturated or faulted sample; of those, the bandwidth with the "
        "smallest worst-joint max |e| on that run is the controller's (VS: with the thinnest boundary layer that keeps "
        "the margin). A controller with a section in the gains file keeps the file's gains.",
        "",
    ]
    tuning = state["tuning"]
    cand_rows = []
    for c, cands in tuning["candidates"].items():
        for x in cands:
            cand_rows.append([
                TITLES[c], _g(x["bandwidth"]), f"{100 * x['max_noise_share']:.2g} %", f"{x['min_phase_margin']:.0f}°",
                _g(x["worst_error"]), _g(x["saturated"]), "**chosen**" if tuning["chosen"].get(c) == x["bandwidth"] else
                ("yes" if x["admissible"] else "no"),
            ])
    lines += _table(["controller", "ω [rad/s]", "noise (worst joint)", "phase margin (worst joint)", "nominal max |e|", "saturated", "admissible"], cand_rows)
    fixed = [TITLES[c] for c, w in tuning["chosen"].items() if w is None]
    if fixed:
        lines += [f"Gains from the gains file ({result.state['options']['gains']}), not tuned: {', '.join(fixed)}.", ""]
    dof = len(result.basis.nominal.damping)
    gain_rows = []
    for c in controllers:
        for k, v in result.basis.gains[c].items():
            cells = [v] * dof if isinstance(v, str) else [_g(float(x)) for x in np.broadcast_to(v, (dof,))]
            gain_rows.append([TITLES[c], k, *cells])
    lines += _table(["controller", "gain", *[f"j{j + 1}" for j in range(dof)]], gain_rows)
    ident = state["identification"]
    lines += [
        "## Identification (once, as `zerog bench` does it)",
        "",
        f"{ident['rank']} base parameters from {ident['equations']} equations; held-out relative torque error "
        + ", ".join(f"{k} {_g(v)}" for k, v in ident["held_out_relative_error"].items())
        + ". The excitation and held-out records are in `identification/`.",
        "",
        "## Figures",
        "",
    ]
    lines += [f"![{Path(f).stem}](figures/{f})" for f in figures]
    lines += ["", f"Wall time of this invocation: {result.seconds:.0f} s, {result.ran} runs.", ""]
    t = result.throughput
    if t.get("runs"):
        lines[-1:-1] = [
            f"Its runs took {t['seconds']:.0f} s on {t['workers']} workers: {t['runs_per_minute']:.1f} runs per minute, "
            f"{t['simulated_seconds_per_wall_second']:.1f} simulated seconds per wall-clock second.",
            "",
        ]
    names = {"identification": "identification", "tuning": "tuning (its trial runs included)",
             "workers_start": "starting the workers", "first_result": "the first results after the runs began"}
    phases = [f"{names[k]} {v:.1f} s" for k, v in t.get("phases", {}).items() if k in names]
    if phases:
        lines[-1:-1] = ["Phases of this invocation: " + ", ".join(phases) + ".", ""]
    return "\n".join(lines)


def figures(result: Any, options: Any, analysis: Dict[str, Any], folder: Path) -> List[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder.mkdir(exist_ok=True)
    controllers = list(options.controllers)
    scenarios = list(analysis["scenarios"])
    names: List[str] = []
    if not scenarios:
        return names

    def save(fig: Any, name: str) -> None:
        # Fixed margins: tight_layout measures every tick label of every panel, seconds per
        # figure of 8 log-scaled panels.
        fig.subplots_adjust(left=0.07, right=0.98, bottom=0.14, top=0.9, wspace=0.35, hspace=0.7)
        fig.savefig(folder / name, dpi=80)
        plt.close(fig)
        names.append(name)

    cols = min(4, len(scenarios))
    grid_rows = (len(scenarios) + cols - 1) // cols
    for m in MODES:
        fig, axes = plt.subplots(grid_rows, cols, figsize=(3.6 * cols, 3.0 * grid_rows), squeeze=False)
        for ax, s in zip(axes.ravel(), scenarios):
            values = stats.table(result.rows, s, m, PRIMARY)
            data = [[v for v in values.get(c, {}).values() if v is not None] or [math.nan] for c in controllers]
            ax.boxplot(data, showfliers=True)
            ax.set_xticks(range(1, len(controllers) + 1), [TITLES[c] for c in controllers], rotation=30, fontsize=7)
            ax.set_yscale("log")
            ax.set_title(s, fontsize=9)
            ax.set_ylabel("worst-joint max |e| [rad]", fontsize=7)
        for ax in axes.ravel()[len(scenarios):]:
            ax.axis("off")
        fig.suptitle(f"worst-joint error over the plants ({m} mode)")
        save(fig, f"box_{m}.png")
        fig, axes = plt.subplots(grid_rows, cols, figsize=(3.6 * cols, 3.0 * grid_rows), squeeze=False)
        for ax, s in zip(axes.ravel(), scenarios):
            values = stats.table(result.rows, s, m, PRIMARY)
            for c in controllers:
                v = np.sort([x for x in values.get(c, {}).values() if x is not None])
                if len(v):
                    ax.step(v, np.arange(1, len(v) + 1) / len(v), where="post", label=TITLES[c])
            ax.set_xscale("log")
            ax.set_title(s, fontsize=9)
            ax.set_xlabel("worst-joint max |e| [rad]", fontsize=7)
        axes.ravel()[0].legend(fontsize=7)
        for ax in axes.ravel()[len(scenarios):]:
            ax.axis("off")
        fig.suptitle(f"CDF of the worst-joint error ({m} mode)")
        save(fig, f"cdf_{m}.png")
    fig, axes = plt.subplots(grid_rows, cols, figsize=(3.4 * cols, 3.0 * grid_rows), squeeze=False)
    for ax, s in zip(axes.ravel(), scenarios):
        pairs = analysis["scenarios"][s]["modes"]["space"]["pairs"]
        w = np.array([[np.nan if a == b else (pairs[f"{a}|{b}"]["win_rate"] if pairs[f"{a}|{b}"]["win_rate"] is not None else np.nan)
                       for b in controllers] for a in controllers])
        ax.imshow(w, vmin=0, vmax=1, cmap="RdYlGn")
        labels = [TITLES[c] for c in controllers]
        ax.set_xticks(range(len(controllers)), labels, rotation=30, fontsize=7)
        ax.set_yticks(range(len(controllers)), labels, fontsize=7)
        for i in range(len(controllers)):
            for j in range(len(controllers)):
                if i != j and np.isfinite(w[i, j]):
                    ax.text(j, i, f"{w[i, j]:.2f}", ha="center", va="center", fontsize=7)
        ax.set_title(f"{s}: row beats column", fontsize=9)
    for ax in axes.ravel()[len(scenarios):]:
        ax.axis("off")
    fig.suptitle("win rates (space mode)")
    save(fig, "win_rates_space.png")
    # The recorded plant of each scenario: the worst joint's error over time, ground mode.
    fig, axes = plt.subplots(grid_rows, cols, figsize=(3.8 * cols, 2.8 * grid_rows), squeeze=False)
    drawn = False
    for ax, s in zip(axes.ravel(), scenarios):
        for c in controllers:
            # This invocation's runs left their traces in memory; earlier ones are read back.
            trace = getattr(result, "traces", {}).get((s, c))
            path = result.folder / "records" / f"{s}_{c}_ground.mcap"
            if trace is None and path.exists():
                trace = error_trace(read_record(path))
            if trace is None:
                continue
            t, e, j = trace
            ax.plot(t, e, lw=0.8, label=f"{TITLES[c]} (j{j + 1})")
            drawn = True
        ax.set_title(f"{s}, plant 0", fontsize=9)
        ax.set_xlabel("t [s]", fontsize=7)
        ax.set_ylabel("|e| [rad]", fontsize=7)
        ax.legend(fontsize=6)
    for ax in axes.ravel()[len(scenarios):]:
        ax.axis("off")
    if drawn:
        fig.suptitle("worst joint's error, plant 0 of each scenario (ground mode, from records/)")
        save(fig, "errors_plant0_ground.png")
    else:
        plt.close(fig)
    return names


#: Points of an error trace in the figure (the record's samples, evenly thinned).
TRACE_POINTS = 2000


def error_trace(record: Any) -> Optional[Tuple[np.ndarray, np.ndarray, int]]:
    """The figure's trace of ``record``: times, ``|e|`` of its worst joint (thinned to about
    :data:`TRACE_POINTS` samples) and that joint's index; None for a record without a
    reference."""
    if record.reference is None:
        return None
    e = np.abs(record.reference.q - record.joint_state.q)
    j = int(np.argmax(e.max(axis=0)))
    every = max(1, len(e) // TRACE_POINTS)
    return record.joint_state.t[::every], e[::every, j], j


def write_report(result: Any, options: Any) -> Path:
    analysis = analyse(result.rows, list(options.scenarios), list(options.controllers), result.basis.seed)
    names = figures(result, options, analysis, result.folder / "figures") if options.figures else []
    summary = {
        "verdict": analysis["verdict"],
        "take": analysis["take"],
        "scenarios": analysis["scenarios"],
        "options": result.state["options"],
        "tuning": result.state["tuning"],
        "gains": result.basis.gains,
        "identification": result.state["identification"],
        "rated_payload": result.basis.nominal.rated_payload,
        "runs": len(result.rows),
        "failed_runs": sum(1 for r in result.rows if r["status"] != "ok"),
        "warnings": result.warnings,
        "executor": result.executor,
        "seconds": result.seconds,
        "runs_this_invocation": result.ran,
        "throughput": result.throughput,
    }
    (result.folder / "summary.json").write_text(json.dumps(_finite(summary), indent=1, default=_json, allow_nan=False))
    path = result.folder / "report.md"
    path.write_text(markdown(result, options, analysis, names))
    result.summary = summary
    result.report_path = path
    written: Path = path
    return written


def _finite(x: Any) -> Any:
    """``x`` with every non-finite float as None (JSON has no infinity)."""
    if isinstance(x, dict):
        return {k: _finite(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_finite(v) for v in x]
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def _json(x: Any) -> Any:
    if isinstance(x, (np.floating, np.integer)):
        return x.item()
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return str(x)
