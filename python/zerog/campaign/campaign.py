"""A campaign, end to end: check the options, make or reopen the folder, identify the arm
and tune the gains once (or read them back on ``--resume``), run every missing
(scenario, plant, controller, mode), writing each row as it finishes, then the report."""

from __future__ import annotations

import importlib.util
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Tuple

from ..records import write_record
from .basis import basis_from_state, basis_to_state, identify_arm, make_basis
from .executor import LOST, Inline, OnRay
from .folder import open_folder, read_state, write_state
from .options import MAX_PLANTS, CampaignError, CampaignOptions, check
from .results import ResultsTable, usable_rows
from .runs import MODES, Basis, RunResult, RunSpec, plant_draw, row_columns
from .scenarios import FAMILIES
from .tuning import Tuning

RESULTS = "results.csv"
RECORDS = "records"
#: The plant of each scenario whose runs are recorded (MCAP) for the report's figures, and
#: the mode the figures show (a record costs the driver more CPU than its run costs a
#: worker, so only the runs the report plots are kept).
RECORDED_PLANT = 0
RECORDED_MODE = "ground"
#: Options that decide the campaign's basis: a resumed campaign keeps its own.
_BASIS_OPTIONS = ("duration", "seed", "controllers", "urdf", "base", "tip", "gains", "rated_payload",
                  "excitation_iterations", "excitation_fundamental", "bandwidths")


@dataclass
class CampaignResult:
    folder: Path
    basis: Basis
    rows: List[Dict[str, Any]]
    state: Dict[str, Any]
    ran: int
    seconds: float
    executor: str
    warnings: List[str] = field(default_factory=list)
    #: The run phase of this invocation: runs, seconds, runs per minute, simulated seconds
    #: per wall-clock second, workers; ``phases``: the seconds of each phase before it (the
    #: identification, the tuning with its trial runs, starting the workers) and until its
    #: first results came back (the workers' start-up: imports, the first plant).
    throughput: Dict[str, Any] = field(default_factory=dict)
    summary: Dict[str, Any] = field(default_factory=dict)
    report_path: Optional[Path] = None
    #: The figure's error trace of each run recorded in this invocation, by (scenario,
    #: controller): the report need not read those records back.
    traces: Dict[Tuple[str, str], Any] = field(default_factory=dict)


def _specs(o: CampaignOptions) -> List[RunSpec]:
    return [
        RunSpec(s, i, c, m, record=i == RECORDED_PLANT and m == RECORDED_MODE)
        for s in o.scenarios
        for i in range(o.plants)
        for c in o.controllers
        for m in MODES
    ]


def _runner(get_pool: Callable[[], Any]) -> Callable[[Basis, List[RunSpec]], Dict[Tuple[Any, ...], Any]]:
    def run(basis: Basis, specs: List[RunSpec]) -> Dict[Tuple[Any, ...], Any]:
        if not specs:
            return {}
        return {spec.key: result.row for group in get_pool().map(basis, specs) for spec, result in group}

    return run


