"""Curves in and out of every file format, exactly; bad files name the file, the line and the problem."""

from __future__ import annotations

import dataclasses
import io
import itertools
import json
import re
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import curveflow as cf
from curveflow.io import (
    CURVE_FORMATS,
    CurveFileError,
    MissingDependencyError,
    curve_from_image,
    curve_from_shapely,
    curve_to_shapely,
    read_curve,
    read_solution,
    solution_to_xarray,
    write_curve,
    write_solution,
)

WRITABLE = [fmt for fmt in CURVE_FORMATS if fmt != "image"]


@pytest.fixture(scope="module")
def solution() -> cf.Solution:
    return cf.evolve(
        cf.shapes.ellipse(48),
        cf.CurvatureFlow(eps=1.0, force=0.5),
        redistribution=cf.Redistribution(omega=1.0),
        dt=1e-3,
        t_end=0.02,
        save_every=5,
    )


def irregular_curve() -> cf.Curve:
    """A clockwise curve whose coordinates use all 17 significant digits."""
    rng = np.random.default_rng(7)
    theta = np.sort(rng.uniform(0.0, 2.0 * np.pi, 37))
    r = 1.0 + 0.3 * rng.uniform(size=37)
    return cf.Curve(np.column_stack([r * np.cos(theta), -r * np.sin(theta)]) * 1e3 / 7.0)


@pytest.mark.parametrize("fmt", WRITABLE)
@pytest.mark.parametrize(
    "make", [irregular_curve, lambda: cf.shapes.nonconvex(100)], ids=["irregular", "nonconvex"]
)
def test_write_then_read_gives_the_same_nodes(tmp_path: Path, fmt: str, make: object) -> None:
    curve = make()  # type: ignore[operator]
    path = write_curve(curve, tmp_path / f"curve{CURVE_FORMATS[fmt][0]}")
    back = read_curve(path)
    assert back.n == curve.n
    np.testing.assert_array_equal(back.xy, curve.xy)
    assert back.is_counter_clockwise == curve.is_counter_clockwise


def test_images_can_be_read_but_not_written(tmp_path: Path) -> None:
    curve = cf.shapes.circle(8)
    writable = (
        "csv (.csv), txt (.txt .dat .xy), json (.json), geojson (.geojson), svg (.svg), npy (.npy), "
        "npz (.npz)"
    )
    for name, fmt in (("x.png", None), ("x.TIFF", None), ("x.out", "image")):
        expected = (
            f"cannot write {name!r}: images (.png .jpg .jpeg .tif .tiff .bmp) can be read but not written; "
            f"write the curve as one of {writable}"
        )
        with pytest.raises(cf.InvalidParameterError, match=f"^{re.escape(expected)}$"):
            write_curve(curve, tmp_path / name, format=fmt)
    with pytest.raises(
        cf.InvalidParameterError, match=re.escape("unknown format 'png': choose one of csv, txt,")
    ):
        write_curve(curve, tmp_path / "x.out", format="png")
    assert not list(tmp_path.iterdir())


def test_format_can_be_given_for_any_extension(tmp_path: Path) -> None:
    curve = cf.shapes.circle(8)
    path = write_curve(curve, tmp_path / "nodes.out", format="json")
    assert read_curve(path, format="json") == curve


SQUARE = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]


@pytest.mark.parametrize(
    "text",
    [
        "x,y\n0,0\n2,0\n2,1\n0,1\n",
        "# a comment\n\n0 0\n2 0\n2   1\n0\t1\n0 0\n",
        "x; y\n0; 0\n2; 0\n2; 1\n0; 1\n",
        "  0.0 , 0.0\n2e0,0\n2,1.0\n0,1\n\n",
    ],
    ids=["header", "whitespace-closing-point", "semicolons", "spaces-around-commas"],
)
def test_csv_variants(tmp_path: Path, text: str) -> None:
    path = tmp_path / "square.csv"
    path.write_text(text)
    assert read_curve(path).xy.tolist() == SQUARE


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("x,y\n0,0\n1,0\n1,one\n0,1\n", r"square.csv, line 4: 'one' is not a number"),
        ("0,0\n1,0,5\n1,1\n0,1\n", r"line 2: expected two numbers x and y, got 3"),
        ("0,0\n1,0\nnan,1\n0,1\n", r"line 3: coordinates must be finite"),
        ("x,y\n", r"no data lines"),
        ("0,0\n1,0\n1,1\n", r"at least 4 nodes, got 3"),
        ("0,0\n1,0\n1,0\n1,1\n0,1\n", r"square.csv, lines 2 and 3: nodes 1 and 2 coincide"),
    ],
)
def test_malformed_csv_names_the_line(tmp_path: Path, text: str, message: str) -> None:
    path = tmp_path / "square.csv"
    path.write_text(text)
    with pytest.raises(CurveFileError, match=message) as info:
        read_curve(path)
    assert str(path) in str(info.value)
    assert isinstance(info.value, cf.InputError)


def test_coinciding_nodes_of_a_table_are_named_by_their_lines(tmp_path: Path) -> None:
    why = (
        "remove one of these lines (consecutive nodes must differ; only a last line that repeats the first "
        "node may, it closes the curve and is dropped)"
    )
    path = tmp_path / "dup.csv"
    path.write_text("0,0\n1,0\n1,0\n1,1\n0,1\n0,0\n")
    expected = f"{path}, lines 2 and 3: nodes 1 and 2 coincide at (1.0, 0.0): {why}"
    with pytest.raises(CurveFileError, match=f"^{re.escape(expected)}$"):
        read_curve(path)
    # A header, a comment and a blank line shift the lines away from the node indices.
    path = tmp_path / "dup.txt"
    path.write_text("x y\n# drawn by hand\n0 0\n\n2 0\n2 1.5\n2 1.5\n0 1\n")
    expected = f"{path}, lines 6 and 7: nodes 2 and 3 coincide at (2.0, 1.5): {why}"
    with pytest.raises(CurveFileError, match=f"^{re.escape(expected)}$"):
        read_curve(path)
    # One closing point is dropped; a second one coincides with the first node across the closing segment.
    path.write_text("0 0\n2 0\n2 1\n0 1\n0 0\n0 0\n")
    expected = f"{path}, lines 5 and 1: nodes 4 and 0 coincide at (0.0, 0.0): {why}"
    with pytest.raises(CurveFileError, match=f"^{re.escape(expected)}$"):
        read_curve(path)


def test_json_forms(tmp_path: Path) -> None:
    path = tmp_path / "c.json"
    path.write_text(json.dumps({"x": [0, 2, 2, 0], "y": [0, 0, 1, 1]}))
    assert read_curve(path).xy.tolist() == SQUARE
    path.write_text(json.dumps([*SQUARE, SQUARE[0]]))
    assert read_curve(path).xy.tolist() == SQUARE
    path.write_text(json.dumps({"type": "Polygon", "coordinates": [[*SQUARE, SQUARE[0]]]}))
    assert read_curve(path).xy.tolist() == SQUARE


