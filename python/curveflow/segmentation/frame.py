"""Pixels and the plane of the curves: where a pixel is, and reading an image between pixels.

Pixel ``(row, col)`` is the point ``x = col, y = rows − 1 − row`` (as
:func:`curveflow.io.curve_from_image` puts it), so that a counter-clockwise curve looks
counter-clockwise on the picture and ``sol.plot()`` shows it the right way up. The image is
the bilinear interpolant of its pixel values, defined on ``[0, cols − 1] × [0, rows − 1]``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class PixelFrame:
    """The plane of an image of ``shape = (rows, cols)``."""

    rows: int
    cols: int

    @classmethod
    def of(cls, image: npt.NDArray[np.generic]) -> PixelFrame:
        return cls(int(image.shape[0]), int(image.shape[1]))

    @property
    def shape(self) -> tuple[int, int]:
        return (self.rows, self.cols)

    @property
    def area(self) -> float:
        """Area of the interpolant's domain, in square pixels."""
        return float((self.rows - 1) * (self.cols - 1))

    def xy(self, row: npt.ArrayLike, col: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Plane coordinates of image positions (sub-pixel positions allowed)."""
        return np.asarray(col, dtype=np.float64), (self.rows - 1) - np.asarray(row, dtype=np.float64)

    def row_col(self, x: npt.ArrayLike, y: npt.ArrayLike) -> FloatArray:
        """Image positions ``(n, 2)`` of ``(row, col)``, as ``skimage.measure.find_contours`` gives."""
        return np.column_stack(
            [(self.rows - 1) - np.asarray(y, dtype=np.float64), np.asarray(x, dtype=np.float64)]
        )

    def upright(self, image: FloatArray) -> FloatArray:
        """``image`` with row ``j`` on the line ``y = j`` (its rows run upwards)."""
        return np.ascontiguousarray(image[::-1], dtype=np.float64)

    def outside(self, x: FloatArray, y: FloatArray) -> npt.NDArray[np.bool_]:
        """Which points lie outside the image's domain."""
        return (x < 0.0) | (x > self.cols - 1) | (y < 0.0) | (y > self.rows - 1)

    def clamp(self, x: FloatArray, y: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Points moved onto the nearest point of the domain."""
        return np.clip(x, 0.0, self.cols - 1.0), np.clip(y, 0.0, self.rows - 1.0)


IndexArray = npt.NDArray[np.intp]


def following(a: FloatArray) -> FloatArray:
    """Each node's successor round a closed polygon (``np.roll(a, -1)``, without its
    general-axis overhead, a third of a step's cost at a few hundred nodes)."""
    return np.concatenate((a[1:], a[:1]))


def successors(nodes: npt.ArrayLike) -> IndexArray:
    """For polygons whose nodes follow one another in one array (``nodes[k]`` of polygon
    ``k``, as a region's curves do; none empty, at least one), the index of each node's
    successor round its own polygon."""
    counts = np.asarray(nodes, dtype=np.intp)
    ends = np.cumsum(counts)
    index = np.arange(1, int(ends[-1]) + 1, dtype=np.intp)
    index[ends - 1] = ends - counts
    return index


class Bilinear:
    """Reads an upright image (:meth:`PixelFrame.upright`) at points of the domain, all at once.

    The points must lie in the domain (clamp them first); one vectorised pass, no per-point
    Python work.
    """

    def __init__(self, upright: FloatArray) -> None:
        values = np.ascontiguousarray(upright, dtype=np.float64).ravel()
        self._rows, self._cols = upright.shape
        # The four corners of the pixel square at flat index k are element k of these views,
        # so that one index array reads all four (three index additions less a read, a
        # seventh of its time at a thousand points).
        cols = self._cols
        self._corners = (values, values[1:], values[cols:], values[cols + 1 :])

    def __call__(self, x: FloatArray, y: FloatArray) -> FloatArray:
        cols = self._cols
        i = np.minimum(x.astype(np.intp), cols - 2)
        j = np.minimum(y.astype(np.intp), self._rows - 2)
        tx, ty = x - i, y - j
        k = j * cols + i
        low, low_right, up, up_right = (corner.take(k) for corner in self._corners)
        bottom = low + tx * (low_right - low)
        top = up + tx * (up_right - up)
        result: FloatArray = bottom + ty * (top - bottom)
        return result