def run_campaign(
    options: CampaignOptions, progress: Callable[[str], None] = print, pool: Any = None
) -> CampaignResult:
    """The whole campaign; ``pool`` (an :class:`OnRay` or :class:`Inline`) defaults to the
    options' choice."""
    from .report import write_report

    o = check(options)
    if pool is None and o.use_ray and importlib.util.find_spec("ray") is None:
        raise CampaignError("Ray is not installed: pip install 'zerog[campaign]' (or ray), or run in this process")
    started = time.perf_counter()
    folder = open_folder(o.out, o.resume)
    warnings: List[str] = []
    state = read_state(folder) if o.resume else None
    if state is not None:
        try:
            _check_resume(o, state)
            basis_from_state(state["basis"])
            list(state["tuning"]["warnings"])
        except (KeyError, TypeError, ValueError, AttributeError) as e:
            if isinstance(e, CampaignError):
                raise
            raise CampaignError(
                f"{str(folder / 'campaign.json')!r} is not the state this campaign wrote ({type(e).__name__}: {e}): "
                "the campaign cannot continue; start a new one"
            ) from None
    own_pool = pool is None
    given = pool
    phases: Dict[str, float] = {}

    def get_pool() -> Any:
        # Started when the first run is due: a resumed campaign with nothing missing starts no Ray.
        nonlocal pool
        if pool is None:
            begun = time.perf_counter()
            pool = OnRay(o.workers, o.address) if o.use_ray else Inline()
            phases["workers_start"] = time.perf_counter() - begun
            progress(f"campaign: {folder}, runs on {pool.description}")
        return pool

    if given is not None:
        progress(f"campaign: {folder}, runs on {given.description}")
    try:
        if state is None:
            try:
                if o.address is not None:
                    # A cluster that does not answer is found before the identification's
                    # minutes, not after them.
                    get_pool()
                begun = time.perf_counter()
                prepared, bench = identify_arm(o, folder, progress)
                phases["identification"] = time.perf_counter() - begun
            except BaseException:
                if not o.resume and not (folder / RESULTS).exists():
                    _remove_new(folder)
                raise
            begun = time.perf_counter()
            started_before = phases.get("workers_start", 0.0)
            basis, tuning, identification = make_basis(o, prepared, bench, _runner(get_pool), progress)
            # The tuning without starting the workers (its own phase).
            phases["tuning"] = time.perf_counter() - begun - (phases.get("workers_start", 0.0) - started_before)
            state = {
                "options": _options_state(o),
                "basis": basis_to_state(basis),
                "tuning": _tuning_state(tuning),
                "identification": identification,
            }
            write_state(folder, state)
        basis = basis_from_state(state["basis"])
        dof = len(basis.nominal.damping)
        table = ResultsTable(folder / RESULTS, row_columns(dof))
        done = {k for k, r in _read(table, basis, o, warnings).items() if not str(r["error"]).startswith(LOST)}
        todo = [s for s in _specs(o) if s.key not in done]
        progress(
            f"runs: {len(todo)} to run ({len(done)} already in {RESULTS}), {o.duration:g} s each, "
            f"{len(o.scenarios)} scenarios x {o.plants} plants x {len(o.controllers)} controllers x {len(MODES)} modes"
        )
        (folder / RECORDS).mkdir(exist_ok=True)
        ran = 0
        simulated = 0.0
        workers = get_pool().workers if todo else 0
        traces: Dict[Tuple[str, str], Any] = {}
        bar = _bar(len(todo), o.progress_bar)
        runs_started = time.perf_counter()
        try:
            for group in (get_pool().map(basis, todo) if todo else ()):
                table.append_rows([result.row for _, result in group])
                for spec, result in group:
                    _keep_record(folder, spec, result, traces)
                    simulated += float(result.row.get("simulated_seconds") or 0.0)
                ran += len(group)
                if "first_result" not in phases:
                    phases["first_result"] = time.perf_counter() - runs_started
                bar.update(len(group))
        finally:
            bar.close()
        run_seconds = time.perf_counter() - runs_started
        throughput = {
            "runs": ran,
            "seconds": run_seconds,
            "runs_per_minute": 60 * ran / run_seconds if run_seconds > 0 and ran else None,
            "simulated_seconds_per_wall_second": simulated / run_seconds if run_seconds > 0 and ran else None,
            "workers": workers,
            "phases": phases,
        }
        if ran:
            progress(
                f"runs: {ran} in {run_seconds:.0f} s on {workers} workers: {throughput['runs_per_minute']:.1f} runs/min, "
                f"{throughput['simulated_seconds_per_wall_second']:.1f} simulated s per wall s"
            )
    finally:
        if own_pool and pool is not None:
            pool.close()
    rows = list(_read(table, basis, o, warnings).values())
    warnings += list(state["tuning"]["warnings"])
    result = CampaignResult(
        folder=folder, basis=basis, rows=rows, state=state, ran=ran, seconds=time.perf_counter() - started,
        executor=pool.description if pool is not None else "nothing (no run was missing)", warnings=warnings,
        throughput=throughput, traces=traces,
    )
    write_report(result, o)
    return result


