"""The Chan–Vese region force, as a driving force of :class:`curveflow.CurvatureFlow`."""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from curveflow import _core
from curveflow._checks import read_only
from curveflow.errors import InvalidParameterError
from curveflow.forces import ForceTerm
from curveflow.segmentation.frame import FloatArray, PixelFrame
from curveflow.segmentation.region_statistics import core_image, core_nodes

POLARITIES = ("auto", "bright", "dark")
"""What the inside of a contour is: ``"auto"`` whatever the initial contour encloses,
``"bright"`` the brighter of the two regions, ``"dark"`` the darker."""


class ChanVeseForce(ForceTerm):
    """``f = speed · clip((λ2 (I − c_out)² − λ1 (I − c_in)²) / (c_in − c_out)², −1, 1)``.

    ``λ2 (I − c_out)² − λ1 (I − c_in)²`` is the region term of the Chan–Vese functional's
    gradient flow (Chan & Vese 2001): positive (the curve expands) where a pixel is closer to
    the inside mean ``c_in`` than to the outside mean ``c_out``. Divided by ``(c_in − c_out)²``
    it is +1 at ``I = c_in`` and −1 at ``I = c_out`` whatever the contrast, so ``speed`` is a
    speed in pixels per unit time and the time step a distance; the clip bounds the pixels
    beyond the two means.

    The force lives in the core (``crates/curveflow/src/chan_vese.rs``), which evaluates it
    without Python: ``I`` is the image read at the nodes by bilinear interpolation, and the
    means are those of the whole region, every curve of it, taken once before every step of
    a run (Green's theorem over all the curves, :class:`RegionStatistics`) and read by every
    curve's evaluation in that step. One curve is the region of one curve, by the same path.
    With ``polarity="bright"`` (``"dark"``) ``c_in`` is the larger (smaller) of the two means
    whichever side it was measured on: the inside is the bright (dark) region by construction.

    Outside the image the force falls linearly from its value on the border to ``−speed`` at
    ``border`` pixels out, so a contour pressed against the border by an object that touches
    it settles just outside, where the two balance; the ramp is monotone for time steps below
    ``border / (2 speed)``.

    Calling it, ``force(x, y)``, gives its values at the nodes of one curve with the means
    last observed (those of that curve where none were). It pickles (a sweep's flows go to
    other processes) without its means, which a run takes before its first step.
    """

    def __init__(
        self,
        frame: PixelFrame,
        upright: FloatArray,
        *,
        speed: float,
        lambda1: float = 1.0,
        lambda2: float = 1.0,
        polarity: str = "auto",
        border: float = 4.0,
    ) -> None:
        if polarity not in POLARITIES:
            raise InvalidParameterError(
                f"unknown polarity {polarity!r}: choose one of {', '.join(map(repr, POLARITIES))}"
            )
        self._frame = frame
        # Kept for pickling, a copy: the caller's array may change after.
        self._upright = read_only(core_image(frame, upright).copy())
        self._core = _core.ChanVeseForce(
            self._upright,
            speed=float(speed),
            lambda1=float(lambda1),
            lambda2=float(lambda2),
            polarity=polarity,
            border=float(border),
        )
        self._parameters = (float(speed), float(lambda1), float(lambda2), polarity, float(border))

    @property
    def speed(self) -> float:
        return self._parameters[0]

    @property
    def lambda1(self) -> float:
        return self._parameters[1]

    @property
    def lambda2(self) -> float:
        return self._parameters[2]

    @property
    def polarity(self) -> str:
        return self._parameters[3]

    @property
    def border(self) -> float:
        return self._parameters[4]

    @property
    def means(self) -> tuple[float, float] | None:
        """``(c_in, c_out)`` of the region last observed, ordered by the polarity (``None``
        before the first observation)."""
        return self._core.means

    def observe_region(self, time: float, x: FloatArray, y: FloatArray, nodes: npt.ArrayLike) -> None:
        """Takes the means of the region whose curves' nodes follow one another in ``(x, y)``,
        ``nodes[k]`` of curve ``k`` (outer curves counter-clockwise, holes clockwise), as a run
        does before every step, for the evaluations until the next observation."""
        self._core.observe_region(*core_nodes(x, y), [int(n) for n in np.asarray(nodes).ravel()])

    def __call__(self, x: FloatArray, y: FloatArray) -> FloatArray:
        values: FloatArray = self._core(*core_nodes(x, y))
        return values

    def _core_spec(self) -> object:
        return ("chan-vese", self._core)

    def __reduce__(self) -> tuple[Any, ...]:
        return (_rebuilt, (self._frame, np.asarray(self._upright), *self._parameters))

    def __repr__(self) -> str:
        return (
            f"ChanVeseForce(speed={self.speed:g}, lambda1={self.lambda1:g}, lambda2={self.lambda2:g}, "
            f"polarity={self.polarity!r})"
        )


def _rebuilt(
    frame: PixelFrame,
    upright: FloatArray,
    speed: float,
    lambda1: float,
    lambda2: float,
    polarity: str,
    border: float,
) -> ChanVeseForce:
    """A pickled :class:`ChanVeseForce` made again."""
    return ChanVeseForce(
        frame, upright, speed=speed, lambda1=lambda1, lambda2=lambda2, polarity=polarity, border=border
    )
