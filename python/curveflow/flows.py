"""Flows: the normal velocity β that moves the curve."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from curveflow._checks import count, finite, positive
from curveflow.errors import InvalidParameterError
from curveflow.fields import ScalarField, VectorField

__all__ = ["CurvatureFlow", "Flow", "Force", "SurfaceDiffusion", "describe"]

Force = (
    float
    | Callable[[npt.NDArray[np.float64], npt.NDArray[np.float64]], npt.ArrayLike]
    | ScalarField
    | VectorField
)


@dataclass(frozen=True)
class CurvatureFlow:
    """Curve shortening with a driving force: ``β = −εk + f`` along the outer normal.

    ``force`` is a number, a callable ``f(x, y)`` called with all node coordinates at once
    (NumPy arrays in, an array of one value per node out), a :class:`~curveflow.ScalarField`
    or a :class:`~curveflow.VectorField` (its outer normal component). ``f > 0`` expands.

    >>> CurvatureFlow(eps=1.0, force=10.0)
    CurvatureFlow(eps=1.0, force=10.0)
    """

    eps: float = 1.0
    force: Force = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "eps", positive("eps", self.eps, allow_zero=True))
        f = self.force
        if not (isinstance(f, (ScalarField, VectorField)) or callable(f)):
            object.__setattr__(self, "force", finite("force", f))

    def _core_force(self) -> object:
        f = self.force
        if isinstance(f, (ScalarField, VectorField)):
            return f._core_spec()
        return f

    def __repr__(self) -> str:
        f = self.force
        shown = (
            repr(f)
            if isinstance(f, (int, float, ScalarField, VectorField))
            else getattr(f, "__name__", "callable")
        )
        return f"CurvatureFlow(eps={self.eps!r}, force={shown})"


GAUSS_SEIDEL_SOLVERS = ("direct", "gauss-seidel")


@dataclass(frozen=True)
class SurfaceDiffusion:
    """Surface diffusion of curves: ``β = −∂s²k``, the area-preserving fourth-order flow.

    Discretised by the flowing-finite-volume scheme of Mikula & Ševčovič (2005): each step
    solves a cyclic tridiagonal system for ``η = ln g`` (with locally diffusive
    redistribution) and cyclic pentadiagonal systems for the curvature, the tangent angle
    and the position. ``solver="direct"`` (the default) solves them exactly by banded
    elimination; ``solver="gauss-seidel"`` uses the paper's iteration, stopped once a sweep
    changes no unknown by more than ``tol`` (at most ``max_sweeps`` sweeps a system).

    ``evolve(..., scheme="structure-preserving")`` runs the flow by parametric finite elements instead,
    which keep the enclosed area to round-off and never lengthen the curve, at any ``dt``; they move
    their nodes by themselves and refuse ``solver="gauss-seidel"`` and any redistribution.

    >>> SurfaceDiffusion()
    SurfaceDiffusion(solver='direct', tol=1e-10, max_sweeps=100000)
    """

    solver: str = "direct"
    tol: float = 1e-10
    max_sweeps: int = 100_000

    def __post_init__(self) -> None:
        if self.solver not in GAUSS_SEIDEL_SOLVERS:
            raise InvalidParameterError(
                f"unknown solver {self.solver!r}: choose one of {', '.join(map(repr, GAUSS_SEIDEL_SOLVERS))}"
            )
        object.__setattr__(self, "tol", positive("tol", self.tol))
        # The core counts sweeps in 32 bits; no run needs more.
        object.__setattr__(self, "max_sweeps", count("max_sweeps", self.max_sweeps, maximum=2**32 - 1))

    def _core_gauss_seidel(self) -> tuple[float, int] | None:
        return (self.tol, self.max_sweeps) if self.solver == "gauss-seidel" else None


Flow = CurvatureFlow | SurfaceDiffusion


def describe(flow: object) -> str:
    """``flow`` in a title or a summary, with only the settings that apply: ``tol`` and
    ``max_sweeps`` of a :class:`SurfaceDiffusion` are its Gauss–Seidel iteration's, which the
    direct solve does not have. Any other flow is its text (a flow read back from a file is text).

    >>> describe(SurfaceDiffusion())
    "SurfaceDiffusion(solver='direct')"
    >>> describe(SurfaceDiffusion("gauss-seidel", tol=1e-9))
    "SurfaceDiffusion(solver='gauss-seidel', tol=1e-09, max_sweeps=100000)"
    """
    if isinstance(flow, SurfaceDiffusion) and flow.solver == "direct":
        return f"SurfaceDiffusion(solver={flow.solver!r})"
    return str(flow)
