"""The campaign's gain rule, one for every controller: each controller is tuned to its own best
on the nominal identified arm under the same three limits.

For each controller and each closed-loop bandwidth ω of :data:`BANDWIDTHS` (the bench's
design of :func:`zerog.bench.gains.design_gains` at that ω: the same error dynamics on every
joint, scaled by the joint's inertia on the test trajectory), the candidate gains must

1. keep the torque noise the encoder causes within the same budget: the RMS of the commanded
   torque's response to the plant's own encoder noise (position noise, quantisation and the
   drive's velocity filter, recorded from the nominal plant at rest) is at most
   :data:`NOISE_BUDGET` of the joint's torque limit;
2. be stable with the plant's delay: the linearised loop of every joint (the controller's
   feedback on the lightest inertia the joint meets on the trajectory, the delay of the
   drive's pipeline plus half a period of zero-order hold, the velocity filter and the
   backward difference on the derivative path) has a phase margin of at least
   :data:`PHASE_MARGIN` degrees;
3. not saturate the torque: a run of the test trajectory on the nominal plant (the one the
   arm was identified on, ground mode) has no saturated and no faulted sample.

VS has one more design value, its boundary layer φ on ė (inside it the switching term is the
linear gain Υ/φ, which the phase margin sees): at each bandwidth it gets the thinnest layer of
``φ₀ × 4^k`` (:data:`LAYER_STEPS`, ``φ₀`` the design rule's) that keeps the margin, the
closest to the paper's sign law the delay allows.

Of the candidates that pass 1 and 2, each is run (3), and the one with the smallest worst-joint
``max |e|`` on that run is the controller's gains: its own best, not gains copied from
another controller. A controller none of whose candidates passes gets the lowest bandwidth,
and the report says so.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from ..bench.gains import DesignRule, design_gains
from ..bench.pipeline import _controller
from ..mujoco import Plant
from .scenarios import Nominal, PlantDraw

#: The bandwidths tried [rad/s]: √2 steps from 10 to 160 (a 1 kHz loop's Nyquist frequency is
#: 3 142 rad/s; above 160 the one-period delay alone leaves no phase margin).
BANDWIDTHS = tuple(round(10.0 * 2 ** (k / 2), 3) for k in range(9))
#: The torque noise budget: RMS of the encoder-noise torque over the joint's torque limit
#: (the bench's default design, 30 rad/s, draws about 1.5 % on the default robot's wrist).
NOISE_BUDGET = 0.02
#: VS boundary layers tried at each bandwidth, as multiples of the design rule's.
LAYER_STEPS = (1.0, 4.0, 16.0, 64.0)
#: The smallest phase margin [degrees] with the plant's delay.
PHASE_MARGIN = 45.0
#: Samples of the plant's encoder noise the noise test replays (the first quarter lets the
#: filters settle and is not counted).
NOISE_SAMPLES = 2000


@dataclass
class Candidate:
    controller: str
    bandwidth: float
    gains: Dict[str, Any]
    #: Per joint: RMS torque noise over the torque limit, phase margin [deg].
    noise: List[float]
    phase_margin: List[float]
    #: The trial run's worst-joint max |e| [rad], saturated and faulted samples (None: not run).
    worst_error: Optional[float] = None
    saturated: Optional[int] = None
    faulted: Optional[int] = None
    status: str = ""

    @property
    def quiet_and_stable(self) -> bool:
        return max(self.noise) <= NOISE_BUDGET and min(self.phase_margin) >= PHASE_MARGIN

    @property
    def admissible(self) -> bool:
        return self.quiet_and_stable and self.status == "ok" and self.saturated == 0 and self.faulted == 0

    def to_dict(self) -> Dict[str, Any]:
        return {
            "bandwidth": self.bandwidth,
            "max_noise_share": max(self.noise),
            "min_phase_margin": min(self.phase_margin),
            "worst_error": self.worst_error,
            "saturated": self.saturated,
            "faulted": self.faulted,
            "status": self.status,
            "admissible": self.admissible,
        }


@dataclass
class Tuning:
    """Every candidate, and per controller the chosen one (or the given gains)."""

    candidates: Dict[str, List[Candidate]] = field(default_factory=dict)
    chosen: Dict[str, Optional[float]] = field(default_factory=dict)
    warnings: List[str] = field(default_factory=list)


def encoder_noise(nominal: Nominal, q0: np.ndarray, samples: int = NOISE_SAMPLES) -> Tuple[np.ndarray, np.ndarray]:
    """The nominal plant's measurement errors (position, velocity) with the arm at rest: the
    plant in space mode, no torque, so the arm stays where it is and everything measured is
    the encoder's noise and quantisation through the drive's filter."""
    draw = PlantDraw(scenario="tuning", index=0, seed=0)
    plant = Plant(draw.urdf_text(nominal), draw.plant_config(nominal, gravity=False), base=nominal.base, tip=nominal.tip)
    plant.reset(q0)
    zero = np.zeros(len(q0))
    q = np.empty((samples, len(q0)))
    qd = np.empty((samples, len(q0)))
    for k in range(samples):
        q[k] = plant.measured_q - q0
        qd[k] = plant.measured_qd
        plant.step(zero)
    return q, qd


def torque_noise(
    controller: str, model: Any, reference: Any, gains: Dict[str, Any], limit: np.ndarray,
    noise: Tuple[np.ndarray, np.ndarray], timestep: float,
) -> np.ndarray:
    """Per joint, the RMS of the torque the controller adds when its measurement carries
    ``noise``, over the joint's torque limit: the same controller run twice along the
    reference, once measuring it exactly and once with the noise."""
    n_q, n_qd = noise
    samples = len(n_q)
    t = np.arange(samples) * timestep
    q_d, qd_d, _ = reference.sample(t)
    clean = _controller(controller, model, reference, gains, "space", limit)
    noisy = _controller(controller, model, reference, gains, "space", limit)
    a = np.empty(model.dof)
    b = np.empty(model.dof)
    difference = np.empty((samples, model.dof))
    for k in range(samples):
        clean.step_into(t[k], q_d[k], qd_d[k], a)
        noisy.step_into(t[k], q_d[k] + n_q[k], qd_d[k] + n_qd[k], b)
        difference[k] = b - a
    settled = difference[samples // 4 :]
    rms: np.ndarray = np.sqrt(np.mean(settled * settled, axis=0)) / limit
    return rms


def phase_margin(
    controller: str, gains: Dict[str, Any], inertia: np.ndarray, delay_steps: int, timestep: float,
    velocity_cutoff: Optional[float],
) -> np.ndarray:
    """Per joint, the phase margin [deg] of the linearised loop ``C(s) e^{-sT} / (J s²)``
    (``J``: the lightest inertia on the trajectory; computed torque multiplies by the model's
    inertia itself, so its loop is that of ``J = 1``). ``C(s) = P(s) + D(s) s F(s)`` with
    ``F`` the measured velocity's path (backward difference and low-pass) and ``T`` the delay
    plus half a period; the VS switching term acts inside its boundary layer as the gain
    ``Υ/φ`` on ė (with no layer it is a relay, left out of this linear test)."""
    w = np.logspace(-1, math.log10(math.pi / timestep), 4000)
    s = 1j * w
    f = np.exp(-s * timestep / 2)
    if velocity_cutoff:
        f = f / (1 + s / (2 * math.pi * velocity_cutoff))
    delay = np.exp(-s * (delay_steps * timestep + timestep / 2))
    dof = len(inertia)

    def per_joint(key: str) -> np.ndarray:
        return np.broadcast_to(np.asarray(gains.get(key, 0.0), float), (dof,))

    margins = np.empty(dof)
    for j in range(dof):
        if controller == "cascaded_pd_plus":
            tf = float(gains.get("derivative_filter_time", 0.0))
            inner = per_joint("velocity_kp")[j] + per_joint("velocity_kd")[j] * s / (1 + tf * s)
            c = inner * (per_joint("position_kp")[j] + (1 + per_joint("position_kd")[j]) * s * f)
            if gains.get("velocity_feedforward", "desired") == "off":
                c = inner * (per_joint("position_kp")[j] + per_joint("position_kd")[j] * s * f)
        else:
            kd = per_joint("kd")[j]
            if controller == "variable_structure":
                layer = per_joint("boundary_layer")[j]
                if layer > 0:
                    kd = kd + per_joint("upsilon")[j] / layer
            c = per_joint("kp")[j] + kd * s * f
        j_inertia = 1.0 if controller == "computed_torque" else inertia[j]
        loop = c * delay / (j_inertia * s * s)
        magnitude = np.abs(loop)
        below = np.nonzero(magnitude < 1)[0]
        if len(below) == 0:
            margins[j] = -180.0  # never crosses below 1 before Nyquist: unstable in practice
            continue
        k = int(below[0])
        phase = np.unwrap(np.angle(loop))
        # The open loop of a double integrator with PD starts at -180°; unwrap keeps it there.
        phase = phase - 2 * math.pi * round((phase[0] + math.pi) / (2 * math.pi))
        margins[j] = 180.0 + math.degrees(phase[k])
    return margins


def candidates(
    controllers: Sequence[str], inertia: np.ndarray, light_inertia: np.ndarray, upsilon: np.ndarray,
    rule: DesignRule, model: Any, reference: Any, nominal: Nominal, noise: Tuple[np.ndarray, np.ndarray],
    bandwidths: Sequence[float] = BANDWIDTHS,
) -> Dict[str, List[Candidate]]:
    """Every (controller, bandwidth) candidate with its noise and phase margin."""
    limit = np.asarray(nominal.torque_limit, float)
    found: Dict[str, List[Candidate]] = {}
    for name in controllers:
        found[name] = []
        for w in bandwidths:
            layers = LAYER_STEPS if name == "variable_structure" and rule.boundary_layer > 0 else (1.0,)
            for factor in layers:
                trial = replace(rule, bandwidth=float(w), boundary_layer=rule.boundary_layer * factor)
                gains = design_gains(inertia, upsilon, trial)[name]
                margin = phase_margin(
                    name, gains, light_inertia, nominal.delay_steps, nominal.timestep, nominal.velocity_cutoff
                )
                if margin.min() >= PHASE_MARGIN:
                    break
            found[name].append(
                Candidate(
                    controller=name,
                    bandwidth=float(w),
                    gains=gains,
                    noise=torque_noise(name, model, reference, gains, limit, noise, nominal.timestep).tolist(),
                    phase_margin=margin.tolist(),
                )
            )
    return found


def choose(found: Dict[str, List[Candidate]], tuning: Tuning) -> Dict[str, Dict[str, Any]]:
    """Each controller's best admissible candidate (the trial runs done), or its lowest
    bandwidth with a warning."""
    gains: Dict[str, Dict[str, Any]] = {}
    for name, cands in found.items():
        tuning.candidates[name] = cands
        ok = [c for c in cands if c.admissible]
        if ok:
            best = min(ok, key=lambda c: (c.worst_error, c.bandwidth))
        else:
            best = min(cands, key=lambda c: c.bandwidth)
            tuning.warnings.append(
                f"{name}: no bandwidth of {', '.join(f'{c.bandwidth:g}' for c in cands)} rad/s meets the rule's "
                f"limits; it runs at the lowest, {best.bandwidth:g} rad/s"
            )
        tuning.chosen[name] = best.bandwidth
        gains[name] = best.gains
    return gains
