"""Controller gains for the bench: designed from the identified model, or read from a TOML or
JSON file, checked before any long work starts.

Design (the rule of ``crates/controllers``' documentation): every controller gets the same
closed-loop error dynamics on every joint, natural frequency ``bandwidth`` ω [rad/s] and
damping ζ, scaled by the largest inertia ``J_i = max_t M_ii(q_d(t))`` the joint meets on the
test trajectory (the identified model's mass matrix, armature included):

- PD+: ``K_P = J ω²``, ``K_D = 2 ζ J ω``;
- VS: PD+'s gains plus ``Υ`` (the model error the identification measured on held-out data,
  see :func:`switching_gain`) with a boundary layer;
- cascaded PD+: inner ``K_P* = 2 ζ ω J``, outer ``K_p = ω / (2 ζ)``, ``K_D = 0`` (the same
  stiffness ``K_P* K_p`` and damping as PD+), ``K_D* = 0.1 J`` through a 2 ms filter;
- computed torque: ``K_P = ω²``, ``K_D = 2 ζ ω`` (it multiplies by ``M̂(q)`` itself).

A gains file has any of the sections ``design`` (``bandwidth``, ``damping``,
``upsilon_factor``, ``boundary_layer``), ``pd_plus``, ``variable_structure``,
``cascaded_pd_plus``, ``computed_torque``; a controller section replaces the designed gains
of that controller and must give all of its required keys; an optional key it leaves out
keeps its designed value (``boundary_layer = 0`` is the pure sign of eq. 22). Gains are a number (every joint)
or one number per joint.
"""

from __future__ import annotations

import json
import math
import reprlib
from dataclasses import dataclass
from typing import Any, Dict, Mapping, Optional, Sequence

import numpy as np

from .text_file import UserPath, read_text_file, user_path

#: The controllers of the bench, by the name used on the command line and in files.
CONTROLLERS = ("pd_plus", "variable_structure", "cascaded_pd_plus", "computed_torque")

#: Short names accepted on the command line.
ALIASES = {
    "pd+": "pd_plus",
    "pd": "pd_plus",
    "vs": "variable_structure",
    "cascade": "cascaded_pd_plus",
    "cascaded": "cascaded_pd_plus",
    "ct": "computed_torque",
}

#: Display names, as in the paper.
TITLES = {
    "pd_plus": "PD+",
    "variable_structure": "VS",
    "cascaded_pd_plus": "cascaded PD+",
    "computed_torque": "computed torque",
}

# (required keys, optional keys) of each controller section; every gain must be >= 0.
_KEYS = {
    "pd_plus": (("kp", "kd"), ()),
    "variable_structure": (("kp", "kd", "upsilon"), ("boundary_layer",)),
    "cascaded_pd_plus": (
        ("position_kp", "position_kd", "velocity_kp", "velocity_kd"),
        ("derivative_filter_time", "velocity_feedforward"),
    ),
    "computed_torque": (("kp", "kd"), ()),
}
_DESIGN_KEYS = ("bandwidth", "damping", "upsilon_factor", "boundary_layer")


class GainsError(ValueError):
    """A gains file zerog cannot use: its message names the file, the key and what was
    expected."""


@dataclass(frozen=True)
class DesignRule:
    """The parameters of the automatic design."""

    #: ω [rad/s]: about 1/33 of a 1 kHz servo rate, below an arm's first structural modes.
    bandwidth: float = 30.0
    damping: float = 1.0
    #: Υ = this times the held-out model error (see :func:`switching_gain`).
    upsilon_factor: float = 1.2
    #: VS boundary layer on ė [rad/s]: above the drive's velocity noise, so that Υ does not
    #: chatter on noise alone.
    boundary_layer: float = 0.05


def controller_name(name: str) -> str:
    """The canonical controller name of ``name`` (an alias or a canonical name)."""
    key = name.strip().lower()
    key = ALIASES.get(key, key)
    if key not in CONTROLLERS:
        raise ValueError(
            f"controller {reprlib.repr(name)}: expected one of {', '.join(CONTROLLERS)} "
            f"(or {', '.join(ALIASES)})"
        )
    return key


