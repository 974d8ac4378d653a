"""Curves in and out of files, and the results of a run.

Read a curve with :func:`read_curve`, which picks the format from the file's extension:

========  =============================  =======================================================
format    extensions                     content
========  =============================  =======================================================
csv       ``.csv``                       ``x, y`` per line (comma or whitespace), optional header
txt       ``.txt`` ``.dat`` ``.xy``      the same
json      ``.json``                      ``{"x": [...], "y": [...]}`` or ``[[x, y], ...]``
geojson   ``.geojson``                   a Polygon (its exterior ring) or a closed LineString,
                                         bare or in a Feature / FeatureCollection
svg       ``.svg``                       the first closed path (``index`` picks another)
npy       ``.npy``                       an ``(n, 2)`` array
npz       ``.npz``                       arrays ``x`` and ``y`` (or ``xy``); a saved run's states
image     ``.png`` ``.jpg`` ``.tif`` …   the longest closed contour at ``level``
========  =============================  =======================================================

A closing point that repeats the first node is dropped; nothing else is changed, so writing
a curve with :func:`write_curve` and reading it back gives the same nodes, bit for bit. SVG
has its y axis pointing down: y is negated on the way in and out, so pictures stay upright.

A run's results go out with :func:`write_solution` (``.npz``, ``.csv``, ``.geojson``,
``.svg``, ``.nc``), also reached as ``Solution.write``.

Bad files raise :class:`CurveFileError` (an :class:`~curveflow.InputError`) naming the file
and, where there is one, the line; a missing optional library raises
:class:`MissingDependencyError` naming the extra to install.

>>> import tempfile, pathlib, curveflow as cf
>>> from curveflow.io import read_curve, write_curve
>>> folder = pathlib.Path(tempfile.mkdtemp())
>>> c = cf.shapes.ellipse(40)
>>> write_curve(c, folder / "ellipse.csv")
PosixPath('...ellipse.csv')
>>> read_curve(folder / "ellipse.csv") == c
True
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from curveflow._optional import MissingDependencyError, require
from curveflow.curve import Curve
from curveflow.errors import InputError, InvalidCurveError, InvalidParameterError

if TYPE_CHECKING:
    import xarray

    from curveflow.solution import Solution

__all__ = [
    "CURVE_FORMATS",
    "READ_OPTIONS",
    "SOLUTION_FORMATS",
    "CurveFileError",
    "MissingDependencyError",
    "curve_format",
    "curve_from_image",
    "curve_from_shapely",
    "curve_to_shapely",
    "read_curve",
    "read_solution",
    "solution_to_xarray",
    "write_curve",
    "write_solution",
]

FloatArray = npt.NDArray[np.float64]
PathLike = str | Path


class CurveFileError(InputError):
    """A file cannot be read as a curve: missing, unreadable, malformed, or holding no closed curve."""


CURVE_FORMATS: dict[str, tuple[str, ...]] = {
    "csv": (".csv",),
    "txt": (".txt", ".dat", ".xy"),
    "json": (".json",),
    "geojson": (".geojson",),
    "svg": (".svg",),
    "npy": (".npy",),
    "npz": (".npz",),
    "image": (".png", ".jpg", ".jpeg", ".tif", ".tiff", ".bmp"),
}
"""Curve file formats and their extensions."""

READ_OPTIONS: dict[str, dict[str, int | float | None]] = {
    "csv": {},
    "txt": {},
    "json": {"index": 0},
    "geojson": {"index": 0},
    "svg": {"index": 0, "n": None},
    "npy": {},
    "npz": {"index": 0},
    "image": {"level": 0.5},
}
"""The options :func:`read_curve` accepts for each format, with their defaults.

