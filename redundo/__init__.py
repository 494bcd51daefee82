"""redundo: statically stable legged locomotion with heavy, redundant legs.

The names most users need are importable from here; each lives in the module of its
concept (see the README's module table).
"""

__version__ = "0.1.0"

from .controller import Controller, ControlStep  # noqa: E402
from .errors import (  # noqa: E402
    InputError,
    RedundoError,
    RunLogError,
    ScenarioError,
    SolverError,
    SpecError,
    URDFError,
)
from .law import LawParameters, RedundancyLaw, StepResult, StepStatus, Target  # noqa: E402
from .objective import Objective, PenaltyValue, default_objective  # noqa: E402
from .robot import Robot, load_robot  # noqa: E402
from .stance import stance  # noqa: E402
from .state import KinematicState, compute_state  # noqa: E402
from .support import Interval, SupportRegion, support_from_feet  # noqa: E402

__all__ = [
    "__version__", "RedundoError", "InputError", "URDFError", "SpecError", "SolverError",
    "RunLogError", "ScenarioError", "LawParameters", "RedundancyLaw", "StepResult", "StepStatus",
    "Target", "Objective", "PenaltyValue", "default_objective", "Robot", "load_robot", "stance",
    "KinematicState", "compute_state", "Interval", "SupportRegion", "support_from_feet", "Controller",
    "ControlStep",
]
