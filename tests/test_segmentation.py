"""Image segmentation (issue 21): the image checks, the region statistics, the Chan–Vese force,
the stopping rule and the one call, against ground truths and analytic values."""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

import curveflow as cf
from curveflow.cli import main
from curveflow.segmentation import (
    Box,
    Grid,
    PixelFrame,
    RegionStatistics,
    Seeds,
    edge_indicator,
    initial_contours,
    intersection_over_union,
    inverse_gaussian_gradient,
)
from curveflow.segmentation.geodesic import geodesic_flow
from curveflow.segmentation.masks import polygon_pixels

skimage_data = pytest.importorskip("skimage.data")


def disk(shape: tuple[int, int], centre: tuple[float, float], radius: float) -> np.ndarray:
    rows, cols = np.mgrid[: shape[0], : shape[1]]
    return (rows - centre[0]) ** 2 + (cols - centre[1]) ** 2 < radius**2


def noisy_horse(sigma: float, seed: int, step: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """The benchmark's image: ``data.horse()`` (the horse is False) plus Gaussian noise, and
    its ground truth, the horse."""
    mask = skimage_data.horse()[::step, ::step]
    return mask + sigma * np.random.default_rng(seed).standard_normal(mask.shape), ~mask


# --- §3: bad input, each with its typed error ------------------------------------------


def test_an_image_that_is_not_2d_is_refused() -> None:
    with pytest.raises(cf.ImageError, match=r"2-D array of grey values, got shape \(5,\)"):
        cf.segment(np.zeros(5))
    with pytest.raises(cf.ImageError, match=r"got shape \(2, 3, 4, 5\)"):
        cf.segment(np.zeros((2, 3, 4, 5)))


def test_a_colour_image_needs_its_channel_axis_and_is_converted_by_luminance() -> None:
    rgb = np.random.default_rng(0).random((20, 30, 3))
    with pytest.raises(cf.ImageError, match="pass channel_axis=-1"):
        cf.segment(rgb)
    color = pytest.importorskip("skimage.color")
    grey = cf.segmentation.grey_image(rgb, channel_axis=-1)
    np.testing.assert_allclose(grey, color.rgb2gray(rgb), rtol=0, atol=1e-15)
    np.testing.assert_array_equal(cf.segmentation.grey_image(np.moveaxis(rgb, -1, 0), channel_axis=0), grey)
    with pytest.raises(cf.ImageError, match="channel_axis = 5 is not an axis"):
        cf.segmentation.grey_image(rgb, channel_axis=5)
    with pytest.raises(cf.ImageError, match="the channel axis has 20 channels"):
        cf.segmentation.grey_image(rgb, channel_axis=0)


def test_nan_pixels_are_refused() -> None:
    image = np.zeros((20, 20))
    image[3, 4] = np.nan
    with pytest.raises(cf.ImageError, match="NaN or infinite values"):
        cf.segment(image)


def test_a_constant_image_is_refused() -> None:
    with pytest.raises(cf.ImageError, match=r"the image is constant \(every pixel is 0.5\)"):
        cf.segment(np.full((20, 20), 0.5))
    with pytest.raises(cf.ImageError, match="constant"):
        edge_indicator(np.ones((20, 20)))


def test_an_initial_contour_outside_the_image_is_refused() -> None:
    image = disk((40, 50), (20, 25), 8).astype(float)
    with pytest.raises(
        cf.InvalidCurveError, match=r"leaves the image: .* the image spans rows 0..39 and columns 0..49"
    ):
        cf.segment(image, np.array([[-5.0, 10.0], [10.0, 10.0], [10.0, 30.0], [-5.0, 30.0]]))
    with pytest.raises(cf.InvalidCurveError, match="leaves the image"):
        cf.segment(image, Seeds([(2.0, 25.0)], radius=5.0))
    with pytest.raises(cf.InvalidParameterError, match="must be at least 2 pixels high"):
        cf.segment(image, Box(10, 10, 5, 30))


@pytest.mark.parametrize("sigma", [-1.0, np.nan, np.inf, "1"])
def test_sigma_out_of_range_is_refused(sigma: object) -> None:
    with pytest.raises(cf.InvalidParameterError, match="sigma"):
        cf.segment(disk((40, 40), (20, 20), 8).astype(float), sigma=sigma)  # type: ignore[arg-type]


def test_a_smoothing_wider_than_half_the_image_is_refused() -> None:
    with pytest.raises(
        cf.InvalidParameterError, match=r"sigma = 25 pixels is more than half the image's smaller side \(40"
    ):
        cf.segment(disk((40, 60), (20, 20), 8).astype(float), sigma=25.0)
    with pytest.raises(
        cf.InvalidParameterError, match=r"sigma = 0\.0 is not allowed: it must be a finite number > 0"
    ):
        edge_indicator(disk((40, 60), (20, 20), 8), sigma=0.0)


@pytest.mark.parametrize("contrast", [0.0, -0.1, np.nan])
def test_lambda_out_of_range_is_refused(contrast: float) -> None:
    with pytest.raises(cf.InvalidParameterError, match="contrast"):
        edge_indicator(disk((40, 40), (20, 20), 8), contrast=contrast)
    with pytest.raises(cf.InvalidParameterError, match="alpha"):
        inverse_gaussian_gradient(disk((40, 40), (20, 20), 8), alpha=contrast)


def test_an_empty_or_misshapen_mask_is_refused() -> None:
    image = disk((40, 50), (20, 25), 8).astype(float)
    with pytest.raises(cf.ImageError, match="the init mask is empty: no pixel is True"):
        cf.segment(image, np.zeros((40, 50), dtype=bool))
    with pytest.raises(
        cf.ImageError, match=r"the init mask has shape \(40, 40\), but the image has shape \(40, 50\)"
    ):
        cf.segment(image, np.ones((40, 40), dtype=bool))


def test_unknown_names_list_the_valid_ones() -> None:
    image = disk((40, 50), (20, 25), 8).astype(float)
    for kwargs, message in [
        ({"model": "snake"}, "unknown model 'snake': choose one of 'chan-vese', 'geodesic'"),
        ({"polarity": "light"}, "unknown polarity 'light': choose one of 'auto', 'bright', 'dark'"),
        ({"objects": "split"}, "unknown objects 'split'"),
        ({"init": "circle"}, "unknown init 'circle': choose one of 'box', 'grid'"),
    ]:
        with pytest.raises(cf.InvalidParameterError, match=message):
            cf.segment(image, **kwargs)  # type: ignore[arg-type]


def test_initial_contours_that_overlap_are_refused() -> None:
    image = disk((40, 60), (20, 30), 12).astype(float)
    with pytest.raises(cf.InvalidRegionError, match="the initial contours must not overlap or touch"):
        cf.segment(image, Seeds([(20, 26), (20, 34)], radius=5.0))


# --- the pieces, against exact values -----------------------------------------------------


def test_region_statistics_are_exact_for_areas_and_for_a_ramp() -> None:
    # Area: the shoelace formula exactly. A ramp I = x has the mean cx over a disk centred at
    # cx; the midpoint rule on the tabulated primitive (quadratic in x, read linearly) is off
    # by at most 1/8 of a pixel's slope per edge, which over the disk's edges averages out to
    # 1.5e-6 here.
    frame = PixelFrame(60, 80)
    cols = np.tile(np.arange(80.0), (60, 1))
    statistics = RegionStatistics(frame, frame.upright(cols))
    angle = np.linspace(0.0, 2.0 * np.pi, 200, endpoint=False)
    x, y = 37.3 + 15.0 * np.cos(angle), 31.9 + 12.0 * np.sin(angle)
    area, integral = statistics.inside(x, y)
    assert area == pytest.approx(cf.Curve(np.column_stack([x, y])).polygon_area, rel=1e-13)
    assert integral / area == pytest.approx(37.3, rel=1e-5)
    inside, outside = statistics.means(x, y)
    total_mean = 79.0 / 2.0  # of the ramp over the whole domain [0, 79]
    assert (inside * area + outside * (frame.area - area)) / frame.area == pytest.approx(
        total_mean, rel=1e-12
    )


def test_region_statistics_agree_with_the_pixels_of_a_random_image() -> None:
    rng = np.random.default_rng(1)
    image = rng.random((60, 80))
    frame = PixelFrame.of(image)
    angle = np.linspace(0.0, 2.0 * np.pi, 300, endpoint=False)
    x, y = 40.0 + 20.0 * np.cos(angle), 30.0 + 15.0 * np.sin(angle)
    inside, _ = RegionStatistics(frame, frame.upright(image)).means(x, y)
    pixels = polygon_pixels(frame.row_col(x, y), image.shape)
    # The interpolant's mean against the pixel centres' (940 of them, values of spread 0.29):
    # sampling error of order 0.29/sqrt(940)/10 at most; measured 1.6e-3.
    assert inside == pytest.approx(float(image[pixels].mean()), abs=3e-3)


def test_region_statistics_of_several_curves_subtract_the_holes() -> None:
    # An annulus (outer radius 15, a clockwise hole of radius 6) and a second disk, their nodes
    # one after another as a region run shows them: area and integral are the sums over the
    # three polygons, the hole's negative; on the ramp I = x the inside mean is the
    # area-weighted mean of the centres (each ring and disk is symmetric about its centre).
    frame = PixelFrame(60, 80)
    statistics = RegionStatistics(frame, frame.upright(np.tile(np.arange(80.0), (60, 1))))
    angle = np.linspace(0.0, 2.0 * np.pi, 240, endpoint=False)

    def ring(cx: float, cy: float, r: float, turn: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
        return cx + r * np.cos(turn * angle), cy + r * np.sin(turn * angle)

    parts = [ring(25.0, 30.0, 15.0), ring(25.0, 30.0, 6.0, -1.0), ring(62.0, 30.0, 8.0)]
    x, y = np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])
    area, integral = statistics.inside(x, y, [240, 240, 240])
    areas = [cf.Curve(np.column_stack(p)).polygon_area for p in parts]  # signed: the hole < 0
    assert areas[1] < 0 and area == pytest.approx(sum(areas), rel=1e-13)
    assert integral / area == pytest.approx((25.0 * (areas[0] + areas[1]) + 62.0 * areas[2]) / area, rel=1e-5)
    # One polygon without the node counts is the same as one count.
    assert statistics.inside(*parts[0]) == statistics.inside(*parts[0], [240])


