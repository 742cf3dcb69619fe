"""The bench's report: the ranking and verdict, the paper's claims checked on this plant,
``report.md`` with every table, ``summary.json`` with the same numbers, and the figures of the
paper (matplotlib, written as PNG files).

Table numbers are printed with four significant digits; ``summary.json`` has them in full.
Both come from :mod:`zerog.bench.metrics`, which reads only the records, so the tables can be
recomputed from ``records/*.mcap``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Dict, List, Optional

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


def rank(result: BenchResult) -> None:
    """Ranks the controllers in each mode by their worst-joint ``max |e|`` and writes the
    verdict: the controller to take is the best in space mode (the robot's mission), or in
    ground mode when space was not run; the verdict says whether the ground test predicted
    the space ranking, the paper's premise."""
    for mode in result.options.modes:
        runs = sorted((r for r in result.runs if r.mode == mode), key=lambda r: r.metrics.worst_error)
        result.ranking[mode] = [r.controller for r in runs]
    target = "space" if "space" in result.ranking else "ground"
    best = result.ranking[target][0]
    best_run = _run(result, best, target)
    assert best_run is not None
    words = [
        f"Take {TITLES[best]}: the smallest worst-joint tracking error in {target} mode, "
        f"{best_run.metrics.worst_error:.3g} rad"
    ]
    if len(result.ranking[target]) > 1:
        second = _run(result, result.ranking[target][1], target)
        assert second is not None
        ratio = second.metrics.worst_error / max(best_run.metrics.worst_error, 1e-300)
        words.append(f", {ratio:.2f}x better than the next ({TITLES[second.controller]})")
        if ratio < 1.05:
            words.append(
                "; within 5 % the two are practically tied on this arm, so choose between them on "
                "torque used and saturation (the tables) or with tuned gains (--gains)"
            )
    saturated = int(best_run.metrics.saturated.sum())
    if saturated:
        words.append(f"; it saturated the torque in {saturated} joint-samples")
    if best_run.metrics.faulted:
        words.append(f"; it faulted in {best_run.metrics.faulted} samples")
    words.append(".")
    if "ground" in result.ranking and "space" in result.ranking:
        if result.ranking["ground"] == result.ranking["space"]:
            words.append(" The ground test (with gravity compensation) ranks the controllers as the space runs do.")
        else:
            words.append(
                " The ground test ranks them differently from the space runs ("
                + " > ".join(TITLES[c] for c in result.ranking["ground"])
                + " on the ground, "
                + " > ".join(TITLES[c] for c in result.ranking["space"])
                + " in space): on this arm the ground test is not a faithful stand-in."
            )
    result.verdict = "".join(words)


def check_claims(result: BenchResult) -> None:
    """The paper's ranking claims on the ground runs, each with its numbers and a plain
    pass or fail."""
    claims = []

    def bound(controller: str, limit: float, text: str) -> None:
        r = _run(result, controller, "ground")
        if r is None:
            return
        worst = r.metrics.worst_error
        joint = int(np.argmax(r.metrics.max_error)) + 1
        claims.append(
            {
                "claim": text,
                "holds": bool(worst <= limit),
                "evidence": f"max |e| = {worst:.3g} rad (joint {joint}), bound {limit:g} rad",
            }
        )

    bound("cascaded_pd_plus", CASCADE_BOUND, "cascaded PD+ keeps every joint within ±8e-3 rad")
    bound("variable_structure", SINGLE_LOOP_BOUND, "VS keeps every joint within ±2e-2 rad")
    bound("pd_plus", SINGLE_LOOP_BOUND, "PD+ keeps every joint within ±2e-2 rad")
    vs, pd = _run(result, "variable_structure", "ground"), _run(result, "pd_plus", "ground")
    if vs is not None and pd is not None and result.model.dof >= 3:
        a, b = vs.metrics.rms_error[2], pd.metrics.rms_error[2]
        claims.append(
            {
                "claim": "VS tracks joint 3 better than PD+ (RMS error)",
                "holds": bool(a < b),
                "evidence": f"RMS e3: VS {a:.3g} rad, PD+ {b:.3g} rad",
            }
        )
    cascade = _run(result, "cascaded_pd_plus", "ground")
    singles = [r for r in (vs, pd) if r is not None]
    if cascade is not None and singles:
        best_single = min(singles, key=lambda r: r.metrics.worst_error)
        claims.append(
            {
                "claim": "cascaded PD+ tracks better than the single-loop VS and PD+",
                "holds": bool(cascade.metrics.worst_error < best_single.metrics.worst_error),
                "evidence": f"max |e|: cascaded PD+ {cascade.metrics.worst_error:.3g} rad, "
                f"best single-loop ({TITLES[best_single.controller]}) {best_single.metrics.worst_error:.3g} rad",
            }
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
            "payload": result.options.payload,
        },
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
                "record": str(r.record_path.relative_to(result.options.out)),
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
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return lines + [""]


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
        "Ranking by worst-joint max |e| (best first): "
        + "; ".join(f"{m}: " + " > ".join(TITLES[c] for c in r) for m, r in result.ranking.items())
        + ".",
        "",
        "## The paper's claims on this plant (ground runs)",
        "",
    ]
    lines += _table(
        ["claim", "holds", "evidence"],
        [[c["claim"], "yes" if c["holds"] else "**no**", c["evidence"]] for c in result.claims],
    )
    if any(not c["holds"] for c in result.claims):
        lines += [
            "A claim that does not hold is reported as measured: the plant (MuJoCo, with the "
            "friction, armature, encoder and delay listed below) is not the paper's robot, and "
            "the gains are designed by one rule for every controller rather than tuned by trial "
            "and error as in the paper.",
            "",
        ]
    lines += ["## Tracking (from the records)", ""]
    for name, what, unit in (
        ("max_error", "max |e|", "rad"),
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
    lines += _table(
        ["estimate", "global"] + joints,
        [
            [k, _g(v.global_relative)] + [_g(x) for x in v.joint_relative]
            for k, v in result.validation.items()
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
        + (f", payload {p['payload']['mass']:g} kg." if p["payload"] else ", no payload."),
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


def figures(result: BenchResult, folder: Path) -> List[str]:
    """The figures of the paper for these runs; returns their file names."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    dof = result.model.dof
    names: List[str] = []

    def save(fig: Any, name: str) -> None:
        fig.tight_layout()
        fig.savefig(folder / name, dpi=90)
        plt.close(fig)
        names.append(name)

    def grid(title: str) -> Any:
        cols = 2 if dof > 1 else 1
        fig, axes = plt.subplots((dof + cols - 1) // cols, cols, figsize=(11, 2.2 * ((dof + 1) // 2)), squeeze=False)
        fig.suptitle(title)
        return fig, axes.ravel()

    every = max(1, len(result.runs[0].run.time) // 3000)
    ground = [r for r in result.runs if r.mode == "ground"] or result.runs
    # Figures 3, 4, 7: tracking per joint.
    for r in ground:
        fig, axes = grid(f"{TITLES[r.controller]} ({r.mode}): tracking per joint")
        t = r.run.time[::every]
        for j in range(dof):
            axes[j].plot(t, r.run.q_desired[::every, j], label="desired", lw=1.5)
            axes[j].plot(t, r.run.q[::every, j], "--", label="measured", lw=1)
            axes[j].set_ylabel(f"q{j + 1} [rad]")
        axes[0].legend(loc="upper right", fontsize=8)
        axes[min(dof, len(axes)) - 1].set_xlabel("t [s]")
        save(fig, f"tracking_{r.controller}_{r.mode}.png")
    # Figures 5 and 8: tracking errors, every controller on one figure per mode.
    for mode in result.options.modes:
        runs = [r for r in result.runs if r.mode == mode]
        fig, axes = grid(f"tracking error per joint ({mode} mode)")
        for r in runs:
            e = r.run.q_desired - r.run.q
            for j in range(dof):
                axes[j].plot(r.run.time[::every], e[::every, j], lw=0.8, label=TITLES[r.controller])
        for j in range(dof):
            axes[j].set_ylabel(f"e{j + 1} [rad]")
        axes[0].legend(loc="upper right", fontsize=8)
        save(fig, f"errors_{mode}.png")
    # Figure 6: joints 3 and 6, VS against PD+, zoomed on a second around PD+'s worst joint-3 error.
    vs = next((r for r in ground if r.controller == "variable_structure"), None)
    pd = next((r for r in ground if r.controller == "pd_plus"), None)
    if vs is not None and pd is not None and dof >= 3:
        e3 = np.abs(pd.run.q_desired[:, 2] - pd.run.q[:, 2])
        k = int(np.argmax(e3))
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
        save(fig, "zoom_vs_pd_plus.png")
    # Ground against space error, per controller.
    for c in result.options.controllers:
        g = next((r for r in result.runs if r.controller == c and r.mode == "ground"), None)
        s = next((r for r in result.runs if r.controller == c and r.mode == "space"), None)
        if g is None or s is None:
            continue
        fig, axes = grid(f"{TITLES[c]}: ground against space tracking error")
        for j in range(dof):
            axes[j].plot(g.run.time[::every], (g.run.q_desired - g.run.q)[::every, j], lw=0.8, label="ground")
            axes[j].plot(s.run.time[::every], (s.run.q_desired - s.run.q)[::every, j], "--", lw=0.8, label="space")
            axes[j].set_ylabel(f"e{j + 1} [rad]")
        axes[0].legend(loc="upper right", fontsize=8)
        save(fig, f"ground_vs_space_{c}.png")
    # The identified model's torque against the measured one on the held-out run.
    fig, axes = grid("held-out run: measured torque against the identified (consistent) model")
    for j, (measured, predicted) in enumerate(result.predicted):
        axes[j].plot(measured, lw=1, label="measured")
        axes[j].plot(predicted, "--", lw=1, label="identified")
        axes[j].set_ylabel(f"τ{j + 1} [N m]")
    axes[0].legend(loc="upper right", fontsize=8)
    save(fig, "identified_torque.png")
    # The excitation design's convergence.
    h = result.excitation.history
    if len(h["iteration"]):
        fig, ax = plt.subplots(figsize=(6, 3.2))
        ax.semilogy(h["iteration"], h["condition"], label="cond(W1)")
        ax.semilogy(h["iteration"], h["normalised_condition"], label="normalised")
        ax.set_xlabel("iteration")
        ax.legend()
        save(fig, "excitation_design.png")
    return names


def write_report(result: BenchResult) -> Path:
    """Ranks, checks the claims, and writes ``report.md``, ``summary.json`` and the figures."""
    out = Path(result.options.out)
    rank(result)
    check_claims(result)
    names = figures(result, out / "figures") if result.options.figures else []
    (out / "summary.json").write_text(json.dumps(summary(result), indent=1))
    path = out / "report.md"
    path.write_text(markdown(result, names))
    result.report_path = path
    return path
