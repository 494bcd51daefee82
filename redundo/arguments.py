"""Command-line helpers shared by every ``redundo`` subcommand: argument types and output
paths checked before the work starts (so that no run is done for nothing)."""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from .errors import InputError

__all__ = ["positive_int", "check_output"]


def positive_int(text: str) -> int:
    """argparse type: an integer >= 1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"{value} must be >= 1")
    return value


def check_output(path: Path | None, what: str, suffixes: tuple[str, ...] | None = None) -> None:
    """Refuse an output path before the work: a folder, an unknown suffix, an unwritable place."""
    if path is None:
        return
    if path.is_dir():
        raise InputError(f"{what} {str(path)!r} is a folder; give a file path")
    if suffixes is not None and path.suffix.lower().lstrip(".") not in suffixes:
        raise InputError(f"{what} {str(path)!r}: unknown suffix {path.suffix!r}; valid: "
                         + ", ".join("." + s for s in suffixes))
    existing = path.parent if str(path.parent) else Path(".")
    while not existing.exists():
        existing = existing.parent
    if not existing.is_dir() or not os.access(existing, os.W_OK):
        raise InputError(f"{what} {str(path)!r}: cannot write into {str(existing)!r}")
