"""The bench's report: the ranking and verdict, the paper's claims checked on this plant,
``report.md`` with every table, ``summary.json`` with the same numbers, and the figures of the
paper (matplotlib, written as PNG files).

Table numbers are printed with four significant digits; ``summary.json`` has them in full.
Both come from :mod:`zerog.bench.metrics`, which reads only the records, so the tables can be
recomputed from ``records/*.mcap``.
"""

from __future__ import annotations

import json
import multiprocessing
import os
import time
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Set, Tuple

import numpy as np

from .gains import TITLES
from .pipeline import BenchResult, ControllerRun

#: The paper's bounds (section 4): cascaded PD+ within ±8e-3 rad, VS and PD+ within ±2e-2 rad.
CASCADE_BOUND = 8e-3
SINGLE_LOOP_BOUND = 2e-2


def _g(x: float) -> str:
    return f"{x:.4g}"


def _run(result: BenchResult, controller: str, mode: str) -> Optional[ControllerRun]:
    return next((r for r in result.runs if r.controller == controller and r.mode == mode), None)


#: Differences in tracking error below this fraction are not resolved by one bench run: on
#: the default robot, such differences between two controllers change sign from one seed to
#: the next (measured over seeds 0 to 2).
TIE = 0.05


def _tiers(runs: List[ControllerRun]) -> List[List[str]]:
    """The controllers best first, grouped: one within ``TIE`` of its group's best joins it."""
    tiers: List[List[str]] = []
    best = 0.0
    for r in sorted(runs, key=lambda r: r.metrics.worst_error):
        if tiers and r.metrics.worst_error <= (1 + TIE) * best:
            tiers[-1].append(r.controller)
        else:
            tiers.append([r.controller])
            best = r.metrics.worst_error
    return tiers


def _ahead(tiers: List[List[str]]) -> Set[Tuple[str, str]]:
    """The pairs (a, b) with a in a better tier than b."""
    return {(a, b) for i, t in enumerate(tiers) for a in t for u in tiers[i + 1 :] for b in u}


def _order(tiers: List[List[str]]) -> str:
    return " > ".join(" = ".join(TITLES[c] for c in t) for t in tiers)


def rank(result: BenchResult) -> None:
    """Ranks the controllers in each mode by their worst-joint ``max |e|``, with ties within
    ``TIE``, and writes the verdict: the controller to take is the best in space mode (the
    robot's mission), or in ground mode when space was not run; the verdict says whether the
    ground test predicted the space ranking (the paper's premise), up to ties."""
    for mode in result.options.modes:
        result.ranking[mode] = _tiers([r for r in result.runs if r.mode == mode])
    target = "space" if "space" in result.ranking else "ground"
    first = result.ranking[target][0]
    best_run = min((r for r in result.runs if r.mode == target), key=lambda r: r.metrics.worst_error)
    worst_joint = int(np.argmax(best_run.metrics.max_error))
    words = [
        f"Take {TITLES[best_run.controller]}: the smallest worst-joint tracking error in {target} mode, "
        f"{best_run.metrics.worst_error:.3g} rad (joint {worst_joint + 1}, at t = "
        f"{best_run.metrics.max_error_time[worst_joint]:.2f} s; while moving "
        f"{best_run.metrics.moving_max_error.max():.3g} rad)"
    ]
    if len(first) > 1:
        others = ", ".join(TITLES[c] for c in first if c != best_run.controller)
        words.append(
            f"; {others} within {100 * TIE:.0f} % of it, which one run does not resolve: choose among "
            "them on torque used and saturation (the tables), over several seeds, or with tuned gains (--gains)"
        )
    elif len(result.ranking[target]) > 1:
        second = min(
            (r for r in result.runs if r.mode == target and r.controller in result.ranking[target][1]),
            key=lambda r: r.metrics.worst_error,
        )
        ratio = second.metrics.worst_error / max(best_run.metrics.worst_error, 1e-300)
        words.append(f", {ratio:.2f}x better than the next ({TITLES[second.controller]})")
    saturated = int(best_run.metrics.saturated.sum())
    if saturated:
        words.append(f"; it saturated the torque in {saturated} joint-samples")
    if best_run.metrics.faulted:
        words.append(f"; it faulted in {best_run.metrics.faulted} samples")
    words.append(".")
    if "ground" in result.ranking and "space" in result.ranking:
        ground, space = _ahead(result.ranking["ground"]), _ahead(result.ranking["space"])
        inverted = sorted((a, b) for a, b in ground if (b, a) in space)
        if not inverted:
            words.append(
                " The ground test (with gravity compensation) ranks the controllers as the space runs "
                f"do, up to ties ({_order(result.ranking['ground'])} on the ground, "
                f"{_order(result.ranking['space'])} in space)."
            )
        else:
            pairs = ", ".join(f"{TITLES[a]} ahead of {TITLES[b]}" for a, b in inverted)
            words.append(
                f" The ground test inverts the space ranking for {pairs} (beyond the {100 * TIE:.0f} % "
                "ties): on this arm the ground test is not a faithful stand-in for those controllers."
            )
    result.verdict = "".join(words)


