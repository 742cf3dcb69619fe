"""A MuJoCo plant for zerog's controllers: the arm of a URDF as MuJoCo simulates it, with
the imperfections a real arm has and its model does not.

The plant is built from the same URDF as the zerog model: visual and collision geometry and
the URDF's own ``<dynamics>`` dropped, one torque motor per joint, a 1 ms step. Its "true"
parameters differ from the URDF the way a real arm's do:

- joint friction: MuJoCo's ``damping`` (viscous) and ``frictionloss`` (dry friction, a
  constraint MuJoCo solves each step, not the ``fc sign(q̇)`` law the identification fits);
- ``armature`` (rotor inertia reflected to the joint);
- an optional payload on the last link (a point mass at an offset, fixed to it);
- torque limits (the motors' ``ctrlrange``; MuJoCo clamps the command to it);
- an encoder: the measured position is the true one plus Gaussian noise, quantised to the
  encoder's resolution, and the measured velocity is what a drive computes from it: the
  backward difference of successive measured positions through a first-order low-pass;
- one servo period of delay: the torque computed from the measurement at step k acts during
  step k + 1.

Gravity is on for ground runs and off for space runs. Without friction, noise or delay the
plant's inverse dynamics are zerog's (the package's MuJoCo oracle test checks
``mj_inverse`` against ``Model.inverse_dynamics``; ``tests/python/test_bench_plant.py``
checks it on this plant).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, replace
from typing import Optional, Sequence, Tuple, Union

import mujoco  # type: ignore[import-untyped]
import numpy as np

from ._native import DEFAULT_ROBOT_DRIVES as _DEFAULT_ROBOT_DRIVES
from ._native import DEFAULT_ROBOT_URDF, Model

_ArrayLike = Union[float, Sequence[float], np.ndarray]

PAYLOAD_LINK = "zerog_payload"

#: MuJoCo's warnings that mean the plant's state went bad (a non-finite or huge position,
#: velocity or acceleration: MuJoCo resets the state) or that MuJoCo refused the command (a
#: non-finite or huge torque: MuJoCo applies zero instead), by index and name; a run stops
#: at the first.
BAD_STATE_WARNINGS: Tuple[Tuple[int, str], ...] = tuple(
    (int(getattr(mujoco.mjtWarning, name)), name)
    for name in ("mjWARN_BADQPOS", "mjWARN_BADQVEL", "mjWARN_BADQACC", "mjWARN_BADCTRL")
)

#: The default robot's drives (its URDF has none), from the one table of them in Rust
#: (``zerog_controllers::DEFAULT_ROBOT_DRIVES``, which the Rust closed-loop tests' plant also
#: uses): armature [kg m²], ``frictionloss`` (Coulomb) [N m], ``damping`` (viscous)
#: [N m s/rad] and ``torque_limit`` [N m] per joint.
DEFAULT_ROBOT_DRIVES = {key: list(values) for key, values in _DEFAULT_ROBOT_DRIVES.items()}


def _per_joint(value: Optional[_ArrayLike], dof: int, name: str) -> Optional[np.ndarray]:
    if value is None:
        return None
    a = np.broadcast_to(np.asarray(value, dtype=float), (dof,)).copy()
    if not np.all(np.isfinite(a)) or np.any(a < 0):
        raise ValueError(f"{name}: expected finite values >= 0 for each of {dof} joints, got {a}")
    return a


def _or(value: Optional[np.ndarray], default: np.ndarray) -> np.ndarray:
    return default if value is None else value


@dataclass(frozen=True)
class Payload:
    """A point mass fixed to the last link: ``mass`` [kg] at ``offset`` [m] in its frame."""

    mass: float
    offset: Tuple[float, float, float] = (0.0, 0.0, 0.1)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.mass) and self.mass > 0):
            raise ValueError(f"payload mass: expected a finite number > 0 kg, got {self.mass}")
        if len(self.offset) != 3 or not all(math.isfinite(v) for v in self.offset):
            raise ValueError(f"payload offset: expected 3 finite numbers [m], got {self.offset}")


@dataclass(frozen=True)
class PlantConfig:
    """What the plant's "true" arm has that the URDF does not. ``None`` for a per-joint
    quantity means: the default robot's :data:`DEFAULT_ROBOT_DRIVES`, and for another URDF a
    value derived from the arm's own torque scale (see :func:`torque_scale`), so that any
    URDF gets friction of a realistic size."""

    gravity: bool = True
    timestep: float = 1e-3
    #: Viscous friction [N m s/rad] (MuJoCo ``damping``).
    damping: Optional[_ArrayLike] = None
    #: Dry friction [N m] (MuJoCo ``frictionloss``).
    frictionloss: Optional[_ArrayLike] = None
    #: Reflected rotor inertia [kg m²] (MuJoCo ``armature``).
    armature: Optional[_ArrayLike] = None
    payload: Optional[Payload] = None
    #: Torque limits [N m]; ``None``: the URDF's effort limits (infinite where unknown; the
    #: default robot's are :data:`DEFAULT_ROBOT_DRIVES`).
    torque_limit: Optional[_ArrayLike] = None
    #: Encoder resolution [counts per revolution of the joint]; 0 for none.
    encoder_counts: int = 2**20
    #: Standard deviation of the position noise before quantisation [rad].
    position_noise: float = 2e-6
    #: Cut-off of the drive's velocity low-pass [Hz]; ``None`` for the raw difference.
    velocity_cutoff: Optional[float] = 250.0
    #: Servo periods between measurement and torque (the drive's pipeline).
    delay_steps: int = 1
    seed: int = 0

    def ideal(self) -> "PlantConfig":
        """The same plant without friction, armature, noise, quantisation or delay."""
        return replace(
            self,
            damping=0.0,
            frictionloss=0.0,
            armature=0.0,
            encoder_counts=0,
            position_noise=0.0,
            velocity_cutoff=None,
            delay_steps=0,
        )


def _random_configurations(model: Model, samples: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    limits = model.position_limits
    low = np.where(np.isfinite(limits[:, 0]), limits[:, 0], -math.pi)
    high = np.where(np.isfinite(limits[:, 1]), limits[:, 1], math.pi)
    q: np.ndarray = rng.uniform(low, high, size=(samples, model.dof))
    return q


def inertia_scale(model: Model, samples: int = 200, seed: int = 0) -> np.ndarray:
    """Per joint, ``max M_ii(q)`` over random configurations within the limits."""
    m = model.mass_matrix(_random_configurations(model, samples, seed))
    scale: np.ndarray = np.einsum("tii->ti", m).max(axis=0)
    return scale


def torque_scale(model: Model, samples: int = 200, seed: int = 0) -> np.ndarray:
    """Per joint, ``max |G_i(q)| + M_ii(q) · 1 rad/s²`` over random configurations within the
    limits (±π where unbounded): the size of the torques the arm needs, which sets the size
    of the derived friction."""
    q = _random_configurations(model, samples, seed)
    g = np.abs(model.gravity_torque(q)).max(axis=0)
    scale: np.ndarray = g + inertia_scale(model, samples, seed)
    return scale


def plant_urdf(urdf_text: str, payload: Optional[Payload] = None, tip_link: str = "") -> str:
    """The URDF as the plant sees it: no geometry, no ``<dynamics>`` (the plant sets its own
    friction), and the payload, if any, as a link fixed to ``tip_link``."""
    root = ET.fromstring(urdf_text)
    for link in root.findall("link"):
        for tag in ("visual", "collision"):
            for element in link.findall(tag):
                link.remove(element)
    for joint in root.findall("joint"):
        for element in joint.findall("dynamics"):
            joint.remove(element)
    for tag in ("transmission", "gazebo", "mujoco"):
        for element in root.findall(tag):
            root.remove(element)
    if payload is not None:
        link = ET.SubElement(root, "link", {"name": PAYLOAD_LINK})
        inertial = ET.SubElement(link, "inertial")
        ET.SubElement(inertial, "origin", {"xyz": "0 0 0", "rpy": "0 0 0"})
        ET.SubElement(inertial, "mass", {"value": repr(payload.mass)})
        # A small sphere (radius 5 cm) rather than a point, so MuJoCo keeps its inertia.
        i = 0.4 * payload.mass * 0.05**2
        ET.SubElement(
            inertial,
            "inertia",
            {"ixx": repr(i), "ixy": "0", "ixz": "0", "iyy": repr(i), "iyz": "0", "izz": repr(i)},
        )
        joint = ET.SubElement(root, "joint", {"name": PAYLOAD_LINK + "_mount", "type": "fixed"})
        ET.SubElement(joint, "parent", {"link": tip_link})
        ET.SubElement(joint, "child", {"link": PAYLOAD_LINK})
        ET.SubElement(joint, "origin", {"xyz": " ".join(repr(v) for v in payload.offset), "rpy": "0 0 0"})
    # MuJoCo takes the URDF's inertias as they are (no balancing), and no geometry.
    ET.SubElement(ET.SubElement(root, "mujoco"), "compiler", {"discardvisual": "true", "balanceinertia": "false"})
    return ET.tostring(root, encoding="unicode")


class Plant:
    """The MuJoCo arm, stepped by :meth:`step` with a torque and measured by :meth:`measure`.

    ``truth`` is the zerog model of the plant as built (the URDF with the payload, the
    armature and the viscous friction of the plant, ``fc`` set to the dry friction): what a
    perfect identification would find.
    """

    def __init__(
        self,
        urdf_text: str = DEFAULT_ROBOT_URDF,
        config: PlantConfig = PlantConfig(),
        *,
        base: Optional[str] = None,
        tip: Optional[str] = None,
    ) -> None:
        if config.timestep <= 0 or not math.isfinite(config.timestep):
            raise ValueError(f"timestep: expected a finite number > 0 s, got {config.timestep}")
        if config.delay_steps < 0:
            raise ValueError(f"delay_steps: expected >= 0, got {config.delay_steps}")
        if config.encoder_counts < 0:
            raise ValueError(f"encoder_counts: expected >= 0 (0: no quantisation), got {config.encoder_counts}")
        if config.position_noise < 0 or not math.isfinite(config.position_noise):
            raise ValueError(f"position_noise: expected a finite number >= 0 rad, got {config.position_noise}")
        nominal = Model.from_urdf_string(urdf_text, base=base, tip=tip)
        self.config = config
        self.dof = nominal.dof
        self.joint_names = nominal.joint_names
        scale = torque_scale(nominal)
        # Derived friction: dry friction 2 % and viscous friction 2 % per rad/s of each
        # joint's torque scale, armature 10 % of its largest inertia: industrial-arm sizes.
        derived = {
            "damping": 0.02 * scale,
            "frictionloss": 0.02 * scale,
            "armature": 0.1 * inertia_scale(nominal),
        }
        default_robot = urdf_text == DEFAULT_ROBOT_URDF and base is None and tip is None
        if default_robot:
            derived = {k: np.array(v) for k, v in DEFAULT_ROBOT_DRIVES.items() if k != "torque_limit"}
        given = {k: _per_joint(getattr(config, k), self.dof, k) for k in derived}
        self.damping: np.ndarray = _or(given["damping"], derived["damping"])
        self.frictionloss: np.ndarray = _or(given["frictionloss"], derived["frictionloss"])
        self.armature: np.ndarray = _or(given["armature"], derived["armature"])
        limit = _per_joint(config.torque_limit, self.dof, "torque_limit")
        urdf_limit = nominal.effort_limits.copy()
        if default_robot:
            urdf_limit = np.array(DEFAULT_ROBOT_DRIVES["torque_limit"])
        self.torque_limit: np.ndarray = _or(limit, urdf_limit)
        text = plant_urdf(urdf_text, config.payload, nominal.link_names[-1])
        self.truth = self._truth(text, nominal)
        self.model = self._compile(text)
        self.data = mujoco.MjData(self.model)
        # qpos/qvel addresses of the chain's joints (the URDF may have others, held at 0).
        self._qpos = np.array([self.model.jnt_qposadr[self._joint_id(n)] for n in self.joint_names])
        self._qvel = np.array([self.model.jnt_dofadr[self._joint_id(n)] for n in self.joint_names])
        # A slice when the chain's joints are contiguous in qpos (a view, no gather).
        first = int(self._qpos[0])
        contiguous = np.array_equal(self._qpos, np.arange(first, first + self.dof))
        self._qpos_view: Union[slice, np.ndarray] = slice(first, first + self.dof) if contiguous else self._qpos
        self._negative_limit = -self.torque_limit
        self.quantum = 2 * math.pi / config.encoder_counts if config.encoder_counts else 0.0
        self.reset(np.zeros(self.dof))

    def _joint_id(self, name: str) -> int:
        j = int(mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_JOINT, name))
        if j < 0:
            raise ValueError(f"joint {name!r} of the chain is not in the MuJoCo model")
        return j

    def _truth(self, text: str, nominal: Model) -> Model:
        # With a payload the chain ends at its link (fixed, so merged into the last body).
        tip = PAYLOAD_LINK if self.config.payload is not None else nominal.tip
        truth = Model.from_urdf_string(text, base=nominal.base, tip=tip)
        p = truth.parameters.reshape(self.dof, 13)
        p[:, 10] = self.armature
        p[:, 11] = self.frictionloss
        p[:, 12] = self.damping
        truth.parameters = p.ravel()
        if not self.config.gravity:
            truth = truth.without_gravity()
        return truth

    def _compile(self, text: str) -> mujoco.MjModel:
        spec = mujoco.MjSpec.from_string(text)
        spec.option.timestep = self.config.timestep
        spec.option.gravity = [0.0, 0.0, -9.81] if self.config.gravity else [0.0, 0.0, 0.0]
        # RK4 would cost four model evaluations per step; semi-implicit Euler at 1 ms is what
        # MuJoCo's users run arms with. MuJoCo's Euler integrates joint damping implicitly
        # (its "eulerdamp", on by default), which keeps the damping stable; "implicitfast"
        # adds the derivatives of velocity-dependent actuator forces, and these torque
        # motors have none, so it would compute the same step (bit for bit, checked by
        # tests/python/test_mujoco_plant_options.py) at the cost of the derivatives.
        spec.option.integrator = mujoco.mjtIntegrator.mjINT_EULER
        disable = mujoco.mjtDisableBit
        # No joint limits or contacts may act: the controllers are compared on free motion.
        spec.option.disableflags |= int(disable.mjDSBL_CONTACT) | int(disable.mjDSBL_LIMIT)
        # MuJoCo's constraint islands are sets of kinematic trees; the arm is one tree, so
        # always one island: the discovery finds nothing to split, and without it the solver
        # does the same work (the same records, checked by the same test).
        spec.option.disableflags |= int(disable.mjDSBL_ISLAND)
        for i, name in enumerate(self.joint_names):
            joint = spec.joint(name)
            # MuJoCo 3.3+ has polynomial damping: [linear, quadratic, cubic].
            joint.damping = [float(self.damping[i]), 0.0, 0.0]
            joint.frictionloss = float(self.frictionloss[i])
            joint.armature = float(self.armature[i])
            motor = spec.add_actuator()
            motor.name = f"motor_{name}"
            motor.target = name
            motor.trntype = mujoco.mjtTrn.mjTRN_JOINT
            motor.gainprm[0] = 1.0
            limit = float(self.torque_limit[i])
            if math.isfinite(limit):
                motor.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
                motor.ctrlrange = [-limit, limit]
            else:
                motor.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE
        return spec.compile()

    def reset(self, q: np.ndarray, qd: Optional[np.ndarray] = None, torque: Optional[np.ndarray] = None) -> None:
        """Puts the arm at rest (or moving at ``qd``) at ``q``; the encoder reads it exactly,
        the delay line holds ``torque`` (default zero; the torque that held the arm before
        the run, for a start without a sag) and the noise restarts from the seed."""
        mujoco.mj_resetData(self.model, self.data)
        q = np.asarray(q, dtype=float)
        qd = np.zeros(self.dof) if qd is None else np.asarray(qd, dtype=float)
        self.data.qpos[self._qpos] = q
        self.data.qvel[self._qvel] = qd
        mujoco.mj_forward(self.model, self.data)
        self._rng = np.random.default_rng(self.config.seed)
        self._noise = np.zeros((0, self.dof))
        self._noise_next = 0
        # The step works in place on these buffers: at 1 kHz, a numpy temporary per operation
        # would cost more than MuJoCo's own step.
        self._q_measured = self._quantise(q.copy())
        self._q_previous = self._q_measured.copy()
        self._qd_measured = qd.copy()
        self._scratch = np.empty(self.dof)
        self._applied = np.empty(self.dof)
        # The delay line: a ring of delay + 1 torques, written delay steps ahead of the read.
        self._queue = np.zeros((self.config.delay_steps + 1, self.dof))
        if torque is not None:
            self._queue[:] = np.asarray(torque, dtype=float)
        self._head = 0
        alpha = (
            1.0
            if self.config.velocity_cutoff is None
            else 1.0 - math.exp(-2 * math.pi * self.config.velocity_cutoff * self.config.timestep)
        )
        self._keep = 1.0 - alpha
        self._gain = alpha / self.config.timestep
        self.time = 0.0

    def _quantise(self, q: np.ndarray) -> np.ndarray:
        if self.quantum:
            q *= 1.0 / self.quantum
            np.rint(q, out=q)
            q *= self.quantum
        return q

    def _refill_noise(self) -> None:
        self._noise = self._rng.normal(0.0, self.config.position_noise, (4096, self.dof))
        self._noise_next = 0

    def _next_noise(self) -> np.ndarray:
        # Drawn 4096 samples at a time: the same stream for the same seed, a tenth of the cost.
        if self._noise_next == len(self._noise):
            self._refill_noise()
        row: np.ndarray = self._noise[self._noise_next]
        self._noise_next += 1
        return row

    def take_noise(self, count: int) -> np.ndarray:
        """The next ``count`` rows of the encoder's noise stream, shape (count, dof): what the
        next ``count`` steps would add (the stream advances as they would advance it)."""
        rows = np.empty((count, self.dof))
        k = 0
        while k < count:
            if self._noise_next == len(self._noise):
                self._refill_noise()
            take = min(count - k, len(self._noise) - self._noise_next)
            rows[k : k + take] = self._noise[self._noise_next : self._noise_next + take]
            self._noise_next += take
            k += take
        return rows

    def warning_counts(self) -> np.ndarray:
        """MuJoCo's counts of :data:`BAD_STATE_WARNINGS` now."""
        counts: np.ndarray = self.data.warning.number[[i for i, _ in BAD_STATE_WARNINGS]].copy()
        return counts

    def bad_state(self, counts: np.ndarray, t: float) -> Optional[str]:
        """Why the plant's state is bad now, or None: a warning of
        :data:`BAD_STATE_WARNINGS` counted up since ``counts``, or a position or velocity that
        is not finite; ``t`` [s] is the time the step went to (in the message, to the ns)."""
        now = self.warning_counts()
        for (i, _), a, b in zip(BAD_STATE_WARNINGS, now, counts):
            if a != b:
                return f"the plant's state went bad in the step to t = {t!r} s (MuJoCo warning {i}; MuJoCo reset its state)"
        if not (np.all(np.isfinite(self.data.qpos)) and np.all(np.isfinite(self.data.qvel))):
            return f"the plant's state is not finite after the step to t = {t!r} s"
        return None

    def restore_servo_state(
        self,
        q_measured: Sequence[float],
        q_previous: Sequence[float],
        qd_measured: Sequence[float],
        queue: Sequence[Sequence[float]],
        head: int,
        steps: int,
    ) -> None:
        """Takes back the measurement and delay line from a native loop that ran ``steps``
        steps of this plant (zerog.bench.native_loop), as if :meth:`step` had run them."""
        self._q_measured = np.array(q_measured, dtype=float)
        self._q_previous = np.array(q_previous, dtype=float)
        self._qd_measured = np.array(qd_measured, dtype=float)
        self._queue = np.array(queue, dtype=float).reshape(self._queue.shape)
        self._head = int(head)
        # The same sum as :meth:`step`'s, so the clock reads the same either way.
        for _ in range(steps):
            self.time += self.config.timestep

    @property
    def q(self) -> np.ndarray:
        """The true joint positions [rad]."""
        return np.array(self.data.qpos[self._qpos], dtype=float)

    @property
    def qd(self) -> np.ndarray:
        """The true joint velocities [rad/s]."""
        return np.array(self.data.qvel[self._qvel], dtype=float)

    @property
    def measured_q(self) -> np.ndarray:
        """The encoder's position now: the plant's own buffer, valid until the next step (do
        not write to it)."""
        return self._q_measured

    @property
    def measured_qd(self) -> np.ndarray:
        """The drive's velocity now: the plant's own buffer, as :attr:`measured_q`."""
        return self._qd_measured

    def measure(self) -> "tuple[np.ndarray, np.ndarray]":
        """The encoder's position and the drive's velocity at the current time (copies)."""
        return self._q_measured.copy(), self._qd_measured.copy()

    def step(self, torque: np.ndarray) -> np.ndarray:
        """Queues ``torque`` [N m], advances one step with the torque that has come out of the
        delay line (returned: what the motors applied, after the torque limits; the plant's
        own buffer, valid until the next step), and takes the next measurement."""
        size = len(self._queue)
        self._queue[(self._head + size - 1) % size] = torque
        # minimum/maximum rather than clip: a third of its cost on a 6-vector.
        np.minimum(self._queue[self._head], self.torque_limit, out=self._applied)
        np.maximum(self._applied, self._negative_limit, out=self._applied)
        self._head = (self._head + 1) % size
        self.data.ctrl[:] = self._applied
        mujoco.mj_step(self.model, self.data)
        self.time += self.config.timestep
        # Encoder: true position plus noise, quantised; the previous reading is kept for the
        # drive's velocity, (1 − α) q̇ + α (q − q_prev) / dt.
        self._q_previous, q = self._q_measured, self._q_previous
        q[:] = self.data.qpos[self._qpos_view]
        if self.config.position_noise:
            q += self._next_noise()
        self._q_measured = self._quantise(q)
        np.subtract(q, self._q_previous, out=self._scratch)
        self._scratch *= self._gain
        self._qd_measured *= self._keep
        self._qd_measured += self._scratch
        return self._applied