def assert_refused(path: Path, content: str, message: str) -> None:
    """``content`` written to ``path`` is refused by ``read_curve`` with ``message``."""
    path.write_text(content)
    with pytest.raises(CurveFileError, match=message):
        read_curve(path)


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ('{"x": [0, 1,\n 2', r"line 2, column \d+: invalid JSON"),
        ('{"u": [1]}', r"object has keys \['u'\]"),
        ('{"x": [0, 1], "y": [0]}', r"equal length"),
        ('[[0, 0], [1, "a"], [1, 1], [0, 1]]', r"point 1, y is 'a': expected a finite number"),
        ("[[0, 0], [1], [1, 1], [0, 1]]", r"point 1 is \[1\]: expected \[x, y\]"),
        ("3", r"got int"),
    ],
)
def test_malformed_json(tmp_path: Path, content: str, message: str) -> None:
    assert_refused(tmp_path / "c.json", content, message)


def ring(xy: list[list[float]]) -> list[list[float]]:
    return [*xy, xy[0]]


@pytest.mark.parametrize(
    "document",
    [
        {"type": "Polygon", "coordinates": [ring(SQUARE), ring([[0.5, 0.5], [1, 0.5], [1, 0.7]])]},
        {
            "type": "Feature",
            "properties": {},
            "geometry": {"type": "LineString", "coordinates": ring(SQUARE)},
        },
        {
            "type": "FeatureCollection",
            "features": [
                {"type": "Feature", "properties": {}, "geometry": {"type": "Point", "coordinates": [0, 0]}},
                {
                    "type": "Feature",
                    "properties": {},
                    "geometry": {"type": "Polygon", "coordinates": [ring(SQUARE)]},
                },
            ],
        },
        {"type": "MultiPolygon", "coordinates": [[ring(SQUARE)]]},
    ],
    ids=["polygon-with-hole", "feature-closed-linestring", "collection", "multipolygon"],
)
def test_geojson_geometries(tmp_path: Path, document: dict[str, object]) -> None:
    path = tmp_path / "c.geojson"
    path.write_text(json.dumps(document))
    assert read_curve(path).xy.tolist() == SQUARE


def test_geojson_without_a_polygon(tmp_path: Path) -> None:
    path = tmp_path / "points.geojson"
    path.write_text(
        json.dumps(
            {
                "type": "FeatureCollection",
                "features": [
                    {
                        "type": "Feature",
                        "properties": {},
                        "geometry": {"type": "Point", "coordinates": [0, 0]},
                    },
                    {
                        "type": "Feature",
                        "properties": {},
                        "geometry": {"type": "LineString", "coordinates": [[0, 0], [1, 0], [1, 1]]},
                    },
                ],
            }
        )
    )
    with pytest.raises(
        CurveFileError, match=r"no Polygon or closed LineString \(found a Point, a LineString that"
    ):
        read_curve(path)


def test_json_list_of_curves_index_picks_one(tmp_path: Path) -> None:
    path = tmp_path / "two.json"
    big = [[0, 0], [2, 0], [2, 2], [0, 2]]
    path.write_text(json.dumps([[[0, 0], [1, 0], [1, 1], [0, 1]], ring(big)]))
    assert read_curve(path).xy.tolist() == [[0, 0], [1, 0], [1, 1], [0, 1]]
    assert read_curve(path, index=1).xy.tolist() == big
    assert read_curve(path, index=-1).xy.tolist() == big
    expected = f"{path}: index 2 is out of range (curves in the list: 2)"
    with pytest.raises(CurveFileError, match=f"^{re.escape(expected)}$"):
        read_curve(path, index=2)
    path.write_text(json.dumps([SQUARE, [[0, 0], [1]]]))
    expected = f"{path}: curve 1 of the list, point 1 is [1]: expected [x, y]"
    with pytest.raises(CurveFileError, match=f"^{re.escape(expected)}$"):
        read_curve(path, index=-1)
    path.write_text("3")
    expected = (
        f'{path}: expected {{"x": [...], "y": [...]}}, [[x, y], ...] or a list of curves '
        "[[[x, y], ...], ...], got int"
    )
    with pytest.raises(CurveFileError, match=f"^{re.escape(expected)}$"):
        read_curve(path)


def test_index_picks_a_curve_and_is_checked(tmp_path: Path) -> None:
    path = tmp_path / "two.geojson"
    polygons = [
        {"type": "Polygon", "coordinates": [ring(SQUARE)]},
        {"type": "Polygon", "coordinates": [ring(SQUARE[::-1])]},
    ]
    path.write_text(json.dumps({"type": "GeometryCollection", "geometries": polygons}))
    assert read_curve(path, index=-1).xy.tolist() == SQUARE[::-1]
    expected = "index 2 is out of range (polygons and closed line strings: 2)"
    with pytest.raises(CurveFileError, match=re.escape(expected)):
        read_curve(path, index=2)


SVG = '<svg xmlns="http://www.w3.org/2000/svg">{}</svg>'


def test_svg_polygon_keeps_its_vertices_with_y_flipped(tmp_path: Path) -> None:
    path = tmp_path / "c.svg"
    path.write_text(SVG.format('<path d="M 0 0 L 5 5"/><polygon points="0,0 2,0 2,-1 0,-1"/>'))
    curve = read_curve(path)
    assert curve.xy.tolist() == SQUARE
    assert curve.is_counter_clockwise
    assert read_curve(path, n=12).n == 12


def test_svg_zero_coordinates_are_not_negative_zeros(tmp_path: Path) -> None:
    path = tmp_path / "c.svg"
    path.write_text(SVG.format('<polygon points="0,0 2,0 2,-1 0,-1"/>'))
    assert not np.signbit(read_curve(path).y).any()
    path.write_text(SVG.format('<path d="M 0 0 Q 1 -1 2 0 L 2 1 L 0 1 Z"/>'))
    start = read_curve(path, n=40).y[0]
    assert start == 0.0
    assert not np.signbit(start)
    written = write_curve(cf.Curve(SQUARE), tmp_path / "w.svg").read_text()
    assert 'd="M 0.0,0.0 L 2.0,0.0 L 2.0,-1.0 L 0.0,-1.0 Z"' in written
    assert not np.signbit(read_curve(tmp_path / "w.svg").y).any()


