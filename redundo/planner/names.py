"""The planner's choices by name, as the command line offers them, without loading the planner
(its modules load the compiled law, and with it numba: building ``redundo``'s parser must not)."""

from __future__ import annotations

__all__ = ["METHODS", "ADJOINT_NAMES", "INITS", "PLANNABLE", "DEFAULT_TRACKING_WEIGHT"]

METHODS = ("gradient", "lbfgs")
"""The optimisers (:mod:`redundo.planner.solvers`)."""

ADJOINT_NAMES = ("exact", "paper")
"""The backward passes (:data:`redundo.planner.adjoint.ADJOINTS`)."""

INITS = ("online", "zero")
"""A plan's first controls (:mod:`redundo.planner.plan`)."""

PLANNABLE = ("climb-step", "walk", "disturbance", "crawl")
"""The scenarios a plan can be made of (:mod:`redundo.planner.setup`)."""

DEFAULT_TRACKING_WEIGHT = 100.0
"""rho: comparable to the curvature of the CoM penalty mid-support (3 / h^2 x |dx_G/dq|^2)."""