#: The largest gain a file may give, in its SI unit: 1e9 N m/rad turns a microradian into a
#: kilonewton-metre, beyond any arm's servo loop; a larger number is a unit or typing mistake,
#: and at 1e308 the torque overflows to infinity.
MAX_GAIN = 1e9
#: Design rule bounds: a closed-loop bandwidth must stay below the 1 kHz servo rate's Nyquist
#: frequency π/Δt; damping, Υ's factor and the boundary layer have no use beyond these.
#: (low, high) of each design value: below 0.1 rad/s a bandwidth designs no servo loop (its
#: gains round to nothing), and a damping below 0.05 is an oscillator.
_DESIGN_BOUNDS = {
    "bandwidth": (0.1, math.pi / 1e-3),
    "damping": (0.05, 10.0),
    "upsilon_factor": (0.0, 100.0),
    "boundary_layer": (0.0, 10.0),
}
#: The cascade's derivative filter time [s]: longer than a second filters the whole motion.
MAX_FILTER_TIME = 1.0


def _unique_keys(pairs: "list[tuple[str, Any]]") -> Dict[str, Any]:
    """A JSON object whose keys are all different (JSON itself lets the last one win)."""
    data: Dict[str, Any] = {}
    for key, value in pairs:
        if key in data:
            raise ValueError(f"key {reprlib.repr(key)} is given twice")
        data[key] = value
    return data


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _gain(value: Any, where: str, dof: int) -> np.ndarray:
    """A number for every joint or one per joint (never text or booleans, which NumPy would
    turn into numbers), finite, in [0, MAX_GAIN]."""
    values = value if isinstance(value, list) else [value]
    if not values or not all(_is_number(v) for v in values):
        raise GainsError(f"{where}: expected a number or {dof} numbers, got {reprlib.repr(value)}")
    try:
        a = np.asarray(values, dtype=float)
    except OverflowError:  # an integer beyond float's range
        raise GainsError(f"{where}: expected finite gains >= 0 and <= {MAX_GAIN:g}, got {reprlib.repr(value)}") from None
    if not isinstance(value, list):
        a = np.full(dof, float(a[0]))
    if a.shape != (dof,):
        raise GainsError(f"{where}: expected a number or {dof} numbers (one per joint), got {a.size}")
    if not np.all(np.isfinite(a)) or np.any(a < 0) or np.any(a > MAX_GAIN):
        raise GainsError(f"{where}: expected finite gains >= 0 and <= {MAX_GAIN:g}, got {a.tolist()}")
    return a


def read_gains_file(path: UserPath, dof: int, max_bytes: int = 2**20) -> "tuple[DesignRule, Dict[str, Dict[str, Any]]]":
    """The design rule and the explicit controller gains of a TOML (``.toml``) or JSON file of
    at most ``max_bytes``, checked: unknown sections or keys, missing required keys, text
    where a number belongs, negative, non-finite or out-of-range gains and wrong lengths are
    errors naming the file and the key."""
    text = read_text_file(path, "gains file", GainsError, max_bytes)
    path = user_path(path)
    try:
        if path.suffix.lower() == ".toml":
            try:
                import tomllib
            except ImportError:  # Python < 3.11
                raise GainsError(f"gains file {str(path)!r}: TOML needs Python 3.11 or newer; use JSON") from None
            data = tomllib.loads(text)  # TOML itself refuses a key given twice
        else:
            data = json.loads(text, object_pairs_hook=_unique_keys)
    except ValueError as e:
        kind = "TOML" if path.suffix.lower() == ".toml" else "JSON"
        # Python's own limit on integer literals, worded for the user.
        why = "a number of more than 4300 digits" if "int_max_str_digits" in str(e) else str(e)
        raise GainsError(f"gains file {str(path)!r}: not valid {kind}: {why}") from None
    except RecursionError:
        # Both parsers recurse per nesting level; a gains file is two levels deep.
        raise GainsError(f"gains file {str(path)!r}: nested too deeply (expected sections of keys)") from None
    if not isinstance(data, Mapping):
        raise GainsError(f"gains file {str(path)!r}: expected a table of sections")
    rule = DesignRule()
    explicit: Dict[str, Dict[str, Any]] = {}
    for section, body in data.items():
        where = f"gains file {str(path)!r}, [{reprlib.repr(section)[1:-1]}]"
        if section != "design" and section not in _KEYS:
            raise GainsError(f"{where}: unknown section (expected design, {', '.join(CONTROLLERS)})")
        if not isinstance(body, Mapping):
            raise GainsError(f"{where}: expected a table of keys")
        if section == "design":
            values = {}
            for key, value in body.items():
                if key not in _DESIGN_KEYS:
                    raise GainsError(f"{where}: unknown key {reprlib.repr(key)} (expected {', '.join(_DESIGN_KEYS)})")
                low, high = _DESIGN_BOUNDS[key]
                if not _is_number(value) or not low < value <= high:
                    raise GainsError(
                        f"{where}: {key} must be a finite number > {low:g} and <= {high:g}, got {reprlib.repr(value)}"
                    )
                values[key] = float(value)
            rule = DesignRule(**values)
            continue
        required, optional = _KEYS[section]
        for key in body:
            if key not in required and key not in optional:
                raise GainsError(
                    f"{where}: unknown key {reprlib.repr(key)} (expected {', '.join(required + optional)})"
                )
        missing = [k for k in required if k not in body]
        if missing:
            raise GainsError(f"{where}: missing key {missing[0]!r} (required: {', '.join(required)})")
        gains: Dict[str, Any] = {}
        for key, value in body.items():
            if key == "velocity_feedforward":
                if value not in ("desired", "off"):
                    raise GainsError(f"{where}: velocity_feedforward must be 'desired' or 'off', got {reprlib.repr(value)}")
                gains[key] = value
            elif key == "derivative_filter_time":
                if not _is_number(value) or not 0 <= value <= MAX_FILTER_TIME:
                    raise GainsError(
                        f"{where}: derivative_filter_time must be a number >= 0 s and <= {MAX_FILTER_TIME:g} s, got {reprlib.repr(value)}"
                    )
                gains[key] = float(value)
            else:
                gains[key] = _gain(value, f"{where}, {key}", dof)
        explicit[section] = gains
    return rule, explicit


