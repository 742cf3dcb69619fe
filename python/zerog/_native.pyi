"""Type stubs of zerog's compiled core (crates/pybind). Written by hand, but for the control
laws' classes, which tools/pybind/write_law_stubs.py writes from the law descriptions; keep in
step with the Rust signatures (tests/python/test_pybind_stubs.py checks that every public name
here exists at run time and the other way round, and that the laws' part is as generated)."""

import os
from typing import Any, Dict, List, Literal, Optional, Sequence, Tuple, Union, overload

import numpy as np
import numpy.typing as npt
from typing_extensions import disjoint_base, final

_Path = Union[str, "os.PathLike[str]"]
_RecordPath = Union[str, bytes, "os.PathLike[str]", "os.PathLike[bytes]"]
_Array = npt.ArrayLike
_F64 = npt.NDArray[np.float64]

__all__ = [
    "MAX_DOF", "MAX_HARMONICS", "PARAMETER_NAMES", "CascadedPdPlus", "ComputedTorque",
    "ConfigError", "Controller", "DynamicsError", "FourierTrajectory", "Hold", "InternalError",
    "Model", "ModelError", "ModelInUseError", "PdPlus", "QuinticMove", "RecordError", "RecordWriter", "Reference",
    "ServoLoop", "Status", "UrdfError", "VariableStructure", "read_csv", "read_record", "urdf_sha256",
    "write_csv", "write_record", "__version__",
    "DEFAULT_ROBOT_URDF", "DEFAULT_ROBOT_DRIVES", "ConsistentEstimate", "Estimate", "ExcitationDesign", "Experiment", "Drives", "ClockReport",
    "Identification", "IdentifyError", "IdentifyWarning", "PredictionErrors", "design_excitation", "identify",
    "physical_consistency", "excitation_limits", "mj_step_controls",
]

__version__: str
#: The largest number of joints the package is compiled for.
MAX_DOF: int
#: The 13 per-link parameter names, in vector order.
PARAMETER_NAMES: List[str]
#: The most harmonics a FourierTrajectory may have.
MAX_HARMONICS: int
#: The default robot's drives, per joint: "armature" [kg m²], "frictionloss" (Coulomb)
#: [N m], "damping" (viscous) [N m s/rad], "torque_limit" [N m].
DEFAULT_ROBOT_DRIVES: Dict[str, List[float]]

class UrdfError(ValueError): ...
class ModelError(ValueError): ...
class DynamicsError(ValueError): ...
class RecordError(ValueError): ...
class ConfigError(ValueError): ...
class ModelInUseError(RuntimeError):
    """A Model's gravity or parameters set while another thread is inside a call that holds
    the model (building a controller or an identification from it)."""

class InternalError(RuntimeError): ...

