"""Imports of the optional libraries, each behind a message that says what to install."""

from __future__ import annotations

import importlib
from types import ModuleType

from curveflow.errors import CurveflowError

__all__ = ["MissingDependencyError", "require"]


class MissingDependencyError(CurveflowError, ImportError):
    """An optional library that the requested feature needs is not installed."""


def require(module: str, *, extra: str, purpose: str) -> ModuleType:
    """Imports ``module`` or raises :class:`MissingDependencyError` naming the extra to install.

    >>> require("json", extra="io", purpose="reading JSON").__name__
    'json'
    >>> require("no_such_module_xyz", extra="io", purpose="reading XYZ")
    Traceback (most recent call last):
    ...
    curveflow._optional.MissingDependencyError: reading XYZ needs ... pip install "curveflow[io]"
    """
    try:
        return importlib.import_module(module)
    except ImportError as err:
        raise MissingDependencyError(
            f"{purpose} needs the package {module.split('.')[0]}, which is not installed: "
            f'pip install "curveflow[{extra}]"'
        ) from err