def test_svg_curved_path_is_sampled_by_arc_length(tmp_path: Path) -> None:
    path = tmp_path / "c.svg"
    path.write_text(SVG.format('<circle cx="1" cy="-2" r="2"/>'))
    for n, curve in ((200, read_curve(path)), (64, read_curve(path, n=64))):
        assert curve.n == n
        radius = np.hypot(curve.x - 1.0, curve.y - 2.0)
        np.testing.assert_allclose(radius, 2.0, rtol=1e-9)
        np.testing.assert_allclose(curve.segment_lengths, curve.length / n, rtol=1e-3)


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (
            SVG.format('<path d="M 0 0 L 1 0 L 1 1"/><polyline points="0,0 1,1 2,0"/>'),
            "no closed path among its 2",
        ),
        ("<svg><path d=", "cannot parse the SVG"),
    ],
)
def test_svg_errors(tmp_path: Path, content: str, message: str) -> None:
    assert_refused(tmp_path / "c.svg", content, message)


def test_numpy_files(tmp_path: Path) -> None:
    np.save(tmp_path / "c.npy", np.array(ring(SQUARE)))
    assert read_curve(tmp_path / "c.npy").xy.tolist() == SQUARE
    np.save(tmp_path / "bad.npy", np.zeros((4, 3)))
    with pytest.raises(CurveFileError, match=r"expected an \(n, 2\) array .* got shape \(4, 3\)"):
        read_curve(tmp_path / "bad.npy")
    np.savez(tmp_path / "xy.npz", xy=np.array(SQUARE))
    assert read_curve(tmp_path / "xy.npz").xy.tolist() == SQUARE
    np.savez(tmp_path / "other.npz", a=np.zeros(3), b=np.zeros(3))
    with pytest.raises(CurveFileError, match="expected arrays 'x' and 'y' or 'xy', found a, b"):
        read_curve(tmp_path / "other.npz")


def disk_image(radius: float, size: int = 101) -> np.ndarray:
    c = (size - 1) / 2
    rows, cols = np.mgrid[0:size, 0:size]
    return ((rows - c) ** 2 + (cols - c) ** 2 < radius**2).astype(np.uint8) * 255


def test_image_contour(tmp_path: Path) -> None:
    skimage_io = pytest.importorskip("skimage.io")
    path = tmp_path / "disk.png"
    skimage_io.imsave(path, disk_image(30.0), check_contrast=False)
    curve = read_curve(path)
    assert curve.is_counter_clockwise
    assert abs(curve.polygon_area / (np.pi * 30.0**2) - 1.0) < 0.02
    np.testing.assert_allclose(curve.xy.mean(axis=0), [50.0, 50.0], atol=0.1)
    rgb = np.repeat(disk_image(30.0)[..., None], 3, axis=2)
    assert curve_from_image(rgb) == curve


def test_image_without_a_contour_at_the_level(tmp_path: Path) -> None:
    skimage_io = pytest.importorskip("skimage.io")
    path = tmp_path / "disk.png"
    skimage_io.imsave(path, disk_image(30.0), check_contrast=False)
    with pytest.raises(CurveFileError, match=r"disk.png: no closed contour at level 2 \(.* span 0..1"):
        read_curve(path, level=2.0)
    with pytest.raises(cf.InvalidCurveError, match="touching the image border"):
        curve_from_image(np.ones((20, 20)) - np.eye(20))


def test_image_picks_the_longest_closed_contour() -> None:
    image = np.zeros((60, 120))
    image[10:50, 10:50] = 1.0
    image[20:30, 70:80] = 1.0
    curve = curve_from_image(image)
    assert curve.x.max() < 60


def test_shapely_round_trip() -> None:
    shapely = pytest.importorskip("shapely")
    curve = irregular_curve()
    assert curve_from_shapely(curve_to_shapely(curve)) == curve
    assert cf.Curve.from_shapely(curve.to_shapely(kind="ring")) == curve
    assert cf.Curve.from_shapely(shapely.LineString(ring(SQUARE))).xy.tolist() == SQUARE
    assert curve.to_shapely().area == pytest.approx(abs(curve.polygon_area), rel=1e-12)
    with pytest.raises(cf.InvalidCurveError, match="got Point"):
        cf.Curve.from_shapely(shapely.Point(0, 0))
    with pytest.raises(cf.InvalidParameterError, match="unknown kind 'line'"):
        curve.to_shapely(kind="line")


def test_file_errors(tmp_path: Path) -> None:
    with pytest.raises(CurveFileError, match=r"missing\.csv: no such file"):
        read_curve(tmp_path / "missing.csv")
    with pytest.raises(CurveFileError, match=r"extension '\.xyz'"):
        read_curve(tmp_path / "c.xyz")
    (tmp_path / "c.csv").write_bytes(b"\xff\xfe0,0\n")
    with pytest.raises(CurveFileError, match="not a UTF-8 text file"):
        read_curve(tmp_path / "c.csv")
    with pytest.raises(cf.InvalidParameterError, match="option 'level' does not apply to csv files"):
        read_curve(tmp_path / "c.csv", level=0.5)
    with pytest.raises(cf.InvalidParameterError, match="n = 2 is not allowed"):
        read_curve(tmp_path / "c.svg", n=2)
    with pytest.raises(cf.InvalidParameterError, match=r"'c\.png': images .* can be read but not written"):
        write_curve(cf.shapes.circle(8), tmp_path / "c.png")


