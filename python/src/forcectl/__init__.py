"""forcectl: force control for robots that only take position or velocity commands.

The Python face of the Rust crates: the core's blocks (force laws, filters,
stiffness estimation and adaptive gain), the composed controller tick and
the task-phase machine, the simulator's plants (Pérez-Ubeda et al.'s elastic-joint UR3 among them), scenarios
(Nemec & Zlajpah's fixed against adaptive gain, Pérez-Ubeda et al.'s experiments in :mod:`forcectl.ur3`),
design tools and metrics, batched parameter sweeps, and the MCAP run logs.
Every computation is the Rust one; this package converts data and draws.

Units: forces in N, positions in rad (a joint) or m, times in s, gains in
the units of the law's output per newton (rad/N for Nemec & Zlajpah's joint).
"""

from . import interop, log, plot, ur3, sim
from ._forcectl import (
    AdaptiveGain,
    ConfigError,
    DesignError,
    ElasticArm,
    ForcectlError,
    ForceController,
    IdentifyError,
    ForceLoop,
    IncrementalPi,
    JointPlant,
    LogError,
    LogWriter,
    LowPass,
    ModelError,
    OuterLaw,
    PhaseMachine,
    SeriesError,
    SplitJoint,
    StateVariableFilter,
    StiffnessEstimator,
    TfPlant,
    __version__,
    contact_losses,
    joint_loop_plant,
    load_joint_params,
    riko106_joint_params,
)
from ._frame import Frame, Runs
from ._identify import IdentifiedModel, identify, read_model
from .interop import closed_loop, open_loop, to_transfer_function
from .log import Log, read_log
from .sim import AdaptiveRun, StepResponse, StiffnessChange, step_metrics, step_response, stiffness_change
from .sweep import SweepResult, sweep

__all__ = [
    "AdaptiveGain",
    "AdaptiveRun",
    "ConfigError",
    "DesignError",
    "ElasticArm",
    "ForceController",
    "ForceLoop",
    "ForcectlError",
    "Frame",
    "IdentifiedModel",
    "IdentifyError",
    "IncrementalPi",
    "JointPlant",
    "Log",
    "LogError",
    "LogWriter",
    "LowPass",
    "ModelError",
    "OuterLaw",
    "PhaseMachine",
    "Runs",
    "SeriesError",
    "SplitJoint",
    "StateVariableFilter",
    "StepResponse",
    "StiffnessChange",
    "StiffnessEstimator",
    "SweepResult",
    "TfPlant",
    "__version__",
    "closed_loop",
    "contact_losses",
    "identify",
    "interop",
    "joint_loop_plant",
    "load_joint_params",
    "log",
    "read_model",
    "open_loop",
    "plot",
    "read_log",
    "riko106_joint_params",
    "ur3",
    "sim",
    "step_metrics",
    "step_response",
    "stiffness_change",
    "sweep",
    "to_transfer_function",
]