@final
class Model:
    """A serial arm: a chain of a URDF, with settable gravity and parameters.

    Every algorithm takes arrays of shape ``(dof,)`` (one state) or ``(T, dof)`` (a batch,
    computed without the GIL) and returns the result, or writes it into ``out`` (float64,
    C-contiguous, of the result's shape) and returns ``out``. Non-finite inputs raise
    ``ValueError``; finite inputs so large that the result overflows raise ``DynamicsError``
    (never a NaN answer); a result too large for memory raises ``MemoryError``.

    Threads may share a model: a batch runs on a copy taken when it starts, so setting
    ``gravity`` or ``parameters`` meanwhile works (and applies to later calls). A setter raises
    ``ModelInUseError`` only while another thread is inside a call that holds the model
    (building a controller or an identification from it).

    ``gravity`` must be finite with ``|g| <= 1e3`` m/s²; every parameter finite with
    ``|value| <= 1e9`` (SI units), masses, armatures and friction ``>= 0``: ``ModelError``
    otherwise, naming the joint and the value, and the model is left unchanged.
    """

    @staticmethod
    def from_urdf(
        path: Union[_Path, bytes, "os.PathLike[bytes]"], base: Optional[str] = None, tip: Optional[str] = None
    ) -> "Model": ...
    @staticmethod
    def from_urdf_string(text: str, base: Optional[str] = None, tip: Optional[str] = None) -> "Model": ...
    @staticmethod
    def default_robot() -> "Model": ...
    @property
    def dof(self) -> int: ...
    @property
    def name(self) -> str: ...
    @property
    def base(self) -> str: ...
    @property
    def tip(self) -> str: ...
    @property
    def joint_names(self) -> List[str]: ...
    @property
    def link_names(self) -> List[str]: ...
    @property
    def joint_types(self) -> List[str]: ...
    @property
    def warnings(self) -> List[str]: ...
    @property
    def urdf_sha256(self) -> Optional[str]: ...
    @property
    def gravity(self) -> _F64: ...
    @gravity.setter
    def gravity(self, value: _Array) -> None: ...
    @property
    def parameters(self) -> _F64: ...
    @parameters.setter
    def parameters(self, value: _Array) -> None: ...
    @property
    def torque_offsets(self) -> _F64: ...
    @torque_offsets.setter
    def torque_offsets(self, value: _Array) -> None: ...
    @property
    def parameter_names(self) -> List[str]: ...
    @property
    def position_limits(self) -> _F64: ...
    @property
    def velocity_limits(self) -> _F64: ...
    @property
    def effort_limits(self) -> _F64: ...
    def rnea(self, q: _Array, qd: _Array, qdd: _Array, *, out: Optional[_F64] = None) -> _F64: ...
    def inverse_dynamics(self, q: _Array, qd: _Array, qdd: _Array, *, out: Optional[_F64] = None) -> _F64: ...
    def gravity_torque(self, q: _Array, *, out: Optional[_F64] = None) -> _F64: ...
    def mass_matrix(self, q: _Array, *, out: Optional[_F64] = None) -> _F64: ...
    def coriolis_matrix(self, q: _Array, qd: _Array, *, out: Optional[_F64] = None) -> _F64: ...
    def forward_dynamics(self, q: _Array, qd: _Array, tau: _Array, *, out: Optional[_F64] = None) -> _F64: ...
    def regressor(self, q: _Array, qd: _Array, qdd: _Array, *, out: Optional[_F64] = None) -> _F64: ...
    def friction_torque(self, qd: _Array, *, out: Optional[_F64] = None) -> _F64: ...
    @overload
    def kinetic_energy(self, q: _Array, qd: _Array, *, out: None = None) -> Union[float, _F64]: ...
    @overload
    def kinetic_energy(self, q: _Array, qd: _Array, *, out: _F64) -> _F64: ...
    @overload
    def potential_energy(self, q: _Array, *, out: None = None) -> Union[float, _F64]: ...
    @overload
    def potential_energy(self, q: _Array, *, out: _F64) -> _F64: ...
    def without_gravity(self) -> "Model": ...
    def copy(self) -> "Model": ...
    def __copy__(self) -> "Model": ...
    def __deepcopy__(self, memo: Dict[int, Any]) -> "Model": ...

_Mode = Literal["ground", "space"]
_FaultTorque = Literal["zero", "hold_last"]

@disjoint_base
class Reference:
    """A desired joint trajectory."""

    @property
    def dof(self) -> int: ...
    def sample(self, t: Union[float, _Array]) -> Tuple[_F64, _F64, _F64]:
        """``(q_d, q̇_d, q̈_d)`` at ``t`` [s]: shape (dof,), or (T, dof) for ``t`` of shape (T,)."""

@final
class FourierTrajectory(Reference):
    """Eq. (10), corrected; ``a``, ``b`` of shape (dof, H) are velocity amplitudes [rad/s]."""

    def __new__(
        cls, fundamental: float, offset: _Array, a: _Array, b: _Array) -> "FourierTrajectory": ...
    @staticmethod
    def starting_at(fundamental: float, start: _Array, a: _Array, b: _Array) -> "FourierTrajectory": ...

@final
class QuinticMove(Reference):
    """A rest-to-rest quintic move."""

    def __new__(
        cls, start: _Array, goal: _Array, start_time: float, duration: float) -> "QuinticMove": ...

