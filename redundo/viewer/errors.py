"""The viewer's error: a :class:`redundo.errors.RedundoError`, so the command reports it."""

from __future__ import annotations

from ..errors import RedundoError

__all__ = ["ViewerError"]


class ViewerError(RedundoError):
    """The viewer cannot show what was asked: a mesh file is missing, a port is in use,
    a run log does not fit the robot, the meshcat server does not answer, ..."""