def test_a_chan_vese_force_takes_the_means_of_the_whole_region_it_is_shown() -> None:
    # Two disks of an image, the force shown both: the means are those of both together, so a
    # node of either disk sees the same force as one region (c_in = 1 with both inside, where
    # either disk alone would leave the other's bright pixels in c_out).
    image = disk((60, 80), (30, 20), 8) | disk((60, 80), (30, 60), 8)
    frame = PixelFrame.of(image)
    force = cf.segmentation.ChanVeseForce(frame, frame.upright(image.astype(float)), speed=2.0)
    angle = np.linspace(0.0, 2.0 * np.pi, 100, endpoint=False)
    x = np.concatenate([20.0 + 10.0 * np.cos(angle), 60.0 + 10.0 * np.cos(angle)])
    y = np.concatenate([29.0 + 10.0 * np.sin(angle), 29.0 + 10.0 * np.sin(angle)])
    force.observe_region(0.0, x, y, np.array([100, 100]))
    assert force.means is not None
    c_in, c_out = force.means
    inside_pixels = 2 * np.pi * 10.0**2
    # Outside both contours the image is 0: only the midpoint rule's error on the tabulated
    # primitive (read linearly between rows of different chords) is left, measured 2.7e-6.
    assert c_out == pytest.approx(0.0, abs=1e-4)
    assert c_in == pytest.approx(image.sum() / inside_pixels, rel=0.02)
    # Alone, the first disk's contour leaves the second's pixels outside.
    force.observe_region(0.0, x[:100], y[:100], np.array([100]))
    assert force.means[1] == pytest.approx(image[:, 40:].sum() / (frame.area - inside_pixels / 2), rel=0.02)


def _bilinear(upright: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """The NumPy reading of an upright image at points of its domain (what the force read
    before it moved into the core)."""
    rows, cols = upright.shape
    i = np.minimum(x.astype(np.intp), cols - 2)
    j = np.minimum(y.astype(np.intp), rows - 2)
    tx, ty = x - i, y - j
    bottom = upright[j, i] + tx * (upright[j, i + 1] - upright[j, i])
    top = upright[j + 1, i] + tx * (upright[j + 1, i + 1] - upright[j + 1, i])
    result: np.ndarray = bottom + ty * (top - bottom)
    return result


def _numpy_means(upright: np.ndarray, x: np.ndarray, y: np.ndarray, nodes: list[int]) -> tuple[float, float]:
    """The region's inside and outside means by the NumPy formulas of the Python force that
    preceded the core's: Green's theorem over the cumulative trapezoid of each row."""
    rows, cols = upright.shape
    primitive = np.zeros_like(upright)
    primitive[:, 1:] = np.cumsum(0.5 * (upright[:, 1:] + upright[:, :-1]), axis=1)
    total = float(np.trapezoid(primitive[:, -1]))
    x, y = np.clip(x, 0.0, cols - 1.0), np.clip(y, 0.0, rows - 1.0)
    ends = np.cumsum(nodes)
    after = np.arange(1, int(ends[-1]) + 1)
    after[ends - 1] = ends - np.asarray(nodes)
    mx, my, dy = 0.5 * (x + x[after]), 0.5 * (y + y[after]), y[after] - y
    area, integral = float(mx @ dy), float(_bilinear(primitive, mx, my) @ dy)
    domain = (rows - 1.0) * (cols - 1.0)
    return integral / area, (total - integral) / (domain - area)


def _numpy_force(
    upright: np.ndarray, means: tuple[float, float], x: np.ndarray, y: np.ndarray, **p: float
) -> np.ndarray:
    """The Chan–Vese force by the NumPy formula of the Python force that preceded the core's."""
    rows, cols = upright.shape
    c_in, c_out = means
    xc, yc = np.clip(x, 0.0, cols - 1.0), np.clip(y, 0.0, rows - 1.0)
    values = _bilinear(upright, xc, yc)
    contrast = max(abs(c_in - c_out), 1e-6 * float(upright.max() - upright.min()))
    region = p["lambda2"] * (values - c_out) ** 2 - p["lambda1"] * (values - c_in) ** 2
    f = p["speed"] * np.clip(region / contrast**2, -1.0, 1.0)
    share = np.minimum(np.hypot(x - xc, y - yc) / p["border"], 1.0)
    result: np.ndarray = f + share * (-p["speed"] - f)
    return result


def _star(rng: np.random.Generator, centre: tuple[float, float], size: float, n: int, turn: float = 1.0):
    """A star-shaped polygon of random radii round ``centre`` (``turn`` −1: clockwise)."""
    angle = turn * np.sort(rng.random(n)) * 2.0 * np.pi
    radius = size * (0.5 + 0.5 * rng.random(n))
    return centre[0] + radius * np.cos(angle), centre[1] + radius * np.sin(angle)


def test_the_core_means_and_force_match_the_numpy_formulas_on_random_images() -> None:
    # Random images and random regions (an outer star reaching out of the image, a star with
    # a star-shaped hole, nodes ordered as a region run shows them): the core's means and
    # force against the NumPy formulas they replaced, to round-off (sums in another order).
    rng = np.random.default_rng(21)
    for trial in range(12):
        rows, cols = int(rng.integers(20, 90)), int(rng.integers(20, 90))
        upright = rng.random((rows, cols)) * (1.0 + 10.0 * trial)
        frame = PixelFrame(rows, cols)
        parts = [
            _star(rng, (0.3 * cols, 0.5 * rows), 0.45 * min(rows, cols), 61),
            _star(rng, (0.7 * cols, 0.5 * rows), 0.25 * min(rows, cols), 40),
            _star(rng, (0.7 * cols, 0.5 * rows), 0.08 * min(rows, cols), 23, turn=-1.0),
        ]
        nodes = [len(p[0]) for p in parts]
        x, y = np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])
        expected = _numpy_means(upright, x, y, nodes)
        got = RegionStatistics(frame, upright).means(x, y, nodes)
        np.testing.assert_allclose(got, expected, rtol=1e-12)
        polarity = POLARITY_CYCLE[trial % 3]
        p = {"speed": 0.5 + rng.random(), "lambda1": rng.random(), "lambda2": rng.random(), "border": 3.0}
        force = cf.segmentation.ChanVeseForce(frame, upright, polarity=polarity, **p)
        force.observe_region(0.0, x, y, nodes)
        ordered = sorted(expected, reverse=polarity == "bright") if polarity != "auto" else list(expected)
        assert force.means is not None
        np.testing.assert_allclose(force.means, ordered, rtol=1e-12)
        # The nodes, and points anywhere round the image (out by up to 6 pixels: the ramp).
        px = np.concatenate([x, rng.uniform(-6.0, cols + 5.0, 200)])
        py = np.concatenate([y, rng.uniform(-6.0, rows + 5.0, 200)])
        values = force(px, py)
        reference = _numpy_force(upright, force.means, px, py, **p)
        np.testing.assert_allclose(values, reference, rtol=1e-12, atol=1e-13 * p["speed"])
        assert (values < -0.999 * p["speed"]).any()