@final
class Hold(Reference):
    """Holding still."""

    def __new__(
        cls, position: _Array) -> "Hold": ...

@final
class Status:
    """What a step did besides the torque."""

    @property
    def saturated(self) -> List[bool]: ...
    @property
    def rate_limited(self) -> List[bool]: ...
    @property
    def fault(self) -> Optional[Dict[str, Any]]: ...
    @property
    def is_nominal(self) -> bool: ...
    @property
    def is_faulted(self) -> bool: ...

# Used by Controller.last_parts only.
from typing import TypedDict

class _TorqueParts(TypedDict):
    """``Controller.last_parts``: the keyword arguments of ``RecordWriter.write_command``."""

    feedforward: _F64
    feedback: _F64
    switching: _F64

@disjoint_base
class Controller:
    """A joint controller; ``step(t, q, qd)`` runs one servo step at time ``t`` [s]."""

    def step(self, t: float, q: _Array, qd: _Array) -> _F64: ...
    def step_into(self, t: float, q: _Array, qd: _Array, out: _F64) -> _F64: ...
    def step_period(self, period: float, q: _Array, qd: _Array) -> _F64: ...
    def reset(self) -> None: ...
    @property
    def status(self) -> Status: ...
    @property
    def time(self) -> float: ...
    @property
    def desired(self) -> Tuple[_F64, _F64, _F64]: ...
    @property
    def last_torque(self) -> _F64: ...
    @property
    def last_parts(self) -> _TorqueParts: ...
    @property
    def dof(self) -> int: ...
    @property
    def mode(self) -> str: ...

_Gain = Union[float, _Array]

# BEGIN control laws: generated by tools/pybind/write_law_stubs.py from crates/pybind/src/controllers.rs

@final
class PdPlus(Controller):
    """PD+: `τ = τ_model(q_d, q̇_d, q̈_d) + K_P e + K_D ė` (eq. 20–22 with Υ = 0).

    ``kp``: `K_P` [N m/rad], finite, `>= 0`.
    ``kd``: `K_D` [N m s/rad], finite, `>= 0`.
    """

    def __new__(
        cls, model: Model, reference: Reference, kp: _Gain, kd: _Gain, *, mode: _Mode = "ground",
        torque_limit: Optional[_Gain] = None, torque_rate_limit: Optional[_Gain] = None,
        fault_torque: _FaultTorque = "zero", servo_period: float = 1e-3,
    ) -> "PdPlus": ...

@final
class VariableStructure(Controller):
    """Variable structure: PD+ plus `Υ sign(ė)` (eq. 22, `sign(0) = 0`), or `Υ sat(ė/φ)` with a
    boundary layer `φ` (per joint, rad/s; 0 is the pure sign).

    ``kp``: `K_P` [N m/rad], finite, `>= 0`.
    ``kd``: `K_D` [N m s/rad], finite, `>= 0`.
    ``upsilon``: The switching gain `Υ` [N m], finite, `>= 0`.
    ``boundary_layer``: The boundary layer `φ` [rad/s], finite, `>= 0`; None is 0, the pure sign.
    """

    def __new__(
        cls, model: Model, reference: Reference, kp: _Gain, kd: _Gain, upsilon: _Gain,
        boundary_layer: Optional[_Gain] = None, *, mode: _Mode = "ground",
        torque_limit: Optional[_Gain] = None, torque_rate_limit: Optional[_Gain] = None,
        fault_torque: _FaultTorque = "zero", servo_period: float = 1e-3,
    ) -> "VariableStructure": ...

