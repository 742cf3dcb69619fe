"""Where the runs run: on Ray (a local instance with every core by default, or an existing
cluster), or in this process one after the other (the reference the Ray path is tested
against, and a campaign without Ray installed).

The unit of work is a group of runs on one plant (:func:`zerog.campaign.runs.plant_groups`:
the same draw and mode, at most :data:`RUNS_PER_TASK` runs): the plant is compiled once for
its runs rather than once per run, and a Ray task is long enough (a few servo-loop seconds)
that Ray's own cost per task is small beside it. Both yield each group's results as soon as
it has finished, in the order they finish; the caller writes them down at once. A group
whose worker died (Ray retries it first) comes back as failed rows, never as the end of the
campaign.
"""

from __future__ import annotations

import logging
from typing import Any, Dict, Iterator, List, Optional, Sequence, Tuple

from .options import CampaignError
from .runs import Basis, RunResult, RunSpec, plant_draw, plant_groups, run_plant

#: How often Ray runs a task again whose worker died before it gives up on that run.
RETRIES = 2
#: The error of a run that did not come back: ``--resume`` runs it again.
LOST = "the run was lost"
#: Runs per task at most: a plant's controllers in one mode (the campaign's four), so the
#: two modes of a plant are two tasks and a campaign of many plants has many tasks to share
#: out, while the tuning's trials on the one nominal plant still spread over the workers.
RUNS_PER_TASK = 4

#: The results of one group of runs, each with its run.
Finished = List[Tuple[RunSpec, RunResult]]


class Inline:
    """Runs one after the other in this process."""

    workers = 1
    description = "in this process, one run at a time"

    def map(self, basis: Basis, specs: Sequence[RunSpec]) -> Iterator[Finished]:
        for group in plant_groups(specs, RUNS_PER_TASK):
            yield list(zip(group, run_plant(basis, group)))

    def close(self) -> None:
        pass


class OnRay:
    """Runs as Ray tasks, one CPU each."""

    def __init__(self, workers: Optional[int] = None, address: Optional[str] = None) -> None:
        import ray  # type: ignore[import-not-found,unused-ignore]

        self._ray = ray
        self._started = False
        if not ray.is_initialized():
            try:
                if address:
                    ray.init(address=address, logging_level=logging.WARNING)
                else:
                    ray.init(num_cpus=workers, include_dashboard=False, logging_level=logging.WARNING)
            except (ConnectionError, RuntimeError, ValueError, TimeoutError) as e:
                where = f"join the Ray cluster at {address!r}" if address else "start a local Ray instance"
                first = (str(e).strip().splitlines() or [type(e).__name__])[0]
                raise CampaignError(f"cannot {where} ({type(e).__name__}: {first}); --resume continues once it can") from None
            self._started = True
        self.workers = int(ray.cluster_resources().get("CPU", 1))  # type: ignore[no-untyped-call,unused-ignore]
        where = f"the Ray cluster at {address}" if address else "a local Ray instance"
        self.description = f"{where}, {self.workers} workers"
        self._task = ray.remote(num_cpus=1, max_retries=RETRIES)(run_plant)

    def map(self, basis: Basis, specs: Sequence[RunSpec]) -> Iterator[Finished]:
        ray = self._ray
        # The basis is in Ray's object store once; each task gets a reference to it.
        shared = ray.put(basis)
        pending: Dict[Any, List[RunSpec]] = {
            self._task.remote(shared, group): group for group in plant_groups(specs, RUNS_PER_TASK)
        }
        try:
            while pending:
                # Every group that has finished by now, at least one (waiting for one only).
                done, rest = ray.wait(list(pending), num_returns=1)
                if rest:
                    done += ray.wait(rest, num_returns=len(rest), timeout=0)[0]
                for ref in done:
                    group = pending.pop(ref)
                    try:
                        results = ray.get(ref)
                    except ray.exceptions.RayError as e:
                        results = [lost_run(basis, spec, e) for spec in group]
                    yield list(zip(group, results))
        finally:
            for ref in pending:
                ray.cancel(ref, force=True)

    def close(self) -> None:
        if self._started:
            self._ray.shutdown()


def lost_run(basis: Basis, spec: RunSpec, error: BaseException) -> RunResult:
    """The row of a run that did not come back (its worker died ``RETRIES + 1`` times)."""
    draw = plant_draw(basis, spec.scenario, spec.index)
    first = str(error).strip().splitlines()[0] if str(error).strip() else ""
    row = {
        "scenario": spec.scenario,
        "plant": spec.index,
        "controller": spec.controller,
        "mode": spec.mode,
        **draw.parameters(basis.nominal),
        "status": "failed",
        "error": f"{LOST} ({type(error).__name__}: {first})"[:500],
    }
    return RunResult(row=row)

