"""The Chan–Vese region force, as a driving force of :class:`curveflow.CurvatureFlow`."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from curveflow.segmentation.frame import Bilinear, FloatArray, PixelFrame
from curveflow.segmentation.region_statistics import RegionStatistics

POLARITIES = ("auto", "bright", "dark")
"""What the inside of a contour is: ``"auto"`` whatever the initial contour encloses,
``"bright"`` the brighter of the two regions, ``"dark"`` the darker."""


class ChanVeseForce:
    """``f = speed · clip((λ2 (I − c_out)² − λ1 (I − c_in)²) / (c_in − c_out)², −1, 1)``.

    ``λ2 (I − c_out)² − λ1 (I − c_in)²`` is the region term of the Chan–Vese functional's
    gradient flow (Chan & Vese 2001): positive (the curve expands) where a pixel is closer to
    the inside mean ``c_in`` than to the outside mean ``c_out``. Divided by ``(c_in − c_out)²``
    it is +1 at ``I = c_in`` and −1 at ``I = c_out`` whatever the contrast, so ``speed`` is a
    speed in pixels per unit time and the time step a distance; the clip bounds the pixels
    beyond the two means (noise, and the first steps, when the means are close). The division
    by a positive number leaves the sign, and so the steady state of the region term, as it is.

    ``I`` is the image read at the nodes by bilinear interpolation. The means are those of
    the whole region, every curve of it: a curve's call sees only its own nodes, so the run
    shows the force the region before every step (:meth:`observe_region`, which
    :func:`curveflow.evolve` calls for a force that has it; Green's theorem over all the
    curves, linear in the nodes, :class:`RegionStatistics`), and every curve's call then uses
    the means of that state. One curve is the region of one curve, by the same path. With
    ``polarity="bright"`` (``"dark"``) ``c_in`` is the larger (smaller) of the two means
    whichever side it was measured on: the inside is the bright (dark) region by
    construction, and cannot turn into the background whatever the initial contour
    enclosed. ``statistics`` (those of ``upright``) may be shared by the forces of one image.

    Outside the image the force falls linearly from its value on the border to ``−speed`` at
    ``border`` pixels out, so a contour pressed against the border by an object that touches
    it settles just outside, where the two balance. A wall that drops at once to ``−speed``
    throws such nodes to and fro by a whole step; this ramp is monotone for time steps below
    ``border / (2 speed)`` (the explicit force's stability on a slope of ``2 speed / border``).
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
        statistics: RegionStatistics | None = None,
    ) -> None:
        self._frame = frame
        self._image = Bilinear(upright)
        self._statistics = RegionStatistics(frame, upright) if statistics is None else statistics
        self.speed, self.lambda1, self.lambda2, self.polarity = speed, lambda1, lambda2, polarity
        self.border = border
        self._min_contrast = 1e-6 * float(upright.max() - upright.min())
        self.means: tuple[float, float] | None = None
        """``(c_in, c_out)`` of the region last observed, ordered by the polarity (``None``
        before the first observation)."""

    def observe_region(self, time: float, x: FloatArray, y: FloatArray, nodes: npt.ArrayLike) -> None:
        """Takes the means of the region whose curves' nodes follow one another in ``(x, y)``,
        ``nodes[k]`` of curve ``k`` (outer curves counter-clockwise, holes clockwise), for
        the evaluations until the next observation."""
        inside, outside = self._statistics.means(x, y, nodes)
        if (self.polarity == "bright" and inside < outside) or (self.polarity == "dark" and inside > outside):
            inside, outside = outside, inside
        self.means = (inside, outside)

    def __call__(self, x: FloatArray, y: FloatArray) -> FloatArray:
        if self.means is None:
            # A curve's stepper evaluates its flow once when it is made, before the run has
            # shown the region; the run evaluates it again after (the core's renew_frame).
            self.observe_region(0.0, x, y, (len(x),))
        assert self.means is not None
        c_in, c_out = self.means
        xc, yc = self._frame.clamp(x, y)
        values = self._image(xc, yc)
        contrast = max(abs(c_in - c_out), self._min_contrast)
        region = self.lambda2 * (values - c_out) ** 2 - self.lambda1 * (values - c_in) ** 2
        f = self.speed * np.clip(region / contrast**2, -1.0, 1.0)
        out = np.hypot(x - xc, y - yc)
        if out.any():
            share = np.minimum(out / self.border, 1.0)
            f += share * (-self.speed - f)
        result: FloatArray = f
        return result

    def __repr__(self) -> str:
        return (
            f"ChanVeseForce(speed={self.speed:g}, lambda1={self.lambda1:g}, lambda2={self.lambda2:g}, "
            f"polarity={self.polarity!r})"
        )