@final
class CascadedPdPlus(Controller):
    """Cascaded PD+ (eq. 36): an outer position PD making a velocity reference, an inner
    velocity PD with a filtered derivative, plus the model feedforward.

    ``position_kp``: Outer `K_p` [1/s], finite, `>= 0`.
    ``position_kd``: Outer `K_d` (on ė), finite, `>= 0`.
    ``velocity_kp``: Inner `K_P*` [N m s/rad], finite, `>= 0`.
    ``velocity_kd``: Inner `K_D*` [N m s²/rad], finite, `>= 0`.
    ``derivative_filter_time``: Time constant of the inner derivative's filter [s], finite, `>= 0`.
    ``velocity_feedforward``: `"desired"`: `q̇_d` added to the velocity reference; `"off"`: eq. 36 as printed.
    """

    def __new__(
        cls, model: Model, reference: Reference, position_kp: _Gain, position_kd: _Gain,
        velocity_kp: _Gain, velocity_kd: _Gain, derivative_filter_time: float = 0.0,
        velocity_feedforward: Literal["desired", "off"] = "desired", *, mode: _Mode = "ground",
        torque_limit: Optional[_Gain] = None, torque_rate_limit: Optional[_Gain] = None,
        fault_torque: _FaultTorque = "zero", servo_period: float = 1e-3,
    ) -> "CascadedPdPlus": ...

@final
class ComputedTorque(Controller):
    """Computed torque: `M̂(q)(q̈_d + K_D ė + K_P e) + Ĉ q̇ + Ĝ + friction` (gains in 1/s², 1/s).

    ``kp``: `K_P` [1/s²], finite, `>= 0`.
    ``kd``: `K_D` [1/s], finite, `>= 0`.
    """

    def __new__(
        cls, model: Model, reference: Reference, kp: _Gain, kd: _Gain, *, mode: _Mode = "ground",
        torque_limit: Optional[_Gain] = None, torque_rate_limit: Optional[_Gain] = None,
        fault_torque: _FaultTorque = "zero", servo_period: float = 1e-3,
    ) -> "ComputedTorque": ...

# END control laws

def _law_stubs() -> str:
    """The text between the two marker lines above, as the law descriptions give it."""

@final
class RecordWriter:
    """An MCAP record written step by step; a context manager. ``t`` in seconds since t = 0."""

    def __new__(
        cls, path: _RecordPath, metadata: Any, *, flush_interval: float = 1.0, compress: bool = True
    ) -> "RecordWriter": ...
    @property
    def dof(self) -> int: ...
    def write_joint_state(self, t: float, q: _Array, qd: _Array, tau: Optional[_Array] = None) -> None: ...
    def write_reference(self, t: float, q: _Array, qd: _Array, qdd: _Array) -> None: ...
    def write_command(
        self,
        t: float,
        tau: _Array,
        *,
        feedforward: Optional[_Array] = None,
        feedback: Optional[_Array] = None,
        switching: Optional[_Array] = None,
        saturated: Optional[Sequence[bool]] = None,
        rate_limited: Optional[Sequence[bool]] = None,
    ) -> None: ...
    def write_status(
        self,
        t: float,
        *,
        fault: Optional[Dict[str, Any]] = None,
        step_duration: Optional[float] = None,
        period: Optional[float] = None,
    ) -> None: ...
    def flush(self) -> None: ...
    def close(self) -> None: ...
    def __enter__(self) -> "RecordWriter": ...
    def __exit__(self, *args: object) -> bool: ...

def read_record(path: _RecordPath, *, accept_gaps: bool = False) -> Dict[str, Any]: ...
def write_record(path: _RecordPath, record: Dict[str, Any], *, flush_interval: float = 1.0, compress: bool = True) -> None: ...
def read_csv(path: _RecordPath) -> Dict[str, Any]: ...
def write_csv(path: _RecordPath, record: Dict[str, Any]) -> None: ...
def urdf_sha256(text: str) -> str: ...

# --- identification (crates/pybind/src/identify.rs) ---

#: The embedded default robot's URDF (the KUKA KR 210 L150).
DEFAULT_ROBOT_URDF: str

class IdentifyError(ValueError): ...

_Parameters = Union[Literal["ols", "wls"], Model, _Array, None]