def _read(table: ResultsTable, basis: Basis, o: CampaignOptions, warnings: List[str]) -> Dict[Tuple[str, int, str, str], Dict[str, Any]]:
    """The last usable row of each run in ``table`` (see :func:`usable_rows`); a warning
    already given is not repeated."""

    def expected(row: Dict[str, Any]) -> Optional[Dict[str, Any]]:
        if row["scenario"] not in FAMILIES or row["controller"] not in o.controllers or row["mode"] not in MODES:
            return None
        if row["plant"] >= MAX_PLANTS:
            return None
        return plant_draw(basis, row["scenario"], row["plant"]).parameters(basis.nominal)

    def warn(text: str) -> None:
        if text not in warnings:
            warnings.append(text)

    try:
        return usable_rows(table.read(warn), expected, LOST, warn, RESULTS)
    except ValueError as e:
        raise CampaignError(f"{e}: the campaign cannot continue from it; move it aside to run every run again") from None


def _keep_record(folder: Path, spec: RunSpec, result: RunResult, traces: Dict[Tuple[str, str], Any]) -> None:
    from .report import error_trace

    if result.record is not None:
        write_record(folder / RECORDS / f"{spec.scenario}_{spec.controller}_{spec.mode}.mcap", result.record)
        if spec.mode == RECORDED_MODE:
            traces[(spec.scenario, spec.controller)] = error_trace(result.record)


class _NoBar:
    def update(self, n: int) -> None:
        pass

    def close(self) -> None:
        pass


def _bar(total: int, show: bool) -> Any:
    if not show or total == 0:
        return _NoBar()
    try:
        from tqdm import tqdm  # type: ignore[import-untyped,import-not-found,unused-ignore]
    except ImportError:
        return _NoBar()
    return tqdm(total=total, unit="run", file=sys.stderr, dynamic_ncols=True, smoothing=0.1)


def _remove_new(folder: Path) -> None:
    """Removes a campaign folder this call made that holds nothing but its marker (the
    identification failed before anything was kept)."""
    from .folder import MARKER

    try:
        names = {p.name for p in folder.iterdir()}
        if names <= {MARKER, "identification"}:
            for p in folder.iterdir():
                if p.is_dir() and not p.is_symlink():
                    for f in p.iterdir():
                        if f.is_file() and not f.is_symlink() and f.suffix == ".mcap":
                            f.unlink()
                    p.rmdir()
                elif p.name == MARKER:
                    p.unlink()
            folder.rmdir()
    except OSError:
        pass


def _options_state(o: CampaignOptions) -> Dict[str, Any]:
    d = asdict(o)
    out = {k: (None if d[k] is None else (str(d[k]) if isinstance(d[k], Path) else d[k])) for k in _BASIS_OPTIONS}
    out["controllers"] = list(o.controllers)
    out["bandwidths"] = list(o.bandwidths)
    return out


def _check_resume(o: CampaignOptions, state: Dict[str, Any]) -> None:
    stored = state["options"]
    now = _options_state(o)
    different = [k for k in _BASIS_OPTIONS if stored.get(k) != now.get(k)]
    if different:
        k = different[0]
        raise CampaignError(
            f"--resume: the campaign in this folder was run with {k} = {stored.get(k)!r}, not {now.get(k)!r}; "
            "give the same options (only --plants, --scenarios, --workers and --address may change)"
        )


def _tuning_state(t: Tuning) -> Dict[str, Any]:
    return {
        "chosen": t.chosen,
        "candidates": {c: [x.to_dict() for x in cands] for c, cands in t.candidates.items()},
        "warnings": t.warnings,
    }


__all__ = ["CampaignError", "CampaignOptions", "CampaignResult", "run_campaign"]
