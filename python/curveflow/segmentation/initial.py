"""Initial contours: what a segmentation starts from, given as a scikit-image user would."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from curveflow._checks import positive, real_array
from curveflow._optional import require
from curveflow.curve import Curve
from curveflow.errors import ImageError, InvalidCurveError, InvalidParameterError
from curveflow.segmentation.frame import PixelFrame
from curveflow.segmentation.images import pixel_mask


@dataclass(frozen=True)
class Box:
    """A rectangle in pixels: rows ``top..bottom``, columns ``left..right``. ``Box.inset(m)``
    is the image less a margin of ``m`` pixels (the default start: it encloses every object
    that does not touch the border, and shrinks onto them)."""

    top: float
    left: float
    bottom: float
    right: float
    margin: float | None = None

    @classmethod
    def inset(cls, margin: float = 5.0) -> Box:
        return cls(0.0, 0.0, 0.0, 0.0, margin=positive("margin", margin, allow_zero=True))


@dataclass(frozen=True)
class Seeds:
    """Circles of ``radius`` pixels around points ``(row, col)``: one contour each, grown
    from inside the objects."""

    points: Sequence[Sequence[float]] | npt.ArrayLike
    radius: float = 5.0


@dataclass(frozen=True)
class Grid:
    """Circles of ``radius`` pixels every ``spacing`` pixels over the whole image: "find every
    object". One region run evolves them all: the circles on the background vanish, those on
    an object grow, and those that meet merge (with ``objects="merge"``). An object that no
    circle overlaps enough to grow is missed, so the spacing should be below the smallest
    object's size (the default found all 37 blobs of ``binary_blobs(256, 0.1)`` with noise
    0.25, where circles of 8 pixels every 40 ended with 18 contours). The Chan–Vese model needs
    ``polarity`` with a grid: what the circles enclose does not say which side is the inside."""

    spacing: float = 16.0
    radius: float = 5.0


Init = Curve | Box | Seeds | Grid | str | npt.ArrayLike
"""An initial contour: a :class:`~curveflow.Curve` (plane coordinates), an ``(n, 2)`` array of
``(row, col)`` points (as ``skimage.segmentation.active_contour`` takes a snake), a
:class:`Box`, :class:`Seeds`, a :class:`Grid`, a boolean mask of the image's shape (its
regions' outlines), or ``"box"`` / ``"grid"`` for ``Box.inset()`` / ``Grid()``."""

INIT_NAMES = ("box", "grid")


def initial_contours(init: Any, frame: PixelFrame, *, spacing: float) -> list[Curve]:
    """The contours ``init`` describes, counter-clockwise in the image's plane
    (:class:`~curveflow.segmentation.frame.PixelFrame`; the outlines of a mask's holes
    clockwise), each checked to lie in the image
    and resampled to nodes ``spacing`` pixels apart (at least enough for a contour as long as
    the image's border, as a contour grows into its object with the nodes it starts with; the
    outlines of a mask and the circles of a grid keep their own length's worth)."""
    if isinstance(init, str):
        if init not in INIT_NAMES:
            raise InvalidParameterError(
                f"unknown init {init!r}: choose one of {', '.join(map(repr, INIT_NAMES))}, or give a contour"
            )
        init = Box.inset() if init == "box" else Grid()
    if isinstance(init, Box):
        curves = [_box(init, frame)]
    elif isinstance(init, Seeds):
        curves = _seeds(init, frame)
    elif isinstance(init, Grid):
        return [_resampled(c, spacing, None) for c in _grid(init, frame)]
    elif isinstance(init, Curve):
        curves = [init]
    else:
        array = np.asarray(init)
        if array.dtype.kind == "b":
            # Outlines start on their boundaries: they need no more nodes than they have length.
            outlines = _mask_outlines(pixel_mask("the init mask", array, frame.shape), frame)
            return [_resampled(c, spacing, None, keep_orientation=True) for c in outlines]
        else:
            points = real_array("init", array, InvalidCurveError)
            if points.ndim != 2 or points.shape[1] != 2:
                raise InvalidCurveError(
                    "init as an array is (n, 2) points (row, col) or a boolean mask of the image's "
                    f"shape {frame.shape}, "
                    f"got shape {points.shape}"
                )
            curves = [Curve(np.column_stack(frame.xy(points[:, 0], points[:, 1])))]
    reach = 2.0 * (frame.rows + frame.cols)
    return [_resampled(_inside_image(c, frame), spacing, reach) for c in curves]


def _resampled(curve: Curve, spacing: float, reach: float | None, keep_orientation: bool = False) -> Curve:
    if not keep_orientation:
        curve = curve if curve.is_counter_clockwise else curve.reversed()
    length = curve.length if reach is None else max(curve.length, reach)
    return curve.resample(max(8, round(length / spacing)))


def _inside_image(curve: Curve, frame: PixelFrame) -> Curve:
    outside = np.flatnonzero(frame.outside(curve.x, curve.y))
    if outside.size:
        i = int(outside[0])
        row, col = frame.row_col(curve.x[i : i + 1], curve.y[i : i + 1])[0]
        raise InvalidCurveError(
            f"the initial contour leaves the image: {outside.size} of its {curve.n} nodes are "
            f"outside, the first, node {i}, at (row, col) = ({row:g}, {col:g}); the image spans "
            f"rows 0..{frame.rows - 1} and columns "
            f"0..{frame.cols - 1}"
        )
    return curve