def check_claims(result: BenchResult) -> None:
    """The paper's ranking claims on the ground runs, each with its numbers: holds, does
    not hold, or not resolved (a comparison within ``TIE``)."""
    claims: List[Dict[str, Any]] = []

    def bound(controller: str, limit: float, text: str) -> None:
        r = _run(result, controller, "ground")
        if r is None:
            return
        worst = r.metrics.worst_error
        joint = int(np.argmax(r.metrics.max_error))
        claims.append(
            {
                "claim": text,
                "holds": bool(worst <= limit),
                "evidence": f"max abs e = {worst:.3g} rad (joint {joint + 1}, t = "
                f"{r.metrics.max_error_time[joint]:.2f} s), bound {limit:g} rad",
            }
        )

    def better(text: str, a: float, b: float, evidence: str) -> None:
        difference = (b - a) / max(abs(b), 1e-300)
        holds = None if abs(difference) < TIE else bool(a < b)
        claims.append({"claim": text, "holds": holds, "evidence": f"{evidence} ({100 * difference:+.1f} %)"})

    bound("cascaded_pd_plus", CASCADE_BOUND, "cascaded PD+ keeps every joint within ±8e-3 rad")
    bound("variable_structure", SINGLE_LOOP_BOUND, "VS keeps every joint within ±2e-2 rad")
    bound("pd_plus", SINGLE_LOOP_BOUND, "PD+ keeps every joint within ±2e-2 rad")
    vs, pd = _run(result, "variable_structure", "ground"), _run(result, "pd_plus", "ground")
    if vs is not None and pd is not None and result.model.dof >= 3:
        a, b = vs.metrics.rms_error[2], pd.metrics.rms_error[2]
        better("VS tracks joint 3 better than PD+ (RMS error)", a, b, f"RMS e3: VS {a:.3g} rad, PD+ {b:.3g} rad")
    cascade = _run(result, "cascaded_pd_plus", "ground")
    singles = [r for r in (vs, pd) if r is not None]
    if cascade is not None and singles:
        best_single = min(singles, key=lambda r: r.metrics.worst_error)
        better(
            "cascaded PD+ tracks better than the single-loop VS and PD+",
            cascade.metrics.worst_error,
            best_single.metrics.worst_error,
            f"max abs e: cascaded PD+ {cascade.metrics.worst_error:.3g} rad, best single-loop "
            f"({TITLES[best_single.controller]}) {best_single.metrics.worst_error:.3g} rad",
        )
    result.claims = claims


