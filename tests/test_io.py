"""Curves in and out of every file format, exactly; bad files name the file, the line and the problem."""

from __future__ import annotations

import json
import sys
from pathlib import Path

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
        ("0,0\n1,0\n1,0\n1,1\n0,1\n", r"nodes 1 and 2 coincide"),
    ],
)
def test_malformed_csv_names_the_line(tmp_path: Path, text: str, message: str) -> None:
    path = tmp_path / "square.csv"
    path.write_text(text)
    with pytest.raises(CurveFileError, match=message) as info:
        read_curve(path)
    assert str(path) in str(info.value)
    assert isinstance(info.value, cf.InputError)


def test_json_forms(tmp_path: Path) -> None:
    path = tmp_path / "c.json"
    path.write_text(json.dumps({"x": [0, 2, 2, 0], "y": [0, 0, 1, 1]}))
    assert read_curve(path).xy.tolist() == SQUARE
    path.write_text(json.dumps([*SQUARE, SQUARE[0]]))
    assert read_curve(path).xy.tolist() == SQUARE
    path.write_text(json.dumps({"type": "Polygon", "coordinates": [[*SQUARE, SQUARE[0]]]}))
    assert read_curve(path).xy.tolist() == SQUARE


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
    path = tmp_path / "c.json"
    path.write_text(content)
    with pytest.raises(CurveFileError, match=message):
        read_curve(path)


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


def test_index_picks_a_curve_and_is_checked(tmp_path: Path) -> None:
    path = tmp_path / "two.geojson"
    polygons = [
        {"type": "Polygon", "coordinates": [ring(SQUARE)]},
        {"type": "Polygon", "coordinates": [ring(SQUARE[::-1])]},
    ]
    path.write_text(json.dumps({"type": "GeometryCollection", "geometries": polygons}))
    assert read_curve(path, index=-1).xy.tolist() == SQUARE[::-1]
    with pytest.raises(CurveFileError, match="index 2 is out of range: there are 2 polygons"):
        read_curve(path, index=2)


SVG = '<svg xmlns="http://www.w3.org/2000/svg">{}</svg>'


def test_svg_polygon_keeps_its_vertices_with_y_flipped(tmp_path: Path) -> None:
    path = tmp_path / "c.svg"
    path.write_text(SVG.format('<path d="M 0 0 L 5 5"/><polygon points="0,0 2,0 2,-1 0,-1"/>'))
    curve = read_curve(path)
    assert curve.xy.tolist() == SQUARE
    assert curve.is_counter_clockwise
    assert read_curve(path, n=12).n == 12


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
    path = tmp_path / "c.svg"
    path.write_text(content)
    with pytest.raises(CurveFileError, match=message):
        read_curve(path)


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
    with pytest.raises(cf.InvalidParameterError, match="unknown format 'image'"):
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
    for counter in ("steps", "solves", "condition_violations", "halvings"):
        assert getattr(back.stats, counter) == getattr(solution.stats, counter)
    np.testing.assert_array_equal(back.stats.step_solves, solution.stats.step_solves)
    assert (back.stop_reason, back.reoriented, back.scheme) == (solution.stop_reason, False, "higher-order")
    assert back.flow == "CurvatureFlow(eps=1.0, force=0.5)"
    assert read_curve(path, index=-1) == solution.curves[-1]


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
    assert dict(ds.sizes) == {"time": len(solution), "node": 48, "step": solution.stats.steps}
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