POLARITY_CYCLE = ("auto", "bright", "dark")


def test_a_chan_vese_force_refuses_bad_parameters_with_typed_errors() -> None:
    frame, image = PixelFrame(10, 12), np.arange(120.0).reshape(10, 12)
    for kwargs, message in [
        ({"speed": 0.0}, "speed = 0 is not allowed: the speed must be positive"),
        ({"speed": 1.0, "lambda2": -1.0}, "lambda2 = -1 is not allowed"),
        ({"speed": 1.0, "border": np.inf}, "border = inf is not allowed"),
        ({"speed": 1.0, "polarity": "light"}, "unknown polarity 'light'"),
    ]:
        with pytest.raises(cf.InvalidParameterError, match=message):
            cf.segmentation.ChanVeseForce(frame, image, **kwargs)
    with pytest.raises(cf.InvalidParameterError, match=r"shape \(12, 10\) but the frame \(10, 12\)"):
        cf.segmentation.ChanVeseForce(frame, image.T, speed=1.0)
    with pytest.raises(cf.FieldError, match="at least 2 x 2 pixels"):
        RegionStatistics(PixelFrame(1, 12), image[:1])
    force = cf.segmentation.ChanVeseForce(frame, image, speed=1.0)
    with pytest.raises(cf.InvalidParameterError, match=r"node counts \[2\] add up to 2 but there are 3"):
        force.observe_region(0.0, np.zeros(3), np.ones(3), [2])
    with pytest.raises(cf.InvalidCurveError, match="x has 3 values but y has 2"):
        RegionStatistics(frame, image).means(np.zeros(3), np.zeros(2))
    assert force.means is None


def test_a_chan_vese_force_pickles_without_its_means() -> None:
    import pickle

    image = np.random.default_rng(5).random((20, 30))
    frame = PixelFrame.of(image)
    force = cf.segmentation.ChanVeseForce(frame, image, speed=1.5, lambda1=0.5, polarity="dark", border=2.0)
    x, y = np.array([3.0, 25.0, 25.0, 3.0]), np.array([2.0, 2.0, 15.0, 15.0])
    force.observe_region(0.0, x, y, [4])
    copy = pickle.loads(pickle.dumps(force))
    assert repr(copy) == repr(force) and copy.border == 2.0 and copy.means is None
    copy.observe_region(0.0, x, y, [4])
    assert copy.means == force.means
    np.testing.assert_array_equal(copy(x + 0.3, y - 0.7), force(x + 0.3, y - 0.7))


def test_a_chan_vese_force_in_a_sum_is_shown_the_region_too() -> None:
    # 1·f + 0 is f: the run shows the Chan–Vese term of the sum the region before every step,
    # as it shows the force alone, so the two runs agree to the last bit.
    image = disk((40, 50), (20, 22), 9).astype(float)
    frame = PixelFrame.of(image)
    unit = cf.shapes.circle(60, 4.0)
    curve = cf.Curve(np.column_stack([unit.x + 22.0, unit.y + 19.0]))
    start = RegionStatistics(frame, frame.upright(image)).means(curve.x, curve.y)
    runs, means = [], []
    for wrap in (lambda f: f, lambda f: 1.0 * f + 0.0):
        force = cf.segmentation.ChanVeseForce(frame, frame.upright(image), speed=1.0)
        runs.append(cf.evolve(curve, cf.CurvatureFlow(eps=1.0, force=wrap(force)), dt=0.5, t_end=5.0))
        means.append(force.means)
    # Shown the grown curve before its last step: c_in is 1 (inside the disk) and c_out has
    # lost two thirds of the disk's pixels it had at the start (measured 0.037 against 0.107).
    assert means[0] == means[1] and means[0] is not None
    assert means[0][0] == pytest.approx(1.0, abs=1e-3) and means[0][1] < 0.5 * start[1]
    np.testing.assert_array_equal(runs[0].curves[-1].x, runs[1].curves[-1].x)
    assert runs[0].curves[-1].polygon_area > 2.0 * runs[0].curves[0].polygon_area


def test_polygon_pixels_match_scikit_image() -> None:
    draw = pytest.importorskip("skimage.draw")
    rng = np.random.default_rng(3)
    for _ in range(20):
        angle = np.sort(rng.random(40)) * 2.0 * np.pi
        radius = 5.0 + 35.0 * rng.random(40)
        points = np.column_stack([40.0 + radius * np.sin(angle) + 0.5, 50.0 + radius * np.cos(angle)])
        np.testing.assert_array_equal(polygon_pixels(points, (80, 100)), draw.polygon2mask((80, 100), points))


def test_edge_indicators() -> None:
    # A unit step between columns 19 and 20, smoothed by a Gaussian of σ = 2, has the slope
    # exp(−d²/2σ²)/(σ√(2π)) at the distance d = 1/2 of those columns; scipy's sampled, truncated
    # Gaussian derivative gives g 1.6 % below the continuous value (0.2078 against 0.2111).
    step = np.repeat([[0.0] * 20 + [1.0] * 20], 30, axis=0)
    g = edge_indicator(step, sigma=2.0, contrast=0.1)
    slope = np.exp(-0.25 / 8.0) / (2.0 * np.sqrt(2.0 * np.pi))
    assert g[15, 19] == g[15, 20] == pytest.approx(1.0 / (1.0 + (slope / 0.1) ** 2), rel=0.02)
    assert g[15, 0] == pytest.approx(1.0, abs=1e-6)
    segmentation = pytest.importorskip("skimage.segmentation")
    image = np.random.default_rng(0).random((30, 40))
    np.testing.assert_allclose(
        inverse_gaussian_gradient(image, alpha=50.0, sigma=1.5),
        segmentation.inverse_gaussian_gradient(image, alpha=50.0, sigma=1.5),
        rtol=1e-14,
    )


def test_initial_contours() -> None:
    frame = PixelFrame(50, 70)
    (box,) = initial_contours("box", frame, spacing=2.0)
    # Resampled at equal arc length, the box's corners are cut by at most a node spacing.
    assert box.polygon_area == pytest.approx((49 - 10) * (69 - 10), abs=4 * 2.0**2 / 2)
    assert box.is_counter_clockwise and box.n == round(2 * (50 + 70) / 2.0)
    seeds = initial_contours(Seeds([(20, 30), (30, 50)], radius=4.0), frame, spacing=2.0)
    assert len(seeds) == 2 and all(c.polygon_area == pytest.approx(np.pi * 16, rel=0.01) for c in seeds)
    assert len(initial_contours(Grid(spacing=20.0, radius=4.0), frame, spacing=2.0)) == 2 * 3
    mask = disk((50, 70), (25, 30), 10)
    (outline,) = initial_contours(mask, frame, spacing=1.0)
    # The 0.5-level outline of the pixels: its area is the pixel count, less the corners it cuts.
    assert outline.polygon_area == pytest.approx(mask.sum(), rel=0.02)
    assert (
        intersection_over_union(polygon_pixels(frame.row_col(outline.x, outline.y), frame.shape), mask) == 1.0
    )


# --- the stopping rule -----------------------------------------------------------------------


