"""Lazy exports of a package: public names resolved from their modules on first access.

One mechanism for :mod:`robustyaw` and :mod:`robustyaw.timevarying`, whose heavy
dependencies (cvxpy, shapely, matplotlib) should load only when a name that needs them is
used.
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable, Mapping, Sequence
from typing import Any


def lazy_exports(package: str, names: Mapping[str, str], public: Sequence[str]
                 ) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """The module-level ``__getattr__`` and ``__dir__`` of ``package``.

    Parameters
    ----------
    package : str
        The package's ``__name__``.
    names : mapping
        Public name -> module that defines it (imported on first access, then cached in
        the package's namespace).
    public : sequence of str
        The package's ``__all__`` (what ``dir()`` lists).
    """

    def __getattr__(name: str) -> Any:
        if name in names:
            value = getattr(importlib.import_module(names[name]), name)
            setattr(sys.modules[package], name, value)
            return value
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def __dir__() -> list[str]:
        return sorted(public)

    return __getattr__, __dir__