``index``: which curve of a file holding several (0 the first, −1 the last). ``n`` (SVG):
sample ``n`` nodes equally spaced in arc length; by default a path of straight segments keeps
its vertices and a path with curved segments is sampled with 200 nodes. ``level`` (image):
the contour level, on grey values scaled to [0, 1].
"""

SOLUTION_FORMATS: dict[str, str] = {
    "npz": ".npz",
    "csv": ".csv",
    "geojson": ".geojson",
    "svg": ".svg",
    "netcdf": ".nc",
}
"""What :func:`write_solution` writes, and the extension of each."""

_SVG_CURVED_NODES = 200


def curve_format(path: PathLike) -> str:
    """The curve format of ``path``, from its extension.

    >>> curve_format("data/blob.PNG"), curve_format("c.geojson")
    ('image', 'geojson')
    """
    suffix = Path(path).suffix.lower()
    for name, suffixes in CURVE_FORMATS.items():
        if suffix in suffixes:
            return name
    known = ", ".join(s for suffixes in CURVE_FORMATS.values() for s in suffixes)
    raise CurveFileError(
        f"{path}: cannot tell the format from the extension {suffix!r}; known extensions: {known}"
    )


def _check_format(format: str | None, path: PathLike, table: dict[str, Any]) -> str:
    name = format if format is not None else curve_format(path)
    if name not in table:
        raise InvalidParameterError(f"unknown format {name!r}: choose one of {', '.join(table)}")
    return name


def _check_options(fmt: str, options: dict[str, Any]) -> dict[str, Any]:
    allowed = READ_OPTIONS[fmt]
    for key in options:
        if key not in allowed:
            takes = ", ".join(allowed) if allowed else "no options"
            raise InvalidParameterError(f"option {key!r} does not apply to {fmt} files ({fmt} takes {takes})")
    merged = {**allowed, **options}
    if "index" in merged and (isinstance(merged["index"], bool) or not isinstance(merged["index"], int)):
        raise InvalidParameterError(f"index = {merged['index']!r} is not allowed: it must be an integer")
    n = merged.get("n")
    if n is not None and (isinstance(n, bool) or not isinstance(n, int) or n < 4):
        raise InvalidParameterError(f"n = {n!r} is not allowed: it must be an integer >= 4")
    if "level" in merged:
        level = merged["level"]
        if isinstance(level, bool) or not isinstance(level, (int, float)) or not math.isfinite(level):
            raise InvalidParameterError(f"level = {level!r} is not allowed: it must be a finite number")
    return merged


def _pick(candidates: Sequence[Any] | npt.NDArray[Any], index: int, what: str) -> Any:
    if not -len(candidates) <= index < len(candidates):
        raise CurveFileError(f"index {index} is out of range: there are {len(candidates)} {what}")
    return candidates[index]


def _points_to_curve(points: npt.ArrayLike) -> Curve:
    xy = np.asarray(points, dtype=np.float64)
    if xy.ndim == 2 and len(xy) > 1 and np.array_equal(xy[0], xy[-1]):
        xy = xy[:-1]
    return Curve(xy)


def read_curve(path: PathLike, *, format: str | None = None, **options: Any) -> Curve:
    """Reads a closed curve from ``path``; the format comes from the extension unless given.

    ``options`` are those of :data:`READ_OPTIONS` for the format (``index``, ``n``, ``level``).

    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "square.txt"
    >>> _ = p.write_text("x y\\n0 0\\n1 0\\n1 1\\n0 1\\n0 0\\n")
    >>> read_curve(p).xy.tolist()
    [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
    >>> _ = p.write_text("0 0\\n1 zero\\n")
    >>> read_curve(p)
    Traceback (most recent call last):
    ...
    curveflow.io.CurveFileError: ...square.txt, line 2: 'zero' is not a number (expected x and y, ...)
    """
    fmt = _check_format(format, path, READ_OPTIONS)
    opts = _check_options(fmt, options)
    file = Path(path)
    if not file.exists():
        raise CurveFileError(f"{file}: no such file")
    if not file.is_file():
        raise CurveFileError(f"{file}: not a file")
    try:
        if fmt in ("csv", "txt"):
            return _points_to_curve(_parse_table(_read_text(file), str(file)))
        if fmt == "json":
            return _points_to_curve(_parse_json(_read_text(file), opts["index"]))
        if fmt == "geojson":
            return _points_to_curve(_geojson_points(_load_json(_read_text(file)), opts["index"]))
        if fmt == "svg":
            return _read_svg(file, opts["index"], opts["n"])
        if fmt == "npy":
            return _points_to_curve(_read_npy(file))
        if fmt == "npz":
            return _points_to_curve(_read_npz(file, opts["index"]))
        return curve_from_image(_read_image(file), level=float(opts["level"]))
    except CurveFileError as err:
        if str(err).startswith(str(file)):
            raise
        raise CurveFileError(f"{file}: {err}") from err
    except (InputError, OSError) as err:
        raise CurveFileError(f"{file}: {err}") from err


def _read_text(file: Path) -> str:
    try:
        return file.read_text(encoding="utf-8")
    except UnicodeDecodeError as err:
        raise CurveFileError(f"{file}: not a UTF-8 text file ({err.reason} at byte {err.start})") from err


_SPLIT = re.compile(r"\s*[,;]\s*|\s+")


def _parse_table(text: str, where: str) -> FloatArray:
    rows: list[tuple[float, float]] = []
    header_seen = False
    for lineno, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped or stripped.startswith("#"):
            continue
        fields = _SPLIT.split(stripped)
        values: list[float] = []
        for field in fields:
            try:
                values.append(float(field))
            except ValueError:
                if not rows and not header_seen:
                    break
                raise CurveFileError(
                    f"{where}, line {lineno}: {field!r} is not a number "
                    f"(expected x and y, comma or whitespace separated; got {stripped!r})"
                ) from None
        else:
            if len(values) != 2:
                raise CurveFileError(
                    f"{where}, line {lineno}: expected two numbers x and y, got {len(values)} in {stripped!r}"
                )
            if not all(math.isfinite(v) for v in values):
                raise CurveFileError(f"{where}, line {lineno}: coordinates must be finite, got {stripped!r}")
            rows.append((values[0], values[1]))
            continue
        header_seen = True
    if not rows:
        raise CurveFileError(f"{where}: no data lines (expected one 'x y' pair per line)")
    return np.array(rows, dtype=np.float64)


def _load_json(text: str) -> Any:
    try:
        return json.loads(text)
    except json.JSONDecodeError as err:
        raise CurveFileError(f"line {err.lineno}, column {err.colno}: invalid JSON: {err.msg}") from err


def _number(value: Any, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise CurveFileError(f"{what} is {value!r}: expected a finite number")
    return float(value)


def _pairs(items: Any, what: str) -> FloatArray:
    if not isinstance(items, list):
        raise CurveFileError(f"{what} must be a list of [x, y] pairs, got {type(items).__name__}")
    out = np.empty((len(items), 2))
    for i, item in enumerate(items):
        if not isinstance(item, list) or len(item) < 2:
            raise CurveFileError(f"{what}, point {i} is {item!r}: expected [x, y]")
        out[i] = (_number(item[0], f"{what}, point {i}, x"), _number(item[1], f"{what}, point {i}, y"))
    return out


def _parse_json(text: str, index: int) -> FloatArray:
    data = _load_json(text)
    if isinstance(data, dict) and "type" in data:
        return _geojson_points(data, index)
    if isinstance(data, dict):
        if "x" not in data or "y" not in data:
            raise CurveFileError(
                f'expected {{"x": [...], "y": [...]}} or [[x, y], ...]; the object has keys {sorted(data)}'
            )
        xs, ys = data["x"], data["y"]
        if not isinstance(xs, list) or not isinstance(ys, list) or len(xs) != len(ys):
            raise CurveFileError('"x" and "y" must be lists of numbers of equal length')
        return np.column_stack(
            [
                [_number(v, f'"x"[{i}]') for i, v in enumerate(xs)],
                [_number(v, f'"y"[{i}]') for i, v in enumerate(ys)],
            ]
        ).reshape(-1, 2)
    if isinstance(data, list):
        return _pairs(data, "the list")
    raise CurveFileError(f'expected {{"x": [...], "y": [...]}} or [[x, y], ...], got {type(data).__name__}')


def _geojson_geometries(obj: Any, found: list[str]) -> Iterator[tuple[str, Any]]:
    if not isinstance(obj, dict) or not isinstance(obj.get("type"), str):
        found.append("something without a GeoJSON type")
        return
    kind = obj["type"]
    if kind == "FeatureCollection":
        for feature in obj.get("features") or []:
            yield from _geojson_geometries(feature, found)
    elif kind == "Feature":
        if obj.get("geometry") is None:
            found.append("a Feature without geometry")
        else:
            yield from _geojson_geometries(obj["geometry"], found)
    elif kind == "GeometryCollection":
        for geometry in obj.get("geometries") or []:
            yield from _geojson_geometries(geometry, found)
    elif kind == "Polygon":
        rings = obj.get("coordinates") or []
        if rings:
            yield "Polygon", rings[0]
        else:
            found.append("an empty Polygon")
    elif kind == "MultiPolygon":
        for polygon in obj.get("coordinates") or []:
            if polygon:
                yield "Polygon", polygon[0]
    elif kind == "LineString":
        coords = obj.get("coordinates") or []
        if len(coords) > 3 and coords[0] == coords[-1]:
            yield "LineString", coords
        else:
            found.append("a LineString that is not closed")
    else:
        found.append(f"a {kind}")


def _geojson_points(data: Any, index: int) -> FloatArray:
    found: list[str] = []
    candidates = list(_geojson_geometries(data, found))
    if not candidates:
        seen = f" (found {', '.join(dict.fromkeys(found))})" if found else ""
        raise CurveFileError(
            f"no Polygon or closed LineString{seen}: a curve is a Polygon's exterior ring or a LineString "
            "whose last position repeats its first"
        )
    kind, coords = _pick(candidates, index, "polygons and closed line strings")
    return _pairs(coords, f"the {kind} coordinates")


def _read_npy(file: Path) -> FloatArray:
    try:
        array = np.load(file, allow_pickle=False)
    except ValueError as err:
        raise CurveFileError(f"not a NumPy array file: {err}") from err
    if not isinstance(array, np.ndarray) or array.ndim != 2 or array.shape[1] != 2:
        raise CurveFileError(f"expected an (n, 2) array of (x, y) rows, got shape {np.shape(array)}")
    return np.asarray(array, dtype=np.float64)


def _read_npz(file: Path, index: int) -> FloatArray:
    try:
        archive = np.load(file, allow_pickle=False)
    except ValueError as err:
        raise CurveFileError(f"not a NumPy .npz archive: {err}") from err
    if not isinstance(archive, np.lib.npyio.NpzFile):
        raise CurveFileError("not a NumPy .npz archive")
    with archive:
        keys = list(archive.keys())
        if "x" in keys and "y" in keys:
            x, y = np.asarray(archive["x"], dtype=np.float64), np.asarray(archive["y"], dtype=np.float64)
            if x.shape != y.shape or x.ndim not in (1, 2):
                raise CurveFileError(
                    f"arrays x and y must have one shape, (n,) or (states, n); got {x.shape}, {y.shape}"
                )
            if x.ndim == 2:
                return np.column_stack([_pick(x, index, "saved states"), _pick(y, index, "saved states")])
            return np.column_stack([x, y])
        if "xy" in keys:
            xy = archive["xy"]
        elif len(keys) == 1:
            xy = archive[keys[0]]
        else:
            raise CurveFileError(f"expected arrays 'x' and 'y' or 'xy', found {', '.join(keys) or 'none'}")
    if xy.ndim != 2 or xy.shape[1] != 2:
        raise CurveFileError(f"expected an (n, 2) array of (x, y) rows, got shape {xy.shape}")
    return np.asarray(xy, dtype=np.float64)


def _read_svg(file: Path, index: int, n: int | None) -> Curve:
    svgpathtools = require("svgpathtools", extra="io", purpose="reading SVG")
    try:
        paths, _ = svgpathtools.svg2paths(str(file))
    except Exception as err:  # the XML parser and svgpathtools raise many kinds
        raise CurveFileError(f"cannot parse the SVG: {err}") from err
    closed = [sub for path in paths for sub in path.continuous_subpaths() if len(sub) and sub.isclosed()]
    if not closed:
        raise CurveFileError(
            f"no closed path among its {len(paths)} path(s) and shapes: a curve is a path closed by Z "
            "(or ending at its start), a polygon, a rect, a circle or an ellipse"
        )
    path = _pick(closed, index, "closed paths")
    if all(isinstance(seg, svgpathtools.Line) for seg in path):
        vertices = np.array([seg.start for seg in path if seg.start != seg.end])
        curve = _points_to_curve(np.column_stack([vertices.real, -vertices.imag]))
        return curve if n is None else curve.resample(n)
    count = _SVG_CURVED_NODES if n is None else n
    lengths = np.array([seg.length() for seg in path])
    ends = np.cumsum(lengths)
    starts = ends - lengths
    targets = np.arange(count) * (ends[-1] / count)
    which = np.minimum(np.searchsorted(ends, targets, side="right"), len(path) - 1)
    points = np.array(
        [
            path[k].point(path[k].ilength(min(s - starts[k], lengths[k])) if lengths[k] > 0 else 0.0)
            for k, s in zip(which, targets, strict=True)
        ]
    )
    return _points_to_curve(np.column_stack([points.real, -points.imag]))


def _read_image(file: Path) -> npt.NDArray[Any]:
    skimage_io = require("skimage.io", extra="io", purpose="reading images")
    try:
        return np.asarray(skimage_io.imread(str(file)))
    except Exception as err:  # imageio raises many kinds
        raise CurveFileError(f"cannot read the image: {err}") from err


def _grey(image: npt.NDArray[Any]) -> FloatArray:
    if image.dtype == np.bool_:
        values = image.astype(np.float64)
    elif np.issubdtype(image.dtype, np.integer):
        values = image.astype(np.float64) / float(np.iinfo(image.dtype).max)
    else:
        values = image.astype(np.float64)
    if values.ndim == 3 and values.shape[2] in (3, 4):
        alpha = values[..., 3] if values.shape[2] == 4 else 1.0
        values = (0.2125 * values[..., 0] + 0.7154 * values[..., 1] + 0.0721 * values[..., 2]) * alpha
    if values.ndim != 2:
        raise InvalidParameterError(
            f"an image is a 2-D grey or (rows, cols, 3 or 4) colour array, got shape {image.shape}"
        )
    return values


def curve_from_image(image: npt.ArrayLike, *, level: float = 0.5) -> Curve:
    """The longest closed contour of a binary or grey image at ``level``, counter-clockwise.

    Grey values are scaled to [0, 1] (integer images by their type's maximum, colour images by
    luminance, transparent pixels count as black). Pixel ``(row, col)`` becomes the point
    ``x = col, y = rows − 1 − row``, so the curve looks as the picture does. A shape touching
    the border has no closed contour: pad the image first.

    >>> disk = np.add.outer(np.arange(-20, 21) ** 2, np.arange(-20, 21) ** 2) < 15**2
    >>> c = curve_from_image(disk)
    >>> c.is_counter_clockwise, round(c.polygon_area / (np.pi * 15**2), 1)
    (True, 1.0)
    """
    measure = require("skimage.measure", extra="io", purpose="finding the contour of an image")
    values = _grey(np.asarray(image))
    contours = measure.find_contours(values, float(level))
    closed = [c for c in contours if len(c) > 4 and np.array_equal(c[0], c[-1])]
    if not closed:
        lo, hi = float(values.min()), float(values.max())
        hint = (
            "a shape touching the image border has an open contour" if contours else "choose a level inside"
        )
        raise InvalidCurveError(
            f"no closed contour at level {level:g} (grey values scaled to [0, 1] span {lo:g}..{hi:g}; {hint})"
        )
    best = max(closed, key=lambda c: float(np.hypot(*np.diff(c, axis=0).T).sum()))[:-1]
    xy = np.column_stack([best[:, 1], (values.shape[0] - 1) - best[:, 0]])
    keep = np.any(xy != np.roll(xy, 1, axis=0), axis=1)
    curve = Curve(xy[keep])
    return curve if curve.is_counter_clockwise else curve.reversed()


def curve_from_shapely(geometry: Any) -> Curve:
    """A curve from a shapely ``Polygon`` (its exterior ring), ``LinearRing`` or closed ``LineString``.

    >>> import shapely
    >>> curve_from_shapely(shapely.box(0, 0, 2, 1)).n
    4
    """
    shapely = require("shapely", extra="io", purpose="converting shapely geometries")
    if isinstance(geometry, shapely.Polygon):
        if geometry.is_empty:
            raise InvalidCurveError("the shapely Polygon is empty")
        coords = geometry.exterior.coords
    elif isinstance(geometry, shapely.LineString) and geometry.is_closed:
        coords = geometry.coords
    else:
        kind = getattr(geometry, "geom_type", type(geometry).__name__)
        raise InvalidCurveError(f"expected a shapely Polygon, LinearRing or closed LineString, got {kind}")
    return _points_to_curve(np.asarray(coords, dtype=np.float64)[:, :2])


def curve_to_shapely(curve: Curve, *, kind: str = "polygon") -> Any:
    """The curve as a shapely ``Polygon`` (``kind="polygon"``) or ``LinearRing`` (``kind="ring"``).

    >>> import curveflow as cf
    >>> round(curve_to_shapely(cf.shapes.circle(64)).area, 4)
    3.1365
    """
    shapely = require("shapely", extra="io", purpose="converting to shapely geometries")
    if kind == "polygon":
        return shapely.Polygon(curve.xy)
    if kind == "ring":
        return shapely.LinearRing(curve.xy)
    raise InvalidParameterError(f"unknown kind {kind!r}: choose 'polygon' or 'ring'")


def _num(v: float) -> str:
    return repr(float(v))


def _svg_document(curves: Sequence[Curve], titles: Sequence[str]) -> str:
    xy = np.vstack([c.xy for c in curves])
    x0, x1 = float(xy[:, 0].min()), float(xy[:, 0].max())
    y0, y1 = float(-xy[:, 1].max()), float(-xy[:, 1].min())
    size = max(x1 - x0, y1 - y0) or 1.0
    pad = 0.05 * size
    width, height = x1 - x0 + 2 * pad, y1 - y0 + 2 * pad
    stroke = 0.004 * size
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        '<svg xmlns="http://www.w3.org/2000/svg" '
        f'viewBox="{x0 - pad:.6g} {y0 - pad:.6g} {width:.6g} {height:.6g}" '
        f'width="600" height="{max(1, round(600 * height / width))}">',
        "<!-- written by curveflow: y is negated, as the y axis of SVG points down -->",
    ]
    last = max(len(curves) - 1, 1)
    for k, (curve, title) in enumerate(zip(curves, titles, strict=True)):
        s = k / last
        colour = "#{:02x}{:02x}{:02x}".format(
            *(round(a + (b - a) * s) for a, b in ((31, 214), (119, 39), (180, 40)))
        )
        d = " ".join(f"{'M' if i == 0 else 'L'} {_num(x)},{_num(-y)}" for i, (x, y) in enumerate(curve.xy))
        style = f'fill="none" stroke="{colour}" stroke-width="{stroke:.3g}"'
        lines.append(f'<path {style} d="{d} Z"><title>{title}</title></path>')
    lines.append("</svg>")
    return "\n".join(lines) + "\n"


def _ring(curve: Curve) -> list[list[float]]:
    return [*curve.xy.tolist(), curve.xy[0].tolist()]


def write_curve(curve: Curve, path: PathLike, *, format: str | None = None) -> Path:
    """Writes ``curve`` to ``path`` in the format of its extension (any of :data:`CURVE_FORMATS` but image).

    Numbers are written with all their digits: :func:`read_curve` gives back the same nodes.
    """
    fmt = _check_format(format, path, {k: v for k, v in CURVE_FORMATS.items() if k != "image"})
    file = Path(path)
    if fmt in ("csv", "txt"):
        sep = "," if fmt == "csv" else " "
        file.write_text(
            f"x{sep}y\n" + "".join(f"{_num(x)}{sep}{_num(y)}\n" for x, y in curve.xy), encoding="utf-8"
        )
    elif fmt == "json":
        file.write_text(json.dumps({"x": curve.x.tolist(), "y": curve.y.tolist()}) + "\n", encoding="utf-8")
    elif fmt == "geojson":
        feature = {"type": "Feature", "properties": {"n": curve.n}, "geometry": _polygon(curve)}
        file.write_text(json.dumps(feature) + "\n", encoding="utf-8")
    elif fmt == "svg":
        file.write_text(_svg_document([curve], [f"{curve.n} nodes"]), encoding="utf-8")
    elif fmt == "npy":
        with file.open("wb") as fh:
            np.save(fh, np.asarray(curve.xy))
    else:
        with file.open("wb") as fh:
            np.savez(fh, x=curve.x, y=curve.y)
    return file


def _polygon(curve: Curve) -> dict[str, Any]:
    return {"type": "Polygon", "coordinates": [_ring(curve)]}


_DIAGNOSTICS = ("time", "area", "polygon_area", "length", "isoperimetric_ratio", "spacing_ratio", "solves")


def _diagnostics(sol: Solution) -> dict[str, npt.NDArray[Any]]:
    return {
        "time": sol.times,
        "area": sol.area,
        "polygon_area": sol.polygon_area,
        "length": sol.length,
        "isoperimetric_ratio": sol.isoperimetric_ratio,
        "spacing_ratio": sol.spacing_ratio,
        "solves": sol.iterations,
    }


def write_solution(sol: Solution, path: PathLike, *, format: str | None = None) -> Path:
    """Writes a run's saved states and diagnostics; the format comes from the extension.

    - ``.npz``: everything (:func:`read_solution` reads it back into a :class:`~curveflow.Solution`);
    - ``.csv``: one row of diagnostics per saved state (time, area, polygon_area, length,
      isoperimetric_ratio, spacing_ratio, solves);
    - ``.geojson``: a FeatureCollection, one Polygon per saved state with its time and diagnostics;
    - ``.svg``: the saved curves overlaid, coloured by time;
    - ``.nc``: the :func:`solution_to_xarray` Dataset as netCDF (needs xarray and netCDF4).

    >>> import tempfile, pathlib, curveflow as cf
    >>> sol = cf.evolve(cf.shapes.circle(16), cf.CurvatureFlow(), dt=0.01, t_end=0.02)
    >>> out = write_solution(sol, pathlib.Path(tempfile.mkdtemp()) / "run.csv")
    >>> out.read_text().splitlines()[0]
    'time,area,polygon_area,length,isoperimetric_ratio,spacing_ratio,solves'
    """
    by_suffix = {suffix: name for name, suffix in SOLUTION_FORMATS.items()}
    fmt = format if format is not None else by_suffix.get(Path(path).suffix.lower())
    if fmt not in SOLUTION_FORMATS:
        allowed = ", ".join(f"{s} ({n})" for n, s in SOLUTION_FORMATS.items())
        raise InvalidParameterError(
            f"cannot write a solution to {str(path)!r}: use one of the extensions {allowed}"
        )
    file = Path(path)
    if fmt == "npz":
        with file.open("wb") as fh:
            np.savez(fh, **_npz_arrays(sol))
    elif fmt == "csv":
        columns = _diagnostics(sol)
        rows = zip(*columns.values(), strict=True)
        body = "".join(
            ",".join(str(int(v)) if k == "solves" else _num(v) for k, v in zip(columns, row, strict=True))
            + "\n"
            for row in rows
        )
        file.write_text(",".join(columns) + "\n" + body, encoding="utf-8")
    elif fmt == "geojson":
        diagnostics = _diagnostics(sol)
        features = [
            {
                "type": "Feature",
                "properties": {
                    "state": k,
                    **{name: values[k].item() for name, values in diagnostics.items()},
                },
                "geometry": _polygon(curve),
            }
            for k, curve in enumerate(sol.curves)
        ]
        file.write_text(
            json.dumps({"type": "FeatureCollection", "features": features}) + "\n", encoding="utf-8"
        )
    elif fmt == "svg":
        file.write_text(_svg_document(sol.curves, [f"t = {t:g}" for t in sol.times]), encoding="utf-8")
    else:
        solution_to_xarray(sol).to_netcdf(file)
    return file


def _npz_arrays(sol: Solution) -> dict[str, Any]:
    from curveflow import __version__

    return {
        "times": sol.times,
        "x": np.array([c.x for c in sol.curves]),
        "y": np.array([c.y for c in sol.curves]),
        "area": sol.area,
        "polygon_area": sol.polygon_area,
        "length": sol.length,
        "spacing_ratio": sol.spacing_ratio,
        "isoperimetric_ratio": sol.isoperimetric_ratio,
        "solves": sol.iterations,
        "step_solves": sol.stats.step_solves,
        "steps": sol.stats.steps,
        "total_solves": sol.stats.solves,
        "condition_violations": sol.stats.condition_violations,
        "halvings": sol.stats.halvings,
        "sweeps": sol.stats.sweeps,
        "reoriented": sol.reoriented,
        "stop": "" if sol.stop_reason is None else sol.stop_reason.value,
        "scheme": sol.scheme,
        "flow": "" if sol.flow is None else str(sol.flow),
        "curveflow_version": __version__,
        **({} if sol.rotation_index is None else {"rotation_index": sol.rotation_index}),
    }


def read_solution(path: PathLike) -> Solution:
    """Reads back a :class:`~curveflow.Solution` written to ``.npz`` by :func:`write_solution`.

    Its ``flow`` is the text of the flow's repr (the flow object itself is not stored).
    """
    from curveflow.solution import Solution

    file = Path(path)
    if not file.is_file():
        raise CurveFileError(f"{file}: no such file")
    try:
        with np.load(file, allow_pickle=False) as archive:
            raw: dict[str, Any] = {key: archive[key] for key in archive}
    except (ValueError, OSError, AttributeError) as err:
        raise CurveFileError(f"{file}: not a curveflow .npz solution: {err}") from err
    missing = {"times", "x", "y", "area", "polygon_area", "length", "spacing_ratio", "solves"} - set(raw)
    if missing:
        raise CurveFileError(f"{file}: not a curveflow solution (missing {', '.join(sorted(missing))})")
    for key in ("steps", "total_solves", "condition_violations", "halvings", "sweeps"):
        raw[key] = int(raw.get(key, 0))
    if "rotation_index" in raw:
        raw["rotation_index"] = int(raw["rotation_index"])
    raw["reoriented"] = bool(raw["reoriented"])
    raw["stop"] = str(raw["stop"]) or None
    return Solution(raw, flow=str(raw.pop("flow")) or None, scheme=str(raw.pop("scheme")))


_ATTRS = (
    "steps",
    "total_solves",
    "condition_violations",
    "halvings",
    "sweeps",
    "reoriented",
    "stop",
    "scheme",
    "flow",
    "curveflow_version",
)


def solution_to_xarray(sol: Solution) -> xarray.Dataset:
    """The run as an :class:`xarray.Dataset`: ``x``, ``y`` over ``(time, node)``, diagnostics over ``time``.

    ``Dataset.to_netcdf`` writes it (with the netCDF4 package installed).

    >>> import curveflow as cf
    >>> ds = solution_to_xarray(cf.evolve(cf.shapes.circle(16), cf.CurvatureFlow(), dt=0.01, t_end=0.02))
    >>> dict(ds.sizes), ds.attrs["scheme"]
    ({'time': 3, 'node': 16, 'step': 2}, 'higher-order')
    """
    xr = require("xarray", extra="io", purpose="building an xarray Dataset")
    arrays = _npz_arrays(sol)
    diagnostics = _diagnostics(sol)
    data_vars: dict[str, Any] = {
        "x": (("time", "node"), arrays["x"]),
        "y": (("time", "node"), arrays["y"]),
        **{name: ("time", values) for name, values in diagnostics.items() if name != "time"},
        "step_solves": ("step", np.asarray(arrays["step_solves"])),
    }
    attrs = {key: arrays[key] for key in _ATTRS}
    attrs["reoriented"] = int(attrs["reoriented"])
    dataset: xarray.Dataset = xr.Dataset(
        data_vars,
        coords={
            "time": sol.times,
            "node": np.arange(arrays["x"].shape[1]),
            "step": np.arange(1, len(arrays["step_solves"]) + 1),
        },
        attrs=attrs,
    )
    return dataset