def test_missing_optional_library_says_what_to_install(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = tmp_path / "c.svg"
    path.write_text(SVG.format('<circle cx="0" cy="0" r="1"/>'))
    monkeypatch.setitem(sys.modules, "svgpathtools", None)
    with pytest.raises(
        MissingDependencyError, match=r'reading SVG needs the package svgpathtools.*"curveflow\[io\]"'
    ):
        read_curve(path)


def test_solution_npz_round_trip(tmp_path: Path, solution: cf.Solution) -> None:
    path = solution.write(tmp_path / "run.npz")
    back = read_solution(path)
    np.testing.assert_array_equal(back.times, solution.times)
    for name in ("area", "polygon_area", "length", "spacing_ratio", "iterations", "isoperimetric_ratio"):
        np.testing.assert_array_equal(getattr(back, name), getattr(solution, name))
    assert back.curves == solution.curves
    # Stats compare their counters and the per-step solves (an array, which the generated == broke on).
    assert back.stats == solution.stats and hash(back.stats) == hash(solution.stats)
    shorter = dataclasses.replace(back.stats, step_solves=back.stats.step_solves[:-1])
    assert shorter != solution.stats
    assert (back.stop_reason, back.reoriented, back.scheme) == (solution.stop_reason, False, "higher-order")
    assert back.flow == "CurvatureFlow(eps=1.0, force=0.5)"
    assert read_curve(path, index=-1) == solution.curves[-1]


def _adaptive_run() -> cf.Solution:
    """The explicit scheme on a circle with 2 % radial noise, adaptively to 0.2 with a save at
    0.05: 306 steps, 59 attempts rejected on their error estimate (measured; 520 and 1 with error
    per step, 254 and 13 before the explicit scheme propagated its local extrapolation)."""
    radius = 1.0 + 0.02 * np.random.default_rng(1).standard_normal((200, 1))
    curve = cf.Curve(cf.shapes.circle(200).xy * radius)
    return cf.evolve(
        curve,
        cf.CurvatureFlow(eps=1.0, force=0.5),
        scheme="explicit",
        t_end=0.2,
        save_at=[0.05],
        save_every=20,
    )


def test_an_adaptive_solution_keeps_its_step_sizes_rejections_and_settings_in_files(tmp_path: Path) -> None:
    sol = _adaptive_run()
    assert sol.stats.rejected == {"error": 59} and len(sol.stats.step_sizes) == sol.stats.steps == 306
    assert sol.settings == {
        "flow": "CurvatureFlow(eps=1.0, force=0.5)",
        "scheme": "explicit",
        "dt": None,
        "rtol": 1e-3,
        "atol": 1e-6,
        "t_end": 0.2,
        "save_every": 20,
        "save_at": [0.05],
    }
    back = read_solution(sol.write(tmp_path / "run.npz"))
    assert back == sol  # Stats compare step sizes and rejections too
    assert np.array_equal(back.stats.step_sizes, sol.stats.step_sizes)
    assert back.stats.rejected == {"error": 59}
    assert back.settings == sol.settings
    assert np.sum(back.stats.step_sizes) == pytest.approx(0.2, rel=1e-14)
    xr = pytest.importorskip("xarray")
    pytest.importorskip("netCDF4")
    with xr.open_dataset(sol.write(tmp_path / "run.nc")) as ds:
        assert np.array_equal(ds["step_sizes"].values, sol.stats.step_sizes)
        assert json.loads(ds.attrs["rejected"]) == {"error": 59}
        assert json.loads(ds.attrs["settings"]) == sol.settings
    # A fixed-step run has no step sizes and no rejections, and its file says dt.
    fixed = read_solution(
        cf.evolve(cf.shapes.circle(16), cf.CurvatureFlow(), dt=0.01, t_end=0.02).write(tmp_path / "f.npz")
    )
    assert len(fixed.stats.step_sizes) == 0 and fixed.stats.rejected == {} and fixed.settings["dt"] == 0.01


@pytest.mark.parametrize(
    ("member", "value", "message"),
    [
        ("step_sizes", np.ones(3), r"member 'step_sizes' has 3 entries .* but 'steps' is 306"),
        ("step_sizes", -np.ones(306), r"smallest -1.* one step size > 0 per step"),
        ("rejected", json.dumps({"tired": 2}), r"member 'rejected' is \{'tired': 2\}: expected counts >= 0"),
        ("rejected", json.dumps({"error": -1}), "expected counts >= 0 of the reasons error, convergence"),
        ("settings", "not json", "member 'settings' is not JSON"),
        ("settings", "[1, 2]", r"member 'settings' is \[1, 2\]: expected a JSON object"),
    ],
)
def test_bad_adaptive_members_are_refused(tmp_path: Path, member: str, value: Any, message: str) -> None:
    with np.load(_adaptive_run().write(tmp_path / "run.npz")) as archive:
        members = dict(archive)
    members[member] = np.asarray(value)
    np.savez(tmp_path / "bad.npz", **members)
    with pytest.raises(CurveFileError, match=message):
        read_solution(tmp_path / "bad.npz")


def test_solution_csv_has_the_diagnostics_exactly(tmp_path: Path, solution: cf.Solution) -> None:
    path = write_solution(solution, tmp_path / "run.csv")
    table = np.genfromtxt(path, delimiter=",", names=True)
    assert table.dtype.names == (
        "time",
        "area",
        "polygon_area",
        "length",
        "isoperimetric_ratio",
        "spacing_ratio",
        "solves",
    )
    np.testing.assert_array_equal(table["time"], solution.times)
    np.testing.assert_array_equal(table["area"], solution.area)
    np.testing.assert_array_equal(table["isoperimetric_ratio"], solution.isoperimetric_ratio)
    np.testing.assert_array_equal(table["solves"], solution.iterations)


@pytest.mark.parametrize("suffix", [".geojson", ".svg"])
def test_solution_curves_read_back_exactly(tmp_path: Path, solution: cf.Solution, suffix: str) -> None:
    path = write_solution(solution, tmp_path / f"run{suffix}")
    for k, curve in enumerate(solution.curves):
        assert read_curve(path, index=k) == curve
    if suffix == ".geojson":
        features = json.loads(path.read_text())["features"]
        assert [f["properties"]["time"] for f in features] == solution.times.tolist()


def test_xarray_and_netcdf(tmp_path: Path, solution: cf.Solution) -> None:
    xr = pytest.importorskip("xarray")
    pytest.importorskip("netCDF4")
    ds = solution.to_xarray()
    assert dict(ds.sizes) == {
        "time": len(solution),
        "node": 48,
        "step": solution.stats.steps,
        "adaptive_step": 0,
    }
    assert ds.attrs["stop"] == "t_end"
    assert solution_to_xarray(solution).identical(ds)
    path = solution.write(tmp_path / "run.nc")
    with xr.open_dataset(path) as back:
        np.testing.assert_array_equal(back["x"].values, np.array([c.x for c in solution.curves]))
        np.testing.assert_array_equal(back["area"].values, solution.area)
        np.testing.assert_array_equal(back["time"].values, solution.times)
        assert back.attrs["scheme"] == "higher-order"


def test_solution_write_needs_a_known_extension(tmp_path: Path, solution: cf.Solution) -> None:
    with pytest.raises(
        cf.InvalidParameterError, match=r"cannot write a solution to .*run.txt.*\.npz \(npz\)"
    ):
        solution.write(tmp_path / "run.txt")
    with pytest.raises(CurveFileError, match="no such file"):
        read_solution(tmp_path / "none.npz")
    np.savez(tmp_path / "curve.npz", x=np.zeros(4), y=np.ones(4))
    with pytest.raises(CurveFileError, match="not a curveflow solution"):
        read_solution(tmp_path / "curve.npz")


SQUARE_LINES = "0 0\n2 0\n2 1\n0 1\n"


@pytest.mark.parametrize(
    ("first", "nodes"),
    [
        ("\ufeff5 5\n", [[5.0, 5.0], *SQUARE]),
        ("\ufeffx,y\n", SQUARE),
        ("-x -y\n", SQUARE),
        ("# a comment first\nx y\n", SQUARE),
    ],
    ids=["bom-data", "bom-header", "signed-words-header", "header-after-comment"],
)
def test_csv_first_line_is_a_header_only_when_it_does_not_start_with_a_number(
    tmp_path: Path, first: str, nodes: list[list[float]]
) -> None:
    path = tmp_path / "c.csv"
    path.write_bytes((first + SQUARE_LINES).encode("utf-8"))
    assert read_curve(path).xy.tolist() == nodes


@pytest.mark.parametrize(
    ("first", "message"),
    [
        ("5 5 # first point", r"line 1: a comment after the numbers \(comments go on a line of their own\)"),
        ("0x1 0", r"line 1: '0x1' is not a number"),
        ("0,,0", r"line 1: an empty field"),
        (",0,0", r"line 1: an empty field"),
        ("1_000 0", r"line 1: '1_000' is not a number"),
        ("nan 0", r"line 1: coordinates must be finite"),
    ],
)
def test_csv_first_line_starting_with_a_number_is_checked_as_data(
    tmp_path: Path, first: str, message: str
) -> None:
    path = tmp_path / "c.csv"
    path.write_text(first + "\n" + SQUARE_LINES)
    with pytest.raises(CurveFileError, match=message) as info:
        read_curve(path)
    if "finite" not in message:
        assert "a first line that starts with a number is data, not a header" in str(info.value)
    path.write_text("x y\n" + SQUARE_LINES + first + "\n")
    with pytest.raises(CurveFileError, match=message.replace("line 1", "line 6")):
        read_curve(path)


@pytest.mark.parametrize(
    ("document", "message"),
    [
        ({"type": "Polygon", "coordinates": 5}, r"""the Polygon's "coordinates" must be a list, got int"""),
        (
            {"type": "Polygon", "coordinates": {"a": 1}},
            r"""Polygon's "coordinates" must be a list, got dict""",
        ),
        (
            {"type": "Polygon", "coordinates": [5]},
            r"coordinates\[0\] \(a Polygon's exterior ring\) must be a list",
        ),
        (
            {"type": "MultiPolygon", "coordinates": 5},
            r"""MultiPolygon's "coordinates" must be a list, got int""",
        ),
        (
            {"type": "MultiPolygon", "coordinates": [5]},
            r"coordinates\[0\]: a MultiPolygon's polygons must be",
        ),
        ({"type": "LineString", "coordinates": 5}, r"""LineString's "coordinates" must be a list, got int"""),
        ({"type": "FeatureCollection", "features": 5}, r""""features" must be a list, got int"""),
        ({"type": "FeatureCollection"}, r""""features" must be a list, got nothing"""),
        ({"type": "GeometryCollection", "geometries": 5}, r""""geometries" must be a list, got int"""),
        (
            {
                "type": "FeatureCollection",
                "features": [
                    {"type": "Feature", "geometry": {"type": "Point", "coordinates": [0, 0]}},
                    {
                        "type": "Feature",
                        "geometry": {"type": "Polygon", "coordinates": [ring([[0, 0], [1, "a"]])]},
                    },
                ],
            },
            r"features\[1\]\.geometry\.coordinates\[0\] \(a Polygon's exterior ring\), point 1, y is 'a'",
        ),
    ],
)
def test_geojson_of_the_wrong_structure_names_the_member(
    tmp_path: Path, document: dict[str, object], message: str
) -> None:
    path = tmp_path / "c.geojson"
    path.write_text(json.dumps(document))
    with pytest.raises(CurveFileError, match=message) as info:
        read_curve(path)
    assert str(info.value).startswith(str(path))


def test_geojson_positions_may_carry_an_altitude_plain_json_pairs_may_not(tmp_path: Path) -> None:
    path = tmp_path / "c.geojson"
    path.write_text(json.dumps({"type": "Polygon", "coordinates": [ring([[*p, 7.0] for p in SQUARE])]}))
    assert read_curve(path).xy.tolist() == SQUARE
    path = tmp_path / "c.json"
    path.write_text(json.dumps([[*p, 7.0] for p in SQUARE]))
    with pytest.raises(CurveFileError, match=r"the list, point 0 is \[0\.0, 0\.0, 7\.0\]: expected \[x, y\]"):
        read_curve(path)


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ("[[0, 0], [" + "9" * 400 + ", 0], [1, 1], [0, 1]]", r"point 1, x is an integer of about 400 digits"),
        ("[" * 100_000 + "]" * 100_000, r"invalid JSON: arrays or objects are nested too deeply"),
        ("[[0, 0], [" + "9" * 5000 + ", 0], [1, 1], [0, 1]]", r"invalid JSON: Exceeds the limit"),
    ],
    ids=["huge-integer", "deep", "too-many-digits"],
)
def test_json_overflow_and_nesting(tmp_path: Path, content: str, message: str) -> None:
    assert_refused(tmp_path / "c.json", content, message)


