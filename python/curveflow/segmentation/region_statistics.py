"""The area and the integral of the image inside a region, and its inside and outside means.

The core computes them (``crates/curveflow/src/region_statistics.rs``): Green's theorem
``∬_Ω I dA = ∮_∂Ω P dy`` over a row primitive ``P`` of the image tabulated once, read at the
midpoint of every edge, so that they cost one pass over the nodes however many pixels the
region encloses. The Chan–Vese force (:class:`~curveflow.segmentation.ChanVeseForce`) takes
its means the same way, in the core, once before every step of a run.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from curveflow import _core
from curveflow.errors import InvalidParameterError
from curveflow.segmentation.frame import FloatArray, PixelFrame


def core_image(frame: PixelFrame, upright: npt.ArrayLike) -> FloatArray:
    """``upright`` as the core reads it: C-contiguous float64 of the frame's shape."""
    image = np.ascontiguousarray(upright, dtype=np.float64)
    if image.shape != frame.shape:
        raise InvalidParameterError(f"the image has shape {image.shape} but the frame {frame.shape}")
    return image


def core_nodes(x: npt.ArrayLike, y: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Node coordinates as the core reads them: C-contiguous float64."""
    return np.ascontiguousarray(x, dtype=np.float64), np.ascontiguousarray(y, dtype=np.float64)


class RegionStatistics:
    """Inside and outside means of an image (upright, :meth:`PixelFrame.upright`) for regions
    in its frame."""

    def __init__(self, frame: PixelFrame, upright: FloatArray) -> None:
        self._core = _core.RegionStatistics(core_image(frame, upright))

    def inside(self, x: FloatArray, y: FloatArray, nodes: npt.ArrayLike | None = None) -> tuple[float, float]:
        """The area and the image's integral inside the region bounded by the polygons
        ``(x, y)``, clipped to the image's domain node by node. ``nodes`` gives each polygon's
        node count where several follow one another (a region's curves; one polygon without
        it). Outer polygons run counter-clockwise and holes clockwise, so the signed sums
        subtract the holes."""
        counts = None if nodes is None else [int(n) for n in np.asarray(nodes).ravel()]
        return self._core.inside(*core_nodes(x, y), counts)

    def means(self, x: FloatArray, y: FloatArray, nodes: npt.ArrayLike | None = None) -> tuple[float, float]:
        """The mean of the image inside and outside the region (:meth:`inside`); an empty side
        takes the other's mean (no contrast, so no region force)."""
        counts = None if nodes is None else [int(n) for n in np.asarray(nodes).ravel()]
        return self._core.means(*core_nodes(x, y), counts)
