"""The comparison bench, end to end (the workflow of the paper on a MuJoCo plant):

1. design an optimised excitation trajectory, run it on the plant (PD+ on the URDF's model
   tracks it) and record it;
2. identify the model from that record (least squares, then physically consistent) and
   validate it on a second, held-out trajectory;
3. run each controller with the identified model on the test trajectory, in ground mode
   (plant under gravity, controller compensating it) and space mode (no gravity on either
   side), each run recorded;
4. write the report folder (``report.md``, ``summary.json``, ``figures/``, ``records/``);
5. rank the controllers and give the verdict.

Every input is checked before the long work starts (:func:`prepare`).
"""

from __future__ import annotations

import math
import os
import reprlib
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Callable, Dict, List, Literal, Optional, Sequence, Tuple

import numpy as np

from .. import _native
from .._native import (
    CascadedPdPlus,
    ComputedTorque,
    Experiment,
    Model,
    PdPlus,
    VariableStructure,
    design_excitation,
    excitation_limits,
    identify,
    physical_consistency,
)
from ..mujoco import Payload, Plant, PlantConfig
from ..records import RunMetadata
from .closed_loop import LOOPS, Loop, Run, run_closed_loop
from .gains import CONTROLLERS, TITLES, DesignRule, design_gains, joint_inertia, read_gains_file, switching_gain
from .metrics import TrackingMetrics, tracking_metrics
from .memory import available_bytes, run_bytes
from .record_writes import RecordWrites
from .report_folder import ReportFolder, claim
from .text_file import read_text_file, user_path
from .trajectories import random_trajectory

Mode = Literal["ground", "space"]
MODES: Tuple[Mode, Mode] = ("ground", "space")


class BenchError(ValueError):
    """An input the bench cannot use; the message is one line naming it."""


#: The longest test trajectory [s]: one period of a Fourier series; an hour at 1 kHz is
#: 3.6 million samples per run, far more than a comparison of tracking needs.
MAX_DURATION = 3600.0
#: More optimiser iterations than this is a typo: the design converges in a few hundred.
MAX_EXCITATION_ITERATIONS = 10_000
#: A run may hold at most this share of the memory the machine has available.
MEMORY_SHARE = 0.5
#: The lightest payload [kg].
MIN_PAYLOAD = 1e-3
#: A URDF larger than this is not an arm's description (meshes are separate files).
MAX_URDF_BYTES = 64 * 2**20
#: A gains file is a few tables of numbers.
MAX_GAINS_BYTES = 2**20


@dataclass(frozen=True)
class IdentificationSettings:
    """The bench's processing of its identification record, named in one place.

    The excitation's harmonics reach 5 w_f (0.4 Hz at 0.5 rad/s): a 5 Hz zero-phase filter
    removes the encoder's quantisation noise before differentiation, 100 Hz (decimation by
    10 of the 1 kHz record) keeps far more than that bandwidth, 0.5 s at each end drops the
    filters' start-up, and rows below 0.02 rad/s leave out the dry friction's stick-slip.
    """

    #: Zero-phase Butterworth on the positions: (order, cutoff [Hz]).
    position_filter: Tuple[int, float] = (4, 5.0)
    #: Samples dropped at each end after the position filter.
    border: int = 500
    #: Keep one sample in this many, after the anti-alias filter.
    decimation: int = 10
    #: Per joint, rows slower than this [rad/s] leave that joint's equations.
    velocity_threshold: float = 0.02

    def identify_options(self, dof: int) -> Dict[str, Any]:
        """The keyword arguments of :func:`zerog.identify` for an arm of `dof` joints."""
        return {
            "position_filter": self.position_filter,
            "border": self.border,
            "decimation": self.decimation,
            "velocity_threshold": [self.velocity_threshold] * dof,
        }


#: The processing of the bench's identification record.
IDENTIFICATION = IdentificationSettings()