def summary(result: BenchResult) -> Dict[str, Any]:
    """Every number of the report, in full precision."""
    ident = result.identification
    return {
        "robot": result.model.name,
        "dof": result.model.dof,
        "options": {
            "urdf": None if result.options.urdf is None else str(result.options.urdf),
            "controllers": list(result.options.controllers),
            "modes": list(result.options.modes),
            "duration": result.options.duration,
            "seed": result.options.seed,
            "excitation_iterations": result.options.excitation_iterations,
            "excitation_fundamental": result.options.excitation_fundamental,
            "gains": None if result.options.gains is None else str(result.options.gains),
            "base": result.options.base,
            "tip": result.options.tip,
            "payload": result.options.payload,
        },
        "warnings": result.warnings,
        "plant": result.plant,
        "excitation": {
            "fundamental": result.excitation.fundamental,
            "condition": result.excitation.condition,
            "normalised_condition": result.excitation.normalised_condition,
            "start_condition": list(result.excitation.start_condition),
            "fine_grid_violation": result.excitation.fine_grid_violation,
            "seconds": result.excitation.seconds,
        },
        "identification": {
            "rank": ident.rank,
            "equations": ident.rows,
            "ols_relative_residual": ident.ols.relative_residual,
            "ols_condition_number": ident.ols.condition_number,
            "wls_relative_residual": None if ident.wls is None else ident.wls.relative_residual,
            "consistent_relative_residual": result.consistent.relative_residual,
            "median_relative_std_percent": float(np.median(ident.ols.relative_std_percent)),
            "validation": {
                k: {"global_relative": v.global_relative, "joint_relative": np.asarray(v.joint_relative).tolist(),
                    "joint_rms": np.asarray(v.joint_rms).tolist()}
                for k, v in result.validation.items()
            },
            "validation_all_samples": {
                k: {"global_relative": v.global_relative, "joint_relative": np.asarray(v.joint_relative).tolist(),
                    "joint_rms": np.asarray(v.joint_rms).tolist()}
                for k, v in result.validation_all_samples.items()
            },
            "consistency": {
                "consistent": result.consistency["consistent"],
                "smallest_mass_matrix_eigenvalue": result.consistency["smallest_mass_matrix_eigenvalue"],
                "smallest_pseudo_inertia_eigenvalue": float(np.min(result.consistency["pseudo_inertia_eigenvalues"])),
            },
        },
        "gains": {
            c: {k: (v if isinstance(v, str) else np.atleast_1d(v).tolist()) for k, v in g.items()}
            for c, g in result.gains.items()
            if c in result.options.controllers
        },
        "runs": [
            {
                "controller": r.controller,
                "mode": r.mode,
                "record": str(r.record_path.relative_to(result.folder)),
                **r.metrics.to_dict(),
                "real_time_factor": r.run.real_time_factor,
                "median_step_seconds": float(np.median(r.run.step_seconds)),
            }
            for r in result.runs
        ],
        "ranking": result.ranking,
        "verdict": result.verdict,
        "claims": result.claims,
        "timings": result.timings,
    }


def _table(header: List[str], rows: List[List[str]]) -> List[str]:
    # A "|" inside a cell (as in "max |e|") would split it: escaped.
    def line(cells: List[str]) -> str:
        return "| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |"

    return [line(header), "|" + "---|" * len(header)] + [line(row) for row in rows] + [""]