def test_deeply_nested_geojson_collections(tmp_path: Path) -> None:
    depth = sys.getrecursionlimit() + 10
    polygon = json.dumps({"type": "Polygon", "coordinates": [ring(SQUARE)]})
    path = tmp_path / "c.geojson"
    path.write_text('{"type": "GeometryCollection", "geometries": [' * depth + polygon + "]}" * depth)
    with pytest.raises(CurveFileError, match="nested too deeply"):
        read_curve(path)


def test_deeply_nested_geojson_that_parsed_is_refused_too() -> None:
    """JSON decoders may nest deeper than Python calls (3.12 counts C levels apart)."""
    from curveflow.io import _geojson_points

    document: dict[str, object] = {"type": "Polygon", "coordinates": [ring(SQUARE)]}
    for _ in range(sys.getrecursionlimit() + 10):
        document = {"type": "GeometryCollection", "geometries": [document]}
    with pytest.raises(CurveFileError, match="collections are nested too deeply"):
        _geojson_points(document, 0)


def write_zip(path: Path, members: dict[str, bytes]) -> Path:
    import zipfile

    with zipfile.ZipFile(path, "w") as archive:
        for name, data in members.items():
            archive.writestr(name, data)
    return path


def test_numpy_files_that_are_not_coordinate_arrays(tmp_path: Path) -> None:
    (tmp_path / "empty.npy").write_bytes(b"")
    (tmp_path / "empty.npz").write_bytes(b"")
    (tmp_path / "text.npy").write_text("0 0\n1 0\n")
    np.save(tmp_path / "complex.npy", np.array(SQUARE) * (1 + 1j))
    np.save(tmp_path / "void.npy", np.zeros((4, 2), dtype="V8"))
    np.save(tmp_path / "records.npy", np.zeros(4, dtype=[("x", float), ("y", float)]))
    with (tmp_path / "renamed.npy").open("wb") as fh:
        np.savez(fh, xy=np.array(SQUARE))
    np.savez(tmp_path / "text.npz", x=np.array(list("abcd")), y=np.array(list("abcd")))
    np.savez(tmp_path / "objects.npz", x=np.array([0, 2, 2, 0], dtype=object), y=np.zeros(4))
    write_zip(tmp_path / "readme.npz", {"readme.txt": b"hello"})
    write_zip(tmp_path / "garbage.npz", {"x.npy": b"\x93NUMPY garbage", "y.npy": b"\x93NUMPY garbage"})
    cases = {
        "empty.npy": "the file is empty",
        "empty.npz": "the file is empty",
        "text.npy": r"not a NumPy \.npy file \(it does not start with the \.npy header\)",
        "complex.npy": r"the array holds complex numbers \(dtype complex128\), not real numbers",
        "void.npy": r"the array holds records or raw bytes \(dtype \|V8\)",
        "records.npy": r"the array holds records or raw bytes",
        "renamed.npy": r"this is an \.npz archive, not an \.npy array: rename it to \.npz",
        "text.npz": r"member 'x' holds text \(dtype <U1\), not real numbers",
        "objects.npz": r"member 'x' cannot be read as a NumPy array: Object arrays cannot be loaded",
        "readme.npz": r"member 'readme.txt' is not a NumPy array \(\.npy\)",
        "garbage.npz": r"member 'x' cannot be read as a NumPy array",
    }
    for name, message in cases.items():
        with pytest.raises(CurveFileError, match=f"{name}: {message}"):
            read_curve(tmp_path / name)


