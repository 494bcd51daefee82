"""One exception hierarchy for everything redundo raises on purpose.

Every message names the bad value and says what would be valid, so that a user who
swapped a URDF or mistyped an option can fix it without reading the code.
"""

from __future__ import annotations


class RedundoError(Exception):
    """Base of every error redundo raises on purpose."""


class InputError(RedundoError, ValueError):
    """A value given through the API or the command line is out of its domain."""


class URDFError(RedundoError):
    """A URDF file is missing, unreadable or describes an unusable robot."""


class SpecError(RedundoError):
    """A robot spec file is missing, malformed, or disagrees with its URDF."""


class SolverError(RedundoError):
    """A solver could not produce a usable answer (its status is in the message)."""


class RunLogError(RedundoError):
    """A run log is of another format version, truncated or malformed."""


class ScenarioError(RedundoError):
    """A scenario cannot be run as asked (unknown name, unreachable posture, ...)."""
