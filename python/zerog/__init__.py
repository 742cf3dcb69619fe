"""zerog: identify a serial arm's dynamics, design and compare its joint controllers, ship
them to firmware.

``zerog bench`` (or ``python -m zerog.bench``) runs the whole workflow on a MuJoCo plant;
:mod:`zerog.mujoco` is that plant.

The numerical core is Rust (``zerog._native``); this package re-exports it with type stubs.
Arrays are float64 numpy arrays of shape ``(dof,)`` for one state or ``(T, dof)`` for a batch
of ``T`` states (computed without the GIL). Errors: ``TypeError`` for a wrong type or dtype,
``ValueError`` (or a zerog subclass of it) for a wrong shape or value, ``FileNotFoundError``
for a missing file.
"""

from . import _native
from ._native import (
    DEFAULT_ROBOT_URDF,
    MAX_DOF,
    MAX_HARMONICS,
    PARAMETER_NAMES,
    CascadedPdPlus,
    ComputedTorque,
    ConfigError,
    Controller,
    ConsistentEstimate,
    DynamicsError,
    Estimate,
    ExcitationDesign,
    Experiment,
    FourierTrajectory,
    Hold,
    Identification,
    IdentifyError,
    InternalError,
    Model,
    ModelError,
    PdPlus,
    PredictionErrors,
    QuinticMove,
    RecordError,
    Reference,
    Status,
    UrdfError,
    VariableStructure,
    design_excitation,
    excitation_limits,
    identify,
    physical_consistency,
    urdf_sha256,
)
from .records import (
    FORMAT,
    CommandLog,
    JointStateLog,
    Record,
    RecordWriter,
    ReferenceLog,
    RunMetadata,
    StatusLog,
    read_csv,
    read_record,
    write_csv,
    write_record,
)

__version__: str = _native.__version__

__all__ = [
    "DEFAULT_ROBOT_URDF",
    "FORMAT",
    "MAX_DOF",
    "MAX_HARMONICS",
    "PARAMETER_NAMES",
    "CascadedPdPlus",
    "CommandLog",
    "ComputedTorque",
    "ConfigError",
    "ConsistentEstimate",
    "Controller",
    "DynamicsError",
    "Estimate",
    "ExcitationDesign",
    "Experiment",
    "FourierTrajectory",
    "Hold",
    "Identification",
    "IdentifyError",
    "InternalError",
    "JointStateLog",
    "Model",
    "ModelError",
    "PdPlus",
    "PredictionErrors",
    "QuinticMove",
    "Record",
    "RecordError",
    "RecordWriter",
    "Reference",
    "ReferenceLog",
    "RunMetadata",
    "Status",
    "StatusLog",
    "UrdfError",
    "VariableStructure",
    "__version__",
    "design_excitation",
    "excitation_limits",
    "identify",
    "physical_consistency",
    "read_csv",
    "read_record",
    "urdf_sha256",
    "write_csv",
    "write_record",
]