def test_the_run_stops_once_the_region_stopped_moving_and_not_before() -> None:
    image, _ = noisy_horse(0.25, seed=0, step=2)
    result = cf.segment(image, Seeds([(75, 100)], radius=5.0), refine=False)
    solution = result.solution
    assert solution.stop_reason == cf.StopReason.STATIONARY
    assert solution.times[-1] < 1000.0  # t_end
    # Not before: the contour grew to about 6 times its length before it stopped, and going on
    # from where it stopped, for 200 time units more with the same flow, moves it by less than
    # a pixel anywhere (the labels differ in under 0.1 % of the object's pixels).
    assert solution.length[-1] > 6 * solution.length[0]
    frame = PixelFrame.of(image)
    flow = cf.CurvatureFlow(
        eps=2.0, force=cf.segmentation.ChanVeseForce(frame, frame.upright(_smoothed(image)), speed=2.0)
    )
    more = _going_on(solution.regions[-1].curves[0], flow)
    before, after = result.labels > 0, cf.segmentation.label_mask([more.curves[-1]], frame) > 0
    assert np.count_nonzero(before ^ after) < 1e-3 * before.sum()


def _going_on(curve: cf.Curve, flow: cf.CurvatureFlow) -> cf.Solution:
    """200 time units more from where a segmentation run stopped, with the run's settings."""
    return cf.evolve(
        curve,
        flow,
        scheme="semi-implicit",
        redistribution=cf.Redistribution(omega=1.0),
        dt=1.0,
        t_end=200.0,
    )


def _smoothed(image: np.ndarray) -> np.ndarray:
    from scipy import ndimage

    return np.asarray(ndimage.gaussian_filter(image, 1.0, mode="nearest"))


# --- end to end -------------------------------------------------------------------------------


def per_pixel_bound(truth: np.ndarray, noise: float) -> float:
    """The IoU of deciding each pixel along the boundary by its own value, as the final pass on
    the unsmoothed image does where the contour is straight: a pixel on either side of the
    boundary (length L) is wrong where its noise crosses the midpoint between the means, with
    probability Φ(−0.5 / σn); about 2 Φ L of the area A."""
    measure = pytest.importorskip("skimage.measure")
    wrong = 0.5 * math.erfc(0.5 / noise / math.sqrt(2.0))
    return 1.0 - 2.0 * wrong * float(measure.perimeter(truth)) / float(truth.sum())


def test_chan_vese_segments_the_noisy_horse() -> None:
    # The benchmark's case at half size (164 × 200, noise σ = 0.25, seed 0), grown from one
    # seed: IoU 0.9975 against the horse on 2026-12-22 (0.9975–0.9984 over noise seeds 0–3;
    # 0.9908–0.9923 before the final pass on the unsmoothed image), above the per-pixel
    # bound 0.9953.
    image, truth = noisy_horse(0.25, seed=0, step=2)
    result = cf.segment(image, Seeds([(75, 100)], radius=5.0))
    assert intersection_over_union(result.mask, truth) >= per_pixel_bound(truth, 0.25)
    assert result.stop_reason == cf.StopReason.STATIONARY
    assert result.labels.shape == image.shape and result.labels.dtype == np.int32
    (contour,) = result.contours
    assert contour.shape[1] == 2 and np.all((contour >= 0) & (contour <= np.array(image.shape) - 1))
    assert result.means is not None
    c_in, c_out = result.means
    assert c_in == pytest.approx(0.0, abs=0.05) and c_out == pytest.approx(1.0, abs=0.02)


def test_the_inside_is_the_object_whatever_the_start_encloses() -> None:
    # scikit-image #3183: a start that encloses mostly background turns the background into the
    # "object". Here the object is the bright disk; a seed placed in the background grows
    # into the background with polarity "auto" (the inside is what the start encloses: after
    # 15 time units it holds 10 times the seed's pixels, every one background), and vanishes
    # with polarity "bright" (the inside must be the brighter region), leaving no object.
    image = disk((60, 60), (30, 30), 10).astype(float)
    background_seed = Seeds([(8.0, 8.0)], radius=4.0)
    grown = cf.segment(image, background_seed, polarity="auto", t_end=15.0, refine=False)
    assert grown.mask.sum() > 10 * np.pi * 4.0**2 and not (grown.mask & (image > 0)).any()
    vanished = cf.segment(image, background_seed, polarity="bright")
    assert vanished.first_run.stop_reason == cf.StopReason.COLLAPSED
    assert not vanished.mask.any() and vanished.curves == ()
    # A box round everything shrinks onto the bright disk with either "bright" or "auto".
    for polarity in ("auto", "bright"):
        boxed = cf.segment(image, "box", polarity=polarity)
        assert intersection_over_union(boxed.mask, disk((60, 60), (30, 30), 10)) == 1.0
    darker = cf.segment(1.0 - image, "box", polarity="dark")
    assert intersection_over_union(darker.mask, disk((60, 60), (30, 30), 10)) == 1.0


def test_the_final_pass_keeps_a_one_pixel_strand() -> None:
    # A disk with a strand one pixel wide and 14 long. Smoothed by σ = 0.75 (the refining run)
    # the strand peaks at erf(0.5 / (√2 · 0.75)) = 0.495, below the midpoint of the means, and
    # only its 2 pixels next to the disk stay; the final pass reads the unsmoothed image, whose
    # bilinear interpolant crosses the midpoint half a pixel either side of the strand, and
    # takes all 14, exactly, with noise 0.1 too.
    truth = disk((60, 80), (30, 30), 12)
    truth[30, 41:55] = True
    frame = PixelFrame.of(truth)
    for noise in (0.0, 0.1):
        image = truth + noise * np.random.default_rng(0).standard_normal(truth.shape)
        result = cf.segment(image, Seeds([(30, 30)], radius=4.0))
        _, refined, final = result.runs
        assert final is result.solution and final.times[-1] == 5.0  # 40 steps of dt / 8
        refined_mask = cf.segmentation.masks.region_labels(refined.regions[-1], frame) > 0
        assert refined_mask[30, 41:55].sum() == 2
        assert result.mask[30, 41:55].all() and intersection_over_union(result.mask, truth) == 1.0


def test_a_hole_that_no_contour_passes_is_flipped_open() -> None:
    # A line of background one pixel wide and 6 long inside a disk, as in the horse's tail: the
    # contour grown from a seed sweeps past it, and no topological change can open a hole where
    # no contour goes. The final pass starts with the line flipped (it lowers the energy:
    # speed · |r̄| · A = 2 · 1 · 5.5 against ε L ≈ 0.06 · 12.8 at noise 0.1) and the mask is
    # exact. A box shrinking onto a ring round an island has the same gap: the annulus flipped
    # brings the island with it (0.70, no hole, without).
    truth = disk((60, 60), (30, 30), 20)
    truth[27:33, 30] = False
    for noise in (0.0, 0.1):
        image = truth + noise * np.random.default_rng(0).standard_normal(truth.shape)
        result = cf.segment(image, Seeds([(30, 20)], radius=4.0))
        assert (len(result.region.outer), len(result.region.holes)) == (1, 1)
        assert intersection_over_union(result.mask, truth) == 1.0
    rows, cols = np.mgrid[:80, :80]
    radius = np.hypot(rows - 40.0, cols - 40.0)
    ring = ((radius < 30) & (radius > 18)) | (radius < 8)
    image = ring + 0.1 * np.random.default_rng(0).standard_normal(ring.shape)
    boxed = cf.segment(image, "box", polarity="bright")
    assert (len(boxed.region.outer), len(boxed.region.holes)) == (2, 1)
    # The ring test's bound (measured 0.9990).
    bound = 1.0 - 0.8 * 0.1 / np.sqrt(2.0) * 2 * np.pi * (30 + 18 + 8) / (np.pi * (30**2 - 18**2 + 8**2))
    assert intersection_over_union(boxed.mask, ring) >= bound


def test_a_patch_is_flipped_where_that_lowers_the_energy() -> None:
    # One pixel of region term −r inside a square region: its outline is the diamond through
    # its edges' midpoints (A = 1/2, L = 2√2), flipped to make a hole where speed · r · A > ε L,
    # that is r > 4√2 ε / speed = 0.283 with ε = 0.1, speed 2; and the same for a pixel
    # outside the region preferring the inside, flipped to make an island.
    from curveflow.segmentation.flips import flipped_labels

    inside = np.zeros((40, 40), dtype=bool)
    inside[5:26, 5:26] = True
    for r, flipped in ((0.27, False), (0.30, True)):
        term = np.where(inside, 0.5, -0.5)
        term[15, 15] = -r
        term[33, 33] = r
        result = flipped_labels(inside, term, eps=0.1, speed=2.0)
        changed = np.argwhere(result != inside)
        assert [tuple(p) for p in changed] == ([(15, 15), (33, 33)] if flipped else [])


