"""The planner's errors: children of :class:`redundo.errors.RedundoError`."""

from __future__ import annotations

from ..errors import InputError, RedundoError

__all__ = ["PlanError", "PlanFileError"]


class PlanError(RedundoError):
    """A plan cannot be computed or tracked as asked (unsupported robot, bad controls, ...)."""


class PlanFileError(PlanError, InputError):
    """A plan file is of another format, truncated, malformed, or made for another robot or
    trajectory than the one it is used with."""
