"""One campaign run: a controller on a drawn plant in one mode, turned into a table row.

Everything a run needs travels as plain data (:class:`Basis`, :class:`RunSpec`), so a Ray
worker on any machine rebuilds the same model, reference, plant and controller from it; the
result depends on nothing but those two (and not on which worker ran it, or when). The runs
on one plant (the same draw and mode: :func:`plant_key`) may run together
(:func:`run_plant`) on one compiled plant, reset before each run: the same rows as each run
on a plant of its own, without compiling the plant again for each controller.

:func:`simulate` is the campaign's one call of the bench's closed loop
(``zerog.bench.closed_loop.run_closed_loop``), looked up when called: whatever loop the bench
has (Python or native), the campaign runs it.
"""

from __future__ import annotations

import math
import time
import traceback
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any, Dict, List, Literal, Optional, Sequence, Tuple

import numpy as np

from .._native import Model, excitation_limits
from ..bench import closed_loop
from ..bench.closed_loop import Run
from ..bench.metrics import tracking_metrics
from ..bench.pipeline import _controller, _metadata
from ..bench.trajectories import random_trajectory
from ..mujoco import Plant
from ..records import Record, RunMetadata
from .scenarios import Nominal, PlantDraw, draw_plant

MODES = ("ground", "space")


@dataclass(frozen=True)
class ReferenceSpec:
    """The test trajectory, as the bench makes it: a random Fourier series of ``harmonics``
    harmonics, one period over the run, every joint through ``fraction`` of its limits."""

    limits: str
    fundamental: float
    harmonics: int
    fraction: float
    seed: int


@dataclass(frozen=True)
class Basis:
    """What every run of a campaign shares: the nominal plant, the identified model, the
    test trajectory, the duration and each controller's gains (lists, JSON-able)."""

    nominal: Nominal
    #: The identified (physically consistent) model's parameters, 13 per link.
    model_parameters: Tuple[float, ...]
    reference: ReferenceSpec
    duration: float
    gains: Dict[str, Dict[str, Any]]
    seed: int


@dataclass(frozen=True)
class RunSpec:
    """Which run: plant ``index`` of ``scenario``, ``controller`` in ``mode``; ``record``: keep
    its record for the report's figures; ``gains``: instead of the basis's (the tuning's
    trial gains)."""

    scenario: str
    index: int
    controller: str
    mode: str
    record: bool = False
    gains: Optional[Dict[str, Any]] = field(default=None, compare=False)

    @property
    def key(self) -> Tuple[str, int, str, str]:
        return (self.scenario, self.index, self.controller, self.mode)


@dataclass
class RunResult:
    row: Dict[str, Any]
    record: Optional[Record] = None


#: The scenario name of the tuning's runs (the nominal plant itself, not a draw).
TUNING = "tuning"


def identified_model(basis: Basis) -> Model:
    return _model(basis.nominal.urdf_text, basis.nominal.base, basis.nominal.tip, basis.model_parameters)


@lru_cache(maxsize=4)
def _model(urdf_text: str, base: Optional[str], tip: Optional[str], parameters: Tuple[float, ...]) -> Model:
    model = Model.from_urdf_string(urdf_text, base=base, tip=tip)
    model.parameters = np.asarray(parameters, float)
    return model


def reference(basis: Basis) -> Any:
    spec = basis.reference
    kind: Literal["paper", "model"] = "paper" if spec.limits == "paper" else "model"
    limits = excitation_limits(identified_model(basis), kind)
    return random_trajectory(limits, spec.fundamental, spec.harmonics, spec.fraction, spec.seed)


def plant_draw(basis: Basis, scenario: str, index: int) -> PlantDraw:
    if scenario == TUNING:
        return PlantDraw(scenario=TUNING, index=index, seed=basis.seed)
    return draw_plant(basis.nominal, scenario, index, basis.seed)


def simulate(plant: Plant, controller: Any, reference: Any, duration: float, metadata: RunMetadata) -> Run:
    """The bench's closed loop (its current implementation, looked up on each call)."""
    return closed_loop.run_closed_loop(plant, controller, reference, duration, metadata)


def _as_gains(gains: Dict[str, Any]) -> Dict[str, Any]:
    return {k: v if isinstance(v, str) else float(v) if np.ndim(v) == 0 else np.asarray(v, float) for k, v in gains.items()}


def plant_key(spec: RunSpec) -> Tuple[str, int, str]:
    """The plant ``spec`` runs on: its draw and mode (the tuning's trials all run on the
    nominal plant, whatever their index)."""
    return (spec.scenario, 0 if spec.scenario == TUNING else spec.index, spec.mode)


def plant_groups(specs: Sequence[RunSpec], size: int) -> List[List[RunSpec]]:
    """``specs`` in groups of at most ``size`` runs on the same plant (see :func:`plant_key`),
    each group in the order its first run comes in ``specs``."""
    if size < 1:
        raise ValueError(f"size: expected at least one run per group, got {size}")
    by_plant: Dict[Tuple[str, int, str], List[RunSpec]] = {}
    for spec in specs:
        by_plant.setdefault(plant_key(spec), []).append(spec)
    return [runs[k : k + size] for runs in by_plant.values() for k in range(0, len(runs), size)]


def run_one(basis: Basis, spec: RunSpec) -> RunResult:
    """Runs ``spec``; any failure (the plant's URDF, MuJoCo, the controller) is the row's
    ``status`` and ``error``, never an exception."""
    return run_plant(basis, [spec])[0]


@dataclass
class _Setup:
    """What the runs on one plant share: the identified model, the test trajectory and the
    plant, compiled once (each run resets the plant: the same state, noise stream and
    MuJoCo counters as a plant built for it alone)."""

    model: Model
    reference: Any
    plant: Plant
    limit: np.ndarray
    q0: np.ndarray
    hold: np.ndarray