def test_a_flip_that_meets_another_is_weighed_after_it() -> None:
    # A straight edge (the region's columns 5–14), the pixel just outside it at (15, 15)
    # preferring the inside (r = 0.6) and the one inside diagonal to it, (14, 14), preferring
    # the outside weakly (−0.2); ε = 0.1, speed 2. Flipping (15, 15) alone makes a bump: the
    # outline in its four cells goes from 2 to 4 · √½ (ε ΔL = 0.083) and it gains speed ·
    # (0.6 · 3/4 − 1 · 1/4) = 0.4 (its own quarters in, and an eighth of each of the two
    # outside pixels beside it): ΔE = −0.317. Flipping (14, 14) alone raises E (+0.283), but
    # after the bump it lowers it (both: −0.476). The flips are a descent: the first, then the
    # other weighed again.
    from curveflow.segmentation.flips import _cell_energy, _cell_tables, flipped_labels

    def energy(mask: np.ndarray, term: np.ndarray) -> float:
        padded, t = np.pad(mask, 1).astype(np.intp), np.pad(term, 1)
        code = padded[:-1, :-1] + 2 * padded[:-1, 1:] + 4 * padded[1:, :-1] + 8 * padded[1:, 1:]
        corners = np.stack([t[:-1, :-1], t[:-1, 1:], t[1:, :-1], t[1:, 1:]], axis=-1)
        return float(_cell_energy(code, corners, 0.1, 2.0).sum())

    length, area = _cell_tables()
    # Marching squares of a mask, pixels inside joined through edges only: a cut corner, a
    # straight line, two cut corners where two diagonal pixels are in; the areas inside.
    assert length[[0b0001, 0b0011, 0b0111, 0b1001]] == pytest.approx([0.5**0.5, 1.0, 0.5**0.5, 2.0**0.5])
    assert area.sum(axis=1)[[0, 1, 3, 7, 9, 15]] == pytest.approx([0.0, 0.125, 0.5, 0.875, 0.25, 1.0])
    inside = np.zeros((30, 30), dtype=bool)
    inside[5:25, 5:15] = True
    term = np.where(inside, 1.0, -1.0)
    term[15, 15], term[14, 14] = 0.6, -0.2

    def flipped(*pixels: tuple[int, int]) -> np.ndarray:
        mask = inside.copy()
        for pixel in pixels:
            mask[pixel] = not mask[pixel]
        return mask

    before = energy(inside, term)
    assert energy(flipped((15, 15)), term) - before == pytest.approx(-0.317, abs=1e-3)
    assert energy(flipped((14, 14)), term) - before == pytest.approx(0.283, abs=1e-3)
    assert energy(flipped((15, 15), (14, 14)), term) - before == pytest.approx(-0.476, abs=1e-3)
    result = flipped_labels(inside, term, eps=0.1, speed=2.0)
    assert np.array_equal(result, flipped((15, 15), (14, 14)))


def test_a_mask_s_outlines_give_the_mask_back() -> None:
    # The outlines through the pixel edges' midpoints enclose every pixel centre of the mask and
    # no other: on 50 random masks (half the pixels in, so with lone pixels, diagonal pairs and
    # holes in holes) the labels of their region are the mask, exactly unclipped; clipped to
    # the image, the border's centres lie on the outline and only they may differ.
    from curveflow.segmentation.masks import mask_outlines, region_labels

    rng = np.random.default_rng(0)
    frame = PixelFrame(20, 24)
    inner = np.zeros(frame.shape, dtype=bool)
    inner[1:-1, 1:-1] = True
    for _ in range(50):
        mask = rng.random(frame.shape) < 0.5
        for clip in (False, True):
            curves = mask_outlines(mask, frame, clip=clip)
            region = cf.Region(
                [c for c in curves if c.is_counter_clockwise],
                [c for c in curves if not c.is_counter_clockwise],
            )
            labels = region_labels(region, frame) > 0
            assert np.array_equal(labels[inner], mask[inner])
            assert np.array_equal(labels, mask) or clip


def test_the_final_pass_opens_a_one_pixel_slit_the_smoothing_closed() -> None:
    # A background slit one pixel wide cut L pixels into a disk from its edge, as between the
    # horse's tail strands. The refining run's smoothing closes it (a 1-px line at σ = 0.75
    # peaks under the midpoint), and a contour growing back into a 1-px slit on the unsmoothed
    # image moves at 0.15–0.5 pixel per unit time (the bilinear read at its tip is diluted by
    # the walls): within the final pass's 5 time units, started from the refined contour, it
    # was 1 pixel short at L = 3 (noise 0 and 0.1), 5 at L = 8 (noise 0.1) and 9 at L = 12
    # (noise 0). Flipped on the pixels before the pass, the mask is exact.
    for length in (3, 8, 12):
        truth = disk((70, 70), (35, 35), 20)
        truth[55 - length : 60, 35] = False
        for noise in (0.0, 0.1):
            image = truth + noise * np.random.default_rng(0).standard_normal(truth.shape)
            result = cf.segment(image, Seeds([(35, 25)], radius=4.0))
            assert intersection_over_union(result.mask, truth) == 1.0


def test_the_final_pass_weighs_the_length_by_the_noise() -> None:
    # ε = 3 · speed · σn² / (c_in − c_out)², σn the image's noise: on two halves of levels 0 and
    # 1 with noise 0.2 (the edge along the pixel columns, where the noise's mask is zero; σn the
    # median of 98² responses, to about 1.2 %, σn² to 2.4 %) ε = 3 · 2 · 0.04 = 0.24 within 5 %;
    # the region term is clipped to ±1 and zero at the midpoint.
    from curveflow.segmentation.frame import PixelFrame
    from curveflow.segmentation.masks import region_labels
    from curveflow.segmentation.segmenter import _pixel_terms

    frame = PixelFrame.of(np.zeros((100, 100)))
    # The left half, columns 0 to 49, as a polygon through the pixels' edges.
    region = cf.Region([cf.Curve.from_xy(*frame.xy([-0.5, 99.5, 99.5, -0.5], [-0.5, -0.5, 49.5, 49.5]))])
    truth = region_labels(region, frame) > 0
    assert truth[:, :50].all() and not truth[:, 50:].any()
    image = truth + 0.2 * np.random.default_rng(0).standard_normal(truth.shape)
    terms, eps = _pixel_terms(image, region, frame, speed=2.0, lambda1=1.0, lambda2=1.0, polarity="auto")
    term = terms(*frame.centres()).reshape(image.shape)
    assert eps == pytest.approx(0.24, rel=0.05)
    assert term.max() == 1.0 and term.min() == -1.0
    assert np.all((term > 0) == (image > 0.5 * (image[truth].mean() + image[~truth].mean())))


def test_objects_kept_apart_each_get_their_own_contour_and_label() -> None:
    shape = (50, 80)
    left, right = disk(shape, (25, 20), 9), disk(shape, (25, 58), 12)
    result = cf.segment(
        (left | right).astype(float),
        Seeds([(25, 20), (25, 58)], radius=3.0),
        objects="apart",
        polarity="bright",
    )
    assert len(result.curves) == 2 and set(np.unique(result.labels)) == {0, 1, 2}
    assert intersection_over_union(result.labels == 1, left) >= 0.98
    assert intersection_over_union(result.labels == 2, right) >= 0.98


def test_seeds_kept_apart_in_one_object_are_never_lost() -> None:
    # Two seeds 16 pixels apart in a disk of radius 20: at dt = 1 each front moves 2 pixels a
    # step against a contact distance of 1 pixel, and in the first run's fourth step the
    # fronts went into each other. Before 2026-12-22 the left contour was then dropped as
    # overlap ("vanished" at t = 4) and one contour took the whole disk; now the first run
    # breaks down with its last good state, both contours (152 pixels each, apart), and the
    # refining run (a quarter of the step) grows them on, held apart, to IoU 0.903 of the
    # disk. With dt = 0.25 (a pixel of closing a step) they are held apart throughout: 0.964.
    truth = disk((60, 60), (30, 30), 20)
    seeds = Seeds([(30, 20), (30, 36)], radius=3.0)
    for dt, iou in ((1.0, 0.90), (0.25, 0.96)):
        result = cf.segment(truth.astype(float), seeds, objects="apart", polarity="bright", dt=dt)
        first = result.first_run
        assert first.events == () and set(first.n_curves) == {2}
        if dt == 1.0:
            assert first.stop_reason is None and first.times[-1] == 3.0
        a, b = (c.to_shapely() for c in result.region.curves)
        assert a.intersection(b).area == 0.0 and a.distance(b) > 0.0
        assert set(np.unique(result.labels)) == {0, 1, 2}
        assert result.stop_reason == cf.StopReason.STATIONARY
        assert intersection_over_union(result.mask, truth) >= iou


