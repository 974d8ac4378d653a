"""Contours as pixels (the core's scan lines, ``curveflow::label_polygons``): every pixel
centre against the even–odd rule and its tie rule, evaluated centre by centre."""

from __future__ import annotations

import numpy as np
import pytest

import curveflow as cf
from curveflow import _core
from curveflow.errors import InvalidParameterError
from curveflow.segmentation import PixelFrame, label_mask
from curveflow.segmentation.masks import polygon_pixels, region_labels


def centres_inside(points: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """The rule itself, one centre at a time: an edge crosses the rows ``low <= row < high``;
    a centre on a crossing of its row is inside, else one with an odd number of crossings to
    its left."""
    r0, c0 = points[:, 0], points[:, 1]
    r1, c1 = np.roll(r0, -1), np.roll(c0, -1)
    inside = np.zeros(shape, dtype=bool)
    for row in range(shape[0]):
        e = (np.minimum(r0, r1) <= row) & (row < np.maximum(r0, r1))
        x = c0[e] + (row - r0[e]) * (c1[e] - c0[e]) / (r1[e] - r0[e])
        col = np.arange(shape[1], dtype=np.float64)[:, None]
        inside[row] = np.any(x == col, axis=1) | (np.count_nonzero(x < col, axis=1) % 2 == 1)
    return inside


def star(rng: np.random.Generator, centre: tuple[float, float], radius: float, n: int) -> np.ndarray:
    """A star polygon of ``(row, col)`` nodes on the half-pixel grid, so that pixel centres
    fall on its edges and vertices; counter-clockwise in the plane (``y = rows − 1 − row``)."""
    angle = np.sort(rng.random(n)) * 2.0 * np.pi
    r = radius * (0.6 + 0.4 * rng.random(n))
    points = np.column_stack([centre[0] - r * np.sin(angle), centre[1] + r * np.cos(angle)])
    points = np.round(2.0 * points) / 2.0
    return points[np.any(points != np.roll(points, 1, axis=0), axis=1)]


def test_a_polygon_covers_the_centres_of_the_rule_and_those_on_its_edges() -> None:
    rng = np.random.default_rng(5)
    on_edges = 0
    for _ in range(60):
        points = star(rng, (15.0, 18.0), 17.0, int(rng.integers(3, 25)))
        expected = centres_inside(points, (30, 36))
        np.testing.assert_array_equal(polygon_pixels(points, (30, 36)), expected)
        on_edges += int(expected.sum() - centres_inside(points + 1e-9, (30, 36)).sum() != 0)
    # The ties decided: most of these stars have centres exactly on an edge or a vertex.
    assert on_edges > 30
    # A square on the pixel centres: its left and right columns are inside, of its top and
    # bottom rows only the first (the edges cross rows 2 and 3, not 4).
    square = polygon_pixels(np.array([[2.0, 1.0], [4.0, 1.0], [4.0, 5.0], [2.0, 5.0]]), (7, 7))
    assert np.argwhere(square).tolist() == [[r, c] for r in (2, 3) for c in range(1, 6)]


def test_region_labels_cut_the_holes_and_keep_the_islands_in_them() -> None:
    rng = np.random.default_rng(8)
    frame = PixelFrame(48, 64)
    checked = 0
    for _ in range(40):
        outer = star(rng, (24.0, 24.0), 20.0, 30)
        hole = star(rng, (24.0, 24.0), 9.0, 16)[::-1]
        island = star(rng, (24.0, 24.0), 3.0, 8)
        other = star(rng, (24.0, 54.0), 8.0, 12)
        try:
            region = cf.Region(
                [np.column_stack(frame.xy(p[:, 0], p[:, 1])) for p in (island, outer, other)],
                [np.column_stack(frame.xy(hole[:, 0], hole[:, 1]))],
            )
        except cf.errors.InvalidRegionError:
            continue  # the random rings touched
        checked += 1
        expected = np.zeros(frame.shape, dtype=np.int32)
        expected[centres_inside(island, frame.shape)] = 1
        expected[centres_inside(outer, frame.shape) & ~centres_inside(hole, frame.shape)] = 2
        expected[centres_inside(other, frame.shape)] = 3
        labels = region_labels(region, frame)
        assert labels.dtype == np.int32 and labels.shape == frame.shape
        np.testing.assert_array_equal(labels, expected)
        # Without their nesting, the curves are filled whole, the later winning.
        flat = label_mask(region.curves, frame)
        assert np.count_nonzero(flat == 4) == np.count_nonzero(centres_inside(hole, frame.shape))
    assert checked >= 20
    assert not region_labels(cf.Region._empty(), frame).any()


def test_bad_rings_are_refused_with_a_message() -> None:
    zero = np.zeros(4)
    with pytest.raises(InvalidParameterError, match="add up to 5 but there are 4 nodes"):
        _core.label_polygons((4, 4), zero, zero, [5], [1])
    with pytest.raises(InvalidParameterError, match="need 2 rings"):
        _core.label_polygons((4, 4), zero, zero, [4], [2])
    with pytest.raises(InvalidParameterError, match="must be finite"):
        _core.label_polygons((4, 4), np.array([0.0, np.nan, 1.0, 1.0]), zero, [4], [1])


def test_the_pixel_centres_run_row_after_row_from_the_top_row_at_y_rows_minus_one() -> None:
    frame = PixelFrame(3, 4)
    x, y = frame.centres()
    assert x.tolist() == [0.0, 1.0, 2.0, 3.0] * 3
    assert y.tolist() == [2.0] * 4 + [1.0] * 4 + [0.0] * 4
    rows, cols = np.indices(frame.shape)
    np.testing.assert_array_equal(frame.row_col(x, y), np.column_stack([rows.ravel(), cols.ravel()]))