@final
class Drives:
    """A log's drives: gear ratios (or a full matrix R, q_m = R q), couplings, torque constants."""

    def __new__(
        cls, gear_ratios: Optional[Sequence[float]] = None, *,
        matrix: Optional[Sequence[Sequence[float]]] = None,
        couplings: Sequence[Tuple[int, int, float]] = ...,
        torque_constants: Optional[Sequence[float]] = None,
        positions: Literal["motor", "joint"] = "motor",
    ) -> "Drives": ...
    @property
    def matrix(self) -> List[List[float]]: ...
    @property
    def torque_constants(self) -> Optional[List[float]]: ...
    @property
    def positions(self) -> str: ...
    @property
    def dof(self) -> int: ...

@final
class ClockReport:
    """What was done to an experiment's clock when it was built."""

    @property
    def resampled(self) -> bool: ...
    @property
    def samples_in(self) -> int: ...
    @property
    def samples_out(self) -> int: ...
    @property
    def mean_period(self) -> float: ...
    @property
    def median_period(self) -> float: ...
    @property
    def period(self) -> float: ...
    @property
    def largest_gap(self) -> float: ...
    @property
    def largest_gap_index(self) -> int: ...
    @property
    def largest_deviation(self) -> float: ...

@final
class Experiment:
    """An identification experiment: time (T,), q and optionally tau, qd, qdd (T, dof), made
    joint-side by ``drives`` and put on a uniform clock (``clock="resample"``, the default).
    Measured qd and qdd are used wherever given; missing ones are central differences."""

    def __new__(
        cls, time: _Array, q: _Array, tau: Optional[_Array] = None, qd: Optional[_Array] = None,
        qdd: Optional[_Array] = None, *, drives: Optional[Drives] = None,
        clock: Literal["resample", "as_logged"] = "resample", resample_period: Optional[float] = None,
        max_gap_periods: float = 5.0,
    ) -> "Experiment": ...
    @staticmethod
    def from_record(
        path: _RecordPath, *, accept_gaps: bool = False, drives: Optional[Drives] = None,
        clock: Optional[Literal["resample", "as_logged"]] = None, resample_period: Optional[float] = None,
        max_gap_periods: float = 5.0,
    ) -> "Experiment": ...
    @staticmethod
    def from_csv(
        path: _Path, q: Sequence[Union[str, int]], tau: Sequence[Union[str, int]] = ...,
        qd: Sequence[Union[str, int]] = ..., qdd: Sequence[Union[str, int]] = ...,
        time: Optional[Union[str, int]] = None, sample_period: Optional[float] = None, *,
        header: bool = True, drives: Optional[Drives] = None,
        clock: Literal["resample", "as_logged"] = "resample", resample_period: Optional[float] = None,
        max_gap_periods: float = 5.0,
    ) -> "Experiment": ...
    def slice(self, start: int, stop: int) -> "Experiment": ...
    @property
    def dof(self) -> int: ...
    @property
    def clock(self) -> ClockReport: ...
    @property
    def time(self) -> _F64: ...
    @property
    def q(self) -> _F64: ...
    @property
    def qd(self) -> Optional[_F64]: ...
    @property
    def qdd(self) -> Optional[_F64]: ...
    @property
    def tau(self) -> Optional[_F64]: ...
    def __len__(self) -> int: ...

@final
class Estimate:
    """A least-squares estimate of the base parameters."""

    @property
    def values(self) -> _F64: ...
    @property
    def standard_deviation(self) -> _F64: ...
    @property
    def relative_std_percent(self) -> _F64: ...
    @property
    def full_vector(self) -> _F64: ...
    @property
    def joint_weights(self) -> _F64: ...
    @property
    def joint_residual_rms(self) -> _F64: ...
    @property
    def relative_residual(self) -> float: ...
    @property
    def condition_number(self) -> float: ...
    @property
    def kind(self) -> str: ...

@final
class ConsistentEstimate:
    """A physically consistent estimate: ``model`` is ready for the controllers."""

    @property
    def model(self) -> Model: ...
    @property
    def parameters(self) -> _F64: ...
    @property
    def not_in_model(self) -> List[str]: ...
    @property
    def smallest_pseudo_inertia_eigenvalue(self) -> _F64: ...
    @property
    def relative_residual(self) -> float: ...
    @property
    def unconstrained_relative_residual(self) -> float: ...
    @property
    def status(self) -> str: ...
    @property
    def newton_steps(self) -> int: ...
    @property
    def relative_gap(self) -> float: ...

