"""Curves in and out of files, and the results of a run.

Read a curve with :func:`read_curve`, which picks the format from the file's extension:

========  =============================  =======================================================
format    extensions                     content
========  =============================  =======================================================
csv       ``.csv``                       ``x, y`` per line (comma or whitespace), optional header
                                         (a first line not starting with a number)
txt       ``.txt`` ``.dat`` ``.xy``      the same
json      ``.json``                      ``{"x": [...], "y": [...]}``, ``[[x, y], ...]``, or a list of
                                         curves ``[[[x, y], ...], ...]`` (``index`` picks one)
geojson   ``.geojson``                   a Polygon (its exterior ring) or a closed LineString,
                                         bare or in a Feature / FeatureCollection
svg       ``.svg``                       the first closed path or shape (``index`` picks another)
npy       ``.npy``                       an ``(n, 2)`` array
npz       ``.npz``                       arrays ``x`` and ``y`` (or ``xy``); a saved run's states
image     ``.png`` ``.jpg`` ``.tif`` …   the longest closed contour at ``level``
========  =============================  =======================================================

A closing point that repeats the first node is dropped; nothing else is changed, so writing
a curve with :func:`write_curve` and reading it back gives the same nodes, bit for bit. SVG
has its y axis pointing down: y is negated on the way in and out, so pictures stay upright.

A run's results go out with :func:`write_solution` (``.npz``, ``.csv``, ``.geojson``,
``.svg``, ``.nc``), also reached as ``Solution.write``. JSON has no NaN or infinity: the JSON
and GeoJSON writers put ``null`` there (a figure-eight's isoperimetric ratio is infinite);
CSV writes ``inf`` and ``nan``, netCDF stores them as they are.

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
from pathlib import Path
from typing import Any

import numpy as np

from curveflow._atomic import written
from curveflow._checks import INT64_MAX, count, finite, nodes
from curveflow._files import (
    CurveFileError,
    PathLike,
    _about,
    _existing_file,
    _num,
    _points_to_curve,
    _polygon,
)
from curveflow._image import _read_image, curve_from_image
from curveflow._numpy_files import _read_npy, _read_npz
from curveflow._optional import MissingDependencyError, require
from curveflow._solution_files import SOLUTION_FORMATS, read_solution, solution_to_xarray, write_solution
from curveflow._svg import _read_svg, _svg_document
from curveflow._text_formats import _geojson_points, _load_json, _parse_json, _read_text, _table_curve
from curveflow.curve import Curve
from curveflow.errors import InvalidCurveError, InvalidParameterError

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

_WRITABLE_FORMATS = {name: suffixes for name, suffixes in CURVE_FORMATS.items() if name != "image"}
"""What :func:`write_curve` writes: every format but images, which are read by tracing a contour."""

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
the contour level, on the grey values of :func:`curve_from_image` (uint8 and uint16 pictures
scaled to [0, 1]).
"""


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
    if "index" in merged:
        merged["index"] = count("index", merged["index"], minimum=-INT64_MAX)
    if merged.get("n") is not None:
        merged["n"] = nodes("n", merged["n"])
    if "level" in merged:
        merged["level"] = finite("level", merged["level"])
    return merged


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
    file = _existing_file(path)
    with _about(file):
        if fmt in ("csv", "txt"):
            return _table_curve(_read_text(file), str(file))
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


def write_curve(curve: Curve, path: PathLike, *, format: str | None = None) -> Path:
    """Writes ``curve`` to ``path`` in the format of its extension (any of :data:`CURVE_FORMATS` but image:
    a picture is traced into a curve, and there is no picture to give back).

    Numbers are written with all their digits: :func:`read_curve` gives back the same nodes.
    """
    name = format if format is not None else curve_format(path)
    if name == "image":
        writable = ", ".join(f"{fmt} ({' '.join(suffixes)})" for fmt, suffixes in _WRITABLE_FORMATS.items())
        raise InvalidParameterError(
            f"cannot write {Path(path).name!r}: images ({' '.join(CURVE_FORMATS['image'])}) can be read "
            f"but not written; write the curve as one of {writable}"
        )
    fmt = _check_format(name, path, _WRITABLE_FORMATS)
    file = Path(path)
    with written(file) as part:
        _write_curve_as(curve, fmt, part)
    return file


def _write_curve_as(curve: Curve, fmt: str, file: Path) -> None:
    if fmt in ("csv", "txt"):
        sep = "," if fmt == "csv" else " "
        file.write_text(
            f"x{sep}y\n" + "".join(f"{_num(x)}{sep}{_num(y)}\n" for x, y in curve.xy), encoding="utf-8"
        )
    elif fmt == "json":
        document = {"x": curve.x.tolist(), "y": curve.y.tolist()}
        file.write_text(json.dumps(document, allow_nan=False) + "\n", encoding="utf-8")
    elif fmt == "geojson":
        feature = {"type": "Feature", "properties": {"n": curve.n}, "geometry": _polygon(curve)}
        file.write_text(json.dumps(feature, allow_nan=False) + "\n", encoding="utf-8")
    elif fmt == "svg":
        file.write_text(_svg_document([curve], [f"{curve.n} nodes"]), encoding="utf-8")
    elif fmt == "npy":
        with file.open("wb") as fh:
            np.save(fh, np.asarray(curve.xy))
    else:
        with file.open("wb") as fh:
            np.savez(fh, x=curve.x, y=curve.y)