def markdown(result: BenchResult, figures: List[str]) -> str:
    """``report.md``."""
    o = result.options
    dof = result.model.dof
    joints = [f"j{i + 1}" for i in range(dof)]
    ident = result.identification
    lines = [
        f"# zerog bench: {result.model.name}",
        "",
        f"{dof} joints, test trajectory {o.duration:g} s, seed {o.seed}, controllers "
        + ", ".join(TITLES[c] for c in o.controllers)
        + f", modes {', '.join(o.modes)}.",
        "",
        "## Verdict",
        "",
        result.verdict,
        "",
        "Ranking by worst-joint max |e| (best first; `=` within "
        + f"{100 * TIE:.0f} %, which one run does not resolve): "
        + "; ".join(f"{m}: {_order(r)}" for m, r in result.ranking.items())
        + ".",
        "",
    ]
    if result.warnings:
        lines += ["**Warnings:**", ""] + [f"- {w}" for w in result.warnings] + [""]
    lines += ["## The paper's claims on this plant (ground runs)", ""]
    if not result.claims:
        lines += [
            "Not checked: the paper's claims are about ground runs and their controllers, and "
            "this run has none of them (see the options above).",
            "",
        ]
    else:
        answer = {True: "yes", False: "**no**", None: "not resolved"}
        lines += _table(
            ["claim", "holds", "evidence"],
            [[c["claim"], answer[c["holds"]], c["evidence"]] for c in result.claims],
        )
    if any(c["holds"] is None for c in result.claims):
        lines += [
            f"Not resolved: the two sides are within {100 * TIE:.0f} %, differences that change "
            "sign from one seed to the next on this plant.",
            "",
        ]
    if any(c["holds"] is False for c in result.claims):
        gains = (
            "the gains of the gains file and, for the others, one design rule"
            if o.gains is not None
            else "gains designed by one rule for every controller (the same closed-loop bandwidth) "
            "rather than tuned by trial and error as in the paper"
        )
        lines += [
            "A claim that does not hold is reported as measured: the plant (MuJoCo, with the "
            f"friction, armature, encoder and delay listed below) is not the paper's robot, with {gains}.",
            "",
        ]
    lines += ["## Tracking (from the records)", ""]
    for name, what, unit in (
        ("max_error", "max |e|", "rad"),
        ("max_error_time", "time of max |e|", "s"),
        ("moving_max_error", "max |e| while moving (desired speed >= 5 % of its peak)", "rad"),
        ("rms_error", "RMS e", "rad"),
        ("rms_torque", "RMS torque", "N m"),
        ("max_torque", "max |torque|", "N m"),
        ("saturated", "saturated samples", "count"),
    ):
        lines += [f"### {what} [{unit}]", ""]
        rows = []
        for r in result.runs:
            values = getattr(r.metrics, name)
            cells = [str(int(v)) for v in values] if name == "saturated" else [_g(v) for v in values]
            rows.append([TITLES[r.controller], r.mode] + cells)
        lines += _table(["controller", "mode"] + joints, rows)
    lines += ["## Identification", ""]
    ex = result.excitation
    lines += _table(
        ["quantity", "value"],
        [
            ["excitation cond(W1), start -> optimised", f"{_g(ex.start_condition[0])} -> {_g(ex.condition)}"],
            ["excitation cond(W1), normalised columns", _g(ex.normalised_condition)],
            ["limit use on a 10x finer grid", f"{100 * (1 + ex.fine_grid_violation):.1f} %"],
            ["base parameters (numeric rank)", str(ident.rank)],
            ["equations after processing", str(ident.rows)],
            ["OLS relative residual", _g(ident.ols.relative_residual)],
            ["WLS relative residual", "-" if ident.wls is None else _g(ident.wls.relative_residual)],
            ["physically consistent relative residual", _g(result.consistent.relative_residual)],
            ["OLS condition number", _g(ident.ols.condition_number)],
            ["median %σ of the base parameters (OLS)", _g(float(np.median(ident.ols.relative_std_percent)))],
            ["consistent model: all pseudo-inertias PSD, M(q) > 0", "yes" if result.consistency["consistent"] else "**no**"],
        ],
    )
    lines += ["### Held-out validation (relative torque error ‖e_j‖/‖τ_j‖)", ""]
    lines += [
        "On equations processed like the training ones (decimated, slow rows removed), then "
        "against the measured torque at every held-out sample (position filter only):",
        "",
    ]
    lines += _table(
        ["estimate", "equations", "global"] + joints,
        [
            [k, kind, _g(v.global_relative)] + [_g(x) for x in v.joint_relative]
            for kind, table in (("processed", result.validation), ("every sample", result.validation_all_samples))
            for k, v in table.items()
        ],
    )
    lines += ["## Plant and gains", ""]
    p = result.plant
    lines += _table(
        ["plant", *joints],
        [
            ["viscous friction [N m s/rad]", *(_g(v) for v in p["damping"])],
            ["dry friction [N m]", *(_g(v) for v in p["frictionloss"])],
            ["armature [kg m²]", *(_g(v) for v in p["armature"])],
            ["torque limit [N m]", *(_g(v) for v in p["torque_limit"])],
        ],
    )
    lines += [
        f"Encoder {p['encoder_counts']} counts/rev, position noise {p['position_noise']:g} rad, velocity "
        f"low-pass {p['velocity_cutoff']} Hz, {p['delay_steps']} step of delay, {p['timestep'] * 1e3:g} ms step"
        + (f", payload {p['payload']['mass']:g} kg" if p["payload"] else ", no payload")
        + ". The torque the identification sees is the applied motor torque itself (no torque "
        "sensor noise, offset or ripple), so its held-out errors are a best case. Every run "
        "starts at rest at q_d(0), the drives holding the arm against gravity.",
        "",
    ]
    gain_rows = []
    for c in o.controllers:
        for k, v in result.gains[c].items():
            cells = [v] * dof if isinstance(v, str) else [_g(x) for x in np.broadcast_to(v, (dof,))]
            gain_rows.append([TITLES[c], k, *cells])
    lines += _table(["controller", "gain", *joints], gain_rows)
    lines += ["## Figures", ""]
    lines += [f"![{Path(f).stem}](figures/{Path(f).name})" for f in figures]
    lines += ["", "## Records", ""]
    lines += [f"- `records/{Path(r.record_path).name}`: {TITLES[r.controller]}, {r.mode} mode" for r in result.runs]
    lines += ["- `records/excitation.mcap`, `records/validation.mcap`: the identification runs", ""]
    lines += ["## Timings", ""]
    lines += _table(["step", "seconds"], [[k, f"{v:.2f}"] for k, v in result.timings.items()])
    return "\n".join(lines)


