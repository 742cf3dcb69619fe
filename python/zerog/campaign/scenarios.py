"""The scenario families of a campaign: how each plant is drawn around the identified arm.

A draw is a :class:`PlantDraw`: the factors, offsets and counts that turn the nominal plant
(the one the bench identified the arm on) into the plant of one campaign run. It is drawn
from a seed made of the campaign's seed, the family and the plant's index, so the same
campaign seed gives the same plants whatever else the campaign runs, in whatever order.

Every perturbation is one the plant already takes: friction, armature, delay, encoder noise
and resolution and a payload are :class:`zerog.mujoco.PlantConfig` fields; link masses and
inertias are scaled in the URDF text the plant is built from, so the plant's ``truth`` model
(which holds the arm at rest before a run) is the perturbed arm too.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import asdict, dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from ..mujoco import Payload, PlantConfig

#: Every family, in a fixed order: its index is part of each draw's seed, so adding a family
#: never changes the plants of another.
FAMILIES = ("nominal", "payload", "friction", "armature", "delay", "encoder", "mass", "all")

DESCRIPTIONS = {
    "nominal": "the identification's plant, noise re-drawn",
    "payload": "an unmodelled payload, 0 to the rated payload, at a random offset on the last link",
    "friction": "dry and viscous friction x0.5 to x2 per joint (log-uniform)",
    "armature": "armature x0.7 to x1.3 per joint",
    "delay": "1 to 4 servo periods of delay",
    "encoder": "encoder noise x1 to x10, resolution 1 to 1/16 of the nominal counts",
    "mass": "link masses and inertias x0.9 to x1.1 per link",
    "all": "all of the above at once",
}

#: Payload offset from the last link's frame [m]: within ±PAYLOAD_REACH in x and y and
#: 0 to PAYLOAD_REACH along z (a tool's length in front of the flange).
PAYLOAD_REACH = 0.25
#: The friction factor's range (log-uniform, so ×0.5 is as likely as ×2).
FRICTION_RANGE = (0.5, 2.0)
ARMATURE_RANGE = (0.7, 1.3)
DELAY_RANGE = (1, 4)
NOISE_RANGE = (1.0, 10.0)
#: The encoder's counts are divided by 2^k, k from 0 to this.
RESOLUTION_HALVINGS = 4
MASS_RANGE = (0.9, 1.1)


class ScenarioError(ValueError):
    """A scenario name that is not a family."""


def scenario_names(text: str) -> List[str]:
    """The families of a comma-separated list (``all`` is a family of its own: everything at
    once, not every family)."""
    names = [s.strip().lower() for s in text.split(",") if s.strip()]
    unknown = [n for n in names if n not in FAMILIES]
    if unknown or not names:
        raise ScenarioError(f"scenarios: expected some of {', '.join(FAMILIES)}, got {text!r}")
    if len(set(names)) != len(names):
        raise ScenarioError(f"scenarios: each at most once, got {text!r}")
    return names


@dataclass(frozen=True)
class Nominal:
    """The nominal plant the draws perturb: the bench's identification plant."""

    urdf_text: str
    base: Optional[str]
    tip: Optional[str]
    link_names: Tuple[str, ...]
    damping: Tuple[float, ...]
    frictionloss: Tuple[float, ...]
    armature: Tuple[float, ...]
    torque_limit: Tuple[float, ...]
    encoder_counts: int
    position_noise: float
    velocity_cutoff: Optional[float]
    delay_steps: int
    timestep: float
    #: The heaviest payload of the ``payload`` family [kg].
    rated_payload: float


