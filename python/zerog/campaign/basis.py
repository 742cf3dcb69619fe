"""The campaign's basis, made once: the arm identified exactly as the bench does it (the
bench's own pipeline, :func:`zerog.bench.pipeline.run_bench`), the test trajectory, and each
controller's gains by the rule of :mod:`zerog.campaign.tuning` (or the gains file's)."""

from __future__ import annotations

import math
import os
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any, Callable, Dict, List, Tuple

import numpy as np

from ..bench.gains import DesignRule, design_gains, joint_inertia, switching_gain
from ..bench.pipeline import BenchOptions, prepare, run_bench
from .options import CampaignError, CampaignOptions
from .runs import TUNING, Basis, ReferenceSpec, RunSpec, reference
from .scenarios import Nominal
from .tuning import Candidate, Tuning, candidates, choose, encoder_noise

#: The default robot's rated payload [kg] (the KR 210 L150 carries 210 kg).
DEFAULT_ROBOT_RATED_PAYLOAD = 210.0
#: Another arm's rated payload, as a share of its moving mass, when none is given.
RATED_PAYLOAD_SHARE = 0.1
#: The bench's test trajectory: 5 harmonics, each joint through 60 % of its limits, seed + 2.
HARMONICS, FRACTION, REFERENCE_SEED_OFFSET = 5, 0.6, 2


def bench_options(o: CampaignOptions, out: Path) -> BenchOptions:
    """The bench's options for the identification: PD+ alone on the ground is the cheapest
    run the bench's pipeline makes after identifying."""
    return BenchOptions(
        urdf=o.urdf,
        base=o.base,
        tip=o.tip,
        controllers=["pd_plus"],
        gains=o.gains,
        duration=o.duration,
        out=out,
        seed=o.seed,
        modes=("ground",),
        excitation_iterations=o.excitation_iterations,
        excitation_fundamental=o.excitation_fundamental,
        figures=False,
    )


def identify_arm(o: CampaignOptions, folder: Path, progress: Callable[[str], None]) -> Tuple[Any, Any]:
    """The bench's preparation (every check of the URDF, gains file and numbers) and its
    identification; the excitation and held-out records are kept in ``identification/``."""
    # The bench writes into a staging folder beside its --out, inside the campaign folder;
    # --out itself is never made (the records are moved out of the staging folder).
    try:
        prepared = prepare(bench_options(o, folder / "identification-bench"))
    except CampaignError:
        raise
    except ValueError as e:
        raise CampaignError(str(e)) from None
    try:
        try:
            result = run_bench(prepared, lambda line: progress("identification " + line.strip()))
        except ValueError as e:
            raise CampaignError(f"the identification stopped: {e}") from None
        kept = folder / "identification"
        kept.mkdir(exist_ok=True)
        for name in ("excitation.mcap", "validation.mcap"):
            # A campaign interrupted after its identification and resumed replaces its own
            # earlier records.
            os.replace(prepared.folder.staging / "records" / name, kept / name)
    finally:
        prepared.folder.discard()
    return prepared, result


