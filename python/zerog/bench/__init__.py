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
from typing import Callable, List, NoReturn, Optional

from .closed_loop import LOOPS
from .gains import CONTROLLERS, controller_name
from .pipeline import BenchError, BenchOptions, BenchResult, prepare, run_bench
from .report import write_report
from .report_folder import PublishError

__all__ = ["BenchError", "BenchOptions", "BenchResult", "main", "run"]


def run(options: BenchOptions, progress: Callable[[str], None] = print) -> BenchResult:
    """The whole bench: checks, runs, report. Returns the result (``result.report_path``).

    The run writes into a staging folder that becomes ``options.out`` only when the report is
    complete: a run that fails or is interrupted leaves ``options.out`` as it was."""
    prepared = prepare(options)
    folder = prepared.folder
    try:
        try:
            result = run_bench(prepared, progress)
        except ValueError as e:
            # Identification or a controller refusing what the run produced (an experiment
            # that does not excite every parameter, ...): one line, not a traceback.
            raise BenchError(f"the run stopped: {e}") from None
        progress("[4/5] report: tables, figures and records")
        write_report(result)
        folder.publish(warn=result.warnings.append)
    except PublishError as e:
        raise BenchError(str(e)) from None  # the finished report stays where it says
    except KeyboardInterrupt:
        if not folder.published:
            folder.discard()
            raise
        # Ctrl-C held back while the report moved into place: the run is complete.
    except BaseException:
        folder.discard()
        raise
    for r in result.runs:
        r.record_path = folder.target / r.record_path.relative_to(folder.staging)
    result.folder = folder.target
    result.report_path = folder.target / "report.md"
    return result


class _OneLineParser(argparse.ArgumentParser):
    """argparse's errors in one line (its usage block is what ``--help`` is for)."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: {_one_line(message)} (see --help)\n")


def _one_line(message: str) -> str:
    """``message`` on one line, with an echoed input of any length cut to a readable size."""
    line = "; ".join(part.strip() for part in message.splitlines() if part.strip())
    if len(line) > _MAX_LINE:
        line = f"{line[: _MAX_LINE // 2]} … {line[-_MAX_LINE // 4 :]} ({len(line)} characters in all)"
    return line


#: The longest error line printed: a name or path echoed from the input can be any length.
_MAX_LINE = 1000


def _parser() -> argparse.ArgumentParser:
    p = _OneLineParser(
        prog="zerog bench",
        description="Identify the arm on a MuJoCo plant, then compare PD+, VS, cascaded PD+ and computed "
        "torque with the identified model, on the ground (gravity compensated) and in space (no gravity), "
        "and say which to take.",
    )
    # Paths as given (str): Path("") would read as ".", and the checks say "empty" instead.
    p.add_argument("--urdf", help="the arm's URDF (default: the embedded KUKA KR 210)")
    p.add_argument("--base", help="base link of the chain (default: the URDF's root)")
    p.add_argument("--tip", help="tip link of the chain (default: the end of the only moving chain)")
    p.add_argument(
        "--controllers",
        default=",".join(CONTROLLERS),
        help="comma-separated controllers to compare (pd_plus, variable_structure, cascaded_pd_plus, "
        "computed_torque; or pd+, vs, cascade, ct); default: all",
    )
    p.add_argument("--gains", help="a TOML or JSON gains file (see zerog.bench.gains)")
    p.add_argument("--duration", type=float, default=30.0, help="test trajectory duration [s] (default 30)")
    p.add_argument(
        "--out",
        default="zerog-bench-report",
        help="report folder (default ./zerog-bench-report): a new or empty folder, or a previous zerog "
        "report with --overwrite; nothing else in it is ever touched",
    )
    p.add_argument("--overwrite", action="store_true", help="replace the previous zerog report in --out")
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
    p.add_argument(
        "--loop",
        choices=LOOPS,
        default="native",
        help="the closed loop: native (compiled, the default) or python (the readable reference; same records)",
    )
    return p


def main(argv: Optional[List[str]] = None) -> int:
    args = _parser().parse_args(argv)
    try:
        controllers = [controller_name(c) for c in args.controllers.split(",") if c.strip()]
    except ValueError as e:
        print(f"zerog bench: {_one_line(str(e))}", file=sys.stderr)
        return 2
    options = BenchOptions(
        urdf=args.urdf,
        base=args.base,
        tip=args.tip,
        controllers=controllers,
        gains=args.gains,
        duration=args.duration,
        out=args.out,
        overwrite=args.overwrite,
        seed=args.seed,
        modes=("ground", "space") if args.mode == "both" else (args.mode,),
        excitation_iterations=args.excitation_iterations,
        excitation_fundamental=args.excitation_fundamental,
        payload=args.payload,
        figures=not args.no_figures,
        loop=args.loop,
    )
    start = time.perf_counter()
    try:
        result = run(options, progress=lambda line: print(line, flush=True))
    except BenchError as e:
        # One line whatever the cause (MuJoCo's compiler errors span several).
        print(f"zerog bench: {_one_line(str(e))}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"zerog bench: interrupted; {str(options.out)!r} is as it was", file=sys.stderr)
        return 130
    except OSError as e:
        # Writing a record or figure failed (a full disk, a folder removed meanwhile).
        print(f"zerog bench: cannot write the report ({e.strerror or e}); {str(options.out)!r} is as it was", file=sys.stderr)
        return 2
    except MemoryError as e:
        print(f"zerog bench: out of memory ({_one_line(str(e))}); {str(options.out)!r} is as it was", file=sys.stderr)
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
