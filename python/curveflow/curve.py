"""Closed plane curves."""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from curveflow import _core
from curveflow._checks import nodes, positive, read_only, real_array, refuse_masked, value_hash
from curveflow.errors import InvalidCurveError, InvalidParameterError

__all__ = ["Curve"]

FloatArray = npt.NDArray[np.float64]


class Curve:
    """A closed polygon of ``n`` nodes; the last node connects back to the first.

    Built from an ``(n, 2)`` array of ``(x, y)`` rows. The nodes are validated once, here:
    at least 4 nodes, finite coordinates, no two consecutive nodes equal (so a closing
    point that repeats the first one is refused; :func:`curveflow.io` readers drop it). A
    masked array with masked values is refused too.

    A curve is a value: it cannot change (:attr:`xy` is read-only, also after ``copy`` or
    ``pickle``), equal nodes make equal curves with equal hashes.

    >>> import curveflow as cf
    >>> c = cf.Curve([[0, 0], [1, 0], [1, 1], [0, 1]])
    >>> c.n, c.polygon_area, c.length
    (4, 1.0, 4.0)
    >>> c.is_counter_clockwise
    True
    """

    __slots__ = ("_xy",)

    def __init__(self, xy: npt.ArrayLike) -> None:
        refuse_masked("a curve", xy, InvalidCurveError, item="node")
        array = real_array("a curve", xy, InvalidCurveError).copy()
        if array.ndim != 2 or array.shape[1] != 2:
            raise InvalidCurveError(
                f"a curve is an (n, 2) array of (x, y) rows, got an array of shape {array.shape}"
            )
        array = np.ascontiguousarray(array)
        _core.validate_curve(np.ascontiguousarray(array[:, 0]), np.ascontiguousarray(array[:, 1]))
        self._xy = read_only(array)

    @classmethod
    def from_xy(cls, x: npt.ArrayLike, y: npt.ArrayLike) -> Curve:
        """Builds a curve from separate coordinate arrays."""
        refuse_masked("x", x, InvalidCurveError, item="node")
        refuse_masked("y", y, InvalidCurveError, item="node")
        xs = real_array("x", x, InvalidCurveError)
        ys = real_array("y", y, InvalidCurveError)
        if xs.shape != ys.shape or xs.ndim != 1:
            raise InvalidCurveError(
                f"x and y must be 1-D arrays of equal length, got shapes {xs.shape} and {ys.shape}"
            )
        return cls(np.column_stack([xs, ys]))

    @classmethod
    def _made(cls, x: FloatArray, y: FloatArray) -> Curve:
        """A curve of nodes that curveflow made (float64 arrays of one length: the core's
        states, a resampling): checked by the core alone, without the conversions that user
        input needs."""
        xy = np.column_stack([x, y])
        _core.validate_curve(np.ascontiguousarray(x), np.ascontiguousarray(y))
        curve = cls.__new__(cls)
        curve._xy = read_only(xy)
        return curve

    @classmethod
    def from_shapely(cls, geometry: Any) -> Curve:
        """A shapely Polygon, LinearRing or closed LineString as a curve (see ``curveflow.io``)."""
        from curveflow.io import curve_from_shapely

        return curve_from_shapely(geometry)

    def to_shapely(self, *, kind: str = "polygon") -> Any:
        """The curve as a shapely Polygon or LinearRing: :func:`curveflow.io.curve_to_shapely`."""
        from curveflow.io import curve_to_shapely

        return curve_to_shapely(self, kind=kind)

    @property
    def xy(self) -> FloatArray:
        """The nodes as a read-only ``(n, 2)`` array."""
        return self._xy

    @property
    def x(self) -> FloatArray:
        """x coordinates (a contiguous copy)."""
        return np.ascontiguousarray(self._xy[:, 0])

    @property
    def y(self) -> FloatArray:
        """y coordinates (a contiguous copy)."""
        return np.ascontiguousarray(self._xy[:, 1])

    @property
    def n(self) -> int:
        """Number of nodes."""
        return int(self._xy.shape[0])

    def __len__(self) -> int:
        return self.n

    def _measures(self) -> tuple[float, float, float]:
        return _core.measures(self.x, self.y)

    @property
    def length(self) -> float:
        """Length of the polygon."""
        return self._measures()[0]

    @property
    def polygon_area(self) -> float:
        """Signed polygon area (4.8), positive for counter-clockwise nodes."""
        return self._measures()[1]

    @property
    def area(self) -> float:
        """Signed area by fourth-order Lagrange interpolation (4.7), as paper 1 reports it."""
        return self._measures()[2]

    @property
    def isoperimetric_ratio(self) -> float:
        """``L² / (4π A)`` with the signed polygon area: 1 for a circle, the rotation index for
        a multiply covered one, ``inf`` where the area vanishes to round-off,
        ``|A| ≤ 1e-12 L²`` (a figure-eight), since the ratio is not defined there."""
        length, area, _ = self._measures()
        return float(_core.isoperimetric_ratio(np.array([length]), np.array([area]))[0])

    @property
    def is_counter_clockwise(self) -> bool:
        """Whether the nodes run counter-clockwise (curveflow's convention); a curve whose
        signed area vanishes to round-off (a figure-eight) counts as counter-clockwise."""
        return _core.is_counter_clockwise(self.x, self.y)

    @property
    def segment_lengths(self) -> FloatArray:
        """``h[i] = |r_i − r_{i−1}|`` (segment ``i`` ends at node ``i``)."""
        return _core.segment_curvatures(self.x, self.y)[0]

    @property
    def curvature(self) -> FloatArray:
        """Discrete curvature (2.3) of each segment, positive on a counter-clockwise circle."""
        return _core.segment_curvatures(self.x, self.y)[1]

    def reversed(self) -> Curve:
        """The same polygon traversed the other way, node 0 kept in place."""
        # The nodes of a curve the other way round are a curve: nothing to check again.
        curve = Curve.__new__(Curve)
        curve._xy = read_only(np.concatenate([self._xy[:1], self._xy[:0:-1]]))
        return curve

    def resample(self, n: int | None = None, *, spacing: float | None = None) -> Curve:
        """``n`` nodes equally spaced in arc length along this polygon, starting at node 0; or,
        with ``spacing`` instead, as many as make segments of that length (the nearest whole
        number, at least 4): a traced contour at pixel spacing, resampled to a few pixels,
        keeps its shape and loses the staircase's one-pixel segments.

        >>> import curveflow as cf
        >>> sq = cf.Curve([[0, 0], [2, 0], [2, 2], [0, 2]]).resample(8)
        >>> sq.xy[:3].tolist()
        [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]
        >>> cf.Curve([[0, 0], [2, 0], [2, 2], [0, 2]]).resample(spacing=0.5).n
        16
        """
        if (n is None) == (spacing is None):
            raise InvalidParameterError(
                "resample takes either n (a node count) or spacing (a length), not both"
            )
        if spacing is not None:
            spacing = positive("spacing", spacing)
            n = max(4, round(self.length / spacing))
        assert n is not None
        n = nodes("n", n)
        closed = np.concatenate([self._xy, self._xy[:1]])
        step = closed[1:] - closed[:-1]
        arc = np.zeros(len(closed))
        np.cumsum(np.hypot(step[:, 0], step[:, 1]), out=arc[1:])
        targets = np.arange(n, dtype=np.float64) * (arc[-1] / n)  # as linspace, less its checks
        return Curve._made(np.interp(targets, arc, closed[:, 0]), np.interp(targets, arc, closed[:, 1]))

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Curve) and np.array_equal(self._xy, other._xy)

    def __hash__(self) -> int:
        return value_hash(self._xy)

    def __repr__(self) -> str:
        lo, hi = self._xy.min(axis=0), self._xy.max(axis=0)
        turn = "ccw" if self.is_counter_clockwise else "cw"
        return (
            f"Curve(n={self.n}, length={self.length:.6g}, polygon_area={self.polygon_area:.6g}, {turn}, "
            f"bbox=[{lo[0]:.3g}, {hi[0]:.3g}]x[{lo[1]:.3g}, {hi[1]:.3g}])"
        )

    def __reduce__(self) -> tuple[type[Curve], tuple[FloatArray]]:
        # Through the constructor, for every pickle protocol: the nodes come back read-only
        # (and checked), where restoring the slot would give a writeable array.
        return (type(self), (np.asarray(self._xy),))

    def __copy__(self) -> Curve:
        return self  # an immutable value, as a tuple of numbers

    def __deepcopy__(self, memo: dict[int, Any]) -> Curve:
        return self

    def __array__(self, dtype: Any = None, copy: bool | None = None) -> FloatArray:
        """NumPy 2's protocol: ``copy=True`` copies; ``None`` and ``False`` give the read-only
        nodes themselves where no conversion is needed; ``False`` refuses a conversion."""
        if copy:
            return np.array(self._xy, dtype=dtype, copy=True)
        if dtype is None or np.dtype(dtype) == self._xy.dtype:
            return self._xy
        if copy is False:
            raise ValueError(
                f"a Curve's nodes are float64: giving them as {np.dtype(dtype)} needs a copy, "
                "which copy=False forbids"
            )
        return self._xy.astype(dtype)