#: The figures waiting to be drawn by :func:`_draw_one` in forked worker processes: set
#: before the workers are forked, so they inherit it (closures over the runs' arrays cannot be
#: pickled, and copying the records to the workers would cost more than drawing).
_PENDING: List[Tuple[str, Callable[[Any], Any]]] = []
_PENDING_FOLDER: List[Path] = []


def _save(plt: Any, fig: Any, path: Path) -> None:
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _draw_one(index: int) -> str:
    import matplotlib.pyplot as plt

    name, draw = _PENDING[index]
    _save(plt, draw(plt), _PENDING_FOLDER[0] / name)
    return name


def _workers(jobs: int) -> int:
    """Processes for drawing ``jobs`` figures: one per core this process may use, when fork
    is available (the workers inherit the figures' data); 1 draws them here."""
    if jobs < 2 or "fork" not in multiprocessing.get_all_start_methods():
        return 1
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    return max(1, min(cores, jobs))


def figures(result: BenchResult, folder: Path) -> List[str]:
    """The figures of the paper for these runs; returns their file names. Matplotlib draws
    one figure at a time on one core, and every figure is independent of the others: they are
    drawn in worker processes, one per core."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder.mkdir(exist_ok=True)
    jobs = _figure_jobs(result)
    workers = _workers(len(jobs))
    if workers == 1:
        for name, draw in jobs:
            _save(plt, draw(plt), folder / name)
        return [name for name, _ in jobs]
    _PENDING[:] = jobs
    _PENDING_FOLDER[:] = [folder]
    try:
        with multiprocessing.get_context("fork").Pool(workers) as pool:
            return pool.map(_draw_one, range(len(jobs)), chunksize=1)
    finally:
        _PENDING.clear()
        _PENDING_FOLDER.clear()


def _figure_jobs(result: BenchResult) -> List[Tuple[str, Callable[[Any], Any]]]:
    """The figures of the paper for these runs, each a file name and a function that draws
    it (given ``matplotlib.pyplot``) and returns the figure, in the report's order."""
    dof = result.model.dof
    jobs: List[Tuple[str, Callable[[Any], Any]]] = []

    def grid(plt: Any, title: str) -> Any:
        cols = 2 if dof > 1 else 1
        fig, axes = plt.subplots((dof + cols - 1) // cols, cols, figsize=(11, 2.2 * ((dof + 1) // 2)), squeeze=False)
        fig.suptitle(title)
        return fig, axes.ravel()

    every = max(1, len(result.runs[0].run.time) // 3000)
    ground = [r for r in result.runs if r.mode == "ground"] or result.runs
    # Figures 3, 4, 7: tracking per joint.
    def tracking(r: ControllerRun) -> Callable[[Any], Any]:
        def draw(plt: Any) -> Any:
            fig, axes = grid(plt, f"{TITLES[r.controller]} ({r.mode}): tracking per joint")
            t = r.run.time[::every]
            for j in range(dof):
                axes[j].plot(t, r.run.q_desired[::every, j], label="desired", lw=1.5)
                axes[j].plot(t, r.run.q[::every, j], "--", label="measured", lw=1)
                axes[j].set_ylabel(f"q{j + 1} [rad]")
            axes[0].legend(loc="upper right", fontsize=8)
            axes[min(dof, len(axes)) - 1].set_xlabel("t [s]")
            return fig

        return draw

    for r in ground:
        jobs.append((f"tracking_{r.controller}_{r.mode}.png", tracking(r)))

    # Figures 5 and 8: tracking errors, every controller on one figure per mode.
    def errors(mode: str) -> Callable[[Any], Any]:
        def draw(plt: Any) -> Any:
            runs = [r for r in result.runs if r.mode == mode]
            fig, axes = grid(plt, f"tracking error per joint ({mode} mode)")
            for r in runs:
                e = r.run.q_desired - r.run.q
                for j in range(dof):
                    axes[j].plot(r.run.time[::every], e[::every, j], lw=0.8, label=TITLES[r.controller])
            for j in range(dof):
                axes[j].set_ylabel(f"e{j + 1} [rad]")
                axes[j].set_xlabel("t [s]")
            axes[0].legend(loc="upper right", fontsize=8)
            return fig

        return draw

    for mode in result.options.modes:
        jobs.append((f"errors_{mode}.png", errors(mode)))

    # Figure 6: joints 3 and 6, VS against PD+, zoomed on a second around PD+'s worst joint-3 error.
    vs = next((r for r in ground if r.controller == "variable_structure"), None)
    pd = next((r for r in ground if r.controller == "pd_plus"), None)
    if vs is not None and pd is not None and dof >= 3:

        def zoom(plt: Any) -> Any:
            assert vs is not None and pd is not None
            # In the moving part: the first and last 5 % hold the starts from and stops at rest,
            # where dry friction, not the law, sets the error.
            e3 = np.abs(pd.run.q_desired[:, 2] - pd.run.q[:, 2])
            edge = len(e3) // 20
            k = edge + int(np.argmax(e3[edge : len(e3) - edge]))
            window = slice(max(0, k - 500), k + 500)
            shown = [j for j in (2, 5) if j < dof]
            fig, axes = plt.subplots(1, len(shown), figsize=(11, 3.2), squeeze=False)
            for ax, j in zip(axes.ravel(), shown):
                ax.plot(pd.run.time[window], pd.run.q_desired[window, j], label="desired", lw=1.5)
                ax.plot(vs.run.time[window], vs.run.q[window, j], "--", label="VS", lw=1)
                ax.plot(pd.run.time[window], pd.run.q[window, j], ":", label="PD+", lw=1)
                ax.set_title(f"joint {j + 1} (zoom)")
                ax.set_xlabel("t [s]")
                ax.set_ylabel("q [rad]")
            axes[0, 0].legend(fontsize=8)
            return fig

        jobs.append(("zoom_vs_pd_plus.png", zoom))

    # Ground against space error, per controller.
    def ground_vs_space(c: str, g: ControllerRun, s: ControllerRun) -> Callable[[Any], Any]:
        def draw(plt: Any) -> Any:
            fig, axes = grid(plt, f"{TITLES[c]}: ground against space tracking error")
            for j in range(dof):
                axes[j].plot(g.run.time[::every], (g.run.q_desired - g.run.q)[::every, j], lw=0.8, label="ground")
                axes[j].plot(s.run.time[::every], (s.run.q_desired - s.run.q)[::every, j], "--", lw=0.8, label="space")
                axes[j].set_ylabel(f"e{j + 1} [rad]")
                axes[j].set_xlabel("t [s]")
            axes[0].legend(loc="upper right", fontsize=8)
            return fig

        return draw

    for c in result.options.controllers:
        g = next((r for r in result.runs if r.controller == c and r.mode == "ground"), None)
        s = next((r for r in result.runs if r.controller == c and r.mode == "space"), None)
        if g is not None and s is not None:
            jobs.append((f"ground_vs_space_{c}.png", ground_vs_space(c, g, s)))

    # The identified model's torque against the measured one on the held-out run.
    def identified(plt: Any) -> Any:
        fig, axes = grid(plt, "held-out run: measured torque against the identified (consistent) model")
        for j, (measured, predicted) in enumerate(result.predicted):
            # Points, not lines: the rows slower than the velocity threshold are gone, and a line
            # across the gap would look like a torque step.
            axes[j].plot(measured, ".", ms=1.5, label="measured")
            axes[j].plot(predicted, ".", ms=1.5, label="identified")
            axes[j].set_ylabel(f"τ{j + 1} [N m]")
            axes[j].set_xlabel("equation (100 Hz sample, slow ones removed)")
        axes[0].legend(loc="upper right", fontsize=8)
        return fig

    jobs.append(("identified_torque.png", identified))

    # The excitation design's convergence.
    h = result.excitation.history
    if len(h["iteration"]):

        def convergence(plt: Any) -> Any:
            fig, ax = plt.subplots(figsize=(6, 3.2))
            ax.semilogy(h["iteration"], h["condition"], label="cond(W1)")
            ax.semilogy(h["iteration"], h["normalised_condition"], label="normalised")
            ax.set_xlabel("iteration")
            ax.legend()
            return fig

        jobs.append(("excitation_design.png", convergence))
    return jobs


def write_report(result: BenchResult) -> Path:
    """Ranks, checks the claims, and writes ``report.md``, ``summary.json`` and the figures."""
    out = result.folder
    start = time.perf_counter()
    rank(result)
    check_claims(result)
    names = figures(result, out / "figures") if result.options.figures else []
    result.timings["report (figures, tables)"] = time.perf_counter() - start
    result.timings["total (after the input checks)"] = time.perf_counter() - result.started
    (out / "summary.json").write_text(json.dumps(summary(result), indent=1))
    path = out / "report.md"
    path.write_text(markdown(result, names))
    result.report_path = path
    return path
