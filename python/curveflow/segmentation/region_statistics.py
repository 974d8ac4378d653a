"""The area and the integral of the image inside a polygon, in time linear in its nodes.

By Green's theorem ``∬_Ω I dA = ∮_∂Ω P dy`` with ``P(x, y) = ∫_0^x I(s, y) ds``. ``P`` is
tabulated once per image (the cumulative trapezoid of each row of the bilinear interpolant,
exact at the pixels) and read by bilinear interpolation at the midpoint of every edge; with
``I ≡ 1`` the sum is the shoelace area exactly. So the means inside and outside a curve cost
one pass over its nodes, however many pixels it encloses or sweeps in a step, instead of a
rasterisation of the image each step. The error against the exact integral of the
interpolant is that of the midpoint rule along each edge: a small fraction of one pixel's
value per edge, far below what moves the means of a region of many pixels.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from curveflow.segmentation.frame import Bilinear, FloatArray, PixelFrame, following, successors


class RegionStatistics:
    """Inside and outside means of an image for regions in its frame."""

    def __init__(self, frame: PixelFrame, upright: FloatArray) -> None:
        self._frame = frame
        row_integrals = np.zeros_like(upright)
        row_integrals[:, 1:] = np.cumsum(0.5 * (upright[:, 1:] + upright[:, :-1]), axis=1)
        self._primitive = Bilinear(row_integrals)
        # ∮ P dy around the domain: P(cols − 1, y) integrated over y, linear between rows.
        self._total = float(np.trapezoid(row_integrals[:, -1]))
        self._layout = b""
        self._after = np.zeros(0, dtype=np.intp)

    def inside(self, x: FloatArray, y: FloatArray, nodes: npt.ArrayLike | None = None) -> tuple[float, float]:
        """The area and the image's integral inside the region bounded by the polygons
        ``(x, y)``, clipped to the image's domain node by node. ``nodes`` gives each polygon's
        node count where several follow one another (a region's curves; one polygon without
        it). Outer polygons run counter-clockwise and holes clockwise, so the signed sums
        subtract the holes."""
        x, y = self._frame.clamp(x, y)
        if nodes is None:
            x_next, y_next = following(x), following(y)
        else:
            counts = np.asarray(nodes, dtype=np.intp)
            layout = counts.tobytes()
            if layout != self._layout:
                # The curves change only at a topological change: most steps reuse it.
                self._layout, self._after = layout, successors(counts)
            x_next, y_next = x[self._after], y[self._after]
        mx, my, dy = 0.5 * (x + x_next), 0.5 * (y + y_next), y_next - y
        return float(mx @ dy), float(self._primitive(mx, my) @ dy)

    def means(self, x: FloatArray, y: FloatArray, nodes: npt.ArrayLike | None = None) -> tuple[float, float]:
        """The mean of the image inside and outside the region (:meth:`inside`); an empty side
        takes the other's mean (no contrast, so no region force)."""
        area, integral = self.inside(x, y, nodes)
        outside_area = self._frame.area - area
        inside_mean = integral / area if area > 0.0 else None
        outside_mean = (self._total - integral) / outside_area if outside_area > 0.0 else None
        if inside_mean is None:
            inside_mean = outside_mean if outside_mean is not None else 0.0
        if outside_mean is None:
            outside_mean = inside_mean
        return inside_mean, outside_mean
