"""Contours as pixels: the label mask, and the two measures a segmentation is judged by."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from curveflow import _core
from curveflow._optional import require
from curveflow.curve import Curve
from curveflow.region import Region
from curveflow.segmentation.frame import PixelFrame

Labels = npt.NDArray[np.int32]


def mask_outlines(mask: npt.NDArray[np.bool_], frame: PixelFrame, *, clip: bool = True) -> list[Curve]:
    """The outlines of ``mask``'s regions (counter-clockwise) and of their holes (clockwise),
    through the pixel edges' midpoints (the 0.5 level of the mask, its pixels joined through
    edges only). With ``clip`` pixels on the border are outlined on the border line, so that
    the outlines lie in the image and :func:`region_labels` of them gives ``mask`` back but on
    the border, whose centres lie on the outline; without, half a pixel beyond it, and it
    gives ``mask`` back everywhere."""
    measure = require("skimage.measure", extra="segmentation", purpose="tracing a mask")
    padded = np.pad(mask.astype(np.float64), 1)
    bounds = np.array([frame.rows - 1.0, frame.cols - 1.0])
    # Every contour's points at once (the element-wise steps of one contour, on all of them
    # end to end: the Python of a contour cost more than its arithmetic): each closed
    # contour without its repeated last point, a point kept where it differs from the next
    # one round its contour.
    contours = [c[:-1] for c in measure.find_contours(padded, 0.5) if len(c) >= 5]
    if not contours:
        return []
    ends = np.cumsum([len(c) for c in contours])
    starts = ends - np.array([len(c) for c in contours])
    points = np.concatenate(contours) - 1.0
    if clip:
        points = np.clip(points, 0.0, bounds)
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
    return curves


def label_mask(curves: Sequence[Curve], frame: PixelFrame) -> Labels:
    """An image of ``frame``'s shape: 0 outside every contour, ``k + 1`` at the pixels whose
    centre lies inside contour ``k`` (a later contour wins where two overlap)."""
    return _labels([[c] for c in curves], frame)


def region_labels(region: Region, frame: PixelFrame) -> Labels:
    """An image of ``frame``'s shape: ``k + 1`` at the pixels whose centre lies inside outer
    curve ``k`` of ``region`` and in none of the holes it encloses, 0 elsewhere."""
    return _labels([[outer, *holes] for outer, holes in region._polygons()], frame)


def _labels(polygons: Sequence[Sequence[Curve]], frame: PixelFrame) -> Labels:
    """The label image of polygons, each an outer curve and its holes: one scan by the core."""
    rings = [c for polygon in polygons for c in polygon]
    if not rings:
        return np.zeros(frame.shape, dtype=np.int32)
    xy = np.concatenate([c.xy for c in rings])
    points = frame.row_col(xy[:, 0], xy[:, 1])
    return _polygon_labels(points, frame.shape, [c.n for c in rings], [len(p) for p in polygons])


def _polygon_labels(
    points: npt.NDArray[np.float64], shape: tuple[int, int], nodes: list[int], rings: list[int]
) -> Labels:
    """The core's label image of the rings of ``nodes[i]`` ``(row, col)`` points each, in
    polygons of ``rings[k]`` rings (the outer one first)."""
    row, col = np.ascontiguousarray(points[:, 0]), np.ascontiguousarray(points[:, 1])
    labels: Labels = _core.label_polygons(shape, row, col, nodes, rings)
    return labels


def polygon_pixels(points: npt.NDArray[np.float64], shape: tuple[int, int]) -> npt.NDArray[np.bool_]:
    """The pixels of an image of ``shape`` whose centre lies inside the polygon of ``(row, col)``
    ``points`` (even–odd rule; a centre on an edge is inside, ``curveflow::label_polygons``),
    by scan lines in the core: the cost is that of the edges' crossings with the pixel rows
    and of the pixels covered, where ``skimage.draw.polygon`` tests every pixel of the
    bounding box against every edge (0.41 s for a contour of 728 nodes round the horse)."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    inside: npt.NDArray[np.bool_] = _polygon_labels(points, shape, [len(points)], [1]) > 0
    return inside


def intersection_over_union(a: npt.ArrayLike, b: npt.ArrayLike) -> float:
    """``|a ∩ b| / |a ∪ b|`` of two masks (nonzero is inside); 1 for two empty masks."""
    a, b = np.asarray(a) != 0, np.asarray(b) != 0
    union = int(np.count_nonzero(a | b))
    return float(np.count_nonzero(a & b)) / union if union else 1.0


def hausdorff_distance(a: npt.ArrayLike, b: npt.ArrayLike) -> float:
    """The Hausdorff distance in pixels between the boundaries of two masks (their inner
    boundary pixels): the farthest any boundary pixel of one is from the other's boundary."""
    segmentation = require("skimage.segmentation", extra="segmentation", purpose="finding boundaries")
    metrics = require("skimage.metrics", extra="segmentation", purpose="the Hausdorff distance")
    edges_a = segmentation.find_boundaries(np.asarray(a) != 0, mode="inner")
    edges_b = segmentation.find_boundaries(np.asarray(b) != 0, mode="inner")
    return float(metrics.hausdorff_distance(edges_a, edges_b))
