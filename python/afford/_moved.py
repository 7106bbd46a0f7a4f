"""Public names that moved to another module keep working from their old one for a release, with
a DeprecationWarning naming the new home (a module's ``__getattr__``)."""

from __future__ import annotations

import importlib
import warnings
from collections.abc import Callable, Mapping
from typing import Any


def moved(old: str, homes: Mapping[str, str]) -> Callable[[str], Any]:
    """The ``__getattr__`` of module ``old`` whose names ``homes`` maps to the modules they moved to
    (``"module"``), or to a module and a new name there (``"module:name"``)."""

    def __getattr__(name: str) -> Any:
        home = homes.get(name)
        if home is None:
            raise AttributeError(f"module {old!r} has no attribute {name!r}")
        module, _, new = home.partition(":")
        warnings.warn(f"{old}.{name} has moved to {module}.{new or name}; the old name goes in the next release",
                      DeprecationWarning, stacklevel=2)
        return getattr(importlib.import_module(module), new or name)

    return __getattr__


def moved_module(old: str, new: str) -> None:
    """Makes the module being imported as ``old`` the module ``new`` itself (every name, the same
    objects), with a DeprecationWarning: the body of a moved module's old file."""
    import sys

    module = importlib.import_module(new)
    warnings.warn(f"{old} has moved to {new}; the old name goes in the next release", DeprecationWarning,
                  stacklevel=3)
    sys.modules[old] = module