def test_index_other_than_0_for_a_file_of_one_curve(tmp_path: Path) -> None:
    (tmp_path / "list.json").write_text(json.dumps(SQUARE))
    (tmp_path / "xy.json").write_text(json.dumps({"x": [0, 2, 2, 0], "y": [0, 0, 1, 1]}))
    np.savez(tmp_path / "flat.npz", x=np.array([0.0, 2, 2, 0]), y=np.array([0.0, 0, 1, 1]))
    np.savez(tmp_path / "xy.npz", xy=np.array(SQUARE))
    for name in ("list.json", "xy.json", "flat.npz", "xy.npz"):
        assert read_curve(tmp_path / name, index=-1).xy.tolist() == SQUARE
        with pytest.raises(
            CurveFileError, match=rf"{name}: index 1 is out of range: the file holds one curve"
        ):
            read_curve(tmp_path / name, index=1)


def test_tiny_images_are_refused(tmp_path: Path) -> None:
    with pytest.raises(
        cf.InvalidParameterError, match=r"the image is 1 × 50 pixels: a contour needs at least 2 × 2"
    ):
        curve_from_image(np.zeros((1, 50)))
    skimage_io = pytest.importorskip("skimage.io")
    skimage_io.imsave(tmp_path / "dot.png", np.zeros((1, 1), dtype=np.uint8), check_contrast=False)
    with pytest.raises(CurveFileError, match=r"dot.png: the image is 1 × 1 pixels"):
        read_curve(tmp_path / "dot.png")


def test_integer_images_of_any_type_give_the_picture_s_contour() -> None:
    reference = curve_from_image(disk_image(30.0))
    mask = disk_image(30.0) > 0
    for image in (mask, mask.astype(int), mask.astype(np.int64) * 255, mask.astype(np.int16) - 1):
        assert curve_from_image(image) == reference
    with pytest.raises(
        cf.InvalidCurveError,
        match=r"grey values, int64 values scaled from their range 0\.\.255 to \[0, 1\], span 0\.\.1",
    ):
        curve_from_image(mask.astype(np.int64) * 255, level=2.0)
    with pytest.raises(
        cf.InvalidCurveError, match=r"grey values, floating-point values as given, span 0\.\.3"
    ):
        curve_from_image(mask * 3.0, level=5.0)
    with pytest.raises(cf.InvalidParameterError, match="NaN or infinite values"):
        curve_from_image(np.where(mask, np.nan, 0.0))


def test_unreadable_image_leaves_no_file_open(tmp_path: Path) -> None:
    import gc
    import warnings

    pytest.importorskip("imageio")
    (tmp_path / "empty.png").write_bytes(b"")
    (tmp_path / "junk.png").write_bytes(b"not a picture at all")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        with pytest.raises(CurveFileError, match=r"empty.png: the file is empty"):
            read_curve(tmp_path / "empty.png")
        with pytest.raises(
            CurveFileError, match=r"junk.png: cannot read the image: damaged, or not a \.png image"
        ):
            read_curve(tmp_path / "junk.png")
        gc.collect()
    assert [w for w in caught if issubclass(w.category, ResourceWarning)] == []


@pytest.fixture()
def saved_run(tmp_path: Path, solution: cf.Solution) -> dict[str, np.ndarray]:
    with np.load(solution.write(tmp_path / "run.npz")) as archive:
        return {key: archive[key] for key in archive}


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"times": None}, r"not a curveflow solution \(missing times\)"),
        (
            {"stop": np.array("bogus")},
            r"member 'stop' is 'bogus': expected one of t_end, collapsed, callback",
        ),
        ({"steps": np.array([1, 2])}, r"member 'steps' must be a single integer, got int64 of shape \(2,\)"),
        ({"steps": np.array(-3)}, r"member 'steps' is -3: a count is not negative"),
        ({"times": np.array([0.0, 1.0])}, r"member 'x' holds 5 saved states but 'times' has 2"),
        ({"times": np.array([[0.0]])}, r"member 'times' has shape \(1, 1\), expected \(n,\)"),
        ({"area": np.zeros(3)}, r"member 'area' has shape \(3,\), expected \(5,\)"),
        ({"length": np.full(5, np.nan)}, r"member 'length' has NaN or infinite values"),
        ({"x": np.array(list("abcde"))}, r"member 'x' holds text \(dtype <U1\), not real numbers"),
        ({"y": np.zeros((5, 3))}, r"member 'y' has shape \(5, 3\), expected \(5, 48\)"),
        ({"solves": np.full(5, 1.5)}, r"member 'solves' must be \(5,\) integers, got float64"),
        ({"step_solves": np.array([1, 2])}, r"member 'step_solves' has 2 entries but 'steps' is 20"),
        ({"reoriented": np.array(2)}, r"member 'reoriented' is 2: expected true or false"),
        ({"scheme": np.array(3)}, r"member 'scheme' must be a single text, got int64"),
        ({"times": np.array([], dtype=float)}, r"member 'times' is empty"),
        (
            {"x": np.zeros((5, 48)), "y": np.zeros((5, 48))},
            r"members 'x' and 'y' hold a state that is not a valid curve",
        ),
    ],
)
def test_read_solution_checks_every_member(
    tmp_path: Path, saved_run: dict[str, np.ndarray], change: dict[str, object], message: str
) -> None:
    members = {**saved_run, **change}
    path = tmp_path / "bad.npz"
    np.savez(path, **{k: v for k, v in members.items() if v is not None})
    with pytest.raises(CurveFileError, match=message) as info:
        read_solution(path)
    assert str(info.value).startswith(str(path))