def test_a_grid_of_circles_finds_every_object() -> None:
    # "Find every object": noisy blobs (128², 11 objects, noise σ = 0.25), small circles every
    # 16 pixels, one region run in which the Chan–Vese means are those of all the circles
    # together: circles on the background vanish, those on an object grow and merge into one
    # contour per object. Every object gets exactly one label, and no label covers background
    # alone. IoU bound: the per-pixel bound of the final pass on the unsmoothed image, 0.9914
    # (measured 2026-12-22: 0.9976; 0.9883 before that pass, whose bound was then that of the
    # smoothed image's noise displacing the contour, 0.973).
    measure = pytest.importorskip("skimage.measure")
    blobs = skimage_data.binary_blobs(length=128, blob_size_fraction=0.2, volume_fraction=0.25, rng=1)
    image = blobs + 0.25 * np.random.default_rng(0).standard_normal(blobs.shape)
    result = cf.segment(image, Grid(spacing=16.0, radius=5.0), polarity="bright")
    objects = measure.label(blobs)
    assert objects.max() == 11 and len(result.region.outer) == 11 and not result.region.holes
    for k in range(1, objects.max() + 1):
        assert len(set(np.unique(result.labels[objects == k])) - {0}) == 1
    for label in range(1, 12):
        assert len(set(np.unique(objects[result.labels == label])) - {0}) == 1
    kinds = {e.kind for e in result.first_run.events}
    assert {"merge", "vanished"} <= kinds
    assert intersection_over_union(result.mask, blobs) >= per_pixel_bound(blobs, 0.25)
    assert result.stop_reason == cf.StopReason.STATIONARY
    with pytest.raises(cf.InvalidParameterError, match="give polarity='bright' or 'dark'"):
        cf.segment(image, "grid")


def test_the_box_finds_every_object_of_noisy_blobs() -> None:
    # Thirteen blobs (128², noise σ = 0.4, the class's hardest level) from the default box:
    # the one contour shrinks onto all of them, growing to about 700 pixels with many turns.
    # Without the bound on the tangential velocity its running sum reached 15–30 pixels per
    # unit time, the scheme's implicit tangential term damped lobes the force pushed out, and
    # eleven of the thirteen objects were dropped by the first run (3926 wrong pixels, IoU
    # 0.32, with no split or vanished event). Each object must be found (at least 90 % of its
    # pixels inside; measured 2026-12-22: 97.5–100 %), and the IoU must reach the per-pixel
    # bound, 0.956 (measured 0.9770; scikit-image's chan_vese with μ 0.05, 0.9788).
    measure = pytest.importorskip("skimage.measure")
    blobs = skimage_data.binary_blobs(length=128, blob_size_fraction=0.15, volume_fraction=0.35, rng=11)
    image = blobs + 0.4 * np.random.default_rng(1).standard_normal(blobs.shape)
    result = cf.segment(image)
    objects = measure.label(blobs)
    assert objects.max() == 13
    for k in range(1, objects.max() + 1):
        assert result.mask[objects == k].mean() >= 0.9
    assert intersection_over_union(result.mask, blobs) >= per_pixel_bound(blobs, 0.4)


def test_circles_on_one_object_merge_into_its_contour() -> None:
    # The grid circles inside a disk of radius 30 (those on the background vanish) meet as they
    # grow: with objects="merge" they become one contour, the gaps they
    # enclose holes that close, and the disk is found exactly (the contour within half a pixel
    # of a digital disk's edge takes every pixel centre inside it).
    truth = disk((80, 80), (40, 40), 30)
    result = cf.segment(truth.astype(float), Grid(spacing=16.0, radius=5.0), polarity="bright")
    kinds = [e.kind for e in result.first_run.events]
    assert kinds.count("merge") >= 1 and "hole created" in kinds
    assert len(result.region.outer) == 1 and not result.region.holes
    assert set(np.unique(result.labels)) == {0, 1}
    assert intersection_over_union(result.mask, truth) == 1.0


def test_a_ring_with_an_island_is_found_with_its_hole() -> None:
    # A ring (radii 18 to 30) round an island (radius 8), noise 0.1: from its own mask (whose
    # hole's outline is now a hole of the region, where it was skipped) and from the grid
    # (circles on the ring merge round the hole), two objects and one hole. IoU bound as in the
    # grid test with σn = 0.1: mean displacement 0.8 × 0.1/√2 = 0.057 pixel over the length
    # 2π(30 + 18 + 8) against the area π(30² − 18² + 8²): 0.990 (measured 0.9980 both ways;
    # 1.0 since the final pass on the unsmoothed image).
    # A box cannot find the hole: a contour shrinking onto the ring never meets itself round
    # the hole, so no topological change makes one (measured 0.70, no event).
    rows, cols = np.mgrid[:80, :80]
    radius = np.hypot(rows - 40.0, cols - 40.0)
    truth = ((radius < 30) & (radius > 18)) | (radius < 8)
    image = truth + 0.1 * np.random.default_rng(0).standard_normal(truth.shape)
    bound = 1.0 - 0.8 * 0.1 / np.sqrt(2.0) * 2 * np.pi * (30 + 18 + 8) / (np.pi * (30**2 - 18**2 + 8**2))
    for init in (truth, Grid()):
        result = cf.segment(image, init, polarity="bright")
        assert (len(result.region.outer), len(result.region.holes)) == (2, 1)
        assert set(np.unique(result.labels)) == {0, 1, 2}
        assert intersection_over_union(result.mask, truth) >= bound
        assert not result.mask[40, 40 + 12] and result.mask[40, 40]  # the hole, the island


def test_the_geodesic_model_finds_a_disk() -> None:
    # The digital disk's edge is where the smoothed step is steepest, between the last pixel
    # centre inside and the first outside: the edge indicator locates it to half a pixel, and
    # the inward balloon (b = −1, weighted by g > 0 at the edge) sets the balance a little
    # inside it. So the contour's equivalent radius is within half a pixel of the disk's
    # (measured 2026-12-22: 0.23 pixel inside with the default contrast 0.05, 0.44 with 0.1).
    truth = disk((60, 60), (30, 30), 15)
    result = cf.segment(truth.astype(float), "box", model="geodesic", balloon=-1.0, sigma=1.0)
    (contour,) = result.curves
    found, expected = np.sqrt(contour.polygon_area / np.pi), np.sqrt(truth.sum() / np.pi)
    assert abs(found - expected) <= 0.5
    assert intersection_over_union(result.mask, truth) >= (1.0 - 0.5 / 15.0) ** 2


def test_the_geodesic_balloon_of_either_sign_ends_on_the_edge_from_its_own_side() -> None:
    # A contour shrinking from the box (b < 0) and one growing from a seed (b > 0) both stop in
    # the edge indicator's valley, within the half pixel it locates the edge to; each is held
    # where the balloon b·g balances the pull c ∇g·N, on the side it came from, so the grown
    # one ends further out (measured: 0.23 pixel inside and 0.09 outside).
    truth = disk((60, 60), (30, 30), 15)
    expected = np.sqrt(truth.sum() / np.pi)
    radii = {}
    for balloon, init in ((-1.0, "box"), (1.0, Seeds([(30, 30)], radius=5.0))):
        result = cf.segment(truth.astype(float), init, model="geodesic", balloon=balloon)
        assert result.stop_reason == cf.StopReason.STATIONARY
        radii[balloon] = np.sqrt(result.curves[0].polygon_area / np.pi)
        assert abs(radii[balloon] - expected) <= 0.5
    assert radii[-1.0] < radii[1.0]