@dataclass
class BenchOptions:
    """What a user chooses (the command line's options)."""

    urdf: Optional[Path] = None
    base: Optional[str] = None
    tip: Optional[str] = None
    controllers: Sequence[str] = CONTROLLERS
    gains: Optional[Path] = None
    #: Test trajectory duration [s] (one period of its Fourier series).
    duration: float = 30.0
    out: Path = Path("zerog-bench-report")
    #: Replace a previous zerog report in ``out`` (never anything zerog did not write).
    overwrite: bool = False
    seed: int = 0
    modes: Sequence[Mode] = MODES
    #: Optimiser iterations of the excitation design.
    excitation_iterations: int = 150
    #: Fundamental of the excitation [rad/s]: its period is one identification run.
    excitation_fundamental: float = 0.5
    payload: Optional[float] = None
    figures: bool = True
    #: The closed loop: native (compiled) or python (the reference); the same records.
    loop: Loop = "native"


@dataclass
class Prepared:
    """Checked inputs."""

    options: BenchOptions
    urdf_text: str
    model: Model
    rule: DesignRule
    explicit_gains: Dict[str, Dict[str, Any]]
    #: The plant with the URDF's (or the default robot's) torque limits: built while checking,
    #: and the bench's measure of the torques its trajectories need.
    probe: Plant
    #: Where the run writes, and where its report goes when it has finished.
    folder: ReportFolder


def prepare(options: BenchOptions) -> Prepared:
    """Loads the URDF, reads the gains file and checks the output folder, the controllers,
    the modes and the numbers; each problem is a :class:`BenchError` of one line."""
    # Paths of every Python kind (str, bytes, os.PathLike) as Path, for the messages too.
    options = replace(
        options,
        urdf=None if options.urdf is None else _as_path(options.urdf, "URDF"),
        gains=None if options.gains is None else _as_path(options.gains, "gains file"),
        out=_as_path(options.out, "output folder"),
    )
    if not isinstance(options.overwrite, bool):
        raise BenchError(f"overwrite: expected True or False, got {reprlib.repr(options.overwrite)}")
    if options.urdf is None:
        urdf_text = _native.DEFAULT_ROBOT_URDF
    else:
        urdf_text = read_text_file(options.urdf, "URDF", BenchError, MAX_URDF_BYTES)
    try:
        model = Model.from_urdf_string(urdf_text, base=options.base, tip=options.tip)
    except ValueError as e:
        raise BenchError(f"URDF {str(options.urdf or 'default robot')!r} does not load: {e}") from None
    unknown = [c for c in options.controllers if c not in CONTROLLERS]
    if len(set(options.controllers)) != len(options.controllers):
        raise BenchError(f"controllers: each at most once, got {list(options.controllers)}")
    if unknown or not options.controllers:
        raise BenchError(f"controllers: expected some of {', '.join(CONTROLLERS)}, got {list(options.controllers)}")
    if not options.modes or any(m not in MODES for m in options.modes):
        raise BenchError(f"modes: expected ground and/or space, got {list(options.modes)}")
    if options.loop not in LOOPS:
        raise BenchError(f"loop: expected one of {', '.join(LOOPS)}, got {reprlib.repr(options.loop)}")
    _check_number("duration", options.duration, 1.0, MAX_DURATION, "s")
    # The processing is fixed (a 5 Hz position filter, 0.5 s borders, 100 Hz after
    # decimation): the excitation's fifth harmonic must stay well below 5 Hz and one period
    # well above the borders, hence w_f <= 2 rad/s (5 w_f = 1.6 Hz, period >= 3.1 s). One
    # period is one identification run, no longer than the longest test trajectory.
    _check_number(
        "excitation fundamental", options.excitation_fundamental, 2 * math.pi / MAX_DURATION, 2.0, "rad/s"
    )
    if not _is_int(options.seed) or not 0 <= options.seed < 2**63:
        raise BenchError(f"seed: expected an integer in [0, 2^63), got {reprlib.repr(options.seed)}")
    if not _is_int(options.excitation_iterations) or not 0 <= options.excitation_iterations <= MAX_EXCITATION_ITERATIONS:
        raise BenchError(
            f"excitation iterations: expected an integer from 0 to {MAX_EXCITATION_ITERATIONS}, "
            f"got {reprlib.repr(options.excitation_iterations)}"
        )
    if options.payload is not None:
        # A payload heavier than the arm's own moving links is not one it can carry (MuJoCo
        # would simulate it, the comparison would say nothing); below a gram it is none, and
        # MuJoCo refuses its inertia (below 1e-15 kg m²).
        arm_mass = float(np.sum(model.parameters[0::13]))
        _check_number("payload", options.payload, MIN_PAYLOAD, arm_mass, "kg (up to the arm's moving mass)")
    runs = len(options.controllers) * len(options.modes)
    excitation_samples = int(round(2 * math.pi / options.excitation_fundamental * 1000))
    need = run_bytes(model.dof, int(round(options.duration * 1000)), runs) + run_bytes(model.dof, excitation_samples, 2)
    have = available_bytes()
    if have is not None and need > MEMORY_SHARE * have:
        raise BenchError(
            f"duration: {options.duration:g} s needs about {need / 2**30:.1f} GiB for {runs} runs and the "
            f"identification's two, more than "
            f"{100 * MEMORY_SHARE:.0f} % of the {have / 2**30:.1f} GiB this machine has available; "
            "choose a shorter duration or fewer controllers"
        )
    rule = DesignRule()
    explicit: Dict[str, Dict[str, Any]] = {}
    if options.gains is not None:
        try:
            rule, explicit = read_gains_file(options.gains, model.dof, MAX_GAINS_BYTES)
        except ValueError as e:
            raise BenchError(str(e)) from None
    try:
        # MuJoCo may refuse what zerog loads (a moving body without mass): found now, not
        # after the excitation design.
        probe = Plant(urdf_text, PlantConfig(payload=_payload(options), seed=options.seed), base=options.base, tip=options.tip)
    except ValueError as e:
        raise BenchError(f"URDF {str(options.urdf or 'default robot')!r} makes no MuJoCo plant: {e}") from None
    # Last, once every other input is known good: the staging folder is the only thing
    # prepare creates.
    folder = claim(options.out, options.overwrite, BenchError)
    return Prepared(options, urdf_text, model, rule, explicit, probe, folder)