def test_read_solution_needs_only_the_arrays(tmp_path: Path, saved_run: dict[str, np.ndarray]) -> None:
    required = ("times", "x", "y", "area", "polygon_area", "length", "spacing_ratio", "solves")
    np.savez(tmp_path / "bare.npz", **{k: saved_run[k] for k in required})
    back = read_solution(tmp_path / "bare.npz")
    np.testing.assert_array_equal(back.times, saved_run["times"])
    assert (back.stats.steps, back.stats.solves, back.stats.halvings, back.stats.sweeps) == (0, 0, 0, 0)
    assert (back.reoriented, back.stop_reason, back.scheme, back.flow) == (False, None, "", None)
    np.savez(tmp_path / "steps.npz", **{k: saved_run[k] for k in (*required, "step_solves")})
    back = read_solution(tmp_path / "steps.npz")
    assert back.stats.steps == len(saved_run["step_solves"]) == 20
    assert back.stats.solves == int(saved_run["step_solves"].sum())


def test_read_solution_of_files_that_are_not_archives(tmp_path: Path) -> None:
    (tmp_path / "text.npz").write_text("times,x\n")
    with pytest.raises(CurveFileError, match=r"text.npz: not a NumPy \.npz archive \(it is not a zip file\)"):
        read_solution(tmp_path / "text.npz")
    write_zip(tmp_path / "readme.npz", {"readme.txt": b"hello"})
    with pytest.raises(CurveFileError, match=r"readme.npz: not a curveflow solution \(missing area, length"):
        read_solution(tmp_path / "readme.npz")


@pytest.fixture(scope="module")
def figure_eight_run() -> cf.Solution:
    """A run whose signed area vanishes: its isoperimetric ratio is infinite."""
    return cf.evolve(
        cf.shapes.figure_eight(100),
        cf.SurfaceDiffusion(),
        redistribution=cf.Redistribution(eps1=1, kappa1=1, kappa2=1),
        dt=1e-5,
        t_end=1e-3,
        save_every=50,
    )


def strict_json(text: str) -> object:
    """RFC 8259 JSON: the NaN and Infinity that Python writes by default are refused."""

    def refuse(constant: str) -> object:
        raise ValueError(f"{constant} is not JSON")

    return json.loads(text, parse_constant=refuse)


def test_geojson_run_writes_null_for_non_finite_numbers(
    tmp_path: Path, figure_eight_run: cf.Solution
) -> None:
    assert np.all(np.isinf(figure_eight_run.isoperimetric_ratio))
    path = figure_eight_run.write(tmp_path / "f8.geojson")
    features = strict_json(path.read_text())["features"]  # type: ignore[index]
    assert [f["properties"]["isoperimetric_ratio"] for f in features] == [None] * len(figure_eight_run)
    assert [f["properties"]["length"] for f in features] == figure_eight_run.length.tolist()
    assert read_curve(path, index=-1) == figure_eight_run.curves[-1]


def test_npz_run_of_a_figure_eight_reads_back(tmp_path: Path, figure_eight_run: cf.Solution) -> None:
    back = read_solution(figure_eight_run.write(tmp_path / "f8.npz"))
    assert back.curves == figure_eight_run.curves
    assert np.all(np.isinf(back.isoperimetric_ratio))


def test_csv_run_writes_inf(tmp_path: Path, figure_eight_run: cf.Solution) -> None:
    path = figure_eight_run.write(tmp_path / "f8.csv")
    assert path.read_text().splitlines()[1].split(",")[4] == "inf"
    table = np.genfromtxt(path, delimiter=",", names=True)
    np.testing.assert_array_equal(table["isoperimetric_ratio"], figure_eight_run.isoperimetric_ratio)


def test_svg_circle_sampling_is_equally_spaced_and_on_the_circle(tmp_path: Path) -> None:
    path = tmp_path / "c.svg"
    path.write_text(SVG.format('<circle cx="1" cy="-2" r="2"/>'))
    curve = read_curve(path, n=2000)
    assert curve.n == 2000
    np.testing.assert_allclose(np.hypot(curve.x - 1.0, curve.y - 2.0), 2.0, rtol=1e-14)
    np.testing.assert_allclose(curve.segment_lengths, curve.segment_lengths.mean(), rtol=1e-10)
    np.testing.assert_allclose(curve.xy[0], [-1.0, 2.0], atol=1e-15)


def test_svg_ellipse_sampling_is_equally_spaced_in_arc_length(tmp_path: Path) -> None:
    integrate = pytest.importorskip("scipy.integrate")
    path = tmp_path / "e.svg"
    path.write_text(SVG.format('<ellipse cx="0" cy="0" rx="3" ry="1"/>'))
    curve = read_curve(path, n=50)
    np.testing.assert_allclose((curve.x / 3.0) ** 2 + curve.y**2, 1.0, rtol=1e-14)
    angle = np.unwrap(np.arctan2(curve.y, curve.x / 3.0))
    angle = np.append(angle, angle[0] + 2 * np.pi * np.sign(angle[1] - angle[0]))

    def arc(a: float, b: float) -> float:
        return integrate.quad(lambda s: np.hypot(3.0 * np.sin(s), np.cos(s)), a, b, epsabs=1e-14)[0]

    pieces = np.abs([arc(a, b) for a, b in itertools.pairwise(angle)])
    np.testing.assert_allclose(pieces, arc(0.0, 2 * np.pi) / 50, rtol=1e-10)


def test_svg_mixed_path_matches_svgpathtools_arc_length_inversion(tmp_path: Path) -> None:
    svgpathtools = pytest.importorskip("svgpathtools")
    d = "M 0 0 C 1 2 3 -1 4 0 Q 5 3 2 4 A 2 1 30 0 1 0 0 Z"
    path = tmp_path / "m.svg"
    path.write_text(SVG.format(f'<path d="{d}"/>'))
    curve = read_curve(path, n=12)
    reference = svgpathtools.parse_path(d)
    total = reference.length(error=1e-14)
    expected = [
        reference.point(reference.ilength(k * total / 12, s_tol=1e-13, error=1e-14)) for k in range(12)
    ]
    np.testing.assert_allclose(curve.x, np.real(expected), atol=1e-10)
    np.testing.assert_allclose(curve.y, -np.imag(expected), atol=1e-10)


def test_svg_shapes_are_taken_in_document_order(tmp_path: Path) -> None:
    path = tmp_path / "c.svg"
    path.write_text(
        SVG.format(
            '<rect width="0" height="5"/><circle cx="0" cy="0" r="1"/><path d="M 0 0 L 2 0 L 2 -1 L 0 -1 Z"/>'
        )
    )
    circle = read_curve(path)
    assert circle.n == 200
    np.testing.assert_allclose(np.hypot(circle.x, circle.y), 1.0, rtol=1e-14)
    assert read_curve(path, index=1).xy.tolist() == SQUARE
    with pytest.raises(CurveFileError, match=re.escape("index 2 is out of range (closed paths: 2)")):
        read_curve(path, index=2)