def make_basis(
    o: CampaignOptions, prepared: Any, result: Any, run: Callable[[Basis, List[RunSpec]], Dict[Tuple[Any, ...], Any]],
    progress: Callable[[str], None],
) -> Tuple[Basis, Tuning, Dict[str, Any]]:
    """The basis of the campaign and its tuning, the tuning's trial runs made with ``run``."""
    identified = result.consistent.model
    dof = identified.dof
    if o.rated_payload is not None:
        rated = float(o.rated_payload)
    elif o.urdf is None and o.base is None and o.tip is None:
        rated = DEFAULT_ROBOT_RATED_PAYLOAD
    else:
        rated = RATED_PAYLOAD_SHARE * float(np.sum(prepared.model.parameters[0::13]))
    p = result.plant
    nominal = Nominal(
        urdf_text=prepared.urdf_text,
        base=o.base,
        tip=o.tip,
        link_names=tuple(prepared.model.link_names),
        damping=tuple(p["damping"]),
        frictionloss=tuple(p["frictionloss"]),
        armature=tuple(p["armature"]),
        torque_limit=tuple(p["torque_limit"]),
        encoder_counts=int(p["encoder_counts"]),
        position_noise=float(p["position_noise"]),
        velocity_cutoff=p["velocity_cutoff"],
        delay_steps=int(p["delay_steps"]),
        timestep=float(p["timestep"]),
        rated_payload=rated,
    )
    spec = ReferenceSpec(
        limits="paper" if dof == 6 else "model",
        fundamental=2 * math.pi / o.duration,
        harmonics=HARMONICS,
        fraction=FRACTION,
        seed=o.seed + REFERENCE_SEED_OFFSET,
    )
    basis = Basis(
        nominal=nominal,
        model_parameters=tuple(float(v) for v in identified.parameters),
        reference=spec,
        duration=o.duration,
        gains={},
        seed=o.seed,
    )
    ref = reference(basis)
    t = np.arange(0.0, o.duration, nominal.timestep)
    if not np.array_equal(ref.sample(t)[0], result.test_reference.sample(t)[0]):
        raise CampaignError("the campaign's test trajectory is not the bench's: zerog.bench changed its recipe")
    q_d = ref.sample(t)[0]
    diagonal = np.einsum("tii->ti", identified.mass_matrix(q_d))
    inertia = joint_inertia(identified, q_d)
    light = diagonal.min(axis=0)
    rule: DesignRule = prepared.rule
    upsilon = switching_gain([m - q for m, q in result.predicted], rule.upsilon_factor)
    tuning = Tuning()
    if rule.bandwidth != DesignRule().bandwidth:
        tuning.warnings.append(
            f"the gains file's [design] bandwidth ({rule.bandwidth:g} rad/s) is not used: the campaign tunes each "
            "controller's bandwidth; give a controller's own section to fix its gains"
        )
    given = {c: g for c, g in prepared.explicit_gains.items() if c in o.controllers}
    tuned = [c for c in o.controllers if c not in given]
    gains: Dict[str, Dict[str, Any]] = {}
    if given:
        designed = design_gains(inertia, upsilon, rule, given)
        gains.update({c: designed[c] for c in given})
    if tuned:
        progress(f"tuning: {', '.join(tuned)} at {len(o.bandwidths)} bandwidths each (noise, phase margin, a nominal run)")
        noise = encoder_noise(nominal, q_d[0])
        found = candidates(tuned, inertia, light, upsilon, rule, identified, ref, nominal, noise, o.bandwidths)
        trials: List[RunSpec] = []
        for name, cands in found.items():
            trials += [
                RunSpec(TUNING, k, name, "ground", gains=_lists(c.gains)) for k, c in enumerate(cands) if c.quiet_and_stable
            ]
        rows = run(basis, trials)
        for name, cands in found.items():
            for k, c in enumerate(cands):
                row = rows.get((TUNING, k, name, "ground"))
                if row is not None:
                    _trial(c, row)
        gains.update(choose(found, tuning))
    tuning.chosen.update({c: None for c in given})
    basis = replace(basis, gains={c: _lists(gains[c]) for c in o.controllers})
    identification = {
        "rank": result.identification.rank,
        "equations": result.identification.rows,
        "held_out_relative_error": {k: v.global_relative for k, v in result.validation.items()},
        "held_out_joint_relative_error": np.asarray(result.validation["consistent"].joint_relative).tolist(),
        "upsilon": upsilon.tolist(),
        "warnings": list(result.warnings),
    }
    return basis, tuning, identification


def _trial(c: Candidate, row: Dict[str, Any]) -> None:
    c.status = str(row["status"]) if row["status"] == "ok" else f"{row['status']}: {row['error']}"
    if row["status"] == "ok":
        c.worst_error = float(row["worst_error"])
        c.saturated = int(row["saturated"])
        c.faulted = int(row["faulted"])


def _lists(gains: Dict[str, Any]) -> Dict[str, Any]:
    """Gains as JSON-able values: per-joint arrays as lists, scalars (the cascade's filter
    time) and words as they are."""
    return {k: v if isinstance(v, str) else np.asarray(v, float).tolist() for k, v in gains.items()}


def basis_to_state(basis: Basis) -> Dict[str, Any]:
    return asdict(basis)


def basis_from_state(state: Dict[str, Any]) -> Basis:
    n = dict(state["nominal"])
    for key in ("link_names", "damping", "frictionloss", "armature", "torque_limit"):
        n[key] = tuple(n[key])
    return Basis(
        nominal=Nominal(**n),
        model_parameters=tuple(state["model_parameters"]),
        reference=ReferenceSpec(**state["reference"]),
        duration=float(state["duration"]),
        gains=state["gains"],
        seed=int(state["seed"]),
    )