def _as_path(value: Any, what: str) -> Path:
    if not isinstance(value, (str, bytes, os.PathLike)):
        raise BenchError(f"{what}: expected a path, got {reprlib.repr(value)}")
    if not os.fspath(value):
        raise BenchError(f"{what}: expected a path, got an empty one")
    return user_path(value)


def _is_int(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _check_number(what: str, value: Any, low: float, high: float, unit: str) -> None:
    """``value`` is a number in ``[low, high]`` (so finite)."""
    # Comparisons are false for NaN, and exact for ints of any size (no float overflow).
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not low <= value <= high:
        raise BenchError(f"{what}: expected a number in [{low:g}, {high:g}] {unit}, got {reprlib.repr(value)}")


def _payload(options: BenchOptions) -> Optional[Payload]:
    return Payload(options.payload, (0.0, 0.0, 0.2)) if options.payload else None


@dataclass
class ControllerRun:
    controller: str
    mode: str
    run: Run
    metrics: TrackingMetrics
    record_path: Path


@dataclass
class BenchResult:
    """Everything the report shows."""

    options: BenchOptions
    model: Model
    plant: Dict[str, Any]
    excitation: Any
    excitation_run: Run
    validation_run: Run
    identification: Any
    consistent: Any
    validation: Dict[str, Any]
    predicted: List[Any]
    consistency: Dict[str, Any]
    gains: Dict[str, Dict[str, Any]]
    test_reference: Any
    runs: List[ControllerRun]
    timings: Dict[str, float]
    warnings: List[str] = field(default_factory=list)
    ranking: Dict[str, List[List[str]]] = field(default_factory=dict)
    #: Held-out validation against the measured torque at every sample (``validation`` is on
    #: equations processed like the training ones).
    validation_all_samples: Dict[str, Any] = field(default_factory=dict)
    verdict: str = ""
    claims: List[Dict[str, Any]] = field(default_factory=list)
    report_path: Optional[Path] = None
    #: The folder the run's files are in: the staging folder until the run is published.
    folder: Path = Path(".")
    #: `time.perf_counter()` when the run started, for the total in the timings.
    started: float = 0.0


def _controller(name: str, model: Model, reference: Any, gains: Dict[str, Any], mode: Mode, limit: np.ndarray) -> Any:
    if name == "pd_plus":
        return PdPlus(model, reference, gains["kp"], gains["kd"], mode=mode, torque_limit=limit)
    if name == "variable_structure":
        return VariableStructure(
            model,
            reference,
            gains["kp"],
            gains["kd"],
            gains["upsilon"],
            gains.get("boundary_layer"),
            mode=mode,
            torque_limit=limit,
        )
    if name == "cascaded_pd_plus":
        return CascadedPdPlus(
            model,
            reference,
            gains["position_kp"],
            gains["position_kd"],
            gains["velocity_kp"],
            gains["velocity_kd"],
            gains.get("derivative_filter_time", 0.0),
            gains.get("velocity_feedforward", "desired"),
            mode=mode,
            torque_limit=limit,
        )
    return ComputedTorque(model, reference, gains["kp"], gains["kd"], mode=mode, torque_limit=limit)


def _metadata(model: Model, controller: str, mode: str, gains: Dict[str, Any], notes: Dict[str, str]) -> RunMetadata:
    numeric = {k: v for k, v in gains.items() if not isinstance(v, str)}
    meta = RunMetadata.for_model(model, controller=controller, mode=mode, gains=numeric)
    meta.notes.update(notes)
    meta.notes.update({k: v for k, v in gains.items() if isinstance(v, str)})
    # Runs start at t = 0 of a fixed epoch, so the same seed gives byte-identical records.
    meta.start_time_ns = 0
    return meta


def _excitation_run(
    plant: Plant,
    model: Model,
    reference: Any,
    period: float,
    limit: np.ndarray,
    name: str,
    notes: Dict[str, str],
    loop: Loop,
) -> Run:
    """PD+ on the URDF's model tracking an excitation trajectory for one period. Its gains
    are designed by the default rule (the user's rule is for the controllers compared, not
    for the identification data) on the URDF's inertia plus the motors' armature (their data
    sheets, which a commissioning engineer has before any identification): without the
    armature a wrist joint's gains would be too weak to break its dry friction loose."""
    t = np.arange(0.0, period, plant.config.timestep)
    q_d = reference.sample(t)[0]
    inertia = joint_inertia(model, q_d) + plant.armature
    gains = design_gains(inertia, np.zeros(model.dof), DesignRule())["pd_plus"]
    controller = PdPlus(model, reference, gains["kp"], gains["kd"], mode="ground", torque_limit=limit)
    plant.reset(q_d[0], torque=plant.truth.gravity_torque(q_d[0]))
    meta = _metadata(model, "pd_plus", "ground", gains, {**notes, "purpose": name})
    return run_closed_loop(plant, controller, reference, period, meta, loop=loop)


def run_bench(prepared: Prepared, progress: Callable[[str], None] = print) -> BenchResult:
    """Steps 1–3 of the bench (the report and verdict are :mod:`zerog.bench.report`'s)."""
    o = prepared.options
    model = prepared.model
    dof = model.dof
    timings: Dict[str, float] = {}
    clock = time.perf_counter
    started = clock()
    records = prepared.folder.staging / "records"
    records.mkdir()

    limits: Literal["paper", "model"] = "paper" if dof == 6 else "model"
    # 1. Excitation: optimised; a held-out trajectory and the test trajectory, random, each
    # joint through 60 % of its own limits.
    progress(f"[1/5] excitation design: {o.excitation_iterations} iterations of the sequential convex optimiser")
    start = clock()
    excitation = design_excitation(
        model,
        fundamental=o.excitation_fundamental,
        limits=limits,
        max_iterations=o.excitation_iterations,
        seed=o.seed,
        verbose=True,
    )
    limit_values = excitation_limits(model, limits)
    excitation_period = 2 * math.pi / o.excitation_fundamental
    held_out = random_trajectory(limit_values, o.excitation_fundamental, 5, 0.6, o.seed + 1)
    reference = random_trajectory(limit_values, 2 * math.pi / o.duration, 5, 0.6, o.seed + 2)
    timings["excitation design"] = clock() - start
    progress(
        f"      cond(W1) {excitation.start_condition[0]:.1f} -> {excitation.condition:.1f}, "
        f"fine-grid limit use {100 * (1 + excitation.fine_grid_violation):.1f} %"
    )

    payload = _payload(o)
    # The plant's motors are sized for the job: twice the torque the true arm needs on the
    # trajectories of the bench, where the URDF gives no effort limit.
    probe = prepared.probe
    need = np.zeros(dof)
    for trajectory, period in ((excitation.reference(), excitation_period), (held_out, excitation_period), (reference, o.duration)):
        t = np.arange(0.0, period, 0.01)
        q_d, qd_d, qdd_d = trajectory.sample(t)
        need = np.maximum(need, np.abs(probe.truth.inverse_dynamics(q_d, qd_d, qdd_d)).max(axis=0))
    limit = np.where(np.isfinite(probe.torque_limit), probe.torque_limit, 2.0 * need)
    config = PlantConfig(payload=payload, seed=o.seed, torque_limit=limit)
    ground = Plant(prepared.urdf_text, config, base=o.base, tip=o.tip)
    space = Plant(prepared.urdf_text, PlantConfig(**{**config.__dict__, "gravity": False}), base=o.base, tip=o.tip)
    plant_notes = {"plant": "MuJoCo " + _mujoco_version(), "seed": str(o.seed)}

    start = clock()
    excitation_run = _excitation_run(
        ground, model, excitation.reference(), excitation_period, limit, "excitation", plant_notes, o.loop
    )
    validation_run = _excitation_run(
        ground, model, held_out, excitation_period, limit, "validation", plant_notes, o.loop
    )
    timings["excitation runs"] = clock() - start
    excitation_path = records / "excitation.mcap"
    validation_path = records / "validation.mcap"
    with RecordWrites() as writes:
        writes.submit(excitation_path, excitation_run.to_record())
        writes.submit(validation_path, validation_run.to_record())
    progress(
        f"      excitation and held-out runs: {excitation_run.time[-1] + 0.001:.1f} s + "
        f"{validation_run.time[-1] + 0.001:.1f} s simulated at {excitation_run.real_time_factor:.0f}x real time"
    )

    # 2. Identification from the record, validation on the held-out record.
    progress("[2/5] identification: least squares and physically consistent, from records/excitation.mcap")
    start = clock()
    experiment = Experiment.from_record(excitation_path)
    held_out_experiment = Experiment.from_record(validation_path)
    identification = identify(model, experiment, **IDENTIFICATION.identify_options(dof))
    consistent = identification.consistent(model)
    estimates: Dict[str, Any] = {"ols": "ols", "consistent": consistent.model}
    if identification.wls is not None:
        estimates["wls"] = "wls"
    # Both validations: against the held-out torque at every sample (independent of the
    # training's decimation and row removal), and on equations processed like the training
    # ones. The bench's stop and its warnings use the processed one, the fitted equations'
    # kind, so a comparison stops only on what the estimate was fitted to.
    validation_all_samples = {k: identification.validate(held_out_experiment, v) for k, v in estimates.items()}
    validation = {k: identification.validate_processed(held_out_experiment, v) for k, v in estimates.items()}
    _stop_on_doubtful_data(identification, validation)
    predicted = identification.predict(held_out_experiment, consistent.model)
    consistency = physical_consistency(consistent.model, 1000, o.seed)
    # The controllers take the consistent model whatever its validation says; the report
    # says where that model predicts a joint's held-out torque badly.
    warnings = [f"held-out validation: {w}" for w in validation["consistent"].warnings if w.code in _VALIDATION_NOTES]
    warnings += [
        f"the identified (consistent) model's held-out torque error on joint {j + 1} is "
        f"{100 * e:.0f} % of that joint's torque: its controllers run on a poor model"
        for j, e in enumerate(validation["consistent"].joint_relative)
        if e > 0.2
    ]
    timings["identification"] = clock() - start
    progress(
        f"      {identification.rank} base parameters, held-out relative error "
        + ", ".join(f"{k} {v.global_relative:.3f}" for k, v in validation.items())
    )

    # 3. The controllers on the test trajectory, with the identified (consistent) model.
    identified = consistent.model
    t = np.arange(0.0, o.duration, config.timestep)
    q_d = reference.sample(t)[0]
    upsilon = switching_gain([m - p for m, p in predicted], prepared.rule.upsilon_factor)
    gains = design_gains(joint_inertia(identified, q_d), upsilon, prepared.rule, prepared.explicit_gains)
    runs: List[ControllerRun] = []
    total = len(o.controllers) * len(o.modes)
    start = clock()
    # Every record is on disk before the stage's time is taken and the report reads them.
    with RecordWrites() as writes:
        for name in o.controllers:
            for mode in o.modes:
                plant = ground if mode == "ground" else space
                progress(f"[3/5] {len(runs) + 1}/{total}: {TITLES[name]} in {mode} mode, {o.duration:g} s")
                controller = _controller(name, identified, reference, gains[name], mode, limit)
                # The arm starts held at rest at q_d(0): the drives already apply what holds it.
                plant.reset(q_d[0], torque=plant.truth.gravity_torque(q_d[0]))
                meta = _metadata(identified, name, mode, gains[name], plant_notes)
                run = run_closed_loop(plant, controller, reference, o.duration, meta, loop=o.loop)
                path = records / f"{name}_{mode}.mcap"
                record = run.to_record()
                writes.submit(path, record)
                metrics = tracking_metrics(record)
                runs.append(ControllerRun(name, mode, run, metrics, path))
                progress(
                    f"      max |e| {metrics.worst_error:.2e} rad, {int(metrics.saturated.sum())} saturated samples, "
                    f"{run.real_time_factor:.0f}x real time"
                )
    timings["controller runs"] = clock() - start
    return BenchResult(
        options=o,
        model=model,
        plant={
            "damping": ground.damping.tolist(),
            "frictionloss": ground.frictionloss.tolist(),
            "armature": ground.armature.tolist(),
            "torque_limit": limit.tolist(),
            "payload": None if payload is None else {"mass": payload.mass, "offset": list(payload.offset)},
            "encoder_counts": config.encoder_counts,
            "position_noise": config.position_noise,
            "velocity_cutoff": config.velocity_cutoff,
            "delay_steps": config.delay_steps,
            "timestep": config.timestep,
        },
        excitation=excitation,
        excitation_run=excitation_run,
        validation_run=validation_run,
        identification=identification,
        consistent=consistent,
        validation=validation,
        validation_all_samples=validation_all_samples,
        predicted=predicted,
        consistency=consistency,
        gains=gains,
        test_reference=reference,
        runs=runs,
        timings=timings,
        warnings=warnings,
        started=started,
        folder=prepared.folder.staging,
    )


#: Validation warnings that leave the comparison meaningful: a joint without held-out
#: equations gets Υ = 0 (see :func:`switching_gain`) and the report says so.
_VALIDATION_NOTES = {"validation_joint_without_equations"}


def _stop_on_doubtful_data(identification: Any, validation: Dict[str, Any]) -> None:
    """Stops the bench when identification flagged its data (ill-conditioned, too few
    samples, a poor fit, a joint with zero or constant torque) or a held-out error is beyond
    its limit: the controllers would be compared on a model the data do not support."""
    problems = [str(w) for w in identification.warnings]
    for name, v in validation.items():
        problems += [f"held-out {name}: {w}" for w in v.warnings if w.code not in _VALIDATION_NOTES]
    if problems:
        raise BenchError("the identification's data cannot support a comparison: " + "; ".join(problems))


def _mujoco_version() -> str:
    import mujoco  # type: ignore[import-untyped]

    return str(mujoco.__version__)
