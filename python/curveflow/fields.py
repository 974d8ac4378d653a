"""Fields sampled on regular grids, usable as driving forces."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

__all__ = ["ScalarField", "VectorField"]


@dataclass(frozen=True, eq=False)
class ScalarField:
    """A scalar field ``f(x, y)`` on a regular grid, read at the nodes by bilinear interpolation.

    ``values`` has shape ``(len(y), len(x))`` (row ``j`` is the grid line ``y[j]``, as an
    image). The grid lines must be equally spaced and the field must cover the curve.
    """

    x: npt.NDArray[np.float64] = field(repr=False)
    y: npt.NDArray[np.float64] = field(repr=False)
    values: npt.NDArray[np.float64] = field(repr=False)

    def __init__(self, values: npt.ArrayLike, x: npt.ArrayLike, y: npt.ArrayLike) -> None:
        object.__setattr__(self, "values", np.ascontiguousarray(values, dtype=np.float64))
        object.__setattr__(self, "x", np.ascontiguousarray(x, dtype=np.float64))
        object.__setattr__(self, "y", np.ascontiguousarray(y, dtype=np.float64))

    def _core_spec(self) -> tuple[object, ...]:
        return ("scalar", self.x, self.y, self.values)

    def __repr__(self) -> str:
        return f"ScalarField({self.values.shape[0]}x{self.values.shape[1]} grid)"


@dataclass(frozen=True, eq=False)
class VectorField:
    """A vector field ``(u, v)`` on a regular grid; it drives the curve with its outer normal
    component ``f = (u, v)·n``. ``u`` and ``v`` have shape ``(len(y), len(x))``."""

    u: npt.NDArray[np.float64] = field(repr=False)
    v: npt.NDArray[np.float64] = field(repr=False)
    x: npt.NDArray[np.float64] = field(repr=False)
    y: npt.NDArray[np.float64] = field(repr=False)

    def __init__(self, u: npt.ArrayLike, v: npt.ArrayLike, x: npt.ArrayLike, y: npt.ArrayLike) -> None:
        for name, a in (("u", u), ("v", v), ("x", x), ("y", y)):
            object.__setattr__(self, name, np.ascontiguousarray(a, dtype=np.float64))

    def _core_spec(self) -> tuple[object, ...]:
        return ("vector", self.x, self.y, self.u, self.v)

    def __repr__(self) -> str:
        return f"VectorField({self.u.shape[0]}x{self.u.shape[1]} grid)"
