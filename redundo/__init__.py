"""redundo: statically stable legged locomotion with heavy, redundant legs.

The names most users need are importable from here; each lives in the module of its
concept (``redundo.model``, ``redundo.objective``, ``redundo.law``, ``redundo.io``, ...).
They are loaded on first use, so that ``import redundo`` (and every command that needs
only part of the package) loads neither Pinocchio nor numba until they are needed.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .lazy import lazy_exports

__version__ = "0.1.0"

_EXPORTS = {
    "RedundoError": "errors", "InputError": "errors", "URDFError": "errors", "SpecError": "errors",
    "SolverError": "errors", "RunLogError": "errors", "ScenarioError": "errors",
    "LawParameters": "law.parameters", "RedundancyLaw": "law.reference", "StepResult": "law.reference",
    "StepStatus": "law.parameters", "Target": "law.parameters",
    "Controller": "law.controller", "ControlStep": "law.controller",
    "Objective": "objective.objective", "PenaltyValue": "objective.objective",
    "default_objective": "objective.objective",
    "Interval": "objective.support", "SupportRegion": "objective.support",
    "support_from_feet": "objective.support",
    "Robot": "model.robot", "load_robot": "model.robot", "stance": "model.stance",
    "KinematicState": "model.state", "compute_state": "model.state",
}

__all__ = [
    "__version__", "RedundoError", "InputError", "URDFError", "SpecError", "SolverError",
    "RunLogError", "ScenarioError", "LawParameters", "RedundancyLaw", "StepResult", "StepStatus",
    "Target", "Controller", "ControlStep", "Objective", "PenaltyValue", "default_objective",
    "Interval", "SupportRegion", "support_from_feet", "Robot", "load_robot", "stance",
    "KinematicState", "compute_state",
]


__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, __all__)


if TYPE_CHECKING:  # for type checkers and IDEs: the same names, imported eagerly
    from .errors import (
        InputError,
        RedundoError,
        RunLogError,
        ScenarioError,
        SolverError,
        SpecError,
        URDFError,
    )
    from .law.controller import Controller, ControlStep
    from .law.parameters import LawParameters, StepStatus, Target
    from .law.reference import RedundancyLaw, StepResult
    from .model.robot import Robot, load_robot
    from .model.stance import stance
    from .model.state import KinematicState, compute_state
    from .objective.objective import Objective, PenaltyValue, default_objective
    from .objective.support import Interval, SupportRegion, support_from_feet