def run_plant(basis: Basis, specs: Sequence[RunSpec]) -> List[RunResult]:
    """Runs ``specs``, which share one plant (the same :func:`plant_key`), one after the other
    on one compiled plant, a result per run in their order. A plant that cannot be built
    fails each of its runs with that error; a run that fails fails alone. Each row's
    ``wall_seconds`` is its run plus its share of building the plant."""
    if not specs:
        return []
    key = plant_key(specs[0])
    other = next((s for s in specs if plant_key(s) != key), None)
    if other is not None:
        raise ValueError(f"run_plant: every run must be on plant {key}, got one on {plant_key(other)}")
    start = time.perf_counter()
    draw = plant_draw(basis, specs[0].scenario, specs[0].index)
    parameters = draw.parameters(basis.nominal)
    setup: Optional[_Setup] = None
    setup_error = ""
    try:
        setup = _setup(basis, draw, specs[0].mode)
    except Exception as e:  # a plant that cannot be built fails its runs, not the campaign
        setup_error = _one_line(e)
    share = (time.perf_counter() - start) / len(specs)
    results = []
    for spec in specs:
        started = time.perf_counter()
        row: Dict[str, Any] = {
            "scenario": spec.scenario,
            "plant": spec.index,
            "controller": spec.controller,
            "mode": spec.mode,
            **parameters,
        }
        record = None
        if setup is None:
            row.update(status="failed", error=setup_error)
        else:
            try:
                metrics, record, warnings = _run(basis, spec, setup)
                row.update(metrics)
                bad = [k for k, v in metrics.items() if isinstance(v, float) and not math.isfinite(v)]
                if warnings:
                    row.update(status="failed", error=f"MuJoCo: the simulation became unstable ({warnings} bad accelerations)")
                elif bad:
                    row.update(status="failed", error=f"non-finite {bad[0]}")
                else:
                    row.update(status="ok", error="")
                row["simulation_warnings"] = warnings
            except Exception as e:  # a failing run is a row, never the end of the campaign
                row.update(status="failed", error=_one_line(e))
        row["wall_seconds"] = time.perf_counter() - started + share
        results.append(RunResult(row=row, record=record if spec.record else None))
    return results


def _setup(basis: Basis, draw: PlantDraw, mode: str) -> _Setup:
    nominal = basis.nominal
    ref = reference(basis)
    plant = Plant(draw.urdf_text(nominal), draw.plant_config(nominal, mode == "ground"), base=nominal.base, tip=nominal.tip)
    q0 = ref.sample(np.zeros(1))[0][0]
    return _Setup(
        model=identified_model(basis),
        reference=ref,
        plant=plant,
        limit=np.asarray(nominal.torque_limit, float),
        q0=q0,
        hold=plant.truth.gravity_torque(q0),
    )


def _run(basis: Basis, spec: RunSpec, setup: _Setup) -> Tuple[Dict[str, Any], Optional[Record], int]:
    import mujoco  # type: ignore[import-untyped]

    model, ref, plant = setup.model, setup.reference, setup.plant
    gains = _as_gains(spec.gains if spec.gains is not None else basis.gains[spec.controller])
    controller = _controller(spec.controller, model, ref, gains, spec.mode, setup.limit)  # type: ignore[arg-type]
    # The arm starts held at rest at q_d(0), as in the bench.
    plant.reset(setup.q0, torque=setup.hold)
    meta = _metadata(model, spec.controller, spec.mode, gains, {"scenario": spec.scenario, "plant": str(spec.index)})
    run = simulate(plant, controller, ref, basis.duration, meta)
    record = run.to_record()
    m = tracking_metrics(record)
    warnings = int(plant.data.warning[int(mujoco.mjtWarning.mjWARN_BADQACC)].number)
    metrics: Dict[str, Any] = {}
    for name in ("max_error", "rms_error", "moving_max_error", "rms_torque", "max_torque", "saturated"):
        values = getattr(m, name)
        metrics.update({f"{name}_j{j + 1}": (int(v) if name == "saturated" else float(v)) for j, v in enumerate(values)})
    metrics["worst_error"] = float(m.max_error.max())
    metrics["worst_moving_error"] = float(m.moving_max_error.max())
    metrics["saturated"] = int(m.saturated.sum())
    metrics["faulted"] = int(m.faulted)
    metrics["simulated_seconds"] = float(len(run.time) * basis.nominal.timestep)
    return metrics, record, warnings


def _one_line(error: BaseException) -> str:
    text = f"{type(error).__name__}: {error}"
    line = "; ".join(p.strip() for p in text.splitlines() if p.strip())
    if not line:
        line = traceback.format_exception_only(type(error), error)[-1].strip()
    return line[:500]


def row_columns(dof: int) -> List[str]:
    """The results table's columns, in order."""
    def per_joint(name: str) -> List[str]:
        return [f"{name}_j{j + 1}" for j in range(dof)]

    columns = ["scenario", "plant", "controller", "mode", "status", "error"]
    columns += ["plant_seed", "payload_mass", "payload_x", "payload_y", "payload_z", "delay_steps", "noise_scale", "encoder_counts"]
    for name in ("dry_scale", "viscous_scale", "armature_scale", "mass_scale", "inertia_scale"):
        columns += per_joint(name)
    columns += ["worst_error", "worst_moving_error"]
    for name in ("max_error", "rms_error", "moving_max_error", "rms_torque", "max_torque", "saturated"):
        columns += per_joint(name)
    columns += ["saturated", "faulted", "simulation_warnings", "simulated_seconds", "wall_seconds"]
    return columns
