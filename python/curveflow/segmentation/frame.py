"""Pixels and the plane of the curves: where a pixel is.

Pixel ``(row, col)`` is the point ``x = col, y = rows − 1 − row`` (as
:func:`curveflow.io.curve_from_image` puts it), so that a counter-clockwise curve looks
counter-clockwise on the picture and ``sol.plot()`` shows it the right way up. The image is
the bilinear interpolant of its pixel values, defined on ``[0, cols − 1] × [0, rows − 1]``
(the core reads it, ``curveflow::GridField``).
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

    def centres(self) -> tuple[FloatArray, FloatArray]:
        """Plane coordinates of every pixel centre, row after row (as ``image.ravel()``)."""
        x = np.tile(np.arange(self.cols, dtype=np.float64), self.rows)
        return x, np.repeat((self.rows - 1) - np.arange(self.rows, dtype=np.float64), self.cols)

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
