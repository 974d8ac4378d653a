"""Tangential velocity α: how nodes slide along the curve without changing its shape."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from curveflow._checks import positive, read_only, real, real_array, refuse_masked, value_hash
from curveflow.errors import InvalidParameterError

__all__ = ["Redistribution", "TangentialVelocity"]


@dataclass(frozen=True, init=False)
class Redistribution:
    """The Mikula–Ševčovič tangential velocity, one concept for both papers.

    ``∂s α = ε1 (kβ − ⟨kβ⟩) + ω (L/g − 1) + ε2 ∂s² ln g`` with ``ω = κ1 + κ2 ⟨kβ⟩``
    (paper 2 (4.1)). ``Redistribution(omega=w)`` is paper 1's (1.3) with relaxation ``w``:
    ``eps1 = 1, kappa1 = w`` (``w = 0`` preserves relative local length, ``w > 0`` makes the
    spacing asymptotically uniform).

    ``max_speed`` (lengths per unit time; default none) bounds ``|α|``: the constant that makes
    its largest value least is taken off (a constant α slides every node alike, leaving the
    polygon as it is), then what still exceeds ``max_speed`` is clipped. The schemes take the
    tangential term implicitly, and nodes that slide many segments in a step are damped as by
    a curvature term of weight about ``α² Δt / 2``: along a long winding contour driven by a
    force of either sign the running sum of ``∂s α`` reaches 15–30 lengths per unit time, and
    that damping shrinks parts the force pushes out (docs/segmentation.md, "The tangential
    velocity's bound"). About one node spacing per step, ``spacing / dt``, keeps it of the
    order of the curvature term. For :class:`~curveflow.CurvatureFlow` runs only.

    >>> Redistribution(omega=10.0)
    Redistribution(eps1=1.0, kappa1=10.0, kappa2=0.0, eps2=0.0)
    >>> Redistribution(eps1=0.0, eps2=1.0).kappa1
    0.0
    """

    eps1: float
    kappa1: float
    kappa2: float
    eps2: float
    max_speed: float | None

    def __init__(
        self,
        omega: float | None = None,
        *,
        eps1: float = 1.0,
        kappa1: float | None = None,
        kappa2: float = 0.0,
        eps2: float = 0.0,
        max_speed: float | None = None,
    ) -> None:
        if omega is not None and kappa1 is not None:
            raise InvalidParameterError("give either omega or kappa1 (they are the same weight), not both")
        k1 = omega if omega is not None else (kappa1 if kappa1 is not None else 0.0)
        values = {"eps1": eps1, "kappa1": k1, "kappa2": kappa2, "eps2": eps2}
        for name, value in values.items():
            label = "omega" if name == "kappa1" and omega is not None else name
            object.__setattr__(self, name, positive(label, value, allow_zero=True))
        object.__setattr__(self, "max_speed", None if max_speed is None else positive("max_speed", max_speed))

    def __repr__(self) -> str:
        bound = "" if self.max_speed is None else f", max_speed={self.max_speed!r}"
        return (
            f"Redistribution(eps1={self.eps1!r}, kappa1={self.kappa1!r}, kappa2={self.kappa2!r}, "
            f"eps2={self.eps2!r}{bound})"
        )

    @property
    def weights(self) -> tuple[float, float, float, float]:
        """``(eps1, kappa1, kappa2, eps2)``."""
        return (self.eps1, self.kappa1, self.kappa2, self.eps2)


AlphaSpec = float | npt.ArrayLike | Callable[[npt.NDArray[np.float64]], npt.ArrayLike]


@dataclass(frozen=True, eq=False)
class TangentialVelocity:
    """A prescribed tangential velocity, fixed per node for the whole run.

    ``alpha`` is a number (the same at every node), an array of one value per node, or a
    function of each node's parameter angle ``2πi/n`` returning an array — as Tables
    4.8–4.11 of paper 1 use (``TangentialVelocity(np.sin)``). A function that raises gives an
    :class:`~curveflow.InvalidParameterError` whose ``__cause__`` is its exception.

    An array is copied and kept read-only; velocities of equal numbers or arrays (or of the same
    function) are equal, with equal hashes (as curves are).

    >>> TangentialVelocity(1.0).values(4).tolist()
    [1.0, 1.0, 1.0, 1.0]
    >>> TangentialVelocity([0.0, 1.0]) == TangentialVelocity(np.array([-0.0, 1.0]))
    True
    """

    alpha: AlphaSpec

    def __post_init__(self) -> None:
        spec = self.alpha
        if callable(spec):
            return
        try:
            scalar = np.ndim(spec) == 0
        except ValueError:  # a ragged list: real_array says so
            scalar = False
        if scalar:
            # Checked by `values`; a 0-d array as its number, which hashes.
            if isinstance(spec, np.ndarray):
                object.__setattr__(self, "alpha", spec.item())
            return
        refuse_masked("the tangential velocity", spec, InvalidParameterError)
        array = real_array("the tangential velocity", spec).copy()
        object.__setattr__(self, "alpha", read_only(array))

    def values(self, n: int) -> npt.NDArray[np.float64]:
        """α at each of ``n`` nodes."""
        spec = self.alpha
        if callable(spec):
            theta = 2.0 * np.pi * np.arange(n) / n
            try:
                given = spec(theta)
            except InvalidParameterError:
                raise  # already says what is wrong (an AlphaExpression of a run file)
            except Exception as err:
                name = getattr(spec, "__name__", type(spec).__name__)
                raise InvalidParameterError(
                    f"the tangential velocity function {name} raised {type(err).__name__}: {err}"
                ) from err
            refuse_masked("the tangential velocity", given, InvalidParameterError)
            out = real_array("the tangential velocity", given)
        elif isinstance(spec, np.ndarray):
            out = spec.copy()  # the caller's to change, not the velocity's
        else:
            out = np.full(n, real("alpha", spec))
        if out.shape != (n,):
            raise InvalidParameterError(
                f"the tangential velocity has shape {out.shape} for a curve of {n} nodes; "
                "give one value per node"
            )
        if not np.all(np.isfinite(out)):
            raise InvalidParameterError("the tangential velocity must be finite at every node")
        return np.ascontiguousarray(out)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, TangentialVelocity):
            return NotImplemented
        a, b = self.alpha, other.alpha
        if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
            return isinstance(a, np.ndarray) and isinstance(b, np.ndarray) and np.array_equal(a, b)
        return bool(a is b or a == b)

    def __hash__(self) -> int:
        a = self.alpha
        return value_hash(a) if isinstance(a, np.ndarray) else hash(a)

    def __reduce__(self) -> tuple[Any, ...]:
        # Through the constructor: an array comes back read-only.
        a = self.alpha
        return (type(self), (np.asarray(a) if isinstance(a, np.ndarray) else a,))