def test_the_geodesic_model_holds_a_noisy_edge_to_a_pixel() -> None:
    # Noise σ_n = 0.2 smoothed by the edge indicator's Gaussian (σ = 1 pixel) keeps a standard
    # deviation σ_n / (2 √π σ) = 0.056; the smoothed unit step's slope at the edge is
    # 1 / (√(2π) σ) = 0.40 per pixel, so the valley moves by 0.14 pixel (one standard deviation)
    # along a normal. Four of them (the largest of ~50 independent stretches of the edge) on top
    # of the half pixel of the clean edge: every node within 1.1 pixels of the circle
    # (measured 2026-12-22, noise seed 0: 0.79 inside to 0.45 outside).
    truth = disk((60, 60), (30, 30), 15)
    image = truth + 0.2 * np.random.default_rng(0).standard_normal(truth.shape)
    result = cf.segment(image, Seeds([(30, 30)], radius=5.0), model="geodesic", balloon=0.5)
    (contour,) = result.curves
    radial = np.hypot(contour.x - 30.0, contour.y - 29.0) - np.sqrt(truth.sum() / np.pi)
    assert np.abs(radial).max() <= 1.1


def test_the_image_border_is_an_edge_to_the_geodesic_model() -> None:
    # A disk cut by the top border, grown from a seed with b > 0: the contour stops at the
    # border (in the wall of g = 0 round the image) instead of leaving the fields' grid; the
    # straight side is then exact in the mask and the arc (π · 15 long) within half a pixel,
    # IoU ≥ 1 − 0.5 · 15π / (π 15² / 2) = 1 − 1/15 (measured 0.989).
    cut = disk((40, 60), (0, 30), 15)
    result = cf.segment(cut.astype(float), Seeds([(5, 30)], radius=3.0), model="geodesic", balloon=1.0)
    assert result.stop_reason == cf.StopReason.STATIONARY
    assert result.curves[0].y.max() <= 39.0 + 2.0  # into the wall's first two pixels at most
    assert intersection_over_union(result.mask, cut) >= 1.0 - 1.0 / 15.0


def test_the_geodesic_run_stops_once_the_contour_stopped_moving_and_not_before() -> None:
    truth = disk((60, 60), (30, 30), 15)
    image = truth + 0.2 * np.random.default_rng(0).standard_normal(truth.shape)
    result = cf.segment(image, Seeds([(30, 30)], radius=5.0), model="geodesic", balloon=0.5, refine=False)
    solution = result.solution
    assert solution.stop_reason == cf.StopReason.STATIONARY and solution.times[-1] < 1000.0
    # Not before: it grew from radius 5 to 15, and going on from where it stopped for 200 time
    # units more with the same flow moves no node by a tenth of a pixel, and the contour on
    # average (area change / length) by under a hundredth: a contour still moving at the rule's
    # tolerance, 0.01 pixel per unit time, would have gone 2 pixels (measured 2026-12-22:
    # stopped at t = 132; 0.047 pixel at most, 0.0054 on average).
    assert solution.length[-1] > 2.5 * solution.length[0]
    frame = PixelFrame.of(image)
    flow = geodesic_flow(
        edge_indicator(image, sigma=1.0, contrast=0.05), frame, eps=2.0, balloon=0.5, attraction=1.0
    )
    stopped = solution.regions[-1].curves[0]
    later = _going_on(stopped, flow).curves[-1]
    stopped = stopped.resample(spacing=0.05)
    gaps = np.hypot(later.x[:, None] - stopped.x[None, :], later.y[:, None] - stopped.y[None, :])
    assert gaps.min(axis=1).max() < 0.1
    assert abs(later.polygon_area - stopped.polygon_area) / stopped.length < 0.01


# --- outputs and the command line ------------------------------------------------------------


def test_curveflow_segment_writes_contours_labels_and_pictures(tmp_path: Path) -> None:
    imageio = pytest.importorskip("imageio.v3")
    truth = disk((60, 80), (30, 40), 15)
    picture = tmp_path / "disk.png"
    rgb = np.repeat((truth * 255).astype(np.uint8)[..., None], 3, axis=2)
    imageio.imwrite(picture, rgb)
    out = tmp_path / "out"
    assert main(["segment", str(picture), "--init", "30,40", "--radius", "4", "--out", str(out)]) == 0
    names = sorted(p.name for p in out.iterdir())
    assert names == [
        "disk-animation.gif",
        "disk-contours.geojson",
        "disk-contours.svg",
        "disk-labels.png",
        "disk-overlay.png",
    ]
    labels = imageio.imread(out / "disk-labels.png")
    assert labels.dtype == np.uint8 and intersection_over_union(labels, truth) == 1.0
    (feature,) = json.loads((out / "disk-contours.geojson").read_text())["features"]
    ring = np.array(feature["geometry"]["coordinates"][0])
    assert np.array_equal(ring[0], ring[-1])
    # [col, row] pairs round the disk of radius 15 at (row 30, col 40): the 0.5 level of its pixels.
    assert np.hypot(ring[:, 0] - 40, ring[:, 1] - 30).mean() == pytest.approx(15.0, abs=0.5)
    assert ET.parse(out / "disk-contours.svg").getroot().get("width") == "80"


def test_curveflow_segment_reports_bad_input(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["segment", str(tmp_path / "missing.png")]) == 2
    assert "missing.png: no such file" in capsys.readouterr().err
    imageio = pytest.importorskip("imageio.v3")
    flat = tmp_path / "flat.png"
    imageio.imwrite(flat, np.full((20, 20), 128, dtype=np.uint8))
    assert main(["segment", str(flat), "--out", str(tmp_path)]) == 2
    assert "the image is constant" in capsys.readouterr().err


GEODESIC_DISK = disk((60, 60), (30, 30), 15)
"""The picture of the geodesic model's command-line tests: a disk of radius 15 pixels."""


def _disk_picture(folder: Path) -> Path:
    imageio = pytest.importorskip("imageio.v3")
    picture = folder / "disk.png"
    imageio.imwrite(picture, (GEODESIC_DISK * 255).astype(np.uint8))
    return picture


def _assert_the_labels_hold_the_disk(labels_png: Path) -> None:
    """As cf.segment with the same parameters: within half a pixel of the disk's edge."""
    labels = pytest.importorskip("imageio.v3").imread(labels_png)
    assert intersection_over_union(labels, GEODESIC_DISK) >= (1.0 - 0.5 / 15.0) ** 2