@final
class IdentifyWarning:
    """A named warning on an ``Identification`` or ``PredictionErrors``.

    ``code`` is stable: ``"ill_conditioned"``, ``"few_samples_per_parameter"``, ``"poor_fit"``,
    ``"joint_torque_zero"``, ``"joint_torque_constant"``, ``"joint_without_equations"``
    (identification); ``"validation_error_high"``, ``"validation_torque_zero"``,
    ``"validation_joint_without_equations"`` (validation).
    """

    @property
    def code(self) -> str: ...
    @property
    def joint(self) -> Optional[int]:
        """The 0-based joint it concerns, or ``None``."""
    @property
    def value(self) -> float:
        """The number found (NaN where there is none)."""
    @property
    def limit(self) -> float:
        """The limit it crossed (NaN where there is none)."""
    @property
    def message(self) -> str: ...

@final
class PredictionErrors:
    """Torque prediction errors on an experiment. A relative error against an all-zero
    torque is NaN (undefined), with a ``"validation_torque_zero"`` warning."""

    @property
    def joint_rms(self) -> _F64: ...
    @property
    def joint_relative(self) -> _F64: ...
    @property
    def global_relative(self) -> float: ...
    @property
    def warnings(self) -> List[IdentifyWarning]: ...

@final
class Identification:
    """Base parameters, OLS and WLS of one experiment."""

    @property
    def rank(self) -> int: ...
    @property
    def expressions(self) -> List[str]: ...
    @property
    def parameter_names(self) -> List[str]: ...
    @property
    def independent(self) -> List[int]: ...
    @property
    def dependent(self) -> List[int]: ...
    @property
    def unexcited(self) -> List[int]: ...
    @property
    def rows(self) -> int: ...
    @property
    def ols(self) -> Estimate: ...
    @property
    def wls(self) -> Optional[Estimate]: ...
    @property
    def warnings(self) -> List[IdentifyWarning]:
        """Named warnings about the data or the estimate; empty when nothing is doubtful."""
    @property
    def limits(self) -> Dict[str, float]:
        """``max_condition``, ``min_rows_per_parameter``, ``max_relative_residual``,
        ``max_validation_error``: the limits behind the warnings."""
    def compressed(self) -> Tuple[_F64, _F64]: ...
    def consistent(
        self,
        prior: Optional[Model] = None,
        *,
        prior_weight: float = 1e-6,
        relative_gap: float = 1e-6,
        max_newton_steps: int = 100,
    ) -> ConsistentEstimate: ...
    def model(self, estimate: _Parameters = None, prior: Optional[Model] = None) -> Model: ...
    def validate(
        self, experiments: Union[Experiment, Sequence[Experiment]], parameters: _Parameters = None, *,
        max_relative_error: Optional[float] = None,
    ) -> PredictionErrors:
        """Against the measured torque at every held-out sample (one experiment or several,
        pooled): the position filter (and its border) only, no decimation, no row removal.
        ``max_relative_error`` (default: ``limits["max_validation_error"]``, 1.0): a global
        relative error above it carries the warning ``"validation_error_high"``."""
    def validate_processed(
        self, experiments: Union[Experiment, Sequence[Experiment]], parameters: _Parameters = None, *,
        max_relative_error: Optional[float] = None,
    ) -> PredictionErrors:
        """As ``validate``, on equations processed exactly like the training ones (decimation
        and velocity-threshold row removal included)."""
    def predict(self, experiment: Experiment, parameters: _Parameters = None) -> List[Tuple[_F64, _F64]]: ...

