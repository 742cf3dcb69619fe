"""``zerog bench``: identify the arm on a MuJoCo plant, compare the controllers with the
identified model on the ground and in space, write a report and say which to take.

Run ``zerog bench --help`` (or ``python -m zerog.bench``). The steps are in
:mod:`zerog.bench.pipeline`, the report in :mod:`zerog.bench.report`.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Callable, List, Optional

from .gains import CONTROLLERS, controller_name
from .pipeline import BenchError, BenchOptions, BenchResult, prepare, run_bench
from .report import write_report

__all__ = ["BenchError", "BenchOptions", "BenchResult", "main", "run"]


def run(options: BenchOptions, progress: Callable[[str], None] = print) -> BenchResult:
    """The whole bench: checks, runs, report. Returns the result (``result.report_path``)."""
    prepared = prepare(options)
    try:
        result = run_bench(prepared, progress)
    except ValueError as e:
        # Identification or a controller refusing what the run produced (an experiment
        # that does not excite every parameter, ...): one line, not a traceback.
        raise BenchError(f"the run stopped: {e}") from None
    progress("[4/5] report: tables, figures and records")
    write_report(result)
    return result


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="zerog bench",
        description="Identify the arm on a MuJoCo plant, then compare PD+, VS, cascaded PD+ and computed "
        "torque with the identified model, on the ground (gravity compensated) and in space (no gravity), "
        "and say which to take.",
    )
    p.add_argument("--urdf", type=Path, help="the arm's URDF (default: the embedded KUKA KR 210)")
    p.add_argument("--base", help="base link of the chain (default: the URDF's root)")
    p.add_argument("--tip", help="tip link of the chain (default: the end of the only moving chain)")
    p.add_argument(
        "--controllers",
        default=",".join(CONTROLLERS),
        help="comma-separated controllers to compare (pd_plus, variable_structure, cascaded_pd_plus, "
        "computed_torque; or pd+, vs, cascade, ct); default: all",
    )
    p.add_argument("--gains", type=Path, help="a TOML or JSON gains file (see zerog.bench.gains)")
    p.add_argument("--duration", type=float, default=30.0, help="test trajectory duration [s] (default 30)")
    p.add_argument("--out", type=Path, default=Path("zerog-bench-report"), help="report folder (default ./zerog-bench-report)")
    p.add_argument("--seed", type=int, default=0, help="random seed: the same seed gives the same report (default 0)")
    p.add_argument("--mode", choices=("both", "ground", "space"), default="both", help="ground, space or both (default)")
    p.add_argument("--excitation-iterations", type=int, default=150, help="optimiser iterations of the excitation design (default 150; it stops earlier when converged)")
    p.add_argument(
        "--excitation-fundamental",
        type=float,
        default=0.5,
        help="fundamental of the excitation [rad/s]; one period (2π/w_f) is one identification run (default 0.5)",
    )
    p.add_argument("--payload", type=float, help="a payload [kg] on the plant's last link (default: none)")
    p.add_argument("--no-figures", action="store_true", help="tables and records only")
    return p


def main(argv: Optional[List[str]] = None) -> int:
    args = _parser().parse_args(argv)
    try:
        controllers = [controller_name(c) for c in args.controllers.split(",") if c.strip()]
    except ValueError as e:
        print(f"zerog bench: {e}", file=sys.stderr)
        return 2
    options = BenchOptions(
        urdf=args.urdf,
        base=args.base,
        tip=args.tip,
        controllers=controllers,
        gains=args.gains,
        duration=args.duration,
        out=args.out,
        seed=args.seed,
        modes=("ground", "space") if args.mode == "both" else (args.mode,),
        excitation_iterations=args.excitation_iterations,
        excitation_fundamental=args.excitation_fundamental,
        payload=args.payload,
        figures=not args.no_figures,
    )
    start = time.perf_counter()
    try:
        result = run(options, progress=lambda line: print(line, flush=True))
    except BenchError as e:
        # One line whatever the cause (MuJoCo's compiler errors span several).
        message = "; ".join(line.strip() for line in str(e).splitlines() if line.strip())
        print(f"zerog bench: {message}", file=sys.stderr)
        return 2
    print(f"[5/5] verdict ({time.perf_counter() - start:.0f} s in all)")
    for mode, tiers in result.ranking.items():
        print(f"      ranking, {mode}: " + " > ".join(" = ".join(t) for t in tiers))
    answer = {True: "holds", False: "does NOT hold", None: "not resolved"}
    for claim in result.claims:
        print(f"      paper: {claim['claim']}: {answer[claim['holds']]} ({claim['evidence']})")
    for warning in result.warnings:
        print(f"      warning: {warning}")
    print(result.verdict)
    print(f"report: {Path(result.report_path or '').resolve()}")
    return 0
