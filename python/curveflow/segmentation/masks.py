"""Contours as pixels: the label mask, and the two measures a segmentation is judged by."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from curveflow._optional import require
from curveflow.curve import Curve
from curveflow.region import Region
from curveflow.segmentation.frame import PixelFrame

Labels = npt.NDArray[np.int32]


def label_mask(curves: Sequence[Curve], frame: PixelFrame) -> Labels:
    """An image of ``frame``'s shape: 0 outside every contour, ``k + 1`` at the pixels whose
    centre lies inside contour ``k`` (a later contour wins where two overlap)."""
    labels = np.zeros(frame.shape, dtype=np.int32)
    for k, curve in enumerate(curves):
        labels[_pixels(curve, frame)] = k + 1
    return labels


def region_labels(region: Region, frame: PixelFrame) -> Labels:
    """An image of ``frame``'s shape: ``k + 1`` at the pixels whose centre lies inside outer
    curve ``k`` of ``region`` and in none of the holes it encloses, 0 elsewhere."""
    labels = np.zeros(frame.shape, dtype=np.int32)
    for k, (outer, holes) in enumerate(region._polygons()):
        inside = _pixels(outer, frame)
        for hole in holes:
            inside &= ~_pixels(hole, frame)
        labels[inside] = k + 1
    return labels


def _pixels(curve: Curve, frame: PixelFrame) -> npt.NDArray[np.bool_]:
    return polygon_pixels(frame.row_col(curve.x, curve.y), frame.shape)


def polygon_pixels(points: npt.NDArray[np.float64], shape: tuple[int, int]) -> npt.NDArray[np.bool_]:
    """The pixels of an image of ``shape`` whose centre lies inside the polygon of ``(row, col)``
    ``points`` (even–odd rule), by scan lines: every edge's crossings with the pixel rows it
    spans, sorted along each row, fill the columns between pairs. The cost is that of the
    crossings and one pass over the image, where ``skimage.draw.polygon`` tests every pixel of
    the bounding box against every edge (0.41 s for a contour of 728 nodes round the horse,
    against about a millisecond here)."""
    rows, cols = shape
    r0, c0 = points[:, 0], points[:, 1]
    r1, c1 = np.roll(r0, -1), np.roll(c0, -1)
    low, high = np.minimum(r0, r1), np.maximum(r0, r1)
    first = np.clip(np.ceil(low), 0, rows).astype(np.intp)
    stop = np.clip(np.ceil(high), 0, rows).astype(np.intp)  # rows first..stop-1: low <= row < high
    spans = stop - first
    edge = np.repeat(np.arange(len(points)), spans)
    row = np.arange(int(spans.sum())) - np.repeat(np.cumsum(spans) - spans, spans) + first[edge]
    col = c0[edge] + (row - r0[edge]) * (c1[edge] - c0[edge]) / (r1[edge] - r0[edge])
    order = np.lexsort((col, row))
    row, col = row[order], col[order]
    start = np.clip(np.ceil(col[0::2]), 0, cols).astype(np.intp)
    end = np.clip(np.floor(col[1::2]) + 1, 0, cols).astype(np.intp)
    marks = np.zeros((rows, cols + 1), dtype=np.int32)
    np.add.at(marks, (row[0::2], start), 1)
    np.add.at(marks, (row[0::2], end), -1)
    inside: npt.NDArray[np.bool_] = np.cumsum(marks, axis=1)[:, :cols] > 0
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