@final
class ExcitationDesign:
    """An excitation trajectory (eq. 10, corrected) and its condition numbers."""

    @property
    def fundamental(self) -> float: ...
    @property
    def a(self) -> _F64: ...
    @property
    def b(self) -> _F64: ...
    @property
    def offset(self) -> _F64: ...
    @property
    def condition(self) -> float: ...
    @property
    def normalised_condition(self) -> float: ...
    @property
    def start_condition(self) -> Tuple[float, float]: ...
    @property
    def history(self) -> Dict[str, Any]: ...
    @property
    def fine_grid_violation(self) -> float: ...
    @property
    def seconds(self) -> float: ...
    @property
    def period(self) -> float: ...
    def reference(self) -> FourierTrajectory: ...

def identify(
    model: Model, experiment: Union[Experiment, Sequence[Experiment]], *, position_filter: Optional[Tuple[int, float]] = None,
    border: int = 0, decimation: int = 1, decimation_filter_order: int = 8,
    velocity_threshold: Optional[Sequence[float]] = None, rank_tolerance: Optional[float] = None,
    torque_offsets: bool = False, check_excitation: bool = True,
    max_condition: Optional[float] = None, min_rows_per_parameter: Optional[float] = None,
    max_relative_residual: Optional[float] = None, max_validation_error: Optional[float] = None,
) -> Identification:
    """Several experiments (a list) are each processed on their own and their equations
    stacked. Measured ``qd``/``qdd`` are used wherever given (filtered like ``q`` with a
    position filter). Raises ``IdentifyError`` for torques all zero or all constant, or fewer equations than
    base parameters; ``MemoryError`` (with the size) when the experiment does not fit in memory.
    The limits (``None``: defaults 1e7, 20, 0.5, 1.0; ``inf`` switches one off) set when
    ``Identification.warnings`` flags the result."""
def design_excitation(
    model: Model, *, fundamental: float = 0.5, harmonics: int = 5,
    limits: Union[Literal["paper", "model"], Dict[str, _Array], None] = None, grid_points: int = 100,
    margin: float = 0.01, max_iterations: int = 150, step_bound: float = 10.0,
    objective: Literal["raw", "normalised", "normalized"] = "raw", seed: int = 0, verbose: bool = False,
) -> ExcitationDesign:
    """``fundamental`` in [1e-4, 1e4] rad/s, ``2 <= harmonics <= MAX_HARMONICS``,
    ``grid_points >= 4 * harmonics``, ``0 <= margin < 0.5``, ``step_bound`` finite and positive;
    a design whose condition number is not finite raises ``IdentifyError``."""
def physical_consistency(
    model: Model, configurations: int = 1000, seed: int = 0, tolerance: float = 1e-9
) -> Dict[str, Any]: ...
def excitation_limits(
    model: Model, limits: Union[Literal["paper", "model"], Dict[str, _Array], None] = None
) -> Dict[str, _F64]: ...

@final
class ServoLoop:
    """One closed-loop run on a MuJoCo plant in native code (built by zerog.bench.native_loop)."""

    def __new__(
        cls,
        model: Any,
        data: Any,
        library: str,
        mujoco_version: int,
        qpos_index: Sequence[int],
        timestep: float,
        samples: int,
        torque_limit: _Array,
        quantum: float,
        keep: float,
        gain: float,
        q_measured: _Array,
        q_previous: _Array,
        qd_measured: _Array,
        queue: _Array,
        head: int,
        noise: Optional[_Array],
        watched_warnings: Sequence[int],
    ) -> "ServoLoop": ...
    def run(self, controller: Controller, steps: int, release_gil: bool = True) -> int: ...
    @property
    def done(self) -> int: ...
    @property
    def finished(self) -> bool: ...
    @property
    def stopped(self) -> Optional[str]: ...
    def plant_state(self) -> Tuple[List[float], List[float], List[float], List[List[float]], int]: ...
    def record(self) -> Dict[str, Any]: ...
    @property
    def dof(self) -> int: ...
    @property
    def samples(self) -> int: ...

def mj_step_controls(
    model: Any, data: Any, library: str, mujoco_version: int, controls: _Array, watched_warnings: Sequence[int]
) -> int: ...