def test_curveflow_segment_takes_the_geodesic_models_parameters(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    picture = _disk_picture(tmp_path)
    out = tmp_path / "out"
    geodesic = ["--model", "geodesic", "--balloon", "-1", "--contrast", "0.05", "--attraction", "1"]
    assert main(["segment", str(picture), *geodesic, "--dt", "1", "--out", str(out)]) == 0
    _assert_the_labels_hold_the_disk(out / "disk-labels.png")
    capsys.readouterr()
    assert main(["segment", str(picture), "--model", "geodesic", "--edge", "sobel", "--out", str(out)]) == 2
    assert "unknown edge 'sobel': choose one of 'inverse-gaussian', 'rational'" in capsys.readouterr().err
    assert main(["segment", str(picture), "--model", "geodesic", "--contrast", "0", "--out", str(out)]) == 2
    assert "contrast = 0.0 is not allowed: it must be a finite number > 0" in capsys.readouterr().err


def test_a_segment_table_takes_the_geodesic_models_parameters(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    _disk_picture(tmp_path)
    run_file = tmp_path / "disk.toml"
    run_file.write_text('[segment]\nimage = "disk.png"\nmodel = "geodesic"\nballoon = -1.0\n')
    assert main(["run", str(run_file), "--dry-run"]) == 0
    printed = capsys.readouterr().out
    for line in (
        'edge = "rational"',
        "contrast = 0.05",
        "alpha = 100.0",
        "balloon = -1.0",
        "attraction = 1.0",
    ):
        assert line in printed
    assert main(["run", str(run_file), "--out", str(tmp_path / "out")]) == 0
    _assert_the_labels_hold_the_disk(tmp_path / "out" / "disk-labels.png")
    capsys.readouterr()
    assert main(["run", str(run_file), "--set", 'segment.edge="sobel"']) == 2
    assert 'unknown edge "sobel" (allowed: "inverse-gaussian", "rational")' in capsys.readouterr().err
    assert main(["run", str(run_file), "--set", "segment.attraction=-1"]) == 2
    assert "attraction = -1: expected a finite number >= 0" in capsys.readouterr().err


def test_a_run_file_with_a_segment_table(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    imageio = pytest.importorskip("imageio.v3")
    truth = disk((60, 80), (30, 40), 15)
    imageio.imwrite(tmp_path / "disk.png", (truth * 255).astype(np.uint8))
    run_file = tmp_path / "disk.toml"
    run_file.write_text(
        '[segment]\nimage = "disk.png"\ninit = [[30, 40]]\nradius = 4\n[output]\ndir = "out"\n'
    )
    assert main(["run", str(run_file), "--dry-run"]) == 0
    printed = capsys.readouterr().out
    # Every default of cf.segment filled in; the printout is itself a run file.
    assert 'model = "chan-vese"' in printed and "eps = 2.0" in printed and "refine = true" in printed
    resolved = tmp_path / "resolved.toml"
    resolved.write_text(printed)
    assert main(["run", str(resolved), "--out", str(tmp_path / "out")]) == 0
    labels = imageio.imread(tmp_path / "out" / "disk-labels.png")  # [output] name of the printout
    assert intersection_over_union(labels, truth) == 1.0
    capsys.readouterr()
    assert main(["run", str(run_file), "--set", "segment.sigmaa=2"]) == 2
    assert 'unknown key [segment] sigmaa; did you mean "sigma"?' in capsys.readouterr().err
    run_file.write_text('[segment]\nimage = "disk.png"\n[solver]\ndt = 1.0\n')
    assert main(["run", str(run_file)]) == 2
    assert (
        "a segmentation run file has the tables [segment] and [output], not 'solver'"
        in capsys.readouterr().err
    )


def test_a_segmentation_run_is_written_with_its_stop_reason(tmp_path: Path) -> None:
    # The refining run, which the stopping rule ended (the final pass after it is a fixed
    # number of steps, so it ends at its t_end).
    result = cf.segment(disk((40, 50), (20, 25), 9).astype(float))
    _, solution, final = result.runs
    assert result.stop_reason == solution.stop_reason == cf.StopReason.STATIONARY
    assert final is result.solution and final.stop_reason == cf.StopReason.T_END
    with np.load(solution.write(tmp_path / "run.npz")) as arrays:
        assert str(arrays["stop_reason"]) == "stationary"
        assert np.array_equal(arrays["times"], solution.times)


def test_an_init_mask_loses_its_one_pixel_spurs() -> None:
    # A one-pixel spur's outline is two sides a pixel apart, which cross as they move: the run
    # from the raw outline turned inside out (area −50 px² in step 5). Opened, the mask gives the
    # disk's outline, which finds the disk.
    shape = (60, 80)
    truth = disk(shape, (30, 30), 10)
    spur = truth.copy()
    spur[30, 40:60] = True
    result = cf.segment(truth.astype(float), spur, polarity="bright")
    assert result.stop_reason == cf.StopReason.STATIONARY
    assert intersection_over_union(result.mask, truth) == 1.0
    with pytest.raises(cf.ImageError, match="no region wider than two pixels"):
        cf.segment(truth.astype(float), np.eye(60, 80, dtype=bool))
    # The outlines are those of the opened mask: the spur gone, and a 3 × 3 square in the
    # image's corner kept (the border counts as outside, and a corner of 3 × 3 survives it), its
    # outline on the border lines and through the midpoints of its inner sides: 2.5 × 2.5, less
    # the eighth of a pixel its inner corner cuts.
    from curveflow.segmentation.initial import _mask_outlines

    spur[:3, :3] = True
    outlines = _mask_outlines(spur, PixelFrame(*shape))
    assert len(outlines) == 2 and all(c.is_counter_clockwise for c in outlines)
    square = min(outlines, key=lambda c: c.polygon_area)
    assert square.polygon_area == 2.5**2 - 0.125 and square.xy.min(axis=0).tolist() == [0.0, 56.5]
    (full,) = _mask_outlines(truth, PixelFrame(*shape))
    assert max(outlines, key=lambda c: c.polygon_area) == full


def test_the_outlines_of_an_init_mask_are_its_contours_traced_one_by_one() -> None:
    # The outlines are made of all contours at once; the oracle takes them one by one: the
    # opened mask's 0.5 contours (padded, so that the border is outside), less one pixel of
    # the padding, clipped onto the image, the repeated last point and every point equal to
    # the next dropped, contours of fewer than 4 points left out, each reversed. Random masks
    # of blobs with holes, specks, regions cut by the border and one-pixel steps.
    from scipy import ndimage
    from skimage import measure

    from curveflow.segmentation.initial import _mask_outlines

    rng = np.random.default_rng(5)
    checked = 0
    for _ in range(40):
        shape = (int(rng.integers(20, 70)), int(rng.integers(20, 70)))
        mask = ndimage.gaussian_filter(rng.standard_normal(shape), float(rng.uniform(1.0, 3.0))) > 0.05
        square = {"size": 3, "mode": "constant", "cval": False}
        opened = ndimage.maximum_filter(ndimage.minimum_filter(mask, **square), **square)
        if not opened.any():
            continue
        frame = PixelFrame(*shape)
        bounds = np.array([shape[0] - 1.0, shape[1] - 1.0])
        expected = []
        for contour in measure.find_contours(np.pad(opened.astype(float), 1), 0.5):
            if len(contour) < 5:
                continue
            points = np.clip(contour[:-1] - 1.0, 0.0, bounds)
            keep = np.any(points != np.roll(points, -1, axis=0), axis=1)
            if keep.sum() >= 4:
                x, y = frame.xy(points[keep, 0], points[keep, 1])
                expected.append(np.column_stack([x, y])[np.r_[0, len(x) - 1 : 0 : -1]])
        if not any(cf.Curve(e).is_counter_clockwise for e in expected):
            continue
        got = _mask_outlines(mask, frame)
        checked += 1
        assert len(got) == len(expected)
        for curve, xy in zip(got, expected, strict=True):
            assert np.array_equal(curve.xy, xy)
    assert checked >= 30


def test_the_noise_is_estimated_from_the_image_alone() -> None:
    # Gaussian noise of σ 0.02–0.4 on a constant and on a ramp: the estimate within 1.5 % of σ
    # (the median of 300 · 398 responses; measured within 0.8 %). On the horse's mask (contrast
    # 1) its slanted edges and corners answer the mask too, and lift the median by up to 3.4 %
    # at σ ≤ 0.05 (measured): within 4 %. 0 without noise, where only those answer; 0 for an
    # image too narrow for the mask.
    from curveflow.segmentation.images import noise_deviation

    horse = skimage_data.horse().astype(np.float64)
    rows, cols = np.mgrid[0 : horse.shape[0], 0 : horse.shape[1]]
    ramp = 0.01 * rows + 0.003 * cols
    rng = np.random.default_rng(0)
    for sigma in (0.02, 0.05, 0.1, 0.2, 0.4):
        for clean, rel in ((horse, 0.04), (ramp, 0.015), (np.full(horse.shape, 0.5), 0.015)):
            noisy = clean + sigma * rng.standard_normal(horse.shape)
            assert noise_deviation(noisy) == pytest.approx(sigma, rel=rel)
    assert noise_deviation(horse) == 0.0
    assert noise_deviation(ramp) == pytest.approx(0.0, abs=1e-12)
    assert noise_deviation(np.ones((2, 40))) == 0.0


def test_small_blobs_at_low_noise_are_found_exactly() -> None:
    # binary_blobs(128, 0.15, 0.35) of rng 11 and 13 at noise 0.1, from the default box: the
    # label mask is the truth, pixel for pixel (as chan_vese's with μ = 0.05). With the final
    # pass's ε from the noise left about the refined contour's two sides, which counted its
    # wrong pixels as noise (σn / (c_in − c_out) 0.19 and 0.47 here, against the image's own
    # 0.12 and 0.15), one pixel was wrong in each.
    for rng in (11, 13):
        truth = skimage_data.binary_blobs(length=128, blob_size_fraction=0.15, volume_fraction=0.35, rng=rng)
        image = truth + 0.1 * np.random.default_rng(rng - 10).standard_normal(truth.shape)
        result = cf.segment(image, "box", polarity="bright")
        assert int((result.mask != truth).sum()) == 0