@dataclass(frozen=True)
class PlantDraw:
    """One plant of a campaign: factors on the nominal plant (1 where the family leaves a
    quantity alone)."""

    scenario: str
    index: int
    seed: int
    payload_mass: float = 0.0
    payload_offset: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    delay_steps: Optional[int] = None
    noise_scale: float = 1.0
    resolution_halvings: int = 0
    dry_scale: Tuple[float, ...] = field(default_factory=tuple)
    viscous_scale: Tuple[float, ...] = field(default_factory=tuple)
    armature_scale: Tuple[float, ...] = field(default_factory=tuple)
    mass_scale: Tuple[float, ...] = field(default_factory=tuple)
    inertia_scale: Tuple[float, ...] = field(default_factory=tuple)

    def parameters(self, nominal: Nominal) -> Dict[str, Any]:
        """The drawn plant's parameters as table columns (every quantity, drawn or not)."""
        dof = len(nominal.damping)
        one = (1.0,) * dof
        columns: Dict[str, Any] = {
            "plant_seed": self.seed,
            "payload_mass": self.payload_mass,
            "payload_x": self.payload_offset[0],
            "payload_y": self.payload_offset[1],
            "payload_z": self.payload_offset[2],
            "delay_steps": self.delay(nominal),
            "noise_scale": self.noise_scale,
            "encoder_counts": self.encoder_counts(nominal),
        }
        for name in ("dry_scale", "viscous_scale", "armature_scale", "mass_scale", "inertia_scale"):
            values = getattr(self, name) or one
            columns.update({f"{name}_j{j + 1}": v for j, v in enumerate(values)})
        return columns

    def delay(self, nominal: Nominal) -> int:
        return nominal.delay_steps if self.delay_steps is None else self.delay_steps

    def encoder_counts(self, nominal: Nominal) -> int:
        return nominal.encoder_counts >> self.resolution_halvings if nominal.encoder_counts else 0

    def plant_config(self, nominal: Nominal, gravity: bool) -> PlantConfig:
        """The :class:`PlantConfig` of this draw."""
        dof = len(nominal.damping)

        def scaled(values: Sequence[float], scale: Sequence[float]) -> List[float]:
            return [v * s for v, s in zip(values, scale or (1.0,) * dof)]

        payload = Payload(self.payload_mass, self.payload_offset) if self.payload_mass > 0 else None
        return PlantConfig(
            gravity=gravity,
            timestep=nominal.timestep,
            damping=scaled(nominal.damping, self.viscous_scale),
            frictionloss=scaled(nominal.frictionloss, self.dry_scale),
            armature=scaled(nominal.armature, self.armature_scale),
            payload=payload,
            torque_limit=list(nominal.torque_limit),
            encoder_counts=self.encoder_counts(nominal),
            position_noise=nominal.position_noise * self.noise_scale,
            velocity_cutoff=nominal.velocity_cutoff,
            delay_steps=self.delay(nominal),
            seed=self.seed,
        )

    def urdf_text(self, nominal: Nominal) -> str:
        """The URDF of this draw: the nominal one with the chain's link masses and inertias
        scaled (the centres of mass stay where they are)."""
        if not self.mass_scale and not self.inertia_scale:
            return nominal.urdf_text
        root = ET.fromstring(nominal.urdf_text)
        dof = len(nominal.link_names)
        masses = self.mass_scale or (1.0,) * dof
        inertias = self.inertia_scale or (1.0,) * dof
        links = {link.get("name"): link for link in root.findall("link")}
        for name, m, i in zip(nominal.link_names, masses, inertias):
            inertial = links[name].find("inertial")
            if inertial is None:
                continue  # a massless link stays massless
            mass = inertial.find("mass")
            if mass is not None:
                mass.set("value", repr(float(mass.get("value", "0")) * m))
            inertia = inertial.find("inertia")
            if inertia is not None:
                for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
                    inertia.set(key, repr(float(inertia.get(key, "0")) * i))
        return ET.tostring(root, encoding="unicode")

    def to_dict(self) -> Dict[str, Any]:
        return asdict(self)


def draw_seed(campaign_seed: int, scenario: str, index: int) -> np.random.SeedSequence:
    return np.random.SeedSequence([campaign_seed, FAMILIES.index(scenario), index])


def draw_plant(nominal: Nominal, scenario: str, index: int, campaign_seed: int) -> PlantDraw:
    """Plant ``index`` of family ``scenario``."""
    rng = np.random.default_rng(draw_seed(campaign_seed, scenario, index))
    dof = len(nominal.damping)
    seed = int(rng.integers(0, 2**63))
    every = scenario == "all"
    values: Dict[str, Any] = {}

    def log_uniform(low: float, high: float) -> Tuple[float, ...]:
        return tuple(float(v) for v in np.exp(rng.uniform(math.log(low), math.log(high), dof)))

    def uniform(low: float, high: float, n: int = dof) -> Tuple[float, ...]:
        return tuple(float(v) for v in rng.uniform(low, high, n))

    # Each family draws in the same order inside "all" as alone, so "all" is the families'
    # perturbations together (not the same numbers: its own seed).
    if scenario == "payload" or every:
        values["payload_mass"] = float(rng.uniform(0.0, nominal.rated_payload))
        xy = uniform(-PAYLOAD_REACH, PAYLOAD_REACH, 2)
        values["payload_offset"] = (xy[0], xy[1], float(rng.uniform(0.0, PAYLOAD_REACH)))
        if values["payload_mass"] < 1e-3:  # below a gram: none (MuJoCo refuses its inertia)
            values["payload_mass"] = 0.0
    if scenario == "friction" or every:
        values["dry_scale"] = log_uniform(*FRICTION_RANGE)
        values["viscous_scale"] = log_uniform(*FRICTION_RANGE)
    if scenario == "armature" or every:
        values["armature_scale"] = uniform(*ARMATURE_RANGE)
    if scenario == "delay" or every:
        values["delay_steps"] = int(rng.integers(DELAY_RANGE[0], DELAY_RANGE[1] + 1))
    if scenario == "encoder" or every:
        values["noise_scale"] = float(rng.uniform(*NOISE_RANGE))
        values["resolution_halvings"] = int(rng.integers(0, RESOLUTION_HALVINGS + 1))
    if scenario == "mass" or every:
        values["mass_scale"] = uniform(*MASS_RANGE)
        values["inertia_scale"] = uniform(*MASS_RANGE)
    return PlantDraw(scenario=scenario, index=index, seed=seed, **values)