@pytest.mark.parametrize(
    ("element", "message"),
    [
        ('<circle cx="0" cy="0" r="-1"/>', r"<circle> number 1: r='-1' is negative"),
        ('<ellipse rx="2" ry="-1"/>', r"<ellipse> number 1: ry='-1' is negative"),
        ('<rect width="-2" height="1"/>', r"<rect> number 1: width='-2' is negative"),
        ('<circle r="5mm"/>', r"<circle> number 1: r='5mm' is not a number \(lengths in units other than px"),
        ('<circle r="1e999"/>', r"<circle> number 1: r='1e999' is not finite"),
        (
            '<path d="M 0 0 L 1 0 Z"/><path id="blob" d="M 0 0 L nan 0 L 1 1 Z"/>',
            r'<path id="blob">: malformed path data \'M 0 0 L nan 0 L 1 1 Z\' \(expected SVG path commands',
        ),
        ('<path d="M 0 0 L 1e999 0 L 1 1 Z"/>', r"<path> number 1: the path data has a number too large"),
        ('<path d="M 0 0 A 1e999 1 0 0 1 5 0 Z"/>', r"<path> number 1: the path data has a number too large"),
        ('<polygon points="0,0 1,0 nan,1"/>', r"<polygon> number 1: points='0,0 1,0 nan,1' is malformed"),
        ('<polygon points="0,0 1,0 1"/>', r"<polygon> number 1: points has an odd count of numbers \(5\)"),
    ],
)
def test_svg_bad_elements_are_named(tmp_path: Path, element: str, message: str) -> None:
    assert_refused(tmp_path / "c.svg", SVG.format(element), message)


def test_grey_and_alpha_images() -> None:
    grey = disk_image(30.0)
    reference = curve_from_image(grey)
    opaque = np.full_like(grey, 255)
    assert curve_from_image(grey[..., None]) == reference
    assert curve_from_image(np.stack([grey, opaque], axis=2)) == reference
    assert curve_from_image(np.stack([opaque, grey], axis=2)) == reference
    with pytest.raises(cf.InvalidParameterError, match=r"got shape \(101, 101, 5\)"):
        curve_from_image(np.zeros((101, 101, 5)))


def test_a_solution_read_back_equals_the_one_written(
    tmp_path: Path, solution: cf.Solution, figure_eight_run: cf.Solution
) -> None:
    assert read_solution(solution.write(tmp_path / "run.npz")) == solution
    back = read_solution(figure_eight_run.write(tmp_path / "f8.npz"))
    assert back == figure_eight_run and back.rotation_index == 0
    assert back != solution
    # What is read is read-only, as what a run gives.
    assert not back.times.flags.writeable and not back.stats.step_solves.flags.writeable


def test_writing_a_solution_refuses_unknown_options(tmp_path: Path, solution: cf.Solution) -> None:
    message = (
        r"unknown option engine for writing a solution to '.*run\.nc': the only option is format "
        r"\(each format is written one way\); for xarray's netCDF options \(engine, encoding, \.\.\.\) "
        r"call sol\.to_xarray\(\)\.to_netcdf\(path, \.\.\.\)"
    )
    with pytest.raises(cf.InvalidParameterError, match=message):
        solution.write(tmp_path / "run.nc", engine="scipy")
    with pytest.raises(cf.InvalidParameterError, match="unknown options compression, engine for writing"):
        write_solution(solution, tmp_path / "run.npz", engine="scipy", compression=True)
    assert not (tmp_path / "run.nc").exists() and not (tmp_path / "run.npz").exists()


def test_xarray_and_netcdf_keep_the_rotation_index(tmp_path: Path, figure_eight_run: cf.Solution) -> None:
    xr = pytest.importorskip("xarray")
    pytest.importorskip("netCDF4")
    quatrefoil = cf.evolve(cf.shapes.quatrefoil(64), cf.SurfaceDiffusion(), dt=1e-5, t_end=1e-4, save_every=5)
    for sol, index in ((figure_eight_run, 0), (quatrefoil, 3)):
        assert sol.rotation_index == index
        assert sol.to_xarray().attrs["rotation_index"] == index
        with xr.open_dataset(sol.write(tmp_path / f"run{index}.nc")) as back:
            assert back.attrs["rotation_index"] == index
    # Curvature flow tracks none: the attribute is absent (netCDF has no null), as the .npz member is.
    circle = cf.evolve(cf.shapes.circle(16), cf.CurvatureFlow(), dt=0.01, t_end=0.02)
    assert circle.rotation_index is None and "rotation_index" not in circle.to_xarray().attrs
    assert "rotation_index" not in np.load(circle.write(tmp_path / "circle.npz")).files


def test_npy_header_claiming_more_than_the_file_holds(tmp_path: Path) -> None:
    """A 192-byte .npy whose header claims shape (10¹¹, 2) made NumPy allocate 1.6 TB and raise its
    _ArrayMemoryError; the header is now checked against the file's size before anything is read."""
    (tmp_path / "big.npy").write_bytes(_npy_with_shape((100_000_000_000, 2)) + np.zeros(8).tobytes())
    assert (tmp_path / "big.npy").stat().st_size == 192
    message = (
        "big.npy: the array: its header claims shape (100000000000, 2) of float64 (1,600,000,000,000 bytes), "
        "but only 64 bytes follow it: the file is cut off or damaged; write it again (numpy.save)"
    )
    with pytest.raises(CurveFileError, match=re.escape(message)):
        read_curve(tmp_path / "big.npy")
    write_zip(tmp_path / "big.npz", {"xy.npy": (tmp_path / "big.npy").read_bytes()})
    with pytest.raises(
        CurveFileError, match=r"big\.npz: member 'xy': its header claims shape \(100000000000, 2\)"
    ):
        read_curve(tmp_path / "big.npz")


def _npy_with_shape(shape: tuple[int, ...]) -> bytes:
    """A version 1.0 .npy header of float64 and ``shape`` (128 bytes), without the data."""
    import io as stdio

    buffer = stdio.BytesIO()
    np.lib.format.write_array_header_1_0(buffer, {"descr": "<f8", "fortran_order": False, "shape": shape})
    return buffer.getvalue()


def test_a_write_cut_off_leaves_the_file_before_it_whole(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Writes are atomic: a write that fails half way (Ctrl-C, a full disk) leaves the earlier
    file as it was, or none, and no partial file beside it."""
    sol = cf.evolve(cf.shapes.circle(16), cf.CurvatureFlow(), dt=0.01, t_end=0.02)
    target = tmp_path / "run.npz"
    sol.write(target)
    before = target.read_bytes()

    def cut_off(file: io.BufferedWriter, **arrays: object) -> None:
        file.write(b"PK\x03\x04 half an archive")
        raise KeyboardInterrupt

    monkeypatch.setattr(np, "savez", cut_off)
    with pytest.raises(KeyboardInterrupt):
        cf.evolve(cf.shapes.circle(32), cf.CurvatureFlow(), dt=0.01, t_end=0.05).write(target)
    assert target.read_bytes() == before
    with pytest.raises(KeyboardInterrupt):
        sol.write(tmp_path / "new.npz")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.npz"]
    assert cf.io.read_solution(target) == sol