def joint_inertia(model: Any, q_desired: np.ndarray) -> np.ndarray:
    """``max_t M_ii(q_d(t))`` [kg m²]: the largest inertia each joint meets on the trajectory."""
    m = model.mass_matrix(q_desired)
    inertia: np.ndarray = np.einsum("tii->ti", m).max(axis=0)
    return inertia


def switching_gain(held_out_error: Sequence[np.ndarray], factor: float) -> np.ndarray:
    """Υ per joint: ``factor`` times the 99th percentile of ``|τ_j − τ̂_j|`` on the held-out
    experiment (``held_out_error[j]``: joint j's prediction errors). Eq. (25) wants Υ above the model error
    σ̄; on a real arm σ̄ is not known, and the held-out prediction error of the identified model
    is the measurable stand-in (the percentile leaves out the few samples of sensor noise).
    A joint without held-out equations (it never moved faster than the processing's velocity
    threshold) gets Υ = 0: there is no measured model error to dominate."""
    return factor * np.array([np.percentile(np.abs(e), 99) if len(e) else 0.0 for e in held_out_error])


def design_gains(
    inertia: np.ndarray,
    upsilon: np.ndarray,
    rule: DesignRule,
    explicit: Optional[Dict[str, Dict[str, Any]]] = None,
) -> Dict[str, Dict[str, Any]]:
    """The gains of every controller: ``explicit`` sections as given, the rest designed."""
    w, z = rule.bandwidth, rule.damping
    kp, kd = inertia * w * w, 2 * z * inertia * w
    designed: Dict[str, Dict[str, Any]] = {
        "pd_plus": {"kp": kp, "kd": kd},
        "variable_structure": {
            "kp": kp,
            "kd": kd,
            "upsilon": np.asarray(upsilon, float),
            "boundary_layer": np.full(len(inertia), rule.boundary_layer),
        },
        "cascaded_pd_plus": {
            "position_kp": np.full(len(inertia), w / (2 * z)),
            "position_kd": np.zeros(len(inertia)),
            "velocity_kp": 2 * z * w * inertia,
            "velocity_kd": 0.1 * inertia,
            "derivative_filter_time": 2e-3,
            "velocity_feedforward": "desired",
        },
        "computed_torque": {"kp": np.full(len(inertia), w * w), "kd": np.full(len(inertia), 2 * z * w)},
    }
    for name, gains in (explicit or {}).items():
        # The file's keys replace the designed ones; an optional key it leaves out (the VS
        # boundary layer, the cascade's filter) keeps its designed value.
        required, _ = _KEYS[name]
        merged = {k: v for k, v in designed[name].items() if k not in required}
        merged.update(gains)
        designed[name] = merged
    return designed
