"""Names of a package loaded when first read (PEP 562's module ``__getattr__``).

A package lists ``{name: submodule}`` and gets the two functions its ``__getattr__`` and
``__dir__`` are: importing the package (or one of its light submodules, such as a command's
parser) then loads none of the heavy ones (Pinocchio, numba) until a name is read.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping, Sequence
from typing import Any

__all__ = ["lazy_exports"]


def lazy_exports(package: str, exports: Mapping[str, str],
                 names: Sequence[str]) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """(``__getattr__``, ``__dir__``) of *package*: *exports* maps each name to the submodule
    (relative to *package*) that defines it; *names* is the package's ``__all__``."""
    module = importlib.import_module(package)

    def getattr_(name: str) -> Any:
        where = exports.get(name)
        if where is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(f".{where}", package), name)
        setattr(module, name, value)
        return value

    def dir_() -> list[str]:
        return sorted(names)

    return getattr_, dir_