def _box(box: Box, frame: PixelFrame) -> Curve:
    if box.margin is not None:
        m = box.margin
        top, left, bottom, right = m, m, frame.rows - 1 - m, frame.cols - 1 - m
        if not (bottom - top >= 2 and right - left >= 2):
            raise InvalidParameterError(
                f"a margin of {m:g} pixels leaves no box in an image of {frame.rows} × {frame.cols} pixels"
            )
    else:
        top, left, bottom, right = (
            positive(n, getattr(box, n), allow_zero=True) for n in ("top", "left", "bottom", "right")
        )
        if not (bottom - top >= 2 and right - left >= 2):
            raise InvalidParameterError(
                f"the box (top {top:g}, left {left:g}, bottom {bottom:g}, right {right:g}) must be "
                "at least 2 pixels high "
                "and wide, with top < bottom and left < right"
            )
    rows = np.array([bottom, bottom, top, top])
    cols = np.array([left, right, right, left])
    return Curve(np.column_stack(frame.xy(rows, cols)))


def _circle(row: float, col: float, radius: float, frame: PixelFrame) -> Curve:
    # Chords of a quarter pixel: the polygon's area is within 0.1 % of the circle's.
    n = max(16, int(np.ceil(8.0 * np.pi * radius)))
    angle = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    x, y = frame.xy(row, col)
    return Curve(np.column_stack([x + radius * np.cos(angle), y + radius * np.sin(angle)]))


def _seeds(seeds: Seeds, frame: PixelFrame) -> list[Curve]:
    points = real_array("seed points", seeds.points, InvalidParameterError)
    if points.ndim == 1 and points.size == 2:
        points = points[None, :]
    if points.ndim != 2 or points.shape[1] != 2 or not len(points):
        raise InvalidParameterError(
            f"seed points are (row, col) pairs, an array of shape (k, 2); got shape {points.shape}"
        )
    radius = positive("seed radius", seeds.radius)
    return [_circle(float(r), float(c), radius, frame) for r, c in points]


def _grid(grid: Grid, frame: PixelFrame) -> list[Curve]:
    spacing, radius = positive("grid spacing", grid.spacing), positive("grid radius", grid.radius)
    if not 2.0 * radius < spacing:
        raise InvalidParameterError(
            f"grid circles of radius {radius:g} every {spacing:g} pixels would overlap: make the "
            "spacing more than twice the radius"
        )
    rows = np.arange(spacing / 2.0, frame.rows - 1 - radius, spacing)
    cols = np.arange(spacing / 2.0, frame.cols - 1 - radius, spacing)
    rows, cols = rows[rows >= radius], cols[cols >= radius]
    if not (rows.size and cols.size):
        raise InvalidParameterError(
            f"no grid circle of radius {radius:g} every {spacing:g} pixels fits an image of "
            f"{frame.rows} × {frame.cols} pixels"
        )
    return [_circle(float(r), float(c), radius, frame) for r in rows for c in cols]


def _mask_outlines(mask: npt.NDArray[np.bool_], frame: PixelFrame) -> list[Curve]:
    """The outlines of ``mask``'s regions and of their holes (clockwise), through the pixel
    edges' midpoints (the 0.5 level of the mask; pixels on the border are outlined on the
    border line).

    The mask is first opened by a 3 × 3 square: a line or spur one pixel wide is outlined by two
    sides a pixel apart, which cross each other (not as neighbours: no fold is seen) as soon as
    they move, and turned a disk with a 20-pixel spur inside out within 5 steps (its area
    −50 px²). Regions of one or two pixels' width go with them; they are specks of an init.
    """
    measure = require("skimage.measure", extra="segmentation", purpose="tracing an init mask")
    ndimage = require("scipy.ndimage", extra="segmentation", purpose="cleaning an init mask")
    # The opening as a minimum then a maximum filter, outside the image False (binary_opening's
    # border): the same pixels in half the time, the filters being separable.
    square = {"size": 3, "mode": "constant", "cval": False}
    opened = ndimage.maximum_filter(ndimage.minimum_filter(mask, **square), **square)
    if not opened.any():
        raise ImageError(
            "the init mask has no region wider than two pixels: outline at least one region of 3 × 3 pixels"
        )
    padded = np.pad(opened.astype(np.float64), 1)
    bounds = np.array([frame.rows - 1.0, frame.cols - 1.0])
    # Every contour's points at once (the element-wise steps of one contour, on all of them
    # end to end: the Python of a contour cost more than its arithmetic): each closed
    # contour without its repeated last point, a point kept where it differs from the next
    # one round its contour.
    contours = [c[:-1] for c in measure.find_contours(padded, 0.5) if len(c) >= 5]
    if not contours:
        raise ImageError("the init mask has no region of at least a few pixels to outline")
    ends = np.cumsum([len(c) for c in contours])
    starts = ends - np.array([len(c) for c in contours])
    points = np.clip(np.concatenate(contours) - 1.0, 0.0, bounds)
    following = np.arange(1, len(points) + 1)
    following[ends - 1] = starts
    keep = np.any(points[following] != points, axis=1)
    kept = np.add.reduceat(keep, starts)
    x, y = frame.xy(points[:, 0], points[:, 1])
    curves = []
    for k in np.flatnonzero(kept >= 4):
        mine = slice(starts[k], ends[k])
        here = keep[mine]
        # In this frame find_contours runs round an outer outline clockwise and round a hole
        # counter-clockwise: reversed, each is as a region has it (outer counter-clockwise,
        # holes clockwise).
        curves.append(Curve._made(x[mine][here], y[mine][here]).reversed())
    if not any(c.is_counter_clockwise for c in curves):
        raise ImageError("the init mask has no region of at least a few pixels to outline")
    return curves
